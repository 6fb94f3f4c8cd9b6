//! The end of a relaxation by quadrature: an autonomous scalar equation dy/dt = g(y) with a
//! stable equilibrium y* (g(y*) = 0, g'(y*) = -1/tau < 0), solved over a span T not by steps
//! in time but through the time it takes to get anywhere, t(y) = integral dy / g(y).
//!
//! Between y(0) and y* the solution is monotone, so with delta = y - y* and
//! q(delta) = -delta / g(y* + delta) (> 0, tending to tau at the equilibrium)
//!
//! T = tau ln(delta_0 / delta_T) + integral_{delta_T}^{delta_0} p(delta) d delta,
//! p(delta) = (q(delta) - tau) / delta,
//!
//! where the logarithm carries the whole singularity of 1/g at y* and p is as smooth as g
//! (analytic where g is). p is interpolated at Chebyshev points of [0, delta_0] (the only
//! evaluations of g), its Chebyshev series integrated exactly, and T = span solved for
//! delta_T = delta_0 e^{-w} by Newton's method in w, which costs no further evaluation of g.
//! A stiff relaxation (T / tau large) is no harder than a slow one: the stiffness is in the
//! logarithm, and the accuracy follows the smoothness of g alone (the last Chebyshev
//! coefficients estimate it).

use std::sync::OnceLock;

use crate::{Error, Result};

/// The Chebyshev point counts the caller may ask for (coarse to fine).
pub const NODE_COUNTS: [usize; 5] = [8, 12, 16, 24, 48];
const MOST_NODES: usize = 48;

/// Per point count: the points x_j in (0, 1) and the table cos(k theta_j) by j then k.
struct Table {
    points: Vec<f64>,
    cosines: Vec<f64>,
}

fn tables() -> &'static [Table; NODE_COUNTS.len()] {
    static TABLES: OnceLock<[Table; NODE_COUNTS.len()]> = OnceLock::new();
    TABLES.get_or_init(|| {
        NODE_COUNTS.map(|n| {
            let theta = |j: usize| std::f64::consts::PI * (j as f64 + 0.5) / n as f64;
            Table {
                points: (0..n).map(|j| 0.5 * (1.0 + theta(j).cos())).collect(),
                cosines: (0..n)
                    .flat_map(|j| (0..n).map(move |k| (k as f64 * theta(j)).cos()))
                    .collect(),
            }
        })
    })
}

/// The end of one relaxation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Relaxed {
    /// y(span), in the units of y.
    pub end: f64,
    /// Estimate of the error of `end` from the truncated Chebyshev series (units of y).
    pub error: f64,
    /// Evaluations of g.
    pub evaluations: usize,
}

/// y(span) of dy/dt = g(y) from y(0) = `start`, where g has the stable equilibrium
/// `equilibrium` with time constant `time_constant` (s; -1 / g'(equilibrium)), by the
/// quadrature above on `nodes` Chebyshev points (one of [`NODE_COUNTS`]). `rate(delta)` is
/// g(equilibrium + delta), best computed as a difference from g(equilibrium) = 0 without
/// cancellation (the quadrature divides it by delta twice, and the error estimate sees its
/// rounding near the equilibrium); g must be analytic between `start` and the equilibrium,
/// and of the sign of -delta there.
///
/// An offset |start - equilibrium| at most `linear_offset` is relaxed along the linearisation,
/// delta_T = delta_0 e^{-T/tau} (its error is of the order of the offset squared times the
/// curvature of g over its slope); 0 uses the quadrature for every nonzero offset.
/// Errors: no positive time constant, or `rate` not finite or of the wrong sign (not a
/// relaxation towards `equilibrium`).
pub fn relax<G>(
    mut rate: G,
    equilibrium: f64,
    time_constant: f64,
    start: f64,
    span: f64,
    nodes: usize,
    linear_offset: f64,
) -> Result<Relaxed>
where
    G: FnMut(f64) -> f64,
{
    relax_core(
        |deltas, rates, _| {
            for (g, &delta) in rates.iter_mut().zip(deltas) {
                *g = rate(delta);
            }
        },
        None,
        equilibrium,
        time_constant,
        start,
        span,
        nodes,
        linear_offset,
    )
    .map(|(relaxed, _)| relaxed)
}

/// A weighted time integral of a relaxation, from [`relax_weighted`]: what the sensitivity of
/// its end to a parameter of g needs (the CE/SE relaxation's dF/dA, in
/// [`crate::muscle::ContractionStep`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weighted {
    /// integral from y(span) to y(0) of w(y) / (-g(y)) dy (units of w times s).
    pub integral: f64,
    /// q at the start, -delta_0 / g(y(0)) (s); in the linear regime (and over a span of 0)
    /// both factors are the time constant.
    pub start_factor: f64,
    /// q at the end, -delta_T / g(y(span)) (s), to about 1e-8 relative (p from the last
    /// Newton iterate of the time equation).
    pub end_factor: f64,
    /// delta_T / delta_0 (-), in [0, 1].
    pub end_fraction: f64,
}

/// [`relax`], with the weighted integral of the time it takes,
/// integral from y(span) to y(0) of w(y) / (-g(y)) dy, on the same points at no further
/// evaluation of g: `rate_and_weight(delta)` gives g(equilibrium + delta) and
/// w(equilibrium + delta) - `weight_at_equilibrium` (w smooth; the difference is divided by
/// delta, so rounding in it is amplified where delta is small, which an integral needed to a
/// few digits can bear). The logarithm carries w(y*) / (-g)'s singularity as it carries 1/g's.
#[allow(clippy::too_many_arguments)]
pub fn relax_weighted<G>(
    mut rate_and_weight: G,
    weight_at_equilibrium: f64,
    equilibrium: f64,
    time_constant: f64,
    start: f64,
    span: f64,
    nodes: usize,
    linear_offset: f64,
) -> Result<(Relaxed, Weighted)>
where
    G: FnMut(f64) -> (f64, f64),
{
    relax_core(
        |deltas, rates, changes| {
            for ((g, change), &delta) in rates.iter_mut().zip(changes.iter_mut()).zip(deltas) {
                (*g, *change) = rate_and_weight(delta);
            }
        },
        Some(weight_at_equilibrium),
        equilibrium,
        time_constant,
        start,
        span,
        nodes,
        linear_offset,
    )
    .map(|(relaxed, weighted)| (relaxed, weighted.unwrap_or(NO_WEIGHT)))
}

const NO_WEIGHT: Weighted = Weighted {
    integral: 0.0,
    start_factor: 0.0,
    end_factor: 0.0,
    end_fraction: 0.0,
};

/// The Chebyshev coefficients a_0..a_{n-1} (a[..n]) of the values at the points of `table`.
fn transform(table: &Table, values: &[f64], a: &mut [f64]) {
    let n = values.len();
    // point by point into every coefficient: n independent sums, which the compiler
    // vectorises, where one sum per coefficient would wait on each addition
    for (row, &value) in table.cosines.chunks_exact(n).zip(values) {
        for (coefficient, &c) in a[..n].iter_mut().zip(row) {
            *coefficient += c * value;
        }
    }
    for coefficient in &mut a[..n] {
        *coefficient *= 2.0 / n as f64;
    }
    a[0] *= 0.5;
}

/// [`transform`] of `values` into `a` and of `weighted` into `c` in one pass over the table
/// (each coefficient summed in the same order: the same bits as two calls).
fn transform_pair(table: &Table, values: &[f64], weighted: &[f64], a: &mut [f64], c: &mut [f64]) {
    let n = values.len();
    for ((row, &value), &weight) in table.cosines.chunks_exact(n).zip(values).zip(weighted) {
        for ((ak, ck), &cosine) in a[..n].iter_mut().zip(&mut c[..n]).zip(row) {
            *ak += cosine * value;
            *ck += cosine * weight;
        }
    }
    for coefficient in a[..n].iter_mut().chain(&mut c[..n]) {
        *coefficient *= 2.0 / n as f64;
    }
    a[0] *= 0.5;
    c[0] *= 0.5;
}

/// The antiderivative's coefficients b_0..b_n (b[..=n]) of the series a (a[n], a[n + 1] zero).
fn antiderivative(a: &[f64], b: &mut [f64], n: usize) {
    // B = sum_k b_k T_k: b_k = (a_{k-1} - a_{k+1}) / (2k), with a_0 counted twice in b_1 (the
    // usual series halves it)
    b[1] = a[0] - 0.5 * a[2];
    for k in 2..=n {
        b[k] = (a[k - 1] - a[k + 1]) / (2.0 * k as f64);
    }
}

/// [`relax`] and [`relax_weighted`] with g evaluated at all the points in one call:
/// `rate(deltas, rates, weight_changes)` fills g(equilibrium + delta) and, where `weight` (w at
/// the equilibrium) is given, w(equilibrium + delta) - w(equilibrium), so that a curve can
/// evaluate its points together (vectorised, one dynamic call for all).
#[allow(clippy::too_many_arguments)]
pub(crate) fn relax_core<G>(
    rate: G,
    weight: Option<f64>,
    equilibrium: f64,
    time_constant: f64,
    start: f64,
    span: f64,
    nodes: usize,
    linear_offset: f64,
) -> Result<(Relaxed, Option<Weighted>)>
where
    G: FnMut(&[f64], &mut [f64], &mut [f64]),
{
    let tau = time_constant;
    if !(tau > 0.0 && tau.is_finite() && span >= 0.0 && equilibrium.is_finite() && start.is_finite()) {
        return Err(Error::invalid(format!(
            "relaxation with time constant {tau:e} s over {span:e} s from {start} to {equilibrium}"
        )));
    }
    let d0 = start - equilibrium;
    if d0.abs() <= linear_offset || span == 0.0 {
        // along the linearisation: q = tau, the integral w(y*) span
        let fraction = (-span / tau).exp();
        return Ok((
            Relaxed {
                end: equilibrium + d0 * fraction,
                error: 0.0,
                evaluations: 0,
            },
            weight.map(|w0| Weighted {
                integral: w0 * span,
                start_factor: tau,
                end_factor: tau,
                end_fraction: fraction,
            }),
        ));
    }
    let level = NODE_COUNTS
        .iter()
        .position(|&k| k == nodes)
        .ok_or_else(|| Error::invalid(format!("{nodes} Chebyshev points: not one of {NODE_COUNTS:?}")))?;
    let table = &tables()[level];
    // scratch sized for the count (zeroing 48-point arrays for 8 points was a tenth of the
    // quadrature's time)
    if nodes <= 16 {
        quadrature::<G, 16, 17, 18>(rate, weight, equilibrium, tau, start, span, nodes, table)
    } else {
        quadrature::<G, MOST_NODES, { MOST_NODES + 1 }, { MOST_NODES + 2 }>(
            rate,
            weight,
            equilibrium,
            tau,
            start,
            span,
            nodes,
            table,
        )
    }
}

/// [`relax_core`] on `nodes` <= M points of `table` (M1 = M + 1, M2 = M + 2).
#[allow(clippy::too_many_arguments)]
fn quadrature<G, const M: usize, const M1: usize, const M2: usize>(
    mut rate: G,
    weight: Option<f64>,
    equilibrium: f64,
    tau: f64,
    start: f64,
    span: f64,
    nodes: usize,
    table: &Table,
) -> Result<(Relaxed, Option<Weighted>)>
where
    G: FnMut(&[f64], &mut [f64], &mut [f64]),
{
    let d0 = start - equilibrium;
    let n = nodes;
    // p at the points, and the weighted integrand w p + tau (w - w*) / delta
    let mut deltas = [0.0; M];
    for (delta, &x) in deltas[..n].iter_mut().zip(&table.points) {
        *delta = d0 * x;
    }
    let (mut rates, mut changes) = ([0.0; M], [0.0; M]);
    rate(&deltas[..n], &mut rates[..n], &mut changes[..n]);
    let mut values = [0.0; M];
    let mut weighted = [0.0; M];
    let mut relaxes = true;
    for (((value, weighted), &delta), (&g, &w_change)) in values[..n]
        .iter_mut()
        .zip(&mut weighted[..n])
        .zip(&deltas[..n])
        .zip(rates[..n].iter().zip(&changes[..n]))
    {
        let q = -delta / g;
        relaxes &= q > 0.0 && q.is_finite();
        *value = (q - tau) / delta;
        if let Some(w0) = weight {
            *weighted = (w0 + w_change) * *value + tau * w_change / delta;
        }
    }
    if !relaxes {
        let (g, delta) = rates[..n]
            .iter()
            .zip(&deltas[..n])
            .find(|(&g, &delta)| !(-delta / g > 0.0 && (-delta / g).is_finite()))
            .map_or((f64::NAN, 0.0), |(&g, &delta)| (g, delta));
        return Err(Error::invalid(format!(
            "not a relaxation towards {equilibrium}: rate {g} at {}",
            equilibrium + delta
        )));
    }
    // Chebyshev coefficients on t = 2x - 1: p = sum_k a_k T_k(t), and the weighted
    // integrand's c (one pass over the table for both)
    let mut a = [0.0; M2];
    let mut c = [0.0; M2];
    if weight.is_some() {
        transform_pair(table, &values[..n], &weighted[..n], &mut a, &mut c);
    } else {
        transform(table, &values[..n], &mut a);
    }
    let mut b = [0.0; M1];
    antiderivative(&a, &mut b, n);
    let b_at_one: f64 = b[..=n].iter().sum();
    // integral over [x, 1] of p(d0 x') dx' = (B(1) - B(2x - 1)) / 2; solve
    // psi(w) = tau w + d0 (B(1) - B(2 e^{-w} - 1)) / 2 - span = 0, psi' = q(d0 e^{-w}) > 0
    // the first guess: psi's root as x -> 0, exact up to d0 times the integral of p over
    // [0, x] (a stiff relaxation's end); else the linear relaxation's
    let b_at_minus_one: f64 = b[..=n].iter().rev().fold(0.0, |sum, &bk| bk - sum);
    let asymptotic = (span - 0.5 * d0 * (b_at_one - b_at_minus_one)) / tau;
    let mut w = if asymptotic > 0.0 && asymptotic.is_finite() {
        asymptotic
    } else {
        span / tau
    };
    let (mut low, mut high) = (0.0_f64, f64::INFINITY);
    let (mut x, mut p_end) = (1.0, 0.0);
    let mut converged = false;
    for _ in 0..100 {
        x = (-w).exp();
        let t = 2.0 * x - 1.0;
        let (p, integral) = clenshaw_pair(&a[..=n], &b[..=n], t);
        let psi = tau * w + 0.5 * d0 * (b_at_one - integral) - span;
        let slope = tau + d0 * x * p;
        if psi < 0.0 {
            low = w;
        } else {
            high = w;
        }
        if !(slope > 0.0 && slope.is_finite()) || psi == 0.0 {
            converged = psi == 0.0;
            p_end = p;
            break;
        }
        let newton = w - psi / slope;
        if newton > low && newton < high {
            let step = newton - w;
            if step.abs() <= 1e-8 * (1.0 + w) {
                // Newton's error after a step s is near (psi'' / 2 psi') s^2, and
                // |psi'' / psi'| = |delta q' / q| is of order one: 1e-16 (1 + w)^2 here; x
                // follows the step by its series, p (for q at the end) needs no more digits
                w = newton;
                x *= 1.0 - step + 0.5 * step * step;
                p_end = p;
                converged = true;
                break;
            }
            w = newton;
        } else {
            w = if high.is_finite() {
                0.5 * (low + high)
            } else {
                2.0 * low.max(w) + 1.0
            };
        }
    }
    let end_offset = d0 * x;
    let q_end = tau + d0 * x * p_end;
    if !converged || !(q_end > 0.0) || !end_offset.is_finite() {
        return Err(Error::invalid(format!(
            "relaxation from {start} towards {equilibrium}: the time equation did not converge"
        )));
    }
    // an error e in the integral moves w by e / q(delta_T), and delta_T by delta_T times that
    let tail = a[n - 1].abs() + a[n - 2].abs() + 1e-16 * a[0].abs();
    let relaxed = Relaxed {
        end: equilibrium + end_offset,
        error: end_offset.abs() * d0.abs() * tail / q_end,
        evaluations: n,
    };
    let weighted = weight.map(|w0| {
        // w* tau ln(delta_0 / delta_T) + the integral of the smooth rest
        let mut e = [0.0; M1];
        antiderivative(&c, &mut e, n);
        let at_one: f64 = e[..=n].iter().sum();
        let p_at_one: f64 = a[..n].iter().sum();
        Weighted {
            integral: w0 * tau * w + 0.5 * d0 * (at_one - clenshaw(&e[..=n], 2.0 * x - 1.0)),
            start_factor: tau + d0 * p_at_one,
            end_factor: q_end,
            end_fraction: x,
        }
    });
    Ok((relaxed, weighted))
}

/// sum_k c_k T_k(t) and sum_k d_k T_k(t) (c and d of one length) by Clenshaw's recurrence,
/// the two interleaved.
fn clenshaw_pair(c: &[f64], d: &[f64], t: f64) -> (f64, f64) {
    let (mut c1, mut c2, mut d1, mut d2) = (0.0, 0.0, 0.0, 0.0);
    for (&ck, &dk) in c.iter().zip(d).skip(1).rev() {
        let c0 = ck + 2.0 * t * c1 - c2;
        let d0 = dk + 2.0 * t * d1 - d2;
        (c2, c1, d2, d1) = (c1, c0, d1, d0);
    }
    (c[0] + t * c1 - c2, d[0] + t * d1 - d2)
}

/// sum_k c_k T_k(t) by Clenshaw's recurrence.
fn clenshaw(c: &[f64], t: f64) -> f64 {
    let (mut b1, mut b2) = (0.0, 0.0);
    for &ck in c.iter().skip(1).rev() {
        let b0 = ck + 2.0 * t * b1 - b2;
        b2 = b1;
        b1 = b0;
    }
    c[0] + t * b1 - b2
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One pass for both series gives the bits of two transforms.
    #[test]
    fn the_paired_transform_is_two_transforms_bit_for_bit() {
        for (level, &n) in NODE_COUNTS.iter().enumerate() {
            let table = &tables()[level];
            let values: Vec<f64> = (0..n).map(|j| (0.37 * j as f64).sin() + 1e-3 * j as f64).collect();
            let weighted: Vec<f64> = (0..n).map(|j| 1.0 / (1.5 + j as f64)).collect();
            let (mut a, mut c, mut a2, mut c2) = ([0.0; 50], [0.0; 50], [0.0; 50], [0.0; 50]);
            transform_pair(table, &values, &weighted, &mut a, &mut c);
            transform(table, &values, &mut a2);
            transform(table, &weighted, &mut c2);
            assert_eq!(a.map(f64::to_bits), a2.map(f64::to_bits), "{n}");
            assert_eq!(c.map(f64::to_bits), c2.map(f64::to_bits), "{n}");
        }
    }

    /// dy/dt = -l y (1 - y / K): the logistic relaxation to 0, exact solution
    /// y = K y0 e^{-l t} / (K - y0 + y0 e^{-l t}); 1/g has its pole at y = K.
    fn logistic(l: f64, k: f64, y0: f64, t: f64) -> f64 {
        let e = (-l * t).exp();
        k * y0 * e / (k - y0 + y0 * e)
    }

    #[test]
    fn a_logistic_relaxation_is_exact_to_rounding_from_slow_to_stiff() {
        let k = 3.0;
        for &l in &[0.5, 10.0, 1e3] {
            for &y0 in &[-2.0, -0.4, 1e-7, 0.7, 1.8] {
                for &span in &[1e-4, 0.01, 0.3, 2.0] {
                    let exact = logistic(l, k, y0, span);
                    let r = relax(|d| -l * d * (1.0 - d / k), 0.0, 1.0 / l, y0, span, 24, 0.0).unwrap();
                    assert!(
                        (r.end - exact).abs() <= 1e-14 * y0.abs() + 1e-300,
                        "l {l} y0 {y0} T {span}: {} vs {exact} (estimate {:e})",
                        r.end,
                        r.error
                    );
                    assert!(r.error <= 1e-13 * y0.abs(), "{r:?}");
                }
            }
        }
    }

    #[test]
    fn the_error_estimate_falls_with_the_points_and_bounds_the_error() {
        // the pole of 1/g at y = K close to the start: slow convergence, honestly estimated
        let (l, k, y0, span) = (20.0, 1.0, 0.8, 0.05);
        let exact = logistic(l, k, y0, span);
        let mut last = f64::INFINITY;
        for n in NODE_COUNTS {
            let r = relax(|d| -l * d * (1.0 - d / k), 0.0, 1.0 / l, y0, span, n, 0.0).unwrap();
            let error = (r.end - exact).abs();
            assert!(
                error <= 10.0 * r.error + 1e-15,
                "{n}: error {error:e}, estimate {:e}",
                r.error
            );
            assert!(r.error < last, "{n}: {:e} after {last:e}", r.error);
            last = r.error;
        }
        assert!(last < 1e-9, "{last:e}");
    }

    /// The weighted integral against the time integral of w along the exact solution,
    /// integral_0^T w(y(t)) dt (it is the same integral, dy = g dt), by Simpson's rule on 20,000
    /// intervals; slow to stiff, both sides of the equilibrium, and the linear regime.
    #[test]
    fn the_weighted_integral_is_the_time_integral_of_the_weight() {
        let k = 3.0;
        let weight = |y: f64| 1.0 / (1.5 + y);
        for &l in &[0.5, 10.0, 1e3] {
            for &y0 in &[-0.4, 1e-13, 0.7, 1.8] {
                for &span in &[0.0, 1e-4, 0.01, 0.3] {
                    let (r, weighted) = relax_weighted(
                        |d| (-l * d * (1.0 - d / k), weight(d) - weight(0.0)),
                        weight(0.0),
                        0.0,
                        1.0 / l,
                        y0,
                        span,
                        24,
                        1e-12,
                    )
                    .unwrap();
                    let m = 20_000;
                    let h = span / m as f64;
                    let simpson: f64 = (0..=m)
                        .map(|i| {
                            let c = if i == 0 || i == m {
                                1.0
                            } else if i % 2 == 1 {
                                4.0
                            } else {
                                2.0
                            };
                            c * weight(logistic(l, k, y0, i as f64 * h))
                        })
                        .sum::<f64>()
                        * h
                        / 3.0;
                    assert!(
                        (weighted.integral - simpson).abs() <= 1e-10 * simpson.abs().max(1e-300) + 1e-18,
                        "l {l} y0 {y0} T {span}: {} vs {simpson}",
                        weighted.integral
                    );
                    let fraction = (r.end / y0).abs();
                    assert!(
                        (weighted.end_fraction - fraction).abs() <= 1e-12,
                        "{weighted:?} vs {fraction}"
                    );
                    if span == 0.0 || y0.abs() <= 1e-12 {
                        // the linear regime: both factors tau
                        assert_eq!(weighted.start_factor, weighted.end_factor);
                        continue;
                    }
                    // q = -delta / g at both ends
                    let q = |y: f64| 1.0 / (l * (1.0 - y / k));
                    assert!((weighted.start_factor - q(y0)).abs() <= 1e-10 * q(y0), "{weighted:?}");
                    assert!(
                        (weighted.end_factor - q(r.end)).abs() <= 1e-7 * q(r.end),
                        "{weighted:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn an_equation_that_does_not_relax_is_an_error() {
        assert!(relax(|d| d, 0.0, 1.0, 0.5, 1.0, 16, 0.0).is_err());
        assert!(relax(|d| -d, 0.0, -1.0, 0.5, 1.0, 16, 0.0).is_err());
        assert!(relax(|d| -d, 0.0, 1.0, 0.5, 1.0, 13, 0.0).is_err());
        let at_rest = relax(|d| -d, 0.25, 1.0, 0.25, 1.0, 16, 0.0).unwrap();
        assert_eq!(at_rest.end, 0.25);
    }
}
