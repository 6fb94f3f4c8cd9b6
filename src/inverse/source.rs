//! Where a solve reads its samples from: a whole [`Motion`] in memory, or a motion read piece by
//! piece ([`ChunkedMotion`]: a file read a block of samples at a time, so that a long trial
//! never sits in memory whole). The solve asks for the samples in order, each once.

use crate::{Error, Motion, Result};

/// One sample of a motion: its time and, per DOF, q, q', q'' and the external generalised
/// force.
#[derive(Debug, Clone, Copy)]
pub struct MotionSample<'a> {
    /// Time (s).
    pub time: f64,
    /// Positions (rad or m).
    pub q: &'a [f64],
    /// Velocities (rad/s or m/s).
    pub qd: &'a [f64],
    /// Accelerations (rad/s^2 or m/s^2).
    pub qdd: &'a [f64],
    /// External generalised forces (N m or N).
    pub tau_ext: &'a [f64],
}

/// The samples of a motion, in order.
pub trait MotionSource {
    /// The DOF names, in the model's order.
    fn dof_names(&self) -> &[String];
    /// The number of samples the source will give.
    fn samples(&self) -> usize;
    /// Sample j; the solve asks for j = 0, 1, .. in order. Errors: the source cannot be read,
    /// or its numbers are not a motion (NaN, times not increasing).
    fn sample(&mut self, j: usize) -> Result<MotionSample<'_>>;
}

/// A whole motion in memory as a source (checked by the solve before it starts).
#[derive(Debug, Clone, Copy)]
pub struct InMemoryMotion<'a>(pub &'a Motion);

impl MotionSource for InMemoryMotion<'_> {
    fn dof_names(&self) -> &[String] {
        &self.0.dof_names
    }

    fn samples(&self) -> usize {
        self.0.samples()
    }

    fn sample(&mut self, j: usize) -> Result<MotionSample<'_>> {
        let m = self.0;
        if j >= m.samples() {
            return Err(Error::invalid(format!("the motion has no sample {j}")));
        }
        Ok(MotionSample {
            time: m.time[j],
            q: m.q(j),
            qd: m.qd(j),
            qdd: m.qdd(j),
            tau_ext: m.tau_ext(j),
        })
    }
}

/// A motion read in blocks of samples: `next` returns the next block as a [`Motion`] (`None`
/// after the last), each block is checked as a whole motion is (DOFs, finite numbers, times
/// increasing, also across blocks), and only the current block is held.
pub struct ChunkedMotion<F> {
    dof_names: Vec<String>,
    samples: usize,
    next: F,
    chunk: Option<Motion>,
    /// Index of the chunk's first sample.
    first: usize,
    last_time: f64,
}

impl<F: FnMut() -> Result<Option<Motion>>> ChunkedMotion<F> {
    /// A source of `samples` samples of the DOFs `dof_names`, read block by block by `next`.
    pub fn new(dof_names: Vec<String>, samples: usize, next: F) -> Self {
        Self {
            dof_names,
            samples,
            next,
            chunk: None,
            first: 0,
            last_time: f64::NEG_INFINITY,
        }
    }
}

impl<F: FnMut() -> Result<Option<Motion>>> MotionSource for ChunkedMotion<F> {
    fn dof_names(&self) -> &[String] {
        &self.dof_names
    }

    fn samples(&self) -> usize {
        self.samples
    }

    fn sample(&mut self, j: usize) -> Result<MotionSample<'_>> {
        let held = self.chunk.as_ref().map_or(0, Motion::samples);
        if self.chunk.is_none() || j >= self.first + held {
            if let Some(old) = &self.chunk {
                self.first += old.samples();
            }
            let chunk = (self.next)()?
                .ok_or_else(|| Error::invalid(format!("the motion ended before sample {j} of {}", self.samples)))?;
            super::check_motion(&self.dof_names, &chunk)?;
            if chunk.samples() == 0 || !(chunk.time[0] > self.last_time) {
                return Err(Error::invalid(format!(
                    "the motion's times are not strictly increasing at sample {}",
                    self.first
                )));
            }
            self.last_time = chunk.time[chunk.samples() - 1];
            self.chunk = Some(chunk);
        }
        let at = j
            .checked_sub(self.first)
            .filter(|&k| self.chunk.as_ref().is_some_and(|c| k < c.samples()));
        match (at, &self.chunk) {
            (Some(k), Some(m)) => Ok(MotionSample {
                time: m.time[k],
                q: m.q(k),
                qd: m.qd(k),
                qdd: m.qdd(k),
                tau_ext: m.tau_ext(k),
            }),
            _ => Err(Error::invalid(format!(
                "the motion's samples were not asked in order (sample {j})"
            ))),
        }
    }
}
