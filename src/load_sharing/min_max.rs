//! The exact answer for min/max criteria (one maximum term plus a strictly convex quadratic
//! part: `min_max` with its secondary term eps > 0):
//!
//! ```text
//! min  c t + sum_i (1/2 h_i F_i^2 + g_i F_i)
//! s.t. R F = T,  lb <= F <= ub,  a_i + b_i F_i <= t  (one piece per muscle, b_i > 0)
//! ```
//!
//! The programme is strictly convex in F (h > 0), so its optimum is unique, the non-maximal
//! muscles included: the secondary term is the tie-break that both this path and clarabel
//! solve for, and the answers are compared on every force.
//!
//! An active-set method in (F, t): each variable is free, on its lower or upper bound, or
//! *capped* (its piece tight: F_i = (t - a_i) / b_i). For a given set, the torque equality and
//! the pieces' multipliers summing to c (`sum nu_i = c`, stationarity in t) are m + 1 linear
//! equations in the torque multipliers lambda and t:
//!
//! ```text
//! [ M    v ] [lambda]   [ T + sum_free r g/h + sum_capped r a/b - sum_bound r F ]
//! [ v'  -s ] [  t   ] = [ c - sum_capped (h a / b^2 - g / b)                      ]
//! ```
//!
//! with M = sum_free r r' / h, v = sum_capped r / b, s = sum_capped h / b^2. A variable may
//! also be *pinned*: on its lower bound with its piece setting t (t = a_k + b_k lb_k, as when
//! an antagonist's least force is the largest normalised force); then the last row is that
//! equation, the capped variables are fixed with t, and the pinned piece's multiplier takes
//! what the capped ones leave of c (>= 0, with its lower bound's multiplier >= 0). One variable
//! changes its state per step (the worst primal violation first, then the worst multiplier of
//! the wrong sign) until every KKT condition holds: bounds, pieces below t, torque, the bound
//! multipliers' and the pieces' multipliers' signs. The set comes from the previous sample's
//! optimum (the fast path) or from clarabel's interior-point answer (its polish); where the
//! steps do not converge from it, a bracketed search over t with the bound-only [`Polish`]
//! (the pieces as upper bounds at each t; their multipliers' sum falls as t rises) gives a set
//! near the optimum's to start again from. An answer is
//! returned only when every check passes; the conditions are sufficient for this convex
//! programme, so it is the optimum.

use super::polish::{Polish, Quadratic};
use crate::criterion::MaxTerm;
use crate::linalg::solve_dense_in_place;

const FREE: i8 = 0;
const LOWER: i8 = -1;
const UPPER: i8 = 1;
const CAPPED: i8 = 2;
/// On the lower bound with its piece setting t (t = a + b lb): at most one variable.
const PINNED: i8 = 3;

/// Work memory of the min/max active set (sized for one problem).
#[derive(Debug, Clone)]
pub(crate) struct MinMaxActiveSet {
    /// Per variable: FREE, LOWER, UPPER or CAPPED.
    state: Vec<i8>,
    /// Per variable: the piece's offset a and slope b (b = 0: no piece).
    offset: Vec<f64>,
    slope: Vec<f64>,
    matrix: Vec<f64>,
    rhs: Vec<f64>,
    lifted: Vec<f64>,
    candidate: Vec<f64>,
    /// The search's bounds of F at a given t and its trial point (dim variables).
    capped_upper: Vec<f64>,
    trial: Vec<f64>,
    /// t of the last optimum found.
    previous: f64,
    /// t of the last set solved.
    t: f64,
    /// True when `state` holds the optimal set of the last problem solved.
    warm: bool,
}

/// What one look at the current set found.
enum Verdict {
    Optimal,
    Change(usize, i8),
    Fail,
}

impl MinMaxActiveSet {
    pub(crate) fn new(variables: usize, dofs: usize) -> Self {
        Self {
            state: vec![FREE; variables],
            offset: vec![0.0; variables],
            slope: vec![0.0; variables],
            matrix: vec![0.0; (dofs + 1) * (dofs + 1)],
            rhs: vec![0.0; dofs + 1],
            lifted: vec![0.0; variables],
            candidate: vec![0.0; variables],
            capped_upper: vec![0.0; variables],
            trial: vec![0.0; variables],
            previous: f64::NAN,
            t: f64::NAN,
            warm: false,
        }
    }

    /// True when the form suits this path: one maximum term of positive cost whose pieces all
    /// rise with their force and name distinct variables, no power terms, and a positive
    /// quadratic part on every variable (`hessian`, dim variables).
    pub(crate) fn applies(maxima: &[MaxTerm], powers: usize, hessian: &[f64]) -> bool {
        let [term] = maxima else { return false };
        powers == 0
            && term.cost > 0.0
            && term.cost.is_finite()
            && term
                .pieces
                .iter()
                .all(|p| p.slope > 0.0 && p.slope.is_finite() && p.offset.is_finite() && p.muscle < hessian.len())
            && hessian.iter().all(|&h| h > 0.0 && h.is_finite())
    }

    /// Reads the pieces into per-variable arrays; false when two pieces name one variable.
    fn load(&mut self, term: &MaxTerm) -> bool {
        self.slope.iter_mut().for_each(|b| *b = 0.0);
        for q in &term.pieces {
            if self.slope[q.muscle] != 0.0 {
                return false;
            }
            self.offset[q.muscle] = q.offset;
            self.slope[q.muscle] = q.slope;
        }
        true
    }

    /// The fast path: the optimum from the last problem's optimal set, else from the set a
    /// search over t from the last optimum's t finds. Returns false (and writes nothing) when
    /// there is none or no point passes every KKT check from there.
    pub(crate) fn run_warm(&mut self, polish: &mut Polish, p: &Quadratic, term: &MaxTerm, x: &mut [f64]) -> bool {
        if !(self.warm && self.load(term)) {
            return false;
        }
        let t0 = self.previous;
        self.refine(p, term.cost, x) || (self.search(polish, p, term, t0, x) && self.refine(p, term.cost, x))
    }

    /// The polish: the optimum from a set read off `x`, an approximate optimum (clarabel's):
    /// variables within 1e-9 of their range of a bound on it, the others capped where their
    /// piece is within 1e-7 of the largest, else free. Returns false (and leaves `x` alone)
    /// when no point passes the KKT checks from there.
    pub(crate) fn run(&mut self, polish: &mut Polish, p: &Quadratic, term: &MaxTerm, x: &mut [f64]) -> bool {
        self.warm = false;
        if !self.load(term) {
            return false;
        }
        let n = x.len();
        let mut top = f64::NEG_INFINITY;
        for i in 0..n {
            if self.slope[i] > 0.0 {
                top = top.max(self.offset[i] + self.slope[i] * x[i]);
            }
        }
        if !top.is_finite() {
            return false;
        }
        let near = 1e-7 * top.abs().max(f64::MIN_POSITIVE);
        for i in 0..n {
            let (lo, hi) = (p.lower[i], p.upper[i]);
            let range = hi - lo;
            let tol = 1e-9
                * if range.is_finite() {
                    range.max(1.0)
                } else {
                    x[i].abs().max(1.0)
                };
            self.state[i] = if x[i] - lo <= tol {
                if self.slope[i] > 0.0 && top - (self.offset[i] + self.slope[i] * x[i]) <= near {
                    PINNED
                } else {
                    LOWER
                }
            } else if hi - x[i] <= tol {
                UPPER
            } else if self.slope[i] > 0.0 && top - (self.offset[i] + self.slope[i] * x[i]) <= near {
                CAPPED
            } else {
                FREE
            };
        }
        // one pinned variable at most: the highest floor
        let floor = |i: usize| self.offset[i] + self.slope[i] * p.lower[i];
        let pinned = (0..n)
            .filter(|&i| self.state[i] == PINNED)
            .max_by(|&a, &b| floor(a).total_cmp(&floor(b)));
        for i in 0..n {
            if self.state[i] == PINNED && Some(i) != pinned {
                self.state[i] = LOWER;
            }
        }
        self.refine(p, term.cost, x) || (self.search(polish, p, term, top, x) && self.refine(p, term.cost, x))
    }

    /// The set near the optimum's, found by a search over t from `t0`: at each t the pieces are
    /// upper bounds F_i <= (t - a_i) / b_i, the bound-only QP of the exact [`Polish`], whose
    /// pieces' multipliers sum to phi(t), falling as t rises; bisection and secant steps in a
    /// bracket of phi(t) = c. Writes the states read off the last QP near the root; false when
    /// no QP was solved.
    fn search(&mut self, polish: &mut Polish, p: &Quadratic, term: &MaxTerm, t0: f64, x: &[f64]) -> bool {
        let n = x.len();
        let c = term.cost;
        // below t_min some piece's cap would be under its force's lower bound
        let t_min = (0..n)
            .filter(|&i| self.slope[i] > 0.0)
            .map(|i| self.offset[i] + self.slope[i] * p.lower[i])
            .fold(f64::NEG_INFINITY, f64::max);
        if !t_min.is_finite() || !t0.is_finite() {
            return false;
        }
        let scale = t0.abs().max(t_min.abs()).max(1e-12);
        let (mut lo, mut hi) = (t_min, f64::INFINITY);
        let (mut phi_lo, mut phi_hi) = (f64::NAN, f64::NAN);
        let mut t = t0.max(t_min);
        let mut step = 1e-3 * scale;
        let mut found = None;
        self.trial.copy_from_slice(x);
        for _ in 0..80 {
            match self.phi(polish, p, t) {
                None => {
                    // the torque is out of reach under the caps: t must rise
                    lo = lo.max(t);
                    phi_lo = f64::INFINITY;
                }
                Some(phi) => {
                    found = Some(t);
                    if (phi - c).abs() <= 1e-12 * c {
                        break;
                    }
                    if phi > c {
                        (lo, phi_lo) = (t, phi);
                    } else {
                        (hi, phi_hi) = (t, phi);
                        if t <= t_min {
                            // a variable on its lower bound sets t: the floor is the optimum's t
                            break;
                        }
                    }
                }
            }
            if hi - lo <= 1e-13 * scale {
                break;
            }
            t = if !hi.is_finite() {
                step *= 4.0;
                lo + step
            } else if phi_lo.is_finite() && phi_hi.is_finite() && phi_lo != phi_hi {
                // secant inside the bracket, kept away from its ends
                let s = lo + (phi_lo - c) * (hi - lo) / (phi_lo - phi_hi);
                s.clamp(lo + 0.01 * (hi - lo), hi - 0.01 * (hi - lo))
            } else if lo == t_min && phi_lo.is_nan() {
                // is the floor itself the optimum?
                lo
            } else {
                0.5 * (lo + hi)
            };
            if t == lo && !phi_lo.is_nan() {
                t = 0.5 * (lo + hi);
            }
        }
        let Some(t) = found else { return false };
        if self.phi(polish, p, t).is_none() {
            return false;
        }
        // the states of the QP at t; the highest floor at or above t is pinned
        let active = polish.active();
        let mut pinned: Option<usize> = None;
        for i in 0..n {
            let capped = self.slope[i] > 0.0 && self.capped_upper[i] < p.upper[i];
            self.state[i] = match active[i] {
                a if a < 0 => LOWER,
                a if a > 0 && capped => {
                    if self.capped_upper[i] <= p.lower[i] {
                        let floor = |k: usize| self.offset[k] + self.slope[k] * p.lower[k];
                        if pinned.is_none_or(|k| floor(i) > floor(k)) {
                            pinned = Some(i);
                        }
                        LOWER
                    } else {
                        CAPPED
                    }
                }
                a if a > 0 => UPPER,
                _ => FREE,
            };
        }
        if let Some(k) = pinned {
            self.state[k] = PINNED;
        }
        true
    }

    /// phi(t): the pieces' multipliers at the optimum of the QP with the caps of t (solved into
    /// `trial`, the polish's active set left in `polish`); `None` when that QP fails its checks.
    fn phi(&mut self, polish: &mut Polish, p: &Quadratic, t: f64) -> Option<f64> {
        let n = self.trial.len();
        self.capped_upper.copy_from_slice(p.upper);
        for i in 0..n {
            if self.slope[i] > 0.0 {
                let cap = (t - self.offset[i]) / self.slope[i];
                self.capped_upper[i] = p.upper[i].min(cap.max(p.lower[i]));
            }
        }
        let at_t = Quadratic {
            upper: &self.capped_upper,
            ..*p
        };
        self.candidate.copy_from_slice(&self.trial);
        let solved = polish.run_warm(&at_t, &mut self.candidate) || {
            self.candidate.copy_from_slice(&self.trial);
            polish.run(&at_t, &mut self.candidate)
        };
        if !solved {
            return None;
        }
        self.trial.copy_from_slice(&self.candidate);
        let (active, lifted) = (polish.active(), polish.lifted());
        let mut phi = 0.0;
        for i in 0..n {
            if self.slope[i] > 0.0 && active[i] > 0 && self.capped_upper[i] < p.upper[i] {
                let kkt = p.hessian[i] * self.trial[i] + p.gradient[i] - lifted[i];
                phi += (-kkt).max(0.0) / self.slope[i];
            }
        }
        Some(phi)
    }

    /// Changes one state at a time from `self.state` until every KKT condition holds.
    fn refine(&mut self, p: &Quadratic, cost: f64, x: &mut [f64]) -> bool {
        let n = x.len();
        self.warm = false;
        for _ in 0..(3 * n + 8) {
            match self.try_set(p, cost, x) {
                Verdict::Optimal => {
                    x.copy_from_slice(&self.candidate);
                    self.warm = true;
                    self.previous = self.t;
                    return true;
                }
                Verdict::Change(i, state) => {
                    if state == PINNED {
                        // the new floor is above the old one's
                        self.state.iter_mut().filter(|s| **s == PINNED).for_each(|s| *s = LOWER);
                    }
                    self.state[i] = state;
                }
                Verdict::Fail => {
                    return false;
                }
            }
        }
        false
    }

    /// Solves the equations of the current set, and checks the point they give.
    fn try_set(&mut self, p: &Quadratic, cost: f64, x: &[f64]) -> Verdict {
        let Quadratic {
            arms,
            torque,
            lower,
            upper,
            hessian,
            gradient,
        } = *p;
        let n = x.len();
        let m = arms.dofs();
        let w = m + 1;
        self.matrix.iter_mut().for_each(|v| *v = 0.0);
        self.rhs[..m].copy_from_slice(torque);
        self.rhs[m] = cost;
        // t is the pinned variable's floor, if there is one: then the capped variables are
        // fixed with it, and the pieces' multipliers are checked below
        let pinned = (0..n).find(|&i| self.state[i] == PINNED);
        let floor = pinned.map(|k| self.offset[k] + self.slope[k] * lower[k]);
        let mut capped = 0usize;
        for i in 0..n {
            let (h, g) = (hessian[i], gradient[i]);
            let (a, b) = (self.offset[i], self.slope[i]);
            match self.state[i] {
                FREE => {
                    for (k, rk) in arms.column(i) {
                        self.rhs[k] += rk * g / h;
                        for (l, rl) in arms.column(i) {
                            self.matrix[k * w + l] += rk * rl / h;
                        }
                    }
                }
                CAPPED => {
                    capped += 1;
                    if let Some(t) = floor {
                        for (k, r) in arms.column(i) {
                            self.rhs[k] -= r * (t - a) / b;
                        }
                        continue;
                    }
                    for (k, r) in arms.column(i) {
                        self.rhs[k] += r * a / b;
                        self.matrix[k * w + m] += r / b;
                        self.matrix[m * w + k] += r / b;
                    }
                    self.matrix[m * w + m] -= h / (b * b);
                    self.rhs[m] -= h * a / (b * b) - g / b;
                }
                side => {
                    let f = if side == UPPER { upper[i] } else { lower[i] };
                    for (k, r) in arms.column(i) {
                        self.rhs[k] -= r * f;
                    }
                }
            }
        }
        if let Some(t) = floor {
            self.matrix[m * w..].iter_mut().for_each(|v| *v = 0.0);
            self.matrix[m * w + m] = 1.0;
            self.rhs[m] = t;
        } else if capped == 0 {
            // t is free of every equation: the sum of the pieces' multipliers cannot reach c
            self.matrix[m * w + m] = 1.0;
            self.rhs[m] = 0.0;
        }
        // DOFs that no free or capped variable moves: their torque must be met by the bounds
        for k in 0..m {
            if self.matrix[k * w + k] == 0.0 && self.matrix[k * w + m] == 0.0 {
                if self.rhs[k].abs() > 1e-12 * (1.0 + torque[k].abs()) {
                    return self.release(p, x, Some((k, self.rhs[k])));
                }
                self.matrix[k * w + k] = 1.0;
                self.rhs[k] = 0.0;
            }
        }
        if solve_dense_in_place(&mut self.matrix, &mut self.rhs, w).is_err() {
            // fewer free directions than DOFs
            return self.release(p, x, None);
        }
        let t = self.rhs[m];
        self.t = t;
        arms.transpose_times(&self.rhs[..m], &mut self.lifted);
        for i in 0..n {
            self.candidate[i] = match self.state[i] {
                FREE => (self.lifted[i] - gradient[i]) / hessian[i],
                CAPPED => (t - self.offset[i]) / self.slope[i],
                UPPER => upper[i],
                _ => lower[i],
            };
            if !self.candidate[i].is_finite() {
                return Verdict::Fail;
            }
        }
        if capped == 0 && pinned.is_none() {
            // cap the variable of the largest piece
            let top = (0..n)
                .filter(|&i| self.slope[i] > 0.0)
                .max_by(|&a, &b| self.piece(a).total_cmp(&self.piece(b)));
            return top.map_or(Verdict::Fail, |i| Verdict::Change(i, CAPPED));
        }
        // primal checks first (the worst relative to its tolerance), then the multipliers
        let mut primal: Option<(usize, i8, f64)> = None;
        let mut consider = |i: usize, state: i8, violation: f64, tol: f64| {
            if violation > tol && primal.is_none_or(|(_, _, w)| violation / tol > w) {
                primal = Some((i, state, violation / tol));
            }
        };
        for i in 0..n {
            let f = self.candidate[i];
            let tol = feasibility_tolerance(lower[i], upper[i], f);
            let b = self.slope[i];
            match self.state[i] {
                FREE | CAPPED => {
                    // a capped variable below its lower bound: its floor is above t
                    let below = if self.state[i] == CAPPED { PINNED } else { LOWER };
                    consider(i, below, lower[i] - f, tol);
                    consider(i, UPPER, f - upper[i], tol);
                    if self.state[i] == FREE && b > 0.0 {
                        // the piece above t: F beyond its cap (t - a) / b, in newtons
                        consider(i, CAPPED, f - (t - self.offset[i]) / b, tol);
                    }
                }
                // its floor above t: it sets t
                LOWER if b > 0.0 => consider(i, PINNED, f - (t - self.offset[i]) / b, tol),
                UPPER if b > 0.0 => consider(i, CAPPED, f - (t - self.offset[i]) / b, tol),
                _ => {}
            }
        }
        if let Some((i, state, _)) = primal {
            return Verdict::Change(i, state);
        }
        // multipliers: bound ones (criterion units per newton), the pieces' (criterion units)
        let mut scale = cost * self.slope.iter().fold(0.0f64, |s, &b| s.max(b));
        for i in 0..n {
            scale = scale.max((hessian[i] * self.candidate[i] + gradient[i]).abs());
        }
        let dual_tol = 1e-10 * scale.max(f64::MIN_POSITIVE);
        let mut dual: Option<(usize, i8, f64)> = None;
        let mut consider = |i: usize, state: i8, wrong: f64, tol: f64| {
            if wrong > tol && dual.is_none_or(|(_, _, w)| wrong / tol > w) {
                dual = Some((i, state, wrong / tol));
            }
        };
        // the pinned variable's piece takes what the capped ones leave of c
        let mut rest = cost;
        for i in 0..n {
            let slope = hessian[i] * self.candidate[i] + gradient[i] - self.lifted[i];
            match self.state[i] {
                LOWER => consider(i, FREE, -slope, dual_tol),
                UPPER => consider(i, FREE, slope, dual_tol),
                // nu_i b_i = -slope >= 0
                CAPPED => {
                    consider(i, FREE, slope, dual_tol);
                    rest += slope / self.slope[i];
                }
                _ => {}
            }
        }
        if let Some(k) = pinned {
            // nu_k = rest >= 0, else t rises off the floor; the lower bound's multiplier
            // slope_k + nu_k b_k >= 0, else the variable rises with t
            let slope = hessian[k] * self.candidate[k] + gradient[k] - self.lifted[k];
            consider(k, LOWER, -rest, 1e-10 * cost);
            consider(k, CAPPED, -(slope + rest * self.slope[k]), dual_tol);
        }
        if let Some((i, state, _)) = dual {
            return Verdict::Change(i, state);
        }
        // the last check: the clamped point meets the torque
        for i in 0..n {
            self.candidate[i] = self.candidate[i].clamp(lower[i], upper[i]);
        }
        arms.torque(&self.candidate, &mut self.rhs[..m]);
        for k in 0..m {
            if (self.rhs[k] - torque[k]).abs() > 1e-9 * (1.0 + torque[k].abs()) {
                return Verdict::Fail;
            }
        }
        Verdict::Optimal
    }

    /// Frees the fixed variable farthest from its bound in `x`: a bound one becomes free, a
    /// pinned one capped (it rises with t), a capped one (with t pinned) free. With `dof`
    /// (k, the torque the fixed variables leave at DOF k) only those about DOF k that can
    /// deliver that torque by leaving their bound. Fail when there is none.
    fn release(&self, p: &Quadratic, x: &[f64], dof: Option<(usize, f64)>) -> Verdict {
        let pinned = self.state.contains(&PINNED);
        let far = (0..x.len())
            .filter(|&i| {
                let fixed = match self.state[i] {
                    LOWER | UPPER | PINNED => true,
                    CAPPED => pinned,
                    _ => false,
                };
                // the direction of the variable's torque about the DOF as it leaves its bound
                let rise = match self.state[i] {
                    UPPER => -1.0,
                    CAPPED => 0.0,
                    _ => 1.0,
                };
                fixed
                    && p.arms.column(i).any(|(d, r)| match dof {
                        None => r != 0.0,
                        Some((k, left)) => d == k && r != 0.0 && (rise == 0.0 || rise * r * left > 0.0),
                    })
            })
            .max_by(|&a, &b| {
                let gap = |i: usize| (x[i] - p.lower[i]).min(p.upper[i] - x[i]);
                gap(a).total_cmp(&gap(b))
            });
        far.map_or(Verdict::Fail, |i| {
            Verdict::Change(i, if self.state[i] == PINNED { CAPPED } else { FREE })
        })
    }

    /// The piece of variable i at the candidate point.
    fn piece(&self, i: usize) -> f64 {
        self.offset[i] + self.slope[i] * self.candidate[i]
    }
}

/// How far past a bound (or its cap) variable i may be at value v (N): 1e-9 of its range, at
/// least 1e-9.
fn feasibility_tolerance(lower: f64, upper: f64, v: f64) -> f64 {
    let range = upper - lower;
    1e-9 * if range.is_finite() {
        range.max(1.0)
    } else {
        v.abs().max(1.0)
    }
}
