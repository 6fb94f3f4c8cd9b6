//! The fibre and tendon of OpenSim's deprecated muscles (`ActivationFiberLengthMuscle_Deprecated`
//! and its `Thelen2003Muscle_Deprecated` and `Schutte1993Muscle_Deprecated`): normalised by
//! l_opt and F_max, pennation asin(l_opt sin(alpha_opt) / l_ce), a velocity-dependent fibre
//! force `f_T / cos(alpha) - f_PE` turned into a fibre velocity by each class's relation, and
//! OpenSim's static-optimisation force: the isometric force at full activation (compliant
//! tendon, passive force included) times the generic force-velocity factor.

use std::fmt;

use super::{
    deprecated_pennation_angle, generic_force_velocity, FibreTendon, SchutteForceVelocity, ThelenActiveForceLength,
    ThelenDeprecatedForceVelocity, ThelenDeprecatedPassiveForceLength, ThelenDeprecatedTendon,
};
use crate::muscle::Musculotendon;
use crate::skeleton::Function;

/// OpenSim's `ROUNDOFF_ERROR`: a cosine within this of zero is a fibre at 90 degrees.
const ROUNDOFF: f64 = 2e-13;

/// What distinguishes the deprecated classes: their normalised curves and velocity relation.
pub trait DeprecatedCurves: Send + Sync + fmt::Debug + Clone + 'static {
    /// Normalised tendon force at tendon strain `strain` (-).
    fn tendon(&self, strain: f64) -> f64;
    /// Normalised active force-length factor at normalised fibre length `l` (-), >= 0.
    fn active(&self, l: f64) -> f64;
    /// Normalised passive fibre force at `l` (-), at zero velocity.
    fn passive(&self, l: f64) -> f64;
    /// Fibre velocity dl_ce/dt (m/s) of activation `a`, active factor `fal` and
    /// velocity-dependent force `force` (-), for optimal fibre length `lopt` (m).
    fn fiber_velocity(&self, a: f64, fal: f64, force: f64, lopt: f64) -> f64;
    /// [`DeprecatedCurves::fiber_velocity`] on one side of zero velocity, the lengthening
    /// (`lengthening` true) or the shortening relation continued across it (m/s), where the
    /// relation switches formula there; by default the velocity itself.
    fn fiber_velocity_on_side(&self, a: f64, fal: f64, force: f64, lopt: f64, lengthening: bool) -> f64 {
        let _ = lengthening;
        self.fiber_velocity(a, fal, force, lopt)
    }
    /// Whether [`DeprecatedCurves::fiber_velocity_on_side`] continues two formulas across
    /// zero velocity (false, the default).
    fn velocity_has_sides(&self) -> bool {
        false
    }
    /// The fibre velocity (m/s) of a fibre at 90 degrees whose tendon pulls: OpenSim's
    /// stiff-tendon estimate from the lengthening speed `speed` (m/s), the cosine `cos` of the
    /// pennation at the estimated fibre length, activation `a` and `lopt` (m).
    fn upright_fiber_velocity(&self, speed: f64, cos: f64, a: f64, lopt: f64) -> f64;
    /// True when the tendon carries no force shorter than its slack length (Schutte); the
    /// deprecated Thelen tendon pulls a little at any length.
    fn slack_tendon(&self) -> bool;

    /// The curves with their slopes, where the class gives them analytically (the same bits
    /// as the values above): what the active-state search's sensitivity needs. None (the
    /// default): the search takes no slope (the secant, as before).
    fn with_slopes(&self) -> Option<&dyn CurveSlopes> {
        None
    }
}

/// The deprecated curves with their analytic slopes; each value is the bits of the
/// [`DeprecatedCurves`] method of the same name.
pub trait CurveSlopes {
    /// [`DeprecatedCurves::tendon`] and its derivative by the strain.
    fn tendon_and_slope(&self, strain: f64) -> (f64, f64);
    /// [`DeprecatedCurves::active`] and its derivative by the normalised length.
    fn active_and_slope(&self, l: f64) -> (f64, f64);
    /// [`DeprecatedCurves::passive`] and its derivative by the normalised length.
    fn passive_and_slope(&self, l: f64) -> (f64, f64);
    /// [`DeprecatedCurves::fiber_velocity`] with its derivatives by the force and by the
    /// active force a f_AL: [v (m/s), dv/dF (m/s), dv/d(a f_AL) (m/s)].
    fn fiber_velocity_and_slopes(&self, a: f64, fal: f64, force: f64, lopt: f64) -> [f64; 3];
}

/// `Thelen2003Muscle_Deprecated`'s curves.
#[derive(Debug, Clone, PartialEq)]
pub struct ThelenDeprecatedCurves {
    /// Tendon.
    pub tendon: ThelenDeprecatedTendon,
    /// Active force-length curve.
    pub active: ThelenActiveForceLength,
    /// Passive force-length curve.
    pub passive: ThelenDeprecatedPassiveForceLength,
    /// Force-velocity relation.
    pub force_velocity: ThelenDeprecatedForceVelocity,
    /// `Vmax`, the maximum velocity at full activation (l_opt/s).
    pub vmax: f64,
    /// `Vmax0`, at zero activation (l_opt/s).
    pub vmax0: f64,
}

impl ThelenDeprecatedCurves {
    /// The activation-scaled maximum velocity (m/s).
    fn max_velocity(&self, a: f64, lopt: f64) -> f64 {
        let v = if a < 1.0 {
            self.vmax0 + a * (self.vmax - self.vmax0)
        } else {
            self.vmax
        };
        v * lopt
    }
}

impl DeprecatedCurves for ThelenDeprecatedCurves {
    fn tendon(&self, strain: f64) -> f64 {
        self.tendon.value(strain)
    }
    fn active(&self, l: f64) -> f64 {
        self.active.value(l)
    }
    fn passive(&self, l: f64) -> f64 {
        self.passive.value(l)
    }
    fn fiber_velocity(&self, a: f64, fal: f64, force: f64, lopt: f64) -> f64 {
        self.force_velocity.velocity(a, fal, force) * self.max_velocity(a, lopt)
    }
    fn upright_fiber_velocity(&self, speed: f64, cos: f64, _a: f64, _lopt: f64) -> f64 {
        speed / cos
    }
    fn slack_tendon(&self) -> bool {
        false
    }
}

/// `Schutte1993Muscle_Deprecated`'s curves: functions of OpenSim's file (SimmSplines) or the
/// exponential passive curve.
#[derive(Debug, Clone, PartialEq)]
pub struct SchutteCurves {
    /// Normalised tendon force against tendon strain.
    pub tendon: Function,
    /// Normalised active force against normalised fibre length (held >= 0).
    pub active: Function,
    /// Normalised passive force against normalised fibre length; `None`: exp(8 (l - 1)) / exp(4).
    pub passive: Option<Function>,
    /// Force-velocity relation (with the damping).
    pub force_velocity: SchutteForceVelocity,
    /// The time unit of the normalised velocity, `time_scale` (s).
    pub time_scale: f64,
}

impl DeprecatedCurves for SchutteCurves {
    fn tendon(&self, strain: f64) -> f64 {
        if strain < 0.0 {
            0.0
        } else {
            self.tendon.value(strain)
        }
    }
    fn active(&self, l: f64) -> f64 {
        self.active.value(l).max(0.0)
    }
    fn passive(&self, l: f64) -> f64 {
        match &self.passive {
            Some(f) => f.value(l),
            None => (8.0 * (l - 1.0)).exp() / 4f64.exp(),
        }
    }
    fn fiber_velocity(&self, a: f64, fal: f64, force: f64, lopt: f64) -> f64 {
        self.force_velocity.velocity(a, fal, force.max(0.0)) * lopt / self.time_scale
    }
    fn velocity_has_sides(&self) -> bool {
        true
    }
    fn fiber_velocity_on_side(&self, a: f64, fal: f64, force: f64, lopt: f64, lengthening: bool) -> f64 {
        self.force_velocity
            .velocity_on_side(a, fal, force.max(0.0), lengthening)
            * lopt
            / self.time_scale
    }
    fn upright_fiber_velocity(&self, speed: f64, cos: f64, _a: f64, _lopt: f64) -> f64 {
        speed * cos
    }
    fn slack_tendon(&self) -> bool {
        true
    }
    fn with_slopes(&self) -> Option<&dyn CurveSlopes> {
        Some(self)
    }
}

impl CurveSlopes for SchutteCurves {
    fn tendon_and_slope(&self, strain: f64) -> (f64, f64) {
        if strain < 0.0 {
            (0.0, 0.0)
        } else {
            let (v, d, _) = self.tendon.evaluate(strain);
            (v, d)
        }
    }
    fn active_and_slope(&self, l: f64) -> (f64, f64) {
        let (v, d, _) = self.active.evaluate(l);
        if v > 0.0 {
            (v, d)
        } else {
            (v.max(0.0), 0.0)
        }
    }
    fn passive_and_slope(&self, l: f64) -> (f64, f64) {
        match &self.passive {
            Some(f) => {
                let (v, d, _) = f.evaluate(l);
                (v, d)
            }
            None => {
                let v = (8.0 * (l - 1.0)).exp() / 4f64.exp();
                (v, 8.0 * v)
            }
        }
    }
    fn fiber_velocity_and_slopes(&self, a: f64, fal: f64, force: f64, lopt: f64) -> [f64; 3] {
        let [v, by_force, by_active] = self.force_velocity.velocity_and_slopes(a, fal, force.max(0.0));
        let by_force = if force > 0.0 { by_force } else { 0.0 };
        let scale = lopt / self.time_scale;
        [v * lopt / self.time_scale, by_force * scale, by_active * scale]
    }
}

/// A deprecated OpenSim fibre and tendon with the curves `C`.
#[derive(Debug, Clone, PartialEq)]
pub struct DeprecatedFibre<C> {
    /// F_max (N).
    pub max_isometric_force: f64,
    /// l_opt (m).
    pub optimal_fiber_length: f64,
    /// l_s (m).
    pub tendon_slack_length: f64,
    /// alpha_opt (rad).
    pub pennation_angle_at_optimal: f64,
    /// `Muscle`'s v_max (l_opt/s), used by the static-optimisation force only.
    pub max_contraction_velocity: f64,
    /// The class's curves.
    pub curves: C,
    /// [min_control, max_control] (-).
    pub controls: [f64; 2],
}

impl<C: DeprecatedCurves> DeprecatedFibre<C> {
    /// The muscle's width l_opt sin(alpha_opt) (m): the shortest fibre.
    fn width(&self) -> f64 {
        self.optimal_fiber_length * self.pennation_angle_at_optimal.sin()
    }

    fn cos(&self, fiber_length: f64) -> f64 {
        self.pennation(fiber_length).1
    }

    /// (cos(alpha), normalised tendon force) at `length` and `fiber_length` (m).
    fn tendon_state(&self, length: f64, fiber_length: f64) -> (f64, f64) {
        self.tendon_state_at(length, fiber_length, self.cos(fiber_length))
    }

    /// [`DeprecatedFibre::tendon_state`] with cos(alpha) = `cos` given: inlined with a literal
    /// 1 (no pennation), the products and quotients by it fold away, the same bits.
    #[inline(always)]
    fn tendon_state_at(&self, length: f64, fiber_length: f64, cos: f64) -> (f64, f64) {
        let lopt = self.optimal_fiber_length;
        let tendon = length / lopt - fiber_length / lopt * cos;
        let rest = self.tendon_slack_length / lopt;
        (cos, self.curves.tendon((tendon - rest) / rest))
    }

    /// Tendon force minus fibre force along the tendon at zero velocity (N).
    fn isometric_residual(&self, a: f64, length: f64, lce: f64) -> f64 {
        let (cos, fse) = self.tendon_state(length, lce);
        let l = lce / self.optimal_fiber_length;
        let fibre = a * self.curves.active(l) + self.curves.passive(l).max(0.0);
        (fse - fibre * cos) * self.max_isometric_force
    }
}

impl<C: DeprecatedCurves> DeprecatedFibre<C> {
    /// [`FibreTendon::fiber_velocity`] with cos(alpha) = `cos` given (see
    /// [`DeprecatedFibre::tendon_state_at`]); on the side `side` of zero velocity where given
    /// ([`DeprecatedCurves::fiber_velocity_on_side`]).
    #[inline(always)]
    fn fiber_velocity_at(&self, activation: f64, length: f64, fiber_length: f64, cos: f64, side: Option<bool>) -> f64 {
        let lopt = self.optimal_fiber_length;
        let (cos, fse) = self.tendon_state_at(length, fiber_length, cos);
        let l = fiber_length / lopt;
        if cos.abs() <= ROUNDOFF {
            if fse.abs() <= ROUNDOFF {
                return 0.0;
            }
            // OpenSim's estimate (its normalised length less the slack length in m, as written)
            let h = length / lopt - self.tendon_slack_length;
            let estimate = h.hypot(self.width()) / lopt;
            let new_cos = deprecated_pennation_angle(estimate, 1.0, self.pennation_angle_at_optimal).cos();
            // the lengthening speed is not known here: the fibre is taken still
            return self.curves.upright_fiber_velocity(0.0, new_cos, activation, lopt);
        }
        let force = fse / cos - self.curves.passive(l);
        match side {
            None => self
                .curves
                .fiber_velocity(activation, self.curves.active(l), force, lopt),
            Some(lengthening) => {
                self.curves
                    .fiber_velocity_on_side(activation, self.curves.active(l), force, lopt, lengthening)
            }
        }
    }

    /// The pennation angle alpha (rad) at `fiber_length` (m) and its cosine: without pennation
    /// at the optimum the angle is 0 at every length, cos(0) = 1 exactly, no trigonometry (108
    /// of DAS3's 138 elements).
    fn pennation(&self, fiber_length: f64) -> (f64, f64) {
        if self.pennation_angle_at_optimal == 0.0 {
            return (0.0, 1.0);
        }
        let alpha =
            deprecated_pennation_angle(fiber_length, self.optimal_fiber_length, self.pennation_angle_at_optimal);
        (alpha, alpha.cos())
    }

    /// The tendon's normalised force at `length` and `fiber_length` (m) with the pennation
    /// `alpha` (rad), cos(alpha) = `cos`; its slope by the strain (-), the normalised tendon
    /// length's slope by l_ce (1/m) and d cos(alpha)/dl_ce (1/m; s^2 / (l_ce cos(alpha)),
    /// s = sin(alpha); 0 without pennation or at cos = 0).
    fn tendon_and_slopes(
        &self,
        curves: &dyn CurveSlopes,
        length: f64,
        fiber_length: f64,
        alpha: f64,
        cos: f64,
    ) -> (f64, f64, f64, f64) {
        let lopt = self.optimal_fiber_length;
        let cos_slope = if alpha > 0.0 && cos.abs() > ROUNDOFF {
            let s = alpha.sin();
            s * s / (fiber_length * cos)
        } else {
            0.0
        };
        let tendon = length / lopt - fiber_length / lopt * cos;
        let tendon_slope = -(cos + fiber_length * cos_slope) / lopt;
        let rest = self.tendon_slack_length / lopt;
        let (fse, fse_strain) = curves.tendon_and_slope((tendon - rest) / rest);
        (fse, fse_strain, tendon_slope, cos_slope)
    }

    /// [`FibreTendon::fiber_velocity`] (the same bits) with its derivatives by the fibre
    /// length (1/s) and by the activation (m/s), where the curves give their slopes: the
    /// chain rule through the pennation (d cos(alpha)/dl_ce = s^2 / (l_ce cos(alpha)),
    /// s = l_opt sin(alpha_opt) / l_ce), the tendon's strain, the passive and active curves
    /// and the force-velocity relation.
    fn velocity_sensitivities(&self, activation: f64, length: f64, fiber_length: f64) -> Option<[f64; 3]> {
        let curves = self.curves.with_slopes()?;
        let lopt = self.optimal_fiber_length;
        let (alpha, cos) = self.pennation(fiber_length);
        if cos.abs() <= ROUNDOFF {
            return Some([self.fiber_velocity(activation, length, fiber_length), 0.0, 0.0]);
        }
        let (fse, fse_strain, tendon_slope, cos_slope) =
            self.tendon_and_slopes(curves, length, fiber_length, alpha, cos);
        let fse_slope = fse_strain * tendon_slope / (self.tendon_slack_length / lopt);
        let l = fiber_length / lopt;
        let (passive, passive_slope) = curves.passive_and_slope(l);
        let force = fse / cos - passive;
        let force_slope = fse_slope / cos - fse * cos_slope / (cos * cos) - passive_slope / lopt;
        let (fal, fal_slope) = curves.active_and_slope(l);
        let [v, by_force, by_active] = curves.fiber_velocity_and_slopes(activation, fal, force, lopt);
        Some([
            v,
            by_force * force_slope + by_active * activation * fal_slope / lopt,
            by_active * fal,
        ])
    }

    /// [`FibreTendon::tendon_force`] (the same bits) and its derivative by the fibre length
    /// (N/m), where the curves give their slopes.
    fn tendon_force_and_slope(&self, length: f64, fiber_length: f64) -> Option<(f64, f64)> {
        let curves = self.curves.with_slopes()?;
        let (alpha, cos) = self.pennation(fiber_length);
        let (fse, fse_strain, tendon_slope, _) = self.tendon_and_slopes(curves, length, fiber_length, alpha, cos);
        let rest = self.tendon_slack_length / self.optimal_fiber_length;
        Some((
            self.max_isometric_force * fse,
            self.max_isometric_force * fse_strain * tendon_slope / rest,
        ))
    }
}

impl<C: DeprecatedCurves> FibreTendon for DeprecatedFibre<C> {
    fn fiber_velocity_sensitivities(&self, activation: f64, length: f64, fiber_length: f64) -> Option<[f64; 3]> {
        self.velocity_sensitivities(activation, length, fiber_length)
    }

    fn tendon_force_and_slope(&self, length: f64, fiber_length: f64) -> Option<(f64, f64)> {
        DeprecatedFibre::tendon_force_and_slope(self, length, fiber_length)
    }

    fn max_isometric_force(&self) -> f64 {
        self.max_isometric_force
    }

    fn fiber_velocity(&self, activation: f64, length: f64, fiber_length: f64) -> f64 {
        if self.pennation_angle_at_optimal == 0.0 {
            self.fiber_velocity_at(activation, length, fiber_length, 1.0, None)
        } else {
            self.fiber_velocity_at(activation, length, fiber_length, self.cos(fiber_length), None)
        }
    }

    fn velocity_has_sides(&self) -> bool {
        self.curves.velocity_has_sides()
    }

    fn fiber_velocity_on_side(&self, activation: f64, length: f64, fiber_length: f64, lengthening: bool) -> f64 {
        let side = Some(lengthening);
        if self.pennation_angle_at_optimal == 0.0 {
            self.fiber_velocity_at(activation, length, fiber_length, 1.0, side)
        } else {
            self.fiber_velocity_at(activation, length, fiber_length, self.cos(fiber_length), side)
        }
    }

    fn tendon_force(&self, length: f64, fiber_length: f64) -> f64 {
        self.max_isometric_force * self.tendon_state(length, fiber_length).1
    }

    fn equilibrium_fiber_length(&self, activation: f64, length: f64) -> f64 {
        let w = self.width();
        if length < self.tendon_slack_length {
            return w;
        }
        // from the upright fibre (the tendon takes the whole length) to the slack tendon
        // (Schutte) or to no tendon at all (Thelen's tendon pulls at every length)
        let along_max = if self.curves.slack_tendon() {
            length - self.tendon_slack_length
        } else {
            length
        };
        let (lo, hi) = (w.max(1e-9 * self.optimal_fiber_length), along_max.hypot(w));
        let (r_lo, r_hi) = (
            self.isometric_residual(activation, length, lo),
            self.isometric_residual(activation, length, hi),
        );
        if r_lo <= 0.0 {
            return lo;
        }
        if r_hi >= 0.0 {
            return hi;
        }
        // the residual falls with the fibre length: a bracketed secant on its negative
        super::root_in_bracket(
            |l| -self.isometric_residual(activation, length, l),
            (lo, -r_lo),
            (hi, -r_hi),
        )
    }

    fn static_optimal_force(&self, mt: Musculotendon) -> (f64, f64) {
        if mt.length < self.tendon_slack_length {
            return (0.0, self.width());
        }
        let lce = self.equilibrium_fiber_length(1.0, mt.length);
        let shortening = -self.pennation_angle_at_optimal.cos() * mt.velocity
            / (self.max_contraction_velocity * self.optimal_fiber_length);
        (
            self.tendon_force(mt.length, lce) * generic_force_velocity(shortening),
            lce,
        )
    }

    fn control_range(&self) -> [f64; 2] {
        self.controls
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// DAS3's trap_scap_1 (no pennation) or, with `pennation`, the same at 0.3 rad.
    pub(crate) fn das3_fibre(pennation: f64) -> DeprecatedFibre<SchutteCurves> {
        let spline = |x: &[f64], y: &[f64]| Function::simm_spline(x, y).unwrap();
        DeprecatedFibre {
            max_isometric_force: 118.0,
            optimal_fiber_length: 0.1446,
            tendon_slack_length: 0.003,
            pennation_angle_at_optimal: pennation,
            max_contraction_velocity: 10.0,
            curves: SchutteCurves {
                tendon: spline(
                    &[
                        -10.0, -0.002, -0.001, 0.0, 0.00131, 0.00281, 0.00431, 0.00581, 0.00731, 0.00881, 0.0103,
                        0.0118, 0.0123, 9.2, 9.201, 9.202, 20.0,
                    ],
                    &[
                        0.0, 0.0, 0.0, 0.0, 0.0108, 0.0257, 0.0435, 0.0652, 0.0915, 0.123, 0.161, 0.208, 0.227, 345.0,
                        345.0, 345.0, 345.0,
                    ],
                ),
                active: spline(
                    &[
                        -5.307692, -4.307692, -1.923077, -0.884615, -0.269231, 0.230769, 0.461538, 0.52725, 0.62875,
                        0.71875, 0.86125, 1.045, 1.2175, 1.43875, 1.5, 1.615385, 2.0, 2.961538, 3.692308, 5.461538,
                        9.901902,
                    ],
                    &[
                        0.012188, 0.021899, 0.036466, 0.052493, 0.075312, 0.114158, 0.157859, 0.226667, 0.636667,
                        0.856667, 0.95, 0.993333, 0.77, 0.246667, 0.193821, 0.133252, 0.072683, 0.044417, 0.036341,
                        0.021899, 0.007332,
                    ],
                ),
                passive: Some(spline(
                    &[-5.0, 0.998, 0.999, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.601, 1.602, 5.0],
                    &[0.0, 0.0, 0.0, 0.0, 0.035, 0.12, 0.26, 0.55, 1.17, 2.0, 2.0, 2.0, 2.0],
                )),
                force_velocity: SchutteForceVelocity { damping: 0.1 },
                time_scale: 0.1,
            },
            controls: [0.0, 1.0],
        }
    }

    /// The velocity with its sensitivities is the velocity's bits, its slopes the central
    /// differences' (away from the switches: the tendon's knots, the force-velocity relation's
    /// zero), and the tendon force's slope likewise; with and without pennation.
    #[test]
    fn the_velocity_sensitivities_are_the_derivatives_of_the_velocity() {
        let mut checked = 0;
        for pennation in [0.0, 0.3] {
            let m = das3_fibre(pennation);
            for &strain in &[-0.001, 0.002, 0.006, 0.01, 0.02] {
                for k in 0..200 {
                    let lce = 0.09 + 0.0004 * k as f64 + 1e-7 * (k as f64).sin();
                    let length = lce * m.cos(lce) + m.tendon_slack_length * (1.0 + strain);
                    for a in [0.02, 0.4, 0.999] {
                        let [v, by_lce, by_a] = m.velocity_sensitivities(a, length, lce).unwrap();
                        assert_eq!(v.to_bits(), m.fiber_velocity(a, length, lce).to_bits());
                        let (f, f_slope) = m.tendon_force_and_slope(length, lce).unwrap();
                        assert_eq!(f.to_bits(), m.tendon_force(length, lce).to_bits());
                        let h = 1e-9;
                        let d_lce =
                            (m.fiber_velocity(a, length, lce + h) - m.fiber_velocity(a, length, lce - h)) / (2.0 * h);
                        let d_a =
                            (m.fiber_velocity(a + h, length, lce) - m.fiber_velocity(a - h, length, lce)) / (2.0 * h);
                        let d_f = (m.tendon_force(length, lce + h) - m.tendon_force(length, lce - h)) / (2.0 * h);
                        // a kink within the differences' reach: the one-sided slopes differ
                        let one_sided = (m.fiber_velocity(a, length, lce + h) - v) / h;
                        let other = (v - m.fiber_velocity(a, length, lce - h)) / h;
                        if (one_sided - other).abs() > 1e-4 * one_sided.abs().max(1.0) {
                            continue;
                        }
                        assert!(
                            (by_lce - d_lce).abs() <= 1e-5 * d_lce.abs().max(1.0),
                            "{pennation} {strain} {lce} {a}: {by_lce} vs {d_lce}"
                        );
                        assert!(
                            (by_a - d_a).abs() <= 1e-5 * d_a.abs().max(1.0),
                            "{pennation} {strain} {lce} {a}: {by_a} vs {d_a}"
                        );
                        assert!(
                            (f_slope - d_f).abs() <= 1e-5 * d_f.abs().max(1.0),
                            "{pennation} {strain} {lce}: {f_slope} vs {d_f}"
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 3000, "{checked}");
    }
}
