//! A truncated Fourier series fitted by least squares: for periodic movements (Happee 1994,
//! Discussion); derivatives are operations on the coefficients.

use std::f64::consts::PI;

use super::checks::require_samples;
use super::report::{MethodReport, SmoothingReport};
use super::{Smoothed, Smoother};
use crate::linalg::solve_dense_in_place;
use crate::{Error, Result};

/// The period of the fundamental.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Period {
    /// The record is one period: its span plus one mean sample interval (s).
    Record,
    /// A given period (s).
    Given(f64),
    /// The record mirrored about its end: a cosine series of period twice the span, whose
    /// velocity is zero at both ends (for movements from rest to rest that are not periodic).
    Mirrored,
}

/// q(t) = a0 + sum_k (a_k cos(k w t) + b_k sin(k w t)), k = 1..harmonics, w = 2 pi / period,
/// least squares over the samples (any sampling); q' and q'' from the series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourierSeries {
    /// Number of harmonics K (>= 1).
    pub harmonics: usize,
    /// The fundamental's period.
    pub period: Period,
}

impl Smoother for FourierSeries {
    fn name(&self) -> &'static str {
        "fourier"
    }

    fn smooth(&self, time: &[f64], position: &[f64]) -> Result<Smoothed> {
        let k = self.harmonics;
        if k == 0 {
            return Err(Error::invalid("the Fourier series needs at least 1 harmonic"));
        }
        let mirrored = self.period == Period::Mirrored;
        let terms = if mirrored { k + 1 } else { 2 * k + 1 };
        require_samples(
            time,
            position,
            terms + 1,
            "the Fourier series",
            "one more than its coefficients",
        )?;
        let n = time.len();
        let span = time[n - 1] - time[0];
        let period = match self.period {
            Period::Record => span * n as f64 / (n - 1) as f64,
            Period::Given(p) if p.is_finite() && p > 0.0 => p,
            Period::Given(p) => return Err(Error::invalid(format!("the period must be > 0 s, got {p}"))),
            Period::Mirrored => 2.0 * span,
        };
        let w = 2.0 * PI / period;
        let nyquist_harmonics = (n - 1) / 2;
        if !mirrored && k > nyquist_harmonics {
            return Err(Error::invalid(format!(
                "{k} harmonics are more than {n} samples can resolve (at most {nyquist_harmonics})"
            )));
        }
        // basis value, derivative and second derivative of term c at t
        let basis = |c: usize, t: f64| -> [f64; 3] {
            let x = t - time[0];
            if c == 0 {
                return [1.0, 0.0, 0.0];
            }
            let (h, sine) = if mirrored {
                (c, false)
            } else {
                (c.div_ceil(2), c % 2 == 0)
            };
            let hw = h as f64 * w;
            let (s, co) = (hw * x).sin_cos();
            if sine {
                [s, hw * co, -hw * hw * s]
            } else {
                [co, -hw * s, -hw * hw * co]
            }
        };
        let mut normal = vec![0.0; terms * terms];
        let mut rhs = vec![0.0; terms];
        let mut row = vec![0.0; terms];
        for (&t, &q) in time.iter().zip(position) {
            for c in 0..terms {
                row[c] = basis(c, t)[0];
            }
            for r in 0..terms {
                rhs[r] += row[r] * q;
                for c in 0..terms {
                    normal[r * terms + c] += row[r] * row[c];
                }
            }
        }
        solve_dense_in_place(&mut normal, &mut rhs, terms).map_err(|_| {
            Error::invalid(format!(
                "the Fourier series with {k} harmonics cannot be fitted to these {n} samples (a singular \
                 least-squares problem): use fewer harmonics"
            ))
        })?;
        let mut out = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        for (j, &t) in time.iter().enumerate() {
            for c in 0..terms {
                let b = basis(c, t);
                for d in 0..3 {
                    out[d][j] += rhs[c] * b[d];
                }
            }
        }
        let [position_out, velocity, acceleration] = out;
        Ok(Smoothed {
            report: SmoothingReport {
                rms_residual: super::rms_difference(&position_out, position),
                method: MethodReport::Fourier {
                    harmonics: k,
                    period,
                    mirrored,
                },
            },
            position: position_out,
            velocity,
            acceleration,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_periodic_signal_and_its_derivatives_are_exact() {
        let time: Vec<f64> = (0..100).map(|j| j as f64 * 0.01).collect();
        let w = 2.0 * PI;
        let q: Vec<f64> = time
            .iter()
            .map(|t| 0.5 + (w * t).sin() + 0.2 * (3.0 * w * t).cos())
            .collect();
        let s = FourierSeries {
            harmonics: 3,
            period: Period::Record,
        }
        .smooth(&time, &q)
        .unwrap();
        for (j, &t) in time.iter().enumerate() {
            let a = -w * w * (w * t).sin() - 0.2 * 9.0 * w * w * (3.0 * w * t).cos();
            assert!((s.position[j] - q[j]).abs() < 1e-9);
            assert!((s.acceleration[j] - a).abs() < 1e-7);
        }
    }
}
