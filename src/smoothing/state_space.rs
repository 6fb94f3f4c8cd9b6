//! The quintic smoothing spline in O(n): a Kalman filter and Rauch-Tung-Striebel smoother on
//! the state x = [f, f', f''] of a twice-integrated Wiener process.
//!
//! The natural smoothing spline of order 2m = 6 (degree 5) minimises
//! sum_i (y_i - f(t_i))^2 + lambda * integral f'''(t)^2 dt. It equals the posterior mean of f
//! when f''' is white noise of intensity q = sigma^2 / lambda with a diffuse prior on the
//! initial state and the data carry white noise of variance sigma^2 (Wahba 1978; Wecker and
//! Ansley 1983). The posterior covariance of f at the samples is sigma^2 A, with A the hat
//! (influence) matrix, so trace(A) (the effective degrees of freedom) comes from the
//! smoother's variances. Every step is 3 x 3, so one fit costs O(n).
//!
//! Here time is in units of the mean sample interval and the data are normalised (mean 0,
//! unit scale, sigma = 1), so that the diffuse prior and the penalty are well scaled.

/// Spline values and derivatives (in the pass's scaled units) and the fit's statistics.
pub(crate) struct Pass {
    /// [f, f', f''] per sample (scaled units: time in mean intervals, data normalised).
    pub states: Vec<[f64; 3]>,
    /// Residual sum of squares (normalised units).
    pub rss: f64,
    /// trace of the hat matrix: the effective degrees of freedom.
    pub trace: f64,
}

type M3 = [[f64; 3]; 3];

const DIFFUSE: f64 = 1e6;

/// One fit with penalty `lambda` (scaled units) to `y` at scaled times `tau`.
/// `with_trace` also runs the covariance recursion of the smoother for trace(A).
pub(crate) fn fit(tau: &[f64], y: &[f64], lambda: f64, with_trace: bool) -> Pass {
    let n = y.len();
    let q = 1.0 / lambda;
    let mut xp = vec![[0.0; 3]; n];
    let mut pp = vec![[[0.0; 3]; 3]; n];
    let mut xf = vec![[0.0; 3]; n];
    let mut pf = vec![[[0.0; 3]; 3]; n];
    pp[0] = [[DIFFUSE, 0.0, 0.0], [0.0, DIFFUSE, 0.0], [0.0, 0.0, DIFFUSE]];
    for i in 0..n {
        if i > 0 {
            let h = tau[i] - tau[i - 1];
            let phi = transition(h);
            xp[i] = mul_v(&phi, &xf[i - 1]);
            let mut p = mul(&mul(&phi, &pf[i - 1]), &transpose(&phi));
            let qm = noise(h, q);
            for r in 0..3 {
                for c in 0..3 {
                    p[r][c] += qm[r][c];
                }
            }
            pp[i] = symmetric(p);
        }
        // measurement of f with unit variance
        let p = &pp[i];
        let s = p[0][0] + 1.0;
        let k = [p[0][0] / s, p[1][0] / s, p[2][0] / s];
        let innovation = y[i] - xp[i][0];
        let mut pn = *p;
        for r in 0..3 {
            xf[i][r] = xp[i][r] + k[r] * innovation;
            for c in 0..3 {
                pn[r][c] -= k[r] * p[0][c];
            }
        }
        pf[i] = symmetric(pn);
    }
    // smoother
    let mut xs = xf.clone();
    let mut ps_next = pf[n - 1];
    let mut trace = if with_trace { pf[n - 1][0][0] } else { 0.0 };
    for i in (0..n.saturating_sub(1)).rev() {
        let phi = transition(tau[i + 1] - tau[i]);
        // C = Pf phi' Pp^-1, i.e. Pp C' = phi Pf
        let ct = solve_spd(&pp[i + 1], &mul(&phi, &pf[i]));
        let c = transpose(&ct);
        let dx = [
            xs[i + 1][0] - xp[i + 1][0],
            xs[i + 1][1] - xp[i + 1][1],
            xs[i + 1][2] - xp[i + 1][2],
        ];
        let corr = mul_v(&c, &dx);
        for r in 0..3 {
            xs[i][r] = xf[i][r] + corr[r];
        }
        if with_trace {
            let mut d = ps_next;
            for r in 0..3 {
                for col in 0..3 {
                    d[r][col] -= pp[i + 1][r][col];
                }
            }
            let mut ps = mul(&mul(&c, &d), &ct);
            for r in 0..3 {
                for col in 0..3 {
                    ps[r][col] += pf[i][r][col];
                }
            }
            ps_next = symmetric(ps);
            trace += ps_next[0][0];
        }
    }
    let rss = xs.iter().zip(y).map(|(x, v)| (v - x[0]) * (v - x[0])).sum();
    Pass { states: xs, rss, trace }
}

fn transition(h: f64) -> M3 {
    [[1.0, h, 0.5 * h * h], [0.0, 1.0, h], [0.0, 0.0, 1.0]]
}

/// Covariance over a step h of white noise of intensity q on f'''.
fn noise(h: f64, q: f64) -> M3 {
    let (h2, h3) = (h * h, h * h * h);
    let (h4, h5) = (h3 * h, h3 * h2);
    [
        [q * h5 / 20.0, q * h4 / 8.0, q * h3 / 6.0],
        [q * h4 / 8.0, q * h3 / 3.0, q * h2 / 2.0],
        [q * h3 / 6.0, q * h2 / 2.0, q * h],
    ]
}

fn mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for r in 0..3 {
        for k in 0..3 {
            for col in 0..3 {
                c[r][col] += a[r][k] * b[k][col];
            }
        }
    }
    c
}

fn mul_v(a: &M3, x: &[f64; 3]) -> [f64; 3] {
    [
        a[0][0] * x[0] + a[0][1] * x[1] + a[0][2] * x[2],
        a[1][0] * x[0] + a[1][1] * x[1] + a[1][2] * x[2],
        a[2][0] * x[0] + a[2][1] * x[1] + a[2][2] * x[2],
    ]
}

fn transpose(a: &M3) -> M3 {
    [
        [a[0][0], a[1][0], a[2][0]],
        [a[0][1], a[1][1], a[2][1]],
        [a[0][2], a[1][2], a[2][2]],
    ]
}

fn symmetric(a: M3) -> M3 {
    let mut s = a;
    for r in 0..3 {
        for c in r + 1..3 {
            let v = 0.5 * (a[r][c] + a[c][r]);
            s[r][c] = v;
            s[c][r] = v;
        }
    }
    s
}

/// Solves P X = B for symmetric positive definite 3 x 3 P (LDL', no pivoting needed).
fn solve_spd(p: &M3, b: &M3) -> M3 {
    let d0 = p[0][0];
    let l10 = p[1][0] / d0;
    let l20 = p[2][0] / d0;
    let d1 = p[1][1] - l10 * l10 * d0;
    let l21 = (p[2][1] - l20 * l10 * d0) / d1;
    let d2 = p[2][2] - l20 * l20 * d0 - l21 * l21 * d1;
    let mut x = *b;
    for col in 0..3 {
        let z0 = b[0][col];
        let z1 = b[1][col] - l10 * z0;
        let z2 = b[2][col] - l20 * z0 - l21 * z1;
        let (w0, w1, w2) = (z0 / d0, z1 / d1, z2 / d2);
        let x2 = w2;
        let x1 = w1 - l21 * x2;
        let x0 = w0 - l10 * x1 - l20 * x2;
        x[0][col] = x0;
        x[1][col] = x1;
        x[2][col] = x2;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quadratic_is_reproduced_for_any_smoothing() {
        // the penalty's null space is the quadratics: the spline reproduces them exactly
        let tau: Vec<f64> = (0..50).map(|j| j as f64).collect();
        let y: Vec<f64> = tau.iter().map(|t| 0.3 - 0.02 * t + 0.001 * t * t).collect();
        let mut last_trace = f64::INFINITY;
        for lambda in [1e-2, 1.0, 1e4, 1e8, 1e12] {
            let p = fit(&tau, &y, lambda, true);
            for (j, s) in p.states.iter().enumerate() {
                assert!(
                    (s[0] - y[j]).abs() < 1e-6,
                    "lambda {lambda} sample {j}: {} vs {}",
                    s[0],
                    y[j]
                );
                assert!((s[2] - 0.002).abs() < 2e-6, "lambda {lambda}: f'' {}", s[2]);
            }
            assert!(p.trace < last_trace, "the degrees of freedom fall with lambda");
            last_trace = p.trace;
            if lambda >= 1e12 {
                assert!((p.trace - 3.0).abs() < 0.05, "lambda {lambda}: trace {}", p.trace);
            }
        }
        let p = fit(&tau, &y, 1e-9, true);
        assert!((p.trace - 50.0).abs() < 0.1, "interpolating: trace {}", p.trace);
    }
}
