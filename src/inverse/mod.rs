//! The inverse method of Happee (1994): motion -> net torques -> muscle lengths and moment arms
//! -> per sample: dynamic bounds -> load sharing -> inverse muscle model -> states and inputs.

mod geometry_pass;
mod solution;

pub use geometry_pass::GeometryPass;
pub use solution::{Diagnostics, SampleStatus, Solution};

use crate::load_sharing::{LoadSharing, LoadSharingSettings, SharingStatus};
use crate::muscle::{ForceBounds, Interval, MuscleState, MuscleWork};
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
}

/// Solves the inverse problem for `motion` on `model`.
///
/// Never aborts on a sample the muscles cannot deliver: such a sample gets reserve torques and
/// is marked [`SampleStatus::Infeasible`]; the [`Diagnostics`] say how many and where.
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
    let n = model.muscles.len();
    let m = model.dof_names().len();
    let samples = motion.samples();
    if samples < 2 {
        return Err(Error::invalid("the motion needs at least two samples"));
    }
    let geometry = GeometryPass::run(model, motion);
    let mut solution = Solution::new(model, motion, &geometry);
    let mut sharing = LoadSharing::new(&geometry.arms_pattern(), model.criterion.as_ref(), options.load_sharing)?;
    let mut arms = geometry.arms_pattern();
    let mut works: Vec<MuscleWork> = (0..n).map(|_| MuscleWork::new()).collect();
    let mut history = vec![MuscleState::default(); n];
    let mut bounds = vec![ForceBounds::default(); n];
    let mut intervals = vec![
        Interval {
            history: MuscleState::default(),
            lengths: [0.0; 2],
            dt: 0.0
        };
        n
    ];
    let (mut lower, mut upper) = (vec![0.0; n], vec![0.0; n]);
    let mut terms = Vec::with_capacity(n);
    let (mut forces, mut reserves) = (vec![0.0; n], vec![0.0; m]);
    for j in 0..samples {
        geometry.fill_arms(j, &mut arms);
        if j == 0 {
            // the first sample: bounds of a stationary isometric muscle, u = E = A = 0 or 1
            for (i, muscle) in model.muscles.iter().enumerate() {
                let l = geometry.length(0, i);
                lower[i] = muscle.dynamics.force(l, &muscle.dynamics.stationary_state(0.0, l));
                upper[i] = muscle.dynamics.force(l, &muscle.dynamics.stationary_state(1.0, l));
            }
        } else {
            let dt = motion.time[j] - motion.time[j - 1];
            for (i, muscle) in model.muscles.iter().enumerate() {
                let lengths = [geometry.length(j - 1, i), geometry.length(j, i)];
                intervals[i] = Interval {
                    history: history[i],
                    lengths,
                    dt,
                };
                bounds[i] = muscle.dynamics.dynamic_bounds(&intervals[i], &mut works[i])?;
                lower[i] = bounds[i].lower;
                upper[i] = bounds[i].upper;
            }
        }
        terms.clear();
        // what the criterion may know: bounds, the states that reach them, the previous sample
        terms.extend((0..n).map(|i| {
            let stationary = model.criterion_terms(i, lower[i], upper[i]);
            if j == 0 {
                return stationary;
            }
            let lengths = [geometry.length(j - 1, i), geometry.length(j, i)];
            stationary.with_dynamics(
                &bounds[i],
                &history[i],
                forces[i],
                lengths,
                motion.time[j] - motion.time[j - 1],
            )
        }));
        let outcome = sharing.solve(
            &arms,
            geometry.torque(j),
            &terms,
            model.criterion.as_ref(),
            &mut forces,
            &mut reserves,
        )?;
        let status = match outcome.status {
            SharingStatus::Solved => SampleStatus::Ok,
            SharingStatus::Infeasible { dofs } => SampleStatus::Infeasible { dofs },
            SharingStatus::Inaccurate(why) => SampleStatus::Inaccurate(why),
        };
        solution.record_sharing(j, status, &forces, &lower, &upper, &arms, outcome.iterations);
        solution.diagnostics.fast_path_solves += u64::from(outcome.fast);
        if j == 0 {
            for (i, muscle) in model.muscles.iter().enumerate() {
                let l = geometry.length(0, i);
                let a = muscle.dynamics.stationary_activation(forces[i], l).clamp(0.0, 1.0);
                history[i] = muscle.dynamics.stationary_state(a, l);
                solution.record_start(i, &history[i]);
            }
            continue;
        }
        for (i, muscle) in model.muscles.iter().enumerate() {
            let step = match options.inversion {
                Inversion::ThreeStage => muscle
                    .dynamics
                    .invert(&intervals[i], &bounds[i], forces[i], &mut works[i]),
                Inversion::OneStage => {
                    muscle
                        .dynamics
                        .invert_one_stage(&intervals[i], &bounds[i], forces[i], &mut works[i])
                }
            }
            .map_err(|e| {
                Error::invalid(format!(
                    "sample {j} (t = {} s), muscle `{}`: {e}",
                    motion.time[j], muscle.name
                ))
            })?;
            solution.record_inverse(j, i, &step);
            history[i] = MuscleState {
                excitation: step.excitation,
                active_state: step.active_state,
                contractile_length: step.contractile_length,
            };
        }
    }
    solution.finish(&works, sharing.solves);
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
