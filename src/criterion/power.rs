//! The power criterion `sum_i w_i u_i^p`, with `u_i` the normalised force, for any real p >= 1.

use super::weights::MuscleWeights;
use super::{ConicForm, Criterion, MuscleTerms, Normalise, Weights};
use crate::{Error, Result};

/// `sum_i w_i (F_i / s_i)^p` (p >= 1): p = 1 is a linear programme, p = 2 a quadratic one, any
/// other p one power cone per muscle. With `normalise: force, weights: uniform, p: 2` it is the
/// paper's sum of squared forces.
#[derive(Debug, Clone, PartialEq)]
pub struct Power {
    p: f64,
    normalise: Normalise,
    weights: MuscleWeights,
    description: String,
}

impl Power {
    /// The criterion for muscles `names`; p must be finite and >= 1, explicit weights must name
    /// muscles of the model.
    pub fn new(p: f64, normalise: Normalise, weights: Weights, names: &[String]) -> Result<Self> {
        if !(p.is_finite() && p >= 1.0) {
            return Err(Error::invalid(format!(
                "criterion power(p: {p}): p must be a number >= 1 (p < 1 is not convex)"
            )));
        }
        let description = format!(
            "power(p: {p:?}, normalise: {}, weights: {})",
            normalise.name(),
            weights.name()
        );
        Ok(Self {
            p,
            normalise,
            weights: MuscleWeights::new(&weights, names)?,
            description,
        })
    }

    /// The power p.
    pub fn p(&self) -> f64 {
        self.p
    }

    /// The normaliser.
    pub fn normalise(&self) -> Normalise {
        self.normalise
    }

    /// The conic form this p takes.
    fn kind(&self) -> Kind {
        if self.p == 1.0 {
            Kind::Linear
        } else if self.p == 2.0 {
            Kind::Quadratic
        } else {
            Kind::Cone
        }
    }
}

enum Kind {
    Linear,
    Quadratic,
    Cone,
}

impl Criterion for Power {
    fn describe(&self) -> String {
        self.description.clone()
    }

    fn declare(&self, form: &mut ConicForm) {
        if let Kind::Cone = self.kind() {
            for i in 0..form.muscles() {
                form.declare_power(i, self.p);
            }
        }
    }

    fn fill(&self, muscles: &[MuscleTerms], scale: f64, form: &mut ConicForm) {
        let mean = self.weights.mean(muscles);
        for (i, m) in muscles.iter().enumerate() {
            let w = scale * self.weights.weight(i, m, mean);
            let (a, b) = self.normalise.map(m);
            match self.kind() {
                // u >= 0 on the bounds (forces and active states are not negative): |u| = u
                Kind::Linear => form.add_quadratic(i, 0.0, w * b),
                Kind::Quadratic => form.add_square(i, w, a, b),
                Kind::Cone => {
                    let term = form.next_power();
                    (term.offset, term.slope, term.cost) = (a, b, w);
                }
            }
        }
    }

    /// Only `normalise: activation` reads the bounds (the active state's line through them).
    fn reads_bounds(&self) -> [bool; 2] {
        let reads = self.normalise == Normalise::Activation;
        [reads, reads]
    }
}
