//! Muscle dynamics: the continuous model, its discrete analogue, the stage-by-stage inverse and
//! the dynamic force bounds.
//!
//! A muscle model implements [`MuscleModel`]: it declares its own states (names and lags, a
//! [`StateLayout`]), its own work memory (the associated type `Work`), the continuous model
//! (for the forward simulation) and the discrete analogue with its inverse (for the inverse
//! method). Every `MuscleModel` is a [`MuscleDynamics`] (a blanket implementation), the
//! object-safe form the [`crate::Model`] holds, so models of different kinds mix in one model.
//!
//! The paper's Winters-Stark muscle is [`WintersStarkMuscle`] (three states E, A, l_ce; three
//! stages with lags 2, 1, 0 and the input three samples behind the force). It is built from
//! parts a user may compose into a model of their own: [`ActivationDynamics`] (excitation and
//! active state), [`FirstOrderActivation`] (one activation state), [`ContractionStep`] (the CE/SE
//! simulation over one interval with its bounds and active-state search, for any
//! [`ContractileElement`]), a [`ForceVelocity`] and an [`ActiveForceLength`] relation, a
//! [`SeriesElastic`] and a [`ParallelElastic`] element, and [`Pennation`].
//! `examples/06_custom_muscle.rs` defines a rigid-tendon Hill muscle outside the crate.

mod activation;
mod active_state_path;
mod active_state_switch;
mod contraction;
mod discrete_analogue;
mod dynamics;
mod elastic;
mod first_order;
mod force_length;
mod force_velocity;
mod layout;
pub mod opensim;
mod pennation;
mod root;
mod series;
mod winters_stark;

pub use activation::{ActivationDynamics, DiscreteCoefficients};
pub use active_state_path::{ActiveStatePath, AlongPath};
pub use contraction::{
    linearised_by_differences, ActivationSearch, ContractileElement, ContractionMethod, ContractionStep,
    ContractionWork, IntervalShared, Sensitive, StretchEquation, StretchEquilibrium, ACTIVE_STATE_TOLERANCE,
    FAST_LENGTH_TOLERANCE, QUADRATURE_STRETCH_TOLERANCE,
};
pub use discrete_analogue::{DiscreteAnalogue, ANALOGUES};
pub use dynamics::MuscleDynamics;
pub use elastic::{ExponentialParallelElastic, ExponentialSeriesElastic, ParallelElastic, SeriesElastic};
pub use first_order::FirstOrderActivation;
pub use force_length::{ActiveForceLength, GaussianForceLength};
pub use force_velocity::{ForceVelocity, TangentForceVelocity};
pub use layout::{StateInfo, StateLayout};
pub use pennation::Pennation;
pub use root::increasing_root;
pub use series::StateSeries;
pub use winters_stark::{WintersStarkMuscle, WintersStarkWork, BOUND_SNAP};

use std::fmt;

use crate::Result;

/// Length and lengthening velocity of a musculotendon at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Musculotendon {
    /// Musculotendon length l_m (m).
    pub length: f64,
    /// Lengthening velocity dl_m/dt (m/s).
    pub velocity: f64,
}

impl Musculotendon {
    /// A musculotendon at length `length` (m), not moving.
    pub fn still(length: f64) -> Self {
        Self { length, velocity: 0.0 }
    }
}

/// One sample interval [t_{i-1}, t_i] of one muscle in the discrete analogue: what is known
/// before the force F_i is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval<'a> {
    /// The muscle's history: each state s at sample i - 1 - lag_s (the model's
    /// [`StateLayout`]); for the paper's muscle E_{i-3}, A_{i-2} and l_ce,{i-1}.
    pub history: &'a [f64],
    /// Musculotendon length l_m at t_{i-1} and at t_i (m), linear in between.
    pub lengths: [f64; 2],
    /// DT = t_i - t_{i-1} (s).
    pub dt: f64,
}

impl Interval<'_> {
    /// The musculotendon's mean lengthening velocity over the interval (m/s).
    pub fn velocity(&self) -> f64 {
        (self.lengths[1] - self.lengths[0]) / self.dt
    }
}

/// The dynamic bounds of one muscle's force at one sample, with what a criterion may know of
/// the states that reach them (activation- and energy-based terms use these).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForceBounds {
    /// Lowest reachable force F_lb (N), with u = 0.
    pub lower: f64,
    /// Highest reachable force F_ub (N), with u = 1.
    pub upper: f64,
    /// The activation (the active state A_{i-1} for the paper's muscle) that puts the force on
    /// the lower and on the upper bound (-).
    pub activation: [f64; 2],
    /// The contractile (fibre) length l_ce,i at the lower and the upper bound (m).
    pub contractile_length: [f64; 2],
    /// The contractile length at the previous sample, l_ce,{i-1} (m).
    pub previous_contractile_length: f64,
}

/// Part of the bounds' gap F_ub - F_lb within which a chosen force counts as on its bound (-),
/// beside the absolute [`BOUND_SNAP`]: the load sharing's solutions are exact only to a few
/// digits short of the forces' scale, and a target closer to a bound than that is the bound.
/// Below it the inverse's search can have no root to find: near the lower bound of a slack
/// tendon the force does not depend on the activation at all (DAS3's abduction asked for 1e-8 N
/// above a lower bound of 0 N with a gap of tens of N). Relative to the gap, not to F_max: at a
/// small DT the gap is small and the input maps the whole of it onto [0, 1], so a snap of
/// 1e-7 of the gap moves the input by about 1e-7 at any DT.
pub const BOUND_SNAP_RELATIVE: f64 = 1e-7;

impl ForceBounds {
    /// Which bound `force` (N) is on: 0 (lower) or 1 (upper) when within [`BOUND_SNAP`] +
    /// [`BOUND_SNAP_RELATIVE`] (F_ub - F_lb) of it, `None` strictly inside.
    pub fn side_of(&self, force: f64) -> Option<usize> {
        let snap = BOUND_SNAP + BOUND_SNAP_RELATIVE * (self.upper - self.lower).max(0.0);
        if force <= self.lower + snap {
            Some(0)
        } else if force >= self.upper - snap {
            Some(1)
        } else {
            None
        }
    }
}

/// The result of inverting one chosen force at sample i (the stages of the model, the paper's
/// three for the Winters-Stark muscle); the states themselves go to the caller's buffer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseStep {
    /// The neural input u_{i - input lag} (-).
    pub input: f64,
    /// Simulations of the iterative stage (0 when the force sat on a bound).
    pub iterations: usize,
}

/// Counters of a muscle's work over a solve (paper eq. 5 counts simulations).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MuscleCounters {
    /// Simulations over one sample interval (the CE/SE system for the paper's muscle), bounds
    /// and searches.
    pub simulations: u64,
    /// Integration steps of all those simulations (accepted and rejected).
    pub integration_steps: u64,
    /// Iterations of all searches (simulations of the iterative stage).
    pub search_iterations: u64,
    /// Searches run (forces strictly inside their bounds).
    pub searches: u64,
    /// Most iterations one search needed.
    pub max_search_iterations: usize,
}

impl MuscleCounters {
    /// Counts one search of `iterations` iterations.
    pub fn count_search(&mut self, iterations: usize) {
        self.search_iterations += iterations as u64;
        self.searches += 1;
        self.max_search_iterations = self.max_search_iterations.max(iterations);
    }
}

/// The per-solve work memory of one muscle: its counters and the scratch its model made
/// ([`MuscleModel::new_work`]), boxed so that muscles of different kinds share one loop.
pub struct MuscleWork {
    /// What the muscle has done so far.
    pub counters: MuscleCounters,
    scratch: Box<dyn std::any::Any + Send>,
}

impl fmt::Debug for MuscleWork {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("MuscleWork").field("counters", &self.counters).finish()
    }
}

impl MuscleWork {
    /// Work memory around a model's scratch.
    pub fn new<W: Send + 'static>(scratch: W) -> Self {
        Self {
            counters: MuscleCounters::default(),
            scratch: Box::new(scratch),
        }
    }

    /// The scratch as the model's own type, with the counters; `None` when `W` is not the type
    /// this work was made with (work of another muscle).
    pub fn parts<W: 'static>(&mut self) -> Option<(&mut W, &mut MuscleCounters)> {
        let Self { counters, scratch } = self;
        scratch.downcast_mut::<W>().map(|w| (w, counters))
    }
}

/// A muscle model, typed: what a user implements to bring a model of their own.
///
/// States are plain `f64` slices laid out as [`MuscleModel::layout`] says. Time stepping of the
/// discrete analogue: at sample i the caller holds the `history`, each state s at sample
/// i - 1 - lag_s; choosing the force F_i fixes the next history, each state at i - lag_s, and the
/// input at i - [`StateLayout::input_lag`]. The caller keeps the bookkeeping of the lags (the
/// inverse loop and the solution's rows); the model only maps history to next history.
///
/// Contract: `dynamic_bounds` is called for an interval before `invert` for the same interval
/// and work (the model may keep what the bounds found in its `Work`); `invert` at a force equal
/// to a bound returns that bound's states without iterating and does not fail.
pub trait MuscleModel: Send + Sync + fmt::Debug + 'static {
    /// Work memory of one solve (integrator buffers, the states at the bounds, ...).
    type Work: Send + 'static;

    /// Fresh work memory, sized once per solve.
    fn new_work(&self) -> Self::Work;

    /// Fresh work memory whose CE/SE simulations (if the model has any) use `method`, so a
    /// solve can choose the integrator and tests can compare one against the reference; by
    /// default [`MuscleModel::new_work`].
    fn new_work_with(&self, method: ContractionMethod) -> Self::Work {
        let _ = method;
        self.new_work()
    }

    /// The states, their names and lags, and the input's lag.
    fn layout(&self) -> &StateLayout;

    /// Maximal isometric force Fmax (N).
    fn max_isometric_force(&self) -> f64;

    /// Continuous model: the time derivatives `rates` of the states `state` at input `input`
    /// for the musculotendon `mt`.
    fn derivatives(&self, input: f64, mt: Musculotendon, state: &[f64], rates: &mut [f64]);

    /// Musculotendon force F (N) of the musculotendon `mt` in state `state`.
    fn force(&self, mt: Musculotendon, state: &[f64]) -> f64;

    /// The stationary isometric state at constant input u = `activation` (-) and musculotendon
    /// length `length` (m), written into `state`.
    fn stationary_state(&self, activation: f64, length: f64, state: &mut [f64]);

    /// The activation (-) of the stationary isometric state that holds `force` (N) at `length`
    /// (m); may fall outside [0, 1] for a force the muscle cannot hold.
    fn stationary_activation(&self, force: f64, length: f64) -> f64;

    /// Static mode (classic static optimisation, no dynamics): the range of the activation a
    /// the load sharing may choose (-); default [0, 1].
    fn static_activation_range(&self) -> [f64; 2] {
        [0.0, 1.0]
    }

    /// Static mode: the force (N) of the musculotendon `mt` (length and lengthening velocity)
    /// at activation `activation` (-), with the state the static mode assumes written into
    /// `state`. By default the stationary isometric state's force at `mt.length` (velocity
    /// ignored), as in the first sample of a dynamic solve. OpenSim's muscles override it with
    /// OpenSim's static-optimisation force, `a F_opt(l_m, dl_m/dt)` (docs/muscles.md).
    fn static_force(&self, activation: f64, mt: Musculotendon, state: &mut [f64]) -> f64 {
        self.stationary_state(activation, mt.length, state);
        self.force(Musculotendon::still(mt.length), state)
    }

    /// Static mode: the activation (-) whose [`MuscleModel::static_force`] is `force` (N); may
    /// fall outside the static range for a force the muscle cannot deliver. By default
    /// [`MuscleModel::stationary_activation`] at `mt.length`.
    fn static_activation(&self, force: f64, mt: Musculotendon) -> f64 {
        self.stationary_activation(force, mt.length)
    }

    /// Dynamic bounds of F_i over `interval`: the forces of u = 0 and u = 1.
    fn dynamic_bounds(
        &self,
        interval: &Interval,
        work: &mut Self::Work,
        counters: &mut MuscleCounters,
    ) -> Result<ForceBounds>;

    /// Inverts a chosen force F_i within `bounds` (from [`MuscleModel::dynamic_bounds`] of the
    /// same interval and work, just before): writes the next history into `next` and returns
    /// the input.
    fn invert(
        &self,
        interval: &Interval,
        bounds: &ForceBounds,
        force: f64,
        work: &mut Self::Work,
        counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<InverseStep>;

    /// Inverts a chosen force in one stage (the input iterated through all stages at once);
    /// by default the same as [`MuscleModel::invert`].
    fn invert_one_stage(
        &self,
        interval: &Interval,
        bounds: &ForceBounds,
        force: f64,
        work: &mut Self::Work,
        counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<InverseStep> {
        self.invert(interval, bounds, force, work, counters, next)
    }

    /// Bounds only where needed (the inverse's `BoundsPolicy::Needed`), first call of an
    /// interval: its exact active-state range (the activation at u = 0 and u = 1, in
    /// `ForceBounds::activation`, in closed form) and *estimates* of its force bounds in
    /// `lower` and `upper` (a first guess for the load sharing, such as the previous sample's
    /// bounds; l_ce at the bounds NaN), with no CE/SE simulation. `None` (the default) where
    /// the model cannot invert this interval without its bounds: the inverse then calls
    /// [`MuscleModel::dynamic_bounds`] as always.
    fn estimate_bounds(&self, interval: &Interval, work: &mut Self::Work) -> Option<ForceBounds> {
        let _ = (interval, work);
        None
    }

    /// After [`MuscleModel::estimate_bounds`] for the same interval and work: the exact bound
    /// on `side` (0: the lower, u = 0; 1: the upper, u = 1) into `bounds` (its force and l_ce
    /// there), the force [`MuscleModel::dynamic_bounds`] gives to its integrator's tolerance.
    /// By default the dynamic bounds themselves (both).
    fn exact_bound(
        &self,
        interval: &Interval,
        side: usize,
        bounds: &mut ForceBounds,
        work: &mut Self::Work,
        counters: &mut MuscleCounters,
    ) -> Result<()> {
        let _ = side;
        *bounds = self.dynamic_bounds(interval, work, counters)?;
        Ok(())
    }

    /// After [`MuscleModel::estimate_bounds`] (and any [`MuscleModel::exact_bound`]) for the
    /// same interval and work: inverts `force` as [`MuscleModel::invert`] does, where `bounds`
    /// is exact only on the sides `known` marks. F rises with the active state, so a force
    /// whose active state lies in the exact range needs no bound; a search that meets an end
    /// of the range computes that end's exact bound (into `bounds`, marked in `known`), and
    /// returns `Ok(None)` when the force lies beyond it: the load sharing must be solved again
    /// with it. A force on a known bound takes that bound's states without a search. By
    /// default the dynamic bounds (both), then [`MuscleModel::invert`].
    #[allow(clippy::too_many_arguments)]
    fn invert_unbounded(
        &self,
        interval: &Interval,
        bounds: &mut ForceBounds,
        known: &mut [bool; 2],
        force: f64,
        work: &mut Self::Work,
        counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<Option<InverseStep>> {
        if known != &[true, true] {
            *bounds = self.dynamic_bounds(interval, work, counters)?;
            *known = [true, true];
        }
        let snap = BOUND_SNAP + BOUND_SNAP_RELATIVE * (bounds.upper - bounds.lower).max(0.0);
        if force < bounds.lower - snap || force > bounds.upper + snap {
            return Ok(None);
        }
        self.invert(interval, bounds, force, work, counters, next).map(Some)
    }

    /// One step of the discrete analogue forward over `interval` with the input
    /// u_{i - input lag}: writes the next history into `next`, returns the force F_i (N).
    fn discrete_step(
        &self,
        interval: &Interval,
        input: f64,
        work: &mut Self::Work,
        counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<f64>;
}
