//! `myoinverse optimise`: dynamic optimisation of neural inputs towards target positions.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};
use myoinverse::optimise::{optimise, DynamicOptimisation};
use myoinverse::{Error, Result};

/// Arguments of `myoinverse optimise`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Model file (.ron or OpenSim .osim), or `happee1994_arm` for the bundled arm.
    model: String,
    /// Target position DOF=VALUE (rad or m) held over the error window; repeat for several DOFs.
    #[arg(long = "target", value_name = "DOF=VALUE", required = true, value_parser = parse_target)]
    targets: Vec<(String, f64)>,
    /// Nodal times of the inputs FIRST:LAST:STEP (s); linear between nodes, zero outside.
    #[arg(long, default_value = "0.21:0.45:0.01", value_parser = parse_nodes)]
    nodes: Nodes,
    /// Start of the position-error window (s).
    #[arg(long, default_value_t = 0.40)]
    from: f64,
    /// End of the position-error window and of the simulation (s).
    #[arg(long, default_value_t = 0.70)]
    to: f64,
    /// Weight of the squared position error against the squared inputs (1/rad^2).
    #[arg(long, default_value_t = 1e5)]
    weight: f64,
    /// Sample interval of the position error (s).
    #[arg(long, default_value_t = 0.01)]
    interval: f64,
    /// Starting value of every nodal input (-).
    #[arg(long, default_value_t = 0.0)]
    initial: f64,
    /// Most Gauss-Newton iterations.
    #[arg(long, default_value_t = 100)]
    max_iterations: usize,
    /// Output inputs CSV (time + one column per muscle), as `simulate --inputs` reads it.
    #[arg(short, long)]
    output: PathBuf,
    /// Also write the forward simulation of the optimal inputs (MOTION.csv format).
    #[arg(long)]
    motion: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

fn parse_target(text: &str) -> std::result::Result<(String, f64), String> {
    let (dof, value) = text
        .split_once('=')
        .ok_or_else(|| format!("`{text}`: expected DOF=VALUE, e.g. shoulder=1.0"))?;
    let value: f64 = value
        .trim()
        .parse()
        .map_err(|_| format!("`{value}` is not a number (the target of `{dof}`)"))?;
    Ok((dof.trim().to_string(), value))
}

/// Nodal times (s), parsed from FIRST:LAST:STEP.
#[derive(Debug, Clone)]
struct Nodes(Vec<f64>);

fn parse_nodes(text: &str) -> std::result::Result<Nodes, String> {
    let parts: Vec<&str> = text.split(':').collect();
    let numbers: Vec<f64> = parts
        .iter()
        .map(|p| p.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| format!("`{text}`: expected FIRST:LAST:STEP in seconds, e.g. 0.21:0.45:0.01"))?;
    let [first, last, step] = numbers[..] else {
        return Err(format!(
            "`{text}`: expected FIRST:LAST:STEP in seconds, e.g. 0.21:0.45:0.01"
        ));
    };
    if !(step > 0.0 && last > first && (last - first) / step < 1e5) {
        return Err(format!("`{text}`: need FIRST < LAST, STEP > 0 and at most 1e5 nodes"));
    }
    let count = ((last - first) / step + 1e-9).floor() as usize + 1;
    Ok(Nodes((0..count).map(|k| first + k as f64 * step).collect()))
}

pub(crate) fn run(args: Args) -> Result<()> {
    let model = super::load_model(&args.model)?;
    let mut spec = DynamicOptimisation::paper("", 0.0);
    spec.nodes = args.nodes.0;
    spec.targets = args.targets;
    spec.from = args.from;
    spec.to = args.to;
    spec.weight = args.weight;
    spec.error_interval = args.interval;
    spec.initial_input = args.initial;
    spec.solver.max_iterations = args.max_iterations;
    let parameters = spec.nodes.len() * model.muscles.len();
    println!(
        "optimise   {} ({} muscles x {} nodes = {parameters} inputs), error every {} s over [{}, {}] s, weight {:e}",
        model.name,
        model.muscles.len(),
        spec.nodes.len(),
        spec.error_interval,
        spec.from,
        spec.to,
        spec.weight
    );
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(args.max_iterations as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} {elapsed:>4} [{bar:24}] {pos}/{len} it  {msg}")
            .map_err(|e| Error::invalid(format!("progress bar: {e}")))?
            .progress_chars("=> "),
    );
    bar.enable_steady_tick(Duration::from_millis(200));
    let start = Instant::now();
    let report = optimise(&model, &spec, |p| {
        bar.set_position(p.iteration as u64);
        bar.set_message(format!(
            "cost {:.5e}  step {:.2e}  |q - target| {:.2e}  {} simulations",
            p.cost, p.step, p.position_error, p.simulations
        ));
        true
    });
    bar.finish_and_clear();
    let report = report?;
    let wall = start.elapsed().as_secs_f64();
    report.inputs.to_table().write(&args.output)?;
    if let Some(path) = &args.motion {
        report.simulation.to_table().write(path)?;
    }
    println!(
        "result     {} after {} iterations",
        report.termination, report.iterations
    );
    println!(
        "cost       {:.6} = {:.6} (squared inputs) + {:.6} (weighted squared position error)",
        report.cost, report.input_cost, report.position_cost
    );
    println!(
        "position   largest |q - target| {:.3e} over [{}, {}] s",
        report.max_position_error, spec.from, spec.to
    );
    for (name, peak) in model.muscle_names().iter().zip(report.simulation.peak_forces()) {
        println!("force      {name}: peak {peak:.1} N");
    }
    println!(
        "cost       {} simulations of the whole movement = {} limb + {} muscle simulations ({} model evaluations); {wall:.2} s wall",
        report.simulations, report.limb_simulations, report.muscle_simulations, report.rhs_evaluations
    );
    if report.failed_evaluations.0 > 0 {
        eprintln!(
            "warning: {} trial simulation(s) failed and were treated as worse points; first: {}",
            report.failed_evaluations.0,
            report.failed_evaluations.1.as_deref().unwrap_or("?")
        );
    }
    if !report.termination.converged() {
        eprintln!("warning: the optimisation did not converge ({})", report.termination);
    }
    println!("wrote      {}", args.output.display());
    Ok(())
}
