//! The exact answer for linear criteria (p = 1): `min g F  s.t.  R F = T, lb <= F <= ub` is a
//! linear programme, whose optimum is a vertex: m basic variables (m = DOFs) solved from the
//! torque equality, every other variable on a bound. A bounded-variable simplex finds it from
//! a basis: the previous sample's (the fast path: consecutive samples mostly share their
//! optimal basis, so it usually takes no pivot, or a dual-simplex pivot where a bound moved
//! past a basic force), or one read off clarabel's interior-point answer (the polish: that
//! answer lies within its tolerance of the optimal face).
//!
//! An answer is returned only when it passes every KKT condition: primal feasibility (bounds
//! and torque), dual feasibility (each nonbasic variable's reduced cost has the sign of its
//! bound). For a linear programme they are sufficient, so it is an optimum; where the optimum
//! is not unique (parallel costs) it is one vertex of the optimal face.

use super::polish::Quadratic;
use crate::linalg::solve_dense_in_place;

/// Work memory of the simplex (sized for one problem).
#[derive(Debug, Clone)]
pub(crate) struct Simplex {
    /// The basis: the variable of each basic position (dim DOFs).
    basis: Vec<usize>,
    /// Per variable: -1 at its lower bound, 1 at its upper bound, 0 basic.
    status: Vec<i8>,
    matrix: Vec<f64>,
    basic: Vec<f64>,
    duals: Vec<f64>,
    row: Vec<f64>,
    column: Vec<f64>,
    values: Vec<f64>,
    reduced: Vec<f64>,
    lifted: Vec<f64>,
    /// True when `basis` and `status` are the optimal basis of the last problem solved.
    warm: bool,
}

/// What one look at the current basis found.
enum Step {
    Optimal,
    Pivot,
    Fail,
}

impl Simplex {
    pub(crate) fn new(variables: usize, dofs: usize) -> Self {
        Self {
            basis: vec![0; dofs],
            status: vec![-1; variables],
            matrix: vec![0.0; dofs * dofs],
            basic: vec![0.0; dofs],
            duals: vec![0.0; dofs],
            row: vec![0.0; dofs],
            column: vec![0.0; dofs],
            values: vec![0.0; variables],
            reduced: vec![0.0; variables],
            lifted: vec![0.0; variables],
            warm: false,
        }
    }

    /// The fast path: the optimum from the last problem's optimal basis. Returns false (and
    /// writes nothing) when there is none or the simplex does not reach a point that passes
    /// every KKT check.
    pub(crate) fn run_warm(&mut self, p: &Quadratic, x: &mut [f64]) -> bool {
        self.warm && self.iterate(p, x)
    }

    /// The polish: the optimum from a basis read off `x`, an approximate optimum (clarabel's):
    /// the variables farthest inside their bounds, as many as the columns of R they make
    /// independent, are basic, the others on their nearer bound. Returns false (and leaves `x`
    /// alone) when no exact optimum passes the KKT checks from there.
    pub(crate) fn run(&mut self, p: &Quadratic, x: &mut [f64]) -> bool {
        let (n, m) = (x.len(), p.torque.len());
        self.warm = false;
        // relative room of each variable; infinite sides never hold a nonbasic variable
        for i in 0..n {
            let (lo, hi) = (p.lower[i], p.upper[i]);
            let below = if lo.is_finite() { x[i] - lo } else { f64::INFINITY };
            let above = if hi.is_finite() { hi - x[i] } else { f64::INFINITY };
            self.status[i] = if below <= above { -1 } else { 1 };
            let range = if (hi - lo).is_finite() {
                (hi - lo).max(1e-9)
            } else {
                x[i].abs().max(1.0)
            };
            self.values[i] = below.min(above) / range;
        }
        // greedy: the most interior variables whose columns stay independent (Gram-Schmidt
        // on the dense columns, held in `matrix` as orthonormal rows)
        let mut chosen = 0;
        for _ in 0..n {
            if chosen == m {
                break;
            }
            let Some(i) = (0..n)
                .filter(|&i| self.status[i] != 0)
                .max_by(|&a, &b| self.values[a].total_cmp(&self.values[b]))
            else {
                break;
            };
            // tried once: mark it examined
            let room = self.values[i];
            self.values[i] = f64::NEG_INFINITY;
            if room == f64::NEG_INFINITY {
                break;
            }
            self.column.iter_mut().for_each(|v| *v = 0.0);
            for (k, r) in p.arms.column(i) {
                self.column[k] = r;
            }
            let norm0 = self.column.iter().map(|v| v * v).sum::<f64>().sqrt();
            for c in 0..chosen {
                let q = &self.matrix[c * m..(c + 1) * m];
                let dot: f64 = q.iter().zip(&self.column).map(|(a, b)| a * b).sum();
                for k in 0..m {
                    self.column[k] -= dot * q[k];
                }
            }
            let norm = self.column.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm0 > 0.0 && norm > 1e-9 * norm0 {
                for k in 0..m {
                    self.matrix[chosen * m + k] = self.column[k] / norm;
                }
                self.basis[chosen] = i;
                self.status[i] = 0;
                chosen += 1;
            }
        }
        if chosen < m {
            return false;
        }
        for i in 0..n {
            if self.status[i] != 0 && !bound(p, i, self.status[i]).is_finite() {
                return false;
            }
        }
        self.iterate(p, x)
    }

    /// Simplex pivots from the current basis until every KKT condition holds (then the
    /// optimum is written to `x`) or a limit is reached.
    fn iterate(&mut self, p: &Quadratic, x: &mut [f64]) -> bool {
        let n = x.len();
        self.warm = false;
        for _ in 0..(4 * n + 20) {
            match self.step(p) {
                Step::Optimal => {
                    for i in 0..n {
                        x[i] = self.values[i].clamp(p.lower[i], p.upper[i]);
                    }
                    self.warm = true;
                    return true;
                }
                Step::Pivot => {}
                Step::Fail => return false,
            }
        }
        false
    }

    /// The basic solution of the current basis and its duals; one dual-simplex pivot where a
    /// basic variable is out of its bounds and the duals are feasible, one primal pivot (or a
    /// bound flip) where the point is feasible and a reduced cost has the wrong sign.
    fn step(&mut self, p: &Quadratic) -> Step {
        let (n, m) = (self.status.len(), p.torque.len());
        // x_N on their bounds, B x_B = T - N x_N
        self.basic.copy_from_slice(p.torque);
        for i in 0..n {
            if self.status[i] != 0 {
                let f = bound(p, i, self.status[i]);
                self.values[i] = f;
                for (k, r) in p.arms.column(i) {
                    self.basic[k] -= r * f;
                }
            }
        }
        self.fill_basis(p, false);
        if solve_dense_in_place(&mut self.matrix, &mut self.basic, m).is_err() {
            return Step::Fail;
        }
        for c in 0..m {
            self.values[self.basis[c]] = self.basic[c];
        }
        // B' y = g_B, reduced costs d = g - R' y
        for c in 0..m {
            self.duals[c] = p.gradient[self.basis[c]];
        }
        self.fill_basis(p, true);
        if solve_dense_in_place(&mut self.matrix, &mut self.duals, m).is_err() {
            return Step::Fail;
        }
        p.arms.transpose_times(&self.duals, &mut self.lifted);
        let scale = p.gradient.iter().fold(0.0f64, |a, g| a.max(g.abs())).max(1e-300);
        let dual_tol = 1e-9 * scale;
        // the worst bound violation of a basic variable, relative to its range
        let mut leave: Option<(usize, f64)> = None;
        for c in 0..m {
            let i = self.basis[c];
            let v = self.values[i];
            if !v.is_finite() {
                return Step::Fail;
            }
            let tol = feasibility_tolerance(p, i, v);
            let violation = (p.lower[i] - v).max(v - p.upper[i]);
            if violation > tol && leave.is_none_or(|(_, w)| violation / tol > w) {
                leave = Some((c, violation / tol));
            }
        }
        // the worst reduced cost of the wrong sign
        let mut enter: Option<(usize, f64)> = None;
        for i in 0..n {
            self.reduced[i] = p.gradient[i] - self.lifted[i];
            let wrong = match self.status[i] {
                0 => 0.0,
                s if s < 0 => -self.reduced[i],
                _ => self.reduced[i],
            };
            // a side with room to move: an infinite bound never binds
            if wrong > dual_tol && enter.is_none_or(|(_, w)| wrong > w) {
                enter = Some((i, wrong));
            }
        }
        match (leave, enter) {
            (None, None) => self.check(p),
            (Some((c, _)), None) => self.dual_pivot(p, c),
            (None, Some((j, _))) => self.primal_pivot(p, j),
            (Some(_), Some(_)) => Step::Fail,
        }
    }

    /// B (or B') of the current basis into `matrix`, row-major.
    fn fill_basis(&mut self, p: &Quadratic, transpose: bool) {
        let m = p.torque.len();
        self.matrix.iter_mut().for_each(|v| *v = 0.0);
        for c in 0..m {
            for (k, r) in p.arms.column(self.basis[c]) {
                if transpose {
                    self.matrix[c * m + k] = r;
                } else {
                    self.matrix[k * m + c] = r;
                }
            }
        }
    }

    /// Basic position c leaves (onto the bound it violates); the entering variable keeps the
    /// reduced costs of the right sign (the smallest |d_j / alpha_j| among those that move x_c
    /// back toward its bound).
    fn dual_pivot(&mut self, p: &Quadratic, c: usize) -> Step {
        let (n, m) = (self.status.len(), p.torque.len());
        let i = self.basis[c];
        let below = self.values[i] < p.lower[i];
        // rho = e_c' B^-1: B' rho = e_c; alpha_j = rho . a_j
        self.row.iter_mut().for_each(|v| *v = 0.0);
        self.row[c] = 1.0;
        self.fill_basis(p, true);
        if solve_dense_in_place(&mut self.matrix, &mut self.row, m).is_err() {
            return Step::Fail;
        }
        let mut best: Option<(usize, f64)> = None;
        for j in 0..n {
            let s = self.status[j];
            if s == 0 {
                continue;
            }
            let alpha: f64 = p.arms.column(j).map(|(k, r)| r * self.row[k]).sum();
            if alpha.abs() <= 1e-12 {
                continue;
            }
            // moving x_j off its bound changes x_c by -alpha dx_j
            let can_rise = s < 0 && bound(p, j, 1) > bound(p, j, -1);
            let can_fall = s > 0 && bound(p, j, -1) < bound(p, j, 1);
            let helps = if below {
                (can_rise && alpha < 0.0) || (can_fall && alpha > 0.0)
            } else {
                (can_rise && alpha > 0.0) || (can_fall && alpha < 0.0)
            };
            if !helps {
                continue;
            }
            let ratio = self.reduced[j].abs() / alpha.abs();
            if best.is_none_or(|(_, r)| ratio < r) {
                best = Some((j, ratio));
            }
        }
        let Some((j, _)) = best else {
            // no variable can restore the bound: the torque is out of reach
            return Step::Fail;
        };
        if !bound(p, i, if below { -1 } else { 1 }).is_finite() {
            return Step::Fail;
        }
        self.status[i] = if below { -1 } else { 1 };
        self.status[j] = 0;
        self.basis[c] = j;
        Step::Pivot
    }

    /// Nonbasic j moves off its bound (its reduced cost says the criterion falls): as far as
    /// its own range or the first basic variable to reach a bound allows.
    fn primal_pivot(&mut self, p: &Quadratic, j: usize) -> Step {
        let m = p.torque.len();
        let direction = if self.status[j] < 0 { 1.0 } else { -1.0 };
        // w = B^-1 a_j: x_B changes by -w direction theta
        self.column.iter_mut().for_each(|v| *v = 0.0);
        for (k, r) in p.arms.column(j) {
            self.column[k] = r;
        }
        self.fill_basis(p, false);
        if solve_dense_in_place(&mut self.matrix, &mut self.column, m).is_err() {
            return Step::Fail;
        }
        let mut limit = p.upper[j] - p.lower[j];
        let mut leaving: Option<(usize, i8)> = None;
        for c in 0..m {
            let change = -self.column[c] * direction;
            let i = self.basis[c];
            let v = self.values[i];
            let (room, side) = if change > 1e-12 {
                (p.upper[i] - v, 1)
            } else if change < -1e-12 {
                (v - p.lower[i], -1)
            } else {
                continue;
            };
            let theta = room.max(0.0) / change.abs();
            if theta < limit {
                limit = theta;
                leaving = Some((c, side));
            }
        }
        if !limit.is_finite() {
            return Step::Fail;
        }
        match leaving {
            // its own other bound first: a bound flip, the basis stays
            None => self.status[j] = -self.status[j],
            Some((c, side)) => {
                let i = self.basis[c];
                if !bound(p, i, side).is_finite() {
                    return Step::Fail;
                }
                self.status[i] = side;
                self.status[j] = 0;
                self.basis[c] = j;
            }
        }
        Step::Pivot
    }

    /// The last check of an optimal basis: the torque is met by the clamped point.
    fn check(&mut self, p: &Quadratic) -> Step {
        let m = p.torque.len();
        for k in 0..m {
            self.row[k] = 0.0;
        }
        for (i, &v) in self.values.iter().enumerate() {
            let v = v.clamp(p.lower[i], p.upper[i]);
            for (k, r) in p.arms.column(i) {
                self.row[k] += r * v;
            }
        }
        for k in 0..m {
            if (self.row[k] - p.torque[k]).abs() > 1e-9 * (1.0 + p.torque[k].abs()) {
                return Step::Fail;
            }
        }
        Step::Optimal
    }
}

/// Variable i's lower (side < 0) or upper bound.
fn bound(p: &Quadratic, i: usize, side: i8) -> f64 {
    if side < 0 {
        p.lower[i]
    } else {
        p.upper[i]
    }
}

/// How far past a bound variable i may be at value v (N): 1e-9 of its range, at least 1e-9.
fn feasibility_tolerance(p: &Quadratic, i: usize, v: f64) -> f64 {
    let range = p.upper[i] - p.lower[i];
    1e-9 * if range.is_finite() {
        range.max(1.0)
    } else {
        v.abs().max(1.0)
    }
}
