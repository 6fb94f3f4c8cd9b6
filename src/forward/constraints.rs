//! Constraint elements in the forward model: contacts and ties at a length limit as unilateral
//! holonomic constraints with Baumgarte stabilisation, unknown actions without a law prescribed
//! over time, known actions from their law, and cones read along the simulation
//! (docs/constraints.md, "In the forward model").

use crate::constraint::{ActionKind, ActionSample, ConstraintSet, SampleConstraints};
use crate::geometry::PolylinePoint;
use crate::linalg::solve_dense_in_place;
use crate::skeleton::SkeletonData;
use crate::{Error, Model, Result};

use super::contact_lcp::solve_contacts;
use super::{LengthLimit, PrescribedForce};

/// How one action acts in the forward model.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Role {
    /// A known action: its magnitude from the element's law at the pose.
    Known,
    /// The multiplier of a unilateral constraint gap >= 0 (index among the unilateral
    /// constraints): a contact's normal force (gap: its distance from the surface) or a tie's
    /// tension at a length limit (gap: L(t) - length).
    Contact(usize),
    /// An unknown with a magnitude given over time (index into the prescribed forces).
    Prescribed(usize),
}

/// The names (`element.action`) of the model's unknown actions that the forward model has no
/// law for: neither a contact (an element with a [`crate::constraint::ConstraintElement::gap`])
/// nor a known action. A forward simulation needs each of them prescribed
/// ([`super::SimulationOptions::prescribed`]) or, for a tie's tension, held at a length limit
/// ([`super::SimulationOptions::length_limits`]).
pub fn unknowns_without_law(model: &Model) -> Vec<String> {
    let mut names = Vec::new();
    let data = model.skeleton.new_data();
    for e in &model.constraints {
        for (a, decl) in e.actions().iter().enumerate() {
            if decl.kind != ActionKind::Known && !has_gap(e.as_ref(), &data, a) {
                names.push(format!("{}.{}", e.name(), decl.name));
            }
        }
    }
    names
}

/// Whether the element's action `a` is a contact (has a gap); asked at any pose, since it is
/// structure (the identity pose of fresh memory is enough).
fn has_gap(e: &dyn crate::constraint::ConstraintElement, data: &SkeletonData, a: usize) -> bool {
    if data.body_poses.is_empty() {
        return false;
    }
    e.gap(data, a).is_some()
}

/// Solves `mass x = rhs` in place (rhs becomes x), factorising a copy of `mass` (m x m).
fn solve_with_mass(mass: &[f64], factor: &mut [f64], rhs: &mut [f64], m: usize) -> Result<()> {
    factor.copy_from_slice(mass);
    solve_dense_in_place(factor, rhs, m)
        .map_err(|_| Error::invalid("the mass matrix is singular: a body without mass or inertia moves freely"))
}

/// The model's constraint elements as the forward model uses them, with their work memory.
pub(crate) struct ForwardConstraints<'a> {
    model: &'a Model,
    prescribed: &'a [PrescribedForce],
    limits: &'a [LengthLimit],
    set: ConstraintSet<'a>,
    sample: SampleConstraints,
    /// Role of every action, element by element.
    roles: Vec<Role>,
    /// First action of each element (and one past the last).
    action_start: Vec<usize>,
    /// Flat action index of each unilateral constraint (contacts and length limits).
    contact_action: Vec<usize>,
    /// Per unilateral constraint: its length limit (index into the limits), or none (a contact).
    limit_of: Vec<Option<usize>>,
    /// Per unilateral constraint: the gap's partial derivatives in time, (dL/dt, d2L/dt2) of a
    /// length limit (m/s, m/s^2), zero for a contact.
    time_rates: Vec<(f64, f64)>,
    /// Baumgarte's rate omega (1/s): gap'' + 2 omega gap' + omega^2 gap = 0 on an active contact.
    omega: f64,
    /// A contact takes part in the complementarity problem while its gap is at most this (m).
    tolerance: f64,
    actions: Vec<ActionSample>,
    aux: SkeletonData,
    aux_actions: Vec<ActionSample>,
    /// Per contact: dense generalised-force column J_i (dim DOFs), row after row.
    jacobian: Vec<f64>,
    /// Per contact in touch: M^-1 J_i^T (dim DOFs), row after row.
    response: Vec<f64>,
    tau: Vec<f64>,
    probe: Vec<f64>,
    /// The mass matrix (m x m, row-major) at the last evaluation with a constraint in touch,
    /// and a copy to factorise.
    mass: Vec<f64>,
    factor: Vec<f64>,
    gravity: Vec<f64>,
    unit: Vec<f64>,
    qdd_free: Vec<f64>,
    qdd_probe: Vec<f64>,
    zero: Vec<f64>,
    q_aux: Vec<f64>,
    /// Per contact: gap (m) at the last evaluation.
    pub gaps: Vec<f64>,
    /// Per contact: normal force (N) at the last evaluation (0 where released).
    pub lambda: Vec<f64>,
    /// Per contact: pressing at the last evaluation.
    pub active: Vec<bool>,
    /// Evaluations at which no active set met the complementarity conditions to rounding.
    pub inexact: u64,
    polylines: Vec<Vec<PolylinePoint>>,
}

impl<'a> ForwardConstraints<'a> {
    /// The forward roles of `model`'s elements; an error names an unknown without a law that
    /// neither `prescribed` nor `limits` gives, a name given twice, or a given name that is no
    /// unknown of the model (or, for a limit, has no length).
    pub(crate) fn new(
        model: &'a Model,
        prescribed: &'a [PrescribedForce],
        limits: &'a [LengthLimit],
        omega: f64,
        tolerance: f64,
    ) -> Result<Self> {
        let m = model.dof_names().len();
        let set = ConstraintSet::new(&model.constraints, model.muscles.len(), m)?;
        let sample = set.new_sample();
        let mut data = model.skeleton.new_data();
        model.skeleton.kinematics(&vec![0.0; m], &mut data);
        let (mut roles, mut action_start, mut contact_action) = (Vec::new(), vec![0], Vec::new());
        let mut limit_of = Vec::new();
        let mut missing = Vec::new();
        let mut used = vec![false; prescribed.len()];
        let mut used_limit = vec![false; limits.len()];
        for e in &model.constraints {
            for (a, decl) in e.actions().iter().enumerate() {
                let name = format!("{}.{}", e.name(), decl.name);
                let given = prescribed.iter().position(|p| p.name == name);
                let limited = limits.iter().position(|p| p.name == name);
                let role = match (decl.kind, given, limited) {
                    (ActionKind::Known, None, None) => Role::Known,
                    (ActionKind::Known, _, _) => {
                        return Err(Error::invalid(format!(
                            "forward simulation: `{name}` is a known action (its magnitude follows from its law): \
                             it cannot be prescribed or held at a length limit"
                        )))
                    }
                    (_, Some(_), Some(_)) => {
                        return Err(Error::invalid(format!(
                            "forward simulation: `{name}` is both prescribed and held at a length limit: give one"
                        )))
                    }
                    (_, Some(p), None) => {
                        used[p] = true;
                        Role::Prescribed(p)
                    }
                    (_, None, Some(p)) => {
                        if e.length(&data, a).is_none() {
                            return Err(Error::invalid(format!(
                                "forward simulation: `{name}` has no length to limit (a length limit takes a \
                                 ligament's tension)"
                            )));
                        }
                        used_limit[p] = true;
                        contact_action.push(roles.len());
                        limit_of.push(Some(p));
                        Role::Contact(contact_action.len() - 1)
                    }
                    (_, None, None) if has_gap(e.as_ref(), &data, a) => {
                        contact_action.push(roles.len());
                        limit_of.push(None);
                        Role::Contact(contact_action.len() - 1)
                    }
                    (_, None, None) => {
                        missing.push(name);
                        Role::Known
                    }
                };
                roles.push(role);
            }
            action_start.push(roles.len());
        }
        if !missing.is_empty() {
            return Err(Error::invalid(format!(
                "forward simulation: the forward model has no law for {} (unknowns of the inverse that are \
                 neither contacts nor known forces, e.g. a ligament's unknown tension): hold each at a length \
                 limit (SimulationOptions::length_limits; the round trip takes the ligament's length in the \
                 motion) or prescribe it over time (SimulationOptions::prescribed, from the solution's \
                 `<name>.force` columns)",
                missing.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
            )));
        }
        let unused = prescribed
            .iter()
            .zip(&used)
            .find(|(_, &u)| !u)
            .map(|p| ("prescribed force", &p.0.name));
        let unused_limit = limits
            .iter()
            .zip(&used_limit)
            .find(|(_, &u)| !u)
            .map(|p| ("length limit", &p.0.name));
        if let Some((what, name)) = unused.or(unused_limit) {
            return Err(Error::invalid(format!(
                "forward simulation: the {what} `{name}` is no unknown of the model's constraint elements \
                 (they are: {})",
                set.unknown_names().join(", ")
            )));
        }
        if !(omega.is_finite() && omega >= 0.0 && tolerance.is_finite() && tolerance >= 0.0) {
            return Err(Error::invalid(format!(
                "forward simulation: the contact stabilisation rate ({omega} 1/s) and gap tolerance ({tolerance} m) \
                 must be finite and >= 0"
            )));
        }
        let k = contact_action.len();
        let most = model.constraints.iter().map(|e| e.actions().len()).max().unwrap_or(0);
        Ok(Self {
            model,
            prescribed,
            limits,
            set,
            sample,
            actions: vec![ActionSample::default(); roles.len()],
            roles,
            action_start,
            contact_action,
            limit_of,
            time_rates: vec![(0.0, 0.0); k],
            omega,
            tolerance,
            aux: model.skeleton.new_data(),
            aux_actions: vec![ActionSample::default(); most],
            jacobian: vec![0.0; k * m],
            response: vec![0.0; k * m],
            tau: vec![0.0; m],
            probe: vec![0.0; m],
            mass: vec![0.0; m * m],
            factor: vec![0.0; m * m],
            gravity: vec![0.0; m],
            unit: vec![0.0; m],
            qdd_free: vec![0.0; m],
            qdd_probe: vec![0.0; m],
            zero: vec![0.0; m],
            q_aux: vec![0.0; m],
            gaps: vec![0.0; k],
            lambda: vec![0.0; k],
            active: vec![false; k],
            inexact: 0,
            polylines: vec![Vec::new(); model.muscles.len()],
        })
    }

    /// True when the model has no element (the plain forward dynamics).
    pub(crate) fn is_empty(&self) -> bool {
        self.roles.is_empty()
    }

    /// Names of the unilateral constraints: the contacts and the ties at a length limit (their
    /// elements).
    pub(crate) fn contact_names(&self) -> Vec<String> {
        self.contact_action
            .iter()
            .map(|&a| {
                let e = self.action_start.partition_point(|&s| s <= a) - 1;
                self.model.constraints[e].name().to_string()
            })
            .collect()
    }

    /// The unknowns' names, `element.action`, in the order of [`ForwardConstraints::unknowns`].
    pub(crate) fn unknown_names(&self) -> Vec<String> {
        self.set.unknown_names()
    }

    /// The cones' names and dimensions.
    pub(crate) fn cones(&self) -> (Vec<String>, Vec<usize>) {
        (self.set.cone_names(), self.set.layout().cone_dims.clone())
    }

    /// Every unknown's magnitude (N) at time `t` from the last evaluation, in programme order:
    /// a contact's multiplier, a prescribed force's value.
    pub(crate) fn unknowns(&self, t: f64, out: &mut Vec<f64>) {
        out.clear();
        for (a, role) in self.roles.iter().enumerate() {
            let e = self.action_start.partition_point(|&s| s <= a) - 1;
            let decl = &self.model.constraints[e].actions()[a - self.action_start[e]];
            if decl.kind == ActionKind::Known {
                continue;
            }
            out.push(match *role {
                Role::Contact(c) => self.lambda[c],
                Role::Prescribed(p) => self.prescribed[p].at(t),
                Role::Known => 0.0,
            });
        }
    }

    /// q'' (dim DOFs) at time `t` (s) from the muscles' generalised force `tau_muscles` (N m
    /// or N): the known and prescribed actions added to it, and every contact in touch (gap <=
    /// tolerance) held by its multiplier lambda >= 0 or released (the complementarity problem
    /// of [`solve_contacts`]). `data` holds the kinematics at `q` and is overwritten.
    pub(crate) fn accelerations(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        tau_muscles: &[f64],
        data: &mut SkeletonData,
        qdd: &mut [f64],
    ) -> Result<()> {
        let model = self.model;
        let m = q.len();
        for (e, element) in model.constraints.iter().enumerate() {
            element.fill_actions(data, &mut self.actions[self.action_start[e]..self.action_start[e + 1]]);
        }
        self.tau.copy_from_slice(tau_muscles);
        self.jacobian.iter_mut().for_each(|v| *v = 0.0);
        for (e, element) in model.constraints.iter().enumerate() {
            for (i, decl) in element.actions().iter().enumerate() {
                let a = self.action_start[e] + i;
                let s = &self.actions[a];
                let magnitude = match self.roles[a] {
                    Role::Known => s.value,
                    Role::Prescribed(p) => self.prescribed[p].at(t),
                    Role::Contact(c) => {
                        self.gaps[c] = match self.limit_of[c] {
                            Some(p) => {
                                let (limit, rate, acceleration) = self.limits[p].at(t);
                                self.time_rates[c] = (rate, acceleration);
                                limit - element.length(data, i).unwrap_or(f64::NEG_INFINITY)
                            }
                            None => element.gap(data, i).unwrap_or(f64::INFINITY),
                        };
                        let row = &mut self.jacobian[c * m..(c + 1) * m];
                        for (k, tau) in decl.spanned_dofs().zip(decl.generalised_forces(s, data)) {
                            row[k] = tau;
                        }
                        continue;
                    }
                };
                for (k, tau) in decl.spanned_dofs().zip(decl.generalised_forces(s, data)) {
                    self.tau[k] += magnitude * tau;
                }
            }
        }
        let skeleton = &model.skeleton;
        let touching: Vec<usize> = (0..self.contact_action.len())
            .filter(|&c| self.gaps[c] <= self.tolerance)
            .collect();
        self.lambda.iter_mut().for_each(|l| *l = 0.0);
        self.active.iter_mut().for_each(|a| *a = false);
        if touching.is_empty() {
            skeleton.forward_dynamics(q, qd, &self.tau, &self.zero, data, &mut self.qdd_free)?;
            qdd.copy_from_slice(&self.qdd_free);
            return Ok(());
        }
        // with constraints in touch: the mass matrix once, by inverse dynamics' linearity in
        // q'' (M e_k = ID(q, 0, e_k) - ID(q, 0, 0)), then q''_free = M^-1 (tau - ID(q, q', 0))
        // and every response M^-1 J_i^T with the same matrix: m + 2 inverse dynamics in all,
        // where a forward dynamics per constraint took m + 2 each
        skeleton.inverse_dynamics(q, &self.zero, &self.zero, &self.zero, data, &mut self.gravity);
        for k in 0..m {
            self.unit.iter_mut().for_each(|v| *v = 0.0);
            self.unit[k] = 1.0;
            skeleton.inverse_dynamics(q, &self.zero, &self.unit, &self.zero, data, &mut self.qdd_probe);
            for r in 0..m {
                self.mass[r * m + k] = self.qdd_probe[r] - self.gravity[r];
            }
        }
        skeleton.inverse_dynamics(q, qd, &self.zero, &self.zero, data, &mut self.probe);
        for k in 0..m {
            self.qdd_free[k] = self.tau[k] - self.probe[k];
        }
        solve_with_mass(&self.mass, &mut self.factor, &mut self.qdd_free, m)?;
        qdd.copy_from_slice(&self.qdd_free);
        for (r, &c) in touching.iter().enumerate() {
            let row = &mut self.response[r * m..(r + 1) * m];
            row.copy_from_slice(&self.jacobian[c * m..(c + 1) * m]);
            solve_with_mass(&self.mass, &mut self.factor, row, m)?;
        }
        // J' q' by a central difference of the gap rate J(q) q' along q'
        let speed = qd.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        let mut jdot = vec![0.0; touching.len()];
        if speed > 0.0 {
            let h = 1e-6 / speed;
            for (sign, weight) in [(1.0, 0.5 / h), (-1.0, -0.5 / h)] {
                for k in 0..m {
                    self.q_aux[k] = q[k] + sign * h * qd[k];
                }
                skeleton.kinematics(&self.q_aux, &mut self.aux);
                for (r, &c) in touching.iter().enumerate() {
                    let a = self.contact_action[c];
                    let e = self.action_start.partition_point(|&s| s <= a) - 1;
                    let element = &model.constraints[e];
                    let count = element.actions().len();
                    element.fill_actions(&self.aux, &mut self.aux_actions[..count]);
                    let i = a - self.action_start[e];
                    let decl = &element.actions()[i];
                    let rate: f64 = decl
                        .spanned_dofs()
                        .zip(decl.generalised_forces(&self.aux_actions[i], &self.aux))
                        .map(|(k, tau)| tau * qd[k])
                        .sum();
                    jdot[r] += weight * rate;
                }
            }
        }
        let n = touching.len();
        let mut a = vec![0.0; n * n];
        let mut b = vec![0.0; n];
        for (r, &c) in touching.iter().enumerate() {
            let row = &self.jacobian[c * m..(c + 1) * m];
            let dot = |v: &[f64]| row.iter().zip(v).map(|(x, y)| x * y).sum::<f64>();
            for s in 0..n {
                a[r * n + s] = dot(&self.response[s * m..(s + 1) * m]);
            }
            // gap' = J q' + g_t and gap'' = J q'' + J' q' + g_tt, with g_t, g_tt the gap's
            // partial derivatives in time (a length limit's L', L''; zero for a contact)
            let (g_t, g_tt) = self.time_rates[c];
            let (rate, gap) = (dot(qd) + g_t, self.gaps[c]);
            b[r] = dot(&self.qdd_free) + jdot[r] + g_tt + 2.0 * self.omega * rate + self.omega * self.omega * gap;
        }
        let (mut lambda, mut active) = (vec![0.0; n], vec![false; n]);
        if !solve_contacts(&a, &b, n, &mut lambda, &mut active)? {
            self.inexact += 1;
        }
        for (r, &c) in touching.iter().enumerate() {
            self.lambda[c] = lambda[r];
            self.active[c] = active[r];
            for k in 0..m {
                qdd[k] += lambda[r] * self.response[r * m + k];
            }
        }
        Ok(())
    }

    /// Every cone's s at the sample (q, q', q'') with muscle forces `forces` (N) and the
    /// unknowns `unknowns` (N, programme order), appended to `out`: inverse dynamics at the
    /// sample for the joints' transmitted forces, then the cones' maps as in the inverse.
    pub(crate) fn cone_values(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        forces: &[f64],
        unknowns: &[f64],
        out: &mut Vec<f64>,
    ) -> Result<()> {
        let dims = self.set.layout().cone_dims.clone();
        if dims.is_empty() {
            return Ok(());
        }
        let model = self.model;
        let mut tau = vec![0.0; q.len()];
        model
            .skeleton
            .inverse_dynamics(q, qd, qdd, &self.zero, &mut self.aux, &mut tau);
        for (muscle, line) in model.muscles.iter().zip(self.polylines.iter_mut()) {
            muscle.path.polyline(&self.aux, line);
        }
        self.set.fill_sample(&self.aux, &self.polylines, &mut self.sample)?;
        let x: Vec<f64> = forces.iter().chain(unknowns).copied().collect();
        for cone in &self.sample.cones {
            let nv = x.len();
            for r in 0..cone.dim {
                let row = &cone.matrix[r * nv..(r + 1) * nv];
                out.push(cone.offset[r] - row.iter().zip(&x).map(|(a, v)| a * v).sum::<f64>());
            }
        }
        Ok(())
    }
}
