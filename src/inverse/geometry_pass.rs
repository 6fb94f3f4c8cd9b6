//! Inverse dynamics and muscle-path geometry, sample by sample: the net torques, the
//! musculotendon lengths, velocities and moment arms that the bounds, the load sharing and the
//! inverse muscle model read (OpenSim's staged info, computed once per sample).
//!
//! The pass holds a window of rows: [`GeometryPass::run`] evaluates a whole motion into one row
//! per sample; the solve keeps a window of two ([`GeometryPass::window`]: the current sample and
//! the one before it, which the bounds read as the interval's start), so that its memory does
//! not grow with the length of the motion. Sample j lives in row `j % capacity`.

use super::MotionSample;
use crate::geometry::PolylinePoint;
use crate::load_sharing::MomentArms;
use crate::muscle::Interval;
use crate::skeleton::SkeletonData;
use crate::{Model, Motion};

/// Net torques, musculotendon lengths and moment arms over a window of samples of a motion.
#[derive(Debug, Clone)]
pub struct GeometryPass {
    dofs: usize,
    muscles: usize,
    capacity: usize,
    spans: Vec<Vec<usize>>,
    skeleton: SkeletonData,
    /// Each muscle's polyline at the last sample evaluated, kept for a model with constraint
    /// elements (their cones read the muscles' pulls); empty otherwise.
    polylines: Vec<Vec<PolylinePoint>>,
    /// Net generalised forces per row and DOF (N m or N).
    pub torques: Vec<f64>,
    /// Musculotendon length per row and muscle (m).
    pub lengths: Vec<f64>,
    /// Musculotendon lengthening velocity per row and muscle, dl_m/dt = -sum_k r_k dq_k/dt
    /// (m/s), from the moment arms and the motion's velocities.
    pub velocities: Vec<f64>,
    /// Dense moment arms per row, muscle and DOF (m).
    pub moment_arms: Vec<f64>,
    /// Inverse-dynamics evaluations of the skeleton (one per sample evaluated).
    pub limb_evaluations: u64,
    /// Time spent in kinematics and inverse dynamics.
    pub dynamics_time: std::time::Duration,
    /// Time spent in the muscle paths.
    pub path_time: std::time::Duration,
}

impl GeometryPass {
    /// Runs inverse dynamics and the paths over the whole motion: one row per sample.
    pub fn run(model: &Model, motion: &Motion) -> Self {
        let mut pass = Self::window(model, motion.samples().max(1));
        for j in 0..motion.samples() {
            pass.evaluate(model, motion, j);
        }
        pass
    }

    /// An empty pass of `capacity` rows (at least one) for `model`: evaluate samples into it
    /// with [`GeometryPass::evaluate`]; it holds the last `capacity` samples evaluated.
    pub fn window(model: &Model, capacity: usize) -> Self {
        let (m, n, rows) = (model.dof_names().len(), model.muscles.len(), capacity.max(1));
        Self {
            dofs: m,
            muscles: n,
            capacity: rows,
            spans: model.muscles.iter().map(|mu| mu.path.spanned_dofs().to_vec()).collect(),
            skeleton: model.skeleton.new_data(),
            polylines: if model.constraints.is_empty() {
                Vec::new()
            } else {
                vec![Vec::new(); n]
            },
            torques: vec![0.0; rows * m],
            lengths: vec![0.0; rows * n],
            velocities: vec![0.0; rows * n],
            moment_arms: vec![0.0; rows * n * m],
            limb_evaluations: 0,
            dynamics_time: std::time::Duration::ZERO,
            path_time: std::time::Duration::ZERO,
        }
    }

    /// Evaluates sample j of `motion` into its row (`j % capacity`): the skeleton's kinematics
    /// and inverse dynamics once, then every muscle path on those kinematics, which stay in
    /// [`GeometryPass::skeleton`] until the next evaluation. Allocates nothing.
    pub fn evaluate(&mut self, model: &Model, motion: &Motion, j: usize) {
        let sample = MotionSample {
            time: motion.time[j],
            q: motion.q(j),
            qd: motion.qd(j),
            qdd: motion.qdd(j),
            tau_ext: motion.tau_ext(j),
        };
        self.evaluate_sample(model, j, &sample);
    }

    /// Evaluates `sample`, sample j of a motion, into its row (as [`GeometryPass::evaluate`]).
    pub fn evaluate_sample(&mut self, model: &Model, j: usize, sample: &MotionSample<'_>) {
        let (m, n, row) = (self.dofs, self.muscles, j % self.capacity);
        let start = std::time::Instant::now();
        let q = sample.q;
        // (inverse dynamics leaves the kinematics of q in `skeleton`: the Skeleton contract)
        model.skeleton.inverse_dynamics(
            q,
            sample.qd,
            sample.qdd,
            sample.tau_ext,
            &mut self.skeleton,
            &mut self.torques[row * m..(row + 1) * m],
        );
        let paths = std::time::Instant::now();
        self.dynamics_time += paths - start;
        for (i, muscle) in model.muscles.iter().enumerate() {
            let at = row * n + i;
            let arms = &mut self.moment_arms[at * m..(at + 1) * m];
            self.lengths[at] = match self.polylines.get_mut(i) {
                Some(polyline) => muscle.path.evaluate_with_polyline(q, &self.skeleton, arms, polyline),
                None => muscle.path.evaluate(q, &self.skeleton, arms),
            };
            // r_k = -dl_m/dq_k
            self.velocities[at] = -arms.iter().zip(sample.qd).map(|(r, qd)| r * qd).sum::<f64>();
        }
        self.path_time += paths.elapsed();
        self.limb_evaluations += 1;
    }

    /// The skeleton's kinematics and transmitted forces of the last sample evaluated (what
    /// constraint elements read; no second inverse dynamics).
    pub fn skeleton(&self) -> &SkeletonData {
        &self.skeleton
    }

    /// Each muscle's polyline at the last sample evaluated (for a model with constraint
    /// elements; empty otherwise), computed with its length and moment arms.
    pub fn polylines(&self) -> &[Vec<PolylinePoint>] {
        &self.polylines
    }

    /// An empty moment-arm matrix with the model's sparsity.
    pub fn arms_pattern(&self) -> MomentArms {
        let spans: Vec<&[usize]> = self.spans.iter().map(Vec::as_slice).collect();
        MomentArms::with_pattern(self.dofs, &spans)
    }

    /// Fills `arms` with the moment arms of sample j.
    pub fn fill_arms(&self, j: usize, arms: &mut MomentArms) {
        let (n, m, row) = (self.muscles, self.dofs, j % self.capacity);
        for i in 0..n {
            let at = row * n + i;
            arms.set_column(i, &self.moment_arms[at * m..(at + 1) * m]);
        }
    }

    /// Net torques at sample j (dim DOFs).
    pub fn torque(&self, j: usize) -> &[f64] {
        let row = j % self.capacity;
        &self.torques[row * self.dofs..(row + 1) * self.dofs]
    }

    /// Length of muscle i at sample j (m).
    pub fn length(&self, j: usize, i: usize) -> f64 {
        self.lengths[(j % self.capacity) * self.muscles + i]
    }

    /// Muscle i's interval [t_{j-1}, t_j] of `dt` (s): its states `history` and its lengths at
    /// both ends (m).
    pub(crate) fn interval<'a>(&self, history: &'a [f64], j: usize, i: usize, dt: f64) -> Interval<'a> {
        Interval {
            history,
            lengths: [self.length(j - 1, i), self.length(j, i)],
            dt,
        }
    }

    /// Length (m) and lengthening velocity (m/s) of muscle i at sample j.
    pub fn musculotendon(&self, j: usize, i: usize) -> crate::muscle::Musculotendon {
        let at = (j % self.capacity) * self.muscles + i;
        crate::muscle::Musculotendon {
            length: self.lengths[at],
            velocity: self.velocities[at],
        }
    }
}
