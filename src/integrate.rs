//! Adaptive embedded Runge-Kutta integration (Kutta-Merson, as in the paper).
//!
//! Kutta-Merson is a five-stage, fourth-order method with an embedded error estimate
//! `(2 k1 - 9 k3 + 8 k4 - k5) / 30`. The step size is chosen so that the estimate stays below
//! `abs_tol + rel_tol |y|` in every component (the usual safety factor 0.9 and growth limits).
//! The muscle's CE/SE equation is stiff at rest (time constant ~0.6 ms), so a fixed step of
//! 2 ms diverges; the adaptive step follows the stiffness. The right-hand sides this crate
//! integrates are continuous (the active-state time constant switches where E = A, where
//! dA/dt = 0 from both sides), so no event location and no hysteresis are needed: the error
//! control sees at most a kink and shortens the step there.

use crate::{Error, Result};

/// Tolerances and limits of the adaptive integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Absolute error per step, in the units of each state.
    pub abs_tol: f64,
    /// Relative error per step.
    pub rel_tol: f64,
    /// Smallest step allowed before the integration gives up (s).
    pub min_step: f64,
    /// Most steps allowed for one call.
    pub max_steps: usize,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self {
            abs_tol: 1e-10,
            rel_tol: 1e-10,
            min_step: 1e-12,
            max_steps: 1_000_000,
        }
    }
}

/// Statistics of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Steps {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
}

/// Kutta-Merson integrator with its work memory (sized once for `n` states).
#[derive(Debug, Clone)]
pub struct KuttaMerson {
    tol: Tolerances,
    k: [Vec<f64>; 5],
    stage: Vec<f64>,
    next: Vec<f64>,
    /// The step the last call would have taken next (s); used as the first try of the next call.
    pub last_step: f64,
}

impl KuttaMerson {
    /// An integrator for `n` states with tolerances `tol`.
    pub fn new(n: usize, tol: Tolerances) -> Self {
        Self {
            tol,
            k: std::array::from_fn(|_| vec![0.0; n]),
            stage: vec![0.0; n],
            next: vec![0.0; n],
            last_step: 0.0,
        }
    }

    /// The tolerances in use.
    pub fn tolerances(&self) -> Tolerances {
        self.tol
    }

    /// Integrates `dy/dt = f(t, y)` from `t0` to `t1` in place, starting with step `h0`
    /// (0: a guess from the interval). `f(t, y, dy)` writes the derivative into `dy`.
    pub fn integrate<F>(&mut self, f: F, t0: f64, t1: f64, y: &mut [f64], h0: f64) -> Result<Steps>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        self.adaptive(f, t0, t1, y, h0, None)
    }

    /// As [`KuttaMerson::integrate`], and appends the end time of every accepted step to
    /// `points` (the last is `t1`): a grid that [`KuttaMerson::integrate_on_grid`] can replay.
    pub fn integrate_recording<F>(
        &mut self,
        f: F,
        t0: f64,
        t1: f64,
        y: &mut [f64],
        h0: f64,
        points: &mut Vec<f64>,
    ) -> Result<Steps>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        self.adaptive(f, t0, t1, y, h0, Some(points))
    }

    /// Integrates with fixed steps from `t0` through the increasing times `points` (the last is
    /// the end): no error control, so the result is a smooth function of the initial state and
    /// of any parameter of `f` — what a root finder on top of the integration needs. Replaying
    /// the grid that [`KuttaMerson::integrate_recording`] recorded for the same `f` gives the same
    /// bits. Returns the largest error estimate over the tolerance (<= 1: the grid was fine
    /// enough for this `f` too).
    pub fn integrate_on_grid<F>(&mut self, mut f: F, t0: f64, points: &[f64], y: &mut [f64]) -> Result<f64>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        let mut t = t0;
        let mut worst: f64 = 0.0;
        for &p in points {
            f(t, y, &mut self.k[0]);
            worst = worst.max(self.step(&mut f, t, p - t, y));
            y.copy_from_slice(&self.next);
            t = p;
        }
        if y.iter().all(|v| v.is_finite()) {
            Ok(worst)
        } else {
            Err(Error::invalid(format!(
                "the integration on a fixed grid gave a non-finite state by t = {t:.6} s"
            )))
        }
    }

    /// One Kutta-Merson step of size `h` from (t, y) with k1 = f(t, y) already in `self.k[0]`;
    /// the result is left in `self.next`. Returns the error estimate over the tolerance.
    fn step<F>(&mut self, f: &mut F, t: f64, h: f64, y: &[f64]) -> f64
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        let n = y.len();
        let [k1, k2, k3, k4, k5] = &mut self.k;
        let stage = &mut self.stage;
        for i in 0..n {
            stage[i] = y[i] + h * k1[i] / 3.0;
        }
        f(t + h / 3.0, stage, k2);
        for i in 0..n {
            stage[i] = y[i] + h * (k1[i] + k2[i]) / 6.0;
        }
        f(t + h / 3.0, stage, k3);
        for i in 0..n {
            stage[i] = y[i] + h * (k1[i] + 3.0 * k3[i]) / 8.0;
        }
        f(t + h / 2.0, stage, k4);
        for i in 0..n {
            stage[i] = y[i] + h * (k1[i] - 3.0 * k3[i] + 4.0 * k4[i]) / 2.0;
        }
        f(t + h, stage, k5);
        let mut ratio: f64 = 0.0;
        let mut finite = true;
        for i in 0..n {
            self.next[i] = y[i] + h * (k1[i] + 4.0 * k4[i] + k5[i]) / 6.0;
            let err = h * (2.0 * k1[i] - 9.0 * k3[i] + 8.0 * k4[i] - k5[i]) / 30.0;
            let scale = self.tol.abs_tol + self.tol.rel_tol * y[i].abs().max(self.next[i].abs());
            // (f64::max ignores a NaN: a step that left the finite numbers is flagged apart)
            finite &= self.next[i].is_finite() && err.is_finite();
            ratio = ratio.max(err.abs() / scale);
        }
        if finite && ratio.is_finite() {
            ratio
        } else {
            1e10
        }
    }

    fn adaptive<F>(
        &mut self,
        mut f: F,
        t0: f64,
        t1: f64,
        y: &mut [f64],
        h0: f64,
        mut points: Option<&mut Vec<f64>>,
    ) -> Result<Steps>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        let span = t1 - t0;
        let mut steps = Steps::default();
        if span <= 0.0 {
            return Ok(steps);
        }
        let mut t = t0;
        let mut h = if h0 > 0.0 { h0.min(span) } else { span / 8.0 };
        f(t, y, &mut self.k[0]);
        loop {
            let remaining = t1 - t;
            let last = h >= remaining * (1.0 - 1e-12);
            // the step is the difference of two representable times, so that a replay of the
            // recorded times takes bit-identical steps
            let t_next = if last { t1 } else { t + h };
            h = t_next - t;
            let ratio = self.step(&mut f, t, h, y);
            if ratio <= 1.0 {
                t = t_next;
                y.copy_from_slice(&self.next);
                steps.accepted += 1;
                if let Some(p) = points.as_deref_mut() {
                    p.push(t);
                }
                let grow = if ratio == 0.0 {
                    4.0
                } else {
                    (0.9 * ratio.powf(-0.2)).min(4.0)
                };
                let proposed = h * grow.max(1.0);
                if last {
                    self.last_step = proposed;
                    return Ok(steps);
                }
                h = proposed;
                f(t, y, &mut self.k[0]);
            } else {
                steps.rejected += 1;
                h *= (0.9 * ratio.powf(-0.25)).max(0.1);
                if h < self.tol.min_step {
                    return Err(Error::invalid(format!(
                        "the integration failed at t = {t:.6} s: the step fell below {:.1e} s \
                         (a state is not finite or the equations are too stiff)",
                        self.tol.min_step
                    )));
                }
            }
            if steps.accepted + steps.rejected > self.tol.max_steps {
                return Err(Error::invalid(format!(
                    "the integration failed at t = {t:.6} s: more than {} steps",
                    self.tol.max_steps
                )));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponential_decay_is_integrated_to_tolerance() {
        let mut km = KuttaMerson::new(
            1,
            Tolerances {
                abs_tol: 1e-12,
                rel_tol: 1e-12,
                ..Default::default()
            },
        );
        let mut y = [1.0];
        km.integrate(|_, y, d| d[0] = -y[0], 0.0, 2.0, &mut y, 0.0).unwrap();
        assert!((y[0] - (-2.0f64).exp()).abs() < 1e-10, "{}", y[0]);
    }

    #[test]
    fn harmonic_oscillator_conserves_energy() {
        let mut km = KuttaMerson::new(
            2,
            Tolerances {
                abs_tol: 1e-11,
                rel_tol: 1e-11,
                ..Default::default()
            },
        );
        let mut y = [1.0, 0.0];
        km.integrate(
            |_, y, d| {
                d[0] = y[1];
                d[1] = -y[0];
            },
            0.0,
            10.0,
            &mut y,
            0.0,
        )
        .unwrap();
        assert!((y[0] - 10f64.cos()).abs() < 1e-8);
        assert!((y[1] + 10f64.sin()).abs() < 1e-8);
    }

    #[test]
    fn a_stiff_decay_with_time_constant_of_0_6_ms_stays_stable_over_10_ms() {
        // the CE/SE time constant at rest; RK4 with 2 ms steps would diverge (|1 + z + ...| > 1)
        let lambda = -1.0 / 0.6e-3;
        let mut km = KuttaMerson::new(1, Tolerances::default());
        let mut y = [1.0];
        let steps = km
            .integrate(|t, y, d| d[0] = lambda * (y[0] - t), 0.0, 0.01, &mut y, 0.0)
            .unwrap();
        // exact solution of y' = l (y - t): y = t + 1/l + (y0 - 1/l) e^{l t}
        let exact = 0.01 + 1.0 / lambda + (1.0 - 1.0 / lambda) * (lambda * 0.01).exp();
        assert!((y[0] - exact).abs() < 1e-9, "{} vs {}", y[0], exact);
        assert!(steps.accepted > 3);
    }

    #[test]
    fn a_switching_time_constant_keeps_error_control() {
        // dA/dt = (E - A)/T with T switching where E crosses A (the active-state equation)
        let e = |t: f64| (30.0 * t).sin();
        let rhs = |t: f64, y: &[f64], d: &mut [f64]| {
            let tau = if e(t) > y[0] { 0.01 } else { 0.05 };
            d[0] = (e(t) - y[0]) / tau;
        };
        let solve = |tol: f64| {
            let mut km = KuttaMerson::new(
                1,
                Tolerances {
                    abs_tol: tol,
                    rel_tol: tol,
                    ..Default::default()
                },
            );
            let mut y = [0.0];
            let s = km.integrate(rhs, 0.0, 1.0, &mut y, 0.0).unwrap();
            (y[0], s)
        };
        let (coarse, s1) = solve(1e-6);
        let (fine, _) = solve(1e-12);
        assert!((coarse - fine).abs() < 1e-5, "{coarse} vs {fine}");
        assert!(s1.accepted + s1.rejected < 5000, "{s1:?}");
    }

    #[test]
    fn a_recorded_grid_replays_the_adaptive_result_exactly() {
        let mut km = KuttaMerson::new(1, Tolerances::default());
        let f = |_: f64, y: &[f64], d: &mut [f64]| d[0] = -50.0 * (y[0] - 1.0).powi(3) - y[0];
        let (mut a, mut b) = ([2.0], [2.0]);
        let mut grid = Vec::new();
        km.integrate_recording(f, 0.0, 0.3, &mut a, 0.0, &mut grid).unwrap();
        assert_eq!(*grid.last().unwrap(), 0.3);
        let worst = km.integrate_on_grid(f, 0.0, &grid, &mut b).unwrap();
        assert_eq!(a[0], b[0]);
        assert!(worst <= 1.0);
    }
}

#[cfg(test)]
mod nan_tests {
    use super::*;

    /// A step whose stages leave the finite numbers (a stiff equation stepped too far) must be
    /// rejected, never accepted with a zero error estimate: f64::max drops NaN.
    #[test]
    fn a_step_into_nan_is_rejected_and_the_run_shrinks_its_steps() {
        let mut km = KuttaMerson::new(
            1,
            Tolerances {
                abs_tol: 1e-9,
                rel_tol: 1e-9,
                min_step: 1e-14,
                max_steps: 1_000_000,
            },
        );
        // y' = -k sinh(y): very stiff near y = 1 for large k, overflows on a large step
        let mut y = [1.0];
        let mut points = Vec::new();
        km.integrate_recording(
            |_, y, d| d[0] = -1e4 * y[0].sinh(),
            0.0,
            0.02,
            &mut y,
            0.0025,
            &mut points,
        )
        .unwrap();
        assert!(y[0].is_finite() && y[0].abs() < 1e-3, "{}", y[0]);
        assert!(points.len() > 10, "{} steps", points.len());
    }
}
