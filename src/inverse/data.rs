//! The workspace of one inverse solve (`InverseData`): everything that changes from sample to
//! sample, sized once from the model (MuJoCo's mjData, Pinocchio's Data).

use std::time::Duration;

use crate::constraint::ConstraintLayout;
use crate::criterion::MuscleTerms;
use crate::load_sharing::{LoadSharing, MomentArms};
use crate::muscle::{ForceBounds, MuscleWork};
use crate::{Model, Result};

use super::{GeometryPass, InverseOptions};

/// Wall-clock time spent in each stage of the inverse, over a whole solve.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    /// Muscle paths: lengths and moment arms at every sample.
    pub geometry: Duration,
    /// Skeleton inverse dynamics at every sample.
    pub inverse_dynamics: Duration,
    /// The muscles' dynamic bounds.
    pub bounds: Duration,
    /// The per-sample programme (criterion terms and load sharing).
    pub programme: Duration,
    /// The inverse muscle model: states and inputs from the chosen forces.
    pub inverse_muscle: Duration,
    /// Recording the solution: the rows into their ring and each finished row to the sink (for
    /// the CLI, writing it to its files).
    pub bookkeeping: Duration,
}

impl StageTimes {
    /// The sum of all stages.
    pub fn total(&self) -> Duration {
        self.geometry + self.inverse_dynamics + self.bounds + self.programme + self.inverse_muscle + self.bookkeeping
    }
}

/// A muscle's trouble at one sample, kept until the sample is recorded.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PendingFault {
    pub muscle: usize,
    pub stage: super::FaultStage,
    pub message: String,
}

/// Everything a solve changes, per muscle and per DOF.
pub struct InverseData {
    /// Work memory of each muscle (its model's scratch and counters).
    pub works: Vec<MuscleWork>,
    /// Offset of each muscle's states in `history` and `next` (one more entry: the total).
    pub offsets: Vec<usize>,
    /// Each muscle's history before the current sample, in its layout's order.
    pub history: Vec<f64>,
    /// Each muscle's history after the current sample.
    pub next: Vec<f64>,
    /// Dynamic bounds of the current sample.
    pub bounds: Vec<ForceBounds>,
    /// Lower bounds given to the load sharing (N).
    pub lower: Vec<f64>,
    /// Upper bounds given to the load sharing (N).
    pub upper: Vec<f64>,
    /// What the criterion may know of each muscle.
    pub terms: Vec<MuscleTerms>,
    /// Chosen forces of the current sample (N); before the programme, the previous sample's.
    pub forces: Vec<f64>,
    /// Reserve torques of the current sample (N m or N, per DOF).
    pub reserves: Vec<f64>,
    /// Inputs found at the current sample (u at sample j - input lag of each muscle).
    pub inputs: Vec<f64>,
    /// Search iterations of each muscle at the current sample.
    pub iterations: Vec<usize>,
    /// Moment arms of the current sample.
    pub arms: MomentArms,
    /// The load-sharing programme and its solvers.
    pub sharing: LoadSharing,
    /// Muscles held at their previous force and states at the current sample (bounds failed).
    pub held: Vec<bool>,
    /// Wall-clock time per stage.
    pub times: StageTimes,
    pub(crate) faults: Vec<PendingFault>,
    /// Each muscle's fault at the current stage, moved to `faults` in muscle order after it.
    pub(crate) muscle_faults: Vec<Option<PendingFault>>,
    /// The muscle stages run over the muscles on rayon's threads
    /// ([`InverseOptions::parallel_muscles`]).
    pub(crate) parallel: bool,
    pub(crate) needed: super::needed::NeededData,
}

impl std::fmt::Debug for InverseData {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("InverseData")
            .field("muscles", &self.works.len())
            .field("times", &self.times)
            .finish()
    }
}

impl InverseData {
    /// A workspace for `model` over the geometry `geometry`; `constraints` is the layout of the
    /// model's constraint elements, if it has any.
    pub fn new(
        model: &Model,
        geometry: &GeometryPass,
        options: &InverseOptions,
        constraints: Option<&ConstraintLayout>,
    ) -> Result<Self> {
        let n = model.muscles.len();
        let m = model.dof_names().len();
        let mut offsets = vec![0];
        for muscle in &model.muscles {
            offsets.push(offsets[offsets.len() - 1] + muscle.dynamics.layout().len());
        }
        let states = offsets[n];
        let arms = geometry.arms_pattern();
        Ok(Self {
            works: model
                .muscles
                .iter()
                .map(|mu| {
                    let mut work = match options.contraction {
                        Some(method) => mu.dynamics.new_work_with(method),
                        None => mu.dynamics.new_work(),
                    };
                    if let Some((opensim, _)) = work.parts::<crate::muscle::opensim::OpenSimMuscleWork>() {
                        opensim.search = options.activation_search;
                    }
                    work
                })
                .collect(),
            offsets,
            history: vec![0.0; states],
            next: vec![0.0; states],
            bounds: vec![ForceBounds::default(); n],
            lower: vec![0.0; n],
            upper: vec![0.0; n],
            terms: Vec::with_capacity(n),
            forces: vec![0.0; n],
            reserves: vec![0.0; m],
            inputs: vec![f64::NAN; n],
            iterations: vec![0; n],
            sharing: match constraints {
                Some(layout) => {
                    LoadSharing::with_constraints(&arms, model.criterion.as_ref(), layout, options.load_sharing)?
                }
                None => LoadSharing::new(&arms, model.criterion.as_ref(), options.load_sharing)?,
            },
            arms,
            held: vec![false; n],
            times: StageTimes::default(),
            faults: Vec::new(),
            muscle_faults: vec![None; n],
            parallel: options.parallel_muscles,
            needed: super::needed::NeededData::new(n),
        })
    }

    /// The faults of the stage just run, into the sample's list in muscle order (the same
    /// order whether the stage ran in parallel or not).
    pub(crate) fn collect_faults(&mut self) {
        let Self {
            muscle_faults, faults, ..
        } = self;
        faults.extend(muscle_faults.iter_mut().filter_map(Option::take));
    }

    /// Muscle i's fault of the stage just run on it alone, into the sample's list (the
    /// `Needed` rounds' per-muscle calls: no scan of the other muscles' slots).
    pub(crate) fn collect_fault_of(&mut self, i: usize) {
        if let Some(fault) = self.muscle_faults[i].take() {
            self.faults.push(fault);
        }
    }

    /// The range of muscle i's states in `history` and `next`.
    pub fn states_of(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i]..self.offsets[i + 1]
    }
}
