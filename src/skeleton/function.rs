//! Functions of one coordinate, with analytic first and second derivatives: how a custom joint's
//! rotation angle (rad) or translation (m) follows its coordinate (rad or m).
//!
//! Splines are piecewise cubics `y_i + b_i t + c_i t^2 + d_i t^3` (t = x - x_i) on strictly
//! increasing knots. Outside the knots every spline continues **linearly with its end slope**
//! (value `y_end + slope * (x - x_end)`, second derivative 0), as OpenSim's SimmSpline does:
//! a coordinate slightly out of its range then moves the joint smoothly instead of failing.
//! A natural spline has zero second derivative at its end knots, so it stays C2 across them;
//! a [`Function::SimmSpline`] is C1 there (its end curvature drops to zero outside).

use crate::{Error, Result};

/// A scalar function f(x) of one coordinate.
#[derive(Debug, Clone, PartialEq)]
pub enum Function {
    /// f(x) = value.
    Constant(f64),
    /// f(x) = slope * x + intercept.
    Linear {
        /// df/dx.
        slope: f64,
        /// f(0).
        intercept: f64,
    },
    /// The interpolating cubic spline with natural end conditions (f'' = 0 at both end knots).
    NaturalCubicSpline(CubicSpline),
    /// OpenSim's SimmSpline (Forsythe, Malcolm and Moler's end conditions): the third derivative
    /// at each end equals that of the cubic through the four end knots; with three knots it is
    /// the parabola through them, with two the straight line.
    SimmSpline(CubicSpline),
}

impl Function {
    /// The identity f(x) = x.
    pub fn identity() -> Self {
        Function::Linear {
            slope: 1.0,
            intercept: 0.0,
        }
    }

    /// A natural cubic spline through `(x[i], y[i])`; errors unless there are >= 2 finite
    /// knots, strictly increasing, and as many y as x.
    pub fn natural_cubic_spline(x: &[f64], y: &[f64]) -> Result<Self> {
        CubicSpline::new(x, y, EndCondition::Natural).map(Function::NaturalCubicSpline)
    }

    /// OpenSim's SimmSpline through `(x[i], y[i])`; same checks as
    /// [`Function::natural_cubic_spline`].
    pub fn simm_spline(x: &[f64], y: &[f64]) -> Result<Self> {
        CubicSpline::new(x, y, EndCondition::Simm).map(Function::SimmSpline)
    }

    /// Value, first and second derivative at `x`.
    pub fn evaluate(&self, x: f64) -> (f64, f64, f64) {
        match self {
            Function::Constant(v) => (*v, 0.0, 0.0),
            Function::Linear { slope, intercept } => (slope * x + intercept, *slope, 0.0),
            Function::NaturalCubicSpline(s) | Function::SimmSpline(s) => s.evaluate(x),
        }
    }

    /// f(x).
    pub fn value(&self, x: f64) -> f64 {
        self.evaluate(x).0
    }

    /// df/dx.
    pub fn derivative(&self, x: f64) -> f64 {
        self.evaluate(x).1
    }

    /// d2f/dx2.
    pub fn second_derivative(&self, x: f64) -> f64 {
        self.evaluate(x).2
    }

    /// True for a function that does not depend on its argument.
    pub fn is_constant(&self) -> bool {
        matches!(self, Function::Constant(_))
    }

    /// Errors on non-finite parameters (splines are checked when built).
    pub(crate) fn validate(&self) -> Result<()> {
        let finite = match self {
            Function::Constant(v) => v.is_finite(),
            Function::Linear { slope, intercept } => slope.is_finite() && intercept.is_finite(),
            _ => true,
        };
        if finite {
            Ok(())
        } else {
            Err(Error::invalid("the function's parameters must be finite"))
        }
    }
}

/// How a spline's two missing equations are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum EndCondition {
    /// f'' = 0 at both ends.
    Natural,
    /// f''' at each end equals that of the cubic through the four end knots (FMM).
    Simm,
}

/// A piecewise cubic interpolating knots `x` (strictly increasing) and values `y`.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    x: Vec<f64>,
    y: Vec<f64>,
    /// Per segment i (n - 1 of them): `[b, c, d]` of `y_i + b t + c t^2 + d t^3`.
    coefficients: Vec<[f64; 3]>,
    /// Slope at the last knot.
    end_slope: f64,
    /// The segment the last evaluation found: the next one tries it first.
    hint: SegmentHint,
}

/// The segment of a spline's last evaluation, tried first by the next (an evaluation follows
/// the last one closely in an integration: the binary search over the knots was half of a
/// spline's cost). Only a hint: the segment is checked against the knots and otherwise
/// searched, so the value is the same whatever it holds. Atomic (relaxed) so that a model
/// shared between threads stays `Sync`; it compares equal and clones as a fresh hint.
#[derive(Debug, Default)]
struct SegmentHint(std::sync::atomic::AtomicUsize);

impl SegmentHint {
    fn get(&self) -> usize {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }
    fn set(&self, segment: usize) {
        self.0.store(segment, std::sync::atomic::Ordering::Relaxed);
    }
}

impl Clone for SegmentHint {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl PartialEq for SegmentHint {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl CubicSpline {
    fn new(x: &[f64], y: &[f64], end: EndCondition) -> Result<Self> {
        let n = x.len();
        if n < 2 {
            return Err(Error::invalid(format!("a spline needs at least 2 knots, got {n}")));
        }
        if y.len() != n {
            return Err(Error::invalid(format!(
                "a spline needs as many y as x values, got {n} x and {} y",
                y.len()
            )));
        }
        if !x.iter().chain(y).all(|v| v.is_finite()) {
            return Err(Error::invalid("the spline's knots and values must be finite"));
        }
        if let Some(i) = (1..n).find(|&i| !(x[i] > x[i - 1])) {
            return Err(Error::invalid(format!(
                "the spline's knots must be strictly increasing: x[{}] = {} is not greater than \
                 x[{}] = {}",
                i,
                x[i],
                i - 1,
                x[i - 1]
            )));
        }
        let m = second_derivatives(x, y, end);
        let mut coefficients = Vec::with_capacity(n - 1);
        for i in 0..n - 1 {
            let h = x[i + 1] - x[i];
            let slope = (y[i + 1] - y[i]) / h;
            let b = slope - h * (2.0 * m[i] + m[i + 1]) / 6.0;
            coefficients.push([b, m[i] / 2.0, (m[i + 1] - m[i]) / (6.0 * h)]);
        }
        let h = x[n - 1] - x[n - 2];
        let end_slope = (y[n - 1] - y[n - 2]) / h + h * (m[n - 2] + 2.0 * m[n - 1]) / 6.0;
        Ok(Self {
            x: x.to_vec(),
            y: y.to_vec(),
            coefficients,
            end_slope,
            hint: SegmentHint::default(),
        })
    }

    /// The knots.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// The values at the knots.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Value, first and second derivative at `x` (linear extrapolation outside the knots).
    pub fn evaluate(&self, x: f64) -> (f64, f64, f64) {
        let n = self.x.len();
        if x < self.x[0] {
            let b = self.coefficients[0][0];
            return (self.y[0] + b * (x - self.x[0]), b, 0.0);
        }
        if x > self.x[n - 1] {
            return (
                self.y[n - 1] + self.end_slope * (x - self.x[n - 1]),
                self.end_slope,
                0.0,
            );
        }
        // the segment i with x[i] <= x (the last segment also takes x = x[n - 1]): the last
        // evaluation's where it is that one, else by bisection of the knots
        let hint = self.hint.get();
        let i = if hint + 1 < n && self.x[hint] <= x && (x < self.x[hint + 1] || hint + 2 == n) {
            hint
        } else {
            let i = self.x.partition_point(|&k| k <= x).clamp(1, n - 1) - 1;
            self.hint.set(i);
            i
        };
        let t = x - self.x[i];
        let [b, c, d] = self.coefficients[i];
        (
            self.y[i] + t * (b + t * (c + t * d)),
            b + t * (2.0 * c + 3.0 * t * d),
            2.0 * c + 6.0 * t * d,
        )
    }
}

/// Second derivatives M_i at the knots, from the continuity of f' at the interior knots:
/// `h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (s_i - s_{i-1})` (s_i the slope
/// of segment i), closed by the end condition. The end conditions of the Simm spline,
/// `(M_1 - M_0) / h_0 = 6 f[x_0..x_3]` and its mirror, are substituted into the first and last
/// rows, which keeps the system diagonally dominant; it is solved by the Thomas algorithm.
fn second_derivatives(x: &[f64], y: &[f64], end: EndCondition) -> Vec<f64> {
    let n = x.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    let h: Vec<f64> = (0..n - 1).map(|i| x[i + 1] - x[i]).collect();
    let s: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    // third derivatives at the two ends (Simm): 6 x the third divided difference of four knots
    let (left, right) = match end {
        EndCondition::Simm if n > 3 => {
            let dd = |k: usize| {
                let f012 = (s[k + 1] - s[k]) / (x[k + 2] - x[k]);
                let f123 = (s[k + 2] - s[k + 1]) / (x[k + 3] - x[k + 1]);
                6.0 * (f123 - f012) / (x[k + 3] - x[k])
            };
            (Some(dd(0)), Some(dd(n - 4)))
        }
        EndCondition::Simm => (Some(0.0), Some(0.0)),
        EndCondition::Natural => (None, None),
    };
    // unknowns M_1 .. M_{n-2}: rows of (sub, diag, sup, rhs)
    let k = n - 2;
    let mut sub = vec![0.0; k];
    let mut diag = vec![0.0; k];
    let mut sup = vec![0.0; k];
    let mut rhs = vec![0.0; k];
    for r in 0..k {
        let i = r + 1;
        sub[r] = h[i - 1];
        diag[r] = 2.0 * (h[i - 1] + h[i]);
        sup[r] = h[i];
        rhs[r] = 6.0 * (s[i] - s[i - 1]);
    }
    // M_0 = M_1 - h_0 t0 and M_{n-1} = M_{n-2} + h_{n-2} t1 for the Simm ends
    if let Some(t0) = left {
        diag[0] += h[0];
        rhs[0] += h[0] * h[0] * t0;
    }
    if let Some(t1) = right {
        diag[k - 1] += h[n - 2];
        rhs[k - 1] -= h[n - 2] * h[n - 2] * t1;
    }
    for r in 1..k {
        let w = sub[r] / diag[r - 1];
        diag[r] -= w * sup[r - 1];
        rhs[r] -= w * rhs[r - 1];
    }
    m[k] = rhs[k - 1] / diag[k - 1];
    for r in (0..k - 1).rev() {
        m[r + 1] = (rhs[r] - sup[r] * m[r + 2]) / diag[r];
    }
    if let Some(t0) = left {
        m[0] = m[1] - h[0] * t0;
    }
    if let Some(t1) = right {
        m[n - 1] = m[n - 2] + h[n - 2] * t1;
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The segment hint changes no bit: every evaluation, in any order (near the last, far from
    /// it, on knots, at the ends, outside, NaN), equals that of a spline that searches afresh.
    #[test]
    fn the_segment_hint_changes_no_value() {
        let x = [-10.0, -0.002, -0.001, 0.0, 0.00131, 0.00281, 0.0123, 9.2, 9.201, 20.0];
        let y = [0.0, 0.0, 0.0, 0.0, 0.0108, 0.0257, 0.227, 345.0, 345.0, 345.0];
        let Function::SimmSpline(s) = Function::simm_spline(&x, &y).unwrap() else {
            unreachable!()
        };
        let mut points: Vec<f64> = x.to_vec();
        points.extend([f64::NAN, -11.0, 21.0, 20.0, -10.0, 0.0005, 0.0005, 5.0, 9.2005]);
        let mut state = 1u64;
        for _ in 0..4000 {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            let last = *points.last().unwrap();
            points.push(if u < 0.5 {
                last + (u - 0.25) * 1e-3
            } else {
                -10.5 + 31.0 * u
            });
        }
        for &p in &points {
            let fresh = s.clone().evaluate(p);
            let hinted = s.evaluate(p);
            for (a, b) in [(fresh.0, hinted.0), (fresh.1, hinted.1), (fresh.2, hinted.2)] {
                assert!(
                    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                    "{p}: {fresh:?} {hinted:?}"
                );
            }
        }
    }

    #[test]
    fn a_natural_spline_interpolates_and_is_c2_with_zero_end_curvature() {
        let x = [0.0, 0.4, 1.1, 1.5, 2.3];
        let y = [0.0, 0.3, -0.2, 0.5, 0.1];
        let f = Function::natural_cubic_spline(&x, &y).unwrap();
        for i in 0..x.len() {
            assert!((f.value(x[i]) - y[i]).abs() < 1e-14);
        }
        assert!(f.second_derivative(0.0).abs() < 1e-12 && f.second_derivative(2.3).abs() < 1e-12);
        for &k in &x[1..4] {
            let e = 1e-9;
            let (l, r) = (f.evaluate(k - e), f.evaluate(k + e));
            assert!((l.1 - r.1).abs() < 1e-7 && (l.2 - r.2).abs() < 1e-6, "{l:?} {r:?}");
        }
    }

    #[test]
    fn a_simm_spline_reproduces_cubics_and_parabolas() {
        // FMM's end conditions are exact for a cubic (four or more knots) ...
        let cubic = |x: f64| 0.3 - 1.2 * x + 0.7 * x * x - 0.25 * x * x * x;
        let x = [-1.0, -0.2, 0.5, 1.3, 2.0];
        let y = x.map(cubic);
        let f = Function::simm_spline(&x, &y).unwrap();
        for t in [-0.9, 0.1, 0.77, 1.9] {
            assert!((f.value(t) - cubic(t)).abs() < 1e-12, "{t}");
        }
        // ... and give the parabola through three knots
        let f = Function::simm_spline(&[0.0, 1.0, 3.0], &[1.0, 2.0, 10.0]).unwrap();
        let parabola = |x: f64| 1.0 + x * x;
        for t in [0.5, 2.0, 2.9] {
            assert!((f.value(t) - parabola(t)).abs() < 1e-12, "{t}");
        }
    }

    #[test]
    fn outside_the_knots_a_spline_continues_with_its_end_slope() {
        let f = Function::natural_cubic_spline(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0]).unwrap();
        let (y0, b0, _) = f.evaluate(0.0);
        let (yl, bl, cl) = f.evaluate(-0.5);
        assert!((yl - (y0 - 0.5 * b0)).abs() < 1e-14 && bl == b0 && cl == 0.0);
        let (y1, b1, _) = f.evaluate(2.0);
        let (yr, br, _) = f.evaluate(2.5);
        assert!((yr - (y1 + 0.5 * b1)).abs() < 1e-14 && (br - b1).abs() < 1e-14);
    }

    #[test]
    fn bad_knots_are_errors() {
        assert!(Function::natural_cubic_spline(&[0.0], &[1.0]).is_err());
        assert!(Function::natural_cubic_spline(&[0.0, 1.0], &[1.0]).is_err());
        let msg = Function::simm_spline(&[0.0, 1.0, 1.0], &[1.0, 2.0, 3.0])
            .unwrap_err()
            .to_string();
        assert!(msg.contains("strictly increasing") && msg.contains("x[2]"), "{msg}");
        assert!(Function::natural_cubic_spline(&[0.0, f64::NAN], &[1.0, 2.0]).is_err());
    }
}
