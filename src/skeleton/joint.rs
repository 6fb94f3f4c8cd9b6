//! Joints of a kinematic tree: how a child body moves relative to its parent.
//!
//! Each joint has at most one coordinate. A joint whose axes are functions of one coordinate
//! (OpenSim's CustomJoint with one coordinate) fits the same shape: a pose `X_J(q)`, a motion
//! subspace `S(q)` and a velocity-product term `c_J(q, qd)`; revolute and prismatic joints
//! are the special cases with constant `S` and `c_J = 0`.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use super::spatial::SpatialMotion;

/// The kind of a joint, with its axis in the joint frame.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum JointKind {
    /// Rotation by the coordinate q (rad) about `axis` (unit vector, joint frame).
    Revolute {
        /// Unit rotation axis in the joint frame.
        axis: Unit<Vector3<f64>>,
    },
    /// Translation by the coordinate q (m) along `axis` (unit vector, joint frame).
    Prismatic {
        /// Unit translation axis in the joint frame.
        axis: Unit<Vector3<f64>>,
    },
    /// No relative motion (a weld); no coordinate.
    Fixed,
}

impl JointKind {
    /// Number of coordinates of the joint (0 or 1).
    pub fn dof_count(&self) -> usize {
        match self {
            JointKind::Fixed => 0,
            _ => 1,
        }
    }

    /// Joint motion: the pose of the child frame in the joint frame at coordinate `q`
    /// (rad or m; ignored by a fixed joint).
    pub fn motion_pose(&self, q: f64) -> Isometry3<f64> {
        match self {
            JointKind::Revolute { axis } => {
                Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(axis, q))
            }
            JointKind::Prismatic { axis } => {
                Isometry3::from_parts(Translation3::from(axis.into_inner() * q), UnitQuaternion::identity())
            }
            JointKind::Fixed => Isometry3::identity(),
        }
    }

    /// Motion subspace S(q): the child's twist per unit coordinate rate, in the child frame
    /// (rad/rad and m/rad, or m/m). Zero for a fixed joint.
    pub fn motion_subspace(&self, _q: f64) -> SpatialMotion {
        match self {
            JointKind::Revolute { axis } => SpatialMotion::new(axis.into_inner(), Vector3::zeros()),
            JointKind::Prismatic { axis } => SpatialMotion::new(Vector3::zeros(), axis.into_inner()),
            JointKind::Fixed => SpatialMotion::zero(),
        }
    }

    /// Velocity-product acceleration c_J = (dS/dt) qd in the child frame (rad/s^2, m/s^2);
    /// zero for joints with a constant motion subspace.
    pub fn bias_acceleration(&self, _q: f64, _qd: f64) -> SpatialMotion {
        SpatialMotion::zero()
    }
}

/// A joint between a parent body and a child body.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name; for a joint with a coordinate, also the name of its degree of freedom.
    pub name: String,
    /// Name of the parent body.
    pub parent: String,
    /// Name of the child body.
    pub child: String,
    /// Pose of the joint frame in the parent body frame (m, rad); at q = 0 the child frame
    /// coincides with the joint frame.
    pub origin: Isometry3<f64>,
    /// Kind and axis.
    pub kind: JointKind,
    /// Range of the coordinate `(lower, upper)` (rad or m), if limited; informative only.
    pub limits: Option<(f64, f64)>,
}

impl Joint {
    /// A joint named `name` moving `child` relative to `parent`.
    pub fn new(
        name: impl Into<String>,
        parent: impl Into<String>,
        child: impl Into<String>,
        origin: Isometry3<f64>,
        kind: JointKind,
    ) -> Self {
        Self {
            name: name.into(),
            parent: parent.into(),
            child: child.into(),
            origin,
            kind,
            limits: None,
        }
    }

    /// Pose of the child body frame in the parent body frame at coordinate `q`.
    pub fn child_pose(&self, q: f64) -> Isometry3<f64> {
        self.origin * self.kind.motion_pose(q)
    }
}

/// A revolute joint kind about `axis` (any non-zero vector; normalised). `None` when zero.
pub fn revolute(axis: Vector3<f64>) -> Option<JointKind> {
    Unit::try_new(axis, 1e-12).map(|axis| JointKind::Revolute { axis })
}

/// A prismatic joint kind along `axis` (any non-zero vector; normalised). `None` when zero.
pub fn prismatic(axis: Vector3<f64>) -> Option<JointKind> {
    Unit::try_new(axis, 1e-12).map(|axis| JointKind::Prismatic { axis })
}
