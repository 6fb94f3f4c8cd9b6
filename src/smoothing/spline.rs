//! Woltring's (1986) GCVSPL idea for m = 3: the quintic smoothing spline, its smoothing chosen
//! by generalised cross-validation, a known noise variance or effective degrees of freedom.

use super::checks::require_samples;
use super::report::{MethodReport, SmoothingReport};
use super::state_space::{fit, Pass};
use super::{Smoothed, Smoother};
use crate::{Error, Result};

/// How the spline's smoothing lambda is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Selection {
    /// Minimise the GCV score V = n RSS / (n - trace A)^2 (Craven and Wahba 1979).
    Gcv,
    /// A known noise variance sigma^2 (rad^2 or m^2): minimise the unbiased risk
    /// RSS/n + 2 sigma^2 trace(A)/n - sigma^2 (Woltring's mode 3).
    Variance(f64),
    /// A given number of effective degrees of freedom trace(A), in (3, n).
    DegreesOfFreedom(f64),
    /// A given lambda (s^5), penalty lambda * integral q'''^2 dt.
    Lambda(f64),
}

/// The quintic smoothing spline: minimises sum (y_i - q(t_i))^2 + lambda * integral q'''^2 dt.
/// Any sampling (uniform or not); q, q', q'' are the spline's own values at the samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuinticSpline {
    /// How lambda is chosen.
    pub selection: Selection,
}

impl Default for QuinticSpline {
    fn default() -> Self {
        Self {
            selection: Selection::Gcv,
        }
    }
}

/// log10 of the smallest and largest lambda searched (scaled units: time in mean intervals).
const RANGE: (f64, f64) = (-8.0, 14.0);

impl Smoother for QuinticSpline {
    fn name(&self) -> &'static str {
        "spline"
    }

    fn smooth(&self, time: &[f64], position: &[f64]) -> Result<Smoothed> {
        require_samples(
            time,
            position,
            6,
            "the quintic spline",
            "2m = 6 for a spline of degree 5",
        )?;
        let n = time.len();
        let h = (time[n - 1] - time[0]) / (n - 1) as f64;
        let tau: Vec<f64> = time.iter().map(|t| (t - time[0]) / h).collect();
        let mean = position.iter().sum::<f64>() / n as f64;
        let scale = position.iter().fold(0.0f64, |m, q| m.max((q - mean).abs())).max(1e-300);
        let y: Vec<f64> = position.iter().map(|q| (q - mean) / scale).collect();
        let nf = n as f64;
        let log_lambda = match self.selection {
            Selection::Gcv => minimise_log(|l| {
                let p = fit(&tau, &y, 10f64.powf(l), true);
                nf * p.rss / (nf - p.trace).max(1e-12).powi(2)
            }),
            Selection::Variance(v) => {
                if !(v.is_finite() && v > 0.0) {
                    return Err(Error::invalid(format!(
                        "the noise variance must be > 0 (rad^2 or m^2), got {v}"
                    )));
                }
                let s2 = v / (scale * scale);
                minimise_log(|l| {
                    let p = fit(&tau, &y, 10f64.powf(l), true);
                    p.rss / nf + 2.0 * s2 * p.trace / nf - s2
                })
            }
            Selection::DegreesOfFreedom(d) => {
                if !(d > 3.0 && d < nf) {
                    return Err(Error::invalid(format!(
                        "the effective degrees of freedom must lie in (3, {n}) (3: a quadratic, {n}: interpolation), got {d}"
                    )));
                }
                bisect_log(|l| fit(&tau, &y, 10f64.powf(l), true).trace - d)
            }
            Selection::Lambda(l) => {
                if !(l.is_finite() && l > 0.0) {
                    return Err(Error::invalid(format!("lambda must be > 0 (s^5), got {l}")));
                }
                (l / h.powi(5)).log10()
            }
        };
        let pass = fit(&tau, &y, 10f64.powf(log_lambda), true);
        Ok(output(&pass, position, mean, scale, h, log_lambda, self.selection))
    }
}

fn output(pass: &Pass, data: &[f64], mean: f64, scale: f64, h: f64, log_lambda: f64, selection: Selection) -> Smoothed {
    let position: Vec<f64> = pass.states.iter().map(|s| mean + scale * s[0]).collect();
    let velocity = pass.states.iter().map(|s| scale * s[1] / h).collect();
    let acceleration = pass.states.iter().map(|s| scale * s[2] / (h * h)).collect();
    let n = data.len() as f64;
    let lambda = 10f64.powf(log_lambda) * h.powi(5);
    let report = SmoothingReport {
        rms_residual: super::rms_difference(&position, data),
        method: MethodReport::Spline {
            selection,
            lambda,
            degrees_of_freedom: pass.trace,
            gcv: n * pass.rss * scale * scale / (n - pass.trace).max(1e-12).powi(2),
            // Woltring: the spline acts as a double Butterworth filter with
            // |H(w0)| = 1/2 at w0 = (lambda T)^(-1/(2m))
            cutoff: (lambda * h).powf(-1.0 / 6.0) / (2.0 * std::f64::consts::PI),
        },
    };
    Smoothed {
        position,
        velocity,
        acceleration,
        report,
    }
}

/// The minimum of `f` over log10 lambda in [`RANGE`]: a grid of half decades, then golden
/// section around the best point.
fn minimise_log(f: impl Fn(f64) -> f64) -> f64 {
    let steps = ((RANGE.1 - RANGE.0) * 2.0) as usize;
    let grid: Vec<(f64, f64)> = (0..=steps)
        .map(|k| {
            let l = RANGE.0 + 0.5 * k as f64;
            (l, f(l))
        })
        .collect();
    let best = (0..grid.len())
        .min_by(|&a, &b| grid[a].1.total_cmp(&grid[b].1))
        .unwrap_or(0);
    let (mut a, mut b) = (grid[best.saturating_sub(1)].0, grid[(best + 1).min(steps)].0);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    while b - a > 1e-3 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

/// The root of decreasing `f` over log10 lambda in [`RANGE`], by bisection.
fn bisect_log(f: impl Fn(f64) -> f64) -> f64 {
    let (mut a, mut b) = RANGE;
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if f(m) > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gcv_smooths_a_noisy_sine_and_its_derivatives() {
        let n = 200;
        let time: Vec<f64> = (0..n).map(|j| j as f64 * 0.01).collect();
        let w = 2.0 * std::f64::consts::PI;
        // seeded uniform noise of RMS 0.01 (xorshift)
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut noise = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            0.0173 * 2.0 * ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        };
        let y: Vec<f64> = time.iter().map(|&t| (w * t).sin() + noise()).collect();
        let s = QuinticSpline::default().smooth(&time, &y).unwrap();
        let mut worst = [0.0f64; 3];
        for j in 20..n - 20 {
            let t = time[j];
            worst[0] = worst[0].max((s.position[j] - (w * t).sin()).abs());
            worst[1] = worst[1].max((s.velocity[j] - w * (w * t).cos()).abs());
            worst[2] = worst[2].max((s.acceleration[j] + w * w * (w * t).sin()).abs());
        }
        assert!(
            worst[0] < 0.01 && worst[1] < 0.25 && worst[2] < 5.0,
            "{worst:?} {}",
            s.report
        );
        let MethodReport::Spline { degrees_of_freedom, .. } = s.report.method else {
            panic!()
        };
        assert!(
            degrees_of_freedom > 4.0 && degrees_of_freedom < 40.0,
            "{degrees_of_freedom}"
        );
        let d = QuinticSpline {
            selection: Selection::DegreesOfFreedom(12.0),
        }
        .smooth(&time, &y)
        .unwrap();
        let MethodReport::Spline { degrees_of_freedom, .. } = d.report.method else {
            panic!()
        };
        assert!((degrees_of_freedom - 12.0).abs() < 1e-3, "{degrees_of_freedom}");
    }
}
