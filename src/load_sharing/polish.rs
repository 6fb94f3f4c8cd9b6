//! Exact polishing of an interior-point solution: with the active bounds read off clarabel's
//! answer, the remaining equality-constrained quadratic programme has a closed-form solution.
//! It is used only when it satisfies every KKT condition, so it never changes the optimum,
//! only its last digits: forces on a bound are exactly that bound and the torque is met to
//! rounding error.

use super::MomentArms;
use crate::linalg::solve_dense_in_place;

/// `min sum 1/2 h F^2 + g F  s.t.  R F = T, lb <= F <= ub`: the separable quadratic programme the
/// polish and the fast path solve exactly.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Quadratic<'a> {
    /// R (DOFs x muscles).
    pub arms: &'a MomentArms,
    /// T (N m), dim DOFs.
    pub torque: &'a [f64],
    /// F_lb (N), dim muscles.
    pub lower: &'a [f64],
    /// F_ub (N), dim muscles.
    pub upper: &'a [f64],
    /// h (1/N^2), all > 0.
    pub hessian: &'a [f64],
    /// g (1/N).
    pub gradient: &'a [f64],
}

/// Work memory for the polish (sized for one problem).
#[derive(Debug, Clone)]
pub(crate) struct Polish {
    active: Vec<i8>,
    reduced: Vec<f64>,
    rhs: Vec<f64>,
    multipliers: Vec<f64>,
    lifted: Vec<f64>,
    candidate: Vec<f64>,
    /// True when `active` holds the optimal active set of the last problem solved.
    warm: bool,
}

impl Polish {
    pub(crate) fn new(muscles: usize, dofs: usize) -> Self {
        Self {
            active: vec![0; muscles],
            reduced: vec![0.0; dofs * dofs],
            rhs: vec![0.0; dofs],
            multipliers: vec![0.0; dofs],
            lifted: vec![0.0; muscles],
            candidate: vec![0.0; muscles],
            warm: false,
        }
    }

    /// Polishes `forces` in place for `min sum 1/2 h F^2 + g F, R F = T, lb <= F <= ub`.
    /// Returns false (and leaves `forces` alone) when the polished point fails a KKT check.
    pub(crate) fn run(&mut self, p: &Quadratic, forces: &mut [f64]) -> bool {
        let (lower, upper) = (p.lower, p.upper);
        let n = forces.len();
        self.warm = false;
        for i in 0..n {
            // an unbounded side (an element's unknown) has no range: scale by the value
            let range = upper[i] - lower[i];
            let tol = 1e-9
                * if range.is_finite() {
                    range.max(1.0)
                } else {
                    forces[i].abs().max(1.0)
                };
            self.active[i] = if forces[i] - lower[i] <= tol {
                -1
            } else if upper[i] - forces[i] <= tol {
                1
            } else {
                0
            };
        }
        // from an interior point's answer the active set may be far from the optimum's (a
        // muscle within clarabel's tolerance of a bound it should leave, one near a bound it
        // should take); with one change per solve the refinement then needs more than the warm
        // start's allowance: measured 300-odd changes on one sample of the shoulder's abduction
        // (138 elements), where 2 n + 4 left clarabel's answer unpolished, 1e-4 off the optimum
        self.refine(p, forces, 20 * n + 4)
    }

    /// The fast path: solves the problem from the active set of the last problem solved, without
    /// an interior-point answer. Consecutive samples mostly share their active set, so this
    /// usually takes one reduced solve. Returns false when there is no such set or the
    /// refinement does not reach a point that passes every KKT check; then nothing is written.
    /// When it returns true the result is the optimum: the programme is strictly convex, and
    /// the KKT conditions are sufficient for it.
    pub(crate) fn run_warm(&mut self, p: &Quadratic, forces: &mut [f64]) -> bool {
        self.warm && self.refine(p, forces, 2 * forces.len() + 4)
    }

    /// R' lambda of the last optimum found (dim variables): with it the multiplier of a bound
    /// of variable i is h_i F_i + g_i - (R' lambda)_i.
    pub(crate) fn lifted(&self) -> &[f64] {
        &self.lifted
    }

    /// The active set of the last optimum found: -1 on the lower bound, 1 on the upper, 0 free.
    pub(crate) fn active(&self) -> &[i8] {
        &self.active
    }

    /// Active-set refinement from `self.active`: fix a free force that leaves its bounds, free a
    /// bound force whose multiplier has the wrong sign, until every KKT condition holds, in at
    /// most `changes` changes.
    fn refine(&mut self, p: &Quadratic, forces: &mut [f64], changes: usize) -> bool {
        self.warm = false;
        // a fixed variable (its bounds coinciding: a slack tendon's 0 N at u = 0 and 1) sits on
        // its bound for good: freeing it cannot move it, and let the active set cycle through
        // it; no change below frees it
        for (i, side) in self.active.iter_mut().enumerate() {
            if fixed(p.lower[i], p.upper[i]) {
                *side = -1;
            }
        }
        for _ in 0..changes {
            match self.try_active_set(p, forces) {
                Verdict::Optimal => {
                    forces.copy_from_slice(&self.candidate);
                    self.warm = true;
                    return true;
                }
                Verdict::Change(i, side) => self.active[i] = side,
                Verdict::Fail => return false,
            }
        }
        false
    }

    /// Solves the equality-constrained problem of the current active set and checks it.
    fn try_active_set(&mut self, p: &Quadratic, forces: &[f64]) -> Verdict {
        let Quadratic {
            arms,
            torque,
            lower,
            upper,
            hessian,
            gradient,
        } = *p;
        let n = forces.len();
        let m = arms.dofs();
        // reduced system M lambda = T - R_A F_A + R_S H^-1 g_S, with M = R_S H^-1 R_S^T
        self.reduced.iter_mut().for_each(|v| *v = 0.0);
        self.rhs.copy_from_slice(torque);
        for i in 0..n {
            match self.active[i] {
                0 => {
                    for (k, rk) in arms.column(i) {
                        self.rhs[k] += rk * gradient[i] / hessian[i];
                        for (l, rl) in arms.column(i) {
                            self.reduced[k * m + l] += rk * rl / hessian[i];
                        }
                    }
                }
                side => {
                    let f = if side < 0 { lower[i] } else { upper[i] };
                    for (k, r) in arms.column(i) {
                        self.rhs[k] -= r * f;
                    }
                }
            }
        }
        // DOFs without a free muscle: their torque must already be met by the bounds
        for k in 0..m {
            if self.reduced[k * m + k] == 0.0 {
                if self.rhs[k].abs() > 1e-12 * (1.0 + torque[k].abs()) {
                    // free the bound muscle about this DOF that clarabel put farthest from its bound
                    let far = (0..n)
                        .filter(|&i| {
                            self.active[i] != 0
                                && !fixed(lower[i], upper[i])
                                && arms.column(i).any(|(d, r)| d == k && r != 0.0)
                        })
                        .max_by(|&a, &b| {
                            let gap = |i: usize| (forces[i] - lower[i]).min(upper[i] - forces[i]);
                            gap(a).total_cmp(&gap(b))
                        });
                    return far.map_or(Verdict::Fail, |i| Verdict::Change(i, 0));
                }
                self.reduced[k * m + k] = 1.0;
                self.rhs[k] = 0.0;
            }
        }
        self.multipliers.copy_from_slice(&self.rhs);
        if solve_dense_in_place(&mut self.reduced, &mut self.multipliers, m).is_err() {
            return Verdict::Fail;
        }
        arms.transpose_times(&self.multipliers, &mut self.lifted);
        let mut scale = 0.0f64;
        for i in 0..n {
            scale = scale.max((hessian[i] * forces[i] + gradient[i]).abs());
        }
        let dual_tol = 1e-7 * scale.max(1e-12);
        let free_value = |i: usize| (self.lifted[i] - gradient[i]) / hessian[i];
        for i in 0..n {
            let value = match self.active[i] {
                0 => (self.lifted[i] - gradient[i]) / hessian[i],
                s if s < 0 => lower[i],
                _ => upper[i],
            };
            let slope = hessian[i] * value + gradient[i] - self.lifted[i];
            if !value.is_finite() {
                return Verdict::Fail;
            }
            match self.active[i] {
                _ if fixed(lower[i], upper[i]) => {}
                0 if value < lower[i] - 1e-9 => return Verdict::Change(i, -1),
                0 if value > upper[i] + 1e-9 => return Verdict::Change(i, 1),
                // a bound force stays on its bound while its free value would not leave it by
                // more than a free force may cross one (1e-9 N), whatever the dual tolerance
                // allows: otherwise a weak muscle's tiny slope let two exact answers differ by
                // 3e-5 N (DAS3's abduction, pronator teres 1)
                s if s < 0 && (slope < -dual_tol || free_value(i) > lower[i] + 1e-9) => return Verdict::Change(i, 0),
                s if s > 0 && (slope > dual_tol || free_value(i) < upper[i] - 1e-9) => return Verdict::Change(i, 0),
                _ => {}
            }
            self.candidate[i] = value.clamp(lower[i], upper[i]);
        }
        Verdict::Optimal
    }
}

/// True when the bounds `lower` and `upper` coincide to 1e-12 of their size: the variable is
/// fixed.
pub(crate) fn fixed(lower: f64, upper: f64) -> bool {
    lower.is_finite() && upper.is_finite() && upper - lower <= 1e-12 * lower.abs().max(upper.abs()).max(1.0)
}

enum Verdict {
    Optimal,
    Change(usize, i8),
    Fail,
}

#[cfg(test)]
mod tests {
    use super::fixed;

    /// Fixed means both bounds finite and equal to 1e-12 of their size: a contact force's
    /// [0, inf) and an unbounded unknown are not fixed (taking them so once sent every shoulder
    /// sample to clarabel).
    #[test]
    fn a_variable_is_fixed_only_between_finite_coinciding_bounds() {
        assert!(fixed(0.0, 0.0) && fixed(250.0, 250.0 + 1e-11) && fixed(-3.0, -3.0));
        assert!(!fixed(0.0, f64::INFINITY) && !fixed(f64::NEG_INFINITY, f64::INFINITY));
        assert!(!fixed(0.0, f64::NAN) && !fixed(250.0, 250.0 + 1e-9) && !fixed(0.0, 1e-11));
    }
}
