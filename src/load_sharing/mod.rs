//! Load sharing: the per-sample programme that splits the net torques over the muscles.
//!
//! `minimise J(F)  subject to  R F (+ reserves) = T,  F_lb <= F <= F_ub`, with J the conic form
//! of a [`Criterion`], assembled once in clarabel's sparse form with the sparsity of the
//! moment-arm matrix and the criterion's structure, and re-solved with new numbers at every
//! sample (`update_P/q/A/b`, no reallocation). A sample whose torque the bounds cannot deliver
//! is solved again with a reserve torque per DOF (at the criterion's reserve weights, else a
//! large default), and reported as infeasible with the DOFs that needed it.
//!
//! clarabel's answer is polished: an exact active-set solution for quadratic criteria, a
//! projection onto the torque equality within the bounds for the others; both meet the torque
//! to rounding error.

mod moment_arms;
mod polish;
mod programme;
mod project;
mod smooth;

pub use moment_arms::MomentArms;

use polish::{Polish, Quadratic};
use programme::Programme;
use project::Projection;
use smooth::Smooth;

use crate::criterion::{ConicForm, Criterion, MuscleTerms};
use crate::Result;

/// Settings of the load-sharing solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadSharingSettings {
    /// Weight of a squared reserve torque (1/(N m)^2) relative to the criterion's largest term,
    /// used when the criterion has no `reserves` part.
    pub reserve_weight: f64,
    /// A reserve torque below this (N m) does not count as used.
    pub reserve_threshold: f64,
    /// Polish clarabel's answer: the exact active-set solution where it passes the KKT checks
    /// (quadratic criteria), else a projection onto the torque equality within the bounds.
    pub polish: bool,
    /// Try an exact solution from the previous sample first and call clarabel only where it
    /// fails its KKT checks (the same optimum): for quadratic criteria the active-set solution
    /// from the previous sample's active set, for smooth ones (power terms, p > 1) Newton on
    /// the KKT conditions from the previous sample's forces.
    pub fast_path: bool,
}

impl Default for LoadSharingSettings {
    fn default() -> Self {
        Self {
            reserve_weight: 1e6,
            reserve_threshold: 1e-6,
            polish: true,
            fast_path: true,
        }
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
    /// True when the answer was polished (exact active set or projection).
    pub polished: bool,
    /// True when the fast path answered (no clarabel solve).
    pub fast: bool,
}

/// The per-sample programme with its solvers and buffers, sized for one model and criterion.
pub struct LoadSharing {
    settings: LoadSharingSettings,
    form: ConicForm,
    strict: Programme,
    relaxed: Programme,
    polish: Polish,
    projection: Projection,
    smooth: Smooth,
    lower: Vec<f64>,
    upper: Vec<f64>,
    delivered: Vec<f64>,
    /// The forces of the last feasible sample, the fast path's start for smooth criteria.
    previous: Vec<f64>,
    has_previous: bool,
    /// Solves run so far.
    pub solves: u64,
}

impl std::fmt::Debug for LoadSharing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LoadSharing")
            .field("settings", &self.settings)
            .field("solves", &self.solves)
            .finish()
    }
}

impl LoadSharing {
    /// A load-sharing problem for the pattern of `arms` and the structure of `criterion`.
    pub fn new(arms: &MomentArms, criterion: &dyn Criterion, settings: LoadSharingSettings) -> Result<Self> {
        let (n, m) = (arms.muscles(), arms.dofs());
        let form = criterion.conic_form(n);
        if let Some(w) = &form.reserve_weights {
            if w.len() != m {
                return Err(crate::Error::invalid(format!(
                    "load sharing: the criterion has reserve weights for {} DOFs, the model has {m}",
                    w.len()
                )));
            }
        }
        Ok(Self {
            settings,
            strict: Programme::new(arms, &form, false)?,
            relaxed: Programme::new(arms, &form, true)?,
            form,
            polish: Polish::new(n, m),
            projection: Projection::new(n, m),
            smooth: Smooth::new(n),
            lower: vec![0.0; n],
            upper: vec![0.0; n],
            delivered: vec![0.0; m],
            previous: vec![0.0; n],
            has_previous: false,
            solves: 0,
        })
    }

    /// The conic form of the last sample solved (the criterion's numbers at that sample).
    pub fn form(&self) -> &ConicForm {
        &self.form
    }

    /// Solves one sample: forces (N, dim muscles) and reserve torques (N m, dim DOFs) for the
    /// net torques `torque` (N m, dim DOFs), with `muscles` (bounds and states, dim muscles)
    /// and the `criterion` this problem was built for.
    pub fn solve(
        &mut self,
        arms: &MomentArms,
        torque: &[f64],
        muscles: &[MuscleTerms],
        criterion: &dyn Criterion,
        forces: &mut [f64],
        reserves: &mut [f64],
    ) -> Result<Sharing> {
        self.solves += 1;
        criterion.fill_sample(muscles, &mut self.form);
        for (i, m) in muscles.iter().enumerate() {
            self.lower[i] = m.lower;
            self.upper[i] = m.upper;
        }
        let (lower, upper) = (&self.lower, &self.upper);
        reserves.iter_mut().for_each(|r| *r = 0.0);
        let weight = self.settings.reserve_weight;
        let quadratic = self.form.is_quadratic() && self.form.hessian.iter().all(|&h| h > 0.0);
        let problem = Quadratic {
            arms,
            torque,
            lower,
            upper,
            hessian: &self.form.hessian,
            gradient: &self.form.gradient,
        };
        let mut fast = self.settings.fast_path && quadratic && self.polish.run_warm(&problem, forces);
        if self.settings.fast_path && !quadratic && self.has_previous && Smooth::applies(&self.form) {
            // smooth criteria: Newton on the KKT conditions from the previous sample's forces
            for i in 0..forces.len() {
                forces[i] = self.previous[i].clamp(lower[i], upper[i]);
            }
            fast = self
                .smooth
                .run(&mut self.polish, arms, torque, lower, upper, &self.form, forces);
        }
        if fast {
            snap_to_bounds(forces, lower, upper);
            self.previous.copy_from_slice(forces);
            self.has_previous = true;
            return Ok(Sharing {
                status: SharingStatus::Solved,
                iterations: 0,
                polished: true,
                fast: true,
            });
        }
        let strict = self.strict.solve(arms, torque, lower, upper, &self.form, weight)?;
        let mut iterations = strict.iterations;
        if strict.feasible {
            forces.copy_from_slice(&self.strict.solution()[..forces.len()]);
            let exact = self.settings.polish
                && if quadratic {
                    self.polish.run(&problem, forces)
                } else {
                    Smooth::applies(&self.form)
                        && self
                            .smooth
                            .run(&mut self.polish, arms, torque, lower, upper, &self.form, forces)
                };
            let projected = self.settings.polish && !exact && self.projection.run(arms, torque, lower, upper, forces);
            snap_to_bounds(forces, lower, upper);
            self.previous.copy_from_slice(forces);
            self.has_previous = true;
            let status = if strict.accurate || exact {
                SharingStatus::Solved
            } else {
                SharingStatus::Inaccurate(strict.status)
            };
            return Ok(Sharing {
                status,
                iterations,
                polished: exact || projected,
                fast: false,
            });
        }
        let relaxed = self.relaxed.solve(arms, torque, lower, upper, &self.form, weight)?;
        iterations += relaxed.iterations;
        let x = self.relaxed.solution();
        forces.copy_from_slice(&x[..forces.len()]);
        snap_to_bounds(forces, lower, upper);
        // the reserves take exactly what the muscles leave over
        arms.torque(forces, &mut self.delivered);
        let mut dofs = Vec::new();
        for k in 0..torque.len() {
            reserves[k] = torque[k] - self.delivered[k];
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
        Ok(Sharing {
            status,
            iterations,
            polished: false,
            fast: false,
        })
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
