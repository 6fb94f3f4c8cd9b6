//! A kinematic tree written inline (in the RON model file): plain serde data, built into a
//! [`KinematicTree`] with the same checks as a URDF.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::body::Body;
use super::custom_spec::{build_custom, AxisSpec};
use super::joint::{prismatic, revolute, Joint, JointKind};
use super::tree::{KinematicTree, GRAVITY_Z_UP};
use super::urdf::pose_from_xyz_rpy;
use crate::{Error, Result};

fn default_gravity() -> [f64; 3] {
    GRAVITY_Z_UP
}

/// An inline skeleton: bodies, joints and gravity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TreeSpec {
    /// Gravity in the world frame (m/s^2); default `(0, 0, -9.80665)`.
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    /// The bodies; the one that is no joint's child is the root, fixed to the world.
    pub bodies: Vec<BodySpec>,
    /// The joints, one per non-root body.
    #[serde(default)]
    pub joints: Vec<JointSpec>,
    /// Bodies whose inertia is taken as given although its principal moments break the
    /// triangle inequality (as OpenSim accepts it; set by the `.osim` importer, which notes
    /// why); default none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inertia_as_given: Vec<String>,
}

/// One body of a [`TreeSpec`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Name, referred to by joints and muscle paths.
    pub name: String,
    /// Mass (kg); default 0.
    #[serde(default)]
    pub mass: f64,
    /// Centre of mass in the body frame (m); default origin.
    #[serde(default)]
    pub com: [f64; 3],
    /// Inertia about the centre of mass in body axes (kg m^2), URDF order
    /// `(ixx, ixy, ixz, iyy, iyz, izz)`; default zero.
    #[serde(default)]
    pub inertia: [f64; 6],
}

/// The kind of a [`JointSpec`], with its axis in the joint frame (any non-zero vector).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum JointTypeSpec {
    /// Rotation (rad) about `axis`.
    Revolute {
        /// Rotation axis, joint frame.
        axis: [f64; 3],
    },
    /// Translation (m) along `axis`.
    Prismatic {
        /// Translation axis, joint frame.
        axis: [f64; 3],
    },
    /// A weld.
    Fixed,
    /// A custom joint (OpenSim's CustomJoint): up to three rotations applied in sequence
    /// (body-fixed) and up to three translations along joint-frame axes, each a function of one
    /// of the joint's coordinates (docs/skeleton-and-paths.md).
    Custom {
        /// Names of the joint's coordinates, which are its DOF names.
        coordinates: Vec<String>,
        /// Rotations (rad), at most 3; default none.
        #[serde(default)]
        rotations: Vec<AxisSpec>,
        /// Translations (m), at most 3; default none.
        #[serde(default)]
        translations: Vec<AxisSpec>,
    },
}

/// One joint of a [`TreeSpec`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Name; also the DOF name for a revolute or prismatic joint (a custom joint's DOFs are
    /// named by its coordinates).
    pub name: String,
    /// Parent body name.
    pub parent: String,
    /// Child body name.
    pub child: String,
    /// Position of the joint frame in the parent body frame (m); default origin.
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Orientation of the joint frame in the parent frame, URDF roll-pitch-yaw (rad).
    #[serde(default)]
    pub rpy: [f64; 3],
    /// Kind and axis.
    pub kind: JointTypeSpec,
    /// Range `(lower, upper)` of the coordinate (rad or m), informative.
    #[serde(default)]
    pub limits: Option<(f64, f64)>,
}

impl TreeSpec {
    /// Builds the tree; errors name the body or joint at fault.
    pub fn build(&self) -> Result<KinematicTree> {
        let bodies = self
            .bodies
            .iter()
            .map(|b| {
                let [xx, xy, xz, yy, yz, zz] = b.inertia;
                let mut body = Body::new(
                    b.name.clone(),
                    b.mass,
                    Vector3::from(b.com),
                    Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
                );
                body.inertia_as_given = self.inertia_as_given.contains(&b.name);
                body
            })
            .collect();
        let mut joints = Vec::with_capacity(self.joints.len());
        for j in &self.joints {
            let zero = || Error::invalid(format!("joint '{}': the axis is the zero vector", j.name));
            let kind = match &j.kind {
                JointTypeSpec::Revolute { axis } => revolute(Vector3::from(*axis)).ok_or_else(zero)?,
                JointTypeSpec::Prismatic { axis } => prismatic(Vector3::from(*axis)).ok_or_else(zero)?,
                JointTypeSpec::Fixed => JointKind::Fixed,
                JointTypeSpec::Custom {
                    coordinates,
                    rotations,
                    translations,
                } => build_custom(&j.name, coordinates, rotations, translations)?,
            };
            let mut joint = Joint::new(
                j.name.clone(),
                j.parent.clone(),
                j.child.clone(),
                pose_from_xyz_rpy(j.xyz, j.rpy),
                kind,
            );
            joint.limits = j.limits;
            joints.push(joint);
        }
        KinematicTree::new(bodies, joints, Vector3::from(self.gravity))
    }
}
