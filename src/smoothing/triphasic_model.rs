//! The triphasic movement model (Happee 1994, eq. 4 and Fig. 5): an input of three blocks
//! through H(s) = 1 / ((T1 s + 1)^2 (T1/2 s + 1) s^2), evaluated exactly.
//!
//! The input is piecewise constant, so the response is a sum of step responses. The step
//! response of H, y(tau) = L^-1{H(s)/s}, by partial fractions of
//! 1 / (s^3 (T1 s + 1)^2 (T1/2 s + 1)) (poles 0 (triple), -1/T1 (double), -2/T1):
//!
//! y(tau)   = tau^2/2 - 5/2 T1 tau + 17/4 T1^2 - (2 T1 tau + 4 T1^2) e^(-tau/T1) - T1^2/4 e^(-2 tau/T1)
//! y'(tau)  = tau - 5/2 T1 + (2 tau + 2 T1) e^(-tau/T1) + T1/2 e^(-2 tau/T1)
//! y''(tau) = 1 - (2 tau / T1) e^(-tau/T1) - e^(-2 tau/T1)
//!
//! for tau >= 0 and zero before; y, y', y'' and y''' all start at zero (the filter has order 5
//! plus the step). A block of height h from s for w is h (y(t - s) - y(t - s - w)).

use super::report::Block;

/// y, y', y'' of the step response of H at `tau` (s) after the step, for time constant `t1` (s).
pub fn step_response(t1: f64, tau: f64) -> [f64; 3] {
    if tau <= 0.0 {
        return [0.0; 3];
    }
    let e1 = (-tau / t1).exp();
    let e2 = e1 * e1;
    let t1s = t1 * t1;
    [
        0.5 * tau * tau - 2.5 * t1 * tau + 4.25 * t1s - (2.0 * t1 * tau + 4.0 * t1s) * e1 - 0.25 * t1s * e2,
        tau - 2.5 * t1 + (2.0 * tau + 2.0 * t1) * e1 + 0.5 * t1 * e2,
        1.0 - 2.0 * tau / t1 * e1 - e2,
    ]
}

/// The model's parameters: initial position, T1 and the three blocks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriphasicParameters {
    /// Position before the movement (rad or m); the filter starts at rest.
    pub initial: f64,
    /// Time constant T1 (s).
    pub t1: f64,
    /// Agonist, antagonist, agonist blocks (heights in rad/s^2 or m/s^2).
    pub blocks: [Block; 3],
}

impl TriphasicParameters {
    /// q, q', q'' at `t` (s).
    pub fn evaluate(&self, t: f64) -> [f64; 3] {
        let mut out = [self.initial, 0.0, 0.0];
        for b in &self.blocks {
            let on = step_response(self.t1, t - b.start);
            let off = step_response(self.t1, t - b.start - b.width);
            for d in 0..3 {
                out[d] += b.height * (on[d] - off[d]);
            }
        }
        out
    }

    /// The parameter vector [q0, T1, (height, start, width) x 3].
    pub fn to_vector(&self) -> Vec<f64> {
        let mut v = vec![self.initial, self.t1];
        for b in &self.blocks {
            v.extend([b.height, b.start, b.width]);
        }
        v
    }

    /// From [`TriphasicParameters::to_vector`]'s layout (11 values).
    pub fn from_vector(v: &[f64]) -> Self {
        let block = |k: usize| Block {
            height: v[2 + 3 * k],
            start: v[3 + 3 * k],
            width: v[4 + 3 * k],
        };
        Self {
            initial: v[0],
            t1: v[1],
            blocks: [block(0), block(1), block(2)],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_step_response_matches_its_derivatives_and_its_asymptote() {
        let t1 = 0.03;
        let h = 1e-6;
        for tau in [1e-4, 0.01, 0.05, 0.2] {
            let [y, yd, ydd] = step_response(t1, tau);
            let [yp, ydp, _] = step_response(t1, tau + h);
            let [ym, ydm, _] = step_response(t1, tau - h);
            assert!(((yp - ym) / (2.0 * h) - yd).abs() < 1e-8, "tau {tau}");
            assert!(((ydp - ydm) / (2.0 * h) - ydd).abs() < 1e-6, "tau {tau}");
            assert!(y >= 0.0);
        }
        // near zero the response starts as tau^5 / (5! T1^2 T1/2) (order 5 plus the step)
        let tau: f64 = 1e-3;
        let expected = tau.powi(5) / (120.0 * t1 * t1 * t1 / 2.0);
        assert!((step_response(t1, tau)[0] / expected - 1.0).abs() < 0.1);
        let tau = 1.0;
        let asymptote = 0.5 * tau * tau - 2.5 * t1 * tau + 4.25 * t1 * t1;
        assert!((step_response(t1, tau)[0] - asymptote).abs() < 1e-12);
    }
}
