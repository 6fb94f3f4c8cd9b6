//! OpenSim's frame conventions in this crate's terms.
//!
//! OpenSim writes an orientation as three angles of a **body-fixed x-y-z** sequence
//! (`R = Rx(a) Ry(b) Rz(c)`); the model format here (as URDF) writes roll-pitch-yaw, the
//! fixed-axis x-y-z sequence (`R = Rz(yaw) Ry(pitch) Rx(roll)`). The importer converts through
//! the rotation matrix, so both describe the same frame to rounding.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

/// The rotation of OpenSim's body-fixed x-y-z angles (rad).
pub(crate) fn body_fixed_xyz(angles: [f64; 3]) -> UnitQuaternion<f64> {
    let [a, b, c] = angles;
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), b)
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), c)
}

/// The pose of an OpenSim frame: translation (m) and body-fixed x-y-z angles (rad).
pub(crate) fn pose(translation: [f64; 3], angles: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(Vector3::from(translation)), body_fixed_xyz(angles))
}

/// A pose as the model format's `(xyz, rpy)`.
pub(crate) fn xyz_rpy(pose: &Isometry3<f64>) -> ([f64; 3], [f64; 3]) {
    let t = pose.translation.vector;
    let (roll, pitch, yaw) = pose.rotation.euler_angles();
    ([t.x, t.y, t.z], [roll, pitch, yaw])
}

/// An inertia tensor (about the mass centre, kg m^2) re-expressed in a frame rotated by
/// `rotation` from the one it was given in: `R^T I R`.
pub(crate) fn rotate_inertia(inertia: &Matrix3<f64>, rotation: &UnitQuaternion<f64>) -> Matrix3<f64> {
    let r = rotation.to_rotation_matrix().into_inner();
    r.transpose() * inertia * r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::pose_from_xyz_rpy;

    #[test]
    fn body_fixed_angles_become_the_same_frame_in_roll_pitch_yaw() {
        for angles in [
            [1.37532, -0.294612, 2.43596],
            [0.3, 1.2, -2.0],
            [-0.19303, -0.238063, -0.385718],
        ] {
            let p = pose([0.01, -0.2, 0.3], angles);
            let (xyz, rpy) = xyz_rpy(&p);
            let back = pose_from_xyz_rpy(xyz, rpy);
            let x = Vector3::new(0.3, -0.7, 0.2);
            assert!((p.transform_vector(&x) - back.transform_vector(&x)).norm() < 1e-14);
            assert!((p.translation.vector - back.translation.vector).norm() < 1e-15);
        }
    }

    #[test]
    fn body_fixed_means_the_second_rotation_about_the_carried_axis() {
        // Rx(90 deg) then Ry about the carried y (= world z): a quarter turn about world z
        let q = body_fixed_xyz([std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2, 0.0]);
        let x = q.transform_vector(&Vector3::x());
        // x -> (Ry first: x -> -z) then Rx(90): -z -> y
        assert!((x - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15, "{x}");
    }
}
