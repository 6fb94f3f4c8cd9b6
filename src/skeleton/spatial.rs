//! Spatial (6-D) motion and force vectors, Featherstone's notation, with 3-D fixed-size parts.
//!
//! A motion (twist) is `(angular, linear)`: the angular velocity (rad/s) and the velocity (m/s)
//! of the body-fixed point that is momentarily at the frame origin. A force (wrench) is
//! `(moment, force)`: the moment (N m) about the frame origin and the force (N).

use nalgebra::{Isometry3, Matrix3, Point3, Vector3};

/// A spatial motion vector (twist, acceleration or joint axis) in some frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpatialMotion {
    /// Angular part (rad/s, rad/s^2, or rad per unit coordinate).
    pub angular: Vector3<f64>,
    /// Linear part at the frame origin (m/s, m/s^2, or m per unit coordinate).
    pub linear: Vector3<f64>,
}

/// A spatial force vector (wrench or momentum) in some frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpatialForce {
    /// Moment about the frame origin (N m).
    pub moment: Vector3<f64>,
    /// Force (N).
    pub force: Vector3<f64>,
}

impl SpatialMotion {
    /// A motion from its angular and linear parts.
    pub fn new(angular: Vector3<f64>, linear: Vector3<f64>) -> Self {
        Self { angular, linear }
    }

    /// The zero motion.
    pub fn zero() -> Self {
        Self::default()
    }

    /// Velocity (m/s) of the body-fixed point at `point` (m, same frame): `w x p + v`.
    pub fn point_velocity(&self, point: &Point3<f64>) -> Vector3<f64> {
        self.angular.cross(&point.coords) + self.linear
    }

    /// `self * s` for a scalar s.
    pub fn scale(&self, s: f64) -> Self {
        Self::new(self.angular * s, self.linear * s)
    }

    /// `self + other`.
    pub fn add(&self, other: &Self) -> Self {
        Self::new(self.angular + other.angular, self.linear + other.linear)
    }

    /// The motion cross product `self x m` (Featherstone's crm).
    pub fn cross_motion(&self, m: &Self) -> Self {
        Self::new(
            self.angular.cross(&m.angular),
            self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
        )
    }

    /// The force cross product `self x* f` (Featherstone's crf).
    pub fn cross_force(&self, f: &SpatialForce) -> SpatialForce {
        SpatialForce::new(
            self.angular.cross(&f.moment) + self.linear.cross(&f.force),
            self.angular.cross(&f.force),
        )
    }

    /// The same motion expressed in a child frame whose pose in this frame is `pose`.
    pub fn to_child(&self, pose: &Isometry3<f64>) -> Self {
        let r = pose.rotation;
        let p = pose.translation.vector;
        Self::new(
            r.inverse_transform_vector(&self.angular),
            r.inverse_transform_vector(&(self.linear + self.angular.cross(&p))),
        )
    }

    /// The same motion expressed in the parent frame, given the pose of this frame there.
    pub fn to_parent(&self, pose: &Isometry3<f64>) -> Self {
        let angular = pose.rotation * self.angular;
        let p = pose.translation.vector;
        Self::new(angular, pose.rotation * self.linear + p.cross(&angular))
    }
}

impl SpatialForce {
    /// A force from its moment (N m, about the frame origin) and force (N).
    pub fn new(moment: Vector3<f64>, force: Vector3<f64>) -> Self {
        Self { moment, force }
    }

    /// The zero force.
    pub fn zero() -> Self {
        Self::default()
    }

    /// A force `force` (N) acting at `point` (m) plus a free moment `moment` (N m), all in this
    /// frame, as a wrench about the frame origin.
    pub fn at_point(force: Vector3<f64>, point: &Point3<f64>, moment: Vector3<f64>) -> Self {
        Self::new(moment + point.coords.cross(&force), force)
    }

    /// `self + other`.
    pub fn add(&self, other: &Self) -> Self {
        Self::new(self.moment + other.moment, self.force + other.force)
    }

    /// `self - other`.
    pub fn sub(&self, other: &Self) -> Self {
        Self::new(self.moment - other.moment, self.force - other.force)
    }

    /// Power (W) of this force on motion `m`: `f . m`.
    pub fn dot(&self, m: &SpatialMotion) -> f64 {
        self.moment.dot(&m.angular) + self.force.dot(&m.linear)
    }

    /// The same force expressed in the parent frame, given the pose of this frame there.
    pub fn to_parent(&self, pose: &Isometry3<f64>) -> Self {
        let force = pose.rotation * self.force;
        let p = pose.translation.vector;
        Self::new(pose.rotation * self.moment + p.cross(&force), force)
    }

    /// The same force expressed in a child frame whose pose in this frame is `pose`.
    pub fn to_child(&self, pose: &Isometry3<f64>) -> Self {
        let r = pose.rotation;
        let p = pose.translation.vector;
        Self::new(
            r.inverse_transform_vector(&(self.moment - p.cross(&self.force))),
            r.inverse_transform_vector(&self.force),
        )
    }
}

/// Rigid-body inertia in a body frame: mass (kg), centre of mass c (m) and the inertia tensor
/// about the centre of mass (kg m^2), all in that frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialInertia {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, body frame axes (kg m^2).
    pub inertia_com: Matrix3<f64>,
}

impl SpatialInertia {
    /// Momentum `I v` (N s, N m s about the frame origin) of the body moving with twist `v`.
    pub fn momentum(&self, v: &SpatialMotion) -> SpatialForce {
        let linear = (v.linear + v.angular.cross(&self.com)) * self.mass;
        let angular = self.inertia_com * v.angular + self.com.cross(&linear);
        SpatialForce::new(angular, linear)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    fn pose() -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(0.3, -0.2, 0.5),
            UnitQuaternion::from_euler_angles(0.4, -0.7, 1.1),
        )
    }

    #[test]
    fn power_is_frame_independent_and_transforms_invert() {
        let x = pose();
        let m = SpatialMotion::new(Vector3::new(0.1, 2.0, -1.0), Vector3::new(3.0, -0.5, 0.2));
        let f = SpatialForce::new(Vector3::new(-1.0, 0.4, 2.0), Vector3::new(0.7, 0.1, -3.0));
        let power = f.dot(&m);
        assert!((f.to_child(&x).dot(&m.to_child(&x)) - power).abs() < 1e-12);
        let back = m.to_child(&x).to_parent(&x);
        assert!((back.linear - m.linear).norm() < 1e-12);
        let fb = f.to_parent(&x).to_child(&x);
        assert!((fb.moment - f.moment).norm() < 1e-12);
    }

    #[test]
    fn point_velocity_follows_the_frame_change() {
        // the velocity of a body point must not depend on the frame it is computed in
        let x = pose();
        let m = SpatialMotion::new(Vector3::new(0.1, 2.0, -1.0), Vector3::new(3.0, -0.5, 0.2));
        let p_child = Point3::new(0.2, 0.1, -0.4);
        let p_parent = x * p_child;
        let v_parent = m.point_velocity(&p_parent);
        let v_child = m.to_child(&x).point_velocity(&p_child);
        assert!((x.rotation * v_child - v_parent).norm() < 1e-12);
    }
}
