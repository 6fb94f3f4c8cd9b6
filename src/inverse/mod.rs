//! The inverse method of Happee (1994): motion -> net torques -> muscle lengths and moment arms
//! -> per sample: dynamic bounds -> load sharing -> inverse muscle model -> states and inputs.

mod constraints;
mod data;
mod geometry_pass;
mod solution;
pub mod stages;

pub use data::{InverseData, StageTimes};
pub use geometry_pass::GeometryPass;
pub use solution::{Diagnostics, Fault, FaultStage, SampleStatus, Solution};

use crate::load_sharing::LoadSharingSettings;
use crate::{Error, Model, Motion, Result};

/// How the muscle model is inverted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Inversion {
    /// Three stages (the paper's choice): CE/SE iteratively, then active state and excitation
    /// analytically.
    #[default]
    ThreeStage,
    /// One stage: iterate the input u directly through all three systems (the paper found it
    /// unstable below DT = 10 ms).
    OneStage,
}

/// Options of an inverse solve.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InverseOptions {
    /// Resample the motion at this interval (s) first; `None` uses the motion's own samples.
    pub dt: Option<f64>,
    /// Load-sharing settings.
    pub load_sharing: LoadSharingSettings,
    /// Inversion scheme.
    pub inversion: Inversion,
    /// Static mode: classic static optimisation, no activation or contraction dynamics. Each
    /// sample is shared over each muscle's static force at the ends of its activation range
    /// ([`crate::muscle::MuscleModel::static_force`]: OpenSim's `a F_opt(l_m, dl_m/dt)` for
    /// OpenSim's muscles, the stationary state with the force-velocity factor for the
    /// Winters-Stark muscle); the input is the activation of the chosen force, at the sample
    /// itself. The baseline that muscle dynamics are compared with (docs/muscles.md).
    pub static_mode: bool,
    /// The CE/SE integrator of every muscle that has one
    /// ([`crate::muscle::MuscleModel::new_work_with`]); `None`: each muscle's default (the
    /// paper's Kutta-Merson at 1e-9 for the Winters-Stark muscle).
    pub contraction: Option<crate::muscle::ContractionMethod>,
}

/// Solves the inverse problem for `motion` on `model`.
///
/// Never aborts on a sample: a sample the muscles cannot deliver gets reserve torques and is
/// marked [`SampleStatus::Infeasible`]; a muscle whose bounds or inversion fail at a sample is
/// recovered as [`stages`] documents and the sample is marked [`SampleStatus::Fault`]; the
/// [`Diagnostics`] say how many and where. Errors are for what the caller must fix: a motion
/// that does not fit the model, NaN in it, fewer than two samples.
///
/// The loop is the paper's algorithm, stage by stage over the workspace [`InverseData`]:
/// geometry and inverse dynamics once for the motion ([`GeometryPass`]), then per sample the
/// dynamic bounds, the load-sharing programme, the inverse muscle model and the bookkeeping.
pub fn solve(model: &Model, motion: &Motion, options: &InverseOptions) -> Result<Solution> {
    check_motion(model, motion)?;
    let resampled;
    let motion = match options.dt {
        Some(dt) => {
            resampled = motion.resampled(dt)?;
            &resampled
        }
        None => motion,
    };
    if motion.samples() < 2 {
        return Err(Error::invalid("the motion needs at least two samples"));
    }
    let geometry = GeometryPass::run(model, motion);
    let mut elements = constraints::ConstraintStage::new(model)?;
    let mut data = InverseData::new(model, &geometry, options, elements.as_ref().map(|e| e.set.layout()))?;
    data.times.geometry = geometry.path_time;
    data.times.inverse_dynamics = geometry.dynamics_time;
    let mut solution = Solution::new(model, motion, &geometry, options.static_mode);
    if let Some(e) = &elements {
        solution.add_constraints(e.set.unknown_names());
        solution.add_cones(e.set.cone_names(), e.set.layout().cone_dims.clone());
    }
    for j in 0..motion.samples() {
        // in static mode every sample is shared over the muscles' static forces
        let static_mode = options.static_mode;
        stages::bounds(model, &geometry, motion, j, static_mode, &mut data);
        let sharing = stages::programme(model, &geometry, motion, j, static_mode, &mut data, elements.as_mut())?;
        stages::inverse_muscle(model, &geometry, motion, j, static_mode, options.inversion, &mut data);
        stages::bookkeeping(model, j, &sharing, &mut data, elements.as_mut(), &mut solution);
    }
    solution.finish(&data.works, data.sharing.solves, data.times);
    Ok(solution)
}

fn check_motion(model: &Model, motion: &Motion) -> Result<()> {
    if motion.dof_names != model.dof_names() {
        return Err(Error::invalid(format!(
            "the motion's DOFs ({}) are not the model's ({})",
            motion.dof_names.join(", "),
            model.dof_names().join(", ")
        )));
    }
    let n = motion.dofs() * motion.samples();
    if motion.position.len() != n
        || motion.velocity.len() != n
        || motion.acceleration.len() != n
        || motion.external.len() != n
    {
        return Err(Error::invalid("the motion's arrays do not have samples x DOFs values"));
    }
    if let Some(j) = motion.time.windows(2).position(|w| !(w[1] > w[0])) {
        return Err(Error::invalid(format!(
            "the motion's times are not strictly increasing at sample {}",
            j + 1
        )));
    }
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !(finite(&motion.time)
        && finite(&motion.position)
        && finite(&motion.velocity)
        && finite(&motion.acceleration)
        && finite(&motion.external))
    {
        return Err(Error::invalid("the motion has a NaN or infinite value"));
    }
    Ok(())
}
