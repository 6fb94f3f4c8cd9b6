//! Muscle dynamics: the continuous model, its discrete analogue, the stage-by-stage inverse and
//! the dynamic force bounds.
//!
//! The seam is [`MuscleDynamics`]: one muscle, three states ([`MuscleState`]: neural excitation
//! E, active state A, contractile length l_ce) driven by the neural input u in [0, 1] and the
//! musculotendon length l_m(t). The paper's Winters-Stark muscle is [`WintersStarkMuscle`], built
//! from swappable pieces: a [`ForceVelocity`] relation, a [`SeriesElastic`] and an optional
//! [`ParallelElastic`] element.

mod contraction;
mod elastic;
mod force_velocity;
mod root;
mod winters_stark;

pub use contraction::ContractionStep;
pub use elastic::{ExponentialParallelElastic, ExponentialSeriesElastic, ParallelElastic, SeriesElastic};
pub use force_velocity::{ForceVelocity, TangentForceVelocity};
pub use winters_stark::{ActivationDynamics, WintersStarkMuscle};

use std::fmt;

use crate::integrate::{KuttaMerson, Tolerances};
use crate::Result;

/// The three states of a Hill-type muscle with two first-order activation systems.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MuscleState {
    /// Neural excitation E (-), in [0, 1].
    pub excitation: f64,
    /// Active state A (-), in [0, 1].
    pub active_state: f64,
    /// Length of the contractile element l_ce (m).
    pub contractile_length: f64,
}

/// One sample interval [t_{i-1}, t_i] of one muscle in the discrete analogue: what is known
/// before the force F_i is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// The states known from earlier samples: E_{i-3}, A_{i-2} and l_ce,{i-1}.
    pub history: MuscleState,
    /// Musculotendon length l_m at t_{i-1} and at t_i (m), linear in between.
    pub lengths: [f64; 2],
    /// DT = t_i - t_{i-1} (s).
    pub dt: f64,
}

/// The dynamic bounds of one muscle's force at one sample, with the states that reach them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForceBounds {
    /// Lowest reachable force F_lb (N), with u = 0.
    pub lower: f64,
    /// Highest reachable force F_ub (N), with u = 1.
    pub upper: f64,
    /// States at the lower bound: E and A of the previous samples, l_ce at this sample.
    pub lower_state: BoundState,
    /// States at the upper bound.
    pub upper_state: BoundState,
}

impl ForceBounds {
    /// The inverse step of a force within `snap` (N) of a bound: that bound's states, no search.
    pub fn step_on_bound(&self, force: f64, snap: f64) -> Option<InverseStep> {
        let state = if force <= self.lower + snap {
            &self.lower_state
        } else if force >= self.upper - snap {
            &self.upper_state
        } else {
            return None;
        };
        Some(InverseStep {
            input: state.input,
            excitation: state.excitation,
            active_state: state.active_state,
            contractile_length: state.contractile_length,
            iterations: 0,
        })
    }
}

/// The states that put a muscle on one of its bounds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BoundState {
    /// Neural input u_{i-3} (-): 0 at the lower bound, 1 at the upper.
    pub input: f64,
    /// E_{i-2} (-).
    pub excitation: f64,
    /// A_{i-1} (-).
    pub active_state: f64,
    /// l_ce,i (m).
    pub contractile_length: f64,
}

/// The result of inverting one chosen force at sample i (the three stages of the paper).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseStep {
    /// Neural input u_{i-3} (-).
    pub input: f64,
    /// Neural excitation E_{i-2} (-).
    pub excitation: f64,
    /// Active state A_{i-1} (-), held over [t_{i-1}, t_i].
    pub active_state: f64,
    /// Contractile length l_ce,i (m).
    pub contractile_length: f64,
    /// CE/SE simulations of the active-state search (0 when the force sat on a bound).
    pub iterations: usize,
}

/// Per-muscle work memory of a solve: the integrator and the counters.
#[derive(Debug, Clone)]
pub struct MuscleWork {
    /// The CE/SE integrator.
    pub integrator: KuttaMerson,
    /// The integration grid of the current interval (s from its start; the last is DT).
    pub grid: Vec<f64>,
    grid_other: Vec<f64>,
    /// CE/SE simulations run so far (bounds and search).
    pub simulations: u64,
    /// Active-state search iterations so far.
    pub search_iterations: u64,
    /// Active-state searches so far (forces strictly between their bounds).
    pub searches: u64,
    /// Largest number of iterations one search needed.
    pub max_search_iterations: usize,
}

impl MuscleWork {
    /// Work memory with the CE/SE integrator at the tolerances the inverse needs.
    pub fn new() -> Self {
        Self {
            integrator: KuttaMerson::new(
                1,
                Tolerances {
                    abs_tol: 1e-9,
                    rel_tol: 1e-9,
                    min_step: 1e-12,
                    max_steps: 200_000,
                },
            ),
            grid: Vec::with_capacity(64),
            grid_other: Vec::with_capacity(64),
            simulations: 0,
            search_iterations: 0,
            searches: 0,
            max_search_iterations: 0,
        }
    }
}

impl Default for MuscleWork {
    fn default() -> Self {
        Self::new()
    }
}

/// One muscle's dynamics, forward and inverse: what the inverse method and the forward
/// simulation need from a muscle model.
///
/// Time stepping of the discrete analogue: at sample i the states known from earlier samples are
/// the `history` E_{i-3}, A_{i-2} and l_ce,{i-1}; the force F_i is reached through A_{i-1}
/// (held over [t_{i-1}, t_i]), E_{i-2} and u_{i-3}.
pub trait MuscleDynamics: Send + Sync + fmt::Debug {
    /// Maximal isometric force Fmax (N).
    fn max_isometric_force(&self) -> f64;

    /// Continuous model: the time derivatives of the states at input `input` and musculotendon
    /// length `length` (m).
    fn derivatives(&self, input: f64, length: f64, state: &MuscleState) -> MuscleState;

    /// Musculotendon force F (N) at length `length` (m) in state `state`.
    fn force(&self, length: f64, state: &MuscleState) -> f64;

    /// The stationary isometric state with u = E = A = `activation` at length `length` (m).
    fn stationary_state(&self, activation: f64, length: f64) -> MuscleState;

    /// The activation a of the stationary isometric state that holds `force` (N) at `length`.
    fn stationary_activation(&self, force: f64, length: f64) -> f64;

    /// Dynamic bounds of F_i over `interval`.
    fn dynamic_bounds(&self, interval: &Interval, work: &mut MuscleWork) -> Result<ForceBounds>;

    /// Inverts a chosen force F_i within `bounds` (the result of [`MuscleDynamics::dynamic_bounds`]
    /// for the same interval and work, just before) into the states and the input.
    fn invert(
        &self,
        interval: &Interval,
        bounds: &ForceBounds,
        force: f64,
        work: &mut MuscleWork,
    ) -> Result<InverseStep>;

    /// Inverts a chosen force in one stage: the input u_{i-3} is iterated through all three
    /// systems at once (the alternative the paper rejects below DT = 10 ms).
    fn invert_one_stage(
        &self,
        interval: &Interval,
        bounds: &ForceBounds,
        force: f64,
        work: &mut MuscleWork,
    ) -> Result<InverseStep>;

    /// One step of the discrete analogue forward over `interval` with the input u_{i-3}: the next
    /// history (E_{i-2}, A_{i-1}, l_ce,i) and the force F_i (N).
    fn discrete_step(&self, interval: &Interval, input: f64, work: &mut MuscleWork) -> Result<(MuscleState, f64)>;
}
