//! The model's constraint elements in the inverse loop: per sample, the skeleton's state after
//! inverse dynamics and the muscles' polylines fill the elements' numbers, and the load sharing
//! solves for the muscle forces and the elements' unknowns together.

use crate::constraint::{ConstraintSet, SampleConstraints};
use crate::geometry::PolylinePoint;
use crate::skeleton::SkeletonData;
use crate::{Model, Result};

/// The per-solve memory of a model's constraint elements.
pub(crate) struct ConstraintStage<'a> {
    pub set: ConstraintSet<'a>,
    pub sample: SampleConstraints,
    /// The unknowns of the current sample (N), programme order.
    pub unknowns: Vec<f64>,
    /// The generalised force of the unknowns and the known actions at the current sample
    /// (N m or N, dim DOFs): `C lambda + tau_known`.
    pub torque: Vec<f64>,
    /// `[F; lambda]` of the current sample (N), for the cones' values.
    pub variables: Vec<f64>,
}

impl<'a> ConstraintStage<'a> {
    /// The stage for `model`, or `None` when it has no constraint elements.
    pub fn new(model: &'a Model) -> Result<Option<Self>> {
        if model.constraints.is_empty() {
            return Ok(None);
        }
        let (n, m) = (model.muscles.len(), model.dof_names().len());
        let set = ConstraintSet::new(&model.constraints, n, m)?;
        Ok(Some(Self {
            sample: set.new_sample(),
            unknowns: vec![0.0; set.unknowns()],
            variables: Vec::with_capacity(n + set.unknowns()),
            set,
            torque: vec![0.0; m],
        }))
    }

    /// Fills the elements' numbers at the current sample from `skeleton`, the state the
    /// geometry pass's inverse dynamics left (the elements read the body poses, the DOF twists
    /// and the transmitted forces; kinematics once per sample), and the muscles' `polylines`,
    /// which the geometry pass computed with their lengths (paths once per sample).
    pub fn fill(&mut self, skeleton: &SkeletonData, polylines: &[Vec<PolylinePoint>]) -> Result<()> {
        self.set.fill_sample(skeleton, polylines, &mut self.sample)
    }

    /// `C lambda + tau_known` of the current sample into `self.torque`.
    pub fn delivered(&mut self) {
        self.torque.copy_from_slice(&self.sample.known);
        let mut at = 0;
        for (u, span) in self.set.layout().spans.iter().enumerate() {
            for &k in span {
                self.torque[k] += self.sample.columns[at] * self.unknowns[u];
                at += 1;
            }
        }
    }
}
