//! A joint's reaction force within an elliptic cone fixed in one of its bodies (Van der Helm
//! 1994: the glenohumeral reaction on the scapula must point into the glenoid, within its rim).

use nalgebra::{Unit, Vector3};

use super::set::ConeContext;
use super::{ActionDecl, ConeSample, ConstraintElement};
use crate::skeleton::{KinematicTree, Skeleton};
use crate::{Error, Result};

/// The reaction force of a joint on one of its two bodies within an elliptic cone about an axis
/// fixed in that body.
///
/// The force f the joint transmits from parent to child is RNEA's transmitted force on the
/// child's subtree minus the pulls of the muscles and of the other elements' actions on that
/// subtree (affine in the unknowns). On the child the reaction is f, on the parent -f. With the
/// cone's axis a and perpendicular directions d1, d2 = a x d1 (world, from the body's pose) and
/// half-angles alpha1, alpha2 (rad, in (0, pi/2)):
///
/// `(f.a, f.d1 / tan alpha1, f.d2 / tan alpha2)` in the second-order cone, i.e.
/// `(f.d1 / tan alpha1)^2 + (f.d2 / tan alpha2)^2 <= (f.a)^2` and `f.a >= 0`.
#[derive(Debug, Clone)]
pub struct JointReactionCone {
    name: String,
    /// The body the joint moves (its child).
    child: usize,
    /// The bodies of the child's subtree.
    subtree: Vec<bool>,
    /// The reaction is the one on the parent (-f), else on the child (f).
    on_parent: bool,
    /// The body the cone is fixed in (the joint's parent or child).
    body: usize,
    /// Rows of the cone map in the body frame: a, d1 / tan alpha1, d2 / tan alpha2.
    rows: [Vector3<f64>; 3],
}

impl JointReactionCone {
    /// The cone `name` on the reaction of joint `joint` (by name) on `body` (the joint's parent
    /// or child), about `axis` (body frame, any non-zero vector) with `reference` (body frame,
    /// not parallel to the axis; its part perpendicular to the axis is d1) and half-angles
    /// `(alpha1, alpha2)` (rad) about d1 and d2 = a x d1.
    pub fn new(
        tree: &KinematicTree,
        name: impl Into<String>,
        joint: &str,
        body: usize,
        axis: Vector3<f64>,
        reference: Vector3<f64>,
        half_angles: (f64, f64),
    ) -> Result<Self> {
        let name = name.into();
        let child = tree
            .joints()
            .iter()
            .position(|j| j.name == joint)
            .map(|j| j + 1)
            .ok_or_else(|| {
                let known: Vec<&str> = tree.joints().iter().map(|j| j.name.as_str()).collect();
                Error::invalid(format!(
                    "joint reaction `{name}`: joint `{joint}` is not in the skeleton (its joints: {})",
                    known.join(", ")
                ))
            })?;
        let parent = tree.parent_of(child).unwrap_or(0);
        if body != child && body != parent {
            return Err(Error::invalid(format!(
                "joint reaction `{name}`: the cone's body must be joint `{joint}`'s parent `{}` or child `{}`",
                tree.body_names()[parent],
                tree.body_names()[child]
            )));
        }
        for (what, angle) in [("first", half_angles.0), ("second", half_angles.1)] {
            if !(angle > 0.0 && angle < std::f64::consts::FRAC_PI_2) {
                return Err(Error::invalid(format!(
                    "joint reaction `{name}`: the {what} half-angle must be in (0, pi/2) rad, got {angle}"
                )));
            }
        }
        let a = Unit::try_new(axis, 1e-12)
            .ok_or_else(|| Error::invalid(format!("joint reaction `{name}`: the axis is the zero vector")))?;
        let d1 = Unit::try_new(reference - a.into_inner() * a.dot(&reference), 1e-9).ok_or_else(|| {
            Error::invalid(format!(
                "joint reaction `{name}`: the reference direction is zero or parallel to the axis"
            ))
        })?;
        let d2 = a.cross(&d1);
        let nb = tree.body_names().len();
        let subtree = (0..nb).map(|b| is_in_subtree(tree, b, child)).collect();
        Ok(Self {
            name,
            child,
            subtree,
            on_parent: body != child,
            body,
            rows: [
                a.into_inner(),
                d1.into_inner() / half_angles.0.tan(),
                d2 / half_angles.1.tan(),
            ],
        })
    }
}

fn is_in_subtree(tree: &KinematicTree, mut b: usize, root: usize) -> bool {
    loop {
        if b == root {
            return true;
        }
        match tree.parent_of(b) {
            Some(p) => b = p,
            None => return false,
        }
    }
}

impl ConstraintElement for JointReactionCone {
    fn name(&self) -> &str {
        &self.name
    }

    fn actions(&self) -> &[ActionDecl] {
        &[]
    }

    fn cones(&self) -> &[usize] {
        &[3]
    }

    fn fill_cones(&self, context: &ConeContext<'_>, out: &mut [ConeSample]) {
        let data = context.data();
        let selected = |b: usize| self.subtree.get(b).copied().unwrap_or(false);
        // f(x) = f0 - sum_j pull_j x_j; the cone holds s = M (sign f) = sign M f0 - sign M P x
        let transmitted = data.transmitted_force(self.child).map_or(Vector3::zeros(), |f| f.force);
        let f0 = transmitted - context.known_pull(&selected);
        let sign = if self.on_parent { -1.0 } else { 1.0 };
        let rotation = data.body_poses[self.body].rotation;
        let rows = self.rows.map(|r| rotation * r * sign);
        let cone = &mut out[0];
        let nv = context.variables();
        for (r, row) in rows.iter().enumerate() {
            cone.offset[r] = row.dot(&f0);
        }
        for j in 0..nv {
            let pull = context.variable_pull(j, &selected);
            for (r, row) in rows.iter().enumerate() {
                cone.matrix[r * nv + j] = row.dot(&pull);
            }
        }
    }
}
