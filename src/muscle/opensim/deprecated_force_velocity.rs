//! The force-velocity relations of OpenSim's deprecated muscles: the normalised fibre velocity
//! of the velocity-dependent fibre force in `Thelen2003Muscle_Deprecated` (Thelen 2003 with a
//! damping term) and in `Schutte1993Muscle_Deprecated` (Schutte's, with damping), and the
//! generic sigmoid of `ActivationFiberLengthMuscle_Deprecated` that OpenSim's static
//! optimisation applies to both.

/// The smallest activation `Thelen2003Muscle_Deprecated` divides by (-).
const THELEN_ACTIVATION_FLOOR: f64 = 1e-6;

/// `Thelen2003Muscle_Deprecated`: with F_a = a f_AL and F the velocity-dependent force
/// (tendon force / cos(alpha) - passive, normalised), `v = (F - F_a) / (b + d)`, b = F_a + F / A_f
/// while shortening, `(2 + 2 / A_f)(F_a F_len - F) / (F_len - 1)` while lengthening; continued by
/// its secant over 1e-6 below F = 0 and above F = 0.95 F_len F_a. v is normalised by the
/// activation-scaled maximum velocity (`Vmax0 + a (Vmax - Vmax0)`, l_opt/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThelenDeprecatedForceVelocity {
    /// Shape factor A_f (-), `Af`.
    pub af: f64,
    /// Largest normalised lengthening force F_len (-), `Flen`.
    pub flen: f64,
    /// Normalised damping d (-), `damping`.
    pub damping: f64,
}

impl ThelenDeprecatedForceVelocity {
    fn shortening(&self, fa: f64, f: f64) -> f64 {
        (f - fa) / (fa + f / self.af + self.damping)
    }

    fn lengthening(&self, fa: f64, f: f64) -> f64 {
        let b = (2.0 + 2.0 / self.af) * (fa * self.flen - f) / (self.flen - 1.0);
        (f - fa) / (b + self.damping)
    }

    /// Normalised fibre velocity (-) at activation `activation` (-), active force-length factor
    /// `fal` (-) and velocity-dependent normalised fibre force `force` (-).
    pub fn velocity(&self, activation: f64, fal: f64, force: f64) -> f64 {
        let eps = THELEN_ACTIVATION_FLOOR;
        let fa = activation.max(eps) * fal;
        if force < fa {
            if force < 0.0 {
                let (v0, v1) = (self.shortening(fa, 0.0), self.shortening(fa, eps));
                v0 + force * (v1 - v0) / eps
            } else {
                self.shortening(fa, force)
            }
        } else {
            let top = 0.95 * fa * self.flen;
            if force < top {
                self.lengthening(fa, force)
            } else {
                let f1 = (0.95 + eps) * fa * self.flen;
                let (v0, v1) = (self.lengthening(fa, top), self.lengthening(fa, f1));
                v0 + (v1 - v0) / (f1 - top) * (force - top)
            }
        }
    }
}

/// `Schutte1993Muscle_Deprecated`: the normalised fibre velocity (l_opt per `time_scale`) of
/// the velocity-dependent force F (tendon force / cos(alpha) - passive, normalised, >= 0) with
/// activation a, active force-length factor f_AL and damping d: linear (F / d) below F = -d, the
/// smaller root of `v^2 + b v + c = 0` while shortening (F < a f_AL; k_v = 0.15), the larger root
/// of Schutte's lengthening quadratic (slope 0.13, F_max 1.4) above.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SchutteForceVelocity {
    /// Normalised damping d (-), `damping`.
    pub damping: f64,
}

impl SchutteForceVelocity {
    /// Normalised fibre velocity (-) at activation `activation`, active force-length factor
    /// `fal` and velocity-dependent normalised force `force` (all -).
    pub fn velocity(&self, activation: f64, fal: f64, force: f64) -> f64 {
        self.velocity_and_slopes(activation, fal, force)[0]
    }

    /// [`SchutteForceVelocity::velocity`] (the same bits) with its partial derivatives by the
    /// force and by the active force a f_AL: [v, dv/dF, dv/d(a f_AL)] (-). At the switch from
    /// shortening to lengthening (F = a f_AL) the lengthening side's.
    #[inline]
    pub fn velocity_and_slopes(&self, activation: f64, fal: f64, force: f64) -> [f64; 3] {
        let d = self.damping;
        let fa = activation * fal;
        if force < -d {
            [force / d, 1.0 / d, 0.0]
        } else if force < fa {
            self.shortening(fa, force)
        } else {
            self.lengthening(fa, force)
        }
    }

    /// [`SchutteForceVelocity::velocity`] on one side of zero velocity: the shortening
    /// quadratic's root (`lengthening` false) or the lengthening one's, each continued across
    /// F = a f_AL (where both are 0 with different slopes), so that an integrator can keep one
    /// smooth formula over a step that ends where the fibre velocity changes sign. Linear below
    /// F = -d as the value (-). Where the continued quadratic has no real root (far from the
    /// switch), the value's own side.
    #[inline]
    pub fn velocity_on_side(&self, activation: f64, fal: f64, force: f64, lengthening: bool) -> f64 {
        let d = self.damping;
        let fa = activation * fal;
        if force < -d {
            return force / d;
        }
        let v = if lengthening {
            self.lengthening(fa, force)[0]
        } else {
            self.shortening(fa, force)[0]
        };
        if v.is_finite() {
            v
        } else {
            self.velocity(activation, fal, force)
        }
    }

    /// The shortening quadratic's root and slopes (k_v = 0.15) at active force `fa`, force `force`.
    #[inline(always)]
    fn shortening(&self, fa: f64, force: f64) -> [f64; 3] {
        let kv = 0.15;
        let d = self.damping;
        let c = kv * (force - fa) / d;
        let b = -kv * (force / kv + fa + d) / d;
        let root = (b * b - 4.0 * c).sqrt();
        // v = (-b - root) / 2, d root = (b db - 2 dc) / root
        let slope = |db: f64, dc: f64| (-db - (b * db - 2.0 * dc) / root) / 2.0;
        [(-b - root) / 2.0, slope(-1.0 / d, kv / d), slope(-kv / d, -kv / d)]
    }

    /// The lengthening quadratic's root and slopes (slope 0.13, F_max 1.4).
    #[inline(always)]
    fn lengthening(&self, fa: f64, force: f64) -> [f64; 3] {
        let (kv, slope_k, fmax) = (0.15, 0.13, 1.4);
        let d = self.damping;
        let k = slope_k * kv / (d * (kv + 1.0));
        let c = -k * (force - fa);
        let b = -(force / d - fmax * fa / d - slope_k * kv / (kv + 1.0));
        let root = (b * b - 4.0 * c).sqrt();
        let slope = |db: f64, dc: f64| (-db + (b * db - 2.0 * dc) / root) / 2.0;
        [(-b + root) / 2.0, slope(-1.0 / d, -k), slope(fmax / d, k)]
    }

    #[cfg(test)]
    fn velocity_as_before(&self, activation: f64, fal: f64, force: f64) -> f64 {
        let (kv, slope_k, fmax) = (0.15, 0.13, 1.4);
        let d = self.damping;
        let fa = activation * fal;
        if force < -d {
            force / d
        } else if force < fa {
            let c = kv * (force - fa) / d;
            let b = -kv * (force / kv + fa + d) / d;
            (-b - (b * b - 4.0 * c).sqrt()) / 2.0
        } else {
            let c = -(slope_k * kv / (d * (kv + 1.0))) * (force - fa);
            let b = -(force / d - fmax * fa / d - slope_k * kv / (kv + 1.0));
            (-b + (b * b - 4.0 * c).sqrt()) / 2.0
        }
    }
}

/// `ActivationFiberLengthMuscle_Deprecated`'s generic force-velocity factor of a normalised
/// shortening velocity v (fibre shortening speed over v_max l_opt):
/// `f_V = 1.8 - 1.8 / (1 + exp((0.04 - v) / 0.18))` (-). OpenSim's static optimisation takes v
/// as `-cos(alpha_opt) dl_m/dt / (v_max l_opt)` for the deprecated muscles.
pub fn generic_force_velocity(shortening_velocity: f64) -> f64 {
    1.8 - 1.8 / (1.0 + ((0.04 - shortening_velocity) / 0.18).exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The value with slopes is the value as written before, bit for bit, and its slopes are
    /// the central differences' on both sides of the switch and below -d.
    #[test]
    fn schutte_slopes_are_the_derivatives_and_the_value_unchanged() {
        let s = SchutteForceVelocity { damping: 0.1 };
        let mut checked = 0;
        for a in [0.0, 0.01, 0.3, 0.77, 1.0] {
            for fal in [0.2, 0.9, 1.0] {
                for k in -40..=60 {
                    let f = k as f64 * 0.0317;
                    let [v, by_force, by_active] = s.velocity_and_slopes(a, fal, f);
                    assert_eq!(
                        v.to_bits(),
                        s.velocity_as_before(a, fal, f).to_bits(),
                        "a {a} fal {fal} f {f}"
                    );
                    let h = 1e-7;
                    let fa = a * fal;
                    if (f - fa).abs() < 2.0 * h || (f + 0.1).abs() < 2.0 * h {
                        continue; // across a switch
                    }
                    let by_f = (s.velocity(a, fal, f + h) - s.velocity(a, fal, f - h)) / (2.0 * h);
                    // d/d(fa) through fal at a = 1 scale: fa = a fal, vary fal with a = 1
                    let by_fa = (s.velocity(1.0, fa + h, f) - s.velocity(1.0, fa - h, f)) / (2.0 * h);
                    assert!(
                        (by_force - by_f).abs() <= 1e-6 * by_f.abs().max(1.0),
                        "a {a} f {f}: {by_force} vs {by_f}"
                    );
                    assert!(
                        (by_active - by_fa).abs() <= 1e-6 * by_fa.abs().max(1.0),
                        "a {a} f {f}: {by_active} vs {by_fa}"
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000, "{checked}");
    }

    /// Each side's relation is the velocity, bit for bit, on its own side of F = a f_AL (and
    /// below -d), both are zero at the switch, and each is continued smoothly across it (its
    /// one-sided slopes there the same to 1e-3), with different slopes: the kink the
    /// integrators' crossing location removes.
    #[test]
    fn each_side_of_zero_velocity_is_one_smooth_formula_continued_across_the_kink() {
        let s = SchutteForceVelocity { damping: 0.1 };
        for a in [0.01, 0.3, 0.77, 1.0] {
            for fal in [0.2, 0.9, 1.0] {
                let fa = a * fal;
                for k in -40..=60 {
                    let f = k as f64 * 0.0317;
                    let own = f >= fa;
                    assert_eq!(
                        s.velocity_on_side(a, fal, f, own).to_bits(),
                        s.velocity(a, fal, f).to_bits(),
                        "a {a} fal {fal} f {f}"
                    );
                }
                let h = 1e-4 * fa;
                let mut slopes = [0.0; 2];
                for (i, side) in [false, true].into_iter().enumerate() {
                    let v = |f: f64| s.velocity_on_side(a, fal, f, side);
                    assert_eq!(v(fa), 0.0, "a {a} fal {fal} side {side}");
                    let (left, right) = ((v(fa) - v(fa - h)) / h, (v(fa + h) - v(fa)) / h);
                    assert!(
                        (left - right).abs() < 1e-3 * left.abs(),
                        "a {a} side {side}: {left} vs {right}"
                    );
                    slopes[i] = 0.5 * (left + right);
                }
                assert!(
                    (slopes[0] - slopes[1]).abs() > 0.1 * slopes[0].abs(),
                    "no kink at a {a} fal {fal}: {slopes:?}"
                );
            }
        }
    }

    #[test]
    fn isometric_at_the_active_force_and_increasing_in_force() {
        let t = ThelenDeprecatedForceVelocity {
            af: 0.3,
            flen: 1.8,
            damping: 0.05,
        };
        let s = SchutteForceVelocity { damping: 0.1 };
        for a in [0.0, 0.05, 0.6, 1.0] {
            assert!(t.velocity(a, 0.8, a.max(1e-6) * 0.8).abs() < 1e-15);
            assert!(s.velocity(a, 0.8, a * 0.8).abs() < 1e-12);
            let mut last = (f64::NEG_INFINITY, f64::NEG_INFINITY);
            for k in -30..=40 {
                let f = k as f64 * 0.05;
                let v = (t.velocity(a, 0.8, f), s.velocity(a, 0.8, f));
                assert!(v.0 > last.0 && v.1 > last.1, "a {a} f {f}: {v:?} after {last:?}");
                last = v;
            }
        }
        assert!(generic_force_velocity(0.0) > 0.999 && generic_force_velocity(1.0) < 0.01);
    }
}
