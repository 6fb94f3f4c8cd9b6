//! Fitting the triphasic movement model to measured positions (Happee 1994, Fig. 5): Gauss-
//! Newton with a Levenberg-Marquardt term over q0, T1 and the blocks' heights, starts and
//! widths, from start values read off the data.
//!
//! Start values: q_a and q_b are the means of the first and last 5 % of the samples, the
//! amplitude A = q_b - q_a; the onset t_on is the first sample 5 % of A away from q_a and t_95
//! the first 95 % of the way; D = t_95 - t_on. A bang-bang movement of duration D needs
//! acceleration 4 A / D^2 for D/2 and the opposite for D/2: block 1 of height 4 A / D^2 from
//! t_on - T1 for D/2, block 2 after it for D/2, block 3 after that for D/4 at a tenth of
//! block 1's height (the final agonist burst), block 2's height set so the velocity ends at
//! zero. T1 starts at D/16, D/8 and D/4; the best fit of the three is kept. The blocks follow
//! each other: blocks 2 and 3 start a gap >= 0 after the previous block ends (the fitted
//! gaps are usually zero: contiguous blocks, as in the paper's Fig. 5).

use super::checks::require_samples;
use super::report::{MethodReport, SmoothingReport};
use super::triphasic_model::TriphasicParameters;
use super::{Smoothed, Smoother};
use crate::optimise::{minimise, LeastSquares, LevenbergMarquardt};
use crate::{Error, Result};

/// The triphasic movement model fitted to one DOF (a single goal-directed movement from rest
/// to rest). Any sampling; q, q', q'' are the fitted model's exact response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triphasic {
    /// Most Levenberg-Marquardt iterations per start.
    pub max_iterations: usize,
    /// Shortest block (s). A short, high final burst moves the arm almost like a longer, lower
    /// one, so noise can drive the fit to a spike in the input; bursts of a triphasic EMG
    /// pattern last tens of milliseconds. Default 0.02 s.
    pub min_width: f64,
    /// Smallest T1 (s). Default 0: any T1 the data support. A T1 shorter than the muscles'
    /// excitation and activation time constants gives an acceleration onset the muscles
    /// cannot deliver (infeasible samples in the inverse); see docs/smoothing.md.
    pub min_t1: f64,
}

impl Default for Triphasic {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            min_width: 0.02,
            min_t1: 0.0,
        }
    }
}

struct Fit<'a> {
    time: &'a [f64],
    data: &'a [f64],
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl LeastSquares for Fit<'_> {
    fn parameters(&self) -> usize {
        11
    }
    fn residuals(&self) -> usize {
        self.time.len()
    }
    fn lower(&self) -> &[f64] {
        &self.lower
    }
    fn upper(&self) -> &[f64] {
        &self.upper
    }
    fn evaluate(&self, x: &[f64], r: &mut [f64]) -> Result<()> {
        let p = from_ordered(x);
        for ((ri, &t), &q) in r.iter_mut().zip(self.time).zip(self.data) {
            *ri = p.evaluate(t)[0] - q;
        }
        Ok(())
    }
}

/// The parameters from the fit's vector [q0, T1, h1, s1, w1, h2, g1, w2, h3, g2, w3], where
/// block k + 1 starts a gap g_k >= 0 after block k ends: the blocks follow each other and do
/// not overlap (overlapping blocks would make a four-level input the model does not mean).
fn from_ordered(x: &[f64]) -> TriphasicParameters {
    let mut v = x.to_vec();
    v[6] = x[3] + x[4] + x[6];
    v[9] = v[6] + x[7] + x[9];
    TriphasicParameters::from_vector(&v)
}

/// The fit's vector of `p` (blocks in order, without overlap).
fn to_ordered(p: &TriphasicParameters) -> Vec<f64> {
    let mut v = p.to_vector();
    v[9] = (v[9] - v[6] - v[7]).max(0.0);
    v[6] = (v[6] - v[3] - v[4]).max(0.0);
    v
}

/// Start values from the data (see the module's documentation), for T1 = `t1`.
pub(crate) fn start_values(time: &[f64], q: &[f64], t1: f64) -> TriphasicParameters {
    let n = q.len();
    let edge = (n / 20).max(1);
    let qa = q[..edge].iter().sum::<f64>() / edge as f64;
    let qb = q[n - edge..].iter().sum::<f64>() / edge as f64;
    let a = qb - qa;
    let at = |fraction: f64| {
        q.iter()
            .position(|v| (v - qa).abs() >= fraction * a.abs())
            .map_or(time[0], |j| time[j])
    };
    let (t_on, t_95) = (at(0.05), at(0.95));
    let span = time[n - 1] - time[0];
    let d = (t_95 - t_on).max(span / 20.0);
    let h1 = 4.0 * a / (d * d);
    let (w1, w2, w3) = (0.5 * d, 0.5 * d, 0.25 * d);
    let h3 = 0.1 * h1;
    let h2 = -(h1 * w1 + h3 * w3) / w2;
    let s1 = t_on - t1;
    TriphasicParameters {
        initial: qa,
        t1,
        blocks: [
            super::Block {
                height: h1,
                start: s1,
                width: w1,
            },
            super::Block {
                height: h2,
                start: s1 + w1,
                width: w2,
            },
            super::Block {
                height: h3,
                start: s1 + w1 + w2,
                width: w3,
            },
        ],
    }
}

impl Triphasic {
    /// The fitted parameters, the cost r.r and the iterations of the best of the three starts.
    pub fn fit(&self, time: &[f64], position: &[f64]) -> Result<(TriphasicParameters, f64, usize)> {
        require_samples(time, position, 22, "the triphasic model", "twice its 11 parameters")?;
        let n = time.len();
        let span = time[n - 1] - time[0];
        let dt_min = (1..n).map(|j| time[j] - time[j - 1]).fold(f64::INFINITY, f64::min);
        let min_t1 = self.min_t1.max(0.1 * dt_min.min(1e-3));
        if !(min_t1 < 0.5 * span) {
            return Err(Error::invalid(format!(
                "the smallest T1 ({min_t1} s) must be below half the record ({span} s)"
            )));
        }
        let mut lower = vec![f64::NEG_INFINITY, min_t1];
        let mut upper = vec![f64::INFINITY, span];
        // block 1: start; blocks 2 and 3: the gap after the previous block
        let min_width = self.min_width.clamp(0.0, 0.1 * span);
        lower.extend([f64::NEG_INFINITY, time[0] - span, min_width]);
        upper.extend([f64::INFINITY, time[n - 1], 2.0 * span]);
        for _ in 0..2 {
            lower.extend([f64::NEG_INFINITY, 0.0, min_width]);
            upper.extend([f64::INFINITY, span, 2.0 * span]);
        }
        let problem = Fit {
            time,
            data: position,
            lower,
            upper,
        };
        let settings = LevenbergMarquardt {
            max_iterations: self.max_iterations,
            difference_step: 1e-7,
            cost_tolerance: 1e-12,
            ..Default::default()
        };
        let guess = start_values(time, position, 1.0);
        let d = guess.blocks[0].width * 2.0;
        let mut best: Option<(Vec<f64>, f64, usize)> = None;
        for t1 in [d / 16.0, d / 8.0, d / 4.0] {
            let mut x0 = to_ordered(&start_values(time, position, t1.max(min_t1)));
            for k in [4, 7, 10] {
                x0[k] = x0[k].max(min_width);
            }
            let report = minimise(&problem, &x0, &settings, |_| true)?;
            if best.as_ref().is_none_or(|b| report.cost < b.1) {
                best = Some((report.x, report.cost, report.iterations));
            }
        }
        let (x, cost, iterations) = best.ok_or_else(|| Error::invalid("the triphasic fit did not run"))?;
        Ok((from_ordered(&x), cost, iterations))
    }
}

impl Smoother for Triphasic {
    fn name(&self) -> &'static str {
        "triphasic"
    }

    fn smooth(&self, time: &[f64], position: &[f64]) -> Result<Smoothed> {
        let (p, _, iterations) = self.fit(time, position)?;
        let n = time.len();
        let (mut q, mut qd, mut qdd) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
        for &t in time {
            let [a, b, c] = p.evaluate(t);
            q.push(a);
            qd.push(b);
            qdd.push(c);
        }
        Ok(Smoothed {
            report: SmoothingReport {
                rms_residual: super::rms_difference(&q, position),
                method: MethodReport::Triphasic {
                    t1: p.t1,
                    blocks: p.blocks,
                    initial: p.initial,
                    iterations,
                },
            },
            position: q,
            velocity: qd,
            acceleration: qdd,
        })
    }
}
