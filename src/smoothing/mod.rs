//! Smoothing measured motion: positions in, smooth positions, velocities and accelerations out.
//!
//! Inverse dynamics differentiates the measured angles twice, so noise must be removed first.
//! Every method implements [`Smoother`] for one signal q(t) (rad or m at times t in s) and
//! returns q, q', q'' at the same samples with a [`SmoothingReport`] of what it chose and its
//! RMS residual against the data:
//!
//! - [`Triphasic`]: the paper's parametric model of a goal-directed movement (Happee 1994,
//!   Fig. 5): three blocks through H(s) = 1 / ((T1 s + 1)^2 (T1/2 s + 1) s^2).
//! - [`QuinticSpline`]: Woltring's (1986) penalised quintic spline, smoothing chosen by
//!   generalised cross-validation, a known noise variance or effective degrees of freedom.
//! - [`Lowpass`]: zero-lag Butterworth with padding, then a quintic spline (OpenSim's order).
//! - [`FourierSeries`]: a given number of harmonics for periodic movements.
//!
//! [`smooth_motion`] applies one smoother to every DOF of a positions-only motion; see
//! docs/smoothing.md for when to use which and the figures measured.

mod butterworth;
mod checks;
mod fourier;
mod input;
mod noise;
mod report;
mod spec;
mod spline;
mod state_space;
mod triphasic;
mod triphasic_model;

pub use butterworth::Lowpass;
pub use checks::{fill_gaps, require_samples, require_uniform};
pub use fourier::{FourierSeries, Period};
pub use input::Positions;
pub use noise::gaussian_noise;
pub use report::{Block, MethodReport, SmoothingReport};
pub use spec::SmoothingSpec;
pub use spline::{QuinticSpline, Selection};
pub use triphasic::Triphasic;
pub use triphasic_model::{step_response, TriphasicParameters};

use crate::{Error, Motion, Result};

/// A smoothed signal: q, q', q'' at the data's samples and what the method chose.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoothed {
    /// Smooth positions (rad or m).
    pub position: Vec<f64>,
    /// Velocities (rad/s or m/s).
    pub velocity: Vec<f64>,
    /// Accelerations (rad/s^2 or m/s^2).
    pub acceleration: Vec<f64>,
    /// What the method chose, and its RMS residual against the data.
    pub report: SmoothingReport,
}

/// A smoothing method for one measured signal.
pub trait Smoother: Send + Sync {
    /// Short name, as on the command line (`spline`, `triphasic`, `lowpass`, `fourier`).
    fn name(&self) -> &'static str;
    /// Smooths `position` (rad or m) sampled at `time` (s, strictly increasing, finite values;
    /// fill gaps first with [`fill_gaps`]). Errors when the data do not suit the method
    /// (too few samples, non-uniform sampling where it needs uniform, a cutoff above Nyquist).
    fn smooth(&self, time: &[f64], position: &[f64]) -> Result<Smoothed>;
}

/// Smooths every DOF of `motion` (its positions; its velocities and accelerations are
/// ignored and replaced) with `smoother`. Returns the smooth motion and one report per DOF.
pub fn smooth_motion(smoother: &dyn Smoother, motion: &Motion) -> Result<(Motion, Vec<SmoothingReport>)> {
    let (n, m) = (motion.samples(), motion.dofs());
    let mut out = motion.clone();
    let mut reports = Vec::with_capacity(m);
    for k in 0..m {
        let q: Vec<f64> = (0..n).map(|j| motion.position[j * m + k]).collect();
        let s = smoother.smooth(&motion.time, &q).map_err(|e| match e {
            Error::Invalid(message) => Error::Invalid(format!("DOF `{}`: {message}", motion.dof_names[k])),
            other => other,
        })?;
        for j in 0..n {
            out.position[j * m + k] = s.position[j];
            out.velocity[j * m + k] = s.velocity[j];
            out.acceleration[j * m + k] = s.acceleration[j];
        }
        reports.push(s.report);
    }
    Ok((out, reports))
}

/// RMS of `a - b` (same length).
pub(crate) fn rms_difference(a: &[f64], b: &[f64]) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    (a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len() as f64).sqrt()
}
