//! Active force-length relations of the contractile element: the fraction of Fmax the CE can
//! develop at full activation and zero velocity, by fibre length.

use std::fmt;

/// An active force-length relation f_l(l_ce) (-): 1 at the optimal fibre length.
pub trait ActiveForceLength: Send + Sync + fmt::Debug {
    /// f_l (-) at contractile length `contractile_length` (m); must stay > 0.
    fn factor(&self, contractile_length: f64) -> f64;
    /// d f_l / d l_ce (1/m).
    fn slope(&self, contractile_length: f64) -> f64;
}

/// `f_l = max(exp(-((l_ce / l_opt - 1) / width)^2), floor)`: a Gaussian about the optimal
/// fibre length (as in Thelen 2003 with width = sqrt(gamma)), kept above `floor` so the inverse
/// never divides by zero far from the plateau.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussianForceLength {
    /// Optimal fibre length l_opt (m).
    pub optimal_length: f64,
    /// Width (-, relative to l_opt); Thelen's gamma = 0.45 gives width 0.67.
    pub width: f64,
    /// Smallest factor (-), e.g. 0.01.
    pub floor: f64,
}

impl ActiveForceLength for GaussianForceLength {
    fn factor(&self, contractile_length: f64) -> f64 {
        let x = (contractile_length / self.optimal_length - 1.0) / self.width;
        (-x * x).exp().max(self.floor)
    }

    fn slope(&self, contractile_length: f64) -> f64 {
        let x = (contractile_length / self.optimal_length - 1.0) / self.width;
        let g = (-x * x).exp();
        if g <= self.floor {
            0.0
        } else {
            -2.0 * x * g / (self.width * self.optimal_length)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_at_the_optimum_falling_on_both_sides_with_a_consistent_slope() {
        let fl = GaussianForceLength {
            optimal_length: 0.1,
            width: 0.67,
            floor: 0.01,
        };
        assert_eq!(fl.factor(0.1), 1.0);
        assert!(fl.factor(0.07) < 1.0 && fl.factor(0.13) < 1.0);
        assert!(fl.factor(10.0) == 0.01 && fl.slope(10.0) == 0.0);
        for l in [0.05, 0.08, 0.1, 0.12, 0.15] {
            let h = 1e-7;
            let fd = (fl.factor(l + h) - fl.factor(l - h)) / (2.0 * h);
            assert!((fd - fl.slope(l)).abs() < 1e-5, "{l}: {fd} vs {}", fl.slope(l));
        }
    }
}
