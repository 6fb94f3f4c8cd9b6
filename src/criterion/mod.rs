//! What load sharing minimises.
//!
//! A [`Criterion`] declares the structure of its terms once ([`Criterion::declare`]) and writes
//! their numbers at every sample ([`Criterion::fill`]) into a [`ConicForm`]: quadratic and linear
//! terms, power terms (power cones) and maximum terms (epigraphs), which
//! [`crate::load_sharing`] turns into one conic programme per sample without reallocating.
//! The paper's criterion, `sum_i F_i^2`, is [`Power`] with p = 2. Every criterion, its conic form
//! and its cost per sample are in docs/criteria.md.

mod energy;
mod form;
mod min_max;
mod power;
mod spec;
mod sum;
mod terms;
mod weights;

pub use energy::{Element, MechanicalPower};
pub use form::{ConicForm, MaxTerm, Piece, PowerTerm};
pub use min_max::MinMax;
pub use power::Power;
pub use spec::CriterionSpec;
pub use sum::{Reserves, Sum};
pub use terms::MuscleTerms;
pub use weights::{Normalise, Weights};

use std::fmt;

/// A load-sharing criterion `J(F)`, written as terms of a conic programme.
///
/// The structure ([`Criterion::declare`]) is fixed for a solve; the numbers
/// ([`Criterion::fill`]) may change at every sample with the muscles' bounds and states.
pub trait Criterion: Send + Sync + fmt::Debug {
    /// A short description in the criterion syntax, e.g. `power(p: 2.0, normalise: force, ...)`.
    fn describe(&self) -> String;

    /// Declares the power and maximum terms (and reserves) in `form`, once per solve.
    fn declare(&self, form: &mut ConicForm);

    /// Adds this sample's numbers, multiplied by `scale`, to `form`: the quadratic and linear
    /// terms by `ConicForm::add_*`, then the declared power and maximum terms, in the order of
    /// `declare`, through `ConicForm::next_power` / `next_max`. `muscles` has one entry per
    /// muscle.
    fn fill(&self, muscles: &[MuscleTerms], scale: f64, form: &mut ConicForm);

    /// Whether [`Criterion::fill`] reads the muscles' lower and upper force bounds (or the
    /// states at them: `MuscleTerms::lower`, `upper`, `active_state`, `contractile_length`)
    /// beyond using them as the programme's bounds. The inverse's
    /// `BoundsPolicy::Needed` computes a muscle's bound only where the answer needs it, and
    /// so every bound a criterion reads, at every sample. By default both (every bound
    /// computed: the safe answer for a criterion that does not say).
    fn reads_bounds(&self) -> [bool; 2] {
        [true, true]
    }
}

impl dyn Criterion + '_ {
    /// A conic form for `muscles` muscles with this criterion's structure declared.
    pub fn conic_form(&self, muscles: usize) -> ConicForm {
        let mut form = ConicForm::new(muscles);
        self.declare(&mut form);
        form
    }

    /// Overwrites `form`'s numbers with this sample's (a form declared by [`Criterion::declare`]).
    pub fn fill_sample(&self, muscles: &[MuscleTerms], form: &mut ConicForm) {
        form.begin_sample();
        self.fill(muscles, 1.0, form);
    }
}
