//! Load sharing: the per-sample programme that splits the net torques over the muscles.
//!
//! `minimise J(F)  subject to  R F (+ reserves) = T,  F_lb <= F <= F_ub`, assembled once in
//! clarabel's sparse form with the sparsity of the moment-arm matrix and re-solved with new
//! numbers at every sample (`update_P/q/A/b`, no reallocation). A sample whose torque the
//! bounds cannot deliver is solved again with a reserve torque per DOF at a large weight, and
//! reported as infeasible with the DOFs that needed it.

mod moment_arms;
mod polish;
mod programme;

pub use moment_arms::MomentArms;

use polish::Polish;
use programme::Programme;

use crate::Result;

/// Settings of the load-sharing solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadSharingSettings {
    /// Weight of a squared reserve torque (1/(N m)^2) relative to the criterion's terms.
    pub reserve_weight: f64,
    /// A reserve torque below this (N m) does not count as used.
    pub reserve_threshold: f64,
    /// Polish clarabel's answer to an exact active-set solution where it passes the KKT checks.
    pub polish: bool,
}

impl Default for LoadSharingSettings {
    fn default() -> Self {
        Self { reserve_weight: 1e6, reserve_threshold: 1e-6, polish: true }
    }
}

/// How a sample's load sharing ended.
#[derive(Debug, Clone, PartialEq)]
pub enum SharingStatus {
    /// The muscles deliver the torque within their bounds.
    Solved,
    /// The bounds cannot deliver the torque: reserve torques were added at these DOFs.
    Infeasible {
        /// DOF indices whose reserve torque was used.
        dofs: Vec<usize>,
    },
    /// The solver did not reach its tolerances; the forces are its best answer.
    Inaccurate(String),
}

/// The outcome of one sample's load sharing.
#[derive(Debug, Clone, PartialEq)]
pub struct Sharing {
    /// How it ended.
    pub status: SharingStatus,
    /// Interior-point iterations of clarabel (both phases).
    pub iterations: u32,
    /// True when the exact polish was applied.
    pub polished: bool,
}

/// The per-sample programme with its solvers and buffers, sized for one model.
pub struct LoadSharing {
    settings: LoadSharingSettings,
    strict: Programme,
    relaxed: Programme,
    polish: Polish,
    /// Solves run so far.
    pub solves: u64,
}

impl std::fmt::Debug for LoadSharing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LoadSharing").field("settings", &self.settings).field("solves", &self.solves).finish()
    }
}

impl LoadSharing {
    /// A load-sharing problem for the pattern of `arms`.
    pub fn new(arms: &MomentArms, settings: LoadSharingSettings) -> Self {
        Self {
            settings,
            strict: Programme::new(arms, false),
            relaxed: Programme::new(arms, true),
            polish: Polish::new(arms.muscles(), arms.dofs()),
            solves: 0,
        }
    }

    /// Solves one sample: forces (N, dim muscles) and reserve torques (N m, dim DOFs) for the
    /// net torques `torque` (N m), bounds `lower`/`upper` (N) and the criterion's separable
    /// quadratic terms `hessian`, `gradient`.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        arms: &MomentArms,
        torque: &[f64],
        lower: &[f64],
        upper: &[f64],
        hessian: &[f64],
        gradient: &[f64],
        forces: &mut [f64],
        reserves: &mut [f64],
    ) -> Result<Sharing> {
        self.solves += 1;
        reserves.iter_mut().for_each(|r| *r = 0.0);
        let strict = self.strict.solve(arms, torque, lower, upper, hessian, gradient, None)?;
        let mut iterations = strict.iterations;
        if strict.feasible {
            forces.copy_from_slice(&self.strict.solution()[..forces.len()]);
            let polished = self.settings.polish
                && self.polish.run(arms, torque, lower, upper, hessian, gradient, forces);
            snap_to_bounds(forces, lower, upper);
            let status = if strict.accurate || polished {
                SharingStatus::Solved
            } else {
                SharingStatus::Inaccurate(strict.status)
            };
            return Ok(Sharing { status, iterations, polished });
        }
        let relaxed =
            self.relaxed.solve(arms, torque, lower, upper, hessian, gradient, Some(self.settings.reserve_weight))?;
        iterations += relaxed.iterations;
        let x = self.relaxed.solution();
        forces.copy_from_slice(&x[..forces.len()]);
        reserves.copy_from_slice(&x[forces.len()..]);
        snap_to_bounds(forces, lower, upper);
        // the reserves take exactly what the muscles leave over
        let mut delivered = vec![0.0; torque.len()];
        arms.torque(forces, &mut delivered);
        let mut dofs = Vec::new();
        for k in 0..torque.len() {
            reserves[k] = torque[k] - delivered[k];
            if reserves[k].abs() > self.settings.reserve_threshold {
                dofs.push(k);
            }
        }
        let status = if !relaxed.accurate {
            SharingStatus::Inaccurate(relaxed.status)
        } else if dofs.is_empty() {
            SharingStatus::Solved
        } else {
            SharingStatus::Infeasible { dofs }
        };
        Ok(Sharing { status, iterations, polished: false })
    }
}

/// A force within 1e-9 N of a bound, or past it by rounding, is that bound.
fn snap_to_bounds(forces: &mut [f64], lower: &[f64], upper: &[f64]) {
    for i in 0..forces.len() {
        if forces[i] <= lower[i] + 1e-9 {
            forces[i] = lower[i];
        } else if forces[i] >= upper[i] - 1e-9 {
            forces[i] = upper[i];
        }
    }
}
