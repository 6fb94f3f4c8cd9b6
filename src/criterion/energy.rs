//! Energy terms from the muscle states: the mechanical power of the contractile element (CE) or
//! of the whole musculotendon, with separate costs for positive and negative power.
//!
//! Over the sample interval [t_{i-1}, t_i] the work of the CE is, by the trapezium rule,
//! `W_ce(F) = 1/2 (F_{i-1} + F) (l_ce,{i-1} - l_ce,i(F))` (shortening positive), where
//! `l_ce,i(F)` is the line through the two bound states (F_lb, l_ce at u = 0) and (F_ub, l_ce at
//! u = 1). The work at the tendon end is `W_mt(F) = 1/2 (F_{i-1} + F) (l_m,{i-1} - l_m,i)`, and
//! their difference is the energy the series elastic element (SE) stores (`W_mt - W_ce`), so a
//! CE term lets the SE return stored energy for free while a musculotendon term does not.
//! `W_ce` is quadratic in F and its negative part is not convex: it is linearised per sample
//! around the previous force (clamped into the bounds), which keeps both parts convex and piecewise
//! linear; `W_mt` is linear and used as it is.

use serde::{Deserialize, Serialize};

use super::weights::MuscleWeights;
use super::{ConicForm, Criterion, MuscleTerms, Weights};
use crate::{Error, Result};

/// Which element's mechanical power a [`MechanicalPower`] term counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Element {
    /// The contractile element: energy released by the SE is free.
    #[default]
    Contractile,
    /// The whole musculotendon (CE + SE): the work done on the skeleton.
    Musculotendon,
}

/// `sum_i w_i (positive max(P_i, 0) + negative max(-P_i, 0))` with P_i the mechanical power (W)
/// of muscle i's element over the sample interval: one epigraph variable and two linear
/// constraints per muscle. Zero at the first sample (there is no interval yet).
#[derive(Debug, Clone, PartialEq)]
pub struct MechanicalPower {
    element: Element,
    positive: f64,
    negative: f64,
    weights: MuscleWeights,
    description: String,
}

impl MechanicalPower {
    /// The term for muscles `names`: costs per watt of positive and of negative power (>= 0).
    pub fn new(element: Element, positive: f64, negative: f64, weights: Weights, names: &[String]) -> Result<Self> {
        for (what, v) in [("positive", positive), ("negative", negative)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(format!(
                    "criterion mechanical_power({what}: {v}): must be >= 0"
                )));
            }
        }
        let element_name = match element {
            Element::Contractile => "contractile",
            Element::Musculotendon => "musculotendon",
        };
        let description = format!(
            "mechanical_power(element: {element_name}, positive: {positive:?}, negative: {negative:?}, weights: {})",
            weights.name()
        );
        Ok(Self {
            element,
            positive,
            negative,
            weights: MuscleWeights::new(&weights, names)?,
            description,
        })
    }

    /// (offset, slope) of the power P(F) = offset + slope F (W, W/N) of muscle `m`.
    pub fn power_map(&self, m: &MuscleTerms) -> (f64, f64) {
        if m.interval <= 0.0 {
            return (0.0, 0.0);
        }
        let dt = m.interval;
        match self.element {
            Element::Musculotendon => {
                let dl = m.lengths[0] - m.lengths[1];
                (0.5 * m.previous_force * dl / dt, 0.5 * dl / dt)
            }
            Element::Contractile => {
                let (l0, dl_df) = m.contractile_length_map();
                let f_ref = m.previous_force.clamp(m.lower, m.upper);
                let shortening = m.previous_contractile_length - (l0 + dl_df * f_ref);
                let work = 0.5 * (m.previous_force + f_ref) * shortening;
                // dW/dF = 1/2 shortening - 1/2 (F_prev + F) dl_ce/dF
                let slope = 0.5 * shortening - 0.5 * (m.previous_force + f_ref) * dl_df;
                ((work - slope * f_ref) / dt, slope / dt)
            }
        }
    }
}

impl Criterion for MechanicalPower {
    fn describe(&self) -> String {
        self.description.clone()
    }

    fn declare(&self, form: &mut ConicForm) {
        for i in 0..form.muscles() {
            form.declare_max([i, i]);
        }
    }

    fn fill(&self, muscles: &[MuscleTerms], scale: f64, form: &mut ConicForm) {
        let mean = self.weights.mean(muscles);
        for (i, m) in muscles.iter().enumerate() {
            let w = self.weights.weight(i, m, mean);
            let (a, b) = self.power_map(m);
            let term = form.next_max();
            term.cost = scale * w;
            (term.pieces[0].offset, term.pieces[0].slope) = (self.positive * a, self.positive * b);
            (term.pieces[1].offset, term.pieces[1].slope) = (-self.negative * a, -self.negative * b);
        }
    }
}
