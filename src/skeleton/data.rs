//! Per-solve work memory of a skeleton.

use nalgebra::Isometry3;

use super::rnea::TreeScratch;
use super::spatial::SpatialMotion;

use super::Skeleton;
use crate::linalg::solve_dense_in_place;
use crate::{Error, Result};

/// What changes from pose to pose: body poses and scratch space, sized once per skeleton.
#[derive(Debug, Clone)]
pub struct SkeletonData {
    /// World pose of every body, in the order of [`Skeleton::body_names`].
    pub body_poses: Vec<Isometry3<f64>>,
    /// Joint-space mass matrix, row-major, n x n (kg m^2 or kg).
    pub mass_matrix: Vec<f64>,
    /// Bias forces h(q, qd) (N m or N), dim n.
    pub bias: Vec<f64>,
    /// World-frame unit twist of every DOF at the current pose (dim n; filled by a kinematic
    /// tree): a point p fixed in a body that DOF k moves has dp/dq_k = w_k x p + v_k
    /// (`angular` = w_k, the world joint axis of a revolute joint; `linear` = v_k, the world
    /// axis of a prismatic joint, or p0 x w_k for a revolute axis through the world point p0;
    /// for a custom joint, column k of its motion subspace carried to the world).
    pub dof_motions: Vec<SpatialMotion>,
    /// Scratch of the kinematic tree's recursive algorithms (empty for other skeletons).
    pub(crate) tree: TreeScratch,
    /// Scratch vectors of dim n for the default forward dynamics.
    scratch_a: Vec<f64>,
    scratch_b: Vec<f64>,
    scratch_c: Vec<f64>,
    scratch_d: Vec<f64>,
}

impl SkeletonData {
    /// Work memory for `dofs` degrees of freedom and `bodies` bodies.
    pub fn new(dofs: usize, bodies: usize) -> Self {
        Self {
            body_poses: vec![Isometry3::identity(); bodies],
            mass_matrix: vec![0.0; dofs * dofs],
            bias: vec![0.0; dofs],
            dof_motions: vec![SpatialMotion::zero(); dofs],
            tree: TreeScratch::default(),
            scratch_a: vec![0.0; dofs],
            scratch_b: vec![0.0; dofs],
            scratch_c: vec![0.0; dofs],
            scratch_d: vec![0.0; dofs],
        }
    }

    /// Sizes the kinematic tree's scratch for `bodies` bodies and `dofs` DOFs (no-op when sized).
    pub(crate) fn ensure_tree(&mut self, bodies: usize, dofs: usize) {
        if self.tree.local_poses.len() != bodies || self.tree.subspaces.len() != dofs {
            self.tree = TreeScratch::new(bodies, dofs);
        }
        if self.body_poses.len() != bodies {
            self.body_poses = vec![Isometry3::identity(); bodies];
        }
        if self.dof_motions.len() != dofs {
            self.dof_motions = vec![SpatialMotion::zero(); dofs];
        }
    }

    /// Forward dynamics from inverse dynamics alone: M column k is ID(q, 0, e_k) - ID(q, 0, 0).
    pub(crate) fn forward_dynamics_by_columns<S: Skeleton + ?Sized>(
        &mut self,
        skeleton: &S,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        tau_ext: &[f64],
        qdd: &mut [f64],
    ) -> Result<()> {
        let n = q.len();
        let mut zero = std::mem::take(&mut self.scratch_a);
        let mut unit = std::mem::take(&mut self.scratch_b);
        let mut column = std::mem::take(&mut self.scratch_c);
        zero.iter_mut().for_each(|x| *x = 0.0);
        // bias h = ID(q, qd, 0, ext): what the skeleton needs to hold still in acceleration
        let mut bias = std::mem::take(&mut self.bias);
        skeleton.inverse_dynamics(q, qd, &zero, tau_ext, self, &mut bias);
        let mut gravity_only = std::mem::take(&mut self.scratch_d);
        skeleton.inverse_dynamics(q, &zero, &zero, &zero, self, &mut gravity_only);
        let mut mass = std::mem::take(&mut self.mass_matrix);
        for k in 0..n {
            unit.iter_mut().for_each(|x| *x = 0.0);
            unit[k] = 1.0;
            skeleton.inverse_dynamics(q, &zero, &unit, &zero, self, &mut column);
            for r in 0..n {
                mass[r * n + k] = column[r] - gravity_only[r];
            }
        }
        for r in 0..n {
            qdd[r] = tau[r] - bias[r];
        }
        let solved = solve_dense_in_place(&mut mass, qdd, n)
            .map_err(|_| Error::invalid("the mass matrix is singular: a body without mass or inertia moves freely"));
        self.bias = bias;
        self.mass_matrix = mass;
        self.scratch_a = zero;
        self.scratch_b = unit;
        self.scratch_c = column;
        self.scratch_d = gravity_only;
        solved
    }
}
