//! The quintic Hermite interpolant on one interval: the value, slope and curvature at both ends
//! give the unique quintic, continuous to the second derivative across intervals.

/// The quintic through `ends` = (y_a, h y'_a, h^2 y''_a, y_b, h y'_b, h^2 y''_b) over an
/// interval of length `h`, at the fraction `x` in [0, 1] of it: (y, y', y'') in the interval's
/// own time units (y' per unit time, y'' per unit time squared).
pub(crate) fn quintic_hermite(x: f64, h: f64, ends: &[f64; 6]) -> (f64, f64, f64) {
    let (x2, x3, x4, x5) = (x * x, x * x * x, x * x * x * x, x * x * x * x * x);
    let value = [
        1.0 - 10.0 * x3 + 15.0 * x4 - 6.0 * x5,
        x - 6.0 * x3 + 8.0 * x4 - 3.0 * x5,
        0.5 * x2 - 1.5 * x3 + 1.5 * x4 - 0.5 * x5,
        10.0 * x3 - 15.0 * x4 + 6.0 * x5,
        -4.0 * x3 + 7.0 * x4 - 3.0 * x5,
        0.5 * x3 - x4 + 0.5 * x5,
    ];
    let slope = [
        -30.0 * x2 + 60.0 * x3 - 30.0 * x4,
        1.0 - 18.0 * x2 + 32.0 * x3 - 15.0 * x4,
        x - 4.5 * x2 + 6.0 * x3 - 2.5 * x4,
        30.0 * x2 - 60.0 * x3 + 30.0 * x4,
        -12.0 * x2 + 28.0 * x3 - 15.0 * x4,
        1.5 * x2 - 4.0 * x3 + 2.5 * x4,
    ];
    let curvature = [
        -60.0 * x + 180.0 * x2 - 120.0 * x3,
        -36.0 * x + 96.0 * x2 - 60.0 * x3,
        1.0 - 9.0 * x + 18.0 * x2 - 10.0 * x3,
        60.0 * x - 180.0 * x2 + 120.0 * x3,
        -24.0 * x + 84.0 * x2 - 60.0 * x3,
        3.0 * x - 12.0 * x2 + 10.0 * x3,
    ];
    let dot = |b: &[f64; 6]| b.iter().zip(ends).map(|(a, v)| a * v).sum::<f64>();
    (dot(&value), dot(&slope) / h, dot(&curvature) / (h * h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quintic_is_its_own_interpolant_with_its_derivatives() {
        let p = |t: f64| 2.0 * t.powi(5) - t.powi(4) + 3.0 * t * t - 1.0;
        let dp = |t: f64| 10.0 * t.powi(4) - 4.0 * t.powi(3) + 6.0 * t;
        let ddp = |t: f64| 40.0 * t.powi(3) - 12.0 * t * t + 6.0;
        let (a, h) = (0.3, 0.7);
        let b = a + h;
        let ends = [p(a), h * dp(a), h * h * ddp(a), p(b), h * dp(b), h * h * ddp(b)];
        for x in [0.0, 0.2, 0.5, 0.9, 1.0] {
            let t = a + x * h;
            let (y, dy, ddy) = quintic_hermite(x, h, &ends);
            assert!((y - p(t)).abs() < 1e-12 && (dy - dp(t)).abs() < 1e-11 && (ddy - ddp(t)).abs() < 1e-10);
        }
    }
}
