//! OpenSim's own wrapping algorithms (its WrapCylinder, WrapSphere and WrapEllipsoid, and how
//! its GeometryPath applies PathWraps), reproduced so that a model imported from OpenSim has
//! OpenSim's lengths and moment arms.
//!
//! These are not shortest paths: OpenSim's cylinder slides its tangent points along the axis
//! by a plane construction (and refines them to 0.1 degree only when a path has several
//! wraps), its ellipsoid finds the wrapping plane by a blend of two heuristics and measures the
//! surface part as a polyline of 1 mm chords, its sphere subtracts the arc of a far-side wrap.
//! [`crate::geometry::GeometryPath`] uses them; the crate's own shortest-path wraps are in
//! [`crate::geometry::wrap`].

mod cylinder;
mod ellipsoid;
mod line_math;
mod sphere;

use nalgebra::Point3;

use super::wrap::{WrapObstacle, WrapShape, WrapSide};
use line_math::V3;

/// How OpenSim's ellipsoid finds its wrapping plane (PathWrap's `method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EllipsoidMethod {
    /// Frans' axial technique blended with the fan technique (OpenSim's default).
    #[default]
    Hybrid,
    /// The plane through the end points and the surface point nearest the midpoint of the
    /// straight line's chord through the ellipsoid.
    Midpoint,
}

impl EllipsoidMethod {
    /// Parses OpenSim's names (`hybrid`, `midpoint`, any case); `axial` is not supported (it
    /// depends on the previous frame's wrap).
    pub fn parse(text: &str) -> crate::Result<Self> {
        match text.trim().to_ascii_lowercase().as_str() {
            "hybrid" => Ok(Self::Hybrid),
            "midpoint" => Ok(Self::Midpoint),
            other => Err(crate::Error::invalid(format!(
                "path wrap method '{other}': expected hybrid or midpoint (axial is not supported)"
            ))),
        }
    }
}

/// OpenSim's WrapAction: what a wrap object did with one path segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WrapAction {
    /// The segment does not wrap.
    NoWrap,
    /// An end point lies inside the object: no wrap.
    InsideRadius,
    /// A possible wrap (a constrained side forces it); the path takes, among the segments of
    /// the range, the one that lengthens the path least.
    Wrapped,
    /// The straight segment passes through the object: this segment must wrap.
    Mandatory,
}

/// A wrapped segment in the obstacle frame: the tangent points (m) and the length over the
/// surface between them (m; OpenSim's wrap_path_length, negative for a far-side sphere wrap).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentWrap {
    /// What the wrap object did.
    pub action: WrapAction,
    /// First tangent point (m, obstacle frame).
    pub r1: Point3<f64>,
    /// Second tangent point (m, obstacle frame).
    pub r2: Point3<f64>,
    /// Length over the surface from r1 to r2 (m).
    pub surface_length: f64,
}

impl SegmentWrap {
    fn none(action: WrapAction) -> Self {
        let o = Point3::origin();
        Self {
            action,
            r1: o,
            r2: o,
            surface_length: 0.0,
        }
    }

    /// True when the segment wraps (Wrapped or Mandatory).
    pub fn wraps(&self) -> bool {
        matches!(self.action, WrapAction::Wrapped | WrapAction::Mandatory)
    }
}

/// The quadrant as OpenSim's (wrap_axis, wrap_sign); `None` for all quadrants.
fn quadrant(side: Option<WrapSide>) -> Option<(usize, i32)> {
    side.map(|s| (s.axis, if s.positive { 1 } else { -1 }))
}

/// OpenSim's wrapLine of `obstacle` for the segment p1-p2 (obstacle frame, m). `single_wrap`:
/// the path has one PathWrap only (OpenSim's cylinder then skips its tangency refinement).
pub fn wrap_segment(
    obstacle: &WrapObstacle,
    method: EllipsoidMethod,
    single_wrap: bool,
    p1: &Point3<f64>,
    p2: &Point3<f64>,
) -> SegmentWrap {
    let q = quadrant(obstacle.side);
    let (a, b): (V3, V3) = (p1.coords, p2.coords);
    match &obstacle.shape {
        WrapShape::Cylinder(c) => cylinder::wrap_line(c.radius, c.length, q, single_wrap, &a, &b),
        WrapShape::Sphere(s) => sphere::wrap_line(s.radius, q, &a, &b),
        WrapShape::Ellipsoid(e) => ellipsoid::wrap_line(&e.radii, q, method, &a, &b),
    }
}
