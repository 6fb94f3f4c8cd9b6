//! The paper's limb: one rotational degree of freedom with inertia and damping.

use super::{Skeleton, SkeletonData};

/// One joint with `J theta'' = -B theta' + T_muscles + T_ext` (the paper's shoulder).
#[derive(Debug, Clone, PartialEq)]
pub struct SingleJoint {
    names: [String; 1],
    /// Limb inertia about the joint (kg m^2).
    pub inertia: f64,
    /// Viscous joint damping (N m s/rad).
    pub damping: f64,
}

impl SingleJoint {
    /// A joint named `dof` with inertia J (kg m^2) and damping B (N m s/rad).
    pub fn new(dof: impl Into<String>, inertia: f64, damping: f64) -> Self {
        Self {
            names: [dof.into()],
            inertia,
            damping,
        }
    }
}

impl Skeleton for SingleJoint {
    fn dof_names(&self) -> &[String] {
        &self.names
    }

    fn kinematics(&self, _q: &[f64], _data: &mut SkeletonData) {}

    fn inverse_dynamics(
        &self,
        _q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau_ext: &[f64],
        _data: &mut SkeletonData,
        tau: &mut [f64],
    ) {
        tau[0] = self.inertia * qdd[0] + self.damping * qd[0] - tau_ext[0];
    }

    fn forward_dynamics(
        &self,
        _q: &[f64],
        qd: &[f64],
        tau: &[f64],
        tau_ext: &[f64],
        _data: &mut SkeletonData,
        qdd: &mut [f64],
    ) -> crate::Result<()> {
        qdd[0] = (tau[0] + tau_ext[0] - self.damping * qd[0]) / self.inertia;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_and_forward_dynamics_agree_on_the_papers_arm() {
        let joint = SingleJoint::new("shoulder", 0.25, 0.2);
        let mut data = joint.new_data();
        let (q, qd, qdd, ext) = ([0.3], [2.0], [-7.0], [0.5]);
        let mut tau = [0.0];
        joint.inverse_dynamics(&q, &qd, &qdd, &ext, &mut data, &mut tau);
        assert!((tau[0] - (0.25 * -7.0 + 0.2 * 2.0 - 0.5)).abs() < 1e-15);
        let mut back = [0.0];
        joint
            .forward_dynamics(&q, &qd, &tau, &ext, &mut data, &mut back)
            .unwrap();
        assert!((back[0] - qdd[0]).abs() < 1e-12);
        // the default, column-by-column forward dynamics must agree with the closed form
        let mut generic = [0.0];
        data.forward_dynamics_by_columns(&joint, &q, &qd, &tau, &ext, &mut generic)
            .unwrap();
        assert!((generic[0] - qdd[0]).abs() < 1e-12);
    }
}
