//! The CE/SE stage of the discrete analogue: contraction over one sample interval with the
//! active state held constant, and its inverse (the active-state search).

use super::{MuscleWork, WintersStarkMuscle};
use crate::{Error, Result};

/// One CE/SE simulation over [t_{i-1}, t_i]: A held, l_m linear in time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContractionStep {
    /// l_ce at t_{i-1} (m).
    pub start_length: f64,
    /// l_m at t_{i-1} and t_i (m).
    pub lengths: [f64; 2],
    /// DT (s).
    pub dt: f64,
}

/// Largest error on the active state accepted by the search (the paper's 1e-10).
pub const ACTIVE_STATE_TOLERANCE: f64 = 1e-10;
/// Most CE/SE simulations one search may use before it reports failure.
const MAX_SEARCH_ITERATIONS: usize = 60;

impl ContractionStep {
    /// l_ce,i and F_i (N) reached with active state `active_state` held over the interval.
    pub fn simulate(
        &self,
        muscle: &WintersStarkMuscle,
        active_state: f64,
        work: &mut MuscleWork,
    ) -> Result<(f64, f64)> {
        let [l0, l1] = self.lengths;
        let dt = self.dt;
        let mut y = [self.start_length];
        // the same first step every time, so that the same arguments give the same bits: the
        // bounds are then exactly the forces of u = 0 and u = 1, and the search sees a smooth map
        let h0 = dt / 8.0;
        work.integrator
            .integrate(
                |t, y, d| {
                    let lm = l0 + (l1 - l0) * (t / dt);
                    d[0] = muscle.contractile_velocity(active_state, lm, y[0]);
                },
                0.0,
                dt,
                &mut y,
                h0,
            )
            .map_err(|e| {
                Error::invalid(format!("CE/SE simulation with A = {active_state:.6}: {e}"))
            })?;
        work.simulations += 1;
        Ok((y[0], muscle.force_at(l1, y[0])))
    }

    /// The active state whose simulation ends at `force` (N), given the bracket
    /// `(a_lo, f_lo)`, `(a_hi, f_hi)` with f_lo < force < f_hi (the dynamic bounds).
    /// Returns (A, l_ce,i, iterations). Secant steps from the two latest points, kept inside the
    /// shrinking bracket (false position with the Illinois halving when a secant leaves it).
    pub fn search_active_state(
        &self,
        muscle: &WintersStarkMuscle,
        force: f64,
        lower: (f64, f64),
        upper: (f64, f64),
        work: &mut MuscleWork,
    ) -> Result<(f64, f64, usize)> {
        let (mut a_lo, mut f_lo) = lower;
        let (mut a_hi, mut f_hi) = upper;
        let mut a = a_lo + (force - f_lo) * (a_hi - a_lo) / (f_hi - f_lo);
        let (mut a_prev, mut r_prev) = if force - f_lo < f_hi - force {
            (a_lo, f_lo - force)
        } else {
            (a_hi, f_hi - force)
        };
        let mut side = 0i8;
        for iteration in 1..=MAX_SEARCH_ITERATIONS {
            let (lce, f) = self.simulate(muscle, a, work)?;
            let r = f - force;
            // secant correction from the two latest points: the estimate of the remaining error
            let slope = (r - r_prev) / (a - a_prev);
            let step = if slope.is_finite() && slope > 0.0 {
                -r / slope
            } else {
                f64::INFINITY
            };
            if r == 0.0 || step.abs() < ACTIVE_STATE_TOLERANCE {
                work.search_iterations += iteration as u64;
                work.searches += 1;
                work.max_search_iterations = work.max_search_iterations.max(iteration);
                return Ok((a, lce, iteration));
            }
            if r < 0.0 {
                a_lo = a;
                f_lo = f;
                if side == -1 {
                    f_hi = force + (f_hi - force) / 2.0;
                }
                side = -1;
            } else {
                a_hi = a;
                f_hi = f;
                if side == 1 {
                    f_lo = force + (f_lo - force) / 2.0;
                }
                side = 1;
            }
            let secant = a + step;
            let next = if secant > a_lo && secant < a_hi {
                secant
            } else {
                a_lo + (force - f_lo) * (a_hi - a_lo) / (f_hi - f_lo)
            };
            a_prev = a;
            r_prev = r;
            a = next;
        }
        Err(Error::invalid(format!(
            "the active-state search for F = {force:.6} N did not converge in {MAX_SEARCH_ITERATIONS} CE/SE simulations"
        )))
    }
}
