//! Thelen's (2003) active force-length curve: a Gaussian of the normalised fibre length, the same
//! in `Thelen2003Muscle` and `Thelen2003Muscle_Deprecated`.

/// `f_AL(l) = exp(-(l - 1)^2 / gamma)`, l = l_ce / l_opt (-), gamma = `KshapeActive` (-).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThelenActiveForceLength {
    /// Shape factor gamma (-), `KshapeActive`.
    pub kshape_active: f64,
}

impl ThelenActiveForceLength {
    /// f_AL (-) at normalised fibre length `l` (-).
    pub fn value(&self, l: f64) -> f64 {
        let x = l - 1.0;
        (-x * x / self.kshape_active).exp()
    }

    /// d f_AL / d l (-).
    pub fn slope(&self, l: f64) -> f64 {
        -2.0 * (l - 1.0) / self.kshape_active * self.value(l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_at_the_optimum_with_a_consistent_slope() {
        let c = ThelenActiveForceLength { kshape_active: 0.45 };
        assert_eq!(c.value(1.0), 1.0);
        assert!((c.value(1.5) - (-0.25f64 / 0.45).exp()).abs() < 1e-15);
        for l in [0.4, 0.9, 1.0, 1.3] {
            let h = 1e-6;
            let fd = (c.value(l + h) - c.value(l - h)) / (2.0 * h);
            assert!((fd - c.slope(l)).abs() < 1e-8, "{l}");
        }
    }
}
