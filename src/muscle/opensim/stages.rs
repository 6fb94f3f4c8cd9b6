//! The activation stages in front of a fibre and tendon ([`super::OpenSimMuscle`]): one
//! activation state (OpenSim's own activation dynamics, any [`ActivationStage`]) or the paper's
//! two, excitation E and active state A ([`ActivationDynamics`] with the paper's discrete
//! analogue). Each says its states and lags, its continuous model, its discrete step with the
//! input held and the step's inverse from the activation the fibre stage found.

use std::fmt;

use super::ActivationStage;
use crate::muscle::{ActivationDynamics, DiscreteAnalogue, StateInfo, StateLayout};
use crate::Result;

/// The most states a stage chain may have (the fibre length not counted).
pub const MAX_ACTIVATION_STATES: usize = 3;

/// One or more activation states driven by the input u in [0, 1], in front of a fibre: the last
/// state is the activation that drives the fibre, held over the fibre's interval.
pub trait ActivationStages: Send + Sync + fmt::Debug + Clone + 'static {
    /// The muscle's states: these stages' (the activation last, at lag 1), then
    /// `fiber_length` at lag 0; the input's lag and time. At most
    /// [`MAX_ACTIVATION_STATES`] activation states.
    fn layout(&self) -> &'static StateLayout;

    /// Continuous model: the stages' rates (1/s) at input `input` (-), written into
    /// `rates[..n]` for the stages' n states `state[..n]`.
    fn rates(&self, input: f64, state: &[f64], rates: &mut [f64]);

    /// Discrete step with `input` held over an interval of `dt` (s): the stages' next history
    /// from `history` (each state at sample i - 1 - lag), written into `next[..n]`.
    fn step(&self, history: &[f64], input: f64, dt: f64, next: &mut [f64]);

    /// The step's inverse: from `history` and the activation `activation` (-) the fibre stage
    /// found (the last state of the next history), the other next states into `next[..n]`
    /// (`activation` included) and the input (-).
    fn invert(&self, history: &[f64], activation: f64, dt: f64, next: &mut [f64]) -> Result<f64>;

    /// The paper's stage dynamics when the fibre's activation follows its continuous path over
    /// the fibre's interval (the path analogue, [`crate::muscle::ActiveStatePath`], through the
    /// searched activation at the interval's middle, from the history's E and A, the stages'
    /// first two states); `None` (the default): the activation is held over the interval.
    fn along_path(&self) -> Option<&ActivationDynamics> {
        None
    }

    /// The stationary state at constant input `activation` (-): every state equal to it.
    fn stationary(&self, activation: f64, state: &mut [f64]) {
        let n = self.layout().len() - 1;
        state[..n].fill(activation);
    }
}

/// OpenSim's one activation state at lag 1, the fibre length at lag 0; the input at lag 2,
/// held over its interval (0.5) and its activation over the next (another 0.5).
const ONE_STATE: StateLayout = StateLayout::new(
    &[
        StateInfo {
            name: "activation",
            lag: 1,
            unit: "-",
        },
        StateInfo {
            name: "fiber_length",
            lag: 0,
            unit: "m",
        },
    ],
    2,
    1.0,
);

/// The paper's chain: E at lag 2, A at lag 1, the fibre length at lag 0; the input three
/// samples behind the force, at t_k + 1.5 DT (the paper's muscle's layout).
const PAPER: StateLayout = StateLayout::new(
    &[
        StateInfo {
            name: "excitation",
            lag: 2,
            unit: "-",
        },
        StateInfo {
            name: "active_state",
            lag: 1,
            unit: "-",
        },
        StateInfo {
            name: "fiber_length",
            lag: 0,
            unit: "m",
        },
    ],
    3,
    1.5,
);

/// Any one-state activation: a at lag 1, its exact step for a held input and that step's
/// inverse.
impl<T: ActivationStage + Clone + 'static> ActivationStages for T {
    fn layout(&self) -> &'static StateLayout {
        &ONE_STATE
    }

    fn rates(&self, input: f64, state: &[f64], rates: &mut [f64]) {
        rates[0] = self.rate(input, state[0]);
    }

    fn step(&self, history: &[f64], input: f64, dt: f64, next: &mut [f64]) {
        next[0] = self.next(history[0], input, dt);
    }

    fn invert(&self, history: &[f64], activation: f64, dt: f64, next: &mut [f64]) -> Result<f64> {
        next[0] = activation;
        self.input_for(history[0], activation, dt)
    }
}

const E: usize = 0;
const A: usize = 1;

/// The paper's excitation and active-state stages (Table 1) with the paper's discrete analogue
/// ([`DiscreteAnalogue::Paper`]): E_{i-2} from E_{i-3} and u_{i-3}, A_{i-1} from A_{i-2} and
/// E_{i-2}, and A_{i-1} held as the fibre's activation over [t_{i-1}, t_i]. The fibre takes A
/// itself: `minimal_active_state` is not used (OpenSim's fibres keep their own lowest
/// activation, Schutte's is regular at a = 0 by its damping).
impl ActivationStages for ActivationDynamics {
    fn layout(&self) -> &'static StateLayout {
        &PAPER
    }

    fn rates(&self, input: f64, state: &[f64], rates: &mut [f64]) {
        paper_rates(self, input, state, rates);
    }

    fn step(&self, history: &[f64], input: f64, dt: f64, next: &mut [f64]) {
        analogue_step(self, DiscreteAnalogue::Paper, history, input, dt, next);
    }

    fn invert(&self, history: &[f64], activation: f64, dt: f64, next: &mut [f64]) -> Result<f64> {
        Ok(analogue_invert(
            self,
            DiscreteAnalogue::Paper,
            history,
            activation,
            dt,
            next,
        ))
    }
}

/// The paper's excitation and active-state stages with the switching discrete analogue
/// ([`DiscreteAnalogue::Switching`]): the same states, lags and continuous model as
/// [`ActivationDynamics`]'s stages, but the active-state step takes E linear over its interval
/// (through E_{i-2} at the middle, with the slope of the last two excitations) and uses T_act and
/// T_deact on either side of the E = A crossing located inside the interval. The fibre's stage is
/// unchanged (A held over its interval; [`PathActivation`] changes that stage).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwitchingActivation(pub ActivationDynamics);

impl ActivationStages for SwitchingActivation {
    fn layout(&self) -> &'static StateLayout {
        &PAPER
    }

    fn rates(&self, input: f64, state: &[f64], rates: &mut [f64]) {
        paper_rates(&self.0, input, state, rates);
    }

    fn step(&self, history: &[f64], input: f64, dt: f64, next: &mut [f64]) {
        analogue_step(&self.0, DiscreteAnalogue::Switching, history, input, dt, next);
    }

    fn invert(&self, history: &[f64], activation: f64, dt: f64, next: &mut [f64]) -> Result<f64> {
        Ok(analogue_invert(
            &self.0,
            DiscreteAnalogue::Switching,
            history,
            activation,
            dt,
            next,
        ))
    }
}

/// The paper's excitation and active-state stages with the path discrete analogue
/// ([`DiscreteAnalogue::Path`]): the paper's states, lags, steps and inverses, and the fibre's
/// activation along A's continuous path over [t_{i-1}, t_i] for the input held
/// ([`crate::muscle::ActiveStatePath`], A_{i-1} its value at the interval's middle) instead of
/// A_{i-1} held: exact for a held input between input changes, where holding A biases the
/// inverse's inputs (docs/validation.md, "Maximal effort: the diagnosis").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathActivation(pub ActivationDynamics);

impl ActivationStages for PathActivation {
    fn layout(&self) -> &'static StateLayout {
        &PAPER
    }

    fn rates(&self, input: f64, state: &[f64], rates: &mut [f64]) {
        paper_rates(&self.0, input, state, rates);
    }

    fn step(&self, history: &[f64], input: f64, dt: f64, next: &mut [f64]) {
        analogue_step(&self.0, DiscreteAnalogue::Path, history, input, dt, next);
    }

    fn invert(&self, history: &[f64], activation: f64, dt: f64, next: &mut [f64]) -> Result<f64> {
        Ok(analogue_invert(
            &self.0,
            DiscreteAnalogue::Path,
            history,
            activation,
            dt,
            next,
        ))
    }

    fn along_path(&self) -> Option<&ActivationDynamics> {
        Some(&self.0)
    }
}

/// The continuous excitation and active-state rates (1/s).
fn paper_rates(dynamics: &ActivationDynamics, input: f64, state: &[f64], rates: &mut [f64]) {
    rates[E] = dynamics.excitation_rate(input, state[E]);
    rates[A] = dynamics.active_state_rate(state[E], state[A]);
}

/// The excitation and active-state step of `analogue` with `input` held.
fn analogue_step(
    dynamics: &ActivationDynamics,
    analogue: DiscreteAnalogue,
    history: &[f64],
    input: f64,
    dt: f64,
    next: &mut [f64],
) {
    (next[E], next[A]) = analogue.step(dynamics, history[E], history[A], input, dt);
}

/// The step's inverse of `analogue`: the next excitation into `next`, with `activation`; returns
/// the input.
fn analogue_invert(
    dynamics: &ActivationDynamics,
    analogue: DiscreteAnalogue,
    history: &[f64],
    activation: f64,
    dt: f64,
    next: &mut [f64],
) -> f64 {
    let (excitation, input) = analogue.invert(dynamics, history[E], history[A], activation, dt);
    next[E] = excitation;
    next[A] = activation;
    input
}
