//! Per-muscle weights w_i and normalisers s_i shared by the criteria.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::MuscleTerms;
use crate::{Error, Result};

/// What a force is divided by before it enters the criterion: the criterion's variable
/// `u_i = offset_i + F_i / s_i`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Normalise {
    /// The force itself: u = F (N).
    #[default]
    Force,
    /// Fmax: u = F / Fmax (-), the force relative to the muscle's strength.
    Fmax,
    /// The PCSA: u = F / PCSA, the muscle stress (N/m^2).
    Stress,
    /// The active state the muscle needs for F at this sample: u = A_i(F_i) (-). With dynamics
    /// A_i is the line through the two bound states (F_lb, A_lb) and (F_ub, A_ub), exact at both;
    /// in static mode (the first sample: A = 0 and A = 1 at F_lb and F_ub = Fmax) it is
    /// OpenSim's activation a = (F - F_rest) / (F_full - F_rest). See docs/criteria.md.
    Activation,
}

impl Normalise {
    /// (offset, slope) of the variable u = offset + slope F for muscle `m` (slope in 1/N times
    /// u's unit).
    pub fn map(self, m: &MuscleTerms) -> (f64, f64) {
        match self {
            Normalise::Force => (0.0, 1.0),
            Normalise::Fmax => (0.0, 1.0 / m.fmax),
            Normalise::Stress => (0.0, 1.0 / m.pcsa.unwrap_or(m.fmax)),
            Normalise::Activation => m.activation_map(),
        }
    }

    /// The name as written in a criterion.
    pub fn name(self) -> &'static str {
        match self {
            Normalise::Force => "force",
            Normalise::Fmax => "fmax",
            Normalise::Stress => "stress",
            Normalise::Activation => "activation",
        }
    }
}

/// The weights w_i of a criterion's terms.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Weights {
    /// w_i = 1.
    #[default]
    Uniform,
    /// w_i per muscle name; muscles not named get 1.
    Explicit(BTreeMap<String, f64>),
    /// w_i = Fmax_i / mean Fmax (-): larger muscles cost more.
    Fmax,
    /// w_i = PCSA_i / mean PCSA (-); every muscle needs a `pcsa`.
    Pcsa,
    /// w_i = volume_i / mean volume (-); every muscle needs a `volume` (Happee and Van der
    /// Helm's energy criterion weights the squared active state by volume).
    Volume,
}

impl Weights {
    /// A short name for descriptions.
    pub fn name(&self) -> String {
        match self {
            Weights::Uniform => "uniform".into(),
            Weights::Explicit(map) => {
                let pairs: Vec<String> = map.iter().map(|(k, v)| format!("\"{k}\": {v}")).collect();
                format!("explicit({{{}}})", pairs.join(", "))
            }
            Weights::Fmax => "fmax".into(),
            Weights::Pcsa => "pcsa".into(),
            Weights::Volume => "volume".into(),
        }
    }

    /// What the weights need from every muscle, as the name of the muscle field.
    pub fn needs(&self) -> Option<&'static str> {
        match self {
            Weights::Pcsa => Some("pcsa"),
            Weights::Volume => Some("volume"),
            _ => None,
        }
    }
}

/// Weights resolved for the muscles of one model.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MuscleWeights {
    kind: Weights,
    explicit: Vec<f64>,
}

impl MuscleWeights {
    /// Checks the weights against the muscle names and resolves explicit ones.
    pub(crate) fn new(weights: &Weights, names: &[String]) -> Result<Self> {
        let explicit = match weights {
            Weights::Explicit(map) => {
                for (name, &w) in map {
                    if !names.contains(name) {
                        return Err(Error::invalid(format!(
                            "criterion weights name `{name}`, which is not a muscle of the model (muscles: {})",
                            names.join(", ")
                        )));
                    }
                    if !(w.is_finite() && w > 0.0) {
                        return Err(Error::invalid(format!(
                            "criterion weight of `{name}` must be > 0, got {w}"
                        )));
                    }
                }
                names.iter().map(|n| map.get(n).copied().unwrap_or(1.0)).collect()
            }
            _ => Vec::new(),
        };
        Ok(Self {
            kind: weights.clone(),
            explicit,
        })
    }

    /// The size-based weights' mean size at this sample (1 for the others).
    pub(crate) fn mean(&self, muscles: &[MuscleTerms]) -> f64 {
        let sum: f64 = muscles.iter().map(|m| self.size(m)).sum();
        if matches!(self.kind, Weights::Fmax | Weights::Pcsa | Weights::Volume) && sum > 0.0 {
            sum / muscles.len() as f64
        } else {
            1.0
        }
    }

    /// w_i for muscle `i`, given `mean` from [`MuscleWeights::mean`].
    pub(crate) fn weight(&self, i: usize, m: &MuscleTerms, mean: f64) -> f64 {
        match self.kind {
            Weights::Uniform => 1.0,
            Weights::Explicit(_) => self.explicit[i],
            _ => self.size(m) / mean,
        }
    }

    fn size(&self, m: &MuscleTerms) -> f64 {
        match self.kind {
            Weights::Fmax => m.fmax,
            Weights::Pcsa => m.pcsa.unwrap_or(m.fmax),
            Weights::Volume => m.volume.unwrap_or(m.fmax),
            _ => 1.0,
        }
    }
}
