//! Polish of a conic solution whose criterion is not quadratic: forces within a small tolerance
//! of a bound are put on it, and the rest are moved onto the torque equality `R F = T` by the
//! smallest weighted correction (weights: each force's distance to its nearer bound, so that no
//! force crosses a bound). The correction is of the order of clarabel's tolerance, so the
//! optimum is unchanged to that order while the torque is met to rounding error.

use super::MomentArms;
use crate::linalg::solve_dense_in_place;

/// A force this close to a bound, relative to its range F_ub - F_lb, is put on the bound.
const SNAP: f64 = 1e-7;

/// Work memory for the projection (sized for one problem).
#[derive(Debug, Clone)]
pub(crate) struct Projection {
    room: Vec<f64>,
    reduced: Vec<f64>,
    residual: Vec<f64>,
    lifted: Vec<f64>,
    saved: Vec<f64>,
}

impl Projection {
    pub(crate) fn new(muscles: usize, dofs: usize) -> Self {
        Self {
            room: vec![0.0; muscles],
            reduced: vec![0.0; dofs * dofs],
            residual: vec![0.0; dofs],
            lifted: vec![0.0; muscles],
            saved: vec![0.0; muscles],
        }
    }

    /// Projects `forces` in place; returns false (forces unchanged) when the torque cannot be
    /// met to `1e-12 (1 + |T|)` without leaving the bounds.
    pub(crate) fn run(
        &mut self,
        arms: &MomentArms,
        torque: &[f64],
        lower: &[f64],
        upper: &[f64],
        forces: &mut [f64],
    ) -> bool {
        let (n, m) = (forces.len(), torque.len());
        self.saved.copy_from_slice(forces);
        for i in 0..n {
            let range = upper[i] - lower[i];
            let tol = SNAP
                * if range.is_finite() {
                    range.max(1e-3)
                } else {
                    forces[i].abs().max(1e-3)
                };
            forces[i] = forces[i].clamp(lower[i], upper[i]);
            if forces[i] - lower[i] <= tol {
                forces[i] = lower[i];
            } else if upper[i] - forces[i] <= tol {
                forces[i] = upper[i];
            }
        }
        for _ in 0..8 {
            arms.torque(forces, &mut self.residual);
            let mut worst = 0.0f64;
            for k in 0..m {
                self.residual[k] = torque[k] - self.residual[k];
                worst = worst.max(self.residual[k].abs() / (1.0 + torque[k].abs()));
            }
            if worst <= 1e-12 {
                return true;
            }
            // minimise sum d_i^2 / room_i subject to R d = residual: d = D R' (R D R')^-1 residual
            self.reduced.iter_mut().for_each(|v| *v = 0.0);
            for i in 0..n {
                self.room[i] = (forces[i] - lower[i]).min(upper[i] - forces[i]).max(0.0);
                for (k, rk) in arms.column(i) {
                    for (l, rl) in arms.column(i) {
                        self.reduced[k * m + l] += self.room[i] * rk * rl;
                    }
                }
            }
            for k in 0..m {
                if self.reduced[k * m + k] == 0.0 {
                    if self.residual[k].abs() > 1e-12 * (1.0 + torque[k].abs()) {
                        forces.copy_from_slice(&self.saved);
                        return false;
                    }
                    self.reduced[k * m + k] = 1.0;
                    self.residual[k] = 0.0;
                }
            }
            if solve_dense_in_place(&mut self.reduced, &mut self.residual, m).is_err() {
                forces.copy_from_slice(&self.saved);
                return false;
            }
            arms.transpose_times(&self.residual, &mut self.lifted);
            for i in 0..n {
                forces[i] = (forces[i] + self.room[i] * self.lifted[i]).clamp(lower[i], upper[i]);
            }
        }
        forces.copy_from_slice(&self.saved);
        false
    }
}
