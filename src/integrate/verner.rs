//! Verner's "most efficient" explicit Runge-Kutta pair of orders 6 and 5 (J. H. Verner,
//! "Numerically optimal Runge-Kutta pairs with interpolants", Numerical Algorithms 53, 2010;
//! the coefficients of his table RKV65.IIIXb.Efficient) for one scalar equation y' = f(t, y),
//! with the zero of f located and made a step's end.
//!
//! Nine stages, the ninth at the step's end on the sixth-order solution (first same as last:
//! eight new evaluations a step); the step propagates the sixth-order solution and the
//! difference to the fifth-order one is the error estimate.
//!
//! **The kink at y' = 0.** What this is for: OpenSim's fibre equation dl_ce/dt = f(t, l_ce)
//! switches from Schutte's shortening to his lengthening force-velocity quadratic where the
//! fibre velocity f crosses zero. f is continuous there, its slope is not, so the solution's
//! second derivative jumps: a step that straddles the crossing is only of low order, and the
//! error estimate (the difference of two solutions with the same low-order error) does not see
//! it. So f is taken as two smooth functions, each side's formula continued across zero
//! (f(t, y, rising)), and every step evaluates all its stages on the side of its start. A
//! step whose end velocity has the other sign (by more than [`Verner::kink_rate`]) is cut at
//! the crossing: the time s within the step at which a step from its start to s ends with
//! |f| <= `kink_rate`, found by the Illinois variant of false position on the end velocity of
//! trial steps (eight evaluations each; the end velocity is smooth in s, one formula). The
//! next step starts on the other side. Both are needed: a cut alone leaves the last stages of
//! the step to the crossing (this pair has three at c = 0.9725-1 with weights of +-176, whose
//! states are off the solution by more than their distance from the crossing) on the wrong
//! formula, which is worse than no location (the tests' kinked equation).
//!
//! The adaptive run records s as a grid point; a replay on a grid applies the same rules to
//! each of its steps (a step of the grid that straddles a crossing is cut there), so the
//! replay of a recorded grid gives the recording's bits (the step recorded to s ends with
//! |f| <= `kink_rate`, which is no crossing, and the side changes there by the same rule), and
//! a replay at another parameter of f (the active state of a search) has its own crossing
//! located. Its end is a continuous function of such a parameter: where the crossing moves
//! onto a grid point, the cut moves to the step's end and vanishes; the threshold (a crossing
//! within `kink_rate` of zero velocity is not cut) leaves jumps of the order of the kink's
//! jump of y'' times (kink_rate / y'')^2, far below rounding for the fibres.

use super::{Tolerances, SIXTH_ROOT_GROWTH};
use crate::{Error, Result};

/// The stages' times within a step (of h).
const C: [f64; 9] = [0.0, 0.06, 0.09593333333333333, 0.1439, 0.4973, 0.9725, 0.9995, 1.0, 1.0];

/// The coefficients a_ij (row i, the stages j < i); the last row is the weights b.
const A: [[f64; 8]; 9] = [
    [0.0; 8],
    [0.06, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.019239962962962962, 0.07669337037037037, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.035975, 0.0, 0.107925, 0.0, 0.0, 0.0, 0.0, 0.0],
    [
        1.3186834152331484,
        0.0,
        -5.042058063628562,
        4.220674648395414,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        -41.872591664327516,
        0.0,
        159.4325621631375,
        -122.11921356501003,
        5.531743066200054,
        0.0,
        0.0,
        0.0,
    ],
    [
        -54.430156935316504,
        0.0,
        207.06725136501848,
        -158.61081378459,
        6.991816585950242,
        -0.018597231062203234,
        0.0,
        0.0,
    ],
    [
        -54.66374178728198,
        0.0,
        207.95280625538936,
        -159.2889574744995,
        7.018743740796944,
        -0.018338785905045722,
        -0.0005119484997882099,
        0.0,
    ],
    [
        0.03438957868357036,
        0.0,
        0.0,
        0.2582624555633503,
        0.4209371189673537,
        4.40539646966931,
        -176.48311902429865,
        172.36413340141507,
    ],
];

/// b^ - b: the weights of the error estimate (the fifth-order solution less the sixth's).
const E: [f64; 9] = [
    0.014710097800254536,
    0.0,
    0.0,
    -0.033151232611697924,
    0.04853110633560249,
    -3.5988172446704234,
    176.48311902429865,
    -172.97125289059287,
    0.056861139440475696,
];

/// Most trial steps of one crossing's location before the step is taken whole.
const KINK_ITERATIONS: usize = 30;
/// Most crossings cut out of one step of a replayed grid (the rest of it is then taken whole).
const MAX_CUTS: usize = 4;

/// The end of an integration and its cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VernerEnd {
    /// y at the last point.
    pub y: f64,
    /// The largest error estimate over the tolerance among the steps (<= 1: every step met it).
    pub worst: f64,
    /// Evaluations of f.
    pub evaluations: usize,
    /// Steps taken (accepted and refused; a crossing's trial steps not counted).
    pub steps: usize,
    /// Crossings of y' = 0 located and made an accepted step's end.
    pub kinks: usize,
}

/// One step's result.
#[derive(Debug, Clone, Copy)]
struct Stepped {
    /// The sixth-order end.
    y: f64,
    /// The error estimate over the tolerance (1e10 where the step left the finite numbers).
    ratio: f64,
    /// f at the end on the step's side (the next step's first stage if it keeps the side).
    rate: f64,
}

/// Where a step starts: the time, the state, f there on the side the step keeps, and that
/// side (true: the formula of y' >= 0).
#[derive(Debug, Clone, Copy)]
struct At {
    t: f64,
    y: f64,
    rate: f64,
    rising: bool,
}

/// Verner's 6(5) pair for one scalar equation with the zero of y' located: tolerances and
/// the rate below which y' counts as at its zero (no work memory).
///
/// f is called as f(t, y, rising): y' on the side of y' = 0 given by `rising` (true: the
/// formula of y' > 0), continued across zero; an equation without a kink there ignores it.
#[derive(Debug, Clone)]
pub struct Verner {
    tol: Tolerances,
    kink_rate: f64,
}

impl Verner {
    /// An integrator with the tolerances `tol` (abs_tol in the units of y, per step) and the
    /// rate `kink_rate` (units of y per s) within which of zero y' counts as at its zero
    /// (infinite: no crossing located, every step on the first step's side).
    pub fn new(tol: Tolerances, kink_rate: f64) -> Self {
        Self { tol, kink_rate }
    }

    /// The tolerances in use.
    pub fn tolerances(&self) -> Tolerances {
        self.tol
    }

    /// The rate within which of zero y' counts as at its zero (units of y per s).
    pub fn kink_rate(&self) -> f64 {
        self.kink_rate
    }

    /// One step from `at` to `t_next`, every stage on the start's side: eight evaluations.
    fn step<F: FnMut(f64, f64, bool) -> f64>(&self, f: &mut F, at: At, t_next: f64) -> Stepped {
        let (t, y) = (at.t, at.y);
        let h = t_next - t;
        let mut k = [0.0; 9];
        k[0] = at.rate;
        let mut next = y;
        for i in 1..9 {
            let sum: f64 = A[i].iter().zip(&k[..i]).map(|(a, k)| a * k).sum();
            // the last two stages are at the end itself (c = 1): its time is t_next's bits
            let ti = if i >= 7 { t_next } else { t + C[i] * h };
            // the last stage's state is the sixth-order end (first same as last)
            next = y + h * sum;
            k[i] = f(ti, next, at.rising);
        }
        let err = h * E.iter().zip(&k).map(|(e, k)| e * k).sum::<f64>();
        let scale = self.tol.abs_tol + self.tol.rel_tol * y.abs().max(next.abs());
        let ratio = err.abs() / scale;
        Stepped {
            y: next,
            ratio: if next.is_finite() && k[8].is_finite() && ratio.is_finite() {
                ratio
            } else {
                1e10
            },
            rate: k[8],
        }
    }

    /// The start of a step at (t, y), where the step before ended with `rate` on the side
    /// `rising`: the side of the sign of `rate`, and where |rate| <= `kink_rate` (the step
    /// before ended at a crossing) the other side than before; f evaluated again where the
    /// side changes.
    fn start<F: FnMut(f64, f64, bool) -> f64>(
        &self,
        f: &mut F,
        (t, y, rate): (f64, f64, f64),
        rising: bool,
        evaluations: &mut usize,
    ) -> At {
        if self.kink_rate.is_infinite() {
            return At { t, y, rate, rising };
        }
        let side = if rate.abs() <= self.kink_rate {
            !rising
        } else {
            rate > 0.0
        };
        if side == rising {
            return At { t, y, rate, rising };
        }
        *evaluations += 1;
        At {
            t,
            y,
            rate: f(t, y, side),
            rising: side,
        }
    }

    /// Whether a step from `at` that ends with the rate `end` (on its side) crosses y' = 0:
    /// the end's sign is not the side's, by more than `kink_rate`.
    fn crosses(&self, at: &At, end: f64) -> bool {
        (end > 0.0) != at.rising && end.abs() > self.kink_rate
    }

    /// The time s in (at.t, t_end) at which the step from `at` (on its side) ends with |f| <=
    /// `kink_rate`, with that step, given the step to t_end whose end rate `end_rate` has the
    /// other sign; None where the start's rate does not bracket the zero with it or the false
    /// position does not get there in [`KINK_ITERATIONS`] trial steps. A function of its
    /// arguments alone (the adaptive run and a replay find the same s).
    fn crossing<F: FnMut(f64, f64, bool) -> f64>(
        &self,
        f: &mut F,
        at: At,
        (t_end, end_rate): (f64, f64),
        evaluations: &mut usize,
    ) -> Option<(f64, Stepped)> {
        if at.rate * end_rate >= 0.0 {
            return None;
        }
        // the bracket: (time, end rate) on the start's side and on the other
        let (mut near, mut far) = ((at.t, at.rate), (t_end, end_rate));
        // which end was kept last (Illinois: an end kept twice has its value halved)
        let mut kept = 0i8;
        for _ in 0..KINK_ITERATIONS {
            let mut s = near.0 - near.1 * (far.0 - near.0) / (far.1 - near.1);
            if !(s > near.0.min(far.0) && s < near.0.max(far.0)) {
                s = 0.5 * (near.0 + far.0);
            }
            if s == near.0 || s == far.0 {
                return None;
            }
            let stepped = self.step(f, at, s);
            *evaluations += 8;
            let g = stepped.rate;
            if !g.is_finite() {
                return None;
            }
            if g.abs() <= self.kink_rate {
                return Some((s, stepped));
            }
            if g * at.rate > 0.0 {
                near = (s, g);
                if kept == 1 {
                    far.1 *= 0.5;
                }
                kept = 1;
            } else {
                far = (s, g);
                if kept == -1 {
                    near.1 *= 0.5;
                }
                kept = -1;
            }
        }
        None
    }

    /// The step from `at` to `t_next` with a crossing of y' = 0 cut out: the first piece (to
    /// the crossing) where there is one, else the whole step. Returns the piece's end time
    /// and its step.
    fn piece<F: FnMut(f64, f64, bool) -> f64>(
        &self,
        f: &mut F,
        at: At,
        t_next: f64,
        evaluations: &mut usize,
    ) -> (f64, Stepped) {
        let whole = self.step(f, at, t_next);
        *evaluations += 8;
        if whole.ratio < 1e10 && self.crosses(&at, whole.rate) {
            if let Some(cut) = self.crossing(f, at, (t_next, whole.rate), evaluations) {
                return cut;
            }
        }
        (t_next, whole)
    }

    /// The first step's start at (t0, y): f on the side of y' > 0, and again on the other
    /// side where it is negative.
    fn first<F: FnMut(f64, f64, bool) -> f64>(&self, f: &mut F, t0: f64, y: f64, evaluations: &mut usize) -> At {
        let rate = f(t0, y, true);
        *evaluations += 1;
        if rate < 0.0 {
            *evaluations += 1;
            return At {
                t: t0,
                y,
                rate: f(t0, y, false),
                rising: false,
            };
        }
        At {
            t: t0,
            y,
            rate,
            rising: true,
        }
    }

    /// Integrates from `t0` to `t1` adaptively from `y`, starting with a step of `h0` (s; 0:
    /// a quarter of the span), and appends the end time of every accepted step to `points`
    /// (the last is `t1`); a step that crosses y' = 0 ends at the crossing.
    pub fn integrate_recording<F: FnMut(f64, f64, bool) -> f64>(
        &self,
        mut f: F,
        t0: f64,
        t1: f64,
        y: f64,
        h0: f64,
        points: &mut Vec<f64>,
    ) -> Result<VernerEnd> {
        let mut end = VernerEnd {
            y,
            worst: 0.0,
            evaluations: 0,
            steps: 0,
            kinks: 0,
        };
        let span = t1 - t0;
        if span <= 0.0 {
            return Ok(end);
        }
        let mut at = self.first(&mut f, t0, y, &mut end.evaluations);
        let mut h = if h0 > 0.0 { h0.min(span) } else { span / 4.0 };
        loop {
            let last = h >= (t1 - at.t) * (1.0 - 1e-12);
            // the step is the difference of two representable times, as the replay takes it
            let t_next = if last { t1 } else { at.t + h };
            h = t_next - at.t;
            let (reached, stepped) = self.piece(&mut f, at, t_next, &mut end.evaluations);
            end.steps += 1;
            let ratio = stepped.ratio;
            if ratio <= 1.0 {
                end.worst = end.worst.max(ratio);
                end.kinks += usize::from(reached != t_next);
                end.y = stepped.y;
                points.push(reached);
                if reached == t1 {
                    return Ok(end);
                }
                at = self.start(
                    &mut f,
                    (reached, stepped.y, stepped.rate),
                    at.rising,
                    &mut end.evaluations,
                );
                // after a cut, the step that was tried is tried again from the crossing
                if reached == t_next {
                    h *= SIXTH_ROOT_GROWTH.factor(ratio);
                }
            } else {
                // refused: the whole step, or the piece to its crossing
                h = (reached - at.t) * (0.9 * ratio.powf(-1.0 / 6.0)).clamp(0.1, 0.9);
                if h < self.tol.min_step {
                    return Err(Error::invalid(format!(
                        "the integration failed at t = {:.6} s: the step fell below {:.1e} s \
                         (a state is not finite or the equation is too stiff)",
                        at.t, self.tol.min_step
                    )));
                }
            }
            if end.steps > self.tol.max_steps {
                return Err(Error::invalid(format!(
                    "the integration failed at t = {:.6} s: more than {} steps",
                    at.t, self.tol.max_steps
                )));
            }
        }
    }

    /// Integrates from `t0` through the increasing times `points` (the last is the end) with
    /// no error control, each step that crosses y' = 0 cut at the crossing (at most
    /// [`MAX_CUTS`] times a step): replaying a grid that [`Verner::integrate_recording`]
    /// recorded for the same f gives its bits. `worst` is the largest error estimate over
    /// the tolerance.
    pub fn integrate_on_grid<F: FnMut(f64, f64, bool) -> f64>(
        &self,
        mut f: F,
        t0: f64,
        points: &[f64],
        y: f64,
    ) -> Result<VernerEnd> {
        let mut end = VernerEnd {
            y,
            worst: 0.0,
            evaluations: 0,
            steps: 0,
            kinks: 0,
        };
        if points.is_empty() {
            return Ok(end);
        }
        let mut at = self.first(&mut f, t0, y, &mut end.evaluations);
        for &p in points {
            let mut cuts = 0;
            loop {
                let (reached, stepped) = if cuts < MAX_CUTS {
                    self.piece(&mut f, at, p, &mut end.evaluations)
                } else {
                    end.evaluations += 8;
                    (p, self.step(&mut f, at, p))
                };
                end.steps += 1;
                end.worst = end.worst.max(stepped.ratio);
                end.y = stepped.y;
                at = self.start(
                    &mut f,
                    (reached, stepped.y, stepped.rate),
                    at.rising,
                    &mut end.evaluations,
                );
                if reached == p {
                    break;
                }
                cuts += 1;
                end.kinks += 1;
            }
        }
        if end.y.is_finite() {
            Ok(end)
        } else {
            Err(Error::invalid(format!(
                "the integration on a fixed grid gave a non-finite state by t = {:.6} s",
                at.t
            )))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integrator(abs_tol: f64, kink_rate: f64) -> Verner {
        Verner::new(
            Tolerances {
                abs_tol,
                rel_tol: 0.0,
                min_step: 1e-14,
                max_steps: 100_000,
            },
            kink_rate,
        )
    }

    /// The coefficients: the row sums are c, the last row (b) is the ninth stage's (first same
    /// as last), and the quadrature conditions sum b c^(q-1) = 1/q hold to q = 6 for b and to
    /// q = 5 (not 6) for the embedded b^ = b + E.
    #[test]
    fn the_coefficients_meet_the_row_sums_and_quadrature_conditions() {
        for i in 0..9 {
            let row: f64 = A[i].iter().sum();
            assert!((row - C[i]).abs() < 1e-13, "row {i}: {row} vs {}", C[i]);
        }
        let b: Vec<f64> = (0..9).map(|j| if j < 8 { A[8][j] } else { 0.0 }).collect();
        let b_hat: Vec<f64> = (0..9).map(|j| b[j] + E[j]).collect();
        for q in 1..=6 {
            let of = |w: &[f64]| (0..9).map(|j| w[j] * C[j].powi(q - 1)).sum::<f64>();
            let want = 1.0 / q as f64;
            assert!((of(&b) - want).abs() < 1e-12, "b, q = {q}: {}", of(&b));
            if q <= 5 {
                assert!((of(&b_hat) - want).abs() < 1e-12, "b^, q = {q}: {}", of(&b_hat));
            } else {
                assert!((of(&b_hat) - want).abs() > 1e-6, "b^ is of order 5, not 6");
            }
        }
    }

    /// y' = cos 5t - y^2 e^(sin 3t) over [0, 3] has no closed form: the fixed-grid end
    /// against 2,000 steps for 8 to 64 steps; halving the step divides the error by at least
    /// 50 (sixth order; measured 150-193, the seventh-order terms of the optimised pair still
    /// above the sixth's), and one step's error estimate falls by 2^6 = 64 with h (the
    /// fifth-order solution's local error; measured 100, 86, 76 from h = 0.2).
    #[test]
    fn is_of_order_six_with_an_estimate_of_order_five() {
        let f = |t: f64, y: f64, _: bool| (5.0 * t).cos() - y * y * (3.0 * t).sin().exp();
        let verner = integrator(1e-12, 0.0);
        let run = |n: usize| {
            let grid: Vec<f64> = (1..=n).map(|i| 3.0 * i as f64 / n as f64).collect();
            verner.integrate_on_grid(f, 0.0, &grid, 1.0).unwrap()
        };
        let reference = run(2_000).y;
        let errors: Vec<f64> = [8, 16, 32, 64].iter().map(|&n| (run(n).y - reference).abs()).collect();
        for w in errors.windows(2) {
            let ratio = w[0] / w[1];
            assert!(ratio > 50.0 && ratio < 400.0, "{errors:?}");
        }
        let estimate = |h: f64| {
            let mut g = f;
            let at = At {
                t: 0.0,
                y: 1.0,
                rate: f(0.0, 1.0, true),
                rising: true,
            };
            verner.step(&mut g, at, h).ratio * 1e-12
        };
        let estimates: Vec<f64> = [0.2, 0.1, 0.05, 0.025].iter().map(|&h| estimate(h)).collect();
        println!("errors {errors:?}, estimates {estimates:?}");
        for w in estimates.windows(2) {
            let ratio = w[0] / w[1];
            assert!(ratio > 50.0 && ratio < 130.0, "estimates {estimates:?}");
        }
    }

    /// y' = k(t - y) with k = k_s = 10 1/s while y' < 0 and k_l = 100 1/s after: from
    /// y(0) = y0 > 0 the velocity crosses zero at t_c = ln(1 + k_s y0) / k_s, where y'' jumps
    /// from k_s to k_l; then y = t - (1 - e^(-k_l (t - t_c))) / k_l. The exact end at `t`.
    fn kinked(y0: f64, t: f64) -> f64 {
        let (ks, kl) = (10.0, 100.0);
        let tc = (1.0 + ks * y0).ln() / ks;
        if t <= tc {
            t - 1.0 / ks + (y0 + 1.0 / ks) * (-ks * t).exp()
        } else {
            t - (1.0 - (-kl * (t - tc)).exp()) / kl
        }
    }

    /// The kinked equation's two sides, each continued across y' = 0.
    fn kinked_rate(t: f64, y: f64, rising: bool) -> f64 {
        (if rising { 100.0 } else { 10.0 }) * (t - y)
    }

    /// The kinked equation as one function (no sides): what an integrator without them sees.
    fn kinked_alone(t: f64, y: f64, _: bool) -> f64 {
        kinked_rate(t, y, t - y > 0.0)
    }

    /// On the kinked equation: adaptively at 1e-11, the crossing is a recorded point at t_c,
    /// the end within ten tolerances, and the replay of the recorded grid bit-equal; on a
    /// fixed grid of 5 ms steps (h k_l = 0.5) the located crossing with the sides continued
    /// meets ten tolerances (measured 6e-11) where the pair without the location misses by
    /// 100 times more (6e-7: its estimate does not see the kink), and so does the crossing
    /// located on the function alone (1.6e-6: the last stages of the step to the crossing, at
    /// c = 0.9995 and 1 with weights of +-176, fall on the other side of it); a replay from
    /// other starts on the adaptive grid (their crossings elsewhere) locates its own crossing
    /// and meets the tolerance too.
    #[test]
    fn the_crossing_of_zero_velocity_ends_a_step_and_the_end_meets_the_tolerance() {
        let tol = 1e-11;
        let (y0, span): (f64, f64) = (0.02, 0.05);
        let tc = (1.0 + 10.0 * y0).ln() / 10.0;
        let exact = kinked(y0, span);
        let located = integrator(tol, 1e-9);
        let mut grid = Vec::new();
        let end = located
            .integrate_recording(kinked_rate, 0.0, span, y0, 0.0, &mut grid)
            .unwrap();
        assert_eq!(end.kinks, 1);
        assert!((end.y - exact).abs() < 10.0 * tol, "{} vs {exact}", end.y);
        let nearest = grid.iter().map(|p| (p - tc).abs()).fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-9, "no grid point at the crossing {tc}: {grid:?}");
        let replay = located.integrate_on_grid(kinked_rate, 0.0, &grid, y0).unwrap();
        assert_eq!(replay.y.to_bits(), end.y.to_bits());
        assert_eq!(replay.worst.to_bits(), end.worst.to_bits());
        assert_eq!(replay.kinks, 0, "the recorded crossing is a step's end already");

        // on a fixed grid of 5 ms steps: with the sides, without the location, and located
        // on the function alone
        let coarse: Vec<f64> = (1..=10).map(|i| 0.005 * i as f64).collect();
        let miss = |verner: &Verner, f: fn(f64, f64, bool) -> f64| {
            (verner.integrate_on_grid(f, 0.0, &coarse, y0).unwrap().y - exact).abs()
        };
        let sides = miss(&located, kinked_rate);
        let blind = miss(&integrator(tol, f64::INFINITY), kinked_alone);
        let alone = miss(&located, kinked_alone);
        println!("on 5 ms steps: located {sides:.1e}; without {blind:.1e}, on the function alone {alone:.1e}");
        assert!(sides < 10.0 * tol, "{sides:.1e}");
        assert!(
            blind > 100.0 * sides.max(tol) && alone > 100.0 * sides.max(tol),
            "{blind:.1e} {alone:.1e}"
        );

        for z0 in [0.018, 0.0199, 0.021, 0.025] {
            let replay = located.integrate_on_grid(kinked_rate, 0.0, &grid, z0).unwrap();
            assert_eq!(replay.kinks, 1, "z0 {z0}");
            let exact = kinked(z0, span);
            assert!(
                (replay.y - exact).abs() < 10.0 * tol,
                "z0 {z0}: {} vs {exact}",
                replay.y
            );
        }
    }

    /// The replay's end is monotone in the start (as the exact solution is) and continuous as
    /// the crossing moves across the grid's points: a scan of starts whose crossings pass
    /// through several steps of a fixed grid, every end within the tolerance of the exact one
    /// and no end below its predecessor.
    #[test]
    fn the_replays_end_is_monotone_and_continuous_as_the_crossing_moves_through_the_grid() {
        let verner = integrator(1e-11, 1e-9);
        let grid: Vec<f64> = (1..=25).map(|i| 0.002 * i as f64).collect();
        let mut previous = f64::NEG_INFINITY;
        let mut worst: f64 = 0.0;
        for i in 0..=400 {
            let y0 = 0.01 + 0.02 * i as f64 / 400.0;
            let end = verner.integrate_on_grid(kinked_rate, 0.0, &grid, y0).unwrap();
            let exact = kinked(y0, 0.05);
            worst = worst.max((end.y - exact).abs());
            assert!((end.y - exact).abs() < 1e-10, "y0 {y0}: {} vs {exact}", end.y);
            assert!(end.y > previous, "y0 {y0}: {} after {previous}", end.y);
            previous = end.y;
        }
        println!("worst {worst:.1e}");
    }

    /// A stiff-ish linear equation with a moving target, y' = -lambda (y - cos 20 t), across
    /// tolerances: the adaptive end within ten tolerances of the exact one and its replay
    /// bit-equal (no crossing involved where the velocity keeps its sign; crossings where it
    /// turns, at lambda = 20 several).
    #[test]
    fn meets_the_tolerance_and_replays_its_bits() {
        for lambda in [20.0, 500.0, 5000.0] {
            for tol in [1e-8, 1e-11] {
                let f = |t: f64, y: f64, _: bool| -lambda * (y - (20.0 * t).cos());
                let verner = integrator(tol, 1e-9);
                let mut grid = Vec::new();
                let end = verner.integrate_recording(f, 0.0, 0.5, 2.0, 0.0, &mut grid).unwrap();
                // y = a cos 20t + b sin 20t + c e^(-lambda t)
                let (w, l) = (20.0f64, lambda);
                let (a, b) = (l * l / (l * l + w * w), l * w / (l * l + w * w));
                let exact = a * (w * 0.5).cos() + b * (w * 0.5).sin() + (2.0 - a) * (-l * 0.5).exp();
                assert!(
                    (end.y - exact).abs() <= 10.0 * tol * end.steps as f64,
                    "lambda {lambda} tol {tol}: {} vs {exact}",
                    end.y
                );
                let replay = verner.integrate_on_grid(f, 0.0, &grid, 2.0).unwrap();
                assert_eq!(replay.y.to_bits(), end.y.to_bits(), "lambda {lambda} tol {tol}");
                assert!(replay.worst <= 1.0);
            }
        }
    }
}
