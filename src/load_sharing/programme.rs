//! The per-sample conic programme in clarabel's form, built once and updated per sample.
//!
//! Variables x = [F (n muscles); lambda (u element unknowns); reserves (m DOFs, relaxed form
//! only); t_c (one per power term); t_e (one per maximum term)]. clarabel solves
//! `min 1/2 x'Px + q'x  s.t.  A x + s = b, s in K` with the rows, in this order:
//! - `[R C I] x = T - tau_known` (zero cone, m rows);
//! - `-F + s = -F_lb` and `F + s = F_ub` (nonnegative cone, 2n rows);
//! - `-lambda + s = -lambda_lb` and `lambda + s = lambda_ub` for the unknowns that have those
//!   bounds (nonnegative cone);
//! - per piece of a maximum term, `s = t_e - (a + b F)/z_e >= 0` (nonnegative cone);
//! - per power term, `s = (t_c, 1, (a + b F)/z_c)` in the power cone of alpha = 1/p, i.e.
//!   `t_c >= |a + b F|^p / z_c^p`;
//! - per element cone, `s = (b_c - A_c [F; lambda]) / z_c` in the second-order cone (dense in
//!   F and lambda, so that its sparsity does not depend on the pose).
//!
//! z_c and z_e are per-sample scales (the largest |a + b F| over the bounds) that keep every
//! epigraph variable of order one; the costs are multiplied by z^p and z to compensate, and the
//! whole objective is divided by its largest term so that clarabel sees numbers of order one.
//! An element cone's rows are divided by the size of their offset (the cone is homogeneous), and
//! a programme with element cones is solved to tighter tolerances (1e-13): an active cone is not
//! polished, so its accuracy is clarabel's.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use super::element_rows::ElementRows;
use super::MomentArms;
use crate::constraint::{ConstraintLayout, SampleConstraints};
use crate::criterion::ConicForm;
use crate::{Error, Result};

pub(crate) struct Programme {
    muscles: usize,
    dofs: usize,
    with_reserves: bool,
    elements: ElementRows,
    /// Per muscle: the rows of A below its bound rows that hold its force (pieces, cones), in
    /// storage order: `Entry::Piece(term, piece)` or `Entry::Power(term)`.
    entries: Vec<Vec<Entry>>,
    pieces: usize,
    p: CscMatrix<f64>,
    a: CscMatrix<f64>,
    q: Vec<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    solver: Option<DefaultSolver<f64>>,
}

#[derive(Clone, Copy)]
enum Entry {
    Piece(usize, usize),
    Power(usize),
}

pub(crate) struct Outcome {
    pub feasible: bool,
    pub accurate: bool,
    pub status: String,
    pub iterations: u32,
}

/// clarabel's settings; `tight` for programmes with element cones, whose answer is not
/// polished on an active cone (their accuracy is clarabel's).
fn settings(tight: bool) -> DefaultSettings<f64> {
    let tol = if tight { TIGHT } else { 1e-10 };
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .tol_gap_abs(tol)
        .tol_gap_rel(tol)
        .tol_feas(tol)
        .tol_ktratio(1e-8)
        .max_iter(200)
        .build()
        .expect("clarabel settings are valid")
}

const TIGHT: f64 = 1e-13;

impl Programme {
    pub(crate) fn new(
        arms: &MomentArms,
        form: &ConicForm,
        with_reserves: bool,
        layout: &ConstraintLayout,
    ) -> Result<Self> {
        let (n, m) = (arms.muscles(), arms.dofs());
        if layout.muscles != n || layout.dofs != m {
            return Err(Error::invalid(format!(
                "load sharing: the constraints are laid out for {} muscles and {} DOFs, the moment arms have {n} and {m}",
                layout.muscles, layout.dofs
            )));
        }
        let u = layout.unknowns();
        let elements = ElementRows::new(layout);
        let (bound_rows, cone_rows) = (elements.bound_rows, elements.cone_rows);
        if form.muscles() != n {
            return Err(Error::invalid(format!(
                "load sharing: the criterion's form has {} muscles, the moment arms {n}",
                form.muscles()
            )));
        }
        if let Some(t) = form
            .powers
            .iter()
            .find(|t| !(t.exponent > 1.0 && t.exponent.is_finite()) || t.muscle >= n)
        {
            return Err(Error::invalid(format!(
                "load sharing: a power term needs an exponent > 1 and a muscle < {n}, got {} and {}",
                t.exponent, t.muscle
            )));
        }
        let reserves = if with_reserves { m } else { 0 };
        let (np, ne) = (form.powers.len(), form.maxima.len());
        let pieces: usize = form.maxima.iter().map(|e| e.pieces.len()).sum();
        let vars = n + u + reserves + np + ne;
        let piece_row0 = m + 2 * n + bound_rows;
        let power_row0 = piece_row0 + pieces;
        let cone_row0 = power_row0 + 3 * np;
        let rows = cone_row0 + cone_rows;
        let mut entries = vec![Vec::new(); n];
        for (e, term) in form.maxima.iter().enumerate() {
            for (k, piece) in term.pieces.iter().enumerate() {
                if piece.muscle >= n {
                    return Err(Error::invalid(format!(
                        "load sharing: a maximum term names muscle {}",
                        piece.muscle
                    )));
                }
                entries[piece.muscle].push(Entry::Piece(e, k));
            }
        }
        for (c, term) in form.powers.iter().enumerate() {
            entries[term.muscle].push(Entry::Power(c));
        }
        // P: diagonal (upper triangle), one entry per variable
        let p = CscMatrix::new(vars, vars, (0..=vars).collect(), (0..vars).collect(), vec![0.0; vars]);
        let mut colptr = vec![0];
        let mut rowval = Vec::new();
        let mut piece_rows = Vec::with_capacity(ne);
        let mut next = piece_row0;
        for term in &form.maxima {
            piece_rows.push(next);
            next += term.pieces.len();
        }
        for (i, muscle_entries) in entries.iter().enumerate() {
            rowval.extend(arms.column(i).map(|(k, _)| k));
            rowval.push(m + i);
            rowval.push(m + n + i);
            for entry in muscle_entries {
                rowval.push(match *entry {
                    Entry::Piece(e, k) => piece_rows[e] + k,
                    Entry::Power(c) => power_row0 + 3 * c + 2,
                });
            }
            rowval.extend(cone_row0..rows);
            colptr.push(rowval.len());
        }
        elements.columns(m + 2 * n, cone_row0..rows, &mut rowval, &mut colptr);
        for k in 0..reserves {
            rowval.push(k);
            colptr.push(rowval.len());
        }
        for c in 0..np {
            rowval.push(power_row0 + 3 * c);
            colptr.push(rowval.len());
        }
        for (e, term) in form.maxima.iter().enumerate() {
            rowval.extend(piece_rows[e]..piece_rows[e] + term.pieces.len());
            colptr.push(rowval.len());
        }
        let nnz = rowval.len();
        let a = CscMatrix::new(rows, vars, colptr, rowval, vec![0.0; nnz]);
        let mut cones = vec![
            SupportedConeT::ZeroConeT(m),
            SupportedConeT::NonnegativeConeT(2 * n + bound_rows + pieces),
        ];
        cones.extend(form.powers.iter().map(|t| SupportedConeT::PowerConeT(1.0 / t.exponent)));
        cones.extend(layout.cone_dims.iter().map(|&d| SupportedConeT::SecondOrderConeT(d)));
        let mut b = vec![0.0; rows];
        for c in 0..np {
            b[power_row0 + 3 * c + 1] = 1.0;
        }
        Ok(Self {
            muscles: n,
            dofs: m,
            with_reserves,
            elements,
            entries,
            pieces,
            p,
            a,
            q: vec![0.0; vars],
            b,
            cones,
            solver: None,
        })
    }

    /// Writes this sample's numbers and solves: `rhs` = T - tau_known (N m or N, dim DOFs),
    /// the muscles' bounds (N, dim muscles), the criterion's form and the elements' numbers.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn solve(
        &mut self,
        arms: &MomentArms,
        rhs: &[f64],
        lower: &[f64],
        upper: &[f64],
        form: &ConicForm,
        sample: &SampleConstraints,
        reserve_weight: f64,
    ) -> Result<Outcome> {
        let (n, m) = (self.muscles, self.dofs);
        let u = self.elements.layout.unknowns();
        let reserves = if self.with_reserves { m } else { 0 };
        let (np, ne) = (form.powers.len(), form.maxima.len());
        let piece_row0 = m + 2 * n + self.elements.bound_rows;
        let power_row0 = piece_row0 + self.pieces;
        let cone_row0 = power_row0 + 3 * np;
        let range = |i: usize, a: f64, b: f64| (a + b * lower[i]).abs().max((a + b * upper[i]).abs());
        let positive_or_one = |z: f64| if z > 0.0 && z.is_finite() { z } else { 1.0 };
        // scales of the epigraph variables and the costs they carry
        let power_scale = |c: usize| {
            let t = &form.powers[c];
            positive_or_one(range(t.muscle, t.offset, t.slope))
        };
        let max_scale = |e: usize| {
            let t = &form.maxima[e];
            positive_or_one(
                t.pieces
                    .iter()
                    .map(|q| range(q.muscle, q.offset, q.slope))
                    .fold(0.0, f64::max),
            )
        };
        let mut sigma = 0.0f64;
        let mut force_scale = 1e-3f64;
        for i in 0..n {
            let f = lower[i].abs().max(upper[i].abs()).max(1e-3);
            force_scale = force_scale.max(f);
            sigma = sigma.max(form.hessian[i] * f * f).max(form.gradient[i].abs() * f);
        }
        for j in 0..u {
            let f = ElementRows::unknown_scale(sample, j, force_scale);
            sigma = sigma.max(sample.hessian[j] * f * f).max(sample.gradient[j].abs() * f);
        }
        for c in 0..np {
            sigma = sigma.max(form.powers[c].cost * power_scale(c).powf(form.powers[c].exponent));
        }
        for e in 0..ne {
            sigma = sigma.max(form.maxima[e].cost * max_scale(e));
        }
        let sigma = positive_or_one(sigma);
        for i in 0..n {
            self.p.nzval[i] = form.hessian[i] / sigma;
            self.q[i] = form.gradient[i] / sigma;
        }
        for j in 0..u {
            self.p.nzval[n + j] = sample.hessian[j] / sigma;
            self.q[n + j] = sample.gradient[j] / sigma;
        }
        for k in 0..reserves {
            self.p.nzval[n + u + k] = match &form.reserve_weights {
                Some(w) => 2.0 * w[k] / sigma,
                None => 2.0 * reserve_weight,
            };
            self.q[n + u + k] = 0.0;
        }
        for c in 0..np {
            let t = &form.powers[c];
            self.q[n + u + reserves + c] = t.cost * power_scale(c).powf(t.exponent) / sigma;
            self.b[power_row0 + 3 * c + 2] = t.offset / power_scale(c);
        }
        for e in 0..ne {
            let z = max_scale(e);
            self.q[n + u + reserves + np + e] = form.maxima[e].cost * z / sigma;
        }
        let mut row = piece_row0;
        for term in &form.maxima {
            let z = positive_or_one(
                term.pieces
                    .iter()
                    .map(|q| range(q.muscle, q.offset, q.slope))
                    .fold(0.0, f64::max),
            );
            for piece in &term.pieces {
                self.b[row] = -piece.offset / z;
                row += 1;
            }
        }
        let (bounds, cones) = self.b[m + 2 * n..].split_at_mut(cone_row0 - m - 2 * n);
        self.elements.write_b(
            sample,
            lower,
            upper,
            force_scale,
            &mut bounds[..self.elements.bound_rows],
            cones,
        );
        let mut j = 0;
        for i in 0..n {
            for (_, r) in arms.column(i) {
                self.a.nzval[j] = r;
                j += 1;
            }
            self.a.nzval[j] = -1.0;
            self.a.nzval[j + 1] = 1.0;
            j += 2;
            for entry in &self.entries[i] {
                self.a.nzval[j] = match *entry {
                    Entry::Piece(e, k) => form.maxima[e].pieces[k].slope / max_scale(e),
                    Entry::Power(c) => -form.powers[c].slope / power_scale(c),
                };
                j += 1;
            }
            j += self.elements.cone_entries(sample, i, &mut self.a.nzval[j..]);
        }
        j += self.elements.unknown_entries(sample, &mut self.a.nzval[j..]);
        for _ in 0..reserves {
            self.a.nzval[j] = 1.0;
            j += 1;
        }
        // epigraph columns: -1 in each of their rows
        self.a.nzval[j..].iter_mut().for_each(|v| *v = -1.0);
        self.b[..m].copy_from_slice(rhs);
        for i in 0..n {
            self.b[m + i] = -lower[i];
            self.b[m + n + i] = upper[i];
        }
        let solver = match &mut self.solver {
            Some(s) => {
                let update = s
                    .update_P(&self.p.nzval)
                    .and_then(|_| s.update_q(&self.q))
                    .and_then(|_| s.update_A(&self.a.nzval))
                    .and_then(|_| s.update_b(&self.b));
                update.map_err(|e| Error::invalid(format!("load sharing: clarabel refused an update: {e:?}")))?;
                s
            }
            None => {
                let s = DefaultSolver::new(
                    &self.p,
                    &self.q,
                    &self.a,
                    &self.b,
                    &self.cones,
                    settings(self.elements.cone_rows > 0),
                )
                .map_err(|e| Error::invalid(format!("load sharing: clarabel set-up failed: {e}")))?;
                self.solver.insert(s)
            }
        };
        solver.solve();
        let status = solver.solution.status;
        let feasible = matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved);
        Ok(Outcome {
            feasible: feasible || (self.with_reserves && !matches!(status, SolverStatus::NumericalError)),
            accurate: status == SolverStatus::Solved,
            status: format!("{status:?}"),
            iterations: solver.solution.iterations,
        })
    }

    pub(crate) fn solution(&self) -> &[f64] {
        self.solver.as_ref().map_or(&[], |s| s.solution.x.as_slice())
    }
}
