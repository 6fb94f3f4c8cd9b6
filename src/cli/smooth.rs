//! `myoinverse smooth` and the smoothing options of `solve` (`--smooth NAME`, `--lowpass HZ`).

use std::path::{Path, PathBuf};

use super::motion_file::{read_motion, read_table_without_model};
use clap::Args as ClapArgs;
use myoinverse::smoothing::{Positions, Smoothed, SmoothingReport, SmoothingSpec};
use myoinverse::{Error, Model, Motion, Result};

/// The options of the smoothing methods (each belongs to one method).
#[derive(Debug, Clone, Default, ClapArgs)]
pub struct MethodOptions {
    /// lowpass: cutoff frequency (Hz), below the Nyquist frequency.
    #[arg(long)]
    cutoff: Option<f64>,
    /// lowpass: order of one pass of the Butterworth filter (default 3, as OpenSim).
    #[arg(long)]
    order: Option<usize>,
    /// spline: known noise variance (rad^2) instead of GCV.
    #[arg(long)]
    variance: Option<f64>,
    /// spline: effective degrees of freedom instead of GCV.
    #[arg(long)]
    edf: Option<f64>,
    /// spline: a given smoothing weight lambda (s^5).
    #[arg(long)]
    lambda: Option<f64>,
    /// fourier: number of harmonics.
    #[arg(long)]
    harmonics: Option<usize>,
    /// fourier: period of the fundamental (s); default: the record.
    #[arg(long)]
    period: Option<f64>,
    /// fourier: cosine series of the record mirrored about its end (rest-to-rest movements).
    #[arg(long)]
    mirrored: bool,
    /// triphasic: smallest T1 (s); about the muscles' activation dynamics (e.g. 0.02) keeps the
    /// fitted acceleration onset deliverable.
    #[arg(long, value_name = "S")]
    min_t1: Option<f64>,
    /// Fill gaps (empty or NaN cells) spanning at most MAX_S seconds by cubic interpolation.
    #[arg(long, value_name = "MAX_S")]
    fill_gaps: Option<f64>,
}

impl MethodOptions {
    fn spec(&self, method: &str) -> SmoothingSpec {
        SmoothingSpec {
            method: method.to_string(),
            cutoff: self.cutoff,
            order: self.order,
            variance: self.variance,
            degrees_of_freedom: self.edf,
            lambda: self.lambda,
            harmonics: self.harmonics,
            period: self.period,
            mirrored: self.mirrored,
            min_t1: self.min_t1,
        }
    }

    fn any(&self) -> bool {
        self.spec("").ne(&SmoothingSpec::default()) || self.fill_gaps.is_some()
    }
}

/// `myoinverse smooth MOTION --method NAME [options] -o SMOOTH.csv`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Motion CSV, or OpenSim .mot / .sto: time and one column per DOF (rad or m; a .mot in
    /// degrees needs --model); `.vel`, `.acc` columns are ignored.
    motion: PathBuf,
    /// The model whose DOFs the motion holds (names its coordinates and its angles, for a .mot
    /// or .sto in degrees); default the columns of the file as they are.
    #[arg(long)]
    model: Option<String>,
    /// spline (quintic, GCV), triphasic (the paper's movement model), lowpass, fourier.
    #[arg(long, default_value = "spline")]
    method: String,
    /// The columns to smooth, comma-separated; default: every position column.
    #[arg(long, value_delimiter = ',')]
    columns: Option<Vec<String>>,
    #[command(flatten)]
    options: MethodOptions,
    /// Output CSV: time, per column <dof>, <dof>.vel, <dof>.acc, <dof>.measured.
    #[arg(short, long)]
    output: PathBuf,
}

/// Runs `smooth`.
pub fn run(args: Args) -> Result<()> {
    let smoother = args.options.spec(&args.method).build()?;
    let table = match &args.model {
        Some(model) => read_motion(&args.motion, &super::load_model(model)?)?,
        None => read_table_without_model(&args.motion)?,
    };
    let columns = args.columns.unwrap_or_else(|| Positions::columns_of(&table));
    let positions = Positions::from_table(&table, &columns, args.options.fill_gaps)?;
    let smoothed = positions.smooth(smoother.as_ref())?;
    print_reports(&positions, &smoothed);
    positions.smoothed_table(&smoothed).write(&args.output)?;
    println!("wrote {}", args.output.display());
    Ok(())
}

/// The smoothing options of `solve`, and the time range it covers.
#[derive(Debug, Clone, ClapArgs)]
pub struct SolveSmoothing {
    /// Solve from this time (s) on, inclusive; the motion is smoothed over its whole record
    /// first (as OpenSim's analyses do).
    #[arg(long, value_name = "S")]
    start: Option<f64>,
    /// Solve up to this time (s), inclusive.
    #[arg(long, value_name = "S")]
    end: Option<f64>,
    /// Smooth the motion's positions first (spline, triphasic, lowpass, fourier); the motion
    /// then needs only `time` and one column per DOF.
    #[arg(long, value_name = "NAME")]
    smooth: Option<String>,
    /// Shorthand for `--smooth lowpass --cutoff HZ` (OpenSim's filter, then a quintic spline).
    #[arg(long, value_name = "HZ")]
    lowpass: Option<f64>,
    #[command(flatten)]
    options: MethodOptions,
}

impl SolveSmoothing {
    /// True when the motion is solved as given: no smoothing, no time range (then `solve` may
    /// read it block by block).
    pub fn is_plain(&self) -> bool {
        self.start.is_none()
            && self.end.is_none()
            && self.smooth.is_none()
            && self.lowpass.is_none()
            && !self.options.any()
    }
}

/// The motion of `solve`: read as given, or its positions smoothed (with each DOF's report).
pub fn solve_motion(
    path: &Path,
    model: &Model,
    s: &SolveSmoothing,
) -> Result<(Motion, Vec<(String, SmoothingReport)>)> {
    let method = match (&s.smooth, s.lowpass) {
        (Some(_), Some(_)) => return Err(Error::invalid("give --smooth NAME or --lowpass HZ, not both")),
        (Some(name), None) => Some((name.clone(), s.options.clone())),
        (None, Some(hz)) => {
            if s.options.cutoff.is_some() {
                return Err(Error::invalid("--lowpass HZ already gives the cutoff; drop --cutoff"));
            }
            let mut options = s.options.clone();
            options.cutoff = Some(hz);
            Some(("lowpass".to_string(), options))
        }
        (None, None) => None,
    };
    let table = read_motion(path, model)?;
    let ignored = Motion::ignored_columns(&table, model.dof_names(), &model.muscle_names());
    if !ignored.is_empty() {
        eprintln!(
            "warning: {}: column(s) {} name no DOF or muscle of the model and are ignored (a misspelt DOF?)",
            path.display(),
            ignored.join(", ")
        );
    }
    let Some((name, options)) = method else {
        if s.options.any() {
            return Err(Error::invalid(
                "smoothing options were given without --smooth NAME or --lowpass HZ",
            ));
        }
        let motion = Motion::from_table(&table, model.dof_names())?;
        return Ok((motion.window(s.start, s.end)?, Vec::new()));
    };
    let smoother = options.spec(&name).build()?;
    let positions = Positions::from_table(&table, model.dof_names(), options.fill_gaps)?;
    let smoothed = positions.smooth(smoother.as_ref())?;
    if positions.filled > 0 {
        println!("filled {} missing value(s) by cubic interpolation", positions.filled);
    }
    let reports = positions
        .names
        .iter()
        .zip(&smoothed)
        .map(|(name, s)| (name.clone(), s.report.clone()))
        .collect();
    Ok((positions.motion(&smoothed, &table)?.window(s.start, s.end)?, reports))
}

fn print_reports(positions: &Positions, smoothed: &[Smoothed]) {
    if positions.filled > 0 {
        println!("filled {} missing value(s) by cubic interpolation", positions.filled);
    }
    for (name, s) in positions.names.iter().zip(smoothed) {
        println!("smoothed {name}: {}", s.report);
    }
}
