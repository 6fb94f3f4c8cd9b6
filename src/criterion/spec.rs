//! Criteria as written in a model file or on the command line (RON syntax).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::{Criterion, Element, MechanicalPower, MinMax, Normalise, Power, Reserves, Sum, Weights};
use crate::{Error, Result};

/// A criterion as written: `power(p: 3.0, normalise: stress)`,
/// `sum([(1.0, power(p: 2.0)), (0.1, activation(p: 2.0))])`, ... (docs/criteria.md).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum CriterionSpec {
    /// `sum_i w_i (F_i / s_i)^p`, p >= 1.
    Power {
        /// The power p (>= 1), default 2.
        #[serde(default = "two")]
        p: f64,
        /// What each force is divided by, default `force`.
        #[serde(default)]
        normalise: Normalise,
        /// The weights w_i, default `uniform`.
        #[serde(default)]
        weights: Weights,
    },
    /// `max_i w_i u_i` plus a small quadratic term (AnyBody's min/max recruitment).
    MinMax {
        /// What each force is divided by, default `fmax`.
        #[serde(default = "fmax")]
        normalise: Normalise,
        /// The weights w_i, default `uniform`.
        #[serde(default)]
        weights: Weights,
        /// Weight eps of the secondary quadratic term (-), default 1e-3.
        #[serde(default = "secondary")]
        secondary: f64,
    },
    /// `sum_i w_i A_i^p`: the active state each muscle needs (an activation cost); the same
    /// terms as `power(p, normalise: activation, weights)`.
    Activation {
        /// The power p (>= 1), default 2.
        #[serde(default = "two")]
        p: f64,
        /// The weights w_i, default `uniform`.
        #[serde(default)]
        weights: Weights,
    },
    /// `sum_i w_i (positive P_i+ + negative P_i-)`: the mechanical power (W) of each muscle's
    /// contractile element or musculotendon, positive and negative parts.
    MechanicalPower {
        /// The element, default `contractile`.
        #[serde(default)]
        element: Element,
        /// Cost per watt of positive (shortening) power, default 1.
        #[serde(default = "one")]
        positive: f64,
        /// Cost per watt of negative (lengthening) power, default 0.
        #[serde(default)]
        negative: f64,
        /// The weights w_i, default `uniform`.
        #[serde(default)]
        weights: Weights,
    },
    /// Reserve torques per DOF where the muscles cannot deliver the torque, at a cost
    /// `weight tau^2` (criterion units / (N m)^2); only as part of a `sum`.
    Reserves {
        /// The weight of every DOF's squared reserve torque.
        weight: f64,
        /// Weights of named DOFs, overriding `weight`.
        #[serde(default)]
        per_dof: BTreeMap<String, f64>,
    },
    /// `sum_k factor_k J_k`, written as a list of `(factor, criterion)` pairs.
    Sum(Vec<(f64, CriterionSpec)>),
}

fn two() -> f64 {
    2.0
}
fn one() -> f64 {
    1.0
}
fn secondary() -> f64 {
    1e-3
}
fn fmax() -> Normalise {
    Normalise::Fmax
}

impl Default for CriterionSpec {
    fn default() -> Self {
        CriterionSpec::Power {
            p: 2.0,
            normalise: Normalise::Force,
            weights: Weights::Uniform,
        }
    }
}

impl CriterionSpec {
    /// OpenSim's static-optimisation criterion, `sum_i a_i^p`: `power(p, normalise: activation)`.
    /// In static mode with OpenSim's muscles a_i = F_i / F_opt,i exactly (the bounds carry the
    /// activations of both ends); the criterion for models imported from OpenSim (p = 2 is
    /// OpenSim's default `activation_exponent`).
    pub fn opensim_static_optimisation(p: f64) -> Self {
        CriterionSpec::Power {
            p,
            normalise: Normalise::Activation,
            weights: Weights::Uniform,
        }
    }

    /// Parses a criterion in RON syntax, e.g. `power(p: 3.0, normalise: stress)`.
    pub fn parse(text: &str) -> Result<Self> {
        let options =
            ron::Options::default().with_default_extension(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES);
        options.from_str(text).map_err(|e| {
            let message = match &e.code {
                ron::Error::NoSuchStructField { expected, found, outer } => format!(
                    "unknown field `{found}`{}; expected one of: {}",
                    outer.as_ref().map(|o| format!(" in `{o}`")).unwrap_or_default(),
                    expected.join(", ")
                ),
                ron::Error::NoSuchEnumVariant { expected, found, .. } => {
                    format!("unknown `{found}`; expected one of: {}", expected.join(", "))
                }
                other => other.to_string(),
            };
            Error::invalid(format!("criterion `{text}`: {message} (column {})", e.span.start.col))
        })
    }

    /// Builds the criterion for muscles named `muscles` and DOFs named `dofs`.
    pub fn build(&self, muscles: &[String], dofs: &[String]) -> Result<Box<dyn Criterion>> {
        if !self.has_muscle_terms() {
            return Err(Error::invalid(
                "criterion: reserves(...) alone minimises nothing of the muscles; write it in a sum, \
                 e.g. sum([(1.0, power(p: 2.0)), (1.0, reserves(weight: 1e6))])",
            ));
        }
        self.build_part(muscles, dofs)
    }

    fn build_part(&self, muscles: &[String], dofs: &[String]) -> Result<Box<dyn Criterion>> {
        Ok(match self {
            CriterionSpec::Power { p, normalise, weights } => {
                Box::new(Power::new(*p, *normalise, weights.clone(), muscles)?)
            }
            CriterionSpec::MinMax {
                normalise,
                weights,
                secondary,
            } => Box::new(MinMax::new(*normalise, weights.clone(), *secondary, muscles)?),
            CriterionSpec::Activation { p, weights } => Box::new(
                Power::new(*p, Normalise::Activation, weights.clone(), muscles)
                    .map_err(|e| Error::invalid(e.to_string().replace("power(", "activation(")))?,
            ),
            CriterionSpec::MechanicalPower {
                element,
                positive,
                negative,
                weights,
            } => Box::new(MechanicalPower::new(
                *element,
                *positive,
                *negative,
                weights.clone(),
                muscles,
            )?),
            CriterionSpec::Reserves { weight, per_dof } => Box::new(Reserves::new(*weight, per_dof, dofs)?),
            CriterionSpec::Sum(parts) => {
                let built: Result<Vec<_>> = parts
                    .iter()
                    .map(|(f, c)| Ok((*f, c.build_part(muscles, dofs)?)))
                    .collect();
                Box::new(Sum::new(built?)?)
            }
        })
    }

    fn has_muscle_terms(&self) -> bool {
        match self {
            CriterionSpec::Reserves { .. } => false,
            CriterionSpec::Sum(parts) => parts.iter().any(|(_, c)| c.has_muscle_terms()),
            _ => true,
        }
    }

    /// The muscle fields the criterion needs for every muscle (`pcsa`, `volume`), with the
    /// part that needs each.
    pub fn needs(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        let what = |normalise: Option<Normalise>, weights: &Weights, out: &mut Vec<_>| {
            if normalise == Some(Normalise::Stress) {
                out.push(("pcsa", "normalise: stress".to_string()));
            }
            if let Some(field) = weights.needs() {
                out.push((field, format!("weights: {}", weights.name())));
            }
        };
        match self {
            CriterionSpec::Power { normalise, weights, .. } | CriterionSpec::MinMax { normalise, weights, .. } => {
                what(Some(*normalise), weights, &mut out)
            }
            CriterionSpec::Activation { weights, .. } | CriterionSpec::MechanicalPower { weights, .. } => {
                what(None, weights, &mut out)
            }
            CriterionSpec::Reserves { .. } => {}
            CriterionSpec::Sum(parts) => parts.iter().for_each(|(_, c)| out.extend(c.needs())),
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::criterion::MuscleTerms;

    fn names() -> Vec<String> {
        ["a", "b"].iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn each_criterion_declares_the_conic_form_it_documents() {
        let dofs = vec!["q".to_string()];
        let form = |text: &str| {
            CriterionSpec::parse(text)
                .unwrap()
                .build(&names(), &dofs)
                .unwrap()
                .conic_form(2)
        };
        let f = form("power(p: 2.0)");
        assert!(f.is_quadratic());
        let f = form("power(p: 1.0)");
        assert!(f.is_quadratic());
        let f = form("power(p: 3.5)");
        assert_eq!((f.powers.len(), f.maxima.len()), (2, 0));
        assert_eq!(f.powers[1].exponent, 3.5);
        let f = form("min_max()");
        assert_eq!((f.maxima.len(), f.maxima[0].pieces.len()), (1, 2));
        let f = form("sum([(1.0, power(p: 3.0)), (2.0, mechanical_power()), (1.0, reserves(weight: 5.0))])");
        assert_eq!((f.powers.len(), f.maxima.len()), (2, 2));
        assert_eq!(f.reserve_weights, Some(vec![5.0]));
    }

    #[test]
    fn the_filled_form_has_the_criterion_value() {
        let c = CriterionSpec::parse("sum([(2.0, power(p: 3.0, normalise: fmax)), (1.0, power(p: 2.0))])")
            .unwrap()
            .build(&names(), &["q".to_string()])
            .unwrap();
        let terms = [
            MuscleTerms::stationary(100.0, None, None, 1.0, 100.0),
            MuscleTerms::stationary(50.0, None, None, 1.0, 50.0),
        ];
        let mut form = c.conic_form(2);
        c.fill_sample(&terms, &mut form);
        let f = [30.0, 20.0];
        let expected = 2.0 * (0.3f64.powi(3) + 0.4f64.powi(3)) + 900.0 + 400.0;
        assert!((form.value(&f) - expected).abs() < 1e-12);
    }
}
