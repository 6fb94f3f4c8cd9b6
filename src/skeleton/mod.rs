//! The skeleton: degrees of freedom, kinematics and (inverse) dynamics.
//!
//! A [`Skeleton`] is part of the immutable [`crate::Model`]; everything that changes from pose to
//! pose lives in a [`SkeletonData`] owned by the caller (MuJoCo's mjModel / mjData split).
//! The paper's one-joint limb is [`SingleJoint`]; kinematic trees come with the many-DOF work.

mod body;
mod custom_joint;
mod custom_spec;
mod data;
mod function;
mod joint;
mod rnea;
mod single_joint;
mod spatial;
mod tree;
mod tree_spec;
mod urdf;
pub use urdf::pose_from_xyz_rpy;

pub use body::Body;
pub use custom_joint::{SpatialTransform, TransformAxis, MAX_AXES, MAX_COORDINATES};
pub use custom_spec::{AxisSpec, FunctionSpec};
pub use data::SkeletonData;
pub use function::{CubicSpline, Function};
pub use joint::{prismatic, revolute, Joint, JointKind};
pub use single_joint::SingleJoint;
pub use spatial::{SpatialForce, SpatialInertia, SpatialMotion};
pub use tree::{KinematicTree, GRAVITY_Z_UP};
pub use tree_spec::{BodySpec, JointSpec, JointTypeSpec, TreeSpec};

use std::fmt;

/// Degrees of freedom and their dynamics: what the inverse method needs from a skeleton.
///
/// Dimensions: `n = dof_count()`; `q` (rad or m), `qd` (rad/s or m/s), `qdd` (rad/s^2 or m/s^2),
/// `tau_ext` and `tau` (N m or N), all of length `n`, ordered as [`Skeleton::dof_names`].
pub trait Skeleton: Send + Sync + fmt::Debug {
    /// Names of the degrees of freedom, in the order of every generalised vector.
    fn dof_names(&self) -> &[String];

    /// Number of degrees of freedom.
    fn dof_count(&self) -> usize {
        self.dof_names().len()
    }

    /// True when DOF `k` (index into [`Skeleton::dof_names`]) is an angle (rad), false when it
    /// is a translation (m): what a reader of a file in degrees (OpenSim's `inDegrees=yes`)
    /// must convert. The default says every DOF is an angle.
    fn dof_is_angle(&self, k: usize) -> bool {
        let _ = k;
        true
    }

    /// Names of the bodies muscle paths may attach to (empty for a skeleton without bodies).
    fn body_names(&self) -> &[String] {
        &[]
    }

    /// Work memory sized for this skeleton; reuse it for every sample.
    fn new_data(&self) -> SkeletonData {
        SkeletonData::new(self.dof_count(), self.body_names().len())
    }

    /// Forward kinematics: the body poses at `q` (dim n), written into `data.body_poses`.
    fn kinematics(&self, q: &[f64], data: &mut SkeletonData);

    /// Inverse dynamics: the net generalised forces `tau` (dim n) that produce the accelerations
    /// `qdd` at `q`, `qd` with the external generalised forces `tau_ext` acting as well.
    ///
    /// Contract: it leaves in `data` the kinematics of `q`, as [`Skeleton::kinematics`] would
    /// (the inverse computes the paths' geometry from them without a second kinematics pass).
    fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau_ext: &[f64],
        data: &mut SkeletonData,
        tau: &mut [f64],
    );

    /// Forward dynamics: the accelerations `qdd` (dim n) produced by the actuator generalised
    /// forces `tau` (dim n) with `tau_ext` acting as well.
    ///
    /// The default builds the mass matrix column by column from [`Skeleton::inverse_dynamics`]
    /// and solves `M qdd = tau - h(q, qd)`; skeletons with a faster algorithm override it.
    fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        tau_ext: &[f64],
        data: &mut SkeletonData,
        qdd: &mut [f64],
    ) -> crate::Result<()> {
        data.forward_dynamics_by_columns(self, q, qd, tau, tau_ext, qdd)
    }
}
