//! A point fixed in one body pressed on an ellipsoid fixed in another (the scapula on the
//! thorax): one unknown normal force lambda >= 0 along the ellipsoid's outward normal.

use nalgebra::{Isometry3, Point3, Vector3};

use super::{unit_or_zero, ActionDecl, ActionKind, ActionSample, ConstraintElement};
use crate::geometry::PathPoint;
use crate::skeleton::{KinematicTree, SkeletonData};
use crate::{Error, Result};

/// Contact of a point with an ellipsoid surface, assumed to hold (inverse dynamics of a given
/// motion): the normal force lambda (N) >= 0 pushes the point's body along the outward normal n
/// at the point's nearest point on the ellipsoid, and the ellipsoid's body by -lambda n, both
/// on the line through the point along n. Cost `weight lambda^2`.
#[derive(Debug, Clone)]
pub struct EllipsoidContact {
    name: String,
    actions: [ActionDecl; 1],
    point: PathPoint,
    surface_body: usize,
    /// Pose of the ellipsoid frame (centre, axes) in the surface body's frame.
    pose: Isometry3<f64>,
    radii: Vector3<f64>,
    weight: f64,
}

impl EllipsoidContact {
    /// The contact `name` of `point` with the ellipsoid of semi-axes `radii` (m, > 0) along the
    /// axes of `pose` (its centre and orientation in body `surface_body`), with the cost
    /// `weight lambda^2` (criterion units / N^2, >= 0).
    pub fn new(
        tree: &KinematicTree,
        name: impl Into<String>,
        point: PathPoint,
        surface_body: usize,
        pose: Isometry3<f64>,
        radii: Vector3<f64>,
        weight: f64,
    ) -> Result<Self> {
        let name = name.into();
        if !radii.iter().all(|r| r.is_finite() && *r > 0.0) {
            return Err(Error::invalid(format!(
                "contact `{name}`: the ellipsoid's radii must be finite and > 0 (m), got {radii:?}"
            )));
        }
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(Error::invalid(format!(
                "contact `{name}`: the weight must be finite and >= 0, got {weight}"
            )));
        }
        let kind = ActionKind::Unknown {
            lower: true,
            upper: false,
        };
        let decl = ActionDecl::new(tree, "normal", [point.body, surface_body], kind)?;
        Ok(Self {
            name,
            actions: [decl],
            point,
            surface_body,
            pose,
            radii,
            weight,
        })
    }

    /// The nearest point on the ellipsoid (ellipsoid frame, m) to `x` (ellipsoid frame) and the
    /// outward unit normal there.
    pub fn nearest_point(&self, x: &Point3<f64>) -> (Point3<f64>, Vector3<f64>) {
        let r2 = self.radii.component_mul(&self.radii);
        // y_i = r_i^2 x_i / (r_i^2 + t), with t the root of sum (r_i x_i / (r_i^2 + t))^2 = 1,
        // decreasing in t > -min r_i^2 (t > 0 outside, t < 0 inside)
        let f = |t: f64| {
            (0..3)
                .map(|i| (self.radii[i] * x[i] / (r2[i] + t)).powi(2))
                .sum::<f64>()
                - 1.0
        };
        let (mut lo, mut hi) = if f(0.0) >= 0.0 {
            (0.0, x.coords.norm() * self.radii.max() + 1e-300)
        } else {
            (-r2.min() * (1.0 - 1e-15), 0.0)
        };
        let mut t = 0.0f64.clamp(lo, hi);
        for _ in 0..200 {
            let v = f(t);
            if v.abs() <= 1e-15 {
                break;
            }
            if v > 0.0 {
                lo = t;
            } else {
                hi = t;
            }
            let slope: f64 = (0..3)
                .map(|i| -2.0 * (self.radii[i] * x[i]).powi(2) / (r2[i] + t).powi(3))
                .sum();
            let newton = t - v / slope;
            t = if newton.is_finite() && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if (hi - lo).abs() <= 1e-15 * (1.0 + t.abs()) {
                break;
            }
        }
        let y = Point3::from(Vector3::from_fn(|i, _| r2[i] * x[i] / (r2[i] + t)));
        let mut n = unit_or_zero(Vector3::from_fn(|i, _| y[i] / r2[i]));
        if n == Vector3::zeros() {
            // the centre: any normal is as good; take the shortest axis
            n[self.radii.imin()] = 1.0;
        }
        (y, n)
    }
}

impl EllipsoidContact {
    /// The signed distance (m) of the point from the ellipsoid at the pose held in `data`:
    /// `|x - y|` to its nearest surface point y, positive outside, negative inside. Its gradient
    /// is the outward normal at y, so its rate is the normal's component of the point's
    /// velocity relative to the surface body.
    pub fn signed_distance(&self, data: &SkeletonData) -> f64 {
        let frame = data.body_poses[self.surface_body] * self.pose;
        let x = frame.inverse_transform_point(&self.point.world(data));
        let (y, n) = self.nearest_point(&x);
        // x - y is along the outward normal n at y: its component is the signed distance
        (x - y).dot(&n)
    }
}

impl ConstraintElement for EllipsoidContact {
    fn name(&self) -> &str {
        &self.name
    }

    fn actions(&self) -> &[ActionDecl] {
        &self.actions
    }

    fn fill_actions(&self, data: &SkeletonData, out: &mut [ActionSample]) {
        let p = self.point.world(data);
        let frame = data.body_poses[self.surface_body] * self.pose;
        let (_, n) = self.nearest_point(&frame.inverse_transform_point(&p));
        out[0] = ActionSample {
            points: [p, p],
            direction: frame.rotation * n,
            lower: 0.0,
            upper: f64::INFINITY,
            hessian: 2.0 * self.weight,
            gradient: 0.0,
            value: 0.0,
        };
    }

    fn gap(&self, data: &SkeletonData, action: usize) -> Option<f64> {
        (action == 0).then(|| self.signed_distance(data))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::TreeSpec;

    #[test]
    fn the_nearest_point_is_on_the_surface_along_its_normal() {
        let tree = ron::from_str::<TreeSpec>(
            r#"(bodies: [(name: "a"), (name: "b", mass: 1.0, inertia: (0.1, 0.0, 0.0, 0.1, 0.0, 0.1))],
                joints: [(name: "j", parent: "a", child: "b", kind: Revolute(axis: (0.0, 0.0, 1.0)))])"#,
        )
        .unwrap()
        .build()
        .unwrap();
        let point = PathPoint::new(1, Point3::origin());
        let radii = Vector3::new(0.3, 0.2, 0.1);
        let c = EllipsoidContact::new(&tree, "c", point, 0, Isometry3::identity(), radii, 0.0).unwrap();
        for x in [
            Point3::new(0.5, 0.1, -0.2),
            Point3::new(0.05, 0.02, 0.01),
            Point3::new(0.0, 0.0, 0.3),
            Point3::new(0.29, 0.0, 0.0),
        ] {
            let (y, n) = c.nearest_point(&x);
            let on = (0..3).map(|i| (y[i] / radii[i]).powi(2)).sum::<f64>();
            assert!((on - 1.0).abs() < 1e-12, "{x:?}: {on}");
            // x - y is along the normal, outwards for an outside point
            let d = x - y;
            assert!(d.cross(&n).norm() < 1e-12 * (1.0 + d.norm()), "{x:?}");
            assert!((n.norm() - 1.0).abs() < 1e-14);
        }
        assert!(EllipsoidContact::new(&tree, "c", point, 0, Isometry3::identity(), -radii, 0.0).is_err());
    }
}
