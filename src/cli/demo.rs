//! `myoinverse demo`: the paper's experiment on the bundled arm, or the DAS3 shoulder with its
//! constraints on the bundled anteflexion (`--model shoulder`).

use std::path::{Path, PathBuf};

use myoinverse::compare::{force_ratios, input_rms, round_trip};
use myoinverse::forward::{simulate, Inputs, SimulationOptions};
use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::io::Table;
use myoinverse::plot::{plot_solution, PlotOptions};
use myoinverse::{Model, Result};

use super::create_dir;

/// The bundled neural inputs of the demo movement: the reference inputs found by dynamic
/// optimisation (`myoinverse optimise`, see models/README.md), as in the paper.
const DEMO_INPUTS: &str = include_str!("../../models/happee1994_arm.reference_inputs.csv");

/// Returns the solve's diagnostics (for the exit code).
pub(crate) fn run(out: &Path, dt: f64) -> Result<myoinverse::inverse::Diagnostics> {
    create_dir(out)?;
    let model = Model::happee1994_arm();
    let table = Table::parse(DEMO_INPUTS, Path::new("<bundled happee1994_arm.reference_inputs.csv>"))?;
    let inputs = Inputs::from_table(&table, &model.muscle_names())?;
    println!(
        "model      {} ({} DOF, {} muscles)",
        model.name,
        model.dof_names().len(),
        model.muscles.len()
    );
    println!(
        "movement   forward simulation of the bundled reference inputs (dynamic optimisation towards 1 rad), \
         0 .. 0.7 s at DT = {dt} s"
    );
    let sim = simulate(&model, &inputs, &SimulationOptions::new(1, dt, 0.7))?;
    let file = |name: &str| -> PathBuf { out.join(name) };
    inputs.to_table().write(&file("inputs.csv"))?;
    sim.to_table().write(&file("motion.csv"))?;
    let solution = solve(&model, &sim.motion, &InverseOptions::default())?;
    solution.to_table().write(&file("solution.csv"))?;
    let rms = input_rms(&solution, &inputs)?;
    let ratios = force_ratios(&solution, &sim.force)?;
    let trip = round_trip(&model, &solution, &sim.motion)?;
    trip.simulation.to_table().write(&file("roundtrip.csv"))?;
    println!("{solution}");
    println!("input RMS  {rms:.4} against the inputs used (each estimate at t_k + 1.5 DT)");
    for (name, (sum, peak)) in model.muscle_names().iter().zip(&ratios) {
        println!("force      {name}: summed inverse / reference {sum:.3}, peak {peak:.3}");
    }
    println!(
        "round trip {:.4} rad largest angle error, simulating the inputs found",
        trip.max_position_error
    );
    let options = PlotOptions::default().with_title(format!("{}: inverse solution at DT = {dt} s", model.name));
    let (solution_table, reference) = (solution.to_table(), sim.to_table());
    for figure in ["figure4.png", "figure4.svg"] {
        plot_solution(&solution_table, Some(&reference), &file(figure), &options)?;
    }
    println!(
        "wrote      {}/{{inputs,motion,solution,roundtrip}}.csv and figure4.{{png,svg}}",
        out.display()
    );
    Ok(solution.diagnostics)
}

/// The demos.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum DemoModel {
    /// The paper's experiment on its two-muscle arm.
    Arm,
    /// The DAS3 shoulder with contacts, conoid and the glenohumeral cone (docs/shoulder.md).
    Shoulder,
}

/// The shoulder demo: the bundled anteflexion solved with full muscle dynamics on
/// `models/das3/das3_shoulder.ron`, its figure of the muscle groups, the constraint forces
/// and the GH reaction in its cone. Returns the solve's diagnostics (for the exit code).
pub(crate) fn run_shoulder(out: &Path, dt: f64) -> Result<myoinverse::inverse::Diagnostics> {
    use myoinverse::shoulder;
    create_dir(out)?;
    let model = shoulder::shoulder()?;
    let spec = shoulder::shoulder_spec()?;
    let alphas = shoulder::half_angles(&spec, "GH")?;
    let motion = shoulder::anteflexion(&model)?;
    let motion = if (dt - 0.01).abs() > 1e-12 {
        motion.resampled(dt)?
    } else {
        motion
    };
    println!(
        "model      {} ({} DOF, {} muscles, {} constraint elements)",
        model.name,
        model.dof_names().len(),
        model.muscles.len(),
        model.constraints.len()
    );
    println!("movement   bundled anteflexion, elevation 30 -> 90 deg (minimum jerk, 0.6 s), DT = {dt} s");
    let start = std::time::Instant::now();
    let solution = solve(&model, &motion, &InverseOptions::default())?;
    let took = start.elapsed().as_secs_f64();
    let file = |name: &str| -> PathBuf { out.join(name) };
    solution.to_table().write(&file("shoulder_solution.csv"))?;
    println!("{solution}");
    let readings = shoulder::gh_readings(&solution, alphas)?;
    let (mut usage, mut angle, mut low, mut high) = (0.0f64, 0.0f64, f64::INFINITY, 0.0f64);
    for r in &readings {
        usage = usage.max(r.usage);
        angle = angle.max(r.angle);
        low = low.min(r.magnitude);
        high = high.max(r.magnitude);
    }
    let u = solution.constraint_names.len();
    for (c, name) in solution.constraint_names.iter().enumerate() {
        let values: Vec<f64> = (0..solution.samples())
            .map(|j| solution.constraint_force[j * u + c])
            .collect();
        let (lo, hi) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        println!("constraint {name}: {lo:.1} .. {hi:.1} N");
    }
    println!(
        "GH cone    reaction {low:.0} .. {high:.0} N, largest angle from the glenoid axis {:.1} deg, largest usage {:.3} (1 = rim)",
        angle.to_degrees(),
        usage
    );
    println!("time       {took:.2} s for the inverse");
    let options =
        PlotOptions::default().with_title(format!("DAS3 shoulder, anteflexion: inverse solution at DT = {dt} s"));
    for figure in ["shoulder.png", "shoulder.svg"] {
        shoulder::plot_shoulder(&solution, alphas, &file(figure), &options)?;
    }
    println!(
        "wrote      {}/shoulder_solution.csv and shoulder.{{png,svg}}",
        out.display()
    );
    Ok(solution.diagnostics)
}
