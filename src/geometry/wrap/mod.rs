//! Wrapping surfaces: obstacles fixed in a body that a muscle path runs around (bone, joint
//! capsule, underlying muscle), as OpenSim's wrap objects.
//!
//! Each obstacle has its own frame (pose in its body). A segment wraps only when the straight
//! line between its end points passes through the obstacle; the wrapped length then starts from
//! zero extra length at tangency, so length and moment arms are continuous at wrap on/off.
//! A side constraint (OpenSim's quadrant) picks the way around.

mod circle;
mod cylinder;
mod ellipsoid;
mod sphere;

pub use cylinder::WrapCylinder;
pub use ellipsoid::WrapEllipsoid;
pub use sphere::WrapSphere;

use std::fmt;

use nalgebra::{Isometry3, Point3, Vector3};

use crate::{Error, Result};

/// A side of an obstacle (OpenSim's quadrant `x`, `-y`, ...): the wrapped path goes around the
/// half of the obstacle where the given obstacle-frame coordinate has the given sign.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WrapSide {
    /// Axis of the obstacle frame: 0 = x, 1 = y, 2 = z.
    pub axis: usize,
    /// True for the positive half.
    pub positive: bool,
}

impl WrapSide {
    /// The unit direction of the side, obstacle frame.
    pub fn direction(&self) -> Vector3<f64> {
        let mut d = Vector3::zeros();
        d[self.axis.min(2)] = if self.positive { 1.0 } else { -1.0 };
        d
    }

    /// Parses OpenSim's quadrant names: `x`, `+x`, `-x`, ..., `-z`; `all` gives `None`.
    pub fn parse(text: &str) -> Result<Option<Self>> {
        let t = text.trim();
        if t.eq_ignore_ascii_case("all") {
            return Ok(None);
        }
        let (positive, axis) = match t.strip_prefix('-') {
            Some(rest) => (false, rest),
            None => (true, t.strip_prefix('+').unwrap_or(t)),
        };
        let axis = match axis {
            "x" | "X" => 0,
            "y" | "Y" => 1,
            "z" | "Z" => 2,
            _ => {
                return Err(Error::invalid(format!(
                    "wrap side '{text}': expected all, x, -x, y, -y, z or -z"
                )))
            }
        };
        Ok(Some(Self { axis, positive }))
    }
}

impl fmt::Display for WrapSide {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sign = if self.positive { "" } else { "-" };
        write!(f, "{sign}{}", ["x", "y", "z"][self.axis.min(2)])
    }
}

/// The shape of an obstacle, in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub enum WrapShape {
    /// A sphere at the origin.
    Sphere(WrapSphere),
    /// A cylinder about z, centred at the origin.
    Cylinder(WrapCylinder),
    /// An ellipsoid with semi-axes along x, y, z.
    Ellipsoid(WrapEllipsoid),
}

/// A wrapped segment, in the obstacle frame: total length from the segment's first to its last
/// point (m) and the first and last contact points with the surface (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrapResult {
    /// Length of the whole segment: tangent + on the surface + tangent (m).
    pub length: f64,
    /// Where the path from the first point meets the surface (m, obstacle frame).
    pub first_contact: Point3<f64>,
    /// Where the path leaves the surface towards the last point (m, obstacle frame).
    pub last_contact: Point3<f64>,
    /// Gradient of the length with respect to the first point, obstacle frame (dimensionless;
    /// for a shortest path the unit vector from the first contact to the first point).
    pub grad_first: Vector3<f64>,
    /// Gradient of the length with respect to the last point, obstacle frame.
    pub grad_last: Vector3<f64>,
}

impl WrapResult {
    /// A shortest wrapped path: its gradients are the unit tangents at the end points.
    pub(crate) fn shortest(
        length: f64,
        p: &Point3<f64>,
        s: &Point3<f64>,
        first: Point3<f64>,
        last: Point3<f64>,
    ) -> Self {
        let unit = |from: &Point3<f64>, to: &Point3<f64>| {
            let d = to - from;
            let l = d.norm();
            if l > 0.0 {
                d / l
            } else {
                Vector3::zeros()
            }
        };
        Self {
            length,
            first_contact: first,
            last_contact: last,
            grad_first: unit(&first, p),
            grad_last: unit(&last, s),
        }
    }
}

/// An obstacle fixed in a body.
#[derive(Debug, Clone, PartialEq)]
pub struct WrapObstacle {
    /// Name, for messages and for paths to refer to.
    pub name: String,
    /// Index of the body the obstacle is fixed in.
    pub body: usize,
    /// Pose of the obstacle frame in the body frame (m, rad).
    pub pose: Isometry3<f64>,
    /// Shape and size.
    pub shape: WrapShape,
    /// The side the path must go around, if constrained.
    pub side: Option<WrapSide>,
    /// Whether the obstacle wraps at all (OpenSim's `active`); an inactive one never does.
    pub active: bool,
}

impl WrapObstacle {
    /// An obstacle, with its sizes checked: radii and lengths positive and finite (a cylinder's
    /// length may be infinite), a side that exists for the shape.
    pub fn new(
        name: impl Into<String>,
        body: usize,
        pose: Isometry3<f64>,
        shape: WrapShape,
        side: Option<WrapSide>,
    ) -> Result<Self> {
        let name = name.into();
        let positive = |what: &str, v: f64, infinite_ok: bool| {
            if v > 0.0 && (v.is_finite() || infinite_ok) {
                Ok(())
            } else {
                Err(Error::invalid(format!(
                    "wrap obstacle '{name}': {what} is {v} m, it must be positive"
                )))
            }
        };
        match &shape {
            WrapShape::Sphere(s) => positive("radius", s.radius, false)?,
            WrapShape::Cylinder(c) => {
                positive("radius", c.radius, false)?;
                positive("length", c.length, true)?;
                if side.is_some_and(|s| s.axis == 2) {
                    return Err(Error::invalid(format!(
                        "wrap obstacle '{name}': a cylinder's side must be x or y (z is its axis)"
                    )));
                }
            }
            WrapShape::Ellipsoid(e) => {
                for (axis, r) in ["x", "y", "z"].iter().zip(e.radii.iter()) {
                    positive(&format!("radius along {axis}"), *r, false)?;
                }
            }
        }
        if side.is_some_and(|s| s.axis > 2) {
            return Err(Error::invalid(format!(
                "wrap obstacle '{name}': side axis must be 0, 1 or 2"
            )));
        }
        Ok(Self {
            name,
            body,
            pose,
            shape,
            side,
            active: true,
        })
    }

    /// The same obstacle, active or not (OpenSim's `active`).
    pub fn with_active(mut self, active: bool) -> Self {
        self.active = active;
        self
    }

    /// The wrap of the segment p-s, both in the obstacle frame (m); `None` when the straight
    /// segment misses the obstacle or an end point lies inside it.
    pub fn wrap_local(&self, p: &Point3<f64>, s: &Point3<f64>) -> Option<WrapResult> {
        if !self.active {
            return None;
        }
        match &self.shape {
            WrapShape::Sphere(sh) => sh.wrap(p, s, self.side),
            WrapShape::Cylinder(sh) => sh.wrap(p, s, self.side),
            WrapShape::Ellipsoid(sh) => sh.wrap(p, s, self.side),
        }
    }
}
