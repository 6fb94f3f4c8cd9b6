//! Weighted sums of criteria, and reserve actuators as a part of a criterion.

use std::collections::BTreeMap;

use super::{ConicForm, Criterion, MuscleTerms};
use crate::{Error, Result};

/// `sum_k factor_k J_k`: the terms of every part, each scaled by its factor (>= 0).
#[derive(Debug)]
pub struct Sum {
    parts: Vec<(f64, Box<dyn Criterion>)>,
}

impl Sum {
    /// The sum of `parts` (factor, criterion); at least one part, factors finite and >= 0.
    pub fn new(parts: Vec<(f64, Box<dyn Criterion>)>) -> Result<Self> {
        if parts.is_empty() {
            return Err(Error::invalid(
                "criterion sum([]) needs at least one (factor, criterion) pair",
            ));
        }
        if let Some((f, c)) = parts.iter().find(|(f, _)| !(f.is_finite() && *f >= 0.0)) {
            return Err(Error::invalid(format!(
                "criterion sum: the factor of `{}` must be >= 0, got {f}",
                c.describe()
            )));
        }
        Ok(Self { parts })
    }
}

impl Criterion for Sum {
    fn describe(&self) -> String {
        let parts: Vec<String> = self
            .parts
            .iter()
            .map(|(f, c)| format!("({f:?}, {})", c.describe()))
            .collect();
        format!("sum([{}])", parts.join(", "))
    }

    fn declare(&self, form: &mut ConicForm) {
        for (_, c) in &self.parts {
            c.declare(form);
        }
    }

    fn fill(&self, muscles: &[MuscleTerms], scale: f64, form: &mut ConicForm) {
        for (f, c) in &self.parts {
            c.fill(muscles, scale * f, form);
        }
    }

    fn reads_bounds(&self) -> [bool; 2] {
        self.parts.iter().fold([false, false], |[lo, hi], (_, c)| {
            let [l, h] = c.reads_bounds();
            [lo || l, hi || h]
        })
    }
}

/// Reserve actuators: one ideal torque per DOF, used where the muscles cannot deliver the net
/// torque, at a cost `weight_k tau_k^2` (criterion units per (N m)^2). The weights are not
/// multiplied by the factor of a sum. Adds no muscle terms.
#[derive(Debug, Clone, PartialEq)]
pub struct Reserves {
    weights: Vec<f64>,
    description: String,
}

impl Reserves {
    /// Reserves at `weight` for every DOF of `dofs`, except those named in `per_dof`.
    pub fn new(weight: f64, per_dof: &BTreeMap<String, f64>, dofs: &[String]) -> Result<Self> {
        let check = |what: &str, w: f64| {
            if w.is_finite() && w > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(format!(
                    "criterion reserves: the weight {what}must be > 0, got {w}"
                )))
            }
        };
        check("", weight)?;
        for (name, &w) in per_dof {
            if !dofs.contains(name) {
                return Err(Error::invalid(format!(
                    "criterion reserves name `{name}`, which is not a DOF of the model (DOFs: {})",
                    dofs.join(", ")
                )));
            }
            check(&format!("of `{name}` "), w)?;
        }
        let weights = dofs.iter().map(|d| per_dof.get(d).copied().unwrap_or(weight)).collect();
        let pairs: Vec<String> = per_dof.iter().map(|(k, v)| format!("\"{k}\": {v:?}")).collect();
        let description = format!("reserves(weight: {weight:?}, per_dof: {{{}}})", pairs.join(", "));
        Ok(Self { weights, description })
    }

    /// The weight per DOF (criterion units / (N m)^2).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }
}

impl Criterion for Reserves {
    fn describe(&self) -> String {
        self.description.clone()
    }

    fn declare(&self, form: &mut ConicForm) {
        match &mut form.reserve_weights {
            Some(w) => w.iter_mut().zip(&self.weights).for_each(|(a, b)| *a += b),
            None => form.reserve_weights = Some(self.weights.clone()),
        }
    }

    fn fill(&self, _muscles: &[MuscleTerms], _scale: f64, _form: &mut ConicForm) {}

    fn reads_bounds(&self) -> [bool; 2] {
        [false, false]
    }
}
