//! The min/max criterion (AnyBody's muscle recruitment): minimise the largest normalised force.

use super::weights::MuscleWeights;
use super::{ConicForm, Criterion, MuscleTerms, Normalise, Weights};
use crate::{Error, Result};

/// `max_i w_i u_i + eps sum_i w_i u_i^2 / u_ref` with `u_i` the normalised force: an epigraph
/// variable t >= w_i u_i for every muscle, plus a small quadratic term that makes the solution
/// unique (muscles below the maximum, e.g. antagonists, share by the quadratic rule).
/// `u_ref` is the largest u any muscle can reach at the sample, so that `eps` is relative
/// whatever the normaliser.
#[derive(Debug, Clone, PartialEq)]
pub struct MinMax {
    normalise: Normalise,
    weights: MuscleWeights,
    secondary: f64,
    description: String,
}

impl MinMax {
    /// The criterion for muscles `names` with secondary weight `secondary` (eps >= 0, -).
    pub fn new(normalise: Normalise, weights: Weights, secondary: f64, names: &[String]) -> Result<Self> {
        if !(secondary.is_finite() && secondary >= 0.0) {
            return Err(Error::invalid(format!(
                "criterion min_max(secondary: {secondary}): must be >= 0"
            )));
        }
        let description = format!(
            "min_max(normalise: {}, weights: {}, secondary: {secondary:?})",
            normalise.name(),
            weights.name()
        );
        Ok(Self {
            normalise,
            weights: MuscleWeights::new(&weights, names)?,
            secondary,
            description,
        })
    }
}

impl Criterion for MinMax {
    fn describe(&self) -> String {
        self.description.clone()
    }

    fn declare(&self, form: &mut ConicForm) {
        form.declare_max(0..form.muscles());
    }

    fn fill(&self, muscles: &[MuscleTerms], scale: f64, form: &mut ConicForm) {
        let mean = self.weights.mean(muscles);
        let mut reference = 0.0f64;
        for m in muscles {
            let (a, b) = self.normalise.map(m);
            reference = reference.max((a + b * m.upper).abs());
        }
        let reference = if reference > 0.0 { reference } else { 1.0 };
        for (i, m) in muscles.iter().enumerate() {
            let w = self.weights.weight(i, m, mean);
            let (a, b) = self.normalise.map(m);
            form.add_square(i, scale * self.secondary * w / reference, a, b);
        }
        let term = form.next_max();
        term.cost = scale;
        for (piece, m) in term.pieces.iter_mut().zip(muscles) {
            let w = self.weights.weight(piece.muscle, m, mean);
            let (a, b) = self.normalise.map(m);
            (piece.offset, piece.slope) = (w * a, w * b);
        }
    }
    /// The secondary term's scale reads every upper bound; `normalise: activation` reads both.
    fn reads_bounds(&self) -> [bool; 2] {
        [self.normalise == Normalise::Activation, true]
    }
}
