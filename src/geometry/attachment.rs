//! Points fixed in bodies, and which DOFs move them: the common ground of via-point and
//! wrapping paths and of their analytic moment arms.
//!
//! A point p fixed in a body moved by DOF k has `dp/dq_k = w_k x p + v_k`, with the DOF's world
//! twist (w_k, v_k) from [`SkeletonData::dof_motions`]. A path's length l depends on its points
//! (and obstacles) only, so `dl/dq_k = sum over points of (dl/dp) . dp/dq_k`, where dl/dp is
//! the sum of the unit vectors of the segments meeting at p, pointing towards p.

use nalgebra::{Point3, Vector3};

use crate::skeleton::{KinematicTree, Skeleton, SkeletonData};
use crate::{Error, Result};

/// A point fixed in a body: origin, via point or insertion of a muscle path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// Index of the body (into the skeleton's body names).
    pub body: usize,
    /// Position in the body frame (m).
    pub position: Point3<f64>,
}

impl PathPoint {
    /// A point at `position` (m) in body `body`.
    pub fn new(body: usize, position: Point3<f64>) -> Self {
        Self { body, position }
    }

    /// The world position (m) at the pose held in `data`.
    pub fn world(&self, data: &SkeletonData) -> Point3<f64> {
        data.body_poses[self.body] * self.position
    }
}

/// Which of the DOFs a path spans move each body the path uses.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DofCoupling {
    /// The spanned DOFs: those that move some, but not all, of the bodies.
    pub dofs: Vec<usize>,
    bodies: Vec<usize>,
    /// `moves[slot * dofs.len() + i]`: DOF `dofs[i]` moves body `bodies[slot]`.
    moves: Vec<bool>,
}

impl DofCoupling {
    /// The coupling of the bodies `used` (indices, repeats allowed); errors on a bad index.
    pub fn new(tree: &KinematicTree, used: &[usize]) -> Result<Self> {
        let nb = tree.body_names().len();
        let mut bodies: Vec<usize> = Vec::new();
        for &b in used {
            if b >= nb {
                return Err(Error::invalid(format!(
                    "body index {b} is out of range: the skeleton has {nb} bodies"
                )));
            }
            if !bodies.contains(&b) {
                bodies.push(b);
            }
        }
        let dofs: Vec<usize> = (0..tree.dof_count())
            .filter(|&k| {
                let moved = bodies.iter().filter(|&&b| tree.dof_moves_body(k, b)).count();
                moved > 0 && moved < bodies.len()
            })
            .collect();
        let mut moves = Vec::with_capacity(bodies.len() * dofs.len());
        for &b in &bodies {
            moves.extend(dofs.iter().map(|&k| tree.dof_moves_body(k, b)));
        }
        Ok(Self { dofs, bodies, moves })
    }

    /// The slot of body `body` (which must be one of the bodies given to [`DofCoupling::new`]).
    pub fn slot(&self, body: usize) -> usize {
        self.bodies.iter().position(|&b| b == body).unwrap_or(0)
    }

    /// Adds to the moment arms (r_k = -dl/dq_k) the share of a world point `p` (m) of the body
    /// in `slot`, where the length changes by `grad . dp` (grad dimensionless); the motion is
    /// taken relative to the body in `relative_to` (an obstacle's body), if any.
    pub fn add(
        &self,
        slot: usize,
        relative_to: Option<usize>,
        p: &Point3<f64>,
        grad: &Vector3<f64>,
        data: &SkeletonData,
        moment_arms: &mut [f64],
    ) {
        let nd = self.dofs.len();
        for (i, &k) in self.dofs.iter().enumerate() {
            let own = self.moves[slot * nd + i] as i32;
            let other = relative_to.map_or(0, |r| self.moves[r * nd + i] as i32);
            if own != other {
                let dl = grad.dot(&data.dof_motions[k].point_velocity(p));
                moment_arms[k] -= f64::from(own - other) * dl;
            }
        }
    }
}

/// Unit vector from `from` to `to`, or zero for coinciding points (a degenerate segment has no
/// direction, and its length is stationary there: its share of the moment arm is zero).
pub(crate) fn unit_or_zero(from: &Point3<f64>, to: &Point3<f64>) -> (f64, Vector3<f64>) {
    let d = to - from;
    let l = d.norm();
    if l > 1e-15 {
        (l, d / l)
    } else {
        (l, Vector3::zeros())
    }
}
