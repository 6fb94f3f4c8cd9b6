//! A movement: time, joint positions, velocities, accelerations and external torques per DOF.

use crate::io::Table;
use crate::{Error, Location, Result};

/// The most samples a generated or resampled motion may have (a guard against a time step
/// or a span that would ask for more memory than exists).
const MAX_SAMPLES: f64 = 1e8;

/// A sampled movement of a model's DOFs (rad, rad/s, rad/s^2 or m, m/s, m/s^2; N m or N).
///
/// Arrays are row-major by sample: the value of DOF k at sample j is `position[j * dofs + k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// DOF names, in the model's order.
    pub dof_names: Vec<String>,
    /// Sample times (s), strictly increasing.
    pub time: Vec<f64>,
    /// q per sample and DOF.
    pub position: Vec<f64>,
    /// q' per sample and DOF.
    pub velocity: Vec<f64>,
    /// q'' per sample and DOF.
    pub acceleration: Vec<f64>,
    /// External generalised forces per sample and DOF (zero where not given).
    pub external: Vec<f64>,
}

impl Motion {
    /// Number of samples.
    pub fn samples(&self) -> usize {
        self.time.len()
    }

    /// Number of DOFs.
    pub fn dofs(&self) -> usize {
        self.dof_names.len()
    }

    /// q at sample j (dim dofs).
    pub fn q(&self, j: usize) -> &[f64] {
        let n = self.dofs();
        &self.position[j * n..(j + 1) * n]
    }

    /// q' at sample j.
    pub fn qd(&self, j: usize) -> &[f64] {
        let n = self.dofs();
        &self.velocity[j * n..(j + 1) * n]
    }

    /// q'' at sample j.
    pub fn qdd(&self, j: usize) -> &[f64] {
        let n = self.dofs();
        &self.acceleration[j * n..(j + 1) * n]
    }

    /// External generalised forces at sample j.
    pub fn tau_ext(&self, j: usize) -> &[f64] {
        let n = self.dofs();
        &self.external[j * n..(j + 1) * n]
    }

    /// No samples yet, room for `samples` of `dofs` DOFs; external forces zero.
    fn empty(dofs: &[String], samples: usize) -> Self {
        let n = dofs.len();
        Motion {
            dof_names: dofs.to_vec(),
            time: Vec::with_capacity(samples),
            position: Vec::with_capacity(samples * n),
            velocity: Vec::with_capacity(samples * n),
            acceleration: Vec::with_capacity(samples * n),
            external: vec![0.0; samples * n],
        }
    }

    /// A minimum-jerk movement (Flash and Hogan 1985) of every DOF from `from` to `to`
    /// (rad or m), starting at `start` and lasting `duration` (s), held still before and after,
    /// sampled every `dt` over [0, `end`] (s). Its velocities and accelerations are exact, so it
    /// is a clean test motion for the inverse.
    pub fn minimum_jerk(
        dofs: &[String],
        from: &[f64],
        to: &[f64],
        start: f64,
        duration: f64,
        dt: f64,
        end: f64,
    ) -> Result<Self> {
        let n = dofs.len();
        if from.len() != n || to.len() != n {
            return Err(Error::invalid(format!(
                "minimum_jerk: `from` and `to` need {n} values, one per DOF"
            )));
        }
        if !(duration > 0.0 && dt > 0.0 && end > 0.0 && start >= 0.0) {
            return Err(Error::invalid(
                "minimum_jerk: duration, dt and end must be > 0 s, start >= 0 s",
            ));
        }
        if !(end / dt < MAX_SAMPLES) {
            return Err(Error::invalid(format!(
                "{:e} s at {dt:e} s steps is more than {MAX_SAMPLES:e} samples",
                end
            )));
        }
        let samples = (end / dt + 1e-9).floor() as usize + 1;
        let mut motion = Self::empty(dofs, samples);
        for j in 0..samples {
            let t = j as f64 * dt;
            let s = ((t - start) / duration).clamp(0.0, 1.0);
            let moving = t > start && t < start + duration;
            let shape = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
            let rate = if moving {
                30.0 * s * s * (1.0 - s) * (1.0 - s) / duration
            } else {
                0.0
            };
            let curvature = if moving {
                60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (duration * duration)
            } else {
                0.0
            };
            motion.time.push(t);
            for k in 0..n {
                let span = to[k] - from[k];
                motion.position.push(from[k] + span * shape);
                motion.velocity.push(span * rate);
                motion.acceleration.push(span * curvature);
            }
        }
        Ok(motion)
    }

    /// A sinusoidal movement of every DOF, `q_k = mean_k - amplitude_k cos(2 pi f t)` (rad or
    /// m), `frequency` f (Hz), sampled every `dt` over [0, `end`] (s), with exact velocities and
    /// accelerations: a slow, smooth test motion (e.g. flexion-extension at 0.5 Hz). It starts
    /// at rest at `mean - amplitude`, as the inverse assumes (stationary muscles at the first
    /// sample).
    pub fn sinusoid(
        dofs: &[String],
        mean: &[f64],
        amplitude: &[f64],
        frequency: f64,
        dt: f64,
        end: f64,
    ) -> Result<Self> {
        let n = dofs.len();
        if mean.len() != n || amplitude.len() != n {
            return Err(Error::invalid(format!(
                "sinusoid: `mean` and `amplitude` need {n} values, one per DOF"
            )));
        }
        if !(frequency > 0.0 && dt > 0.0 && end > 0.0 && frequency.is_finite() && end.is_finite()) {
            return Err(Error::invalid(
                "sinusoid: frequency (Hz), dt and end (s) must be finite and > 0",
            ));
        }
        if !(end / dt < MAX_SAMPLES) {
            return Err(Error::invalid(format!(
                "{:e} s at {dt:e} s steps is more than {MAX_SAMPLES:e} samples",
                end
            )));
        }
        let samples = (end / dt + 1e-9).floor() as usize + 1;
        let w = 2.0 * std::f64::consts::PI * frequency;
        let mut motion = Self::empty(dofs, samples);
        for j in 0..samples {
            let t = j as f64 * dt;
            let (sin, cos) = (w * t).sin_cos();
            motion.time.push(t);
            for k in 0..n {
                motion.position.push(mean[k] - amplitude[k] * cos);
                motion.velocity.push(amplitude[k] * w * sin);
                motion.acceleration.push(amplitude[k] * w * w * cos);
            }
        }
        Ok(motion)
    }

    /// Reads only the coordinates of DOFs `dofs` (velocities and accelerations set to zero):
    /// for geometry, which needs no derivatives.
    pub fn coordinates_from_table(table: &Table, dofs: &[String]) -> Result<Self> {
        let time = table.require_time()?.to_vec();
        let n = dofs.len();
        let rows = time.len();
        let mut position = vec![0.0; rows * n];
        for (k, dof) in dofs.iter().enumerate() {
            let q = table.require_numbers(dof, &format!("(the coordinate of the model's DOF `{dof}`)"))?;
            for j in 0..rows {
                position[j * n + k] = q[j];
            }
        }
        Ok(Motion {
            dof_names: dofs.to_vec(),
            time,
            position,
            velocity: vec![0.0; rows * n],
            acceleration: vec![0.0; rows * n],
            external: vec![0.0; rows * n],
        })
    }

    /// The columns of `table` that a motion of `dofs` does not read and that are not a known
    /// output column either (`status`, `input_time`, `<dof>.<anything>`, `<muscle>.<anything>`):
    /// most likely a misspelt DOF. Reading ignores them; a program should warn of them.
    pub fn ignored_columns(table: &Table, dofs: &[String], muscles: &[String]) -> Vec<String> {
        let belongs = |name: &str, owner: &String| {
            name == owner
                || name
                    .strip_prefix(owner.as_str())
                    .is_some_and(|rest| rest.starts_with('.'))
        };
        table
            .names
            .iter()
            .filter(|n| !matches!(n.as_str(), "time" | "status" | "input_time"))
            .filter(|n| !dofs.iter().chain(muscles).any(|o| belongs(n, o)))
            .cloned()
            .collect()
    }

    /// Reads a motion for DOFs `dofs` from a table with `time`, `<dof>`, `<dof>.vel`,
    /// `<dof>.acc` and optional `<dof>.torque_ext` columns. Other columns are ignored.
    pub fn from_table(table: &Table, dofs: &[String]) -> Result<Self> {
        let time = table.require_time()?.to_vec();
        let n = dofs.len();
        let rows = time.len();
        let present: Vec<&String> = dofs.iter().filter(|d| table.index(d).is_some()).collect();
        if present.len() != n {
            let missing: Vec<&str> = dofs
                .iter()
                .filter(|d| table.index(d).is_none())
                .map(String::as_str)
                .collect();
            return Err(Error::Data {
                location: Location::new(&table.source, table.header_line.max(1), 0),
                message: format!(
                    "the motion has no column for the model's DOF(s) {} (model DOFs: {}; the header has: {})",
                    missing.join(", "),
                    dofs.join(", "),
                    table.names.join(", ")
                ),
            });
        }
        let mut motion = Motion {
            dof_names: dofs.to_vec(),
            time,
            position: vec![0.0; rows * n],
            velocity: vec![0.0; rows * n],
            acceleration: vec![0.0; rows * n],
            external: vec![0.0; rows * n],
        };
        for (k, dof) in dofs.iter().enumerate() {
            let q = table.require_numbers(dof, "")?;
            let derivative = |suffix: &str, what: &str| -> Result<&[f64]> {
                let name = format!("{dof}.{suffix}");
                if table.index(&name).is_none() {
                    return Err(Error::Data {
                        location: Location::new(&table.source, table.header_line.max(1), 0),
                        message: format!(
                            "the motion has positions `{dof}` but no {what} `{name}`: inverse dynamics needs \
                             q, q' and q''. myoinverse does not differentiate positions silently (noise would be \
                             amplified): smooth them in the solve with `--smooth spline` (or triphasic, lowpass, \
                             fourier) or `--lowpass HZ`, or give smooth derivatives, e.g. from `myoinverse smooth` \
                             or `myoinverse simulate`"
                        ),
                    });
                }
                table.require_numbers(&name, "")
            };
            let qd = derivative("vel", "velocities")?;
            let qdd = derivative("acc", "accelerations")?;
            let ext_name = format!("{dof}.torque_ext");
            let ext = if table.index(&ext_name).is_some() {
                Some(table.require_numbers(&ext_name, "")?)
            } else {
                None
            };
            for j in 0..rows {
                motion.position[j * n + k] = q[j];
                motion.velocity[j * n + k] = qd[j];
                motion.acceleration[j * n + k] = qdd[j];
                motion.external[j * n + k] = ext.map_or(0.0, |e| e[j]);
            }
        }
        Ok(motion)
    }

    /// The samples with `start <= t <= end` (s; either end open when `None`), both ends
    /// inclusive as OpenSim's analysis time range, to within a millionth of the smallest
    /// sample interval (so that 0.25 s selects a sample written as 0.25000000 or 0.2499999997).
    /// Smooth first, then select: the smoothing then sees the whole record, as in OpenSim.
    ///
    /// Errors: a non-finite time, `start >= end`, a range reaching outside the motion's first
    /// and last times, fewer than two samples in the range.
    pub fn window(&self, start: Option<f64>, end: Option<f64>) -> Result<Self> {
        let n = self.samples();
        if n == 0 || (start.is_none() && end.is_none()) {
            return Ok(self.clone());
        }
        let (first, last) = (self.time[0], self.time[n - 1]);
        let smallest = self.time.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
        let tolerance = if smallest.is_finite() { 1e-6 * smallest } else { 0.0 };
        let (a, b) = (start.unwrap_or(first), end.unwrap_or(last));
        if !a.is_finite() || !b.is_finite() {
            return Err(Error::invalid(format!(
                "--start {a} / --end {b}: expected finite times (s)"
            )));
        }
        if a >= b {
            return Err(Error::invalid(format!(
                "--start {a} s is not before --end {b} s: expected start < end"
            )));
        }
        if a < first - tolerance || b > last + tolerance {
            return Err(Error::invalid(format!(
                "the range {a} to {b} s reaches outside the motion, which covers {first} to {last} s"
            )));
        }
        let chosen: Vec<usize> = (0..n)
            .filter(|&j| self.time[j] >= a - tolerance && self.time[j] <= b + tolerance)
            .collect();
        if chosen.len() < 2 {
            return Err(Error::invalid(format!(
                "the range {a} to {b} s holds {} sample(s) of the motion: expected at least two",
                chosen.len()
            )));
        }
        let dofs = self.dofs();
        let pick = |values: &[f64]| -> Vec<f64> {
            chosen
                .iter()
                .flat_map(|&j| values[j * dofs..(j + 1) * dofs].iter().copied())
                .collect()
        };
        Ok(Motion {
            dof_names: self.dof_names.clone(),
            time: chosen.iter().map(|&j| self.time[j]).collect(),
            position: pick(&self.position),
            velocity: pick(&self.velocity),
            acceleration: pick(&self.acceleration),
            external: pick(&self.external),
        })
    }

    /// The motion at sample interval `dt` (s) from its first to its last time: exact
    /// subsampling where `dt` is a multiple of the sample interval, else linear interpolation.
    pub fn resampled(&self, dt: f64) -> Result<Self> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::invalid(format!("the time step must be > 0 s, got {dt}")));
        }
        let (t0, t1) = (self.time[0], self.time[self.samples() - 1]);
        let steps = (t1 - t0) / dt;
        if !(steps.is_finite() && steps < MAX_SAMPLES) {
            return Err(Error::invalid(format!(
                "a time step of {dt:e} s over the motion's {:e} s gives {steps:e} samples: expected at most {MAX_SAMPLES:e}",
                t1 - t0
            )));
        }
        let count = (steps + 1e-9).floor() as usize + 1;
        if count < 2 {
            return Err(Error::invalid(format!(
                "a time step of {dt} s leaves fewer than 2 samples of the motion"
            )));
        }
        let n = self.dofs();
        let mut out = Motion {
            dof_names: self.dof_names.clone(),
            time: Vec::with_capacity(count),
            position: Vec::with_capacity(count * n),
            velocity: Vec::with_capacity(count * n),
            acceleration: Vec::with_capacity(count * n),
            external: Vec::with_capacity(count * n),
        };
        let mut j = 0;
        for s in 0..count {
            let t = t0 + s as f64 * dt;
            while j + 2 < self.samples() && self.time[j + 1] <= t {
                j += 1;
            }
            let (ta, tb) = (self.time[j], self.time[j + 1]);
            let mut w = ((t - ta) / (tb - ta)).clamp(0.0, 1.0);
            if w < 1e-9 {
                w = 0.0;
            } else if w > 1.0 - 1e-9 {
                w = 1.0;
            }
            out.time.push(if w == 0.0 {
                ta
            } else if w == 1.0 {
                tb
            } else {
                t
            });
            for (src, dst) in [
                (&self.position, &mut out.position),
                (&self.velocity, &mut out.velocity),
                (&self.acceleration, &mut out.acceleration),
                (&self.external, &mut out.external),
            ] {
                for k in 0..n {
                    dst.push((1.0 - w) * src[j * n + k] + w * src[(j + 1) * n + k]);
                }
            }
        }
        Ok(out)
    }

    /// The motion as a table with `time`, `<dof>`, `<dof>.vel`, `<dof>.acc`, `<dof>.torque_ext`.
    pub fn to_table(&self) -> Table {
        let mut names = vec!["time".to_string()];
        for d in &self.dof_names {
            names.extend([
                d.clone(),
                format!("{d}.vel"),
                format!("{d}.acc"),
                format!("{d}.torque_ext"),
            ]);
        }
        let mut table = Table::with_names(&names);
        let n = self.dofs();
        for j in 0..self.samples() {
            let mut row = vec![self.time[j]];
            for k in 0..n {
                row.extend([self.q(j)[k], self.qd(j)[k], self.qdd(j)[k], self.tau_ext(j)[k]]);
            }
            table.push_row(&row);
        }
        table
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_jerk_derivatives_match_differences_of_its_positions() {
        let m = Motion::minimum_jerk(&["q".into()], &[0.2], &[1.2], 0.1, 0.5, 0.001, 0.8).unwrap();
        assert!((m.position[0] - 0.2).abs() < 1e-15 && (m.position[m.samples() - 1] - 1.2).abs() < 1e-12);
        for j in 1..m.samples() - 1 {
            let v = (m.position[j + 1] - m.position[j - 1]) / 0.002;
            // (the jerk jumps at the start and end, so the second difference is off by ~jerk h / 3)
            let a = (m.position[j + 1] - 2.0 * m.position[j] + m.position[j - 1]) / 1e-6;
            assert!((v - m.velocity[j]).abs() < 1e-4, "sample {j}");
            assert!(
                (a - m.acceleration[j]).abs() < 0.2,
                "sample {j}: {a} vs {}",
                m.acceleration[j]
            );
        }
    }
}
