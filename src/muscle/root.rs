//! One-dimensional root finding for the inverse muscle model: "iterative linear extrapolation"
//! (the paper), as a secant method kept inside a shrinking bracket.

use crate::{Error, Result};

/// Finds x in (x_lo, x_hi) with f(x) = target for an increasing f, given f at both ends
/// (`lower = (x_lo, f_lo)`, `upper = (x_hi, f_hi)`, f_lo < target < f_hi). `f` returns its value
/// and a by-product (the states it simulated), which is returned with the root.
///
/// Secant steps from the two latest points; a step that would leave the bracket is replaced by
/// false position with the Illinois halving. Stops when the secant correction is below `tol`:
/// the root is then known to `tol`. Returns (x, by-product, evaluations of f).
pub fn increasing_root<T, F>(
    mut f: F,
    target: f64,
    lower: (f64, f64),
    upper: (f64, f64),
    tol: f64,
    max_evaluations: usize,
) -> Result<(f64, T, usize)>
where
    F: FnMut(f64) -> Result<(f64, T)>,
{
    let (mut x_lo, mut f_lo) = lower;
    let (mut x_hi, mut f_hi) = upper;
    let mut x = x_lo + (target - f_lo) * (x_hi - x_lo) / (f_hi - f_lo);
    let (mut x_prev, mut r_prev) = if target - f_lo < f_hi - target {
        (x_lo, f_lo - target)
    } else {
        (x_hi, f_hi - target)
    };
    let mut side = 0i8;
    for evaluation in 1..=max_evaluations {
        let (value, by_product) = f(x)?;
        let r = value - target;
        let slope = (r - r_prev) / (x - x_prev);
        let step = if slope.is_finite() && slope > 0.0 {
            -r / slope
        } else {
            f64::INFINITY
        };
        if r == 0.0 || step.abs() < tol {
            return Ok((x, by_product, evaluation));
        }
        if r < 0.0 {
            x_lo = x;
            f_lo = value;
            if side == -1 {
                f_hi = target + (f_hi - target) / 2.0;
            }
            side = -1;
        } else {
            x_hi = x;
            f_hi = value;
            if side == 1 {
                f_lo = target + (f_lo - target) / 2.0;
            }
            side = 1;
        }
        let secant = x + step;
        x_prev = x;
        r_prev = r;
        x = if secant > x_lo && secant < x_hi {
            secant
        } else {
            x_lo + (target - f_lo) * (x_hi - x_lo) / (f_hi - f_lo)
        };
    }
    Err(Error::invalid(format!(
        "no root to {tol:.0e} in {max_evaluations} evaluations (target {target})"
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_root_of_a_curved_increasing_function_quickly() {
        let f = |x: f64| Ok::<_, crate::Error>((x.powi(3) + 0.1 * x, ()));
        let (x, _, evaluations) = increasing_root(f, 0.5, (0.0, 0.0), (1.0, 1.1), 1e-12, 50).unwrap();
        assert!((x.powi(3) + 0.1 * x - 0.5).abs() < 1e-11);
        assert!(evaluations <= 8, "{evaluations}");
    }
}
