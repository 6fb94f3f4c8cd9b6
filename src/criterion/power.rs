//! The power criterion `sum_i w_i (F_i / s_i)^p`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::{Criterion, MuscleTerms};
use crate::{Error, Result};

/// What a force is divided by before it enters the criterion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Normalise {
    /// The force itself (N).
    #[default]
    Force,
    /// Fmax: the variable is the force relative to the muscle's strength.
    Fmax,
    /// The PCSA: the variable is the muscle stress (N/m^2).
    Stress,
}

/// The weights w_i of a criterion.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Weights {
    /// w_i = 1.
    #[default]
    Uniform,
    /// w_i per muscle name; muscles not named get 1.
    Explicit(BTreeMap<String, f64>),
}

/// `sum_i w_i (F_i / s_i)^p` with p = 2 (the paper's criterion when s = 1, w = 1).
#[derive(Debug, Clone, PartialEq)]
pub struct Power {
    p: f64,
    normalise: Normalise,
    weights: Vec<f64>,
    description: String,
}

impl Power {
    /// The criterion for muscles `names`; unknown names in explicit weights are errors.
    pub fn new(p: f64, normalise: Normalise, weights: Weights, names: &[String]) -> Result<Self> {
        if p != 2.0 {
            return Err(Error::invalid(format!(
                "criterion power(p: {p}): only p = 2 (the paper's quadratic programme) is built so far"
            )));
        }
        let w = match &weights {
            Weights::Uniform => vec![1.0; names.len()],
            Weights::Explicit(map) => {
                for (name, &w) in map {
                    if !names.contains(name) {
                        return Err(Error::invalid(format!(
                            "criterion weights name `{name}`, which is not a muscle of the model (muscles: {})",
                            names.join(", ")
                        )));
                    }
                    if !(w.is_finite() && w > 0.0) {
                        return Err(Error::invalid(format!("criterion weight of `{name}` must be > 0, got {w}")));
                    }
                }
                names.iter().map(|n| map.get(n).copied().unwrap_or(1.0)).collect()
            }
        };
        let description = format!("power(p: {p}, normalise: {normalise:?}, weights: {weights:?})").to_lowercase();
        Ok(Self { p, normalise, weights: w, description })
    }

    /// The power p.
    pub fn p(&self) -> f64 {
        self.p
    }
}

impl Criterion for Power {
    fn describe(&self) -> String {
        self.description.clone()
    }

    fn quadratic_terms(&self, muscles: &[MuscleTerms], hessian: &mut [f64], gradient: &mut [f64]) {
        for (i, m) in muscles.iter().enumerate() {
            let s = match self.normalise {
                Normalise::Force => 1.0,
                Normalise::Fmax => m.fmax,
                Normalise::Stress => m.pcsa.unwrap_or(m.fmax),
            };
            hessian[i] = 2.0 * self.weights[i] / (s * s);
            gradient[i] = 0.0;
        }
    }
}
