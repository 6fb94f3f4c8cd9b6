//! Command-line parsing and the subcommands. No method logic here: each command reads files,
//! calls the library and writes files.

mod batch;
mod demo;
mod draw;
mod import;
mod motion_file;
mod motion_stream;
mod optimise;
mod simulate;
mod smooth;
mod solution_file;

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};
use myoinverse::criterion::CriterionSpec;
use myoinverse::forward::{simulate, Inputs, SimulationOptions};
use myoinverse::geometry::geometry_table;
use myoinverse::inverse::{solve, solve_into, solve_source, BoundsPolicy, InverseOptions, Inversion, Summary};
use myoinverse::io::Table;
use myoinverse::muscle::{ActivationSearch, ContractionMethod, DiscreteAnalogue};
use myoinverse::plot::{plot_solution, PlotOptions};
use myoinverse::{Error, Model, Motion, Result};

/// Muscle forces, states and neural inputs from movement (Happee 1994).
#[derive(Debug, Parser)]
#[command(name = "myoinverse", version, about, long_about = None)]
struct Cli {
    /// For an OpenSim model (.osim): go on past parts the importer does not support, with a
    /// warning each (default: an error that lists them).
    #[arg(long, global = true)]
    skip_unsupported: bool,
    #[command(subcommand)]
    command: Command,
}

/// How `.osim` models are read in this run (set once from the command line).
static IMPORT_OPTIONS: std::sync::OnceLock<myoinverse::osim::ImportOptions> = std::sync::OnceLock::new();

/// The import options of this run.
fn import_options() -> myoinverse::osim::ImportOptions {
    IMPORT_OPTIONS.get().copied().unwrap_or_default()
}

/// A bundled model by name or a model file (RON or .osim), with this run's import options.
pub(crate) fn load_model(name_or_path: &str) -> Result<Model> {
    Model::load_with(name_or_path, &import_options())
}

/// `solve --search`: how OpenSim's muscles search their active state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum SearchArg {
    /// The bracketed secant.
    Secant,
    /// Newton's method on the sensitivity (the default).
    Newton,
}

// the command line is parsed once per process: the size of its largest variant costs nothing
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
enum Command {
    /// Forward-simulate a model from neural inputs (INPUTS.csv: time + one column per muscle).
    Simulate {
        /// Model file (.ron or OpenSim .osim), or `happee1994_arm` for the bundled arm.
        model: String,
        /// Neural inputs, linear between rows.
        #[arg(long)]
        inputs: PathBuf,
        /// Output motion CSV.
        #[arg(short, long)]
        output: PathBuf,
        /// Output sample interval (s).
        #[arg(long, default_value_t = 0.01)]
        dt: f64,
        /// Duration (s); default: up to the last input time.
        #[arg(long)]
        duration: Option<f64>,
        /// Start from the first row of this motion (CSV, .mot or .sto: q from `<dof>`, q'
        /// from `<dof>.vel` where present) at its time, instead of at rest at q = 0 from 0 s.
        #[arg(long)]
        initial: Option<PathBuf>,
        /// A motion of this model (CSV with `<dof>`, `<dof>.vel`, `<dof>.acc`, e.g. the one
        /// solved): each constraint unknown with no forward law (a ligament's unknown tension,
        /// the shoulder's conoid) becomes a tension-only tie no longer than its length in this
        /// motion over time, its tension the multiplier (pose-aware). This or --prescribe is
        /// needed for such a model.
        #[arg(long)]
        tie_lengths: Option<PathBuf>,
        /// A solution CSV of this model: the `<element>.<action>.force` columns of the
        /// constraint unknowns with no forward law are applied over time as found, whatever the
        /// pose (pose-blind; for comparison with --tie-lengths).
        #[arg(long)]
        prescribe: Option<PathBuf>,
    },
    /// Solve the inverse problem: forces, states and neural inputs from a motion.
    Solve {
        /// Model file (.ron or OpenSim .osim), or `happee1994_arm` for the bundled arm.
        model: String,
        /// Motion CSV: time, <dof>, <dof>.vel, <dof>.acc [, <dof>.torque_ext], or an OpenSim
        /// .mot / .sto (by the extension; positions only with --lowpass or --smooth). Several
        /// motions (trials of one model) are solved in parallel, each into
        /// `DIR/<name>.solution.csv`.
        #[arg(required = true, num_args = 1..)]
        motion: Vec<PathBuf>,
        /// Output solution CSV, or .sto (then also OpenSim's `<stem>_force.sto` and
        /// `<stem>_activation.sto` beside it); with several motions, the folder for their
        /// solutions.
        #[arg(short, long)]
        output: PathBuf,
        /// Resample the motion at this interval (s) first.
        #[arg(long)]
        dt: Option<f64>,
        /// Criterion in RON syntax, overriding the model's, e.g. 'power(p: 2.0, normalise: fmax)'.
        #[arg(long)]
        criterion: Option<String>,
        /// Invert the muscle in one stage instead of three (for comparison).
        #[arg(long)]
        one_stage: bool,
        /// Discrete analogue of the Winters-Stark muscles and of OpenSim muscles with the paper's
        /// stages (`activation: Happee1994(..)`), overriding the model's: `paper` (Table 1, the
        /// default), `switching` (through the E = A switch) or `path` (the CE/SE stage along A's
        /// path).
        #[arg(long, value_parser = ["paper", "switching", "path"])]
        discrete: Option<String>,
        /// How the CE/SE simulations integrate over a sample interval: `stretch-quadrature`
        /// (the default: the Winters-Stark muscle without force-length relation or parallel
        /// element by quadrature, forces within 1e-8 of the reference; other muscles by
        /// Kutta-Merson), `kutta-merson` (the paper's, tolerance 1e-9, 6-10 times slower),
        /// `sdirk` (the implicit SDIRK4 for every muscle; slower than Kutta-Merson on DAS3),
        /// `verner` (Verner's explicit 6(5) pair with the zero fibre velocity located, for every
        /// muscle), `exponential` (exponential Rosenbrock) or `reference` (Kutta-Merson at 1e-12).
        #[arg(long, value_parser = ["kutta-merson", "stretch-quadrature", "sdirk", "verner", "exponential", "reference"])]
        contraction: Option<String>,
        /// Which dynamic force bounds are computed: `every` (the default: both bounds of every
        /// muscle at every sample) or `needed` (only those the answer needs, the same answer
        /// with fewer CE/SE simulations; the bounds not computed are empty in the solution's
        /// force_lb/force_ub columns). See docs/performance.md, "Bounds only where needed".
        #[arg(long, value_parser = ["every", "needed"], default_value = "every")]
        bounds: String,
        /// The active-state search of OpenSim's muscles: `newton` (the default: Newton's
        /// method on the sensitivity dF/dA carried through the Kutta-Merson steps, about half
        /// the secant's CE/SE simulations) or `secant` (the bracketed secant on F(A)). Both
        /// find the same active states (over DAS3's anteflexion with `--contraction reference`
        /// the forces agree to 1e-10); with the default integrator they differ by its noise, up
        /// to ~1e-6 relative, each as far from the reference as the other: see
        /// docs/performance.md, "DAS3: the active-state search and the cost of an evaluation".
        #[arg(long, value_enum, default_value = "newton")]
        search: SearchArg,
        /// Print the time spent in each stage of the inverse.
        #[arg(long)]
        timings: bool,
        /// Threads to use (default: one per core). Several motions are solved as trials in
        /// parallel; one motion of a model with at least 24 muscles, solved with muscle
        /// dynamics and every bound, has each sample's muscle stages run over the muscles in
        /// parallel (a trial is sequential in time). The solution is the same bytes whatever
        /// the number.
        #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
        threads: Option<u16>,
        /// Static mode: no muscle dynamics, every sample shared over the stationary bounds
        /// (classic static optimisation, the baseline of the method).
        #[arg(long = "static")]
        static_mode: bool,
        /// Simulate the inputs found forward from the motion's start (the round trip) and
        /// write that simulation to this CSV; the position errors are printed.
        #[arg(long)]
        round_trip: Option<PathBuf>,
        /// Drive the inputs found through the muscles alone along the motion (the skeleton held
        /// on it) and write their forces to this CSV; the torque error per DOF, its RMS and its
        /// bias, is printed: the inverse's own error, without the round trip's open loop.
        #[arg(long)]
        muscle_round_trip: Option<PathBuf>,
        /// How the round trip treats a tie whose tension the inverse found as an unknown (the
        /// shoulder's conoid): `length` (the default: a tension-only tie no longer than its
        /// length in the motion, its tension answering the pose) or `force` (the tension found,
        /// applied over time whatever the pose).
        #[arg(long, value_parser = ["length", "force"], default_value = "length", requires = "round_trip")]
        ties: String,
        /// Hold the whole solution in memory and write it at the end (the streamed output's
        /// reference: the same bytes, memory growing with the samples).
        #[arg(long, hide = true)]
        in_memory: bool,
        #[command(flatten)]
        smoothing: smooth::SolveSmoothing,
    },
    /// Smooth measured positions: smooth q, q', q'' by a spline, the triphasic model, a
    /// low-pass filter or a Fourier series.
    Smooth(smooth::Args),
    /// Musculotendon lengths and moment arms of every muscle over a motion (coordinates only).
    Geometry {
        /// Model file (.ron or OpenSim .osim), or `happee1994_arm` for the bundled arm.
        model: String,
        /// Motion CSV, or OpenSim .mot / .sto: time and one column per DOF (rad or m; degrees
        /// in a .mot with inDegrees=yes); other columns are ignored.
        motion: PathBuf,
        /// Output CSV: time, <muscle>.length, <muscle>.moment_arm.<dof>.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Draw a solution as the paper's Fig. 4 (SVG or PNG by the output's extension).
    Plot {
        /// Solution CSV from `solve`.
        solution: PathBuf,
        /// Reference motion or simulation CSV (angle, reference forces and inputs).
        #[arg(long)]
        reference: Option<PathBuf>,
        /// Output figure, .svg or .png.
        #[arg(short, long)]
        output: PathBuf,
        /// Figure title.
        #[arg(long)]
        title: Option<String>,
        /// One curve per muscle even with many muscles (default: groups above 12 muscles).
        #[arg(long)]
        elements: bool,
    },
    /// Draw the model at a pose: skeleton, muscle paths, wrap surfaces (SVG or PNG).
    Draw(draw::Args),
    /// Dynamic optimisation of neural inputs towards target positions (the paper's test data).
    Optimise(optimise::Args),
    /// Convert an OpenSim model (.osim) into a RON model file, commented with its source.
    Import(import::Args),
    /// Run the paper's experiment on the bundled arm: simulate, solve, compare, write files.
    Demo {
        /// Which demo: `arm` (the paper's experiment on its two-muscle arm) or `shoulder` (the
        /// DAS3 shoulder with its constraints on the bundled anteflexion).
        #[arg(long, value_enum, default_value = "arm")]
        model: demo::DemoModel,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Sample interval of the inverse (s).
        #[arg(long, default_value_t = 0.01)]
        dt: f64,
    },
}

/// Exit code: success.
pub const EXIT_OK: i32 = 0;
/// Exit code: an internal error (a panic: a bug in myoinverse, never the user's input).
pub const EXIT_INTERNAL: i32 = 1;
/// Exit code: a usage error (clap's own: unknown option, missing argument).
pub const EXIT_USAGE: i32 = 2;
/// Exit code: bad input, a file or a value the user must fix (every [`Error`]).
pub const EXIT_BAD_INPUT: i32 = 3;
/// Exit code: solved, but with infeasible samples (reserve torques) or recovered faults.
pub const EXIT_DEGRADED: i32 = 4;

/// How a command that ran to its end went.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outcome {
    /// Everything as asked.
    Clean,
    /// Results written, but some samples are infeasible or had faults (see the status column).
    Degraded,
}

/// Runs the command line; returns the process exit code (see the `EXIT_*` constants).
pub fn run() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // clap's own message; --help and --version are not errors
            let code = if e.use_stderr() { EXIT_USAGE } else { EXIT_OK };
            let _ = e.print();
            return code;
        }
    };
    let _ = IMPORT_OPTIONS.set(myoinverse::osim::ImportOptions {
        skip_unsupported: cli.skip_unsupported,
    });
    exit_code(std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        execute(cli.command)
    })))
}

/// The exit code of a command's end: its outcome, its error (printed) or its panic.
fn exit_code(ended: std::thread::Result<Result<Outcome>>) -> i32 {
    match ended {
        Ok(Ok(Outcome::Clean)) => EXIT_OK,
        Ok(Ok(Outcome::Degraded)) => EXIT_DEGRADED,
        Ok(Err(e)) => {
            eprintln!("error: {e}");
            EXIT_BAD_INPUT
        }
        Err(_) => {
            eprintln!("internal error: myoinverse panicked (a bug; please report it with the input files)");
            EXIT_INTERNAL
        }
    }
}

/// `Degraded` when a solve has infeasible samples or faults.
fn outcome_of(diagnostics: &myoinverse::inverse::Diagnostics) -> Outcome {
    if diagnostics.infeasible.is_empty() && diagnostics.faults.is_empty() {
        Outcome::Clean
    } else {
        Outcome::Degraded
    }
}

fn execute(command: Command) -> Result<Outcome> {
    match command {
        Command::Simulate {
            model,
            inputs,
            output,
            dt,
            duration,
            initial,
            tie_lengths,
            prescribe,
        } => {
            let model = load_model(&model)?;
            // first what the model needs besides its inputs (the unknowns without a law)
            let prescribe = prescribe.map(|p| Table::read(&p)).transpose()?;
            let lengths = tie_lengths
                .map(|p| Motion::from_table(&motion_file::read_motion(&p, &model)?, model.dof_names()))
                .transpose()?;
            let (prescribed, length_limits) = simulate::ties_from(prescribe.as_ref(), lengths.as_ref(), &model)?;
            let table = Table::read(&inputs)?;
            let inputs = Inputs::from_table(&table, &model.muscle_names())?;
            let end = inputs.time[inputs.time.len() - 1];
            let mut options = SimulationOptions::new(model.dof_names().len(), dt, 1.0);
            if let Some(path) = &initial {
                simulate::initial_from(&motion_file::read_motion(path, &model)?, &model, &mut options)?;
            }
            options.duration = duration.unwrap_or(end - inputs.time[0].min(options.start));
            options.prescribed = prescribed;
            options.length_limits = length_limits;
            let sim = simulate(&model, &inputs, &options)?;
            sim.to_table().write(&output)?;
            println!(
                "wrote {} ({} samples, {} model evaluations)",
                output.display(),
                sim.motion.samples(),
                sim.evaluations
            );
            Ok(Outcome::Clean)
        }
        Command::Solve {
            model,
            motion,
            output,
            dt,
            criterion,
            one_stage,
            discrete,
            contraction,
            bounds,
            search,
            timings,
            threads,
            static_mode,
            in_memory,
            smoothing,
            round_trip,
            muscle_round_trip,
            ties,
        } => {
            let ties = myoinverse::compare::Ties::parse(&ties)
                .ok_or_else(|| Error::invalid(format!("--ties {ties}: expected `length` or `force`")))?;
            let mut model = match discrete.as_deref().map(DiscreteAnalogue::parse) {
                Some(Some(analogue)) => Model::load_with_discrete_and(&model, analogue, &import_options())?,
                Some(None) => return Err(Error::invalid("--discrete is `paper`, `switching` or `path`")),
                None => load_model(&model)?,
            };
            if let Some(text) = criterion {
                model = model.with_criterion(CriterionSpec::parse(&text)?)?;
            }
            let options = InverseOptions {
                dt,
                inversion: if one_stage {
                    Inversion::OneStage
                } else {
                    Inversion::ThreeStage
                },
                static_mode,
                contraction: match contraction.as_deref() {
                    None => None,
                    Some("kutta-merson") => Some(ContractionMethod::KuttaMerson),
                    Some("stretch-quadrature") => Some(ContractionMethod::StretchQuadrature),
                    Some("sdirk") => Some(ContractionMethod::Sdirk),
                    Some("verner") => Some(ContractionMethod::Verner),
                    Some("exponential") => Some(ContractionMethod::ExponentialRosenbrock),
                    Some("reference") => Some(ContractionMethod::Reference),
                    Some(other) => return Err(Error::invalid(format!("--contraction {other}: unknown method"))),
                },
                bounds: if bounds == "needed" {
                    BoundsPolicy::Needed
                } else {
                    BoundsPolicy::Every
                },
                activation_search: match search {
                    SearchArg::Secant => ActivationSearch::Secant,
                    SearchArg::Newton => ActivationSearch::Newton,
                },
                ..Default::default()
            };
            if let Some(n) = threads {
                // the global pool, once per process: the only pool this command builds
                rayon::ThreadPoolBuilder::new()
                    .num_threads(usize::from(n))
                    .build_global()
                    .map_err(|e| Error::invalid(format!("--threads {n}: {e}")))?;
            }
            // one trial of many muscles: its muscles over the cores (several trials take a core
            // each instead; on one thread the stages run in order, without the pool's dispatch)
            let options = InverseOptions {
                parallel_muscles: motion.len() == 1
                    && model.muscles.len() >= PARALLEL_MUSCLES_FROM
                    && rayon::current_num_threads() > 1,
                ..options
            };
            let tripped = round_trip.is_some() || muscle_round_trip.is_some();
            if tripped && (motion.len() > 1 || static_mode) {
                return Err(Error::invalid(
                    "--round-trip and --muscle-round-trip take one motion solved with muscle dynamics (not --static: \
                     a static solution's inputs have no dynamics to simulate)",
                ));
            }
            if motion.len() > 1 {
                return batch::run(&model, &motion, &output, &options, &smoothing);
            }
            // a plain CSV motion is read block by block and the rows written as they are
            // solved: memory flat in the samples; anything else is read whole first
            // (the round trip needs the whole solution: solved in memory)
            let plain = !in_memory
                && !tripped
                && dt.is_none()
                && smoothing.is_plain()
                && !myoinverse::io::is_storage_path(&motion[0]);
            let streamed = if plain {
                stream_solve(&model, &motion[0], &output, &options).ok()
            } else {
                None
            };
            let (diagnostics, written, (samples, first, last)) = match streamed {
                Some(done) => done,
                // (also where the block-wise read failed: the whole file's error names its line)
                None => {
                    let (motion, smoothing) = smooth::solve_motion(&motion[0], &model, &smoothing)?;
                    if in_memory || tripped {
                        let mut solution = solve(&model, &motion, &options)?;
                        solution.diagnostics.smoothing = smoothing;
                        let written = solution_file::write_solution(&solution, &output, static_mode)?;
                        if let Some(path) = &round_trip {
                            simulate::write_round_trip(&model, &solution, &motion, path, ties)?;
                        }
                        if let Some(path) = &muscle_round_trip {
                            simulate::write_muscle_round_trip(&model, &solution, &motion, path)?;
                        }
                        let extent = (
                            solution.samples(),
                            solution.time[0],
                            solution.time[solution.samples() - 1],
                        );
                        (solution.diagnostics, written, extent)
                    } else {
                        // each row to the files as the solve finishes it
                        let mut writer = solution_file::SolutionWriter::new(&output, static_mode);
                        let mut diagnostics = solve_into(&model, &motion, &options, &mut writer)?;
                        diagnostics.smoothing = smoothing;
                        let extent = writer.extent();
                        (diagnostics, writer.commit()?, extent)
                    }
                }
            };
            let summary = Summary {
                diagnostics: &diagnostics,
                samples,
                first,
                last,
            };
            println!("{summary}");
            for path in written {
                println!("wrote {}", path.display());
            }
            if timings {
                print_timings(&diagnostics.times, samples);
            }
            if !diagnostics.infeasible.is_empty() {
                eprintln!(
                    "warning: {}: the muscles' dynamic bounds cannot deliver the torque there; reserve torques \
                     are in `<dof>.residual`, the samples marked in the `status` column",
                    infeasible_summary(&diagnostics.infeasible)
                );
            }
            if !diagnostics.faults.is_empty() {
                eprintln!(
                    "warning: {} muscle-sample(s) had a fault (a bound or an inversion failed and was recovered); \
                     see the `status` column and the summary",
                    diagnostics.faults.len()
                );
            }
            Ok(outcome_of(&diagnostics))
        }
        Command::Geometry { model, motion, output } => {
            let model = load_model(&model)?;
            let table = motion_file::read_motion(&motion, &model)?;
            let ignored = Motion::ignored_columns(&table, model.dof_names(), &model.muscle_names());
            if !ignored.is_empty() {
                eprintln!(
                    "warning: {}: column(s) {} name no DOF or muscle of the model and are ignored (a misspelt DOF?)",
                    motion.display(),
                    ignored.join(", ")
                );
            }
            let motion = Motion::coordinates_from_table(&table, model.dof_names())?;
            geometry_table(&model, &motion).write(&output)?;
            println!(
                "wrote {} ({} frames, {} muscles)",
                output.display(),
                motion.samples(),
                model.muscles.len()
            );
            Ok(Outcome::Clean)
        }
        Command::Plot {
            solution,
            reference,
            output,
            title,
            elements,
        } => {
            let solution = Table::read(&solution)?;
            let reference = reference.map(|r| Table::read(&r)).transpose()?;
            let mut options = PlotOptions::default();
            if let Some(title) = title {
                options = options.with_title(title);
            }
            if elements {
                options = options.with_elements(true);
            }
            plot_solution(&solution, reference.as_ref(), &output, &options)?;
            println!("wrote {}", output.display());
            Ok(Outcome::Clean)
        }
        Command::Optimise(args) => optimise::run(args).map(|()| Outcome::Clean),
        Command::Smooth(args) => smooth::run(args).map(|()| Outcome::Clean),
        Command::Draw(args) => draw::run(args).map(|()| Outcome::Clean),
        Command::Import(args) => import::run(args, &import_options()).map(|()| Outcome::Clean),
        Command::Demo { model, out, dt } => match model {
            demo::DemoModel::Arm => demo::run(&out, dt).map(|d| outcome_of(&d)),
            demo::DemoModel::Shoulder => demo::run_shoulder(&out, dt).map(|d| outcome_of(&d)),
        },
    }
}

/// What a single solve ended with: its diagnostics, the files written, and the number of
/// samples with the first and last time (s).
type Solved = (myoinverse::inverse::Diagnostics, Vec<PathBuf>, (usize, f64, f64));

/// `solve` of a CSV motion read block by block into the streamed files: the diagnostics, the
/// files written, and the samples with the first and last time (s). Prints the warning about
/// ignored columns once the solve has succeeded (on an error the caller reads the file whole,
/// which warns itself).
fn stream_solve(model: &Model, motion: &Path, output: &Path, options: &InverseOptions) -> Result<Solved> {
    let file = motion_stream::CsvMotion::open(motion, model)?;
    let ignored = Motion::ignored_columns(&file.names(), model.dof_names(), &model.muscle_names());
    let mut source = file.into_source();
    let mut writer = solution_file::SolutionWriter::new(output, options.static_mode);
    let diagnostics = solve_source(model, &mut source, options, &mut writer)?;
    let extent = writer.extent();
    let written = writer.commit()?;
    if !ignored.is_empty() {
        eprintln!(
            "warning: {}: column(s) {} name no DOF or muscle of the model and are ignored (a misspelt DOF?)",
            motion.display(),
            ignored.join(", ")
        );
    }
    Ok((diagnostics, written, extent))
}

/// "13 sample(s) are infeasible, from t = 0.110 s to 0.290 s, at shoulder (13)": how many,
/// when and at which DOFs.
fn infeasible_summary(infeasible: &[(usize, f64, Vec<String>)]) -> String {
    let mut per_dof: Vec<(&str, usize)> = Vec::new();
    for dof in infeasible.iter().flat_map(|(_, _, dofs)| dofs) {
        match per_dof.iter_mut().find(|(d, _)| d == dof) {
            Some((_, count)) => *count += 1,
            None => per_dof.push((dof, 1)),
        }
    }
    let dofs: Vec<String> = per_dof.iter().map(|(d, c)| format!("{d} ({c})")).collect();
    let (first, last) = (infeasible[0].1, infeasible[infeasible.len() - 1].1);
    format!(
        "{} sample(s) are infeasible, from t = {first:.3} s to {last:.3} s, at {}",
        infeasible.len(),
        dofs.join(", ")
    )
}

/// Creates a folder, with the path in the error.
pub(crate) fn create_dir(path: &Path) -> Result<()> {
    std::fs::create_dir_all(path).map_err(|e| Error::io(path, e))
}

/// The per-stage times of a solve, with their share and the cost per sample.
/// Fewest muscles for which one trial's muscle stages run in parallel: below it a sample's
/// muscle work is too short to pay for the fork (docs/performance.md, "Muscles in parallel
/// within a sample").
const PARALLEL_MUSCLES_FROM: usize = 24;

fn print_timings(times: &myoinverse::inverse::StageTimes, samples: usize) {
    let total = times.total().as_secs_f64();
    println!("stage              time (ms)   share   per sample (us)");
    for (name, t) in [
        ("geometry", times.geometry),
        ("inverse dynamics", times.inverse_dynamics),
        ("bounds", times.bounds),
        ("programme", times.programme),
        ("inverse muscle", times.inverse_muscle),
        ("bookkeeping", times.bookkeeping),
    ] {
        let t = t.as_secs_f64();
        println!(
            "{name:<18} {:>9.2}   {:>4.0} %   {:>10.2}",
            t * 1e3,
            100.0 * t / total.max(1e-12),
            t * 1e6 / samples as f64
        );
    }
    println!("{:<18} {:>9.2}", "total", total * 1e3);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outcomes_errors_and_panics_have_their_exit_codes() {
        let run = |f: fn() -> Result<Outcome>| exit_code(std::panic::catch_unwind(f));
        assert_eq!(run(|| Ok(Outcome::Clean)), EXIT_OK);
        assert_eq!(run(|| Ok(Outcome::Degraded)), EXIT_DEGRADED);
        assert_eq!(run(|| Err(Error::invalid("a value to fix"))), EXIT_BAD_INPUT);
        assert_eq!(run(|| panic!("a bug")), EXIT_INTERNAL);
    }
}
