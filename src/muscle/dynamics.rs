//! The object-safe face of a muscle model: what the inverse loop and the forward simulation call,
//! for muscles of any kind mixed in one model.

use std::fmt;

use super::{
    ContractionMethod, ForceBounds, Interval, InverseStep, MuscleModel, MuscleWork, Musculotendon, StateLayout,
};
use crate::{Error, Result};

/// One muscle's dynamics, forward and inverse, behind a pointer (`Box<dyn MuscleDynamics>`).
///
/// Implemented for every [`MuscleModel`]; implement [`MuscleModel`], not this. The methods are
/// those of [`MuscleModel`], with the work memory boxed in a [`MuscleWork`] made by
/// [`MuscleDynamics::new_work`].
pub trait MuscleDynamics: Send + Sync + fmt::Debug {
    /// Fresh work memory for one solve.
    fn new_work(&self) -> MuscleWork;
    /// Fresh work memory integrating with `method` ([`MuscleModel::new_work_with`]).
    fn new_work_with(&self, method: ContractionMethod) -> MuscleWork {
        let _ = method;
        self.new_work()
    }
    /// The states, their names and lags.
    fn layout(&self) -> &StateLayout;
    /// Maximal isometric force Fmax (N).
    fn max_isometric_force(&self) -> f64;
    /// See [`MuscleModel::derivatives`].
    fn derivatives(&self, input: f64, mt: Musculotendon, state: &[f64], rates: &mut [f64]);
    /// See [`MuscleModel::force`].
    fn force(&self, mt: Musculotendon, state: &[f64]) -> f64;
    /// See [`MuscleModel::stationary_state`].
    fn stationary_state(&self, activation: f64, length: f64, state: &mut [f64]);
    /// See [`MuscleModel::stationary_activation`].
    fn stationary_activation(&self, force: f64, length: f64) -> f64;
    /// See [`MuscleModel::static_activation_range`].
    fn static_activation_range(&self) -> [f64; 2];
    /// See [`MuscleModel::static_force`]; `state` is of the layout's size and holds the state
    /// the static mode assumes on return.
    fn static_force(&self, activation: f64, mt: Musculotendon, state: &mut [f64]) -> f64;
    /// See [`MuscleModel::static_activation`].
    fn static_activation(&self, force: f64, mt: Musculotendon) -> f64;
    /// See [`MuscleModel::dynamic_bounds`].
    fn dynamic_bounds(&self, interval: &Interval, work: &mut MuscleWork) -> Result<ForceBounds>;
    /// See [`MuscleModel::invert`].
    fn invert(
        &self,
        interval: &Interval,
        bounds: &ForceBounds,
        force: f64,
        work: &mut MuscleWork,
        next: &mut [f64],
    ) -> Result<InverseStep>;
    /// See [`MuscleModel::invert_one_stage`].
    fn invert_one_stage(
        &self,
        interval: &Interval,
        bounds: &ForceBounds,
        force: f64,
        work: &mut MuscleWork,
        next: &mut [f64],
    ) -> Result<InverseStep>;
    /// See [`MuscleModel::discrete_step`].
    fn discrete_step(&self, interval: &Interval, input: f64, work: &mut MuscleWork, next: &mut [f64]) -> Result<f64>;
    /// See [`MuscleModel::estimate_bounds`].
    fn estimate_bounds(&self, interval: &Interval, work: &mut MuscleWork) -> Option<ForceBounds>;
    /// See [`MuscleModel::exact_bound`].
    fn exact_bound(
        &self,
        interval: &Interval,
        side: usize,
        bounds: &mut ForceBounds,
        work: &mut MuscleWork,
    ) -> Result<()>;
    /// See [`MuscleModel::invert_unbounded`].
    fn invert_unbounded(
        &self,
        interval: &Interval,
        bounds: &mut ForceBounds,
        known: &mut [bool; 2],
        force: f64,
        work: &mut MuscleWork,
        next: &mut [f64],
    ) -> Result<Option<InverseStep>>;

    /// The force (N) of a stationary isometric muscle at u = `activation` and `length` (m); the
    /// first sample's bounds are this at 0 and 1. `state` is scratch of the layout's size.
    fn stationary_force(&self, activation: f64, length: f64, state: &mut [f64]) -> f64 {
        self.stationary_state(activation, length, state);
        self.force(Musculotendon::still(length), state)
    }
}

fn foreign() -> Error {
    Error::invalid("a muscle was given the work memory of another muscle kind")
}

impl<M: MuscleModel> MuscleDynamics for M {
    fn new_work(&self) -> MuscleWork {
        MuscleWork::new(MuscleModel::new_work(self))
    }
    fn new_work_with(&self, method: ContractionMethod) -> MuscleWork {
        MuscleWork::new(MuscleModel::new_work_with(self, method))
    }
    fn layout(&self) -> &StateLayout {
        MuscleModel::layout(self)
    }
    fn max_isometric_force(&self) -> f64 {
        MuscleModel::max_isometric_force(self)
    }
    fn derivatives(&self, input: f64, mt: Musculotendon, state: &[f64], rates: &mut [f64]) {
        MuscleModel::derivatives(self, input, mt, state, rates)
    }
    fn force(&self, mt: Musculotendon, state: &[f64]) -> f64 {
        MuscleModel::force(self, mt, state)
    }
    fn stationary_state(&self, activation: f64, length: f64, state: &mut [f64]) {
        MuscleModel::stationary_state(self, activation, length, state)
    }
    fn stationary_activation(&self, force: f64, length: f64) -> f64 {
        MuscleModel::stationary_activation(self, force, length)
    }
    fn static_activation_range(&self) -> [f64; 2] {
        MuscleModel::static_activation_range(self)
    }
    fn static_force(&self, activation: f64, mt: Musculotendon, state: &mut [f64]) -> f64 {
        MuscleModel::static_force(self, activation, mt, state)
    }
    fn static_activation(&self, force: f64, mt: Musculotendon) -> f64 {
        MuscleModel::static_activation(self, force, mt)
    }
    fn dynamic_bounds(&self, interval: &Interval, work: &mut MuscleWork) -> Result<ForceBounds> {
        let (w, c) = work.parts::<M::Work>().ok_or_else(foreign)?;
        MuscleModel::dynamic_bounds(self, interval, w, c)
    }
    fn invert(
        &self,
        interval: &Interval,
        bounds: &ForceBounds,
        force: f64,
        work: &mut MuscleWork,
        next: &mut [f64],
    ) -> Result<InverseStep> {
        let (w, c) = work.parts::<M::Work>().ok_or_else(foreign)?;
        MuscleModel::invert(self, interval, bounds, force, w, c, next)
    }
    fn invert_one_stage(
        &self,
        interval: &Interval,
        bounds: &ForceBounds,
        force: f64,
        work: &mut MuscleWork,
        next: &mut [f64],
    ) -> Result<InverseStep> {
        let (w, c) = work.parts::<M::Work>().ok_or_else(foreign)?;
        MuscleModel::invert_one_stage(self, interval, bounds, force, w, c, next)
    }
    fn discrete_step(&self, interval: &Interval, input: f64, work: &mut MuscleWork, next: &mut [f64]) -> Result<f64> {
        let (w, c) = work.parts::<M::Work>().ok_or_else(foreign)?;
        MuscleModel::discrete_step(self, interval, input, w, c, next)
    }
    fn estimate_bounds(&self, interval: &Interval, work: &mut MuscleWork) -> Option<ForceBounds> {
        let (w, _) = work.parts::<M::Work>()?;
        MuscleModel::estimate_bounds(self, interval, w)
    }
    fn exact_bound(
        &self,
        interval: &Interval,
        side: usize,
        bounds: &mut ForceBounds,
        work: &mut MuscleWork,
    ) -> Result<()> {
        let (w, c) = work.parts::<M::Work>().ok_or_else(foreign)?;
        MuscleModel::exact_bound(self, interval, side, bounds, w, c)
    }
    fn invert_unbounded(
        &self,
        interval: &Interval,
        bounds: &mut ForceBounds,
        known: &mut [bool; 2],
        force: f64,
        work: &mut MuscleWork,
        next: &mut [f64],
    ) -> Result<Option<InverseStep>> {
        let (w, c) = work.parts::<M::Work>().ok_or_else(foreign)?;
        MuscleModel::invert_unbounded(self, interval, bounds, known, force, w, c, next)
    }
}
