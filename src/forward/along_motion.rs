//! The muscles alone, driven along a motion: the skeleton's positions and velocities
//! prescribed from the motion, every muscle's states integrated from its neural inputs.
//!
//! The whole round trip ([`crate::compare::round_trip`]) integrates the skeleton too, so a
//! lightly held DOF (the forearm's pronation, a few g m^2 about its axis) turns a small torque
//! error into degrees within a second. Held on the measured motion, the muscles show the
//! inverse's own error as forces and torques, without the skeleton's amplification:
//! [`crate::compare::muscle_round_trip`].

use super::Inputs;
use crate::integrate::{KuttaMerson, Tolerances};
use crate::muscle::{Musculotendon, StateSeries};
use crate::skeleton::SkeletonData;
use crate::{Error, Model, Motion, Result};

/// The muscles' forward forces along a prescribed motion, at the motion's sample times.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleSimulation {
    /// Sample times (s): the motion's.
    pub time: Vec<f64>,
    /// Force per sample and muscle (N), row-major by sample.
    pub force: Vec<f64>,
    /// Every muscle's states per sample.
    pub states: StateSeries,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
}

/// Integrates the muscles of `model` from `initial_states` (each muscle's states one after the
/// other; `None`: each stationary at its first input and the motion's first length) at time
/// `motion.time[0]`, driven by `inputs`, along `motion`: between samples the positions are the
/// quintic Hermite interpolant of the motion's positions, velocities and accelerations, the
/// velocities its derivative; the integration stops at every input breakpoint (a kink of u).
pub fn simulate_muscles_along(
    model: &Model,
    inputs: &Inputs,
    motion: &Motion,
    initial_states: Option<&[f64]>,
    tolerances: Tolerances,
) -> Result<MuscleSimulation> {
    let (m, n, s) = (model.dof_names().len(), model.muscles.len(), motion.samples());
    if inputs.muscle_names != model.muscle_names() {
        return Err(Error::invalid("the inputs' muscles are not the model's"));
    }
    if motion.dofs() != m || s == 0 {
        return Err(Error::invalid(format!(
            "the motion has {} DOFs and {s} samples: expected the model's {m} DOFs and a sample at least",
            motion.dofs()
        )));
    }
    let mut offsets = vec![0];
    for muscle in &model.muscles {
        offsets.push(offsets[offsets.len() - 1] + muscle.dynamics.layout().len());
    }
    let mut data = model.skeleton.new_data();
    let (q, qd, mut arms, mut u) = (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; n]);
    let mut x = vec![0.0; offsets[n]];
    match initial_states {
        Some(states) if states.len() == x.len() && states.iter().all(|v| v.is_finite()) => {
            x.copy_from_slice(states);
        }
        Some(states) => {
            return Err(Error::invalid(format!(
                "the initial muscle states need {} finite values (got {})",
                x.len(),
                states.len()
            )))
        }
        None => {
            inputs.at(motion.time[0], &mut u);
            model.skeleton.kinematics(motion.q(0), &mut data);
            for (i, muscle) in model.muscles.iter().enumerate() {
                let l = muscle.path.evaluate(motion.q(0), &data, &mut arms);
                muscle
                    .dynamics
                    .stationary_state(u[i], l, &mut x[offsets[i]..offsets[i + 1]]);
            }
        }
    }
    let mut scratch = Scratch {
        model,
        inputs,
        motion,
        offsets: &offsets,
        data,
        q,
        qd,
        arms,
        u,
        evaluations: 0,
    };
    let mut km = KuttaMerson::new(x.len(), tolerances);
    let mut force = Vec::with_capacity(s * n);
    let layouts: Vec<_> = model.muscles.iter().map(|mu| mu.dynamics.layout()).collect();
    let mut states = StateSeries::new(&layouts, s);
    let mut h = 0.0;
    for j in 0..s {
        if j > 0 {
            let (t0, t1) = (motion.time[j - 1], motion.time[j]);
            let mut a = t0;
            let breaks = inputs.time.iter().copied().filter(|&b| b > t0 && b < t1);
            for b in breaks.chain(std::iter::once(t1)) {
                km.integrate(|t, y, dy| scratch.rhs(t, y, dy), a, b, &mut x, h)
                    .map_err(|e| Error::invalid(format!("the muscles along the motion, at {b} s: {e}")))?;
                h = km.last_step;
                a = b;
            }
            if x.iter().any(|v| !v.is_finite()) {
                return Err(Error::invalid(format!(
                    "the muscles along the motion: a state is not finite at {t1} s"
                )));
            }
        }
        model.skeleton.kinematics(motion.q(j), &mut scratch.data);
        for (i, muscle) in model.muscles.iter().enumerate() {
            let arms = &mut scratch.arms;
            let length = muscle.path.evaluate(motion.q(j), &scratch.data, arms);
            let velocity = -arms.iter().zip(motion.qd(j)).map(|(r, v)| r * v).sum::<f64>();
            let own = &x[offsets[i]..offsets[i + 1]];
            force.push(muscle.dynamics.force(Musculotendon { length, velocity }, own));
            states.set_all(j, i, own);
        }
    }
    Ok(MuscleSimulation {
        time: motion.time.clone(),
        force,
        states,
        evaluations: scratch.evaluations,
    })
}

/// What the right-hand side reads and its work memory.
struct Scratch<'a> {
    model: &'a Model,
    inputs: &'a Inputs,
    motion: &'a Motion,
    offsets: &'a [usize],
    data: SkeletonData,
    q: Vec<f64>,
    qd: Vec<f64>,
    arms: Vec<f64>,
    u: Vec<f64>,
    evaluations: usize,
}

impl Scratch<'_> {
    /// The muscles' state rates at `t` (s) along the motion.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        motion_at(self.motion, t, &mut self.q, &mut self.qd);
        self.inputs.at(t, &mut self.u);
        self.model.skeleton.kinematics(&self.q, &mut self.data);
        for (i, muscle) in self.model.muscles.iter().enumerate() {
            let length = muscle.path.evaluate(&self.q, &self.data, &mut self.arms);
            // r_k = -dl/dq_k, so dl/dt = -sum_k r_k q'_k
            let velocity = -self.arms.iter().zip(&self.qd).map(|(r, v)| r * v).sum::<f64>();
            let (a, b) = (self.offsets[i], self.offsets[i + 1]);
            muscle
                .dynamics
                .derivatives(self.u[i], Musculotendon { length, velocity }, &y[a..b], &mut dy[a..b]);
        }
        self.evaluations += 1;
    }
}

/// q and q' at `t` (s): the quintic Hermite interpolant of the motion's q, q' and q'' over the
/// samples around `t` and its derivative (held at the first and last sample outside them).
pub(crate) fn motion_at(motion: &Motion, t: f64, q: &mut [f64], qd: &mut [f64]) {
    let last = motion.samples() - 1;
    if last == 0 || t <= motion.time[0] || t >= motion.time[last] {
        let j = if t <= motion.time[0] { 0 } else { last };
        q.copy_from_slice(motion.q(j));
        qd.copy_from_slice(motion.qd(j));
        return;
    }
    let j = (motion.time.partition_point(|&x| x <= t) - 1).min(last - 1);
    let h = motion.time[j + 1] - motion.time[j];
    let x = (t - motion.time[j]) / h;
    for k in 0..q.len() {
        let ends = [
            motion.q(j)[k],
            h * motion.qd(j)[k],
            h * h * motion.qdd(j)[k],
            motion.q(j + 1)[k],
            h * motion.qd(j + 1)[k],
            h * h * motion.qdd(j + 1)[k],
        ];
        (q[k], qd[k], _) = crate::hermite::quintic_hermite(x, h, &ends);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quintic_interpolant_is_exact_for_a_quintic_and_meets_the_samples() {
        // q(t) = t^5 - 2 t^3 + t, sampled at uneven times: the interpolant is the polynomial
        let p = |t: f64| [t.powi(5) - 2.0 * t.powi(3) + t, 5.0 * t.powi(4) - 6.0 * t * t + 1.0];
        let acc = |t: f64| 20.0 * t.powi(3) - 12.0 * t;
        let time = vec![0.0, 0.3, 0.35, 1.0];
        let motion = Motion {
            dof_names: vec!["x".into()],
            position: time.iter().map(|&t| p(t)[0]).collect(),
            velocity: time.iter().map(|&t| p(t)[1]).collect(),
            acceleration: time.iter().map(|&t| acc(t)).collect(),
            external: vec![0.0; 4],
            time,
        };
        let (mut q, mut qd) = ([0.0], [0.0]);
        for t in [0.0, 0.1, 0.3, 0.31, 0.6, 0.99, 1.0] {
            motion_at(&motion, t, &mut q, &mut qd);
            assert!((q[0] - p(t)[0]).abs() < 1e-12, "q at {t}: {} vs {}", q[0], p(t)[0]);
            assert!((qd[0] - p(t)[1]).abs() < 1e-11, "q' at {t}: {} vs {}", qd[0], p(t)[1]);
        }
        // held outside
        motion_at(&motion, 2.0, &mut q, &mut qd);
        assert_eq!((q[0], qd[0]), (p(1.0)[0], p(1.0)[1]));
    }
}
