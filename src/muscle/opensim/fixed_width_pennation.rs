//! OpenSim's fixed-width pennation (`MuscleFixedWidthPennationModel`): the fibres keep the
//! parallelogram height h = l_opt sin(alpha_opt), the angle is held at `maximum_pennation_angle`
//! and the fibre length at its minimum h / sin(alpha_max).

/// Fixed-width pennation with a largest angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedWidthPennation {
    /// Optimal fibre length l_opt (m).
    pub optimal_fiber_length: f64,
    /// Pennation angle at l_opt, alpha_opt (rad), in [0, pi/2).
    pub pennation_angle_at_optimal: f64,
    /// Largest pennation angle alpha_max (rad), in [0, pi/2].
    pub maximum_pennation_angle: f64,
}

impl FixedWidthPennation {
    /// The parallelogram height h = l_opt sin(alpha_opt) (m).
    pub fn height(&self) -> f64 {
        self.optimal_fiber_length * self.pennation_angle_at_optimal.sin()
    }

    /// The shortest fibre length (m): h / sin(alpha_max), or l_opt / 100 without a largest angle.
    pub fn minimum_fiber_length(&self) -> f64 {
        if self.maximum_pennation_angle > f64::EPSILON {
            self.height() / self.maximum_pennation_angle.sin()
        } else {
            0.01 * self.optimal_fiber_length
        }
    }

    /// A fibre length (m) held at the minimum.
    pub fn clamp(&self, fiber_length: f64) -> f64 {
        fiber_length.max(self.minimum_fiber_length())
    }

    /// The pennation angle (rad) at fibre length `fiber_length` (m).
    pub fn angle(&self, fiber_length: f64) -> f64 {
        if self.pennation_angle_at_optimal <= f64::EPSILON {
            return 0.0;
        }
        if fiber_length > self.minimum_fiber_length() {
            let s = self.height() / fiber_length;
            if s < self.maximum_pennation_angle.sin() {
                return s.asin();
            }
        }
        self.maximum_pennation_angle
    }

    /// The fibre length (m) of a musculotendon of length `length` (m) whose tendon has length
    /// `tendon_length` (m): sqrt(h^2 + (l_m - l_t)^2), at least the minimum.
    pub fn fiber_length(&self, length: f64, tendon_length: f64) -> f64 {
        let along = length - tendon_length;
        let min = self.minimum_fiber_length();
        if along >= min * self.maximum_pennation_angle.cos() {
            self.height().hypot(along)
        } else {
            min
        }
    }
}

/// The pennation angle (rad) of `ActivationFiberLengthMuscle_Deprecated` (Thelen's and
/// Schutte's deprecated muscles): asin(l_opt sin(alpha_opt) / l_ce), pi/2 once the fibre is no
/// longer than the width, 0 for a vanishing fibre.
pub fn deprecated_pennation_angle(fiber_length: f64, optimal_fiber_length: f64, angle_at_optimal: f64) -> f64 {
    if fiber_length < f64::EPSILON {
        return 0.0;
    }
    let s = optimal_fiber_length * angle_at_optimal.sin() / fiber_length;
    if s.is_nan() || s <= 0.0 {
        0.0
    } else if s >= 1.0 {
        std::f64::consts::FRAC_PI_2
    } else {
        s.asin()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_height_is_kept_and_the_angle_stops_at_its_maximum() {
        let p = FixedWidthPennation {
            optimal_fiber_length: 0.1,
            pennation_angle_at_optimal: 0.3,
            maximum_pennation_angle: 0.1f64.acos(),
        };
        assert!((p.angle(0.1) - 0.3).abs() < 1e-15);
        let l = p.fiber_length(0.35, 0.25);
        assert!((l * p.angle(l).sin() - p.height()).abs() < 1e-15);
        assert!((l * p.angle(l).cos() - 0.1).abs() < 1e-15);
        assert_eq!(p.fiber_length(0.25, 0.25), p.minimum_fiber_length());
        assert_eq!(p.angle(0.001), p.maximum_pennation_angle);
        assert!((deprecated_pennation_angle(0.1, 0.1, 0.3) - 0.3).abs() < 1e-15);
    }
}
