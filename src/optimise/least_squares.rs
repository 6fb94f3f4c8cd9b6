//! A bounded nonlinear least-squares problem and its finite-difference Jacobians.
//!
//! The problem is a residual vector r(x) (dim m) of parameters x (dim n) within box bounds
//! `lower <= x <= upper`; its cost is the sum of squares `r . r`. The Jacobian J (m x n,
//! column-major: column j is dr/dx_j) is taken by finite differences, one residual evaluation
//! per column, the columns in parallel with rayon: for a whole-movement simulation this is the
//! (N NT + 1) simulations per iteration of the paper's eq. 6.

use rayon::prelude::*;

use crate::{Error, Result};

/// A nonlinear least-squares problem with box bounds (one job: residuals).
///
/// `Sync` because the Jacobian columns are evaluated on several threads at once; an
/// implementation keeps its per-evaluation work memory local to [`LeastSquares::residuals`].
pub trait LeastSquares: Sync {
    /// Number of parameters n.
    fn parameters(&self) -> usize;
    /// Number of residuals m.
    fn residuals(&self) -> usize;
    /// Lower bounds of the parameters (dim n; `f64::NEG_INFINITY` for none).
    fn lower(&self) -> &[f64];
    /// Upper bounds of the parameters (dim n; `f64::INFINITY` for none).
    fn upper(&self) -> &[f64];
    /// Writes r(x) (dim m) into `r`; `x` (dim n) lies within the bounds.
    fn evaluate(&self, x: &[f64], r: &mut [f64]) -> Result<()>;
}

/// The sum of squares r . r.
pub fn sum_of_squares(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Finite-difference step for parameter `x` within [`lower`, `upper`]: `step` (relative to
/// max(|x|, 1)), taken forwards unless that leaves the box, then backwards. Returns the signed
/// step, or an error when the box is narrower than the step on both sides.
fn signed_step(x: f64, lower: f64, upper: f64, step: f64, j: usize) -> Result<f64> {
    let h = step * x.abs().max(1.0);
    if x + h <= upper {
        Ok(h)
    } else if x - h >= lower {
        Ok(-h)
    } else {
        Err(Error::invalid(format!(
            "parameter {j}: its bounds [{lower}, {upper}] are narrower than the finite-difference step {h}"
        )))
    }
}

/// The forward-difference Jacobian at `x` (dim n) with residuals `r` = r(x) (dim m) into `jac`
/// (m x n, column-major). Each column costs one residual evaluation; a step that would leave
/// the bounds is taken backwards instead. `step` is relative to max(|x_j|, 1), e.g. 1e-5.
pub fn forward_difference_jacobian<P: LeastSquares + ?Sized>(
    problem: &P,
    x: &[f64],
    r: &[f64],
    step: f64,
    jac: &mut [f64],
) -> Result<()> {
    let (m, n) = (problem.residuals(), problem.parameters());
    check_sizes(m, n, x.len(), r.len(), jac.len())?;
    let (lower, upper) = (problem.lower(), problem.upper());
    jac.par_chunks_mut(m).enumerate().try_for_each(|(j, column)| {
        let h = signed_step(x[j], lower[j], upper[j], step, j)?;
        let mut xs = x.to_vec();
        xs[j] += h;
        let h = xs[j] - x[j]; // the step actually represented in floating point
        problem.evaluate(&xs, column)?;
        for (c, r0) in column.iter_mut().zip(r) {
            *c = (*c - r0) / h;
        }
        Ok(())
    })
}

/// The central-difference Jacobian at `x` into `jac` (m x n, column-major), two residual
/// evaluations per column: second-order accurate, for checking [`forward_difference_jacobian`].
/// Every x_j +- h must lie within the bounds.
pub fn central_difference_jacobian<P: LeastSquares + ?Sized>(
    problem: &P,
    x: &[f64],
    step: f64,
    jac: &mut [f64],
) -> Result<()> {
    let (m, n) = (problem.residuals(), problem.parameters());
    check_sizes(m, n, x.len(), m, jac.len())?;
    let (lower, upper) = (problem.lower(), problem.upper());
    jac.par_chunks_mut(m).enumerate().try_for_each(|(j, column)| {
        let h = step * x[j].abs().max(1.0);
        if x[j] - h < lower[j] || x[j] + h > upper[j] {
            return Err(Error::invalid(format!("parameter {j}: x +- {h} leaves its bounds")));
        }
        let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
        xp[j] += h;
        xm[j] -= h;
        let mut rm = vec![0.0; m];
        problem.evaluate(&xp, column)?;
        problem.evaluate(&xm, &mut rm)?;
        let width = xp[j] - xm[j];
        for (c, b) in column.iter_mut().zip(&rm) {
            *c = (*c - b) / width;
        }
        Ok(())
    })
}

fn check_sizes(m: usize, n: usize, x: usize, r: usize, jac: usize) -> Result<()> {
    if x != n || r != m || jac != m * n {
        return Err(Error::invalid(format!(
            "Jacobian of {m} residuals x {n} parameters: got x of {x}, r of {r} and a Jacobian buffer of {jac} values"
        )));
    }
    Ok(())
}
