//! Pennation at constant muscle thickness: the angle between fibres and tendon grows as the
//! fibres shorten, and only the fibre force's component along the tendon reaches it.

/// Constant-thickness pennation: `l_ce sin(alpha) = l_opt sin(alpha_opt)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pennation {
    /// Optimal fibre length l_opt (m).
    pub optimal_length: f64,
    /// Pennation angle at the optimal fibre length alpha_opt (rad), in [0, pi/2).
    pub angle_at_optimal: f64,
}

impl Pennation {
    /// The muscle's thickness h = l_opt sin(alpha_opt) (m), constant.
    pub fn thickness(&self) -> f64 {
        self.optimal_length * self.angle_at_optimal.sin()
    }

    /// cos(alpha) (-) at fibre length `fibre_length` (m); 1 without pennation. Fibres shorter
    /// than the thickness are held at the thickness (alpha = pi/2 is never reached).
    pub fn cosine(&self, fibre_length: f64) -> f64 {
        let h = self.thickness();
        if h == 0.0 {
            return 1.0;
        }
        let s = (h / fibre_length.max(h * 1.0001)).min(1.0);
        (1.0 - s * s).sqrt()
    }

    /// Fibre length (m) whose projection on the tendon is `along` (m): sqrt(along^2 + h^2).
    pub fn fibre_length(&self, along: f64) -> f64 {
        along.hypot(self.thickness())
    }

    /// The projection of the fibre on the tendon, l_ce cos(alpha) (m).
    pub fn along(&self, fibre_length: f64) -> f64 {
        fibre_length * self.cosine(fibre_length)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thickness_is_constant_and_the_projection_inverts() {
        let p = Pennation {
            optimal_length: 0.1,
            angle_at_optimal: 0.3,
        };
        assert!((p.cosine(0.1) - 0.3f64.cos()).abs() < 1e-15);
        for l in [0.06, 0.1, 0.14] {
            let along = p.along(l);
            assert!((p.fibre_length(along) - l).abs() < 1e-15);
            let sin = (1.0 - p.cosine(l).powi(2)).sqrt();
            assert!((l * sin - p.thickness()).abs() < 1e-15);
        }
        let none = Pennation {
            optimal_length: 0.1,
            angle_at_optimal: 0.0,
        };
        assert_eq!(none.cosine(0.05), 1.0);
    }
}
