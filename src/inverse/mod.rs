//! The inverse method of Happee (1994): motion -> net torques -> muscle lengths and moment arms
//! -> per sample: dynamic bounds -> load sharing -> inverse muscle model -> states and inputs.

mod constraints;
mod data;
mod geometry_pass;
mod muscle_slices;
mod needed;
mod recorder;
mod sink;
mod solution;
mod source;
pub mod stages;
mod summary;

pub use data::{InverseData, StageTimes};
pub use geometry_pass::GeometryPass;
pub use sink::{SolutionLayout, SolutionRow, SolutionSink};
pub use solution::{Diagnostics, Fault, FaultStage, SampleStatus, Solution};
pub use source::{ChunkedMotion, InMemoryMotion, MotionSample, MotionSource};
pub use summary::Summary;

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

/// Which muscles' dynamic force bounds a dynamic solve computes at each sample
/// ([`InverseOptions::bounds`]; docs/performance.md, "Bounds only where needed").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BoundsPolicy {
    /// Every muscle's two bounds (the simulations at u = 0 and u = 1) at every sample, before
    /// the load sharing: the paper's method.
    #[default]
    Every,
    /// Only the bounds the answer needs, with the same answer. The load sharing first gets
    /// estimated bounds (each muscle's latest computed ones); every muscle is then inverted
    /// within its exact active-state range [A(u = 0), A(u = 1)] (closed form), which needs no
    /// force bound because F rises with A, and a search that meets an end of the range
    /// computes that end's exact bound. The programme is convex, so its answer is the answer
    /// with the true bounds once every force lies within its true bounds and every bound it
    /// sits on is exact (the KKT conditions are then those of the true programme): the
    /// bounds of muscles beyond them or on an estimate are computed and the sample shared
    /// again, until none is; after a few rounds without settling, or where the muscles cannot
    /// deliver the torque (reserves), every bound of the sample is computed as with
    /// [`BoundsPolicy::Every`]. A criterion that reads the bounds
    /// ([`crate::criterion::Criterion::reads_bounds`]: min/max's scale reads every upper bound,
    /// `normalise: activation` both) is solved as with [`BoundsPolicy::Every`], and muscles
    /// that cannot invert without bounds ([`crate::muscle::MuscleModel::estimate_bounds`]:
    /// every muscle but the Winters-Stark one with the stretch quadrature) have both
    /// computed. [`Solution::force_lb`] and `force_ub` are NaN where a bound was not computed.
    /// Static mode, the first sample and the one-stage inversion are not affected.
    Needed,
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
    /// Which dynamic bounds are computed ([`BoundsPolicy::Every`] by default).
    pub bounds: BoundsPolicy,
    /// How OpenSim's muscles search their active state
    /// ([`crate::muscle::ActivationSearch`]: Newton's method on the sensitivity by default).
    pub activation_search: crate::muscle::ActivationSearch,
    /// Run each sample's muscle stages (the dynamic bounds and the inverse muscle model) over
    /// the muscles on the current rayon pool's threads. The answer is the same bits whatever
    /// the number of threads: within a sample each muscle reads only its own history and
    /// writes only its own states (a sample still needs the last one's, so a trial stays
    /// sequential in time). Pays from a few dozen muscles with muscle dynamics
    /// (docs/performance.md, "Muscles in parallel within a sample"); static mode runs in order
    /// whatever this says (its muscle work per sample is too short). Off by default, so that a
    /// caller who runs trials in parallel (batches, Dask) keeps one thread per trial. The
    /// [`BoundsPolicy::Needed`] rounds run in order either way.
    pub parallel_muscles: bool,
}

/// Solves the inverse problem for `motion` on `model`, into an in-memory [`Solution`].
///
/// Never aborts on a sample: a sample the muscles cannot deliver gets reserve torques and is
/// marked [`SampleStatus::Infeasible`]; a muscle whose bounds or inversion fail at a sample is
/// recovered as [`stages`] documents and the sample is marked [`SampleStatus::Fault`]; the
/// [`Diagnostics`] say how many and where. Errors are for what the caller must fix: a motion
/// that does not fit the model, NaN in it, fewer than two samples.
///
/// The same solve as [`solve_into`] with a sink that keeps every row.
pub fn solve(model: &Model, motion: &Motion, options: &InverseOptions) -> Result<Solution> {
    let mut memory = solution::InMemory::new(model);
    solve_into(model, motion, options, &mut memory)?;
    memory
        .solution
        .ok_or_else(|| Error::invalid("the solve ended before its first row"))
}

/// Solves the inverse problem for `motion` on `model`, handing each finished row to `sink`
/// (see [`SolutionSink`] for when a row is finished); returns the solve's diagnostics, which
/// `sink` also receives at the end. Its memory does not grow with the number of samples beyond
/// the motion itself and the diagnostics' lists of infeasible samples and faults: geometry and
/// inverse dynamics are evaluated sample by sample into a window of two samples
/// ([`GeometryPass::window`]), and the rows wait in a ring of the largest state lag plus one.
///
/// The loop is the paper's algorithm, stage by stage over the workspace [`InverseData`]: per
/// sample the geometry and inverse dynamics (kinematics once, shared with the constraint
/// elements), the dynamic bounds, the load-sharing programme, the inverse muscle model and the
/// bookkeeping. Errors: those of [`solve`], and any error `sink` returns (the solve stops).
pub fn solve_into(
    model: &Model,
    motion: &Motion,
    options: &InverseOptions,
    sink: &mut dyn SolutionSink,
) -> Result<Diagnostics> {
    check_motion(model.dof_names(), motion)?;
    let resampled;
    let motion = match options.dt {
        Some(dt) => {
            resampled = motion.resampled(dt)?;
            &resampled
        }
        None => motion,
    };
    let options = InverseOptions { dt: None, ..*options };
    solve_source(model, &mut InMemoryMotion(motion), &options, sink)
}

/// [`solve_into`] over samples read from `source` in order, each once (a long file read block
/// by block, [`ChunkedMotion`]): the solve holds no more of the motion than `source` does.
/// Errors: those of [`solve_into`], `options.dt` given (resampling needs the whole motion:
/// use [`solve_into`]), the source's DOFs not the model's, any error of `source` or `sink`.
pub fn solve_source(
    model: &Model,
    source: &mut dyn MotionSource,
    options: &InverseOptions,
    sink: &mut dyn SolutionSink,
) -> Result<Diagnostics> {
    if options.dt.is_some() {
        return Err(Error::invalid(
            "a motion read sample by sample cannot be resampled: solve it whole to use dt",
        ));
    }
    check_dofs(model.dof_names(), source.dof_names())?;
    let samples = source.samples();
    if samples < 2 {
        return Err(Error::invalid("the motion needs at least two samples"));
    }
    // the bounds read the interval's start: the current sample and the one before it
    let mut geometry = GeometryPass::window(model, 2);
    let mut elements = constraints::ConstraintStage::new(model)?;
    let mut data = InverseData::new(model, &geometry, options, elements.as_ref().map(|e| e.set.layout()))?;
    let mut recorder = recorder::Recorder::new(model, samples, options.static_mode);
    if let Some(e) = &elements {
        recorder.add_constraints(e.set.unknown_names());
        recorder.add_cones(e.set.cone_names(), e.set.layout().cone_dims.clone());
    }
    sink.begin(&recorder.layout)?;
    let mut previous = f64::NAN;
    // a criterion that reads the bounds needs every one (min/max's scale reads every upper)
    let needed_policy = options.bounds == BoundsPolicy::Needed && model.criterion.reads_bounds() == [false, false];
    for j in 0..samples {
        let sample = source.sample(j)?;
        let time = sample.time;
        geometry.evaluate_sample(model, j, &sample);
        // the sample interval ending at sample j (s); 0 at the first sample
        let dt = if j == 0 { 0.0 } else { time - previous };
        previous = time;
        // in static mode every sample is shared over the muscles' static forces
        let static_mode = options.static_mode;
        let sharing = if needed_policy && j > 0 && !static_mode && options.inversion == Inversion::ThreeStage {
            needed::sample(model, &geometry, j, dt, &mut data, elements.as_mut())?
        } else {
            stages::bounds(model, &geometry, j, dt, static_mode, &mut data);
            let sharing = stages::programme(model, &geometry, j, dt, static_mode, &mut data, elements.as_mut())?;
            stages::inverse_muscle(model, &geometry, j, dt, static_mode, options.inversion, &mut data);
            sharing
        };
        stages::bookkeeping(
            model,
            &geometry,
            j,
            time,
            &sharing,
            &mut data,
            elements.as_mut(),
            &mut recorder,
            sink,
        )?;
    }
    recorder.flush(sink)?;
    data.times.geometry = geometry.path_time;
    data.times.inverse_dynamics = geometry.dynamics_time;
    recorder.finish(&data.works, data.sharing.solves, data.times, geometry.limb_evaluations);
    recorder.diagnostics.bound_rounds = data.needed.rounds;
    recorder.diagnostics.bound_fallbacks = data.needed.fallbacks;
    sink.finish(&recorder.diagnostics)?;
    Ok(recorder.diagnostics)
}

fn check_dofs(model: &[String], motion: &[String]) -> Result<()> {
    if motion != model {
        return Err(Error::invalid(format!(
            "the motion's DOFs ({}) are not the model's ({})",
            motion.join(", "),
            model.join(", ")
        )));
    }
    Ok(())
}

/// The checks of a motion before a solve: the model's DOFs, arrays of samples x DOFs, times
/// strictly increasing, every number finite.
pub(crate) fn check_motion(dofs: &[String], motion: &Motion) -> Result<()> {
    check_dofs(dofs, &motion.dof_names)?;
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
