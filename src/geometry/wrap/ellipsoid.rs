//! Wrapping over an ellipsoid, numerically.
//!
//! Scaling each axis by 1/radius maps the ellipsoid to the unit sphere and keeps straight lines
//! straight and tangents tangent. The path is the image of the sphere wrap in that scaled space:
//! exact tangent lines from the end points, and on the surface the image of the great-circle
//! arc (a plane section of the ellipsoid), whose length is integrated by Gauss-Legendre
//! quadrature. For a sphere this is the geodesic; for an ellipsoid it is a smooth surface curve
//! close to it, never shorter. The length is continuous and smooth at wrap on/off; its gradient
//! with respect to the end points is taken by central differences (checked in the tests).

use nalgebra::{Point3, Vector3};

use super::sphere::wrap_sphere_plane;
use super::{WrapResult, WrapSide};

/// An ellipsoid with semi-axes `radii` (m) along the obstacle frame's x, y, z, at its origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrapEllipsoid {
    /// Semi-axes (m), each > 0.
    pub radii: Vector3<f64>,
}

/// Nodes and weights of 8-point Gauss-Legendre quadrature on [-1, 1] (positive half).
const GAUSS: [(f64, f64); 4] = [
    (0.183_434_642_495_65, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887),
    (0.796_666_477_413_627, 0.222_381_034_453_374),
    (0.960_289_856_497_536, 0.101_228_536_290_376),
];

/// Largest arc angle (rad, scaled space) of one quadrature panel.
const PANEL: f64 = 0.2;

struct Wrapped {
    length: f64,
    first: Point3<f64>,
    last: Point3<f64>,
}

impl WrapEllipsoid {
    fn wrap_length(&self, p: &Point3<f64>, s: &Point3<f64>, side: Option<WrapSide>) -> Option<Wrapped> {
        let a = self.radii;
        let ps = Point3::from(p.coords.component_div(&a));
        let ss = Point3::from(s.coords.component_div(&a));
        let plane = wrap_sphere_plane(&ps, &ss, 1.0, side)?;
        let c = plane.circle;
        let image = |t: f64| Point3::from(plane.point(1.0, t).coords.component_mul(&a));
        // |d/dt (a o w(t))| with w on the unit circle of the plane
        let speed = |t: f64| {
            let angle = c.start + c.direction * t;
            let tangent = plane.e2 * angle.cos() - plane.e1 * angle.sin();
            tangent.component_mul(&a).norm()
        };
        let panels = (c.arc / PANEL).ceil().max(1.0);
        let width = c.arc / panels;
        let mut arc_length = 0.0;
        for k in 0..panels as usize {
            let mid = width * (k as f64 + 0.5);
            for &(x, w) in &GAUSS {
                arc_length += 0.5 * width * w * (speed(mid - 0.5 * width * x) + speed(mid + 0.5 * width * x));
            }
        }
        let (first, last) = (image(0.0), image(c.arc));
        Some(Wrapped {
            length: (p - first).norm() + arc_length + (s - last).norm(),
            first,
            last,
        })
    }

    /// The wrapped path from p to s (obstacle frame, m), or `None` when the straight segment
    /// misses the ellipsoid or an end point is inside it.
    pub fn wrap(&self, p: &Point3<f64>, s: &Point3<f64>, side: Option<WrapSide>) -> Option<WrapResult> {
        let w = self.wrap_length(p, s, side)?;
        let h = 1e-5 * self.radii.min();
        let length_at = |pp: &Point3<f64>, sp: &Point3<f64>| {
            self.wrap_length(pp, sp, side)
                .map_or_else(|| (sp - pp).norm(), |x| x.length)
        };
        let mut grad_first = Vector3::zeros();
        let mut grad_last = Vector3::zeros();
        for axis in 0..3 {
            let mut e = Vector3::zeros();
            e[axis] = h;
            grad_first[axis] = (length_at(&(p + e), s) - length_at(&(p - e), s)) / (2.0 * h);
            grad_last[axis] = (length_at(p, &(s + e)) - length_at(p, &(s - e))) / (2.0 * h);
        }
        Some(WrapResult {
            length: w.length,
            first_contact: w.first,
            last_contact: w.last,
            grad_first,
            grad_last,
        })
    }
}
