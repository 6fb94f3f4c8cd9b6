//! Joints of a kinematic tree: how a child body moves relative to its parent.
//!
//! A joint with k coordinates q (k = 0 for a weld, 1 for revolute and prismatic joints, up to 6
//! for a [`JointKind::Custom`] joint) has a pose `X_J(q)` of the child frame in the joint frame,
//! a motion subspace `S(q)` (6 x k, child frame: the child's twist is `S qd`) and a
//! velocity-product term `c_J(q, qd)` (the derivative of S's child-frame components, times qd).
//! Revolute and prismatic joints have a constant `S` and `c_J = 0` (the fast path); a custom
//! joint (OpenSim's CustomJoint) has rotations and translations that are functions of its
//! coordinates (see [`SpatialTransform`] for the convention and the equations).
//!
//! The scalar methods (`motion_pose(q)`, ...) serve single-coordinate joints; the slice methods
//! (`motion_pose_at(q)`, ...) serve every kind.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use super::custom_joint::{SpatialTransform, MAX_COORDINATES};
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
    /// Rotations and translations as functions of the joint's own coordinates (OpenSim's
    /// CustomJoint); its coordinates name its DOFs.
    Custom(SpatialTransform),
}

impl JointKind {
    /// Number of coordinates of the joint (0 for a weld, 1 for revolute and prismatic joints).
    pub fn dof_count(&self) -> usize {
        match self {
            JointKind::Fixed => 0,
            JointKind::Custom(t) => t.dof_count(),
            _ => 1,
        }
    }

    /// Joint motion: the pose of the child frame in the joint frame at coordinate `q`
    /// (rad or m; ignored by a fixed joint). A custom joint takes `q` as its first coordinate
    /// and 0 for the others; use [`JointKind::motion_pose_at`] for several coordinates.
    pub fn motion_pose(&self, q: f64) -> Isometry3<f64> {
        match self {
            JointKind::Revolute { axis } => {
                Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(axis, q))
            }
            JointKind::Prismatic { axis } => {
                Isometry3::from_parts(Translation3::from(axis.into_inner() * q), UnitQuaternion::identity())
            }
            JointKind::Fixed => Isometry3::identity(),
            JointKind::Custom(t) => t.pose(&first_only(q)),
        }
    }

    /// Motion subspace S(q): the child's twist per unit coordinate rate, in the child frame
    /// (rad/rad and m/rad, or m/m). Zero for a fixed joint; the first column for a custom
    /// joint (its first coordinate at `q`, the others at 0).
    pub fn motion_subspace(&self, q: f64) -> SpatialMotion {
        match self {
            JointKind::Revolute { axis } => SpatialMotion::new(axis.into_inner(), Vector3::zeros()),
            JointKind::Prismatic { axis } => SpatialMotion::new(Vector3::zeros(), axis.into_inner()),
            JointKind::Fixed => SpatialMotion::zero(),
            JointKind::Custom(t) => {
                let mut columns = [SpatialMotion::zero(); MAX_COORDINATES];
                t.motion(&first_only(q), &mut columns[..t.dof_count()]);
                columns[0]
            }
        }
    }

    /// Velocity-product acceleration c_J = (dS/dt) qd in the child frame (rad/s^2, m/s^2);
    /// zero for joints with a constant motion subspace. A custom joint moves along its first
    /// coordinate only (the others at 0, at rest).
    pub fn bias_acceleration(&self, q: f64, qd: f64) -> SpatialMotion {
        match self {
            JointKind::Custom(t) => t.bias_acceleration(&first_only(q), &first_only(qd)),
            _ => SpatialMotion::zero(),
        }
    }

    /// The pose of the child frame in the joint frame at the coordinates `q` (dim
    /// [`JointKind::dof_count`]; rad or m).
    pub fn motion_pose_at(&self, q: &[f64]) -> Isometry3<f64> {
        match self {
            JointKind::Custom(t) => t.pose(q),
            _ => self.motion_pose(q.first().copied().unwrap_or(0.0)),
        }
    }

    /// The motion subspace at `q`: `columns[j]` (dim k) is the child's twist per unit rate of
    /// coordinate j, in the child frame.
    pub fn motion_subspace_at(&self, q: &[f64], columns: &mut [SpatialMotion]) {
        self.motion_at(q, columns);
    }

    /// Velocity-product acceleration c_J (rad/s^2, m/s^2, child frame) at `q`, `qd` (dim k).
    pub fn bias_acceleration_at(&self, q: &[f64], qd: &[f64]) -> SpatialMotion {
        match self {
            JointKind::Custom(t) => t.bias_acceleration(q, qd),
            _ => SpatialMotion::zero(),
        }
    }

    /// Pose and motion subspace at `q` in one pass (what the tree's kinematics needs).
    pub(crate) fn motion_at(&self, q: &[f64], columns: &mut [SpatialMotion]) -> Isometry3<f64> {
        match self {
            JointKind::Custom(t) => t.motion(q, columns),
            JointKind::Fixed => Isometry3::identity(),
            _ => {
                let q0 = q.first().copied().unwrap_or(0.0);
                columns[0] = self.motion_subspace(q0);
                self.motion_pose(q0)
            }
        }
    }
}

/// Coordinates with the first at `q` and the others at 0.
fn first_only(q: f64) -> [f64; MAX_COORDINATES] {
    let mut all = [0.0; MAX_COORDINATES];
    all[0] = q;
    all
}

/// A joint between a parent body and a child body.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name; for a revolute or prismatic joint, also the name of its degree of freedom.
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
    /// Range of the coordinate `(lower, upper)` (rad or m) of a single-coordinate joint, if
    /// limited; informative only.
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

    /// Pose of the child body frame in the parent body frame at the coordinates `q` (dim k).
    pub fn child_pose_at(&self, q: &[f64]) -> Isometry3<f64> {
        self.origin * self.kind.motion_pose_at(q)
    }

    /// Names of the joint's DOFs: its coordinates for a custom joint, its own name for a
    /// revolute or prismatic joint, none for a weld.
    pub fn dof_names(&self) -> Vec<&str> {
        match &self.kind {
            JointKind::Custom(t) => t.coordinates().iter().map(String::as_str).collect(),
            JointKind::Fixed => Vec::new(),
            _ => vec![self.name.as_str()],
        }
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
