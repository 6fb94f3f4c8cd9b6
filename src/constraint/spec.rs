//! Constraint elements as plain serde data (the model file's `constraints: [...]`), with bodies
//! and joints by name, built against a [`KinematicTree`].

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use super::{ConstraintElement, EllipsoidContact, JointReactionCone, Ligament, Tension};
use crate::geometry::{PathPoint, PointSpec};
use crate::model::{NonNegative, Positive};
use crate::skeleton::{pose_from_xyz_rpy, KinematicTree, Skeleton};
use crate::{Error, Result};

fn default_weight() -> NonNegative {
    NonNegative(1e-6)
}

/// An ellipsoid fixed in a named body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EllipsoidSpec {
    /// Body name.
    pub body: String,
    /// Centre in the body frame (m); default origin.
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Orientation of the ellipsoid's axes in the body frame, URDF roll-pitch-yaw (rad).
    #[serde(default)]
    pub rpy: [f64; 3],
    /// Semi-axes along the ellipsoid's x, y, z (m), each > 0.
    pub radii: [Positive; 3],
}

/// How a ligament's tension is found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum TensionSpec {
    /// An unknown tension >= 0 with the cost `weight lambda^2` (criterion units / N^2).
    Unknown {
        /// Default 1e-6.
        #[serde(default = "default_weight")]
        weight: NonNegative,
    },
    /// A known tension `stiffness (l - slack_length)` beyond the slack length, else zero.
    Passive {
        /// Slack length (m).
        slack_length: Positive,
        /// Stiffness (N/m).
        stiffness: NonNegative,
    },
}

impl Default for TensionSpec {
    fn default() -> Self {
        TensionSpec::Unknown {
            weight: default_weight(),
        }
    }
}

/// One constraint element of a model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ConstraintSpec {
    /// A point of one body pressed on an ellipsoid of another; unknown normal force >= 0.
    Contact {
        /// Name, unique among the constraints.
        name: String,
        /// The point (body name, position in the body frame, m).
        point: PointSpec,
        /// The ellipsoid (body name, centre and orientation, radii).
        surface: EllipsoidSpec,
        /// Weight of the squared normal force (criterion units / N^2); default 1e-6.
        #[serde(default = "default_weight")]
        weight: NonNegative,
    },
    /// A straight tension-only ligament between points of two bodies.
    Ligament {
        /// Name, unique among the constraints.
        name: String,
        /// One end (body name, position, m).
        from: PointSpec,
        /// The other end.
        to: PointSpec,
        /// Unknown (default, weight 1e-6) or passive.
        #[serde(default)]
        tension: TensionSpec,
    },
    /// A joint's reaction on one of its bodies within an elliptic cone fixed in that body.
    JointReaction {
        /// Name, unique among the constraints.
        name: String,
        /// The joint (by name).
        joint: String,
        /// The body the reaction acts on and the cone is fixed in: the joint's parent or child.
        body: String,
        /// The cone's axis in the body frame (any non-zero vector).
        axis: [f64; 3],
        /// A direction not parallel to the axis, body frame: its part perpendicular to the axis
        /// is the first half-angle's direction d1.
        reference: [f64; 3],
        /// Half-angles (rad) towards d1 and towards d2 = axis x d1, each in (0, pi/2).
        half_angles: (f64, f64),
    },
}

/// A build error with the text to find in the file (for its line and column).
pub(crate) struct Located {
    pub needle: String,
    pub error: Error,
}

fn at(needle: impl Into<String>, error: Error) -> Located {
    Located {
        needle: needle.into(),
        error,
    }
}

fn body(tree: &KinematicTree, name: &str, what: &str) -> Result<usize, Located> {
    tree.body_index(name).ok_or_else(|| {
        at(
            format!("\"{name}\""),
            Error::invalid(format!(
                "{what}: body `{name}` is not in the skeleton (its bodies: {})",
                tree.body_names().join(", ")
            )),
        )
    })
}

fn finite(values: &[f64], field: &str, what: &str) -> Result<(), Located> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(at(field, Error::invalid(format!("{what}: `{field}` must be finite"))))
    }
}

fn point(tree: &KinematicTree, p: &PointSpec, what: &str) -> Result<PathPoint, Located> {
    finite(&p.position, "position", what)?;
    Ok(PathPoint::new(body(tree, &p.body, what)?, Point3::from(p.position)))
}

impl ConstraintSpec {
    /// The element's name.
    pub fn name(&self) -> &str {
        match self {
            ConstraintSpec::Contact { name, .. }
            | ConstraintSpec::Ligament { name, .. }
            | ConstraintSpec::JointReaction { name, .. } => name,
        }
    }

    /// Builds the element on `tree`; errors name the element and what is wrong.
    pub fn build(&self, tree: &KinematicTree) -> Result<Box<dyn ConstraintElement>> {
        self.build_located(tree).map_err(|e| e.error)
    }

    pub(crate) fn build_located(&self, tree: &KinematicTree) -> Result<Box<dyn ConstraintElement>, Located> {
        match self {
            ConstraintSpec::Contact {
                name,
                point: p,
                surface,
                weight,
            } => {
                let what = format!("contact `{name}`");
                let p = point(tree, p, &what)?;
                let b = body(tree, &surface.body, &what)?;
                finite(&surface.xyz, "xyz", &what)?;
                finite(&surface.rpy, "rpy", &what)?;
                if p.body == b {
                    return Err(at(
                        "surface",
                        Error::invalid(format!("{what}: the point and the surface are in the same body")),
                    ));
                }
                let radii = Vector3::new(surface.radii[0].0, surface.radii[1].0, surface.radii[2].0);
                let pose = pose_from_xyz_rpy(surface.xyz, surface.rpy);
                let c = EllipsoidContact::new(tree, name.clone(), p, b, pose, radii, weight.0)
                    .map_err(|e| at("radii", e))?;
                Ok(Box::new(c))
            }
            ConstraintSpec::Ligament {
                name,
                from,
                to,
                tension,
            } => {
                let what = format!("ligament `{name}`");
                let (a, b) = (point(tree, from, &what)?, point(tree, to, &what)?);
                if a.body == b.body {
                    return Err(at(
                        "to",
                        Error::invalid(format!("{what}: both ends are in the same body")),
                    ));
                }
                let tension = match tension {
                    TensionSpec::Unknown { weight } => Tension::Unknown { weight: weight.0 },
                    TensionSpec::Passive {
                        slack_length,
                        stiffness,
                    } => Tension::Passive {
                        slack_length: slack_length.0,
                        stiffness: stiffness.0,
                    },
                };
                let l = Ligament::new(tree, name.clone(), a, b, tension).map_err(|e| at("tension", e))?;
                Ok(Box::new(l))
            }
            ConstraintSpec::JointReaction {
                name,
                joint,
                body: on,
                axis,
                reference,
                half_angles,
            } => {
                let what = format!("joint reaction `{name}`");
                let b = body(tree, on, &what)?;
                finite(axis, "axis", &what)?;
                finite(reference, "reference", &what)?;
                let needle = if tree.joints().iter().any(|j| &j.name == joint) {
                    if half_angles.0 > 0.0
                        && half_angles.0 < std::f64::consts::FRAC_PI_2
                        && half_angles.1 > 0.0
                        && half_angles.1 < std::f64::consts::FRAC_PI_2
                    {
                        "axis".to_string()
                    } else {
                        "half_angles".to_string()
                    }
                } else {
                    format!("\"{joint}\"")
                };
                let c = JointReactionCone::new(
                    tree,
                    name.clone(),
                    joint,
                    b,
                    Vector3::from(*axis),
                    Vector3::from(*reference),
                    *half_angles,
                )
                .map_err(|e| at(needle, e))?;
                Ok(Box::new(c))
            }
        }
    }
}
