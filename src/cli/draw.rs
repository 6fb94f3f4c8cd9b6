//! `myoinverse draw`: the model at a pose (or a strip of poses over a motion) as a figure.

use std::path::PathBuf;

use myoinverse::draw::pose::{forces_at, frame_times, parse_coordinates, pose_at, select_muscles};
use myoinverse::draw::{draw_model, DrawModel, DrawOptions, Frame, View};
use myoinverse::io::Table;
use myoinverse::{Error, Motion, Result};

/// Arguments of `myoinverse draw`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Model file (.ron or OpenSim .osim), or `happee1994_arm` for the bundled arm.
    model: String,
    /// Motion CSV (time and one column per DOF), or OpenSim .mot / .sto, to take the pose from.
    #[arg(long, value_name = "MOTION")]
    pose: Option<PathBuf>,
    /// The time of the pose in the motion (s); default its first sample.
    #[arg(long, value_name = "T")]
    time: Option<f64>,
    /// Coordinates DOF=VALUE,... (rad or m); on top of the motion's pose, else of q = 0.
    #[arg(long, value_name = "DOF=VALUE,...")]
    q: Option<String>,
    /// Output figure, .png or .svg.
    #[arg(short, long)]
    output: PathBuf,
    /// Views: front, side, top, all, or a comma-separated list.
    #[arg(long, default_value = "side", value_name = "front|side|top|all")]
    view: String,
    /// Muscles to draw: names or groups, `*` and `?` allowed, separated by commas.
    #[arg(long, value_name = "PATTERN")]
    muscles: Option<String>,
    /// A strip of N poses evenly spaced over the motion (needs --pose).
    #[arg(long, value_name = "N")]
    frames: Option<usize>,
    /// Colour the muscles by their force in this solution at each pose's time (a colour bar in N).
    #[arg(long, value_name = "SOLUTION.csv")]
    solution: Option<PathBuf>,
    /// With --solution: forces as a fraction of Fmax.
    #[arg(long)]
    relative: bool,
    /// Names beside joints, wrap surfaces and muscles.
    #[arg(long)]
    labels: bool,
    /// Figure title (default: the model's name).
    #[arg(long)]
    title: Option<String>,
    /// Side of one panel (pixels).
    #[arg(long, default_value_t = 460)]
    panel: u32,
}

pub(crate) fn run(args: Args) -> Result<()> {
    let model = DrawModel::load_with(&args.model, &super::import_options())?;
    let dofs = model.model.dof_names().to_vec();
    let views = View::parse_list(&args.view)?;
    let motion = match &args.pose {
        Some(path) => Some(Motion::coordinates_from_table(
            &super::motion_file::read_motion(path, &model.model)?,
            &dofs,
        )?),
        None => None,
    };
    let overrides = match &args.q {
        Some(text) => parse_coordinates(text, &dofs)?,
        None => Vec::new(),
    };
    let times: Vec<Option<f64>> = match (&motion, args.frames, args.time) {
        (None, Some(_), _) => return Err(Error::invalid("--frames needs a motion: give --pose MOTION.csv")),
        (None, None, Some(_)) => return Err(Error::invalid("--time needs a motion: give --pose MOTION.csv")),
        (Some(_), Some(_), Some(_)) => {
            return Err(Error::invalid(
                "give --time for one pose or --frames for a strip, not both",
            ))
        }
        (Some(m), Some(n), None) => frame_times(m, n)?.into_iter().map(Some).collect(),
        (Some(m), None, t) => {
            let first = m.time.first().copied();
            vec![Some(
                t.or(first).ok_or_else(|| Error::invalid("the motion has no samples"))?,
            )]
        }
        (None, None, None) => vec![None],
    };
    let solution = args.solution.as_ref().map(|p| Table::read(p)).transpose()?;
    if args.relative && solution.is_none() {
        return Err(Error::invalid("--relative needs --solution SOLUTION.csv"));
    }
    let names = model.model.muscle_names();
    let mut frames = Vec::with_capacity(times.len());
    for t in times {
        let mut q = match (&motion, t) {
            (Some(m), Some(t)) => pose_at(m, t)?,
            _ => vec![0.0; dofs.len()],
        };
        for &(k, v) in &overrides {
            q[k] = v;
        }
        let forces = match (&solution, t) {
            (Some(s), Some(t)) => Some(forces_at(s, &names, t)?),
            (Some(_), None) => {
                return Err(Error::invalid(
                    "--solution needs the time of the pose: give --pose MOTION.csv (and --time or --frames)",
                ))
            }
            _ => None,
        };
        frames.push(Frame { q, time: t, forces });
    }
    let selected = args.muscles.as_deref().map(|p| select_muscles(p, &names)).transpose()?;
    let options = DrawOptions {
        views,
        selected,
        labels: args.labels,
        relative: args.relative,
        title: args.title,
        panel: args.panel,
    };
    draw_model(&model, &frames, &args.output, &options)?;
    println!("wrote {}", args.output.display());
    Ok(())
}
