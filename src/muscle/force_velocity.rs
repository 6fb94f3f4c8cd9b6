//! Force-velocity relations of the contractile element (CE).

use std::fmt;

/// The CE force-velocity relation, in both directions.
///
/// `relative_force` F_r is the CE force over the isometric force of the current active state
/// (A_r Fmax); `velocity` is dl_ce/dt (m/s), lengthening positive. Both functions must be
/// strictly increasing, defined for every real argument and continuously differentiable
/// (a kink "gave major problems" in the paper).
pub trait ForceVelocity: Send + Sync + fmt::Debug {
    /// CE velocity (m/s) at relative force `relative_force`.
    fn velocity(&self, relative_force: f64) -> f64;
    /// d velocity / d relative force (m/s).
    fn velocity_slope(&self, relative_force: f64) -> f64;
    /// Relative force at CE velocity `velocity` (m/s): the inverse of [`ForceVelocity::velocity`].
    fn relative_force(&self, velocity: f64) -> f64;
    /// Velocity (m/s) and its slope (m/s) at `relative_force` together; by default
    /// [`ForceVelocity::velocity`] and [`ForceVelocity::velocity_slope`].
    fn velocity_and_slope(&self, relative_force: f64) -> (f64, f64) {
        (self.velocity(relative_force), self.velocity_slope(relative_force))
    }
    /// velocity(relative_force + change) - velocity(relative_force) (m/s), given
    /// `velocity` = velocity(relative_force); by default by subtraction, a curve may give it
    /// without the cancellation.
    fn velocity_difference(&self, relative_force: f64, velocity: f64, change: f64) -> f64 {
        self.velocity(relative_force + change) - velocity
    }
    /// [`ForceVelocity::velocity_difference`] at every change of `changes` into `out` (m/s):
    /// the quadrature's points in one call. By default one by one; a curve may vectorise them.
    fn velocity_differences(&self, relative_force: f64, velocity: f64, changes: &[f64], out: &mut [f64]) {
        for (difference, &change) in out.iter_mut().zip(changes) {
            *difference = self.velocity_difference(relative_force, velocity, change);
        }
    }
    /// The two relative forces at which the curve may change its formula: between and beyond
    /// them it is analytic (infinite for fewer changes). None, the default: not known (the
    /// quadrature of the CE/SE relaxation is then not used).
    fn pieces(&self) -> Option<[f64; 2]> {
        None
    }
}

/// The paper's smooth curve `v = P4 (tan(F_r / P2 - P1) - P3)` (Table 1 as reconstructed).
///
/// P3 = tan(1/P2 - P1) puts F_r = 1 at v = 0; P4 = MV_max / (P3 + tan P1) puts F_r = 0 at
/// v = -MV_max. Outside F_r in [0, F_hi] (F_hi is where the tangent's argument reaches 1.3 rad,
/// F_r ~ 2.54, a lengthening speed of ~4.7 MV_max) the curve is continued by its tangent line,
/// so it is defined and C1 for every force: a slack series elastic element (F < 0) or a trial
/// step of an integrator can never wrap the tangent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentForceVelocity {
    /// Shape parameter P1 (rad).
    pub p1: f64,
    /// Shape parameter P2 (-).
    pub p2: f64,
    /// Derived P3 = tan(1/P2 - P1).
    pub p3: f64,
    /// Derived P4 = MV_max / (P3 + tan P1) (m/s).
    pub p4: f64,
    /// The tangent's ends, derived once (each was two `tan` calls in every `relative_force`):
    /// the velocities at F_r = 0 and F_hi (m/s) and the slopes there (m/s), the bits of
    /// `v_inner` and `slope_inner` at those forces.
    ends: [f64; 4],
}

/// Largest argument of the tangent before the linear continuation (rad).
const TANGENT_ARGUMENT_MAX: f64 = 1.3;

impl TangentForceVelocity {
    /// The paper's P1 = 0.54, P2 = 1.38 with maximal shortening velocity `mv_max` (m/s).
    pub fn happee1994(mv_max: f64) -> Self {
        Self::new(0.54, 1.38, mv_max)
    }

    /// The curve with shape parameters P1, P2 and maximal shortening velocity `mv_max` (m/s).
    pub fn new(p1: f64, p2: f64, mv_max: f64) -> Self {
        let p3 = (1.0 / p2 - p1).tan();
        let p4 = mv_max / (p3 + p1.tan());
        let mut curve = Self {
            p1,
            p2,
            p3,
            p4,
            ends: [0.0; 4],
        };
        let high = curve.force_high();
        curve.ends = [
            curve.v_inner(0.0),
            curve.v_inner(high),
            curve.slope_inner(0.0),
            curve.slope_inner(high),
        ];
        curve
    }

    fn force_high(&self) -> f64 {
        self.p2 * (TANGENT_ARGUMENT_MAX + self.p1)
    }

    fn v_inner(&self, fr: f64) -> f64 {
        self.p4 * ((fr / self.p2 - self.p1).tan() - self.p3)
    }

    fn slope_inner(&self, fr: f64) -> f64 {
        let c = (fr / self.p2 - self.p1).cos();
        self.p4 / (self.p2 * c * c)
    }
}

impl ForceVelocity for TangentForceVelocity {
    fn velocity(&self, fr: f64) -> f64 {
        let hi = self.force_high();
        if fr < 0.0 {
            self.v_inner(0.0) + self.slope_inner(0.0) * fr
        } else if fr > hi {
            self.v_inner(hi) + self.slope_inner(hi) * (fr - hi)
        } else {
            self.v_inner(fr)
        }
    }

    fn velocity_slope(&self, fr: f64) -> f64 {
        self.slope_inner(fr.clamp(0.0, self.force_high()))
    }

    fn velocity_and_slope(&self, fr: f64) -> (f64, f64) {
        if fr < 0.0 || fr > self.force_high() {
            return (self.velocity(fr), self.velocity_slope(fr));
        }
        // one tangent for both: d tan(x) / dx = 1 + tan^2 x
        let tan = (fr / self.p2 - self.p1).tan();
        (self.p4 * (tan - self.p3), self.p4 / self.p2 * (1.0 + tan * tan))
    }

    /// On the tangent, tan(x + h) - tan x = (1 + tan^2 x) tan h / (1 - tan x tan h), with
    /// tan x = v / P4 + P3 from the velocity: one tangent, no cancellation.
    fn velocity_difference(&self, fr: f64, velocity: f64, change: f64) -> f64 {
        let inside = |f: f64| (0.0..=self.force_high()).contains(&f);
        if inside(fr) && inside(fr + change) {
            let t = velocity / self.p4 + self.p3;
            let th = (change / self.p2).tan();
            self.p4 * (1.0 + t * t) * th / (1.0 - t * th)
        } else {
            self.velocity(fr + change) - velocity
        }
    }

    /// All on the tangent: the addition formula through a polynomial tangent (`tan_lanes`)
    /// that the compiler vectorises; else one by one.
    fn velocity_differences(&self, fr: f64, velocity: f64, changes: &[f64], out: &mut [f64]) {
        let inside = |f: f64| (0.0..=self.force_high()).contains(&f);
        if inside(fr) && changes.iter().all(|&c| inside(fr + c)) {
            let t = velocity / self.p4 + self.p3;
            let (scale, inverse) = (self.p4 * (1.0 + t * t), 1.0 / self.p2);
            for (difference, &change) in out.iter_mut().zip(changes) {
                let th = tan_lanes(change * inverse);
                *difference = scale * th / (1.0 - t * th);
            }
        } else {
            for (difference, &change) in out.iter_mut().zip(changes) {
                *difference = self.velocity_difference(fr, velocity, change);
            }
        }
    }

    /// The tangent between F_r = 0 and F_hi, lines beyond.
    fn pieces(&self) -> Option<[f64; 2]> {
        Some([0.0, self.force_high()])
    }

    fn relative_force(&self, v: f64) -> f64 {
        let [v0, vhi, slope0, slope_hi] = self.ends;
        if v < v0 {
            (v - v0) / slope0
        } else if v > vhi {
            self.force_high() + (v - vhi) / slope_hi
        } else {
            self.p2 * ((v / self.p4 + self.p3).atan() + self.p1)
        }
    }
}

/// tan x for |x| <= 100 without a call, so that a loop over points vectorises: Cody and
/// Waite's reduction x = n pi/2 + f (pi/2 in two parts) and their rational approximation on
/// |f| <= pi/4 (Software Manual for the Elementary Functions, 1980), -1 / tan f for odd n.
/// Within a few ulp of libm's (tests below).
#[inline(always)]
#[allow(clippy::excessive_precision)] // the published digits, rounded by the compiler
pub(crate) fn tan_lanes(x: f64) -> f64 {
    const C1: f64 = 1.570_800_781_25;
    const C2: f64 = -4.454_455_103_380_768_678_3e-6;
    const P1: f64 = -0.133_383_500_064_219_606_81;
    const P2: f64 = 0.342_488_782_358_905_899_60e-2;
    const P3: f64 = -0.178_617_073_422_544_267_11e-4;
    const Q1: f64 = -0.466_716_833_397_552_942_40;
    const Q2: f64 = 0.256_638_322_894_401_128_64e-1;
    const Q3: f64 = -0.311_815_319_070_100_273_07e-3;
    const Q4: f64 = 0.498_194_339_937_865_122_70e-6;
    // 1.5 2^52: adding it rounds to an integer, its parity in the lowest bit
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let t = x * std::f64::consts::FRAC_2_PI + ROUND;
    let n = t - ROUND;
    let f = (x - n * C1) - n * C2;
    let g = f * f;
    let numerator = ((P3 * g + P2) * g + P1) * g * f + f;
    let denominator = (((Q4 * g + Q3) * g + Q2) * g + Q1) * g + 1.0;
    if t.to_bits() & 1 == 1 {
        -denominator / numerator
    } else {
        numerator / denominator
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_vectorised_tangent_is_within_a_few_ulp_of_libm() {
        let mut worst: f64 = 0.0;
        for i in -200_000..=200_000 {
            let x = i as f64 * 1e-5 + 1e-11 * (i % 13) as f64;
            for x in [x, x * 1e-6] {
                let exact = x.tan();
                worst = worst.max((tan_lanes(x) - exact).abs() / exact.abs().max(f64::MIN_POSITIVE));
            }
        }
        assert!(worst <= 4.0 * f64::EPSILON, "{worst:e}");
        let fv = TangentForceVelocity::happee1994(1.0);
        let (changes, mut out) = ([-0.4, -1e-9, 0.0, 1e-12, 0.3, 1.2], [0.0; 6]);
        let v = fv.velocity(0.8);
        fv.velocity_differences(0.8, v, &changes, &mut out);
        for (&c, &d) in changes.iter().zip(&out) {
            let one = fv.velocity_difference(0.8, v, c);
            assert!((d - one).abs() <= 1e-14 * one.abs(), "{c}: {d} vs {one}");
        }
    }

    /// The ends kept by `new` are the tangent's at F_r = 0 and F_hi, so `relative_force` is the
    /// function it was when it computed them on every call, bit for bit.
    #[test]
    fn the_kept_ends_are_the_tangents_bit_for_bit() {
        for fv in [
            TangentForceVelocity::happee1994(1.0),
            TangentForceVelocity::new(0.3, 1.6, 0.42),
        ] {
            let high = fv.force_high();
            assert_eq!(
                fv.ends.map(f64::to_bits),
                [
                    fv.v_inner(0.0),
                    fv.v_inner(high),
                    fv.slope_inner(0.0),
                    fv.slope_inner(high)
                ]
                .map(f64::to_bits)
            );
            for i in -300..900 {
                let v = i as f64 * 0.0123 - 2.0;
                let (v0, vhi) = (fv.v_inner(0.0), fv.v_inner(high));
                let recomputed = if v < v0 {
                    (v - v0) / fv.slope_inner(0.0)
                } else if v > vhi {
                    high + (v - vhi) / fv.slope_inner(high)
                } else {
                    fv.p2 * ((v / fv.p4 + fv.p3).atan() + fv.p1)
                };
                assert_eq!(fv.relative_force(v).to_bits(), recomputed.to_bits(), "v {v}");
            }
        }
    }

    #[test]
    fn isometric_at_unit_force_and_maximal_shortening_at_zero_force() {
        let fv = TangentForceVelocity::happee1994(1.0);
        assert!(fv.velocity(1.0).abs() < 1e-14);
        assert!((fv.velocity(0.0) + 1.0).abs() < 1e-14);
        assert!((fv.relative_force(0.0) - 1.0).abs() < 1e-14);
    }

    #[test]
    fn inverse_round_trips_and_the_curve_is_c1_everywhere() {
        let fv = TangentForceVelocity::happee1994(1.0);
        for i in -200..400 {
            let fr = i as f64 * 0.01;
            let v = fv.velocity(fr);
            assert!((fv.relative_force(v) - fr).abs() < 1e-12, "fr {fr}");
            let h = 1e-6;
            let numeric = (fv.velocity(fr + h) - fv.velocity(fr - h)) / (2.0 * h);
            assert!(
                (numeric - fv.velocity_slope(fr)).abs() < 1e-5 * numeric.abs().max(1.0),
                "fr {fr}"
            );
            assert!(fv.velocity_slope(fr) > 0.0);
            let (v2, slope2) = fv.velocity_and_slope(fr);
            for change in [-0.3, -1e-9, 1e-12, 0.01] {
                let by_subtraction = fv.velocity(fr + change) - v;
                let difference = fv.velocity_difference(fr, v, change);
                assert!(
                    (difference - by_subtraction).abs() <= 1e-14 + 1e-12 * by_subtraction.abs(),
                    "fr {fr} change {change}: {difference} vs {by_subtraction}"
                );
            }
            assert!((v2 - v).abs() <= 1e-14 && (slope2 - fv.velocity_slope(fr)).abs() <= 1e-13 * slope2);
        }
    }
}
