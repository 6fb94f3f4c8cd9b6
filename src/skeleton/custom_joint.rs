//! A joint whose rotations and translations are functions of its coordinates: OpenSim's
//! CustomJoint with its SpatialTransform (Simbody's FunctionBased mobilizer).
//!
//! Convention (Simbody's `FunctionBased::calcMobilizerTransformFromQ`, which OpenSim's
//! CustomJoint uses): with angles `theta_a = f_a(q)` (rad) about unit axes `n_a` given in the
//! joint frame F, and translations `s_b = g_b(q)` (m) along unit axes `t_b` in F,
//!
//! - `R = R(n_1, theta_1) R(n_2, theta_2) R(n_3, theta_3)`: successive **body-fixed** rotations
//!   (the second about `n_2` as carried by the first, ...), each axis listed in F;
//! - `p = s_1 t_1 + s_2 t_2 + s_3 t_3`, in F (not rotated);
//! - the child frame's pose in F is `X_J = (R, p)`: a child point x has F coordinates `R x + p`.
//!
//! Missing rotations or translations are the identity. Velocities are in the child frame C:
//! with `u_a = (R_{a+1} .. R_3)^T n_a`, the angular velocity is `w = sum_a theta_a' u_a` and the
//! velocity of the child origin `R^T p'`. Column j of the motion subspace S (6 x k) is
//! `( sum_{a uses q_j} f_a'(q_j) u_a , R^T sum_{b uses q_j} g_b'(q_j) t_b )`, and the
//! velocity-product term, the derivative of S's components in C times qd, is
//!
//! `c_J = ( sum_a f_a'' qd_a^2 u_a - sum_a theta_a' (w_a x u_a) , -w x (R^T p') + R^T p'' )`
//!
//! with `w_a = sum_{b > a} theta_b' u_b` (from `du_a/dt = -w_a x u_a`), `p' = sum g_b' qd t_b` and
//! `p'' = sum g_b'' qd^2 t_b` (qd of each axis's own coordinate).

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use super::function::Function;
use super::spatial::SpatialMotion;
use crate::{Error, Result};

/// Most rotations, and most translations, of a spatial transform.
pub const MAX_AXES: usize = 3;

/// Most coordinates of a spatial transform (each of its six axes has at most one coordinate).
pub const MAX_COORDINATES: usize = 2 * MAX_AXES;

/// One rotation (rad) or translation (m) of a [`SpatialTransform`]: `function(q_c)` about or
/// along `axis` (unit, joint frame), c = `coordinate` (index into the transform's coordinates).
/// Without a coordinate the function is evaluated at 0 and the axis does not move.
#[derive(Debug, Clone, PartialEq)]
pub struct TransformAxis {
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// The coordinate it follows (index local to the joint), if any.
    pub coordinate: Option<usize>,
    /// Angle (rad) or displacement (m) as a function of the coordinate (rad or m).
    pub function: Function,
}

impl TransformAxis {
    /// An axis following `coordinate` through `function`.
    pub fn new(axis: Unit<Vector3<f64>>, coordinate: Option<usize>, function: Function) -> Self {
        Self {
            axis,
            coordinate,
            function,
        }
    }

    /// Value, rate of change per unit coordinate and its derivative at the local coordinates `q`.
    fn evaluate(&self, q: &[f64]) -> (f64, f64, f64) {
        match self.coordinate {
            Some(c) => self.function.evaluate(q[c]),
            None => (self.function.value(0.0), 0.0, 0.0),
        }
    }
}

/// R = R_1 R_2 R_3, the rotation axes u_a in the child frame, and (f, f', f'') of each rotation.
type RotationTerms = (
    UnitQuaternion<f64>,
    [Vector3<f64>; MAX_AXES],
    [(f64, f64, f64); MAX_AXES],
);

/// Up to three rotations and three translations, functions of the joint's coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialTransform {
    coordinates: Vec<String>,
    rotations: Vec<TransformAxis>,
    translations: Vec<TransformAxis>,
}

impl SpatialTransform {
    /// A transform over the coordinates named `coordinates` (also the DOF names).
    ///
    /// Errors: more than three rotations or translations, a coordinate index out of range, an
    /// empty or repeated coordinate name, a coordinate that no axis moves (used by none, or
    /// only through constant functions), non-finite function parameters.
    pub fn new(
        coordinates: Vec<String>,
        rotations: Vec<TransformAxis>,
        translations: Vec<TransformAxis>,
    ) -> Result<Self> {
        for (what, list) in [("rotations", &rotations), ("translations", &translations)] {
            if list.len() > MAX_AXES {
                return Err(Error::invalid(format!(
                    "{} {what}: a spatial transform has at most {MAX_AXES}",
                    list.len()
                )));
            }
        }
        for (i, c) in coordinates.iter().enumerate() {
            if c.is_empty() {
                return Err(Error::invalid(format!("coordinate {i} has an empty name")));
            }
            if coordinates[..i].contains(c) {
                return Err(Error::invalid(format!("coordinate '{c}' is listed twice")));
            }
        }
        let axes = rotations
            .iter()
            .map(|a| ("rotation", a))
            .enumerate()
            .chain(translations.iter().map(|a| ("translation", a)).enumerate());
        for (i, (what, a)) in axes {
            a.function
                .validate()
                .map_err(|e| Error::invalid(format!("{what} {}: {e}", i + 1)))?;
            if let Some(c) = a.coordinate.filter(|&c| c >= coordinates.len()) {
                return Err(Error::invalid(format!(
                    "{what} {}: coordinate index {c} is out of range ({} coordinates)",
                    i + 1,
                    coordinates.len()
                )));
            }
        }
        for (c, name) in coordinates.iter().enumerate() {
            let moves = rotations
                .iter()
                .chain(&translations)
                .any(|a| a.coordinate == Some(c) && !a.function.is_constant());
            if !moves {
                return Err(Error::invalid(format!(
                    "coordinate '{name}' moves no axis (no rotation or translation follows it \
                     through a non-constant function)"
                )));
            }
        }
        Ok(Self {
            coordinates,
            rotations,
            translations,
        })
    }

    /// Names of the coordinates, in the order of the joint's DOFs.
    pub fn coordinates(&self) -> &[String] {
        &self.coordinates
    }

    /// The rotations, applied in sequence (body-fixed).
    pub fn rotations(&self) -> &[TransformAxis] {
        &self.rotations
    }

    /// The translations, along axes of the joint frame.
    pub fn translations(&self) -> &[TransformAxis] {
        &self.translations
    }

    /// Number of coordinates k.
    pub fn dof_count(&self) -> usize {
        self.coordinates.len()
    }

    /// Pose of the child frame in the joint frame at the coordinates `q` (dim k; rad or m).
    pub fn pose(&self, q: &[f64]) -> Isometry3<f64> {
        let (r, _, _) = self.rotation_terms(q);
        Isometry3::from_parts(Translation3::from(self.translation(q)), r)
    }

    /// Pose in the joint frame at `q` (dim k), and the motion subspace: `columns[j]` (dim k) the
    /// child's twist per unit rate of coordinate j, in the child frame (rad/unit, m/unit).
    pub fn motion(&self, q: &[f64], columns: &mut [SpatialMotion]) -> Isometry3<f64> {
        let (r, u, d) = self.rotation_terms(q);
        for col in columns.iter_mut() {
            *col = SpatialMotion::zero();
        }
        for (a, axis) in self.rotations.iter().enumerate() {
            if let Some(c) = axis.coordinate {
                columns[c].angular += u[a] * d[a].1;
            }
        }
        for axis in &self.translations {
            if let Some(c) = axis.coordinate {
                let (_, g1, _) = axis.function.evaluate(q[c]);
                columns[c].linear += r.inverse_transform_vector(&(axis.axis.into_inner() * g1));
            }
        }
        Isometry3::from_parts(Translation3::from(self.translation(q)), r)
    }

    /// Velocity-product acceleration c_J (rad/s^2, m/s^2, child frame) at `q`, `qd` (dim k).
    pub fn bias_acceleration(&self, q: &[f64], qd: &[f64]) -> SpatialMotion {
        let (r, u, d) = self.rotation_terms(q);
        let rate = |a: &TransformAxis| a.coordinate.map_or(0.0, |c| qd[c]);
        let mut angular = Vector3::zeros();
        let mut w_after = Vector3::zeros(); // sum over later rotations of theta_b' u_b
        for a in (0..self.rotations.len()).rev() {
            let qd_a = rate(&self.rotations[a]);
            let theta_dot = d[a].1 * qd_a;
            angular += u[a] * (d[a].2 * qd_a * qd_a) - w_after.cross(&u[a]) * theta_dot;
            w_after += u[a] * theta_dot;
        }
        let (mut p_dot, mut p_ddot) = (Vector3::zeros(), Vector3::zeros());
        for axis in &self.translations {
            let qd_b = rate(axis);
            let (_, g1, g2) = axis.evaluate(q);
            p_dot += axis.axis.into_inner() * (g1 * qd_b);
            p_ddot += axis.axis.into_inner() * (g2 * qd_b * qd_b);
        }
        let v = r.inverse_transform_vector(&p_dot);
        let linear = -w_after.cross(&v) + r.inverse_transform_vector(&p_ddot);
        SpatialMotion::new(angular, linear)
    }

    /// R, the axes u_a in the child frame, and (f, f', f'') of every rotation.
    fn rotation_terms(&self, q: &[f64]) -> RotationTerms {
        let mut u = [Vector3::zeros(); MAX_AXES];
        let mut d = [(0.0, 0.0, 0.0); MAX_AXES];
        let mut after = UnitQuaternion::identity(); // R_{a+1} .. R_3
        for (a, axis) in self.rotations.iter().enumerate().rev() {
            d[a] = axis.evaluate(q);
            u[a] = after.inverse_transform_vector(&axis.axis);
            after = UnitQuaternion::from_axis_angle(&axis.axis, d[a].0) * after;
        }
        (after, u, d)
    }

    fn translation(&self, q: &[f64]) -> Vector3<f64> {
        self.translations
            .iter()
            .map(|a| a.axis.into_inner() * a.evaluate(q).0)
            .sum()
    }
}
