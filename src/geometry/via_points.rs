//! A muscle path through points fixed in bodies: origin, via points, insertion.

use super::attachment::{unit_or_zero, DofCoupling, PathPoint};
use super::polyline::{PolylineKind, PolylinePoint};
use super::MusclePath;
use crate::skeleton::{KinematicTree, SkeletonData};
use crate::{Error, Result};

/// A polyline path: `l = sum_j |p_{j+1} - p_j|` (m) over points fixed in bodies, with analytic
/// moment arms from the DOFs' world twists.
#[derive(Debug, Clone, PartialEq)]
pub struct ViaPointPath {
    points: Vec<PathPoint>,
    slots: Vec<usize>,
    coupling: DofCoupling,
}

impl ViaPointPath {
    /// A path through `points` (at least two), on the bodies of `tree`.
    pub fn new(tree: &KinematicTree, points: Vec<PathPoint>) -> Result<Self> {
        if points.len() < 2 {
            return Err(Error::invalid(format!(
                "a via-point path needs at least 2 points (origin and insertion), got {}",
                points.len()
            )));
        }
        let bodies: Vec<usize> = points.iter().map(|p| p.body).collect();
        let coupling = DofCoupling::new(tree, &bodies)?;
        let slots = bodies.iter().map(|&b| coupling.slot(b)).collect();
        Ok(Self {
            points,
            slots,
            coupling,
        })
    }

    /// The points, origin first.
    pub fn points(&self) -> &[PathPoint] {
        &self.points
    }
}

impl MusclePath for ViaPointPath {
    fn spanned_dofs(&self) -> &[usize] {
        &self.coupling.dofs
    }

    fn evaluate(&self, _q: &[f64], data: &SkeletonData, moment_arms: &mut [f64]) -> f64 {
        moment_arms.iter_mut().for_each(|r| *r = 0.0);
        let mut length = 0.0;
        let mut a = self.points[0].world(data);
        for j in 0..self.points.len() - 1 {
            let b = self.points[j + 1].world(data);
            let (l, u) = unit_or_zero(&a, &b);
            length += l;
            // dl/da = -u, dl/db = +u
            self.coupling.add(self.slots[j], None, &a, &-u, data, moment_arms);
            self.coupling.add(self.slots[j + 1], None, &b, &u, data, moment_arms);
            a = b;
        }
        length
    }

    fn polyline(&self, data: &SkeletonData, out: &mut Vec<PolylinePoint>) {
        out.clear();
        out.extend(self.points.iter().map(|p| PolylinePoint {
            position: p.world(data),
            body: p.body,
            kind: PolylineKind::Attachment,
        }));
    }
}
