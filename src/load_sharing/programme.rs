//! The per-sample quadratic programme in clarabel's form, built once and updated per sample.
//!
//! Variables x = [F (n muscles); reserves (m DOFs, relaxed form only)].
//! clarabel solves `min 1/2 x'Px + q'x  s.t.  A x + s = b, s in K` with the rows
//! `[R  I] x = T` (zero cone, m rows), `-F + s = -F_lb` and `F + s = F_ub` (nonnegative cone).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use super::MomentArms;
use crate::{Error, Result};

pub(crate) struct Programme {
    muscles: usize,
    dofs: usize,
    with_reserves: bool,
    p: CscMatrix<f64>,
    a: CscMatrix<f64>,
    q: Vec<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    solver: Option<DefaultSolver<f64>>,
}

pub(crate) struct Outcome {
    pub feasible: bool,
    pub accurate: bool,
    pub status: String,
    pub iterations: u32,
}

fn settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .tol_ktratio(1e-8)
        .max_iter(100)
        .build()
        .expect("clarabel settings are valid")
}

impl Programme {
    pub(crate) fn new(arms: &MomentArms, with_reserves: bool) -> Self {
        let (n, m) = (arms.muscles(), arms.dofs());
        let vars = n + if with_reserves { m } else { 0 };
        let rows = m + 2 * n;
        // P: diagonal (upper triangle), one entry per variable
        let p = CscMatrix::new(vars, vars, (0..=vars).collect(), (0..vars).collect(), vec![1.0; vars]);
        // A, column by column: muscle i has its moment arms, then -1 and +1 in its bound rows
        let mut colptr = vec![0];
        let mut rowval = Vec::new();
        for i in 0..n {
            for (k, _) in arms.column(i) {
                rowval.push(k);
            }
            rowval.push(m + i);
            rowval.push(m + n + i);
            colptr.push(rowval.len());
        }
        if with_reserves {
            for k in 0..m {
                rowval.push(k);
                colptr.push(rowval.len());
            }
        }
        let nnz = rowval.len();
        let a = CscMatrix::new(rows, vars, colptr, rowval, vec![0.0; nnz]);
        let cones = vec![SupportedConeT::ZeroConeT(m), SupportedConeT::NonnegativeConeT(2 * n)];
        Self { muscles: n, dofs: m, with_reserves, p, a, q: vec![0.0; vars], b: vec![0.0; rows], cones, solver: None }
    }

    #[allow(clippy::too_many_arguments)]
    pub(crate) fn solve(
        &mut self,
        arms: &MomentArms,
        torque: &[f64],
        lower: &[f64],
        upper: &[f64],
        hessian: &[f64],
        gradient: &[f64],
        reserve_weight: Option<f64>,
    ) -> Result<Outcome> {
        let (n, m) = (self.muscles, self.dofs);
        // scale the criterion so that its largest curvature is 1: keeps clarabel well conditioned
        let scale = hessian.iter().fold(0.0f64, |s, h| s.max(*h)).max(1e-300);
        for i in 0..n {
            self.p.nzval[i] = hessian[i] / scale;
            self.q[i] = gradient[i] / scale;
        }
        if self.with_reserves {
            let w = reserve_weight.unwrap_or(1e6);
            for k in 0..m {
                self.p.nzval[n + k] = 2.0 * w * hessian.iter().fold(0.0f64, |s, h| s.max(*h)) / scale;
                self.q[n + k] = 0.0;
            }
        }
        let mut j = 0;
        for i in 0..n {
            for (_, r) in arms.column(i) {
                self.a.nzval[j] = r;
                j += 1;
            }
            self.a.nzval[j] = -1.0;
            self.a.nzval[j + 1] = 1.0;
            j += 2;
        }
        if self.with_reserves {
            for _ in 0..m {
                self.a.nzval[j] = 1.0;
                j += 1;
            }
        }
        self.b[..m].copy_from_slice(torque);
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
                let s = DefaultSolver::new(&self.p, &self.q, &self.a, &self.b, &self.cones, settings())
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
