//! An L-stable, stiffly accurate, singly diagonally implicit Runge-Kutta method of order four
//! with an embedded estimate of order three (Hairer and Wanner's SDIRK4, gamma = 1/4, Solving
//! Ordinary Differential Equations II, Table IV.6.5) for one stiff scalar equation
//! y' = f(t, y): what OpenSim's fibre-tendon equation dl_ce/dt = g(a, l_m(t), l_ce) needs,
//! which has no stretch equation and whose stiffness (a tenth of a millisecond at low
//! activation) holds an explicit method to ~90 steps of a 10 ms interval.
//!
//! Each of the five stages is one scalar equation k = f(t + c_i h, base_i + gamma h k), solved
//! by a secant iteration from Newton's first step (on a slope of f carried from step to step,
//! first by a forward difference), to 1e-3 of the tolerance in y and then corrected once more
//! without an evaluation: the stage is converged to far below the tolerance, so the end is a
//! smooth function of the parameters of f (what a root finder on top needs). The error estimate
//! h sum (b_i - b^_i) k_i is filtered by (1 - gamma h f_y)^-1 (Hairer and Wanner's remedy for
//! the embedded method's lack of L-stability), so a stiff step is not refused for a transient it
//! damps anyway.
//!
//! As for [`super::KuttaMerson`], an adaptive run records its steps and a replay of them gives
//! the same bits: a step depends only on its start, its end time and the stage predictor and
//! slope that the previous accepted step left.

use super::{Tolerances, FOURTH_ROOT_GROWTH};
use crate::{Error, Result};

/// The diagonal gamma (-).
const GAMMA: f64 = 0.25;
/// The stages' times within a step (of h).
const C: [f64; 5] = [0.25, 0.75, 11.0 / 20.0, 0.5, 1.0];
/// The strictly lower part of the coefficients a_ij (the diagonal is [`GAMMA`]); the last row
/// is the weights b (the method is stiffly accurate: y_1 is the last stage's value).
const A: [[f64; 4]; 5] = [
    [0.0, 0.0, 0.0, 0.0],
    [0.5, 0.0, 0.0, 0.0],
    [17.0 / 50.0, -1.0 / 25.0, 0.0, 0.0],
    [371.0 / 1360.0, -137.0 / 2720.0, 15.0 / 544.0, 0.0],
    [25.0 / 24.0, -49.0 / 48.0, 125.0 / 16.0, -85.0 / 12.0],
];
/// b - b^: the weights of the error estimate (b^ = 59/48, -17/96, 225/32, -85/12, 0).
const E: [f64; 5] = [-3.0 / 16.0, -27.0 / 32.0, 25.0 / 32.0, 0.0, 0.25];
/// Most iterations of one stage's equation before the step is refused.
const STAGE_ITERATIONS: usize = 40;
/// The smallest relative change of a stage value over which a secant of the residual is taken
/// as its slope (-): below it the difference of f is mostly rounding.
const RESOLVED: f64 = 1e-10;
/// A stage's iteration stops once its change of the stage value is below this fraction of the
/// tolerance (then one correction without evaluation follows).
const STAGE_TOLERANCE: f64 = 1e-3;

/// What an accepted step hands the next: the predictor of the first stage's k (f at the step's
/// end, the last stage) and the slope f_y (1/s) the last iteration saw.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Carry {
    rate: f64,
    slope: f64,
}

/// One step's result: the end, its error estimate over the tolerance and what it hands on.
#[derive(Debug, Clone, Copy)]
struct Stepped {
    y: f64,
    ratio: f64,
    carry: Carry,
}

/// The end of an integration and its cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SdirkEnd {
    /// y at the last point.
    pub y: f64,
    /// The largest error estimate over the tolerance among the steps (<= 1: every step met it).
    pub worst: f64,
    /// Evaluations of f.
    pub evaluations: usize,
    /// Refused steps (adaptive runs only).
    pub rejected: usize,
}

/// The SDIRK4 integrator for one scalar equation: tolerances only (no work memory).
#[derive(Debug, Clone)]
pub struct Sdirk {
    tol: Tolerances,
}

impl Sdirk {
    /// An integrator with the tolerances `tol` (abs_tol in the units of y, per step).
    pub fn new(tol: Tolerances) -> Self {
        Self { tol }
    }

    /// The tolerances in use.
    pub fn tolerances(&self) -> Tolerances {
        self.tol
    }

    /// f and its slope by y at the start (a forward difference of 1e-7 of |y| or of the
    /// tolerance's 1e4 times, whichever is larger): the first step's carry. Two evaluations.
    fn start<F: FnMut(f64, f64) -> f64>(&self, f: &mut F, t: f64, y: f64) -> Carry {
        let rate = f(t, y);
        let d = (1e-7 * y.abs()).max(1e4 * self.tol.abs_tol).max(1e-300);
        let slope = (f(t, y + d) - rate) / d;
        Carry {
            rate,
            slope: if slope.is_finite() { slope } else { 0.0 },
        }
    }

    /// One step from (t, y) to `t_next`, with the previous accepted step's `carry`. A stage
    /// whose iteration does not converge, or a non-finite value, gives ratio 1e10.
    fn step<F: FnMut(f64, f64) -> f64>(
        &self,
        f: &mut F,
        t: f64,
        t_next: f64,
        y: f64,
        carry: Carry,
        evaluations: &mut usize,
    ) -> Stepped {
        let h = t_next - t;
        let gh = GAMMA * h;
        let converged = STAGE_TOLERANCE * (self.tol.abs_tol + self.tol.rel_tol * y.abs());
        let mut k = [0.0; 5];
        let mut slope = carry.slope;
        let mut predictor = carry.rate;
        let mut ok = true;
        for i in 0..5 {
            let base = y + h * (0..i).map(|j| A[i][j] * k[j]).sum::<f64>();
            let ti = t + C[i] * h;
            // the residual r(k) = k - f(t_i, base + gamma h k), increasing with slope
            // 1 - gamma h f_y where f falls with y: Newton's first step, then secants, kept
            // inside the bracket of the residual's signs once there is one (else bisection)
            let mut x = predictor;
            let mut r = x - f(ti, base + gh * x);
            *evaluations += 1;
            let mut dr = 1.0 - gh * slope;
            if !(dr.is_finite() && dr > 0.0) {
                dr = 1.0;
            }
            let (mut below, mut above) = (f64::NEG_INFINITY, f64::INFINITY);
            let mut done = r == 0.0;
            for _ in 0..STAGE_ITERATIONS {
                if done {
                    break;
                }
                if r < 0.0 {
                    below = below.max(x);
                } else {
                    above = above.min(x);
                }
                let mut x_new = x - r / dr;
                if !(x_new > below && x_new < above) {
                    x_new = if below.is_finite() && above.is_finite() {
                        0.5 * (below + above)
                    } else if below.is_finite() {
                        // no upper end yet: at least double the distance from the lower
                        x + (x - below).abs().max((x_new - x).abs()) + f64::EPSILON * x.abs()
                    } else {
                        x - (above - x).abs().max((x_new - x).abs()) - f64::EPSILON * x.abs()
                    };
                }
                let dx = x_new - x;
                let r_new = x_new - f(ti, base + gh * x_new);
                *evaluations += 1;
                // a secant over a change of the stage value near its rounding is noise
                let secant = (r_new - r) / dx;
                if secant.is_finite() && secant > 0.0 && (gh * dx).abs() > RESOLVED * (base + gh * x).abs() {
                    dr = secant;
                }
                (x, r) = (x_new, r_new);
                if !(x.is_finite() && r.is_finite()) {
                    break;
                }
                if (gh * dx).abs() <= converged || r == 0.0 {
                    // one more correction without an evaluation, where it stays in the bracket
                    let corrected = x - r / dr;
                    if corrected > below && corrected < above {
                        x = corrected;
                    }
                    done = true;
                }
            }
            ok &= done;
            k[i] = x;
            predictor = x;
            if gh != 0.0 {
                slope = (1.0 - dr) / gh;
            }
        }
        let y1 = y + h * (0..4).map(|j| A[4][j] * k[j]).sum::<f64>() + gh * k[4];
        let estimate = h * (0..5).map(|j| E[j] * k[j]).sum::<f64>();
        let filter = (1.0 - gh * slope).max(1.0);
        let scale = self.tol.abs_tol + self.tol.rel_tol * y.abs().max(y1.abs());
        let ratio = (estimate / filter).abs() / scale;
        Stepped {
            y: y1,
            ratio: if ok && y1.is_finite() && ratio.is_finite() {
                ratio
            } else {
                1e10
            },
            carry: Carry { rate: k[4], slope },
        }
    }

    /// Integrates from `t0` to `t1` adaptively from `y`, starting with one step over the whole
    /// span, and appends the end time of every accepted step to `points` (the last is `t1`).
    pub fn integrate_recording<F: FnMut(f64, f64) -> f64>(
        &self,
        mut f: F,
        t0: f64,
        t1: f64,
        y: f64,
        points: &mut Vec<f64>,
    ) -> Result<SdirkEnd> {
        let mut end = SdirkEnd {
            y,
            worst: 0.0,
            evaluations: 0,
            rejected: 0,
        };
        let span = t1 - t0;
        if span <= 0.0 {
            return Ok(end);
        }
        let mut carry = self.start(&mut f, t0, y);
        end.evaluations += 2;
        let (mut t, mut h, mut steps) = (t0, span, 0);
        loop {
            let last = h >= (t1 - t) * (1.0 - 1e-12);
            // the step is the difference of two representable times, as the replay takes it
            let t_next = if last { t1 } else { t + h };
            h = t_next - t;
            let stepped = self.step(&mut f, t, t_next, end.y, carry, &mut end.evaluations);
            steps += 1;
            let ratio = stepped.ratio;
            if ratio <= 1.0 {
                (t, end.y, carry) = (t_next, stepped.y, stepped.carry);
                end.worst = end.worst.max(ratio);
                points.push(t);
                if last {
                    return Ok(end);
                }
                h *= FOURTH_ROOT_GROWTH.factor(ratio);
            } else {
                end.rejected += 1;
                h *= (0.9 * ratio.powf(-0.25)).clamp(0.1, 0.5);
                if h < self.tol.min_step {
                    return Err(Error::invalid(format!(
                        "the implicit integration failed at t = {t:.6} s: the step fell below {:.1e} s",
                        self.tol.min_step
                    )));
                }
            }
            if steps > self.tol.max_steps {
                return Err(Error::invalid(format!(
                    "the implicit integration failed at t = {t:.6} s: more than {} steps",
                    self.tol.max_steps
                )));
            }
        }
    }

    /// Integrates from `t0` through the increasing times `points` (the last is the end) with
    /// no error control: replaying a grid that [`Sdirk::integrate_recording`] recorded for the
    /// same f gives its bits, and the end is a smooth function of the parameters of f.
    /// `worst` is the largest error estimate over the tolerance.
    pub fn integrate_on_grid<F: FnMut(f64, f64) -> f64>(
        &self,
        mut f: F,
        t0: f64,
        points: &[f64],
        y: f64,
    ) -> Result<SdirkEnd> {
        let mut end = SdirkEnd {
            y,
            worst: 0.0,
            evaluations: 0,
            rejected: 0,
        };
        if points.is_empty() {
            return Ok(end);
        }
        let mut carry = self.start(&mut f, t0, y);
        end.evaluations += 2;
        let mut t = t0;
        for &p in points {
            let stepped = self.step(&mut f, t, p, end.y, carry, &mut end.evaluations);
            end.worst = end.worst.max(stepped.ratio);
            (t, end.y, carry) = (p, stepped.y, stepped.carry);
        }
        if end.y.is_finite() {
            Ok(end)
        } else {
            Err(Error::invalid(format!(
                "the implicit integration on a fixed grid gave a non-finite state by t = {t:.6} s"
            )))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integrator(abs_tol: f64) -> Sdirk {
        Sdirk::new(Tolerances {
            abs_tol,
            rel_tol: 0.0,
            min_step: 1e-14,
            max_steps: 100_000,
        })
    }

    /// The coefficients' order conditions up to order four (b, and the embedded b^ to three),
    /// and the row sums c.
    #[test]
    fn the_coefficients_meet_the_order_conditions() {
        let a = |i: usize, j: usize| {
            if j == i {
                GAMMA
            } else if j < i {
                A[i][j]
            } else {
                0.0
            }
        };
        let b: Vec<f64> = (0..5).map(|j| a(4, j)).collect();
        let b_hat: Vec<f64> = (0..5).map(|j| b[j] - E[j]).collect();
        for i in 0..5 {
            let row: f64 = (0..5).map(|j| a(i, j)).sum();
            assert!((row - C[i]).abs() < 1e-15, "row {i}");
        }
        let c = C;
        let ac: Vec<f64> = (0..5).map(|i| (0..5).map(|j| a(i, j) * c[j]).sum()).collect();
        let sum = |w: &[f64], g: &dyn Fn(usize) -> f64| (0..5).map(|i| w[i] * g(i)).sum::<f64>();
        for (w, order) in [(&b, 4), (&b_hat, 3)] {
            let mut conditions: Vec<(f64, f64)> = vec![(sum(w, &|_| 1.0), 1.0)];
            conditions.push((sum(w, &|i| c[i]), 0.5));
            conditions.push((sum(w, &|i| c[i] * c[i]), 1.0 / 3.0));
            conditions.push((sum(w, &|i| ac[i]), 1.0 / 6.0));
            if order == 4 {
                let aac: Vec<f64> = (0..5).map(|i| (0..5).map(|j| a(i, j) * ac[j]).sum()).collect();
                let acc: Vec<f64> = (0..5).map(|i| (0..5).map(|j| a(i, j) * c[j] * c[j]).sum()).collect();
                conditions.push((sum(w, &|i| c[i].powi(3)), 0.25));
                conditions.push((sum(w, &|i| c[i] * ac[i]), 0.125));
                conditions.push((sum(w, &|i| acc[i]), 1.0 / 12.0));
                conditions.push((sum(w, &|i| aac[i]), 1.0 / 24.0));
            }
            for (k, (got, want)) in conditions.iter().enumerate() {
                assert!(
                    (got - want).abs() < 1e-14,
                    "order {order} condition {k}: {got} vs {want}"
                );
            }
        }
    }

    /// y' = -lambda (y - cos t) - sin t has the solution cos t + (y_0 - 1) e^(-lambda t): stiff
    /// for lambda up to 1e6, across the whole range of h lambda; the end within ten tolerances,
    /// and the replay of the recorded grid bit-equal.
    #[test]
    fn meets_the_tolerance_on_a_stiff_linear_equation_and_replays_its_bits() {
        for lambda in [1.0, 100.0, 1e4, 1e6] {
            for tol in [1e-8, 1e-11] {
                let f = |t: f64, y: f64| -lambda * (y - t.cos()) - t.sin();
                let sdirk = integrator(tol);
                let mut grid = Vec::new();
                let end = sdirk.integrate_recording(f, 0.0, 0.5, 2.0, &mut grid).unwrap();
                let exact = 0.5f64.cos() + (-lambda * 0.5).exp();
                assert!(
                    (end.y - exact).abs() <= 10.0 * tol,
                    "lambda {lambda} tol {tol}: {} vs {exact}",
                    end.y
                );
                let replay = sdirk.integrate_on_grid(f, 0.0, &grid, 2.0).unwrap();
                assert_eq!(replay.y.to_bits(), end.y.to_bits(), "lambda {lambda}");
                assert!(replay.worst <= 1.0);
            }
        }
    }

    /// A nonlinear stiff equation, y' = -k (y^3 - p) with a parameter p: the order (halving h
    /// divides the error by about 16; measured 43 and 18 from 10 steps) and the replay's smoothness in p (its central difference
    /// quotient against the exact sensitivity).
    #[test]
    fn is_of_order_four_and_smooth_in_a_parameter() {
        let k = 50.0;
        let exact = |p: f64| {
            let f = |t: f64, y: f64| -k * (y * y * y - p) * (1.0 + 0.5 * t.sin());
            let n = 20_000;
            crate::integrate::rk4_fixed(f, 0.3, 0.2 / n as f64, n)
        };
        let sdirk = integrator(1e-10);
        let run = |p: f64, n: usize| {
            let grid: Vec<f64> = (1..=n).map(|i| 0.2 * i as f64 / n as f64).collect();
            let f = |t: f64, y: f64| -k * (y * y * y - p) * (1.0 + 0.5 * t.sin());
            sdirk.integrate_on_grid(f, 0.0, &grid, 0.3).unwrap().y
        };
        let reference = exact(0.8);
        let errors: Vec<f64> = [10, 20, 40].iter().map(|&n| (run(0.8, n) - reference).abs()).collect();
        for w in errors.windows(2) {
            let ratio = w[0] / w[1];
            assert!(ratio > 12.0 && ratio < 60.0, "{errors:?}");
        }
        let d = 1e-6;
        let numeric = (run(0.8 + d, 40) - run(0.8 - d, 40)) / (2.0 * d);
        let wanted = (exact(0.8 + d) - exact(0.8 - d)) / (2.0 * d);
        assert!((numeric - wanted).abs() < 1e-6 * wanted.abs(), "{numeric} vs {wanted}");
    }
}
