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

mod relaxation;
mod sdirk;
mod verner;

pub(crate) use relaxation::relax_core;
pub use relaxation::{relax, relax_weighted, Relaxed, Weighted, NODE_COUNTS};
pub use sdirk::{Sdirk, SdirkEnd};
pub use verner::{Verner, VernerEnd};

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

impl Tolerances {
    /// The step after a rejected step of `h` (s) at `t` (s) whose error was `ratio` times the
    /// tolerance (the usual law, at most ten times shorter); an error below `min_step`.
    fn shrunk(&self, h: f64, ratio: f64, t: f64) -> Result<f64> {
        // 0.9 r^(-1/4) is below 0.1 for r > 9^4 = 6561 (0.0985 at 7000): no power there
        let factor = if ratio > 7e3 {
            0.1
        } else {
            (0.9 * ratio.powf(-0.25)).max(0.1)
        };
        let h = h * factor;
        if h < self.min_step {
            return Err(Error::invalid(format!(
                "the integration failed at t = {t:.6} s: the step fell below {:.1e} s \
                 (a state is not finite or the equations are too stiff)",
                self.min_step
            )));
        }
        Ok(h)
    }

    /// An error once `steps` passed `max_steps` at `t` (s).
    fn within_budget(&self, steps: &Steps, t: f64) -> Result<()> {
        if steps.accepted + steps.rejected > self.max_steps {
            return Err(Error::invalid(format!(
                "the integration failed at t = {t:.6} s: more than {} steps",
                self.max_steps
            )));
        }
        Ok(())
    }
}

/// A fixed-grid integration's end: an error when the state left the finite numbers by `t` (s).
fn finite_at_end(finite: bool, t: f64) -> Result<()> {
    if finite {
        return Ok(());
    }
    Err(Error::invalid(format!(
        "the integration on a fixed grid gave a non-finite state by t = {t:.6} s"
    )))
}

/// The next step after an accepted Kutta-Merson step of `h` (s) whose error was `ratio` times
/// the tolerance: at most four times longer, never shorter.
fn grown(h: f64, ratio: f64) -> f64 {
    h * FIFTH_ROOT_GROWTH.factor(ratio)
}

/// How much longer the step after an accepted one is: 0.9 ratio^(-exponent) held to [1, 4]
/// (at most four times longer, never shorter), `ratio` the accepted step's error over the
/// tolerance (at most 1, never NaN) and the exponent one over the order of the method's error
/// estimate plus one. Where the clamp decides, the power is not taken: the factor is 1 above
/// `no_growth_above` and 4 below `full_growth_below`, each set a margin beyond 0.9^(1/e) and
/// (0.9 / 4)^(1/e), far beyond the power's rounding, so it is the same bits as the power
/// clamped (the power was one call in every accepted step of a CE/SE simulation).
#[derive(Debug, Clone, Copy)]
pub(crate) struct GrowthLaw {
    exponent: f64,
    no_growth_above: f64,
    full_growth_below: f64,
}

impl GrowthLaw {
    /// The factor of the next step (-).
    pub(crate) fn factor(self, ratio: f64) -> f64 {
        if ratio < self.full_growth_below {
            4.0
        } else if ratio > self.no_growth_above {
            1.0
        } else {
            (0.9 * ratio.powf(-self.exponent)).clamp(1.0, 4.0)
        }
    }
}

/// Kutta-Merson's law (Merson's estimate, exponent 1/5): 0.997 at 0.6, 4.12 at 5e-4.
pub(crate) const FIFTH_ROOT_GROWTH: GrowthLaw = GrowthLaw {
    exponent: 0.2,
    no_growth_above: 0.6,
    full_growth_below: 5e-4,
};
/// The third-order estimates' law (SDIRK4's, the exponential Rosenbrock method's; exponent
/// 1/4): 0.995 at 0.67, 4.07 at 2.4e-3.
pub(crate) const FOURTH_ROOT_GROWTH: GrowthLaw = GrowthLaw {
    exponent: 0.25,
    no_growth_above: 0.67,
    full_growth_below: 2.4e-3,
};
/// Verner's law (the fifth-order estimate, exponent 1/6): 0.997 at 0.54, 4.05 at 1.2e-4.
pub(crate) const SIXTH_ROOT_GROWTH: GrowthLaw = GrowthLaw {
    exponent: 1.0 / 6.0,
    no_growth_above: 0.54,
    full_growth_below: 1.2e-4,
};

/// Statistics of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Steps {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
}

/// The end of a replay and its largest error ratio, or Err(()) where the end is not finite.
pub type Replayed = std::result::Result<(f64, f64), ()>;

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
        finite_at_end(y.iter().all(|v| v.is_finite()), t)?;
        Ok(worst)
    }

    /// [`KuttaMerson::integrate_on_grid`] for one state, `f(t, y)` returning dy/dt: the same
    /// operations on scalars (the same bits, end and error ratio), without the slices.
    pub fn integrate_scalar_on_grid<F>(&self, mut f: F, t0: f64, points: &[f64], y: f64) -> Result<(f64, f64)>
    where
        F: FnMut(f64, f64) -> f64,
    {
        let (mut t, mut y) = (t0, y);
        let mut worst: f64 = 0.0;
        for &p in points {
            let h = p - t;
            let k1 = f(t, y);
            let k2 = f(t + h / 3.0, y + h * k1 / 3.0);
            let k3 = f(t + h / 3.0, y + h * (k1 + k2) / 6.0);
            let k4 = f(t + h / 2.0, y + h * (k1 + 3.0 * k3) / 8.0);
            let k5 = f(t + h, y + h * (k1 - 3.0 * k3 + 4.0 * k4) / 2.0);
            let next = y + h * (k1 + 4.0 * k4 + k5) / 6.0;
            let err = h * (2.0 * k1 - 9.0 * k3 + 8.0 * k4 - k5) / 30.0;
            let scale = self.tol.abs_tol + self.tol.rel_tol * y.abs().max(next.abs());
            // as `step`'s maximum over the components from 0
            let ratio = 0.0_f64.max(err.abs() / scale);
            let ratio = if next.is_finite() && err.is_finite() && ratio.is_finite() {
                ratio
            } else {
                1e10
            };
            worst = worst.max(ratio);
            y = next;
            t = p;
        }
        finite_at_end(y.is_finite(), t)?;
        Ok((y, worst))
    }

    /// For one state: [`KuttaMerson::integrate_recording`] of `f` from (`t0`, `y`) to `t1`
    /// (starting with step `h0`) into `points`, and at once [`KuttaMerson::integrate_on_grid`]
    /// of `g` from (`t0`, `z`) on the points it records, each replayed step's stages
    /// interleaved with those of the next recorded step's attempt: the two right-hand sides'
    /// evaluations are independent chains of divisions and square roots, which the processor
    /// then overlaps. The same operations, so the same bits, as the two calls one after the
    /// other. Returns f's end and steps, and g's end and largest error ratio (Err(()) where g's
    /// end is not finite, as `integrate_on_grid`'s error); an error where f's integration
    /// fails.
    #[allow(clippy::too_many_arguments)]
    pub fn integrate_recording_with_replay<F, G>(
        &mut self,
        mut f: F,
        mut g: G,
        t0: f64,
        t1: f64,
        y: f64,
        z: f64,
        h0: f64,
        points: &mut Vec<f64>,
    ) -> Result<(f64, Steps, Replayed)>
    where
        F: FnMut(f64, f64) -> f64,
        G: FnMut(f64, f64) -> f64,
    {
        let tol = self.tol;
        // `step`'s error ratio for one state
        let ratio_of = |y: f64, next: f64, err: f64| {
            let scale = tol.abs_tol + tol.rel_tol * y.abs().max(next.abs());
            let ratio = 0.0_f64.max(err.abs() / scale);
            if next.is_finite() && err.is_finite() && ratio.is_finite() {
                ratio
            } else {
                1e10
            }
        };
        let replayed = |z: f64, worst: f64| if z.is_finite() { Ok((z, worst)) } else { Err(()) };
        let span = t1 - t0;
        let mut steps = Steps::default();
        let (mut tz, mut z, mut worst) = (t0, z, 0.0_f64);
        if span <= 0.0 {
            return Ok((y, steps, replayed(z, worst)));
        }
        let (mut t, mut y) = (t0, y);
        let mut h = if h0 > 0.0 { h0.min(span) } else { span / 8.0 };
        let mut k1 = f(t, y);
        // the recorded point g's replay has still to reach
        let mut pending: Option<f64> = None;
        loop {
            let remaining = t1 - t;
            let last = h >= remaining * (1.0 - 1e-12);
            let t_next = if last { t1 } else { t + h };
            h = t_next - t;
            let (next, err) = if let Some(p) = pending.take() {
                let hz = p - tz;
                let (c, (next, err)) = two_steps(&mut g, &mut f, (tz, hz, z), (t, h, y, k1));
                worst = worst.max(ratio_of(z, c.0, c.1));
                (tz, z) = (p, c.0);
                (next, err)
            } else {
                one_step(&mut f, t, h, y, k1)
            };
            let ratio = ratio_of(y, next, err);
            if ratio <= 1.0 {
                t = t_next;
                y = next;
                steps.accepted += 1;
                points.push(t);
                pending = Some(t);
                let proposed = grown(h, ratio);
                if last {
                    self.last_step = proposed;
                    let hz = t - tz;
                    let l1 = g(tz, z);
                    let (next, err) = one_step(&mut g, tz, hz, z, l1);
                    worst = worst.max(ratio_of(z, next, err));
                    return Ok((y, steps, replayed(next, worst)));
                }
                h = proposed;
                k1 = f(t, y);
            } else {
                steps.rejected += 1;
                h = self.tol.shrunk(h, ratio, t)?;
            }
            self.tol.within_budget(&steps, t)?;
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
                let proposed = grown(h, ratio);
                if last {
                    self.last_step = proposed;
                    return Ok(steps);
                }
                h = proposed;
                f(t, y, &mut self.k[0]);
            } else {
                steps.rejected += 1;
                h = self.tol.shrunk(h, ratio, t)?;
            }
            self.tol.within_budget(&steps, t)?;
        }
    }
}

/// One Kutta-Merson step of one state from (t, y) by h with k1 = f(t, y) given: (next, error
/// estimate), `KuttaMerson::step`'s operations.
#[inline(always)]
fn one_step(f: &mut impl FnMut(f64, f64) -> f64, t: f64, h: f64, y: f64, k1: f64) -> (f64, f64) {
    let k2 = f(t + h / 3.0, y + h * k1 / 3.0);
    let k3 = f(t + h / 3.0, y + h * (k1 + k2) / 6.0);
    let k4 = f(t + h / 2.0, y + h * (k1 + 3.0 * k3) / 8.0);
    let k5 = f(t + h, y + h * (k1 - 3.0 * k3 + 4.0 * k4) / 2.0);
    (
        y + h * (k1 + 4.0 * k4 + k5) / 6.0,
        h * (2.0 * k1 - 9.0 * k3 + 8.0 * k4 - k5) / 30.0,
    )
}

/// [`one_step`] of `g` from (t, h, y) (its k1 evaluated here) and of `f` from (s, k, x, k1),
/// stage by stage interleaved: ((g's next, error), (f's next, error)).
#[inline(always)]
fn two_steps(
    g: &mut impl FnMut(f64, f64) -> f64,
    f: &mut impl FnMut(f64, f64) -> f64,
    (t, h, y): (f64, f64, f64),
    (s, k, x, l1): (f64, f64, f64, f64),
) -> ((f64, f64), (f64, f64)) {
    let k1 = g(t, y);
    let k2 = g(t + h / 3.0, y + h * k1 / 3.0);
    let l2 = f(s + k / 3.0, x + k * l1 / 3.0);
    let k3 = g(t + h / 3.0, y + h * (k1 + k2) / 6.0);
    let l3 = f(s + k / 3.0, x + k * (l1 + l2) / 6.0);
    let k4 = g(t + h / 2.0, y + h * (k1 + 3.0 * k3) / 8.0);
    let l4 = f(s + k / 2.0, x + k * (l1 + 3.0 * l3) / 8.0);
    let k5 = g(t + h, y + h * (k1 - 3.0 * k3 + 4.0 * k4) / 2.0);
    let l5 = f(s + k, x + k * (l1 - 3.0 * l3 + 4.0 * l4) / 2.0);
    (
        (
            y + h * (k1 + 4.0 * k4 + k5) / 6.0,
            h * (2.0 * k1 - 9.0 * k3 + 8.0 * k4 - k5) / 30.0,
        ),
        (
            x + k * (l1 + 4.0 * l4 + l5) / 6.0,
            k * (2.0 * l1 - 9.0 * l3 + 8.0 * l4 - l5) / 30.0,
        ),
    )
}

/// The classic fourth-order Runge-Kutta method with `n` fixed steps of `h` (s) from y(0) = `y0`
/// for one state: the tests' reference where a fine fixed grid is exact enough.
#[cfg(test)]
pub(crate) fn rk4_fixed(f: impl Fn(f64, f64) -> f64, y0: f64, h: f64, n: usize) -> f64 {
    let mut y = y0;
    for i in 0..n {
        let t = i as f64 * h;
        let k1 = f(t, y);
        let k2 = f(t + 0.5 * h, y + 0.5 * h * k1);
        let k3 = f(t + 0.5 * h, y + 0.5 * h * k2);
        let k4 = f(t + h, y + h * k3);
        y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_step_laws_are_their_powers_clamped() {
        // every ratio around the clamps' thresholds, and far from them: the same bits as the
        // power clamped (the shortcuts skip it only where the clamp decides)
        let tol = Tolerances::default();
        let mut ratios: Vec<f64> = (0..4000).map(|k| 10f64.powf(-12.0 + k as f64 * 0.005)).collect();
        ratios.extend([
            0.0, 1.2e-4, 1.3e-4, 5e-4, 5.8e-4, 2.4e-3, 2.6e-3, 0.53, 0.54, 0.59, 0.59049, 0.6,
        ]);
        ratios.extend([0.656, 0.67, 6561.0, 7e3, 1e10]);
        for r in ratios {
            // the laws as they were written before the shortcuts
            for (law, exponent) in [
                (FIFTH_ROOT_GROWTH, 0.2),
                (FOURTH_ROOT_GROWTH, 0.25),
                (SIXTH_ROOT_GROWTH, 1.0 / 6.0),
            ] {
                let grow = if r == 0.0 {
                    4.0
                } else {
                    (0.9 * r.powf(-exponent)).min(4.0)
                };
                let grow = grow.max(1.0);
                assert_eq!(
                    law.factor(r).to_bits(),
                    grow.to_bits(),
                    "ratio {r}, exponent {exponent}"
                );
            }
            let shrink = (0.9 * r.powf(-0.25)).max(0.1);
            let h = tol.shrunk(1e-3, r, 0.0).unwrap_or(f64::NAN);
            if r >= 1.0 {
                assert_eq!(h.to_bits(), (1e-3 * shrink).to_bits(), "ratio {r}");
            }
        }
    }

    /// The recording with an interleaved replay is the two calls one after the other, bit for
    /// bit: f's end, steps and grid, g's end and error ratio; on a stiff nonlinear equation
    /// whose replay at another parameter needs finer steps (ratios above 1) and one whose
    /// replay leaves the finite numbers.
    #[test]
    fn the_interleaved_replay_is_the_recording_and_the_replay() {
        let f = |c: f64| move |t: f64, y: f64| -c * (y - t.sin()) * (1.0 + y * y) + 0.1 * t;
        let g_blows = |t: f64, y: f64| 1e3 * y * y + t;
        for (cf, cg, y0, z0) in [
            (300.0, 40.0, 0.3, -0.2),
            (40.0, 3000.0, 1.5, 0.2),
            (300.0, 300.0, 0.3, 0.3),
        ] {
            let mut km = KuttaMerson::new(1, Tolerances::default());
            let mut grid = Vec::new();
            let mut y = [y0];
            let steps = km
                .integrate_recording(
                    |t, y, d| d[0] = f(cf)(t, y[0]),
                    0.0,
                    0.05,
                    &mut y,
                    0.05 / 8.0,
                    &mut grid,
                )
                .unwrap();
            let mut z = [z0];
            let replay = km.integrate_on_grid(|t, y, d| d[0] = f(cg)(t, y[0]), 0.0, &grid, &mut z);
            let mut fused_grid = Vec::new();
            let (end, fused_steps, fused) = km
                .integrate_recording_with_replay(f(cf), f(cg), 0.0, 0.05, y0, z0, 0.05 / 8.0, &mut fused_grid)
                .unwrap();
            assert_eq!((end.to_bits(), fused_steps), (y[0].to_bits(), steps));
            assert_eq!(fused_grid, grid);
            let (z_end, worst) = fused.unwrap();
            assert_eq!(
                (z_end.to_bits(), worst.to_bits()),
                (z[0].to_bits(), replay.unwrap().to_bits())
            );
            // a replay that blows up is an error in both
            let mut w = [z0 + 1.0];
            assert!(km
                .integrate_on_grid(|t, y, d| d[0] = g_blows(t, y[0]), 0.0, &grid, &mut w)
                .is_err());
            let mut other = Vec::new();
            let (_, _, blown) = km
                .integrate_recording_with_replay(f(cf), g_blows, 0.0, 0.05, y0, z0 + 1.0, 0.05 / 8.0, &mut other)
                .unwrap();
            assert!(blown.is_err());
        }
    }

    /// The scalar replay is the slices' bit for bit: end and error ratio, on a recorded grid and
    /// a coarse one (ratios above 1), for a stiff nonlinear equation.
    #[test]
    fn the_scalar_replay_is_the_replay_bit_for_bit() {
        let f = |t: f64, y: f64| -300.0 * (y - t.sin()) * (1.0 + y * y) + 0.1 * t;
        let mut km = KuttaMerson::new(1, Tolerances::default());
        let mut grid = Vec::new();
        let mut y = [0.3];
        km.integrate_recording(|t, y, d| d[0] = f(t, y[0]), 0.0, 0.05, &mut y, 0.0, &mut grid)
            .unwrap();
        let coarse: Vec<f64> = (1..=7).map(|i| 0.05 * i as f64 / 7.0).collect();
        for points in [&grid[..], &coarse[..]] {
            for y0 in [0.3, -0.2, 1.5] {
                let mut y = [y0];
                let worst = km.integrate_on_grid(|t, y, d| d[0] = f(t, y[0]), 0.0, points, &mut y);
                let scalar = km.integrate_scalar_on_grid(f, 0.0, points, y0);
                match (worst, scalar) {
                    (Ok(w), Ok((end, ratio))) => {
                        assert_eq!((end.to_bits(), ratio.to_bits()), (y[0].to_bits(), w.to_bits()), "{y0}");
                    }
                    (Err(_), Err(_)) => {}
                    (a, b) => panic!("{y0}: {a:?} against {b:?}"),
                }
            }
        }
    }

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

/// The functions phi_1..phi_4 of the exponential integrators at `z`:
/// phi_k(z) = sum_{n >= 0} z^n / (n + k)!, so phi_1(z) = (e^z - 1) / z and
/// phi_{k+1}(z) = (phi_k(z) - 1/k!) / z. By their series for |z| < 1 (where the recurrence
/// cancels), by the recurrence from `expm1` otherwise.
pub fn phi_functions(z: f64) -> [f64; 4] {
    if z.abs() < 1.0 {
        // Horner on each series to 18 terms: the first omitted term is below 1e-17
        let mut phi = [0.0; 4];
        for (k, p) in phi.iter_mut().enumerate() {
            let k = k + 1;
            let mut sum = 0.0;
            for n in (0..18).rev() {
                sum = sum * z / (n + k + 1) as f64 + 1.0;
            }
            // sum = sum_n z^n k! / (n + k)!
            *p = sum / FACTORIALS[k];
        }
        phi
    } else {
        let p1 = z.exp_m1() / z;
        let p2 = (p1 - 1.0) / z;
        let p3 = (p2 - 0.5) / z;
        let p4 = (p3 - 1.0 / 6.0) / z;
        [p1, p2, p3, p4]
    }
}

const FACTORIALS: [f64; 5] = [1.0, 1.0, 2.0, 6.0, 24.0];

/// The right-hand side of a scalar equation dy/dt = f(t, y) with its linearisation:
/// (f, df/dy, df/dt) at (t, y), in units of y/s, 1/s and y/s^2.
pub type Linearised = [f64; 3];

/// An exponential Rosenbrock integrator of order four with an embedded third-order estimate
/// (Hochbruck, Ostermann and Schweitzer's exprb43) for one stiff scalar equation.
///
/// Each step linearises f at its start (J = df/dy, w = df/dt) and treats the linear part
/// exactly through the phi functions of h J, so a stiff relaxation (h |J| >> 1) costs no
/// stability limit and its transient is integrated exactly as far as f is linear; the steps
/// follow only the curvature of f. A step costs one linearised evaluation and two plain ones:
/// with t_c = t + c h and D(c, U) = f(t_c, U) - f - J (U - y) - w c h,
///
/// - U2 = y + h/2 phi_1(hJ/2) f + h^2/4 phi_2(hJ/2) w
/// - U3 = y + h phi_1(hJ) f + h^2 phi_2(hJ) w + h phi_1(hJ) D(1/2, U2)
/// - y1 = y + h phi_1 f + h^2 phi_2 w + h phi_3 (16 D2 - 2 D3) + h phi_4 (-48 D2 + 12 D3),
///
/// the error estimate the phi_4 term (the difference from the third-order solution).
/// As for [`KuttaMerson`], an adaptive run can record its steps and a replay of them gives the
/// same bits, with the end a smooth function of the parameters of f.
#[derive(Debug, Clone)]
pub struct ExponentialRosenbrock {
    tol: Tolerances,
}

impl ExponentialRosenbrock {
    /// An integrator with tolerances `tol` (abs_tol in the units of y).
    pub fn new(tol: Tolerances) -> Self {
        Self { tol }
    }

    /// The tolerances in use.
    pub fn tolerances(&self) -> Tolerances {
        self.tol
    }

    /// One step of size `h` from (t, y), `d` = the linearisation at (t, y). Returns y1 and the
    /// error estimate over the tolerance (1e10 for a step that left the finite numbers).
    fn step<G>(&self, value: &mut G, t: f64, h: f64, y: f64, d: Linearised) -> (f64, f64)
    where
        G: FnMut(f64, f64) -> f64,
    {
        let [f, j, w] = d;
        let half = phi_functions(0.5 * h * j);
        let full = phi_functions(h * j);
        let u2 = y + 0.5 * h * half[0] * f + 0.25 * h * h * half[1] * w;
        let d2 = value(t + 0.5 * h, u2) - f - j * (u2 - y) - w * 0.5 * h;
        let base = y + h * full[0] * f + h * h * full[1] * w;
        let u3 = base + h * full[0] * d2;
        let d3 = value(t + h, u3) - f - j * (u3 - y) - w * h;
        let correction = h * full[3] * (-48.0 * d2 + 12.0 * d3);
        let y1 = base + h * full[2] * (16.0 * d2 - 2.0 * d3) + correction;
        let scale = self.tol.abs_tol + self.tol.rel_tol * y.abs().max(y1.abs());
        let ratio = correction.abs() / scale;
        if y1.is_finite() && ratio.is_finite() {
            (y1, ratio)
        } else {
            (y1, 1e10)
        }
    }

    /// Integrates from `t0` to `t1` adaptively from `y`, starting with one step over the whole
    /// span (exact where f is linear), and appends
    /// the end time of every accepted step to `points` (the last is `t1`). `linearised(t, y)`
    /// gives (f, df/dy, df/dt), `value(t, y)` f alone. Returns y(t1) and the steps taken.
    pub fn integrate_recording<F, G>(
        &self,
        mut linearised: F,
        mut value: G,
        t0: f64,
        t1: f64,
        y: f64,
        points: &mut Vec<f64>,
    ) -> Result<(f64, Steps)>
    where
        F: FnMut(f64, f64) -> Linearised,
        G: FnMut(f64, f64) -> f64,
    {
        let span = t1 - t0;
        let mut steps = Steps::default();
        let mut y = y;
        if span <= 0.0 {
            return Ok((y, steps));
        }
        let mut t = t0;
        let mut h = span;
        let mut d = linearised(t, y);
        loop {
            let last = h >= (t1 - t) * (1.0 - 1e-12);
            // the step is the difference of two representable times, as the replay takes it
            let t_next = if last { t1 } else { t + h };
            h = t_next - t;
            let (y1, ratio) = self.step(&mut value, t, h, y, d);
            if ratio <= 1.0 {
                t = t_next;
                y = y1;
                steps.accepted += 1;
                points.push(t);
                if last {
                    return Ok((y, steps));
                }
                h *= FOURTH_ROOT_GROWTH.factor(ratio);
                d = linearised(t, y);
            } else {
                steps.rejected += 1;
                h = self.tol.shrunk(h, ratio, t)?;
            }
            self.tol.within_budget(&steps, t)?;
        }
    }

    /// Integrates with fixed steps from `t0` through the increasing times `points` (the last is
    /// the end), as [`KuttaMerson::integrate_on_grid`]: replaying a recorded grid gives the
    /// recorded run's bits. Returns y at the end and the largest error estimate over the
    /// tolerance.
    pub fn integrate_on_grid<F, G>(
        &self,
        mut linearised: F,
        mut value: G,
        t0: f64,
        points: &[f64],
        y: f64,
    ) -> Result<(f64, f64)>
    where
        F: FnMut(f64, f64) -> Linearised,
        G: FnMut(f64, f64) -> f64,
    {
        let mut t = t0;
        let mut y = y;
        let mut worst: f64 = 0.0;
        for &p in points {
            let d = linearised(t, y);
            let (y1, ratio) = self.step(&mut value, t, p - t, y, d);
            worst = worst.max(ratio);
            y = y1;
            t = p;
        }
        finite_at_end(y.is_finite(), t)?;
        Ok((y, worst))
    }
}

#[cfg(test)]
mod exponential_tests {
    use super::*;

    #[test]
    fn phi_functions_agree_across_the_series_and_the_recurrence() {
        for &z in &[
            -50.0, -3.0, -1.0000001, -0.9999999, -0.3, 1e-9, 0.0, 0.5, 0.9999999, 1.0000001, 2.0,
        ] {
            let p = phi_functions(z);
            // an independent form: phi_k(z) = integral_0^1 e^{(1 - s) z} s^{k-1} / (k-1)! ds,
            // by composite Simpson with 20000 panels
            for k in 1..=4 {
                let n = 20_000;
                let g = |s: f64| ((1.0 - s) * z).exp() * s.powi(k as i32 - 1) / FACTORIALS[k - 1];
                let mut sum = g(0.0) + g(1.0);
                for i in 1..n {
                    sum += if i % 2 == 1 { 4.0 } else { 2.0 } * g(i as f64 / n as f64);
                }
                let quadrature = sum / (3.0 * n as f64);
                assert!(
                    (p[k - 1] - quadrature).abs() < 1e-12 * quadrature.abs().max(1e-3),
                    "z {z} phi_{k}: {} vs {quadrature}",
                    p[k - 1]
                );
            }
        }
    }

    /// y' = -k (y - sin t)^3 - lambda (y - t^2): stiff, nonlinear, non-autonomous.
    fn problem(lambda: f64) -> (impl FnMut(f64, f64) -> Linearised, impl FnMut(f64, f64) -> f64) {
        let f = move |t: f64, y: f64| -5.0 * (y - t.sin()).powi(3) - lambda * (y - t * t);
        let lin = move |t: f64, y: f64| {
            let e = y - t.sin();
            [
                f(t, y),
                -15.0 * e * e - lambda,
                15.0 * e * e * t.cos() + 2.0 * lambda * t,
            ]
        };
        (lin, f)
    }

    #[test]
    fn fixed_steps_converge_with_order_four_on_a_stiff_nonlinear_equation() {
        let reference = {
            let mut km = KuttaMerson::new(
                1,
                Tolerances {
                    abs_tol: 1e-14,
                    rel_tol: 1e-14,
                    min_step: 1e-14,
                    max_steps: 10_000_000,
                },
            );
            let mut y = [1.5];
            km.integrate(
                |t, y, d| d[0] = -5.0 * (y[0] - t.sin()).powi(3) - 2000.0 * (y[0] - t * t),
                0.0,
                1.0,
                &mut y,
                1e-5,
            )
            .unwrap();
            y[0]
        };
        let er = ExponentialRosenbrock::new(Tolerances::default());
        let error = |n: usize| {
            let (lin, f) = problem(2000.0);
            let grid: Vec<f64> = (1..=n).map(|i| i as f64 / n as f64).collect();
            (er.integrate_on_grid(lin, f, 0.0, &grid, 1.5).unwrap().0 - reference).abs()
        };
        // stable and convergent from h |J| = 200 on (measured: 1.3e-6 at 10 steps, ratios
        // 5.6, 7.2, 8.3, 9.6, 12 per halving), fourth order once h |J| is moderate
        let e: Vec<f64> = [10, 20, 40, 80, 160, 320].iter().map(|&n| error(n)).collect();
        assert!(e[0] < 1e-5, "{e:?}");
        assert!(e.windows(2).all(|p| p[0] / p[1] > 4.5), "{e:?}");
        assert!(e[4] / e[5] > 10.0, "{e:?}");
    }

    #[test]
    fn adaptive_runs_meet_the_tolerance_and_replay_bit_for_bit() {
        let er = ExponentialRosenbrock::new(Tolerances {
            abs_tol: 1e-10,
            rel_tol: 0.0,
            min_step: 1e-12,
            max_steps: 100_000,
        });
        let (lin, f) = problem(2000.0);
        let mut grid = Vec::new();
        let (y, steps) = er.integrate_recording(lin, f, 0.0, 1.0, 1.5, &mut grid).unwrap();
        let mut km = KuttaMerson::new(
            1,
            Tolerances {
                abs_tol: 1e-14,
                rel_tol: 1e-14,
                min_step: 1e-14,
                max_steps: 10_000_000,
            },
        );
        let mut r = [1.5];
        km.integrate(
            |t, y, d| d[0] = -5.0 * (y[0] - t.sin()).powi(3) - 2000.0 * (y[0] - t * t),
            0.0,
            1.0,
            &mut r,
            1e-5,
        )
        .unwrap();
        assert!((y - r[0]).abs() < 1e-8, "{y} vs {}", r[0]);
        assert_eq!(*grid.last().unwrap(), 1.0);
        assert_eq!(grid.len(), steps.accepted);
        let (lin, f) = problem(2000.0);
        let (replayed, worst) = er.integrate_on_grid(lin, f, 0.0, &grid, 1.5).unwrap();
        assert_eq!(replayed.to_bits(), y.to_bits());
        assert!(worst <= 1.0);
    }
}
