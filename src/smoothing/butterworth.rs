//! Zero-lag Butterworth low-pass with padding, then a quintic spline for the derivatives: the
//! order of operations of OpenSim's inverse dynamics and static optimisation tools
//! (docs/smoothing.md): pad half the record at each end by odd reflection, filter forwards and
//! backwards, spline through the filtered signal (interpolating), differentiate the spline.

use super::checks::{require_samples, require_uniform};
use super::report::{MethodReport, SmoothingReport};
use super::spline::{QuinticSpline, Selection};
use super::{Smoothed, Smoother};
use crate::{Error, Result};

/// Zero-lag low-pass: a Butterworth filter of order `order` run forwards and backwards
/// (gain 1/2, -6 dB, at `cutoff`; the combined filter has order 2 `order`), on the record
/// padded at each end with half its length reflected and negated about the end value (value
/// and slope kept), then an interpolating quintic spline for q' and q''. Needs uniform samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lowpass {
    /// Cutoff frequency (Hz), below the Nyquist frequency.
    pub cutoff: f64,
    /// Order of one pass (OpenSim: 3).
    pub order: usize,
}

impl Lowpass {
    /// OpenSim's filter: third order, forwards and backwards, at `cutoff` Hz.
    pub fn new(cutoff: f64) -> Self {
        Self { cutoff, order: 3 }
    }
}

/// One section of the digital filter (first or second order), direct form II transposed.
#[derive(Debug, Clone, Copy)]
struct Section {
    b: [f64; 3],
    a: [f64; 3],
}

impl Section {
    fn run(&self, x: &mut [f64]) {
        let (b, a) = (self.b, self.a);
        // start in the steady state of the first value (unit DC gain)
        let x0 = x[0];
        let mut s2 = (b[2] - a[2]) * x0;
        let mut s1 = (b[1] - a[1]) * x0 + s2;
        for v in x.iter_mut() {
            let input = *v;
            let y = b[0] * input + s1;
            s1 = b[1] * input - a[1] * y + s2;
            s2 = b[2] * input - a[2] * y;
            *v = y;
        }
    }
}

/// The sections of a digital Butterworth low-pass of order `order` at `cutoff` for sample
/// interval `dt`: analogue poles on the unit circle, cutoff prewarped, bilinear transform.
fn design(order: usize, cutoff: f64, dt: f64) -> Vec<Section> {
    let wa = (std::f64::consts::PI * cutoff * dt).tan();
    let mut sections = Vec::new();
    for k in 0..order / 2 {
        // pole pair at angle theta from the negative real axis: s^2 + 2 sin(phi) wa s + wa^2
        let phi = std::f64::consts::PI * (2 * k + 1) as f64 / (2 * order) as f64;
        let damping = 2.0 * phi.sin() * wa;
        let a2 = wa * wa;
        let d0 = 1.0 + damping + a2;
        sections.push(Section {
            b: [a2 / d0, 2.0 * a2 / d0, a2 / d0],
            a: [1.0, (2.0 * a2 - 2.0) / d0, (1.0 - damping + a2) / d0],
        });
    }
    if order % 2 == 1 {
        let d0 = 1.0 + wa;
        sections.push(Section {
            b: [wa / d0, wa / d0, 0.0],
            a: [1.0, (wa - 1.0) / d0, 0.0],
        });
    }
    sections
}

/// `x` padded with `pad` samples at each end, reflected and negated about the end values.
pub(crate) fn pad_odd(x: &[f64], pad: usize) -> Vec<f64> {
    let n = x.len();
    let mut out = Vec::with_capacity(n + 2 * pad);
    out.extend((1..=pad).rev().map(|k| 2.0 * x[0] - x[k]));
    out.extend_from_slice(x);
    out.extend((1..=pad).map(|k| 2.0 * x[n - 1] - x[n - 1 - k]));
    out
}

impl Smoother for Lowpass {
    fn name(&self) -> &'static str {
        "lowpass"
    }

    fn smooth(&self, time: &[f64], position: &[f64]) -> Result<Smoothed> {
        require_samples(
            time,
            position,
            10,
            "the low-pass filter",
            "for padding and the filter's start",
        )?;
        let dt = require_uniform(time, "the Butterworth low-pass")?;
        let nyquist = 0.5 / dt;
        if !(self.cutoff > 0.0 && self.cutoff.is_finite()) {
            return Err(Error::invalid(format!(
                "the cutoff must be > 0 Hz, got {}",
                self.cutoff
            )));
        }
        if self.cutoff >= nyquist {
            return Err(Error::invalid(format!(
                "the cutoff {} Hz is at or above the Nyquist frequency {nyquist:.1} Hz of data sampled at \
                 {:.1} Hz: choose a cutoff below {nyquist:.1} Hz (movement content is usually below 10-15 Hz)",
                self.cutoff,
                1.0 / dt
            )));
        }
        if !(1..=8).contains(&self.order) {
            return Err(Error::invalid(format!(
                "the filter order must be 1 to 8, got {}",
                self.order
            )));
        }
        let n = time.len();
        let pad = n / 2;
        let mut x = pad_odd(position, pad);
        let sections = design(self.order, self.cutoff, dt);
        for s in &sections {
            s.run(&mut x);
        }
        x.reverse();
        for s in &sections {
            s.run(&mut x);
        }
        x.reverse();
        let t: Vec<f64> = (0..x.len()).map(|j| time[0] + (j as f64 - pad as f64) * dt).collect();
        // interpolating spline (OpenSim: GCVSpline with error variance 0)
        let spline = QuinticSpline {
            selection: Selection::Lambda(1e-6 * dt.powi(5)),
        };
        let s = spline.smooth(&t, &x)?;
        let keep = pad..pad + n;
        let position_out: Vec<f64> = s.position[keep.clone()].to_vec();
        let degrees = match s.report.method {
            MethodReport::Spline { degrees_of_freedom, .. } => degrees_of_freedom,
            _ => f64::NAN,
        };
        Ok(Smoothed {
            report: SmoothingReport {
                rms_residual: super::rms_difference(&position_out, position),
                method: MethodReport::Lowpass {
                    cutoff: self.cutoff,
                    order: self.order,
                    padding: pad,
                    spline_degrees_of_freedom: degrees,
                },
            },
            position: position_out,
            velocity: s.velocity[keep.clone()].to_vec(),
            acceleration: s.acceleration[keep].to_vec(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_forward_backward_gain_is_one_half_at_the_cutoff_and_one_at_dc() {
        let dt = 0.001;
        for order in [2, 3, 4] {
            let sections = design(order, 10.0, dt);
            let gain = |f: f64| {
                let w = 2.0 * std::f64::consts::PI * f * dt;
                let z = num_complex(w);
                sections.iter().fold(1.0, |g, s| {
                    let num = poly(&s.b, z);
                    let den = poly(&s.a, z);
                    g * (num.0 * num.0 + num.1 * num.1).sqrt() / (den.0 * den.0 + den.1 * den.1).sqrt()
                })
            };
            assert!((gain(1e-6) - 1.0).abs() < 1e-9);
            let g = gain(10.0);
            assert!((g * g - 0.5).abs() < 1e-9, "order {order}: {g}");
        }
    }

    fn num_complex(w: f64) -> (f64, f64) {
        (w.cos(), -w.sin()) // z^-1
    }

    fn poly(c: &[f64; 3], zi: (f64, f64)) -> (f64, f64) {
        let z2 = (zi.0 * zi.0 - zi.1 * zi.1, 2.0 * zi.0 * zi.1);
        (c[0] + c[1] * zi.0 + c[2] * z2.0, c[1] * zi.1 + c[2] * z2.1)
    }
}
