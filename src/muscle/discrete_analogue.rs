//! Which discrete analogue of the muscle the inverse method inverts: the paper's (Table 1,
//! right column), the one that follows the continuous model through the E = A switch, or the one
//! whose CE/SE stage follows the active state's path.

use serde::{Deserialize, Serialize};

use super::activation::DiscreteCoefficients;
use super::ActivationDynamics;

/// The discrete analogue of the excitation, active-state and CE/SE stages.
///
/// All share the excitation stage E_i = E_{i-1} + (u_{i-1} - E_{i-1}) c_ne (the input held over
/// the interval, exact for the linear equation) and the meaning of each state, so the lags, the
/// bounds (u = 0 and 1) and the input time t_k + 1.5 DT are the same. `Switching` differs in the
/// active-state stage, `Path` in the CE/SE stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DiscreteAnalogue {
    /// The paper's: E held over the interval, one time constant chosen by the sign of E - A at
    /// its start. The default: the switching and path analogues' round trips are worse on some
    /// movements (docs/validation.md).
    #[default]
    Paper,
    /// E linear over the interval (through the interval's excitation at its middle, with the
    /// slope of the last two excitations), the E = A crossing located inside it and T_act and T_deact used on their
    /// sides, solved exactly ([`ActivationDynamics::next_active_state_through_switch`]).
    Switching,
    /// The paper's excitation and active-state stages, and the CE/SE stage along the active
    /// state's continuous path over its interval for the input held
    /// ([`super::ActiveStatePath`]) instead of A held: exact for a held input between input
    /// changes, so the inverse's inputs carry no bias there (docs/validation.md).
    Path,
}

/// Every analogue, in the order of the tables (examples/10_small_time_steps.rs).
pub const ANALOGUES: [DiscreteAnalogue; 3] = [
    DiscreteAnalogue::Paper,
    DiscreteAnalogue::Switching,
    DiscreteAnalogue::Path,
];

impl DiscreteAnalogue {
    /// Its name in a model file and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Switching => "switching",
            Self::Path => "path",
        }
    }

    /// `paper`, `switching` or `path`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "paper" => Some(Self::Paper),
            "switching" => Some(Self::Switching),
            "path" => Some(Self::Path),
            _ => None,
        }
    }

    /// The two stages forward: (E_{k+1}, A_{k+1}) (-) from the history E_k = `excitation`,
    /// A_k = `active_state` and the input u_k = `input` held over an interval of `dt` (s).
    pub fn step(
        self,
        dynamics: &ActivationDynamics,
        excitation: f64,
        active_state: f64,
        input: f64,
        dt: f64,
    ) -> (f64, f64) {
        let next = dynamics.next_excitation(excitation, input, dt);
        let active = match self {
            Self::Paper | Self::Path => dynamics.next_active_state(active_state, next, dt),
            Self::Switching => dynamics.next_active_state_through_switch(active_state, excitation, next, dt),
        };
        (next, active)
    }

    /// [`DiscreteAnalogue::step`] with the interval's coefficients computed once (`kept`,
    /// [`ActivationDynamics::coefficients_kept`]): the same bits.
    pub fn step_kept(
        self,
        dynamics: &ActivationDynamics,
        excitation: f64,
        active_state: f64,
        input: f64,
        dt: f64,
        kept: &mut Option<DiscreteCoefficients>,
    ) -> (f64, f64) {
        if self == Self::Switching {
            return self.step(dynamics, excitation, active_state, input, dt);
        }
        let c = dynamics.coefficients_kept(dt, kept);
        let next = c.next_excitation(excitation, input);
        (next, c.next_active_state(active_state, next))
    }

    /// [`DiscreteAnalogue::invert`] with the interval's coefficients computed once: the same
    /// bits.
    pub fn invert_kept(
        self,
        dynamics: &ActivationDynamics,
        excitation: f64,
        active_state: f64,
        next_active_state: f64,
        dt: f64,
        kept: &mut Option<DiscreteCoefficients>,
    ) -> (f64, f64) {
        if self == Self::Switching {
            return self.invert(dynamics, excitation, active_state, next_active_state, dt);
        }
        let c = dynamics.coefficients_kept(dt, kept);
        let next = c.excitation_for(active_state, next_active_state);
        (next, c.input_for(excitation, next))
    }

    /// The two stages inverted: (E_{k+1}, u_k) (-) from the history E_k = `excitation`,
    /// A_k = `active_state` and the active state A_{k+1} = `next_active_state` the CE/SE stage
    /// found.
    pub fn invert(
        self,
        dynamics: &ActivationDynamics,
        excitation: f64,
        active_state: f64,
        next_active_state: f64,
        dt: f64,
    ) -> (f64, f64) {
        let next = match self {
            Self::Paper | Self::Path => dynamics.excitation_for(active_state, next_active_state, dt),
            Self::Switching => dynamics.excitation_through_switch(active_state, next_active_state, excitation, dt),
        };
        (next, dynamics.input_for(excitation, next, dt))
    }
}
