//! Thelen's (2003) tendon force-strain curves: an exponential toe and a linear part, as
//! `Thelen2003Muscle` has them (the toe's end in closed form) and as
//! `Thelen2003Muscle_Deprecated` has them (the paper's rounded constants and a small stiffness
//! that keeps the tendon from going slack).

/// `Thelen2003Muscle`: with strain e = l_t / l_s - 1 and e0 = `FmaxTendonStrain`,
/// `f_T = F_toe / (exp(k_toe) - 1) (exp(k_toe e / e_toe) - 1)` for 0 < e <= e_toe,
/// `k_lin (e - e_toe) + F_toe` beyond, 0 for e <= 0; k_toe = 3, F_toe = 0.33,
/// `e_toe = 99 e0 exp(3) / (166 exp(3) - 67)` and `k_lin = 0.67 / (e0 - e_toe)` make the curve
/// C1 at e_toe and 1 at e = e0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThelenTendon {
    /// Tendon strain at F_max, e0 (-), `FmaxTendonStrain`.
    pub fmax_tendon_strain: f64,
}

const K_TOE: f64 = 3.0;
const F_TOE: f64 = 0.33;

impl ThelenTendon {
    /// The strain where the toe ends, e_toe (-).
    pub fn toe_strain(&self) -> f64 {
        let e3 = K_TOE.exp();
        99.0 * self.fmax_tendon_strain * e3 / (166.0 * e3 - 67.0)
    }

    /// The stiffness of the linear part, k_lin (-).
    pub fn linear_stiffness(&self) -> f64 {
        0.67 / (self.fmax_tendon_strain - self.toe_strain())
    }

    /// f_T (-) at tendon strain `strain` (-).
    pub fn value(&self, strain: f64) -> f64 {
        let toe = self.toe_strain();
        if strain > toe {
            self.linear_stiffness() * (strain - toe) + F_TOE
        } else if strain > 0.0 {
            F_TOE / K_TOE.exp_m1() * (K_TOE * strain / toe).exp_m1()
        } else {
            0.0
        }
    }

    /// d f_T / d strain (-).
    pub fn slope(&self, strain: f64) -> f64 {
        let toe = self.toe_strain();
        if strain > toe {
            self.linear_stiffness()
        } else if strain > 0.0 {
            F_TOE / K_TOE.exp_m1() * K_TOE / toe * (K_TOE * strain / toe).exp()
        } else {
            0.0
        }
    }
}

/// `Thelen2003Muscle_Deprecated`: e_toe = 0.609 e0, F_toe = 0.333333, k_lin = 1.712 / e0, plus
/// 0.001 (1 + e) at every strain (so a tendon shorter than its slack length still pulls a
/// little; the force is negative only below zero length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThelenDeprecatedTendon {
    /// Tendon strain at F_max, e0 (-), `FmaxTendonStrain`.
    pub fmax_tendon_strain: f64,
}

const DEPRECATED_F_TOE: f64 = 0.333333;

impl ThelenDeprecatedTendon {
    /// f_T (-) at tendon strain `strain` (-).
    pub fn value(&self, strain: f64) -> f64 {
        let e0 = self.fmax_tendon_strain;
        let toe = 0.609 * e0;
        let f = if strain > toe {
            1.712 / e0 * (strain - toe) + DEPRECATED_F_TOE
        } else if strain > 0.0 {
            DEPRECATED_F_TOE * (K_TOE * strain / toe).exp_m1() / K_TOE.exp_m1()
        } else {
            0.0
        };
        f + 0.001 * (1.0 + strain)
    }

    /// d f_T / d strain (-).
    pub fn slope(&self, strain: f64) -> f64 {
        let e0 = self.fmax_tendon_strain;
        let toe = 0.609 * e0;
        0.001
            + if strain > toe {
                1.712 / e0
            } else if strain > 0.0 {
                DEPRECATED_F_TOE * K_TOE / toe * (K_TOE * strain / toe).exp() / K_TOE.exp_m1()
            } else {
                0.0
            }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_toe_meets_the_line_smoothly_and_fmax_is_at_e0() {
        let t = ThelenTendon {
            fmax_tendon_strain: 0.04,
        };
        assert!((t.value(0.04) - 1.0).abs() < 1e-14);
        let toe = t.toe_strain();
        let h = 1e-9;
        assert!((t.value(toe + h) - t.value(toe - h)).abs() < 1e-7);
        assert!((t.slope(toe + h) - t.slope(toe - h)).abs() < 1e-5 * t.slope(toe));
        let d = ThelenDeprecatedTendon {
            fmax_tendon_strain: 0.033,
        };
        assert!((d.value(-0.01) - 0.00099).abs() < 1e-15);
        for e in [-0.01, 0.005, 0.015, 0.03, 0.05] {
            let h = 1e-7;
            for (v, s) in [
                (t.value(e + h) - t.value(e - h), t.slope(e)),
                (d.value(e + h) - d.value(e - h), d.slope(e)),
            ] {
                assert!((v / (2.0 * h) - s).abs() < 1e-5 * s.max(1.0), "{e}");
            }
        }
    }
}
