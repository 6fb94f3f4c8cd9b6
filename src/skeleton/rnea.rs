//! The recursive Newton-Euler algorithm (Featherstone 2008, Table 5.1) on a kinematic tree,
//! in body frames, with gravity as a fictitious upward acceleration of the root.

use nalgebra::Isometry3;

use super::spatial::{SpatialForce, SpatialMotion};
use super::tree::KinematicTree;
use super::SkeletonData;

/// Scratch of the tree's recursive algorithms, one entry per body (body frames).
#[derive(Debug, Clone, Default)]
pub(crate) struct TreeScratch {
    /// Pose of each body frame in its parent's frame.
    pub local_poses: Vec<Isometry3<f64>>,
    /// Motion subspace column of each DOF, in the frame of the body its joint moves (dim n).
    pub subspaces: Vec<SpatialMotion>,
    /// Spatial velocity of each body, body frame.
    pub velocities: Vec<SpatialMotion>,
    /// Spatial acceleration of each body (including the fictitious -gravity), body frame.
    pub accelerations: Vec<SpatialMotion>,
    /// Net force transmitted by each body's joint, body frame.
    pub forces: Vec<SpatialForce>,
}

impl TreeScratch {
    pub(crate) fn new(bodies: usize, dofs: usize) -> Self {
        Self {
            local_poses: vec![Isometry3::identity(); bodies],
            subspaces: vec![SpatialMotion::zero(); dofs],
            velocities: vec![SpatialMotion::zero(); bodies],
            accelerations: vec![SpatialMotion::zero(); bodies],
            forces: vec![SpatialForce::zero(); bodies],
        }
    }
}

/// Inverse dynamics by recursive Newton-Euler.
///
/// - `q`, `qd`, `qdd`: coordinates (rad or m), rates, accelerations, each dim n
/// - `wrenches`: optional external wrench per body, dim nb, world frame about the world origin
/// - `tau`: output generalised forces (N m or N), dim n
///
/// Also leaves the kinematics of `q` in `data` (body poses, DOF twists).
pub(crate) fn rnea(
    tree: &KinematicTree,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    wrenches: Option<&[SpatialForce]>,
    data: &mut SkeletonData,
    tau: &mut [f64],
) {
    tree.update_kinematics(q, data);
    let nb = tree.bodies().len();
    let s = &mut data.tree;
    s.velocities[0] = SpatialMotion::zero();
    s.accelerations[0] = SpatialMotion::new(nalgebra::Vector3::zeros(), -tree.gravity());
    s.forces[0] = SpatialForce::zero();
    for b in 1..nb {
        let p = tree.parent_of(b).unwrap_or(0);
        let x = s.local_poses[b];
        let mut v = s.velocities[p].to_child(&x);
        let mut a = s.accelerations[p].to_child(&x);
        let dofs = tree.body_dofs(b);
        if !dofs.is_empty() {
            let mut vj = SpatialMotion::zero();
            let mut s_qdd = SpatialMotion::zero();
            for k in dofs.clone() {
                vj = vj.add(&s.subspaces[k].scale(qd[k]));
                s_qdd = s_qdd.add(&s.subspaces[k].scale(qdd[k]));
            }
            v = v.add(&vj);
            let cj = tree.joint_of_body(b).map_or(SpatialMotion::zero(), |j| {
                j.kind.bias_acceleration_at(&q[dofs.clone()], &qd[dofs.clone()])
            });
            a = a.add(&s_qdd).add(&cj).add(&v.cross_motion(&vj));
        }
        let inertia = tree.bodies()[b].spatial_inertia();
        let mut f = inertia.momentum(&a).add(&v.cross_force(&inertia.momentum(&v)));
        if let Some(w) = wrenches {
            f = f.sub(&w[b].to_child(&data.body_poses[b]));
        }
        s.velocities[b] = v;
        s.accelerations[b] = a;
        s.forces[b] = f;
    }
    for b in (1..nb).rev() {
        let f = s.forces[b];
        for k in tree.body_dofs(b) {
            tau[k] = f.dot(&s.subspaces[k]);
        }
        let p = tree.parent_of(b).unwrap_or(0);
        let fp = f.to_parent(&s.local_poses[b]);
        s.forces[p] = s.forces[p].add(&fp);
    }
}

impl SkeletonData {
    /// The spatial force (world frame, moment about the world origin; N m, N) that the joint of
    /// body `body` transmits from its parent to the subtree of `body` at the last inverse
    /// dynamics of a [`KinematicTree`]: everything the subtree needs besides gravity and the
    /// external wrenches given to it, i.e. the joint's reaction plus the pulls of the muscles
    /// and other forces acting on the subtree from outside. `None` for an index out of range or
    /// memory that no tree has used.
    pub fn transmitted_force(&self, body: usize) -> Option<SpatialForce> {
        let f = self.tree.forces.get(body)?;
        let pose = self.body_poses.get(body)?;
        Some(f.to_parent(pose))
    }
}
