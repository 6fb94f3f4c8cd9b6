//! A kinematic tree skeleton: rigid bodies connected by joints, rooted in a body fixed to the
//! world (the ground, or the thorax of a shoulder model).
//!
//! A joint carries 0 (weld), 1 (revolute, prismatic) or k (custom) coordinates; the DOFs of one
//! joint are consecutive, in the order of its coordinates, and the joints follow the
//! breadth-first order of their child bodies.

use std::ops::Range;

use nalgebra::{Isometry3, Vector3};

use super::body::Body;
use super::function::Function;
use super::joint::{Joint, JointKind};
use super::rnea;
use super::spatial::SpatialForce;
use super::{Skeleton, SkeletonData};
use crate::{Error, Result};

/// Standard gravity along -z (m/s^2), the URDF convention (z up).
pub const GRAVITY_Z_UP: [f64; 3] = [0.0, 0.0, -9.80665];

/// A kinematic tree: bodies in topological order (body 0 is the root, fixed to the world at the
/// identity pose), one joint per non-root body, each with its coordinates.
///
/// The degrees of freedom are the coordinates of the joints, in the topological order of their
/// child bodies and, within a joint, in the order of its coordinates. A revolute or prismatic
/// DOF is named after its joint, a custom joint's DOFs after its coordinates.
#[derive(Debug, Clone)]
pub struct KinematicTree {
    bodies: Vec<Body>,
    body_names: Vec<String>,
    /// `joints[i - 1]` moves body i.
    joints: Vec<Joint>,
    parent: Vec<usize>,
    /// `body_dofs[b]`: the DOFs of body b's joint (empty for the root and welds).
    body_dofs: Vec<Range<usize>>,
    dof_names: Vec<String>,
    dof_body: Vec<usize>,
    /// `moves[k * nb + b]`: DOF k moves body b (b is in the subtree of DOF k's body).
    moves: Vec<bool>,
    gravity: Vector3<f64>,
}

impl KinematicTree {
    /// Builds a tree from bodies and joints (in any order) and gravity (m/s^2, world frame).
    ///
    /// Errors name the bodies and joints involved: unknown or duplicate names (of bodies, joints
    /// or DOFs), a body with two parents or a cycle (kinematic loop), several roots, unphysical
    /// inertia, and a DOF that moves only massless bodies (its mass matrix would be singular).
    pub fn new(bodies: Vec<Body>, joints: Vec<Joint>, gravity: Vector3<f64>) -> Result<Self> {
        if bodies.is_empty() {
            return Err(Error::invalid("a kinematic tree needs at least one body"));
        }
        let find = |name: &str| bodies.iter().position(|b| b.name == name);
        for (i, b) in bodies.iter().enumerate() {
            if b.name.is_empty() {
                return Err(Error::invalid(format!("body {i} has an empty name")));
            }
            if bodies[..i].iter().any(|o| o.name == b.name) {
                return Err(Error::invalid(format!("body '{}' is defined twice", b.name)));
            }
            b.validate()?;
        }
        let mut parent_joint: Vec<Option<usize>> = vec![None; bodies.len()];
        for (j, joint) in joints.iter().enumerate() {
            if joints[..j].iter().any(|o| o.name == joint.name) {
                return Err(Error::invalid(format!("joint '{}' is defined twice", joint.name)));
            }
            for (role, link) in [("parent", &joint.parent), ("child", &joint.child)] {
                if find(link).is_none() {
                    return Err(Error::invalid(format!(
                        "joint '{}': {role} link '{link}' is not defined",
                        joint.name
                    )));
                }
            }
            if joint.parent == joint.child {
                return Err(Error::invalid(format!(
                    "joint '{}' connects link '{}' to itself: a kinematic loop",
                    joint.name, joint.parent
                )));
            }
            let c = find(&joint.child).unwrap_or(0);
            if let Some(other) = parent_joint[c] {
                return Err(Error::invalid(format!(
                    "link '{}' is the child of two joints, '{}' and '{}': a kinematic loop \
                     (a tree allows one parent joint per link)",
                    joint.child, joints[other].name, joint.name
                )));
            }
            parent_joint[c] = Some(j);
        }
        let roots: Vec<usize> = (0..bodies.len()).filter(|&b| parent_joint[b].is_none()).collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => {
                let names: Vec<&str> = joints.iter().map(|j| j.name.as_str()).collect();
                return Err(Error::invalid(format!(
                    "no root link: the joints {} form a kinematic loop",
                    names.join(", ")
                )));
            }
            many => {
                let names: Vec<&str> = many.iter().map(|&b| bodies[b].name.as_str()).collect();
                return Err(Error::invalid(format!(
                    "several root links ({}): connect them with joints into one tree",
                    names.join(", ")
                )));
            }
        };
        // breadth-first order from the root
        let mut order = vec![root];
        let mut head = 0;
        while head < order.len() {
            let b = order[head];
            head += 1;
            for joint in &joints {
                if joint.parent == bodies[b].name {
                    order.push(find(&joint.child).unwrap_or(0));
                }
            }
        }
        if order.len() < bodies.len() {
            let stuck: Vec<&str> = (0..bodies.len())
                .filter(|b| !order.contains(b))
                .filter_map(|b| parent_joint[b].map(|j| joints[j].name.as_str()))
                .collect();
            return Err(Error::invalid(format!(
                "the joints {} form a kinematic loop not connected to the root link '{}'",
                stuck.join(", "),
                bodies[root].name
            )));
        }
        let mut new_index = vec![0; bodies.len()];
        for (new, &old) in order.iter().enumerate() {
            new_index[old] = new;
        }
        let nb = bodies.len();
        let mut tree_bodies = Vec::with_capacity(nb);
        let mut tree_joints = Vec::with_capacity(nb - 1);
        let mut parent = vec![usize::MAX; nb];
        let mut body_dofs = vec![0..0; nb];
        let mut dof_names: Vec<String> = Vec::new();
        let mut dof_body = Vec::new();
        let mut dof_joint: Vec<usize> = Vec::new();
        for (new, &old) in order.iter().enumerate() {
            tree_bodies.push(bodies[old].clone());
            if let Some(j) = parent_joint[old] {
                let joint = joints[j].clone();
                parent[new] = new_index[find(&joint.parent).unwrap_or(0)];
                let first = dof_names.len();
                for name in joint.dof_names() {
                    if let Some(k) = dof_names.iter().position(|d| d == name) {
                        return Err(Error::invalid(format!(
                            "DOF '{name}' is defined twice, by joints '{}' and '{}'",
                            tree_joints_name(&tree_joints, dof_joint[k]),
                            joint.name
                        )));
                    }
                    dof_names.push(name.to_string());
                    dof_body.push(new);
                    dof_joint.push(tree_joints.len());
                }
                body_dofs[new] = first..dof_names.len();
                tree_joints.push(joint);
            }
        }
        let n = dof_names.len();
        let mut moves = vec![false; n * nb];
        for (k, &kb) in dof_body.iter().enumerate() {
            for b in 0..nb {
                let mut a = b;
                while a != usize::MAX && a >= kb {
                    if a == kb {
                        moves[k * nb + b] = true;
                        break;
                    }
                    a = parent[a];
                }
            }
        }
        for (k, &kb) in dof_body.iter().enumerate() {
            if (0..nb).all(|b| !moves[k * nb + b] || tree_bodies[b].is_massless()) {
                let moved: Vec<&str> = (0..nb)
                    .filter(|&b| moves[k * nb + b])
                    .map(|b| tree_bodies[b].name.as_str())
                    .collect();
                let joint = &tree_joints[dof_joint[k]].name;
                let coordinate = if *joint == dof_names[k] {
                    String::new()
                } else {
                    format!(" (coordinate '{}')", dof_names[k])
                };
                return Err(Error::invalid(format!(
                    "joint '{joint}'{coordinate} moves only massless bodies ({}): the mass matrix \
                     would be singular; give link '{}' or one of its descendants mass and inertia",
                    moved.join(", "),
                    tree_bodies[kb].name
                )));
            }
        }
        if !gravity.iter().all(|g| g.is_finite()) {
            return Err(Error::invalid("gravity must be finite"));
        }
        Ok(Self {
            body_names: tree_bodies.iter().map(|b| b.name.clone()).collect(),
            bodies: tree_bodies,
            joints: tree_joints,
            parent,
            body_dofs,
            dof_names,
            dof_body,
            moves,
            gravity,
        })
    }

    /// The bodies, in topological order (index 0 is the root).
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// The joint that moves body `body` (None for the root).
    pub fn joint_of_body(&self, body: usize) -> Option<&Joint> {
        body.checked_sub(1).and_then(|j| self.joints.get(j))
    }

    /// The joints, `joints()[i - 1]` moving body i.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Index of the parent of body `body` (None for the root).
    pub fn parent_of(&self, body: usize) -> Option<usize> {
        self.parent.get(body).copied().filter(|&p| p != usize::MAX)
    }

    /// Index of the body called `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.body_names.iter().position(|b| b == name)
    }

    /// Index of the DOF called `name`.
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dof_names.iter().position(|d| d == name)
    }

    /// The body whose joint carries DOF `dof`.
    pub fn dof_body(&self, dof: usize) -> usize {
        self.dof_body[dof]
    }

    /// The DOFs of the joint that moves body `body` (empty for the root and welds).
    pub fn body_dofs(&self, body: usize) -> Range<usize> {
        self.body_dofs[body].clone()
    }

    /// True when DOF `dof` moves body `body` (the body is in the subtree of the DOF's joint).
    pub fn dof_moves_body(&self, dof: usize, body: usize) -> bool {
        self.moves[dof * self.bodies.len() + body]
    }

    /// Gravity in the world frame (m/s^2).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// The same tree with gravity `gravity` (m/s^2, world frame).
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Self {
        self.gravity = gravity;
        self
    }

    /// Forward kinematics at `q` (dim n): fills `data.body_poses` (dim nb, world poses),
    /// `data.dof_motions` (dim n, world unit twists: for a custom joint, column k of its motion
    /// subspace carried to the world) and the tree's scratch.
    pub fn update_kinematics(&self, q: &[f64], data: &mut SkeletonData) {
        data.ensure_tree(self.bodies.len(), self.dof_names.len());
        data.body_poses[0] = Isometry3::identity();
        for b in 1..self.bodies.len() {
            let joint = &self.joints[b - 1];
            let dofs = self.body_dofs[b].clone();
            let local = joint.origin
                * joint
                    .kind
                    .motion_at(&q[dofs.clone()], &mut data.tree.subspaces[dofs.clone()]);
            let world = data.body_poses[self.parent[b]] * local;
            data.tree.local_poses[b] = local;
            for k in dofs {
                data.dof_motions[k] = data.tree.subspaces[k].to_parent(&world);
            }
            data.body_poses[b] = world;
        }
    }

    /// Inverse dynamics with external wrenches on the bodies (recursive Newton-Euler):
    /// the generalised forces `tau` (N m or N, dim n) that produce `qdd` at `q`, `qd`.
    ///
    /// - `q`: coordinates (rad or m), dim n
    /// - `qd`: coordinate rates (rad/s or m/s), dim n
    /// - `qdd`: coordinate accelerations (rad/s^2 or m/s^2), dim n
    /// - `wrenches`: external wrench on each body (dim nb, order of [`Skeleton::body_names`]),
    ///   world frame, moment about the world origin (build one with [`SpatialForce::at_point`])
    /// - `tau`: output, dim n
    ///
    /// Errors when a dimension does not match the tree.
    pub fn inverse_dynamics_with_wrenches(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        wrenches: &[SpatialForce],
        data: &mut SkeletonData,
        tau: &mut [f64],
    ) -> Result<()> {
        let n = self.dof_names.len();
        let nb = self.bodies.len();
        for (what, len, want) in [
            ("q", q.len(), n),
            ("qd", qd.len(), n),
            ("qdd", qdd.len(), n),
            ("tau", tau.len(), n),
            ("wrenches", wrenches.len(), nb),
        ] {
            if len != want {
                return Err(Error::invalid(format!(
                    "inverse dynamics: {what} has dimension {len}, the tree needs {want}"
                )));
            }
        }
        rnea::rnea(self, q, qd, qdd, Some(wrenches), data, tau);
        Ok(())
    }
}

fn tree_joints_name(joints: &[Joint], j: usize) -> &str {
    joints.get(j).map_or("?", |joint| joint.name.as_str())
}

impl Skeleton for KinematicTree {
    fn dof_names(&self) -> &[String] {
        &self.dof_names
    }

    fn body_names(&self) -> &[String] {
        &self.body_names
    }

    /// Revolute: an angle; prismatic: a translation; a custom joint's coordinate: an angle when
    /// it drives any rotation of the joint's spatial transform (through a non-constant
    /// function), else a translation.
    fn dof_is_angle(&self, k: usize) -> bool {
        let Some(&body) = self.dof_body.get(k) else {
            return true;
        };
        let Some(joint) = self.joint_of_body(body) else {
            return true;
        };
        match &joint.kind {
            JointKind::Revolute { .. } | JointKind::Fixed => true,
            JointKind::Prismatic { .. } => false,
            JointKind::Custom(transform) => {
                let local = k - self.body_dofs[body].start;
                transform
                    .rotations()
                    .iter()
                    .any(|r| r.coordinate == Some(local) && !matches!(r.function, Function::Constant(_)))
            }
        }
    }

    fn new_data(&self) -> SkeletonData {
        let mut data = SkeletonData::new(self.dof_names.len(), self.bodies.len());
        data.ensure_tree(self.bodies.len(), self.dof_names.len());
        data
    }

    fn kinematics(&self, q: &[f64], data: &mut SkeletonData) {
        self.update_kinematics(q, data);
    }

    fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau_ext: &[f64],
        data: &mut SkeletonData,
        tau: &mut [f64],
    ) {
        rnea::rnea(self, q, qd, qdd, None, data, tau);
        for (t, e) in tau.iter_mut().zip(tau_ext) {
            *t -= e;
        }
    }
}
