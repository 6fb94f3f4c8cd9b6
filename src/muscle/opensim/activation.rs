//! The activation dynamics of OpenSim's Thelen and Schutte muscles: one activation state driven
//! by the excitation u, continuous and as the discrete stage of the inverse method (the input
//! held over the interval, integrated exactly), with the stage's inverse.

use std::fmt;

use crate::muscle::increasing_root;
use crate::muscle::FirstOrderActivation;
use crate::Result;

/// One activation state a driven by the input u in [0, 1].
pub trait ActivationStage: Send + Sync + fmt::Debug {
    /// da/dt (1/s) at input `input` (-) and activation `activation` (-).
    fn rate(&self, input: f64, activation: f64) -> f64;

    /// The activation after `dt` (s) from `activation` with `input` held (-): the exact solution
    /// of the continuous model for a constant input.
    fn next(&self, activation: f64, input: f64, dt: f64) -> f64;

    /// The input held over `dt` that takes `activation` to `next` (-): the inverse of
    /// [`ActivationStage::next`], by default found by a bracketed secant search over u in
    /// [0, 1] (the step is increasing in u); `next` must lie between the steps of u = 0 and 1.
    fn input_for(&self, activation: f64, next: f64, dt: f64) -> Result<f64> {
        search_input(|u| self.next(activation, u, dt), next, 0.0)
    }
}

/// The input in [`lowest`, 1] whose step `step(u)` (increasing in u) reaches `next`: a bracketed
/// secant search; the ends for a `next` beyond their steps.
fn search_input(step: impl Fn(f64) -> f64, next: f64, lowest: f64) -> Result<f64> {
    let (lo, hi) = (step(lowest), step(1.0));
    if next <= lo {
        return Ok(lowest);
    }
    if next >= hi {
        return Ok(1.0);
    }
    increasing_root(|u| Ok((step(u), ())), next, (lowest, lo), (1.0, hi), 1e-14, 100).map(|(u, _, _)| u)
}

/// `Thelen2003Muscle`'s activation (`MuscleFirstOrderActivationDynamicModel`):
/// `da/dt = (u - a) / tau` with `tau = tau_act (0.5 + 1.5 a)` while u > a and
/// `tau = tau_deact / (0.5 + 1.5 a)` otherwise, a and u held in [a_min, 1].
///
/// Over an interval with u held both are solved exactly: decay in closed form
/// (`r = (0.5 + 1.5 a) / (a - u)` grows as `exp((0.5 + 1.5 u) t / tau_deact)`), rise from its
/// time `t(a1) = tau_act (-1.5 (a1 - a0) + (0.5 + 1.5 u) ln((u - a0) / (u - a1)))` by Newton's
/// method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThelenActivation {
    /// tau_act (s), `activation_time_constant`.
    pub activation_time_constant: f64,
    /// tau_deact (s), `deactivation_time_constant`.
    pub deactivation_time_constant: f64,
    /// a_min (-), `minimum_activation`.
    pub minimum_activation: f64,
}

impl ThelenActivation {
    fn clamp(&self, x: f64) -> f64 {
        x.clamp(self.minimum_activation, 1.0)
    }

    /// The time (s) a rise from `a0` to `a1` takes with input `u` > a1.
    fn rise_time(&self, a0: f64, a1: f64, u: f64) -> f64 {
        self.activation_time_constant * (-1.5 * (a1 - a0) + (0.5 + 1.5 * u) * ((u - a0) / (u - a1)).ln())
    }
}

impl ActivationStage for ThelenActivation {
    fn rate(&self, input: f64, activation: f64) -> f64 {
        let (a, input) = (self.clamp(activation), self.clamp(input));
        let tau = if input > a {
            self.activation_time_constant * (0.5 + 1.5 * a)
        } else {
            self.deactivation_time_constant / (0.5 + 1.5 * a)
        };
        (input - a) / tau
    }

    fn next(&self, activation: f64, input: f64, dt: f64) -> f64 {
        let (a0, u) = (self.clamp(activation), self.clamp(input));
        if u == a0 || dt <= 0.0 {
            return a0;
        }
        if u < a0 {
            let r0 = (0.5 + 1.5 * a0) / (a0 - u);
            let r1 = r0 * ((0.5 + 1.5 * u) * dt / self.deactivation_time_constant).exp();
            return ((0.5 + r1 * u) / (r1 - 1.5)).clamp(u, a0);
        }
        // rise: t(a1) = dt, t increasing from 0 at a0 to infinity at u; Newton from the step of
        // the time constant at a0, kept inside the bracket by bisection
        let (mut lo, mut hi) = (a0, u);
        let tau0 = self.activation_time_constant * (0.5 + 1.5 * a0);
        let mut a1 = u + (a0 - u) * (-dt / tau0).exp();
        for _ in 0..100 {
            let r = self.rise_time(a0, a1, u) - dt;
            if r > 0.0 {
                hi = a1;
            } else {
                lo = a1;
            }
            // dt/da1 = tau_act (0.5 + 1.5 a1) / (u - a1)
            let slope = self.activation_time_constant * (0.5 + 1.5 * a1) / (u - a1);
            let mut step = a1 - r / slope;
            if !(step > lo && step < hi) {
                step = 0.5 * (lo + hi);
            }
            if (step - a1).abs() <= 1e-16 * a1.abs().max(1.0) || hi - lo <= f64::EPSILON * hi {
                return step;
            }
            a1 = step;
        }
        a1
    }

    /// The input in [a_min, 1] (an input below a_min acts as a_min).
    fn input_for(&self, activation: f64, next: f64, dt: f64) -> Result<f64> {
        search_input(|u| self.next(activation, u, dt), next, self.minimum_activation)
    }
}

/// `Schutte1993Muscle_Deprecated`'s activation: in the time unit `time_scale` T,
/// `da/dt = (u - a)(c1 u + c2) / T` while u >= a and `(u - a) c2 / T` while u < a: for a held
/// input a first-order system with a constant rate, solved exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SchutteActivation {
    /// c1 (-), `activation1`.
    pub activation1: f64,
    /// c2 (-), `activation2`.
    pub activation2: f64,
    /// T (s), `time_scale`.
    pub time_scale: f64,
}

impl SchutteActivation {
    fn speed(&self, input: f64, rising: bool) -> f64 {
        if rising {
            (self.activation1 * input + self.activation2) / self.time_scale
        } else {
            self.activation2 / self.time_scale
        }
    }
}

impl ActivationStage for SchutteActivation {
    fn rate(&self, input: f64, activation: f64) -> f64 {
        (input - activation) * self.speed(input, input >= activation)
    }

    fn next(&self, activation: f64, input: f64, dt: f64) -> f64 {
        let k = self.speed(input, input >= activation);
        input + (activation - input) * (-k * dt).exp()
    }

    fn input_for(&self, activation: f64, next: f64, dt: f64) -> Result<f64> {
        if next < activation {
            // decay at the constant c2 / T: u = (a1 - a0 e) / (1 - e)
            let e = (-self.speed(0.0, false) * dt).exp();
            return Ok((next - activation * e) / (1.0 - e));
        }
        let (lo, hi) = (activation, self.next(activation, 1.0, dt));
        if next >= hi {
            return Ok(1.0);
        }
        if next <= lo {
            return Ok(activation);
        }
        increasing_root(
            |u| Ok((self.next(activation, u, dt), ())),
            next,
            (activation, lo),
            (1.0, hi),
            1e-14,
            100,
        )
        .map(|(u, _, _)| u)
    }
}

/// `Thelen2003Muscle_Deprecated`'s activation: constant time constants, exact for a held input.
impl ActivationStage for FirstOrderActivation {
    fn rate(&self, input: f64, activation: f64) -> f64 {
        FirstOrderActivation::rate(self, input, activation)
    }

    fn next(&self, activation: f64, input: f64, dt: f64) -> f64 {
        FirstOrderActivation::next(self, activation, input, dt)
    }

    fn input_for(&self, activation: f64, next: f64, dt: f64) -> Result<f64> {
        Ok(FirstOrderActivation::input_for(self, activation, next, dt))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::{KuttaMerson, Tolerances};

    fn exact_by_integration(stage: &dyn ActivationStage, a: f64, u: f64, dt: f64) -> f64 {
        let mut km = KuttaMerson::new(
            1,
            Tolerances {
                abs_tol: 1e-14,
                rel_tol: 1e-14,
                min_step: 1e-16,
                max_steps: 1_000_000,
            },
        );
        let mut y = [a];
        km.integrate(|_, y, d| d[0] = stage.rate(u, y[0]), 0.0, dt, &mut y, dt / 100.0)
            .unwrap();
        y[0]
    }

    #[test]
    fn each_discrete_step_solves_its_ode_exactly_and_inverts() {
        let thelen = ThelenActivation {
            activation_time_constant: 0.015,
            deactivation_time_constant: 0.05,
            minimum_activation: 0.01,
        };
        let schutte = SchutteActivation {
            activation1: 50.75286,
            activation2: 18.69159,
            time_scale: 0.1,
        };
        let deprecated = FirstOrderActivation {
            activation_time: 0.01,
            deactivation_time: 0.04,
            minimal_activation: 0.0,
        };
        let stages: [&dyn ActivationStage; 3] = [&thelen, &schutte, &deprecated];
        for stage in stages {
            for &(a, u) in &[(0.01, 1.0), (0.2, 0.6), (0.9, 0.05), (0.5, 0.5), (1.0, 0.01)] {
                for dt in [0.001, 0.01, 0.05] {
                    let next = stage.next(a, u, dt);
                    let reference = exact_by_integration(stage, a, u, dt);
                    assert!(
                        (next - reference).abs() < 1e-10,
                        "{stage:?} a {a} u {u} dt {dt}: {next} vs {reference}"
                    );
                    if (next - a).abs() > 1e-9 {
                        let back = stage.input_for(a, next, dt).unwrap();
                        assert!((back - u).abs() < 1e-10, "{stage:?} a {a} u {u} dt {dt}: {back}");
                    }
                }
            }
        }
    }
}
