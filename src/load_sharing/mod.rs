//! Load sharing: the per-sample programme that splits the net torques over the muscles.
//!
//! `minimise J(F)  subject to  R F (+ reserves) = T,  F_lb <= F <= F_ub`, with J the conic form
//! of a [`Criterion`], assembled once in clarabel's sparse form with the sparsity of the
//! moment-arm matrix and the criterion's structure, and re-solved with new numbers at every
//! sample (`update_P/q/A/b`, no reallocation). A sample whose torque the bounds cannot deliver
//! is solved again with a reserve torque per DOF (at the criterion's reserve weights, else a
//! large default), and reported as infeasible with the DOFs that needed it.
//!
//! clarabel's answer is polished: an exact active-set solution for quadratic criteria, the
//! simplex's optimal vertex for linear ones (p = 1), the active set in (F, t) for min/max with
//! its secondary term, a projection onto the torque equality within the bounds for the others;
//! all meet the torque to rounding error. The fast path answers from the previous sample's
//! active set (quadratic, min/max) or basis (linear) without clarabel, where that answer passes
//! every KKT check.

mod element_rows;
mod min_max;
mod moment_arms;
mod polish;
mod programme;
mod project;
mod simplex;
mod smooth;

pub use moment_arms::MomentArms;

use min_max::MinMaxActiveSet;
use polish::{Polish, Quadratic};
use programme::Programme;
use project::Projection;
use simplex::Simplex;
use smooth::Smooth;

use crate::constraint::{ConstraintLayout, SampleConstraints};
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
    /// (quadratic criteria) or the simplex's optimal vertex (linear criteria), else a
    /// projection onto the torque equality within the bounds.
    pub polish: bool,
    /// Try an exact solution from the previous sample first and call clarabel only where it
    /// fails its KKT checks (the same optimum): for quadratic criteria the active-set solution
    /// from the previous sample's active set, for linear ones (p = 1) the simplex from the
    /// previous sample's optimal basis, for min/max (with its secondary term) the active set in
    /// (F, t) from the previous sample's, for smooth ones (power terms, p > 1) Newton on the KKT
    /// conditions from the previous sample's forces.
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

/// The per-sample programme with its solvers and buffers, sized for one model, criterion and
/// set of constraint elements.
pub struct LoadSharing {
    settings: LoadSharingSettings,
    form: ConicForm,
    layout: ConstraintLayout,
    strict: Programme,
    relaxed: Programme,
    polish: Polish,
    projection: Projection,
    simplex: Simplex,
    min_max: MinMaxActiveSet,
    smooth: Smooth,
    /// The QP's view with the elements' unknowns as extra columns: [R C], bounds, costs of
    /// [F; lambda] (dim muscles + unknowns); the right-hand side T - tau_known.
    arms: MomentArms,
    lower: Vec<f64>,
    upper: Vec<f64>,
    hessian: Vec<f64>,
    gradient: Vec<f64>,
    rhs: Vec<f64>,
    x: Vec<f64>,
    saved: Vec<f64>,
    delivered: Vec<f64>,
    reserve: Vec<f64>,
    /// The variables of the last feasible sample, the fast path's start for smooth criteria.
    previous: Vec<f64>,
    has_previous: bool,
    /// The numbers of "no elements", for [`LoadSharing::solve`].
    empty: SampleConstraints,
    /// Solves run so far.
    pub solves: u64,
}

impl std::fmt::Debug for LoadSharing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LoadSharing")
            .field("settings", &self.settings)
            .field("unknowns", &self.layout.unknowns())
            .field("cones", &self.layout.cone_dims.len())
            .field("solves", &self.solves)
            .finish()
    }
}

impl LoadSharing {
    /// A load-sharing problem for the pattern of `arms` and the structure of `criterion`.
    pub fn new(arms: &MomentArms, criterion: &dyn Criterion, settings: LoadSharingSettings) -> Result<Self> {
        Self::with_constraints(
            arms,
            criterion,
            &ConstraintLayout::empty(arms.muscles(), arms.dofs()),
            settings,
        )
    }

    /// A load-sharing problem with constraint elements laid out as `layout`
    /// ([`crate::constraint::ConstraintSet::layout`]): their unknowns join the muscle forces,
    /// their cones the programme; solve it with [`LoadSharing::solve_constrained`].
    pub fn with_constraints(
        arms: &MomentArms,
        criterion: &dyn Criterion,
        layout: &ConstraintLayout,
        settings: LoadSharingSettings,
    ) -> Result<Self> {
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
        let nv = n + layout.unknowns();
        let starts = arms.column_starts();
        let mut spans: Vec<&[usize]> = (0..n).map(|i| &arms.row_indices()[starts[i]..starts[i + 1]]).collect();
        spans.extend(layout.spans.iter().map(Vec::as_slice));
        let zeros = vec![0.0; nv];
        Ok(Self {
            settings,
            strict: Programme::new(arms, &form, false, layout)?,
            relaxed: Programme::new(arms, &form, true, layout)?,
            form,
            layout: layout.clone(),
            polish: Polish::new(nv, m),
            projection: Projection::new(nv, m),
            simplex: Simplex::new(nv, m),
            min_max: MinMaxActiveSet::new(nv, m),
            smooth: Smooth::new(nv),
            arms: MomentArms::with_pattern(m, &spans),
            lower: zeros.clone(),
            upper: zeros.clone(),
            hessian: zeros.clone(),
            gradient: zeros.clone(),
            rhs: vec![0.0; m],
            x: zeros.clone(),
            saved: zeros.clone(),
            delivered: vec![0.0; m],
            reserve: vec![0.0; m],
            previous: zeros,
            has_previous: false,
            empty: ConstraintLayout::empty(n, m).new_sample(0),
            solves: 0,
        })
    }

    /// The conic form of the last sample solved (the criterion's numbers at that sample).
    pub fn form(&self) -> &ConicForm {
        &self.form
    }

    /// Solves one sample of a problem without constraint elements: forces (N, dim muscles) and
    /// reserve torques (N m, dim DOFs) for the net torques `torque` (N m, dim DOFs), with
    /// `muscles` (bounds and states, dim muscles) and the `criterion` this problem was built for.
    pub fn solve(
        &mut self,
        arms: &MomentArms,
        torque: &[f64],
        muscles: &[MuscleTerms],
        criterion: &dyn Criterion,
        forces: &mut [f64],
        reserves: &mut [f64],
    ) -> Result<Sharing> {
        let empty = std::mem::take(&mut self.empty);
        let out = self.solve_constrained(arms, torque, muscles, criterion, &empty, forces, &mut [], reserves);
        self.empty = empty;
        out
    }

    /// Solves one sample with the constraint elements' numbers `sample` (filled by
    /// [`crate::constraint::ConstraintSet::fill_sample`]): forces (N, dim muscles), the
    /// elements' unknowns (N, dim unknowns) and reserve torques (N m, dim DOFs) for the net
    /// torques `torque` (N m, dim DOFs).
    ///
    /// The fast path (exact QP or Newton from the previous sample) answers only when its
    /// solution also lies in every cone (then it is the optimum of the programme with cones);
    /// otherwise clarabel solves the whole programme.
    #[allow(clippy::too_many_arguments)]
    pub fn solve_constrained(
        &mut self,
        arms: &MomentArms,
        torque: &[f64],
        muscles: &[MuscleTerms],
        criterion: &dyn Criterion,
        sample: &SampleConstraints,
        forces: &mut [f64],
        unknowns: &mut [f64],
        reserves: &mut [f64],
    ) -> Result<Sharing> {
        let (n, u, m) = (forces.len(), self.layout.unknowns(), self.rhs.len());
        if muscles.len() != n
            || n != self.layout.muscles
            || torque.len() != m
            || reserves.len() != m
            || unknowns.len() != u
            || sample.lower.len() != u
            || sample.upper.len() != u
            || sample.hessian.len() != u
            || sample.gradient.len() != u
            || sample.known.len() != m
            || arms.values.len() + sample.columns.len() != self.arms.values.len()
            || sample.cones.len() != self.layout.cone_dims.len()
        {
            return Err(crate::Error::invalid(
                "load sharing: forces, unknowns, torques or the constraints' numbers do not fit the problem",
            ));
        }
        self.solves += 1;
        criterion.fill_sample(muscles, &mut self.form);
        for (i, t) in muscles.iter().enumerate() {
            self.lower[i] = t.lower;
            self.upper[i] = t.upper;
        }
        self.hessian[..n].copy_from_slice(&self.form.hessian);
        self.gradient[..n].copy_from_slice(&self.form.gradient);
        self.lower[n..].copy_from_slice(&sample.lower);
        self.upper[n..].copy_from_slice(&sample.upper);
        self.hessian[n..].copy_from_slice(&sample.hessian);
        self.gradient[n..].copy_from_slice(&sample.gradient);
        pin_fixed(&mut self.hessian, &mut self.gradient, &self.lower, &self.upper);
        for k in 0..m {
            self.rhs[k] = torque[k] - sample.known[k];
        }
        let split = arms.values.len();
        self.arms.values[..split].copy_from_slice(&arms.values);
        self.arms.values[split..].copy_from_slice(&sample.columns);
        let sharing = self.share(sample)?;
        forces.copy_from_slice(&self.x[..n]);
        unknowns.copy_from_slice(&self.x[n..]);
        reserves.copy_from_slice(&self.reserve);
        Ok(sharing)
    }

    /// The solve on the buffers written by [`LoadSharing::solve_constrained`]: the answer in
    /// `self.x` ([F; lambda]) and `self.reserve`.
    fn share(&mut self, sample: &SampleConstraints) -> Result<Sharing> {
        let n = self.layout.muscles;
        self.reserve.iter_mut().for_each(|r| *r = 0.0);
        let weight = self.settings.reserve_weight;
        let form = &self.form;
        let quadratic = form.is_quadratic() && self.hessian.iter().all(|&h| h > 0.0);
        // a linear criterion (p = 1): a linear programme, answered by the simplex
        let linear = form.is_quadratic() && self.hessian.iter().all(|&h| h == 0.0);
        // min/max with its secondary term: a strictly convex QP in (F, t), answered by its
        // active set
        let min_max = MinMaxActiveSet::applies(&form.maxima, form.powers.len(), &self.hessian);
        let problem = Quadratic {
            arms: &self.arms,
            torque: &self.rhs,
            lower: &self.lower,
            upper: &self.upper,
            hessian: &self.hessian,
            gradient: &self.gradient,
        };
        let x = &mut self.x;
        let mut fast = self.settings.fast_path
            && if quadratic {
                self.polish.run_warm(&problem, x)
            } else if linear {
                self.simplex.run_warm(&problem, x)
            } else {
                min_max && self.min_max.run_warm(&mut self.polish, &problem, &form.maxima[0], x)
            }
            && inside(sample, x);
        if self.settings.fast_path && !quadratic && self.has_previous && Smooth::applies(form) {
            // smooth criteria: Newton on the KKT conditions from the previous sample's forces
            for i in 0..x.len() {
                x[i] = self.previous[i].clamp(self.lower[i], self.upper[i]);
            }
            fast = self.smooth.run(&mut self.polish, &problem, &form.powers, x) && inside(sample, x);
        }
        if fast {
            snap_to_bounds(x, &self.lower, &self.upper);
            self.previous.copy_from_slice(x);
            self.has_previous = true;
            return Ok(Sharing {
                status: SharingStatus::Solved,
                iterations: 0,
                polished: true,
                fast: true,
            });
        }
        // the programmes read the muscles' columns of [R C] (the first n) and the bounds of F
        let (lower, upper) = (&self.lower[..n], &self.upper[..n]);
        let strict = self
            .strict
            .solve(&self.arms, &self.rhs, lower, upper, form, sample, weight)?;
        let mut iterations = strict.iterations;
        if strict.feasible {
            let nv = x.len();
            x.copy_from_slice(&self.strict.solution()[..nv]);
            self.saved.copy_from_slice(x);
            let mut exact = self.settings.polish
                && if quadratic {
                    self.polish.run(&problem, x)
                } else if linear {
                    self.simplex.run(&problem, x)
                } else if min_max {
                    self.min_max.run(&mut self.polish, &problem, &form.maxima[0], x)
                } else {
                    Smooth::applies(form) && self.smooth.run(&mut self.polish, &problem, &form.powers, x)
                };
            if exact && !inside(sample, x) {
                // the optimum without the cones leaves one: a cone is active, clarabel's answer stands
                x.copy_from_slice(&self.saved);
                exact = false;
            }
            let projected = self.settings.polish
                && !exact
                && self.projection.run(&self.arms, &self.rhs, &self.lower, &self.upper, x);
            snap_to_bounds(x, &self.lower, &self.upper);
            self.previous.copy_from_slice(x);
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
        let relaxed = self
            .relaxed
            .solve(&self.arms, &self.rhs, lower, upper, form, sample, weight)?;
        iterations += relaxed.iterations;
        let nv = x.len();
        x.copy_from_slice(&self.relaxed.solution()[..nv]);
        snap_to_bounds(x, &self.lower, &self.upper);
        // the reserves take exactly what the muscles and the elements leave over
        self.arms.torque(x, &mut self.delivered);
        let mut dofs = Vec::new();
        for k in 0..self.rhs.len() {
            self.reserve[k] = self.rhs[k] - self.delivered[k];
            if self.reserve[k].abs() > self.settings.reserve_threshold {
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

/// True when `x` ([F; lambda]) lies in every cone of `sample` (to rounding: 1e-12 relative).
fn inside(sample: &SampleConstraints, x: &[f64]) -> bool {
    sample.cones.iter().all(|c| {
        let (margin, scale) = c.margin(x);
        margin >= -1e-12 * scale
    })
}

/// Gives a variable whose bounds coincide (to 1e-12 of their size) and which the criterion does
/// not curve the curvature of the others' largest, with its own minimum at its lower bound.
///
/// Such a variable is fixed: a muscle whose tendon stays slack at u = 0 and u = 1 (both bounds 0
/// N), which a criterion normalised by the force's range (`normalise: activation`) leaves without
/// curvature. Any convex term on a fixed variable leaves the programme's answer as it is, and this
/// one keeps the active-set fast path, which needs every curvature > 0, applicable (without it
/// every shoulder sample with a slack tendon went to clarabel). Nothing changes for a criterion
/// with no curvature at all (a linear programme).
fn pin_fixed(hessian: &mut [f64], gradient: &mut [f64], lower: &[f64], upper: &[f64]) {
    let largest = hessian.iter().copied().fold(0.0f64, f64::max);
    if largest <= 0.0 {
        return;
    }
    for i in 0..hessian.len() {
        let fixed = upper[i] - lower[i] <= 1e-12 * lower[i].abs().max(upper[i].abs()).max(1.0);
        if hessian[i] == 0.0 && fixed {
            hessian[i] = largest;
            gradient[i] = -largest * lower[i];
        }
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
