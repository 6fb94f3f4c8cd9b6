//! Exact polish for smooth non-quadratic criteria (power terms with p > 1, no maximum terms):
//! Newton's method on the KKT conditions, started from clarabel's answer. Each step replaces
//! the criterion by its local quadratic model (separable: a diagonal Hessian) and solves that
//! with the exact active-set [`Polish`], which checks every KKT condition of the model; at the
//! fixed point they are the conditions of the criterion itself.

use super::polish::{Polish, Quadratic};
use crate::criterion::{ConicForm, PowerTerm};

/// Work memory for the Newton polish (sized for one problem).
#[derive(Debug, Clone)]
pub(crate) struct Smooth {
    hessian: Vec<f64>,
    gradient: Vec<f64>,
    previous: Vec<f64>,
    saved: Vec<f64>,
}

impl Smooth {
    pub(crate) fn new(muscles: usize) -> Self {
        let zeros = vec![0.0; muscles];
        Self {
            hessian: zeros.clone(),
            gradient: zeros.clone(),
            previous: zeros.clone(),
            saved: zeros,
        }
    }

    /// True when `form` is smooth enough for Newton: power terms only, no maximum terms.
    pub(crate) fn applies(form: &ConicForm) -> bool {
        form.maxima.is_empty() && !form.powers.is_empty()
    }

    /// Polishes `forces` in place for the criterion `p`'s quadratic part plus `powers`;
    /// returns false (forces unchanged) when Newton does not reach a point that passes the KKT
    /// checks within 30 steps.
    pub(crate) fn run(&mut self, polish: &mut Polish, p: &Quadratic, powers: &[PowerTerm], forces: &mut [f64]) -> bool {
        self.saved.copy_from_slice(forces);
        for _ in 0..30 {
            if !self.local_model(p, powers, forces) {
                break;
            }
            self.previous.copy_from_slice(forces);
            let local = Quadratic {
                hessian: &self.hessian,
                gradient: &self.gradient,
                ..*p
            };
            if !polish.run(&local, forces) {
                break;
            }
            let moved = forces
                .iter()
                .zip(&self.previous)
                .map(|(a, b)| (a - b).abs() / (1.0 + b.abs()))
                .fold(0.0, f64::max);
            if moved < 1e-13 {
                return true;
            }
        }
        forces.copy_from_slice(&self.saved);
        false
    }

    /// The quadratic model `1/2 h F^2 + g F` of the criterion around `forces`; false where the
    /// criterion has no finite positive curvature.
    fn local_model(&mut self, p: &Quadratic, powers: &[PowerTerm], forces: &[f64]) -> bool {
        self.hessian.copy_from_slice(p.hessian);
        for (i, g) in self.gradient.iter_mut().enumerate() {
            *g = p.gradient[i] + p.hessian[i] * forces[i];
        }
        for t in powers {
            let u = t.offset + t.slope * forces[t.muscle];
            let p = t.exponent;
            self.gradient[t.muscle] += t.cost * p * u.abs().powf(p - 1.0) * u.signum() * t.slope;
            self.hessian[t.muscle] += t.cost * p * (p - 1.0) * u.abs().powf(p - 2.0) * t.slope * t.slope;
        }
        for i in 0..forces.len() {
            if !(self.hessian[i] > 0.0 && self.hessian[i].is_finite() && self.gradient[i].is_finite()) {
                return false;
            }
            // model gradient at F is h F + g': store g' = g(F) - h F
            self.gradient[i] -= self.hessian[i] * forces[i];
        }
        true
    }
}
