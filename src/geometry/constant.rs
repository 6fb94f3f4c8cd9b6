//! The paper's joint geometry: constant moment arms.

use super::MusclePath;
use crate::skeleton::SkeletonData;

/// `l_m = L0 - sum_k r_k q_k`: constant moment arms r_k (m) about the spanned DOFs.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantMomentArms {
    /// Musculotendon length at q = 0 (m).
    pub length_at_zero: f64,
    dofs: Vec<usize>,
    arms: Vec<f64>,
}

impl ConstantMomentArms {
    /// A path with length `length_at_zero` (m) at q = 0 and moment arm `r` (m) about each
    /// `(dof index, r)` pair.
    pub fn new(length_at_zero: f64, arms: &[(usize, f64)]) -> Self {
        Self {
            length_at_zero,
            dofs: arms.iter().map(|a| a.0).collect(),
            arms: arms.iter().map(|a| a.1).collect(),
        }
    }

    /// The moment arms, paired with their DOF indices.
    pub fn moment_arms(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.dofs.iter().copied().zip(self.arms.iter().copied())
    }
}

impl MusclePath for ConstantMomentArms {
    fn spanned_dofs(&self) -> &[usize] {
        &self.dofs
    }

    fn evaluate(&self, q: &[f64], _data: &SkeletonData, moment_arms: &mut [f64]) -> f64 {
        moment_arms.iter_mut().for_each(|r| *r = 0.0);
        let mut length = self.length_at_zero;
        for (&k, &r) in self.dofs.iter().zip(&self.arms) {
            moment_arms[k] = r;
            length -= r * q[k];
        }
        length
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn anteflexion_shortens_the_anteflexor() {
        let path = ConstantMomentArms::new(0.3, &[(0, 0.04)]);
        let data = SkeletonData::new(1, 0);
        let mut r = [0.0];
        let l0 = path.evaluate(&[0.0], &data, &mut r);
        let l1 = path.evaluate(&[1.0], &data, &mut r);
        assert_eq!(r[0], 0.04);
        // r = -dl/dq
        assert!(((l0 - l1) - 0.04).abs() < 1e-15);
    }
}
