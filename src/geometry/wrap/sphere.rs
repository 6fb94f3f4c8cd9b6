//! Wrapping over a sphere: the shortest path lies in the plane through the centre and both end
//! points, where it is the planar circle wrap.

use nalgebra::{Point3, Vector2, Vector3};

use super::circle::{wrap_circle, CircleWrap};
use super::{WrapResult, WrapSide};

/// A sphere of radius `radius` (m) centred at the obstacle frame's origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrapSphere {
    /// Radius (m), > 0.
    pub radius: f64,
}

/// A planar wrap embedded in 3-D: the plane basis (e1, e2) with travel in +angle direction.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PlaneWrap {
    pub e1: Vector3<f64>,
    pub e2: Vector3<f64>,
    pub circle: CircleWrap,
}

impl PlaneWrap {
    /// The point at arc parameter t (rad from the first contact) on the circle of radius r.
    pub fn point(&self, r: f64, t: f64) -> Point3<f64> {
        let c = self.circle.point(r, t);
        Point3::from(self.e1 * c.x + self.e2 * c.y)
    }
}

/// The wrap of p-s over the sphere of radius r at the origin, in the plane through the centre,
/// p and s (for collinear points, the plane containing the side direction, if any).
pub(crate) fn wrap_sphere_plane(p: &Point3<f64>, s: &Point3<f64>, r: f64, side: Option<WrapSide>) -> Option<PlaneWrap> {
    let dp = p.coords.norm();
    if !(dp > r) {
        return None;
    }
    let e1 = p.coords / dp;
    let side_dir = side.map(|s| s.direction());
    let mut normal = p.coords.cross(&s.coords);
    if normal.norm() <= 1e-12 * dp * s.coords.norm() {
        normal = side_dir
            .map(|d| e1.cross(&d))
            .filter(|n| n.norm() > 1e-9)
            .unwrap_or_else(|| e1.cross(&least_aligned_axis(&e1)));
    }
    let e2 = normal.normalize().cross(&e1);
    let p2 = Vector2::new(dp, 0.0);
    let s2 = Vector2::new(s.coords.dot(&e1), s.coords.dot(&e2));
    let side2 = side_dir
        .map(|d| Vector2::new(d.dot(&e1), d.dot(&e2)))
        .filter(|d| d.norm() > 1e-9);
    let circle = wrap_circle(&p2, &s2, r, side2.as_ref())?;
    Some(PlaneWrap { e1, e2, circle })
}

fn least_aligned_axis(v: &Vector3<f64>) -> Vector3<f64> {
    let a = v.abs();
    if a.x <= a.y && a.x <= a.z {
        Vector3::x()
    } else if a.y <= a.z {
        Vector3::y()
    } else {
        Vector3::z()
    }
}

impl WrapSphere {
    /// The wrapped path from p to s (obstacle frame, m), or `None` when the straight segment
    /// misses the sphere or an end point is inside it.
    pub fn wrap(&self, p: &Point3<f64>, s: &Point3<f64>, side: Option<WrapSide>) -> Option<WrapResult> {
        let r = self.radius;
        let w = wrap_sphere_plane(p, s, r, side)?;
        let c = &w.circle;
        let length = c.tangent_p + r * c.arc + c.tangent_s;
        Some(WrapResult::shortest(length, p, s, w.point(r, 0.0), w.point(r, c.arc)))
    }
}
