//! Muscle paths (joint geometry): musculotendon length and moment arms at a pose.
//!
//! A path is part of the immutable model; it reads the pose from the skeleton's
//! [`crate::skeleton::SkeletonData`] (filled by [`crate::skeleton::Skeleton::kinematics`]).
//! The paper's path is [`ConstantMomentArms`]; via points and wrapping come with the many-DOF work.

mod attachment;
mod constant;
mod geometry_path;
pub mod opensim;
mod path_spec;
mod polyline;
mod report;
mod via_points;
pub mod wrap;
mod wrapped_path;

pub use attachment::PathPoint;
pub use constant::ConstantMomentArms;
pub use geometry_path::{GeometryPath, GeometryPathWrap};
pub use path_spec::{ObstacleSpec, PathSpec, PathWrapSpec, PointSpec, ShapeSpec};
pub use polyline::{pull_on, PolylineKind, PolylinePoint};
pub use report::geometry_table;
pub use via_points::ViaPointPath;
pub use wrapped_path::{PathWrap, WrappedPath};

use std::fmt;

use crate::skeleton::SkeletonData;

/// Length and moment arms of one musculotendon path.
///
/// Sign convention: the moment arm about DOF k is `r_k = -dl/dq_k` (m, or dimensionless for a
/// translational DOF), so a muscle that shortens when q_k grows has a positive moment arm and
/// its force F adds `r_k F` to the generalised force of DOF k.
pub trait MusclePath: Send + Sync + fmt::Debug {
    /// The DOFs (indices into the skeleton's DOFs) whose moment arm may be non-zero; this sets
    /// the sparsity of the moment-arm matrix and must not change with the pose.
    fn spanned_dofs(&self) -> &[usize];

    /// The musculotendon length l_m (m) at pose `q`, and the moment arms about every DOF of the
    /// skeleton written into `moment_arms` (dim n; zero where the path does not span the DOF).
    /// `data` holds the body poses of `q`, already computed by the skeleton.
    fn evaluate(&self, q: &[f64], data: &SkeletonData, moment_arms: &mut [f64]) -> f64;

    /// The path in the world at the pose held in `data`, written into `out` (cleared first):
    /// origin, via points, the contact points of each wrap, insertion, each with the body its
    /// force acts on. Consecutive points are joined by straight segments, except between the
    /// two contacts of one wrap (an arc over the obstacle, both on the obstacle's body).
    ///
    /// What a drawing shows and what the pull of the muscle on a body needs: a tension F pulls
    /// each point towards its neighbours along the segments (the arc's pulls cancel on its
    /// body). A path without points in bodies (constant moment arms) leaves `out` empty.
    fn polyline(&self, data: &SkeletonData, out: &mut Vec<PolylinePoint>) {
        let _ = data;
        out.clear();
    }

    /// [`MusclePath::evaluate`] and [`MusclePath::polyline`] at one pose: what a sample with
    /// constraint elements needs (their cones read the muscles' pulls). A path whose two
    /// share their work (OpenSim's wrapping) computes it once here.
    fn evaluate_with_polyline(
        &self,
        q: &[f64],
        data: &SkeletonData,
        moment_arms: &mut [f64],
        out: &mut Vec<PolylinePoint>,
    ) -> f64 {
        let length = self.evaluate(q, data, moment_arms);
        self.polyline(data, out);
        length
    }
}
