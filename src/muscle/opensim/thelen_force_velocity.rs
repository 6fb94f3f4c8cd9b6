//! `Thelen2003Muscle`'s force-velocity relation (Thelen 2003, eqs. 6 and 7), continued linearly
//! below zero force and above `fv_linear_extrap_threshold` F_len a f_AL, in both directions:
//! the fibre velocity of an active fibre force, and (for static optimisation) the force of a
//! fibre velocity.

/// With F = a f_AL f_V the active fibre force (normalised by F_max), `a f_AL` its isometric
/// value and c = 0.25 + 0.75 a, the normalised fibre velocity (l_opt v_max / s) is
/// `v = c (F - a f_AL) / b` with `b = a f_AL + F / A_f` while shortening (F <= a f_AL) and
/// `b = (2 + 2 / A_f)(a f_AL F_len - F) / (F_len - 1)` while lengthening.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThelenForceVelocity {
    /// Shape factor A_f (-), `Af`.
    pub af: f64,
    /// Largest normalised lengthening force F_len (-), `Flen`, > 1.
    pub flen: f64,
    /// Fraction of F_len a f_AL where the linear continuation begins (-),
    /// `fv_linear_extrap_threshold`, in (1 / F_len, 1).
    pub threshold: f64,
}

impl ThelenForceVelocity {
    fn lengthening_factor(&self) -> f64 {
        (2.0 + 2.0 / self.af) / (self.flen - 1.0)
    }

    /// v and dv/dF on the curve proper at force `force`, isometric force `iso` = a f_AL.
    fn curve(&self, c: f64, iso: f64, force: f64) -> (f64, f64) {
        let (b, db) = if force <= iso {
            (iso + force / self.af, 1.0 / self.af)
        } else {
            let k = self.lengthening_factor();
            (k * (iso * self.flen - force), -k)
        };
        let v = c * (force - iso) / b;
        (v, c / b - v / b * db)
    }

    /// The ends of the curve proper: the force where each linear continuation begins (-).
    fn ends(&self, iso: f64) -> [f64; 2] {
        [0.0, self.threshold * self.flen * iso]
    }

    /// Normalised fibre velocity (l_opt v_max / s) and its derivative by the normalised active
    /// force, at activation `activation` (-), active force-length factor `fal` (-) and
    /// normalised active fibre force `force` = a f_AL f_V (-).
    pub fn velocity(&self, activation: f64, fal: f64, force: f64) -> (f64, f64) {
        let c = 0.25 + 0.75 * activation;
        let iso = activation * fal;
        let [lo, hi] = self.ends(iso);
        if force > lo && force < hi {
            self.curve(c, iso, force)
        } else {
            let end = if force <= lo { lo } else { hi };
            let (v0, slope) = self.curve(c, iso, end);
            (v0 + slope * (force - end), slope)
        }
    }

    /// The force-velocity factor f_V (-) of normalised fibre velocity `velocity` (l_opt v_max /
    /// s) at activation `activation` and active force-length factor `fal`: the inverse of
    /// [`ThelenForceVelocity::velocity`], in closed form on each piece, never below 0 (as
    /// OpenSim's `calcfvInv`).
    pub fn factor(&self, activation: f64, fal: f64, velocity: f64) -> f64 {
        let c = 0.25 + 0.75 * activation;
        let iso = activation * fal;
        let [lo, hi] = self.ends(iso);
        let (v_lo, v_hi) = (self.curve(c, iso, lo).0, self.curve(c, iso, hi).0);
        let force = if velocity <= v_lo || velocity >= v_hi {
            let end = if velocity <= v_lo { lo } else { hi };
            let (v0, slope) = self.curve(c, iso, end);
            end + (velocity - v0) / slope
        } else if velocity <= 0.0 {
            // v (iso + F / A_f) = c (F - iso)
            iso * (velocity + c) / (c - velocity / self.af)
        } else {
            // v k (iso F_len - F) = c (F - iso)
            let k = self.lengthening_factor();
            iso * (c + velocity * k * self.flen) / (c + velocity * k)
        };
        (force / iso).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fv() -> ThelenForceVelocity {
        ThelenForceVelocity {
            af: 0.25,
            flen: 1.4,
            threshold: 0.95,
        }
    }

    #[test]
    fn isometric_at_unit_factor_and_the_inverse_round_trips_on_every_piece() {
        let c = fv();
        for a in [0.01, 0.3, 1.0] {
            for fal in [0.2, 1.0] {
                assert!(c.velocity(a, fal, a * fal).0.abs() < 1e-15);
                for k in -40..=60 {
                    let f = a * fal * k as f64 * 0.05;
                    let (v, slope) = c.velocity(a, fal, f);
                    assert!(slope > 0.0);
                    let back = c.factor(a, fal, v) * a * fal;
                    assert!((back - f.max(0.0)).abs() < 1e-12, "a {a} fal {fal} f {f}: {back}");
                    let h = 1e-7;
                    let fd = (c.velocity(a, fal, f + h).0 - c.velocity(a, fal, f - h).0) / (2.0 * h);
                    // the curve has kinks (isometric point, ends): compare away from them
                    if (f - a * fal).abs() > 1e-5 && (f - 0.95 * 1.4 * a * fal).abs() > 1e-5 && f.abs() > 1e-5 {
                        assert!((fd - slope).abs() < 1e-5 * slope, "a {a} f {f}: {fd} vs {slope}");
                    }
                }
            }
        }
        // maximal shortening: zero force at v = -(0.25 + 0.75 a)
        assert_eq!(c.factor(1.0, 1.0, -1.0), 0.0);
    }
}
