//! Constraint elements: what adds unknowns and constraints to each sample's load sharing.
//!
//! Load sharing alone solves `min J(F) s.t. R F = T, F_lb <= F <= F_ub`. An element adds
//! *actions*, pairs of equal and opposite forces on two bodies along one line (a contact's normal
//! force, a ligament's tension), and *cones*, second-order cones over an affine map of all the
//! programme's variables (a joint reaction within the glenoid rim). The programme becomes
//!
//! ```text
//! min J(F) + sum_j (1/2 h_j lambda_j^2 + g_j lambda_j)
//! s.t. R F + C lambda = T - tau_known,  F_lb <= F <= F_ub,  lambda_lb <= lambda <= lambda_ub,
//!      b_c - A_c [F; lambda] in SOC(dim_c)  for every cone c
//! ```
//!
//! with one column of C per unknown action: the generalised force of its force pair per unit
//! magnitude, from the DOFs' world twists. A known action (a passive ligament) is a generalised
//! force moved to the right-hand side. Structure (which bodies, which DOFs, cone sizes) is fixed
//! when the element is built; numbers are written at every sample into preallocated buffers by
//! [`ConstraintSet::fill_sample`]. docs/constraints.md has the equations of each element.

mod contact;
mod ligament;
mod reaction;
mod set;
mod spec;

pub use contact::EllipsoidContact;
pub use ligament::{Ligament, Tension};
pub use reaction::JointReactionCone;
pub use set::{ConeContext, ConstraintLayout, ConstraintSet, SampleConstraints};
pub use spec::{ConstraintSpec, EllipsoidSpec, TensionSpec};

use std::fmt;

use nalgebra::{Point3, Vector3};

use crate::skeleton::{KinematicTree, Skeleton, SkeletonData};
use crate::{Error, Result};

/// How an action's magnitude is set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActionKind {
    /// An unknown of the programme, with or without a lower and an upper bound (structure; the
    /// bounds' values are written per sample).
    Unknown {
        /// The unknown has a lower bound.
        lower: bool,
        /// The unknown has an upper bound.
        upper: bool,
    },
    /// A known magnitude (N), written per sample; its generalised force goes to the right-hand
    /// side.
    Known,
}

/// The structure of one action: a force `lambda d` on `bodies[0]` at one point and `-lambda d`
/// on `bodies[1]` at another, both on one line along the unit direction d (so a DOF that moves
/// both bodies feels nothing). Built once with the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionDecl {
    /// Name (for messages and output columns), e.g. `scapulothoracic.normal`.
    pub name: String,
    /// The two bodies (indices into the skeleton's bodies).
    pub bodies: [usize; 2],
    /// Unknown or known.
    pub kind: ActionKind,
    /// The DOFs that move exactly one of the bodies, with whether they move body 0 and body 1.
    coupling: Vec<(usize, bool, bool)>,
}

impl ActionDecl {
    /// The action `name` between `bodies` on `tree`; errors on a body index out of range.
    pub fn new(tree: &KinematicTree, name: impl Into<String>, bodies: [usize; 2], kind: ActionKind) -> Result<Self> {
        let nb = tree.body_names().len();
        if let Some(b) = bodies.iter().find(|&&b| b >= nb) {
            return Err(Error::invalid(format!(
                "body index {b} is out of range: the skeleton has {nb} bodies"
            )));
        }
        let coupling = (0..tree.dof_count())
            .map(|k| (k, tree.dof_moves_body(k, bodies[0]), tree.dof_moves_body(k, bodies[1])))
            .filter(|&(_, a, b)| a != b)
            .collect();
        Ok(Self {
            name: name.into(),
            bodies,
            kind,
            coupling,
        })
    }

    /// The DOFs whose generalised force the action may change (ascending).
    pub fn spanned_dofs(&self) -> impl Iterator<Item = usize> + '_ {
        self.coupling.iter().map(|c| c.0)
    }

    /// The generalised force (N m or N per unit magnitude) on each spanned DOF, in the order of
    /// [`ActionDecl::spanned_dofs`], of the action's force pair at this sample:
    /// `tau_k = d . (dp_0/dq_k) - d . (dp_1/dq_k)`, each term only where DOF k moves that body.
    pub(crate) fn generalised_forces<'a>(
        &'a self,
        sample: &'a ActionSample,
        data: &'a SkeletonData,
    ) -> impl Iterator<Item = f64> + 'a {
        self.coupling.iter().map(move |&(k, a, b)| {
            let twist = &data.dof_motions[k];
            let mut tau = 0.0;
            if a {
                tau += sample.direction.dot(&twist.point_velocity(&sample.points[0]));
            }
            if b {
                tau -= sample.direction.dot(&twist.point_velocity(&sample.points[1]));
            }
            tau
        })
    }
}

/// One action's numbers at one sample (written by [`ConstraintElement::fill_actions`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActionSample {
    /// World points (m) where the force acts on body 0 and on body 1.
    pub points: [Point3<f64>; 2],
    /// World unit direction d of the force on body 0 (body 1 gets -d); zero when undefined.
    pub direction: Vector3<f64>,
    /// Lower bound of an unknown (N); ignored when the unknown has none.
    pub lower: f64,
    /// Upper bound of an unknown (N); ignored when the unknown has none.
    pub upper: f64,
    /// h (criterion units / N^2) of the unknown's cost `1/2 h lambda^2 + g lambda`.
    pub hessian: f64,
    /// g (criterion units / N) of the unknown's cost.
    pub gradient: f64,
    /// The magnitude of a known action (N).
    pub value: f64,
}

impl Default for ActionSample {
    fn default() -> Self {
        Self {
            points: [Point3::origin(); 2],
            direction: Vector3::zeros(),
            lower: 0.0,
            upper: f64::INFINITY,
            hessian: 0.0,
            gradient: 0.0,
            value: 0.0,
        }
    }
}

/// One cone's numbers at one sample: the cone holds `s = offset - matrix x` in the second-order
/// cone `s_0 >= |(s_1, ..., s_{dim-1})|`, with x = [F (N, muscles); lambda (N, unknowns)].
#[derive(Debug, Clone, PartialEq)]
pub struct ConeSample {
    /// Dimension of the cone (rows).
    pub dim: usize,
    /// The map A, dim rows x variables, row-major (units of s per N).
    pub matrix: Vec<f64>,
    /// b, dim rows (units of s).
    pub offset: Vec<f64>,
}

impl ConeSample {
    /// `s_0 - |s_rest|` at the variables `x` (>= 0 inside the cone), and `|s|` for a scale.
    pub fn margin(&self, x: &[f64]) -> (f64, f64) {
        let nv = x.len();
        let (mut head, mut rest, mut norm) = (0.0, 0.0, 0.0);
        for r in 0..self.dim {
            let row = &self.matrix[r * nv..(r + 1) * nv];
            let s = self.offset[r] - row.iter().zip(x).map(|(a, v)| a * v).sum::<f64>();
            if r == 0 {
                head = s;
            } else {
                rest += s * s;
            }
            norm += s * s;
        }
        (head - rest.sqrt(), norm.sqrt())
    }
}

/// An element that adds unknowns, known forces and cones to each sample's load sharing.
///
/// Structure ([`ConstraintElement::actions`], [`ConstraintElement::cones`]) is fixed when the
/// element is built; [`ConstraintSet::fill_sample`] calls `fill_actions` for every element, then
/// `fill_cones` with every action's numbers known.
pub trait ConstraintElement: Send + Sync + fmt::Debug {
    /// The element's name, unique in a model.
    fn name(&self) -> &str;

    /// The element's actions (structure).
    fn actions(&self) -> &[ActionDecl];

    /// The dimensions of the element's second-order cones (structure); default none.
    fn cones(&self) -> &[usize] {
        &[]
    }

    /// Writes this sample's numbers of the actions (one entry per declared action) at the pose
    /// held in `data` (body poses and DOF twists of the sample); default nothing (an element
    /// with cones only).
    fn fill_actions(&self, data: &SkeletonData, out: &mut [ActionSample]) {
        let _ = (data, out);
    }

    /// Writes this sample's cones (one entry per declared cone, sized by the set); default none.
    fn fill_cones(&self, context: &ConeContext<'_>, out: &mut [ConeSample]) {
        let _ = (context, out);
    }

    /// For the forward model: the signed gap (m) of the unilateral contact whose normal force
    /// is action `action`, at the pose held in `data` (body poses and DOF twists): > 0 apart,
    /// < 0 penetrating, with d gap / dt = sum_k C_k q'_k for the action's generalised-force
    /// column C (so the normal force is the multiplier of the constraint gap >= 0). `None`
    /// (the default): the action is no contact, and a forward simulation needs its magnitude
    /// from a law (a known action) or prescribed.
    fn gap(&self, data: &SkeletonData, action: usize) -> Option<f64> {
        let _ = (data, action);
        None
    }

    /// For the forward model: the length (m) that action `action`'s tension shortens (a
    /// ligament's), at the pose held in `data`, with d length / dt = -sum_k C_k q'_k for the
    /// action's generalised-force column C, so that a tension-only tie `length <= L(t)` has the
    /// tension as its multiplier ([`crate::forward::LengthLimit`]). `None` (the default): the
    /// action has no such length.
    fn length(&self, data: &SkeletonData, action: usize) -> Option<f64> {
        let _ = (data, action);
        None
    }
}

/// `v / |v|`, or zero for a (near) zero vector.
pub(crate) fn unit_or_zero(v: Vector3<f64>) -> Vector3<f64> {
    let n = v.norm();
    if n > 1e-15 {
        v / n
    } else {
        Vector3::zeros()
    }
}
