//! Gauss-Newton with a Levenberg-Marquardt term, for box-bounded least squares (projected
//! active-set LM).
//!
//! Each iteration takes the forward-difference Jacobian J at x, the gradient g = J' r and the
//! Gauss-Newton matrix A = J' J (dense, faer). The step d minimises the damped Gauss-Newton
//! model `1/2 d' (A + lambda D) d + g' d` within the box `lower - x <= d <= upper - x`
//! exactly (a primal active-set method, [`super::box_qp`]), D the largest diag(A) seen so far
//! (Marquardt's scaling, kept monotone as in Moré 1978). So the bounds shape the step instead of
//! cutting it afterwards. The trial point x + d is accepted when the cost falls, and lambda
//! follows the gain ratio
//! rho = actual / predicted reduction (Nielsen 1999): on success lambda *= max(1/3, 1 -
//! (2 rho - 1)^3), on failure lambda *= nu, nu *= 2.

use faer::{Mat, MatRef};

use super::box_qp::solve_box_qp;
use super::least_squares::{forward_difference_jacobian, sum_of_squares, LeastSquares};
use crate::{Error, Result};

/// Settings of the Levenberg-Marquardt solver, with defaults for a whole-movement simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevenbergMarquardt {
    /// Most iterations (Jacobians).
    pub max_iterations: usize,
    /// Most residual evaluations (Jacobian columns + trial points).
    pub max_evaluations: usize,
    /// Stop when an accepted step lowers the cost by less than this fraction of it.
    pub cost_tolerance: f64,
    /// Stop when the step is shorter than this (parameter units, Euclidean norm).
    pub step_tolerance: f64,
    /// Stop when the projected gradient's largest entry |J' r| is below this (cost units per
    /// parameter unit).
    pub gradient_tolerance: f64,
    /// Initial lambda (dimensionless: relative to the Marquardt scaling diag(J' J)).
    pub initial_damping: f64,
    /// Finite-difference step, relative to max(|x|, 1).
    pub difference_step: f64,
}

impl Default for LevenbergMarquardt {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            max_evaluations: 10_000,
            cost_tolerance: 1e-9,
            step_tolerance: 1e-9,
            gradient_tolerance: 1e-9,
            initial_damping: 1e-3,
            difference_step: 1e-5,
        }
    }
}

/// Why the solver stopped (argmin's termination-with-reasons).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// An accepted step lowered the cost by less than `cost_tolerance` of it.
    CostConverged,
    /// The step fell below `step_tolerance`.
    StepConverged,
    /// The projected gradient fell below `gradient_tolerance` (a first-order point of the box).
    GradientConverged,
    /// `max_iterations` reached.
    MaxIterations,
    /// `max_evaluations` reached.
    MaxEvaluations,
    /// lambda grew past 1e16 without a step that lowers the cost: no further progress is
    /// possible at this finite-difference accuracy.
    NoProgress,
    /// The observer asked to stop.
    Stopped,
}

impl Termination {
    /// True for the reasons that mean a (local) optimum was reached.
    pub fn converged(self) -> bool {
        matches!(
            self,
            Self::CostConverged | Self::StepConverged | Self::GradientConverged
        )
    }
}

impl std::fmt::Display for Termination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::CostConverged => "converged (relative cost reduction below tolerance)",
            Self::StepConverged => "converged (step below tolerance)",
            Self::GradientConverged => "converged (projected gradient below tolerance)",
            Self::MaxIterations => "stopped at the iteration limit",
            Self::MaxEvaluations => "stopped at the evaluation limit",
            Self::NoProgress => "no further progress (damping overflow)",
            Self::Stopped => "stopped by the observer",
        })
    }
}

/// The state after one iteration, for an observer.
#[derive(Debug, Clone, Copy)]
pub struct Iteration<'a> {
    /// Iteration number (1-based; 0 is the starting point).
    pub iteration: usize,
    /// Cost r . r at `x`.
    pub cost: f64,
    /// Euclidean norm of the accepted step (parameter units; 0 at the start).
    pub step: f64,
    /// lambda after the iteration.
    pub damping: f64,
    /// Parameters held on a bound in this iteration.
    pub active: usize,
    /// Residual evaluations so far.
    pub evaluations: usize,
    /// The parameters.
    pub x: &'a [f64],
    /// The residuals at `x`.
    pub residuals: &'a [f64],
}

/// The outcome of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The parameters found (within the bounds).
    pub x: Vec<f64>,
    /// Residuals at `x`.
    pub residuals: Vec<f64>,
    /// Cost r . r at `x`.
    pub cost: f64,
    /// Cost at the start and after every accepted iteration (non-increasing).
    pub cost_history: Vec<f64>,
    /// Iterations (Jacobians taken).
    pub iterations: usize,
    /// Residual evaluations.
    pub evaluations: usize,
    /// Trial points whose evaluation failed (counted as worse points; the first message is in
    /// `first_failure`).
    pub failed_evaluations: usize,
    /// The first failed evaluation's error message.
    pub first_failure: Option<String>,
    /// Why it stopped.
    pub termination: Termination,
}

/// Runs the solver from `x0` (projected onto the bounds first). `observe` sees the start and
/// every iteration; it returns `false` to stop.
pub fn minimise<P, O>(problem: &P, x0: &[f64], settings: &LevenbergMarquardt, mut observe: O) -> Result<Report>
where
    P: LeastSquares + ?Sized,
    O: FnMut(&Iteration) -> bool,
{
    let (m, n) = (problem.residuals(), problem.parameters());
    let (lower, upper) = (problem.lower(), problem.upper());
    if x0.len() != n || lower.len() != n || upper.len() != n {
        return Err(Error::invalid(format!(
            "{n} parameters, but x0 has {} and the bounds {}/{}",
            x0.len(),
            lower.len(),
            upper.len()
        )));
    }
    if let Some(j) = (0..n).find(|&j| !(lower[j] <= upper[j])) {
        return Err(Error::invalid(format!(
            "parameter {j}: lower bound {} above upper bound {}",
            lower[j], upper[j]
        )));
    }
    let project = |j: usize, v: f64| v.clamp(lower[j], upper[j]);
    let mut x: Vec<f64> = x0.iter().enumerate().map(|(j, &v)| project(j, v)).collect();
    let mut r = vec![0.0; m];
    problem.evaluate(&x, &mut r)?;
    let mut cost = sum_of_squares(&r);
    if !cost.is_finite() {
        return Err(Error::invalid("the cost at the starting point is not finite"));
    }
    let mut report = Report {
        x: Vec::new(),
        residuals: Vec::new(),
        cost,
        cost_history: vec![cost],
        iterations: 0,
        evaluations: 1,
        failed_evaluations: 0,
        first_failure: None,
        termination: Termination::MaxIterations,
    };
    let mut lambda = settings.initial_damping;
    let mut nu = 2.0;
    let mut scaling = vec![0.0f64; n];
    let mut jac = vec![0.0; m * n];
    let (mut trial, mut r_trial, mut predicted_r) = (vec![0.0; n], vec![0.0; m], vec![0.0; m]);
    let (mut gradient, mut d, mut step_lo, mut step_hi) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let start = Iteration {
        iteration: 0,
        cost,
        step: 0.0,
        damping: lambda,
        active: 0,
        evaluations: 1,
        x: &x,
        residuals: &r,
    };
    if !observe(&start) {
        report.termination = Termination::Stopped;
    }
    while report.termination != Termination::Stopped {
        if report.iterations >= settings.max_iterations {
            report.termination = Termination::MaxIterations;
            break;
        }
        if report.evaluations + n + 1 > settings.max_evaluations {
            report.termination = Termination::MaxEvaluations;
            break;
        }
        forward_difference_jacobian(problem, &x, &r, settings.difference_step, &mut jac)?;
        report.evaluations += n;
        report.iterations += 1;
        let j_mat = MatRef::from_column_major_slice(&jac, m, n);
        let r_col = MatRef::from_column_major_slice(&r, m, 1);
        let a: Mat<f64> = j_mat.transpose() * j_mat;
        let g: Mat<f64> = j_mat.transpose() * r_col;
        // first-order test on the box: the gradient's entries that do not push out of it
        let mut projected_gradient = 0.0f64;
        for j in 0..n {
            gradient[j] = g[(j, 0)];
            let held = (x[j] <= lower[j] && gradient[j] > 0.0) || (x[j] >= upper[j] && gradient[j] < 0.0);
            if !held {
                projected_gradient = projected_gradient.max(gradient[j].abs());
            }
            scaling[j] = scaling[j].max(a[(j, j)]);
        }
        let floor = 1e-12 * scaling.iter().fold(0.0f64, |s, &v| s.max(v)).max(1e-300);
        let mut active = 0;
        if projected_gradient <= settings.gradient_tolerance {
            report.termination = Termination::GradientConverged;
            break;
        }
        // inner loop: raise lambda until a step lowers the cost
        let accepted = loop {
            if lambda > 1e16 {
                break None;
            }
            if report.evaluations + 1 > settings.max_evaluations {
                break None;
            }
            let h = Mat::from_fn(n, n, |i, j| {
                a[(i, j)] + if i == j { lambda * scaling[i].max(floor) } else { 0.0 }
            });
            for j in 0..n {
                step_lo[j] = lower[j] - x[j];
                step_hi[j] = upper[j] - x[j];
            }
            let Ok((_, held)) = solve_box_qp(h.as_ref(), &gradient, &step_lo, &step_hi, &mut d) else {
                lambda *= nu;
                nu *= 2.0;
                continue;
            };
            active = held;
            for j in 0..n {
                trial[j] = project(j, x[j] + d[j]);
            }
            let step = trial.iter().zip(&x).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
            if step <= settings.step_tolerance {
                break Some((step, None));
            }
            // predicted residuals r + J s with the projected step s
            predicted_r.copy_from_slice(&r);
            for j in 0..n {
                let s = trial[j] - x[j];
                if s != 0.0 {
                    for (p, c) in predicted_r.iter_mut().zip(&jac[j * m..(j + 1) * m]) {
                        *p += c * s;
                    }
                }
            }
            let predicted = cost - sum_of_squares(&predicted_r);
            report.evaluations += 1;
            let new_cost = match problem.evaluate(&trial, &mut r_trial) {
                Ok(()) => sum_of_squares(&r_trial),
                Err(e) => {
                    // e.g. a simulation that fails: a worse point, reported
                    report.failed_evaluations += 1;
                    report.first_failure.get_or_insert_with(|| e.to_string());
                    f64::INFINITY
                }
            };
            let rho = if predicted > 0.0 {
                (cost - new_cost) / predicted
            } else {
                -1.0
            };
            if new_cost < cost && rho > 0.0 {
                lambda *= (1.0f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3));
                nu = 2.0;
                break Some((step, Some(new_cost)));
            }
            lambda *= nu;
            nu *= 2.0;
        };
        match accepted {
            None if report.evaluations + 1 > settings.max_evaluations => {
                report.termination = Termination::MaxEvaluations;
                break;
            }
            None => {
                report.termination = Termination::NoProgress;
                break;
            }
            Some((_, None)) => {
                report.termination = Termination::StepConverged;
                break;
            }
            Some((step, Some(new_cost))) => {
                let reduction = cost - new_cost;
                std::mem::swap(&mut x, &mut trial);
                std::mem::swap(&mut r, &mut r_trial);
                cost = new_cost;
                report.cost_history.push(cost);
                let it = Iteration {
                    iteration: report.iterations,
                    cost,
                    step,
                    damping: lambda,
                    active,
                    evaluations: report.evaluations,
                    x: &x,
                    residuals: &r,
                };
                if !observe(&it) {
                    report.termination = Termination::Stopped;
                } else if reduction <= settings.cost_tolerance * cost {
                    report.termination = Termination::CostConverged;
                    break;
                } else if step <= settings.step_tolerance * (1.0 + norm(&x)) {
                    report.termination = Termination::StepConverged;
                    break;
                }
            }
        }
    }
    report.x = x;
    report.residuals = r;
    report.cost = cost;
    Ok(report)
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}
