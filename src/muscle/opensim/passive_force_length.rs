//! Thelen's (2003) passive force-length curves of the fibres: `Thelen2003Muscle`'s exponential
//! that is slack below the optimal length, and `Thelen2003Muscle_Deprecated`'s that never is.

/// `Thelen2003Muscle`: `f_PE(l) = (exp(k (l - 1) / e0) - 1) / (exp(k) - 1)` for l > 1, else 0
/// (l = l_ce / l_opt; k = `KshapePassive`, e0 = `FmaxMuscleStrain`): 1 at l = 1 + e0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThelenPassiveForceLength {
    /// Passive strain at F_max, e0 (-), `FmaxMuscleStrain`.
    pub fmax_muscle_strain: f64,
    /// Exponential shape k (-), `KshapePassive`.
    pub kshape_passive: f64,
}

impl ThelenPassiveForceLength {
    /// f_PE (-) at normalised fibre length `l` (-).
    pub fn value(&self, l: f64) -> f64 {
        if l > 1.0 {
            let k = self.kshape_passive;
            (k * (l - 1.0) / self.fmax_muscle_strain).exp_m1() / k.exp_m1()
        } else {
            0.0
        }
    }

    /// d f_PE / d l (-).
    pub fn slope(&self, l: f64) -> f64 {
        if l > 1.0 {
            let (k, e0) = (self.kshape_passive, self.fmax_muscle_strain);
            k / e0 * (k * (l - 1.0) / e0).exp() / k.exp_m1()
        } else {
            0.0
        }
    }
}

/// `Thelen2003Muscle_Deprecated`: `f_PE(l) = exp(k (l - 1) / e0) / exp(k)` up to l = 1 + e0
/// (where it is 1), continued by its tangent beyond: positive at every length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThelenDeprecatedPassiveForceLength {
    /// Passive strain at F_max, e0 (-), `FmaxMuscleStrain`.
    pub fmax_muscle_strain: f64,
    /// Exponential shape k (-), `KshapePassive`.
    pub kshape_passive: f64,
}

impl ThelenDeprecatedPassiveForceLength {
    /// f_PE (-) at normalised fibre length `l` (-).
    pub fn value(&self, l: f64) -> f64 {
        let (k, e0) = (self.kshape_passive, self.fmax_muscle_strain);
        if l > 1.0 + e0 {
            1.0 + self.slope(l) * (l - (1.0 + e0))
        } else {
            (k * (l - 1.0) / e0).exp() / k.exp()
        }
    }

    /// d f_PE / d l (-).
    pub fn slope(&self, l: f64) -> f64 {
        let (k, e0) = (self.kshape_passive, self.fmax_muscle_strain);
        let at = l.min(1.0 + e0);
        k / e0 * (k * (at - 1.0) / e0).exp() / k.exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_reach_one_at_the_strain_of_fmax_with_consistent_slopes() {
        let p = ThelenPassiveForceLength {
            fmax_muscle_strain: 0.6,
            kshape_passive: 5.0,
        };
        let d = ThelenDeprecatedPassiveForceLength {
            fmax_muscle_strain: 0.6,
            kshape_passive: 4.0,
        };
        assert!((p.value(1.6) - 1.0).abs() < 1e-14 && p.value(0.9) == 0.0);
        assert!((d.value(1.6) - 1.0).abs() < 1e-14 && d.value(0.5) > 0.0);
        for l in [0.7, 1.1, 1.5, 1.7, 2.0] {
            let h = 1e-6;
            for (v, s) in [
                (p.value(l + h) - p.value(l - h), p.slope(l)),
                (d.value(l + h) - d.value(l - h), d.slope(l)),
            ] {
                assert!((v / (2.0 * h) - s).abs() < 1e-6 * s.max(1.0), "{l}");
            }
        }
    }
}
