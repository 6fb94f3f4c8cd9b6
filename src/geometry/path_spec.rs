//! Muscle paths and wrap obstacles as plain serde data (for the RON model file), with bodies
//! named as in the skeleton (URDF link names), built against a [`KinematicTree`].

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use super::opensim::EllipsoidMethod;
use super::wrap::{WrapCylinder, WrapEllipsoid, WrapObstacle, WrapShape, WrapSide, WrapSphere};
use super::{GeometryPath, GeometryPathWrap, MusclePath, PathPoint, PathWrap, ViaPointPath, WrappedPath};
use crate::skeleton::{KinematicTree, Skeleton};
use crate::{Error, Result};

/// A point fixed in a named body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSpec {
    /// Body name (a URDF link name).
    pub body: String,
    /// Position in the body frame (m).
    pub position: [f64; 3],
}

/// The shape of a wrap obstacle, in its own frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ShapeSpec {
    /// A sphere at the origin, radius (m).
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder about z centred at the origin: radius (m), length (m; `None` = unbounded).
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length along z (m); default unbounded.
        #[serde(default)]
        length: Option<f64>,
    },
    /// An ellipsoid with semi-axes along x, y, z (m).
    Ellipsoid {
        /// Semi-axes (m).
        radii: [f64; 3],
    },
}

/// A wrap obstacle fixed in a named body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Name, referred to by [`PathWrapSpec::obstacle`].
    pub name: String,
    /// Body name.
    pub body: String,
    /// Position of the obstacle frame in the body frame (m).
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Orientation of the obstacle frame, URDF roll-pitch-yaw (rad).
    #[serde(default)]
    pub rpy: [f64; 3],
    /// Shape and size.
    pub shape: ShapeSpec,
    /// Side the path must go around (OpenSim's quadrant): `"x"`, `"-x"`, ..., or `"all"`.
    #[serde(default)]
    pub side: Option<String>,
    /// Whether it wraps at all (OpenSim's `active`); default true.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub active: bool,
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

/// An obstacle applied to a path, over a range of its points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathWrapSpec {
    /// Name of the obstacle.
    pub obstacle: String,
    /// First and last point (0-based, inclusive) of the segments it may wrap; default all.
    #[serde(
        default,
        deserialize_with = "some_range",
        serialize_with = "plain_range",
        skip_serializing_if = "Option::is_none"
    )]
    pub range: Option<(usize, usize)>,
    /// How an ellipsoid finds its wrapping plane in a `GeometryPath` (OpenSim's PathWrap
    /// `method`): `"hybrid"` (default) or `"midpoint"`; not allowed in a `Wrapped` path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
}

/// `range: (first, last)` in the file, without `Some(...)`.
fn some_range<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Option<(usize, usize)>, D::Error> {
    <(usize, usize)>::deserialize(d).map(Some)
}

/// `range: (first, last)` written without `Some(...)` (only called for `Some`).
fn plain_range<S: serde::Serializer>(range: &Option<(usize, usize)>, s: S) -> std::result::Result<S::Ok, S::Error> {
    match range {
        Some(r) => r.serialize(s),
        None => s.serialize_none(),
    }
}

/// A muscle path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum PathSpec {
    /// Straight segments through points fixed in bodies (origin, via points, insertion).
    ViaPoints {
        /// The points, origin first.
        points: Vec<PointSpec>,
    },
    /// Via points with wrap obstacles over ranges of segments.
    Wrapped {
        /// The points, origin first.
        points: Vec<PointSpec>,
        /// The obstacles, by name, in order of priority.
        wraps: Vec<PathWrapSpec>,
    },
    /// OpenSim's GeometryPath: via points with PathWraps applied in order by OpenSim's own
    /// algorithms ([`crate::geometry::GeometryPath`]), for models imported from OpenSim.
    GeometryPath {
        /// The points, origin first.
        points: Vec<PointSpec>,
        /// The PathWraps, in OpenSim's order.
        wraps: Vec<PathWrapSpec>,
    },
}

fn body_index(tree: &KinematicTree, name: &str, what: &str) -> Result<usize> {
    tree.body_index(name).ok_or_else(|| {
        Error::invalid(format!(
            "{what}: body '{name}' is not in the skeleton (its bodies: {})",
            tree.body_names().join(", ")
        ))
    })
}

fn finite(values: &[f64], what: &str) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::invalid(format!("{what}: coordinates must be finite")))
    }
}

impl ObstacleSpec {
    /// Builds the obstacle; errors name it (unknown body, non-positive size, bad side).
    pub fn build(&self, tree: &KinematicTree) -> Result<WrapObstacle> {
        let what = format!("wrap obstacle '{}'", self.name);
        let body = body_index(tree, &self.body, &what)?;
        finite(&self.xyz, &what)?;
        finite(&self.rpy, &what)?;
        let shape = match self.shape {
            ShapeSpec::Sphere { radius } => WrapShape::Sphere(WrapSphere { radius }),
            ShapeSpec::Cylinder { radius, length } => WrapShape::Cylinder(WrapCylinder {
                radius,
                length: length.unwrap_or(f64::INFINITY),
            }),
            ShapeSpec::Ellipsoid { radii } => WrapShape::Ellipsoid(WrapEllipsoid {
                radii: Vector3::from(radii),
            }),
        };
        let side = match &self.side {
            Some(text) => WrapSide::parse(text).map_err(|e| Error::invalid(format!("{what}: {e}")))?,
            None => None,
        };
        let pose = crate::skeleton::pose_from_xyz_rpy(self.xyz, self.rpy);
        Ok(WrapObstacle::new(self.name.clone(), body, pose, shape, side)?.with_active(self.active))
    }
}

fn find_obstacle<'a>(obstacles: &'a [WrapObstacle], name: &str) -> Result<&'a WrapObstacle> {
    obstacles.iter().find(|o| o.name == name).ok_or_else(|| {
        let known: Vec<&str> = obstacles.iter().map(|o| o.name.as_str()).collect();
        Error::invalid(format!(
            "wrap obstacle '{name}' is not defined (defined: {})",
            if known.is_empty() {
                "none".to_string()
            } else {
                known.join(", ")
            }
        ))
    })
}

fn build_points(tree: &KinematicTree, points: &[PointSpec]) -> Result<Vec<PathPoint>> {
    points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let what = format!("path point {i}");
            finite(&p.position, &what)?;
            Ok(PathPoint::new(
                body_index(tree, &p.body, &what)?,
                Point3::from(p.position),
            ))
        })
        .collect()
}

impl PathSpec {
    /// Builds the path on `tree`, with wrap obstacles looked up by name in `obstacles`;
    /// errors name the missing body or obstacle.
    pub fn build(&self, tree: &KinematicTree, obstacles: &[WrapObstacle]) -> Result<Box<dyn MusclePath>> {
        match self {
            PathSpec::ViaPoints { points } => Ok(Box::new(ViaPointPath::new(tree, build_points(tree, points)?)?)),
            PathSpec::Wrapped { points, wraps } => {
                let pts = build_points(tree, points)?;
                let mut built = Vec::with_capacity(wraps.len());
                for w in wraps {
                    let obstacle = find_obstacle(obstacles, &w.obstacle)?;
                    if let Some(method) = &w.method {
                        return Err(Error::invalid(format!(
                            "wrap over '{}': method '{method}' belongs to a GeometryPath (OpenSim's algorithms), \
                             not to a Wrapped path",
                            w.obstacle
                        )));
                    }
                    let (first, last) = w.range.unwrap_or((0, pts.len().saturating_sub(1)));
                    built.push(PathWrap {
                        obstacle: obstacle.clone(),
                        first,
                        last,
                    });
                }
                Ok(Box::new(WrappedPath::new(tree, pts, built)?))
            }
            PathSpec::GeometryPath { points, wraps } => {
                let pts = build_points(tree, points)?;
                let mut built = Vec::with_capacity(wraps.len());
                for w in wraps {
                    let obstacle = find_obstacle(obstacles, &w.obstacle)?;
                    let method = match &w.method {
                        Some(text) => EllipsoidMethod::parse(text)
                            .map_err(|e| Error::invalid(format!("wrap over '{}': {e}", w.obstacle)))?,
                        None => EllipsoidMethod::default(),
                    };
                    let (first, last) = w.range.unwrap_or((0, pts.len().saturating_sub(1)));
                    built.push(GeometryPathWrap {
                        obstacle: obstacle.clone(),
                        first,
                        last,
                        method,
                    });
                }
                Ok(Box::new(GeometryPath::new(tree, pts, built)?))
            }
        }
    }
}
