//! What load sharing minimises.
//!
//! A [`Criterion`] adds its terms to the per-sample programme of [`crate::load_sharing`].
//! The paper's criterion, `sum_i w_i F_i^2`, is [`Power`] with p = 2.

mod power;

pub use power::{Normalise, Power, Weights};

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// What a criterion may know of one muscle at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MuscleTerms {
    /// Maximal isometric force Fmax (N).
    pub fmax: f64,
    /// Physiological cross-sectional area (m^2), if the model gives it.
    pub pcsa: Option<f64>,
    /// Muscle volume (m^3), if the model gives it.
    pub volume: Option<f64>,
    /// Dynamic lower bound of the force at this sample (N).
    pub lower: f64,
    /// Dynamic upper bound of the force at this sample (N).
    pub upper: f64,
}

/// A load-sharing criterion `J(F)` whose terms are quadratic and separable:
/// `J = sum_i (1/2 h_i F_i^2 + g_i F_i)` with h_i > 0.
pub trait Criterion: Send + Sync + fmt::Debug {
    /// A short description, e.g. `power(p: 2, normalise: force, weights: uniform)`.
    fn describe(&self) -> String;

    /// Writes h_i (1/N^2) and g_i (1/N) of every muscle for one sample.
    fn quadratic_terms(&self, muscles: &[MuscleTerms], hessian: &mut [f64], gradient: &mut [f64]);
}

/// A criterion as written in a model file or on the command line (RON syntax).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum CriterionSpec {
    /// `sum_i w_i (F_i / s_i)^p`.
    Power {
        /// The power p (p = 2 here; other powers come with the criteria part).
        #[serde(default = "two")]
        p: f64,
        /// What each force is divided by.
        #[serde(default)]
        normalise: Normalise,
        /// The weights w_i.
        #[serde(default)]
        weights: Weights,
    },
}

fn two() -> f64 {
    2.0
}

impl Default for CriterionSpec {
    fn default() -> Self {
        CriterionSpec::Power { p: 2.0, normalise: Normalise::Force, weights: Weights::Uniform }
    }
}

impl CriterionSpec {
    /// Parses a criterion in RON syntax, e.g. `power(p: 2.0, normalise: fmax)`.
    pub fn parse(text: &str) -> Result<Self> {
        ron::from_str(text).map_err(|e| {
            Error::invalid(format!("criterion `{text}`: {} at column {}", e.code, e.span.start.col))
        })
    }

    /// Builds the criterion for muscles named `names`.
    pub fn build(&self, names: &[String]) -> Result<Box<dyn Criterion>> {
        match self {
            CriterionSpec::Power { p, normalise, weights } => {
                Ok(Box::new(Power::new(*p, *normalise, weights.clone(), names)?))
            }
        }
    }
}
