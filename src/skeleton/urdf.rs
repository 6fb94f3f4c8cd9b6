//! Reading a kinematic tree from URDF (via `urdf-rs`): links become bodies, joints keep their
//! origins, axes and limits, inertials give mass, centre of mass and inertia.
//!
//! URDF has no gravity; the tree gets [`GRAVITY_Z_UP`] (URDF's z-up convention), which a model
//! file may override with [`KinematicTree::with_gravity`]. The root link is fixed to the world.

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

use super::body::Body;
use super::joint::{prismatic, revolute, Joint, JointKind};
use super::tree::{KinematicTree, GRAVITY_Z_UP};
use crate::{Error, Location, Result};

/// The pose given by URDF's `xyz` (m) and `rpy` (rad; fixed-axis roll about x, then pitch
/// about y, then yaw about z).
pub fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

impl KinematicTree {
    /// Reads a tree from a URDF file; errors name the file and the links or joints involved.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        from_urdf(&text, path.to_path_buf())
    }

    /// Reads a tree from URDF text (`label` names it in error messages).
    pub fn from_urdf_str(text: &str, label: &str) -> Result<Self> {
        from_urdf(text, PathBuf::from(label))
    }
}

fn from_urdf(text: &str, file: PathBuf) -> Result<KinematicTree> {
    crate::io::check_well_formed(text, &file)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| Error::ModelSyntax {
        location: Location::new(file.clone(), 0, 0),
        message: format!("not a readable URDF: {e}"),
    })?;
    let invalid = |path: String, message: String| Error::ModelInvalid {
        file: file.clone(),
        path,
        message,
    };
    let mut bodies = Vec::with_capacity(robot.links.len());
    for link in &robot.links {
        let inertial = &link.inertial;
        let frame = pose_from_xyz_rpy(*inertial.origin.xyz, *inertial.origin.rpy);
        let i = &inertial.inertia;
        let in_frame = Matrix3::new(
            i.ixx, i.ixy, i.ixz, //
            i.ixy, i.iyy, i.iyz, //
            i.ixz, i.iyz, i.izz,
        );
        let r = frame.rotation.to_rotation_matrix();
        let inertia = r.matrix() * in_frame * r.matrix().transpose();
        let body = Body::new(
            link.name.clone(),
            inertial.mass.value,
            frame.translation.vector,
            inertia,
        );
        body.validate()
            .map_err(|e| invalid(format!("link '{}'", link.name), e.to_string()))?;
        bodies.push(body);
    }
    let mut joints = Vec::with_capacity(robot.joints.len());
    for j in &robot.joints {
        let where_ = format!("joint '{}'", j.name);
        if j.mimic.is_some() {
            return Err(invalid(where_, "mimic joints are not supported".into()));
        }
        let axis = Vector3::from(*j.axis.xyz);
        if !axis.iter().all(|v| v.is_finite()) {
            return Err(invalid(
                where_,
                format!(
                    "the axis ({}, {}, {}) must be three finite numbers",
                    axis[0], axis[1], axis[2]
                ),
            ));
        }
        let zero_axis = || {
            invalid(
                where_.clone(),
                "the axis is the zero vector: expected a direction".into(),
            )
        };
        let kind = match j.joint_type {
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => revolute(axis).ok_or_else(zero_axis)?,
            urdf_rs::JointType::Prismatic => prismatic(axis).ok_or_else(zero_axis)?,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            ref other => {
                return Err(invalid(
                    where_,
                    format!(
                        "joint type {other:?} is not supported (revolute, continuous, \
                         prismatic and fixed are)"
                    ),
                ))
            }
        };
        let mut joint = Joint::new(
            j.name.clone(),
            j.parent.link.clone(),
            j.child.link.clone(),
            pose_from_xyz_rpy(*j.origin.xyz, *j.origin.rpy),
            kind,
        );
        let limited = matches!(
            j.joint_type,
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Prismatic
        );
        if limited && j.limit.lower < j.limit.upper {
            joint.limits = Some((j.limit.lower, j.limit.upper));
        }
        joints.push(joint);
    }
    KinematicTree::new(bodies, joints, Vector3::from(GRAVITY_Z_UP)).map_err(|e| invalid("robot".into(), e.to_string()))
}
