//! The bounded Levenberg-Marquardt step: a strictly convex quadratic programme in a box,
//! solved exactly by a primal active-set method.
//!
//! `min 1/2 s' H s + g' s` subject to `lo <= s <= hi`, with H symmetric positive definite and
//! `lo <= 0 <= hi` (s = 0, the current point, is feasible). Each iteration solves the
//! equality-constrained problem on the free variables (Cholesky with faer); a step that leaves
//! the box is cut at the first bound it meets, which joins the working set; at a minimiser of
//! the free problem, the bound with the most wrong-signed multiplier leaves it. For a strictly
//! convex programme this ends in finitely many iterations at the KKT point.

use faer::prelude::*;
use faer::{Mat, MatRef, Side};

use crate::{Error, Result};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Bound {
    Free,
    Lower,
    Upper,
}

/// Solves the box QP into `s` (dim n); returns the number of active-set iterations and the
/// number of variables on a bound at the solution. `h` is n x n, `g`, `lo`, `hi` dim n.
pub fn solve_box_qp(h: MatRef<'_, f64>, g: &[f64], lo: &[f64], hi: &[f64], s: &mut [f64]) -> Result<(usize, usize)> {
    let n = g.len();
    if h.nrows() != n || h.ncols() != n || lo.len() != n || hi.len() != n || s.len() != n {
        return Err(Error::invalid("box QP: the sizes of H, g, the bounds and s differ"));
    }
    if let Some(i) = (0..n).find(|&i| !(lo[i] <= 0.0 && 0.0 <= hi[i])) {
        return Err(Error::invalid(format!(
            "box QP: variable {i}: s = 0 is not within [{}, {}]",
            lo[i], hi[i]
        )));
    }
    s.iter_mut().for_each(|v| *v = 0.0);
    // start: hold the variables on a bound that the gradient pushes outwards
    let mut state: Vec<Bound> = (0..n)
        .map(|i| {
            if lo[i] == 0.0 && g[i] > 0.0 {
                Bound::Lower
            } else if hi[i] == 0.0 && g[i] < 0.0 {
                Bound::Upper
            } else {
                Bound::Free
            }
        })
        .collect();
    let max_iterations = 10 * n + 10;
    let mut free = Vec::with_capacity(n);
    for iteration in 1..=max_iterations {
        free.clear();
        free.extend((0..n).filter(|&i| state[i] == Bound::Free));
        let k = free.len();
        let mut converged_free = true;
        if k > 0 {
            // H_FF s_F = -(g_F + H_FW s_W)
            let mut rhs = Mat::from_fn(k, 1, |p, _| {
                let i = free[p];
                -g[i]
                    - (0..n)
                        .filter(|&j| state[j] != Bound::Free)
                        .map(|j| h[(i, j)] * s[j])
                        .sum::<f64>()
            });
            let hff = Mat::from_fn(k, k, |p, q| h[(free[p], free[q])]);
            let llt = hff.llt(Side::Lower).map_err(|e| {
                Error::invalid(format!(
                    "box QP: the damped Gauss-Newton matrix is not positive definite ({e:?})"
                ))
            })?;
            llt.solve_in_place(&mut rhs);
            // the largest step towards the free minimiser that stays in the box
            let mut alpha = 1.0f64;
            let mut blocking = None;
            for (p, &i) in free.iter().enumerate() {
                let d = rhs[(p, 0)] - s[i];
                let limit = if d < 0.0 {
                    (lo[i] - s[i]) / d
                } else if d > 0.0 {
                    (hi[i] - s[i]) / d
                } else {
                    f64::INFINITY
                };
                if limit < alpha {
                    alpha = limit.max(0.0);
                    blocking = Some((i, if d < 0.0 { Bound::Lower } else { Bound::Upper }));
                }
            }
            for (p, &i) in free.iter().enumerate() {
                s[i] += alpha * (rhs[(p, 0)] - s[i]);
            }
            if let Some((i, side)) = blocking {
                s[i] = if side == Bound::Lower { lo[i] } else { hi[i] };
                state[i] = side;
                converged_free = false;
            }
        }
        if converged_free {
            // multipliers of the held bounds: w = H s + g must point outwards
            let mut worst: Option<(usize, f64)> = None;
            for i in 0..n {
                if state[i] == Bound::Free {
                    continue;
                }
                let w: f64 = (0..n).map(|j| h[(i, j)] * s[j]).sum::<f64>() + g[i];
                let wrong = match state[i] {
                    Bound::Lower => -w,
                    _ => w,
                };
                if wrong > 0.0 && worst.is_none_or(|(_, v)| wrong > v) {
                    worst = Some((i, wrong));
                }
            }
            match worst {
                Some((i, _)) => state[i] = Bound::Free,
                None => {
                    let held = state.iter().filter(|b| **b != Bound::Free).count();
                    return Ok((iteration, held));
                }
            }
        }
    }
    Err(Error::invalid(format!(
        "box QP: no solution after {max_iterations} active-set iterations"
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bound_that_the_unconstrained_step_crosses_is_met_exactly() {
        // min 1/2 (s0^2 + s1^2) - 2 s0 + s1 with s0 <= 1, s1 >= -0.5: unconstrained (2, -1)
        let h = Mat::from_fn(2, 2, |i, j| if i == j { 1.0 } else { 0.0 });
        let mut s = [0.0; 2];
        let (_, held) = solve_box_qp(h.as_ref(), &[-2.0, 1.0], &[-10.0, -0.5], &[1.0, 10.0], &mut s).unwrap();
        assert_eq!(s, [1.0, -0.5]);
        assert_eq!(held, 2);
    }

    #[test]
    fn a_coupled_problem_releases_a_bound_with_a_wrong_multiplier() {
        // H = [[2, 1], [1, 2]], g = [1, -3]; s0 >= 0 held at first (g0 > 0), but the optimum of
        // the coupled problem still has s0 = 0 with multiplier 2*0 + 1*1.5 + 1 > 0
        let h = Mat::from_fn(2, 2, |i, j| if i == j { 2.0 } else { 1.0 });
        let mut s = [0.0; 2];
        solve_box_qp(h.as_ref(), &[1.0, -3.0], &[0.0, -10.0], &[10.0, 10.0], &mut s).unwrap();
        assert!((s[0] - 0.0).abs() < 1e-14 && (s[1] - 1.5).abs() < 1e-14, "{s:?}");
        // g0 < 0, so s0 starts free, but the unconstrained optimum H^-1 (0.5, 6) = (-5/3, 11.5/3)
        // has s0 < 0: the optimum in the box is s0 = 0, s1 = 3
        let mut s = [0.0; 2];
        solve_box_qp(h.as_ref(), &[-0.5, -6.0], &[0.0, -10.0], &[10.0, 10.0], &mut s).unwrap();
        assert!(s[0].abs() < 1e-14 && (s[1] - 3.0).abs() < 1e-14, "{s:?}");
    }
}
