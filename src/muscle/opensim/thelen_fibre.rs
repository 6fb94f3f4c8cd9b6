//! `Thelen2003Muscle`'s fibre and tendon: Gaussian active and exponential passive force-length
//! curves, the force-velocity relation of Thelen's eqs. 6-7, fixed-width pennation and the
//! exponential-linear tendon; the fibre velocity from the equilibrium
//! `f_T = (a f_AL f_V + f_PE) cos(alpha)` (normalised by F_max), as OpenSim computes it.

use super::{
    FibreTendon, FixedWidthPennation, ThelenActiveForceLength, ThelenForceVelocity, ThelenPassiveForceLength,
    ThelenTendon,
};
use crate::muscle::Musculotendon;

/// The fibre and tendon of a `Thelen2003Muscle`.
#[derive(Debug, Clone, PartialEq)]
pub struct ThelenFibre {
    /// F_max (N).
    pub max_isometric_force: f64,
    /// l_opt (m).
    pub optimal_fiber_length: f64,
    /// l_s (m).
    pub tendon_slack_length: f64,
    /// v_max (l_opt/s).
    pub max_contraction_velocity: f64,
    /// Fixed-width pennation.
    pub pennation: FixedWidthPennation,
    /// Active force-length curve.
    pub active: ThelenActiveForceLength,
    /// Passive force-length curve.
    pub passive: ThelenPassiveForceLength,
    /// Tendon force-strain curve.
    pub tendon: ThelenTendon,
    /// Force-velocity relation.
    pub force_velocity: ThelenForceVelocity,
    /// a_min (-): the activation is held in [a_min, 1].
    pub minimum_activation: f64,
    /// [min_control, max_control] (-).
    pub controls: [f64; 2],
}

impl ThelenFibre {
    /// (cos(alpha), tendon force normalised by F_max) at fibre length `lce` (held at its
    /// minimum) and musculotendon length `length` (m).
    fn tendon_state(&self, length: f64, lce: f64) -> (f64, f64) {
        let lce = self.pennation.clamp(lce);
        let cos = self.pennation.angle(lce).cos();
        let strain = (length - lce * cos) / self.tendon_slack_length - 1.0;
        (cos, self.tendon.value(strain))
    }

    /// Tendon force minus fibre force along the tendon at zero velocity, normalised (-).
    fn isometric_residual(&self, a: f64, length: f64, lce: f64) -> f64 {
        let (cos, fse) = self.tendon_state(length, lce);
        let l = self.pennation.clamp(lce) / self.optimal_fiber_length;
        fse - (a * self.active.value(l) + self.passive.value(l)) * cos
    }
}

impl FibreTendon for ThelenFibre {
    fn max_isometric_force(&self) -> f64 {
        self.max_isometric_force
    }

    fn fiber_velocity(&self, activation: f64, length: f64, fiber_length: f64) -> f64 {
        let a = activation.clamp(self.minimum_activation, 1.0);
        let lce = self.pennation.clamp(fiber_length);
        let (cos, fse) = self.tendon_state(length, lce);
        let l = lce / self.optimal_fiber_length;
        let fal = self.active.value(l);
        let force = fse / cos - self.passive.value(l);
        let (v, _) = self.force_velocity.velocity(a, fal, force);
        // a fibre at its minimum length does not shorten further
        if fiber_length <= self.pennation.minimum_fiber_length() && v <= 0.0 {
            return 0.0;
        }
        v * self.max_contraction_velocity * self.optimal_fiber_length
    }

    fn tendon_force(&self, length: f64, fiber_length: f64) -> f64 {
        self.max_isometric_force * self.tendon_state(length, fiber_length).1
    }

    fn equilibrium_fiber_length(&self, activation: f64, length: f64) -> f64 {
        let a = activation.clamp(self.minimum_activation, 1.0);
        // from the shortest fibre (the tendon longest) to the fibre of a slack tendon
        let lo = self.pennation.minimum_fiber_length();
        let hi = self.pennation.fiber_length(length, self.tendon_slack_length);
        let r_lo = self.isometric_residual(a, length, lo);
        if hi <= lo || r_lo <= 0.0 {
            return lo;
        }
        let r_hi = self.isometric_residual(a, length, hi);
        if r_hi >= 0.0 {
            return hi;
        }
        // the residual falls with the fibre length: a bracketed secant on its negative
        super::root_in_bracket(|l| -self.isometric_residual(a, length, l), (lo, -r_lo), (hi, -r_hi))
    }

    fn static_optimal_force(&self, mt: Musculotendon) -> (f64, f64) {
        // rigid tendon at its slack length
        let p = &self.pennation;
        let lce = p.fiber_length(mt.length, self.tendon_slack_length);
        if lce <= p.minimum_fiber_length() {
            return (0.0, lce);
        }
        let cos = p.angle(lce).cos();
        let velocity = mt.velocity * cos / (self.optimal_fiber_length * self.max_contraction_velocity);
        let fal = self.active.value(lce / self.optimal_fiber_length);
        let fv = self.force_velocity.factor(1.0, fal, velocity);
        (self.max_isometric_force * fal * fv * cos, lce)
    }

    fn control_range(&self) -> [f64; 2] {
        self.controls
    }
}
