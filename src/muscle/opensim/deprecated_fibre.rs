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
    /// The fibre velocity (m/s) of a fibre at 90 degrees whose tendon pulls: OpenSim's
    /// stiff-tendon estimate from the lengthening speed `speed` (m/s), the cosine `cos` of the
    /// pennation at the estimated fibre length, activation `a` and `lopt` (m).
    fn upright_fiber_velocity(&self, speed: f64, cos: f64, a: f64, lopt: f64) -> f64;
    /// True when the tendon carries no force shorter than its slack length (Schutte); the
    /// deprecated Thelen tendon pulls a little at any length.
    fn slack_tendon(&self) -> bool;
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
    fn upright_fiber_velocity(&self, speed: f64, cos: f64, _a: f64, _lopt: f64) -> f64 {
        speed * cos
    }
    fn slack_tendon(&self) -> bool {
        true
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
        deprecated_pennation_angle(fiber_length, self.optimal_fiber_length, self.pennation_angle_at_optimal).cos()
    }

    /// (cos(alpha), normalised tendon force) at `length` and `fiber_length` (m).
    fn tendon_state(&self, length: f64, fiber_length: f64) -> (f64, f64) {
        let lopt = self.optimal_fiber_length;
        let cos = self.cos(fiber_length);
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

impl<C: DeprecatedCurves> FibreTendon for DeprecatedFibre<C> {
    fn max_isometric_force(&self) -> f64 {
        self.max_isometric_force
    }

    fn fiber_velocity(&self, activation: f64, length: f64, fiber_length: f64) -> f64 {
        let lopt = self.optimal_fiber_length;
        let (cos, fse) = self.tendon_state(length, fiber_length);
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
        self.curves
            .fiber_velocity(activation, self.curves.active(l), force, lopt)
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
