//! Wrapping over a cylinder: in the plane across the axis the path is the circle wrap; along
//! the axis it rises uniformly with the unrolled length (a helix on the surface).

use nalgebra::{Point3, Vector2};
use parry3d_f64::math::Vector as ParryVector;
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::Cylinder;

use super::circle::wrap_circle;
use super::{WrapResult, WrapSide};

/// A cylinder about the obstacle frame's z axis, centred at its origin: radius (m) and length
/// (m; infinite allowed). The path wraps only when the straight segment passes through the
/// finite cylinder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrapCylinder {
    /// Radius (m), > 0.
    pub radius: f64,
    /// Length along z (m), > 0; `f64::INFINITY` for an unbounded cylinder.
    pub length: f64,
}

impl WrapCylinder {
    fn segment_hits_finite_cylinder(&self, p: &Point3<f64>, s: &Point3<f64>) -> bool {
        if self.length.is_infinite() {
            return true;
        }
        // parry's cylinder runs along its y axis: map (x, y, z) -> (x, z, -y)
        let to_parry = |v: &nalgebra::Vector3<f64>| ParryVector::new(v.x, v.z, -v.y);
        let ray = Ray::new(to_parry(&p.coords), to_parry(&(s - p)));
        Cylinder::new(0.5 * self.length, self.radius).intersects_local_ray(&ray, 1.0)
    }

    /// The wrapped path from p to s (obstacle frame, m), or `None` when the straight segment
    /// misses the cylinder or an end point is inside it.
    pub fn wrap(&self, p: &Point3<f64>, s: &Point3<f64>, side: Option<WrapSide>) -> Option<WrapResult> {
        let r = self.radius;
        let (p2, s2) = (p.xy().coords, s.xy().coords);
        let side2 = side.map(|sd| sd.direction().xy()).filter(|d| d.norm() > 0.0);
        let c = wrap_circle(&p2, &s2, r, side2.as_ref())?;
        if !self.segment_hits_finite_cylinder(p, s) {
            return None;
        }
        let across = c.tangent_p + r * c.arc + c.tangent_s;
        let rise = s.z - p.z;
        let z_at = |unrolled: f64| p.z + rise * unrolled / across;
        let lift = |v: Vector2<f64>, z: f64| Point3::new(v.x, v.y, z);
        let first = lift(c.point(r, 0.0), z_at(c.tangent_p));
        let last = lift(c.point(r, c.arc), z_at(c.tangent_p + r * c.arc));
        Some(WrapResult::shortest(across.hypot(rise), p, s, first, last))
    }
}
