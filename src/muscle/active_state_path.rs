//! The CE/SE stage along the active state's path: A(t) over the interval as the continuous
//! model has it for a held input, instead of A held constant.
//!
//! In the paper's discrete analogue the state A_{i-1} is held over the CE/SE interval
//! [t_{i-1}, t_i]. For a held input the excitation and active-state stages are exact when
//! A_{i-1} is read as the continuous A at the interval's middle (checked in tests/dt_study.rs:
//! from the continuous A at the middles they return a constant input to 1e-11). The CE/SE
//! stage is not: the CE velocity is not linear in A, and the CE/SE relaxation weighs the end of
//! the interval more, so the A that, held, reaches the continuous l_ce,i lies above the middle A
//! while A rises and below it while A falls (by 1e-4 at DT = 1 ms in a fast rise). The inverse
//! turns that into a persistent input bias (+1.2e-3 at u = 0.9, -1e-5 at u = 0 in the decay),
//! which at u = 1 or u = 0 is past a bound: the maximal-effort infeasibility.
//!
//! Here, for the searched A_{i-1} = `a` (the A at the middle of [t_{i-1}, t_i]), the stage
//! inverses of the paper's analogue give E_{i-2} and the input u_{i-3}; over the interval the
//! input is taken as held at u_{i-3} (the next input is not known yet), so
//!
//! E(s) = u + (E_m - u) exp(-s / T_ne),  E_m = u + (E_{i-2} - u) exp(-DT / (2 T_ne)),
//! A(s) = u + g exp(-s / T_ne) + (a - u - g) exp(-s / T_a),  g = (E_m - u) T_ne / (T_ne - T_a),
//!
//! with s the time from the interval's middle and T_a = T_act while E_m > a, else T_deact (a
//! switch inside the interval is not located). A(0) = a, so the state keeps its meaning; the
//! search over `a` replaces the search over the held A, and the bounds are the simulations of
//! a at u = 0 and 1, as before.
//!
//! The CE/SE simulation ([`ContractionStep`]) integrates over [0, DT] with the musculotendon
//! length linear in time; [`AlongPath`] reuses it unchanged by passing the time as the "length"
//! (lengths [0, DT]) and mapping it back to the real length and to A(t).

use std::cell::Cell;

use super::contraction::{ContractileElement, ContractionStep};
use super::ActivationDynamics;

/// A(t) over one CE/SE interval for one searched middle value: the coefficients of
/// A(s) = u + g exp(-s / T_ne) + c exp(-s / T_a) (s from the middle, s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveStatePath {
    middle: f64,
    input: f64,
    excitation_part: f64,
    own_part: f64,
    excitation_time: f64,
    active_time: f64,
    /// True when T_ne = T_a: A(s) = u + (c + g s / T_a) exp(-s / T_a).
    degenerate: bool,
    half: f64,
}

impl ActiveStatePath {
    /// The path through A = `middle` (-) at the middle of an interval of `dt` (s), with the
    /// history E_{i-3} = `excitation` and A_{i-2} = `active_state` (the paper's stages).
    pub fn new(dynamics: &ActivationDynamics, excitation: f64, active_state: f64, middle: f64, dt: f64) -> Self {
        let next_excitation = dynamics.excitation_for(active_state, middle, dt);
        let input = dynamics.input_for(excitation, next_excitation, dt);
        let tn = dynamics.excitation_time;
        let at_middle = input + (next_excitation - input) * (-0.5 * dt / tn).exp();
        let ta = if at_middle > middle {
            dynamics.activation_time
        } else {
            dynamics.deactivation_time
        };
        let degenerate = (tn - ta).abs() <= 1e-9 * tn;
        let excitation_part = if degenerate {
            at_middle - input
        } else {
            (at_middle - input) * tn / (tn - ta)
        };
        let own_part = if degenerate {
            middle - input
        } else {
            middle - input - excitation_part
        };
        Self {
            middle,
            input,
            excitation_part,
            own_part,
            excitation_time: tn,
            active_time: ta,
            degenerate,
            half: 0.5 * dt,
        }
    }

    /// A (-) at `t` (s) from the interval's start.
    pub fn at(&self, t: f64) -> f64 {
        let s = t - self.half;
        if s == 0.0 {
            return self.middle;
        }
        let own = (-s / self.active_time).exp();
        if self.degenerate {
            return self.input + (self.own_part + self.excitation_part * s / self.active_time) * own;
        }
        self.input + self.excitation_part * (-s / self.excitation_time).exp() + self.own_part * own
    }

    /// dA/dt (1/s) at `t` (s) from the interval's start.
    pub fn rate(&self, t: f64) -> f64 {
        let s = t - self.half;
        let own = (-s / self.active_time).exp();
        if self.degenerate {
            let ta = self.active_time;
            return (self.excitation_part / ta - (self.own_part + self.excitation_part * s / ta) / ta) * own;
        }
        -self.excitation_part / self.excitation_time * (-s / self.excitation_time).exp()
            - self.own_part / self.active_time * own
    }
}

/// A contractile element seen by [`ContractionStep`] with the time as its "length": the
/// active-state argument is the searched middle A, and A(t) follows [`ActiveStatePath`].
pub struct AlongPath<'a, C: ContractileElement + ?Sized> {
    element: &'a C,
    dynamics: &'a ActivationDynamics,
    /// E_{i-3} and A_{i-2} (-).
    history: [f64; 2],
    /// l_m at the interval's start and end (m).
    lengths: [f64; 2],
    dt: f64,
    last: Cell<Option<ActiveStatePath>>,
}

impl<'a, C: ContractileElement + ?Sized> AlongPath<'a, C> {
    /// The element over `step` (its real lengths) with the history E_{i-3} = `excitation` and
    /// A_{i-2} = `active_state`; returns it with the step to simulate (lengths [0, DT]).
    pub fn new(
        element: &'a C,
        dynamics: &'a ActivationDynamics,
        excitation: f64,
        active_state: f64,
        step: ContractionStep,
    ) -> (Self, ContractionStep) {
        (
            Self {
                element,
                dynamics,
                history: [excitation, active_state],
                lengths: step.lengths,
                dt: step.dt,
                last: Cell::new(None),
            },
            ContractionStep {
                lengths: [0.0, step.dt],
                ..step
            },
        )
    }

    fn path(&self, middle: f64) -> ActiveStatePath {
        match self.last.get() {
            Some(p) if p.middle.to_bits() == middle.to_bits() => p,
            _ => {
                let p = ActiveStatePath::new(self.dynamics, self.history[0], self.history[1], middle, self.dt);
                self.last.set(Some(p));
                p
            }
        }
    }

    fn length(&self, t: f64) -> f64 {
        let [l0, l1] = self.lengths;
        l0 + (l1 - l0) * (t / self.dt)
    }
}

impl<C: ContractileElement + ?Sized> ContractileElement for AlongPath<'_, C> {
    fn contractile_velocity(&self, active_state: f64, time: f64, contractile_length: f64) -> f64 {
        let a = self.path(active_state).at(time);
        self.element
            .contractile_velocity(a, self.length(time), contractile_length)
    }

    fn force_at(&self, time: f64, contractile_length: f64) -> f64 {
        self.element.force_at(self.length(time), contractile_length)
    }

    fn contractile_velocity_linearised(&self, active_state: f64, time: f64, contractile_length: f64) -> [f64; 3] {
        let path = self.path(active_state);
        let (a, length) = (path.at(time), self.length(time));
        let [v, by_contractile, by_length] =
            self.element
                .contractile_velocity_linearised(a, length, contractile_length);
        // d/dt along the path: the length's rate and A's
        let h = 1e-7;
        let by_active = (self.element.contractile_velocity(a + h, length, contractile_length)
            - self.element.contractile_velocity(a - h, length, contractile_length))
            / (2.0 * h);
        let rate = (self.lengths[1] - self.lengths[0]) / self.dt;
        [v, by_contractile, by_length * rate + by_active * path.rate(time)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> ActivationDynamics {
        ActivationDynamics::happee1994()
    }

    /// The path solves dA/dt = (E - A) / T_a with E(t) the excitation of the held input, and
    /// passes through the searched A at the middle.
    #[test]
    fn the_path_is_the_continuous_active_state_of_a_held_input() {
        for dynamics in [
            paper(),
            ActivationDynamics {
                activation_time: 0.040,
                ..paper()
            },
        ] {
            let dt = 2e-3;
            for &(e, a, middle) in &[(0.3, 0.1, 0.13), (0.6, 0.7, 0.69), (0.0, 0.0, 0.0), (0.9, 0.2, 0.3)] {
                let path = ActiveStatePath::new(&dynamics, e, a, middle, dt);
                assert!((path.at(0.5 * dt) - middle).abs() < 1e-15);
                let next = dynamics.excitation_for(a, middle, dt);
                let u = dynamics.input_for(e, next, dt);
                let em = u + (next - u) * (-0.5 * dt / dynamics.excitation_time).exp();
                for k in 0..=8 {
                    let t = k as f64 * dt / 8.0;
                    let s = t - 0.5 * dt;
                    let excitation = u + (em - u) * (-s / dynamics.excitation_time).exp();
                    let h = 1e-7;
                    let numeric = (path.at(t + h) - path.at(t - h)) / (2.0 * h);
                    assert!(
                        (numeric - path.rate(t)).abs() < 1e-6 * (1.0 + numeric.abs()),
                        "rate at {t}"
                    );
                    let tau = if em > middle {
                        dynamics.activation_time
                    } else {
                        dynamics.deactivation_time
                    };
                    let ode = (excitation - path.at(t)) / tau;
                    assert!(
                        (ode - path.rate(t)).abs() < 1e-6 * (1.0 + ode.abs()),
                        "{e} {a} {middle} at {t}: {ode} vs {}",
                        path.rate(t)
                    );
                }
            }
        }
    }
}
