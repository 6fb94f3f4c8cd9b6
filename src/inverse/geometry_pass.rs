//! The once-per-motion pass: inverse dynamics and muscle-path geometry at every sample,
//! computed before the per-sample loop and reused by the bounds, the load sharing and the
//! inverse muscle model (OpenSim's staged info, done once).

use crate::load_sharing::MomentArms;
use crate::{Model, Motion};

/// Net torques, musculotendon lengths and moment arms at every sample of a motion.
#[derive(Debug, Clone)]
pub struct GeometryPass {
    dofs: usize,
    muscles: usize,
    spans: Vec<Vec<usize>>,
    /// Net generalised forces per sample and DOF (N m or N).
    pub torques: Vec<f64>,
    /// Musculotendon length per sample and muscle (m).
    pub lengths: Vec<f64>,
    /// Musculotendon lengthening velocity per sample and muscle, dl_m/dt = -sum_k r_k dq_k/dt
    /// (m/s), from the moment arms and the motion's velocities.
    pub velocities: Vec<f64>,
    /// Dense moment arms per sample, muscle and DOF (m).
    pub moment_arms: Vec<f64>,
    /// Inverse-dynamics evaluations of the skeleton (one per sample).
    pub limb_evaluations: u64,
    /// Time spent in kinematics and inverse dynamics.
    pub dynamics_time: std::time::Duration,
    /// Time spent in the muscle paths.
    pub path_time: std::time::Duration,
}

impl GeometryPass {
    /// Runs inverse dynamics and the paths over the whole motion.
    pub fn run(model: &Model, motion: &Motion) -> Self {
        let (m, n, samples) = (model.dof_names().len(), model.muscles.len(), motion.samples());
        let mut data = model.skeleton.new_data();
        let mut torques = vec![0.0; samples * m];
        let mut lengths = vec![0.0; samples * n];
        let mut velocities = vec![0.0; samples * n];
        let mut moment_arms = vec![0.0; samples * n * m];
        let (mut dynamics_time, mut path_time) = (std::time::Duration::ZERO, std::time::Duration::ZERO);
        for j in 0..samples {
            let start = std::time::Instant::now();
            let q = motion.q(j);
            // (inverse dynamics leaves the kinematics of q in `data`: the Skeleton contract)
            model.skeleton.inverse_dynamics(
                q,
                motion.qd(j),
                motion.qdd(j),
                motion.tau_ext(j),
                &mut data,
                &mut torques[j * m..(j + 1) * m],
            );
            let paths = std::time::Instant::now();
            dynamics_time += paths - start;
            for (i, muscle) in model.muscles.iter().enumerate() {
                let arms = &mut moment_arms[(j * n + i) * m..(j * n + i + 1) * m];
                lengths[j * n + i] = muscle.path.evaluate(q, &data, arms);
                // r_k = -dl_m/dq_k
                velocities[j * n + i] = -arms.iter().zip(motion.qd(j)).map(|(r, qd)| r * qd).sum::<f64>();
            }
            path_time += paths.elapsed();
        }
        let spans = model.muscles.iter().map(|mu| mu.path.spanned_dofs().to_vec()).collect();
        Self {
            dofs: m,
            muscles: n,
            spans,
            torques,
            lengths,
            velocities,
            moment_arms,
            limb_evaluations: samples as u64,
            dynamics_time,
            path_time,
        }
    }

    /// An empty moment-arm matrix with the model's sparsity.
    pub fn arms_pattern(&self) -> MomentArms {
        let spans: Vec<&[usize]> = self.spans.iter().map(Vec::as_slice).collect();
        MomentArms::with_pattern(self.dofs, &spans)
    }

    /// Fills `arms` with the moment arms of sample j.
    pub fn fill_arms(&self, j: usize, arms: &mut MomentArms) {
        let (n, m) = (self.muscles, self.dofs);
        for i in 0..n {
            arms.set_column(i, &self.moment_arms[(j * n + i) * m..(j * n + i + 1) * m]);
        }
    }

    /// Net torques at sample j (dim DOFs).
    pub fn torque(&self, j: usize) -> &[f64] {
        &self.torques[j * self.dofs..(j + 1) * self.dofs]
    }

    /// Length of muscle i at sample j (m).
    pub fn length(&self, j: usize, i: usize) -> f64 {
        self.lengths[j * self.muscles + i]
    }

    /// Length (m) and lengthening velocity (m/s) of muscle i at sample j.
    pub fn musculotendon(&self, j: usize, i: usize) -> crate::muscle::Musculotendon {
        crate::muscle::Musculotendon {
            length: self.lengths[j * self.muscles + i],
            velocity: self.velocities[j * self.muscles + i],
        }
    }
}
