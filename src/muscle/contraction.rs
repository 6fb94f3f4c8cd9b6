//! The CE/SE stage of the discrete analogue: contraction over one sample interval with the
//! active state held constant, and its inverse (the active-state search), for any contractile
//! element with a series elastic tendon.

use super::root::increasing_root;
use super::MuscleCounters;
use crate::integrate::{ExponentialRosenbrock, KuttaMerson, Linearised, Tolerances};
use crate::{Error, Result};

/// A contractile element in series with an elastic element: what the CE/SE simulation needs.
pub trait ContractileElement {
    /// dl_ce/dt (m/s) with the active state `active_state` (-) held, at musculotendon length
    /// `length` (m) and contractile length `contractile_length` (m).
    fn contractile_velocity(&self, active_state: f64, length: f64, contractile_length: f64) -> f64;
    /// Musculotendon force (N) at musculotendon length `length` and contractile length
    /// `contractile_length` (m): the series elastic element's force.
    fn force_at(&self, length: f64, contractile_length: f64) -> f64;

    /// dl_ce/dt (m/s) as [`ContractileElement::contractile_velocity`], with its partial
    /// derivatives by `contractile_length` and by `length` (both 1/s): what the exponential
    /// integrator linearises. By default central differences (steps of 1e-7 m); an element
    /// with analytic curves gives them exactly.
    fn contractile_velocity_linearised(&self, active_state: f64, length: f64, contractile_length: f64) -> [f64; 3] {
        linearised_by_differences(self, active_state, length, contractile_length)
    }
}

/// [`ContractileElement::contractile_velocity_linearised`] by central differences (steps of
/// 1e-7 m): the default, for elements without analytic derivatives.
pub fn linearised_by_differences<C: ContractileElement + ?Sized>(
    element: &C,
    active_state: f64,
    length: f64,
    contractile_length: f64,
) -> [f64; 3] {
    let h = 1e-7;
    let v = |l: f64, lce: f64| element.contractile_velocity(active_state, l, lce);
    [
        v(length, contractile_length),
        (v(length, contractile_length + h) - v(length, contractile_length - h)) / (2.0 * h),
        (v(length + h, contractile_length) - v(length - h, contractile_length)) / (2.0 * h),
    ]
}

/// How the CE/SE simulations integrate dl_ce/dt over an interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ContractionMethod {
    /// The paper's adaptive Kutta-Merson method at tolerances 1e-9 (m and relative): the
    /// default, as before. Its forces are off by up to 2e-5 relative on the paper's movement
    /// (against [`ContractionMethod::Reference`], tests/fast_integration.rs).
    #[default]
    KuttaMerson,
    /// The exponential Rosenbrock method of order four ([`ExponentialRosenbrock`]) on the
    /// analytic linearisation, to [`FAST_LENGTH_TOLERANCE`]: no stability limit, and forces
    /// within 1e-8 relative (plus the search's resolution) of the reference.
    ExponentialRosenbrock,
    /// Kutta-Merson at tolerances 1e-12: the reference the other methods are tested against.
    Reference,
}

/// Local error estimate per step (m of l_ce) allowed to the exponential method: what the
/// forces need. The force error is the series elastic stiffness times the length error,
/// k_se = k (F + F_max / (e^sh - 1)) with k = sh / SE_max (149 1/m for the paper's muscle):
/// 1e-10 m is 2e-8 of the force at rest (12.5 N) and less above it. Measured on the bundled
/// motions against the reference: forces within 1e-8 relative plus the search's resolution
/// (tests/fast_integration.rs); 1e-9 m gave 1.2e-7 relative, 1e-12 m no better than 1e-10.
pub const FAST_LENGTH_TOLERANCE: f64 = 1e-10;

/// Work memory of the CE/SE simulations of one muscle: the integrators and the grid of the
/// current interval.
#[derive(Debug, Clone)]
pub struct ContractionWork {
    /// Which integrator the simulations use.
    pub method: ContractionMethod,
    /// The Kutta-Merson CE/SE integrator ([`ContractionMethod::KuttaMerson`] and
    /// [`ContractionMethod::Reference`]).
    pub integrator: KuttaMerson,
    /// The fast CE/SE integrator ([`ContractionMethod::ExponentialRosenbrock`]).
    pub fast: ExponentialRosenbrock,
    /// The integration grid of the current interval (s from its start; the last is DT).
    pub grid: Vec<f64>,
    grid_other: Vec<f64>,
}

impl ContractionWork {
    /// Work memory with the default integrator (Kutta-Merson at 1e-9).
    pub fn new() -> Self {
        Self {
            method: ContractionMethod::default(),
            fast: ExponentialRosenbrock::new(Tolerances {
                abs_tol: FAST_LENGTH_TOLERANCE,
                rel_tol: 0.0,
                min_step: 1e-12,
                max_steps: 200_000,
            }),
            integrator: KuttaMerson::new(
                1,
                Tolerances {
                    abs_tol: 1e-9,
                    rel_tol: 1e-9,
                    min_step: 1e-12,
                    max_steps: 200_000,
                },
            ),
            grid: Vec::with_capacity(64),
            grid_other: Vec::with_capacity(64),
        }
    }
}

impl ContractionWork {
    /// Work memory that integrates with `method`.
    pub fn with_method(method: ContractionMethod) -> Self {
        let mut work = Self::new();
        work.method = method;
        if method == ContractionMethod::Reference {
            work.integrator = KuttaMerson::new(
                1,
                Tolerances {
                    abs_tol: 1e-12,
                    rel_tol: 1e-12,
                    min_step: 1e-14,
                    max_steps: 2_000_000,
                },
            );
        }
        work
    }
}

impl Default for ContractionWork {
    fn default() -> Self {
        Self::new()
    }
}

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
    /// The bounds' simulations, and the integration grid of this interval in `work.grid`.
    ///
    /// The adaptive method of `work.method` simulates the upper bound's active state `a_hi` (the
    /// fastest change of force) and records its steps: that grid, replayed, gives the same bits.
    /// The lower bound's `a_lo` is replayed on it, and its error estimate checked; where the grid
    /// is too coarse for `a_lo` (its error estimate too large, or the replay unstable: a low
    /// active state makes the CE/SE equation stiff, and an explicit step on a grid made for a
    /// high one can diverge), `a_lo` is simulated adaptively as well and both are replayed on
    /// the union of the two grids. Every later simulation of the interval (the search) runs on the same grid, so the
    /// force at the end is a smooth function of the active state (the secant search converges
    /// cleanly) and the bounds are exactly the forces of u = 0 and u = 1.
    /// The replay is accepted where its error estimate stays within ten times the tolerance
    /// (the integrator's own tolerance: 1e-9, [`FAST_LENGTH_TOLERANCE`] or the reference's 1e-12). Returns ((l_ce, F) at `a_lo`, (l_ce, F) at `a_hi`): 2 CE/SE
    /// simulations, or 5.
    pub fn bounds<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        a_lo: f64,
        a_hi: f64,
        work: &mut ContractionWork,
        counters: &mut MuscleCounters,
    ) -> Result<((f64, f64), (f64, f64))> {
        work.grid.clear();
        let upper = self.adaptive(muscle, a_hi, work, counters, false)?;
        if let Ok((lower, worst)) = self.replay(muscle, a_lo, work, counters) {
            if worst <= 10.0 {
                return Ok((lower, upper));
            }
        }
        work.grid_other.clear();
        self.adaptive(muscle, a_lo, work, counters, true)?;
        let ContractionWork { grid, grid_other, .. } = work;
        grid.extend_from_slice(grid_other);
        grid.sort_by(f64::total_cmp);
        grid.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * self.dt);
        Ok((
            self.simulate(muscle, a_lo, work, counters)?,
            self.simulate(muscle, a_hi, work, counters)?,
        ))
    }

    /// An adaptive simulation that records its steps into `work.grid` (or `work.grid_other`).
    fn adaptive<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        a: f64,
        work: &mut ContractionWork,
        counters: &mut MuscleCounters,
        other: bool,
    ) -> Result<(f64, f64)> {
        let [l0, l1] = self.lengths;
        let dt = self.dt;
        let ContractionWork {
            method,
            integrator,
            fast,
            grid,
            grid_other,
        } = work;
        let points = if other { grid_other } else { grid };
        let failed = |e: Error| Error::invalid(format!("CE/SE simulation with A = {a:.6}: {e}"));
        let end = match method {
            ContractionMethod::KuttaMerson | ContractionMethod::Reference => {
                let mut y = [self.start_length];
                let steps = integrator
                    .integrate_recording(
                        |t, y, d| d[0] = muscle.contractile_velocity(a, l0 + (l1 - l0) * (t / dt), y[0]),
                        0.0,
                        dt,
                        &mut y,
                        dt / 8.0,
                        points,
                    )
                    .map_err(failed)?;
                counters.integration_steps += (steps.accepted + steps.rejected) as u64;
                y[0]
            }
            ContractionMethod::ExponentialRosenbrock => {
                let (linearised, value) = self.equation(muscle, a);
                let (y, steps) = fast
                    .integrate_recording(linearised, value, 0.0, dt, self.start_length, points)
                    .map_err(failed)?;
                counters.integration_steps += (steps.accepted + steps.rejected) as u64;
                y
            }
        };
        counters.simulations += 1;
        Ok((end, muscle.force_at(l1, end)))
    }

    /// dl_ce/dt at (t, l_ce) with A held at `a`: linearised, and alone.
    fn equation<'a, C: ContractileElement + ?Sized>(
        &self,
        muscle: &'a C,
        a: f64,
    ) -> (impl Fn(f64, f64) -> Linearised + 'a, impl Fn(f64, f64) -> f64 + 'a) {
        let [l0, l1] = self.lengths;
        let dt = self.dt;
        let rate = (l1 - l0) / dt;
        (
            move |t: f64, y: f64| {
                let [v, by_contractile, by_length] =
                    muscle.contractile_velocity_linearised(a, l0 + (l1 - l0) * (t / dt), y);
                [v, by_contractile, by_length * rate]
            },
            move |t: f64, y: f64| muscle.contractile_velocity(a, l0 + (l1 - l0) * (t / dt), y),
        )
    }

    /// l_ce,i and F_i (N) reached with active state `active_state` held over the interval, on
    /// the grid of the last [`ContractionStep::bounds`] of `work`.
    pub fn simulate<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        active_state: f64,
        work: &mut ContractionWork,
        counters: &mut MuscleCounters,
    ) -> Result<(f64, f64)> {
        self.replay(muscle, active_state, work, counters).map(|(end, _)| end)
    }

    /// A simulation on `work.grid`, with the largest error estimate over the tolerance.
    fn replay<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        active_state: f64,
        work: &mut ContractionWork,
        counters: &mut MuscleCounters,
    ) -> Result<((f64, f64), f64)> {
        let [l0, l1] = self.lengths;
        let dt = self.dt;
        let ContractionWork {
            method,
            integrator,
            fast,
            grid,
            ..
        } = work;
        let failed = |e: Error| Error::invalid(format!("CE/SE simulation with A = {active_state:.6}: {e}"));
        let (end, worst) = match method {
            ContractionMethod::KuttaMerson | ContractionMethod::Reference => {
                let mut y = [self.start_length];
                let worst = integrator
                    .integrate_on_grid(
                        |t, y, d| d[0] = muscle.contractile_velocity(active_state, l0 + (l1 - l0) * (t / dt), y[0]),
                        0.0,
                        grid,
                        &mut y,
                    )
                    .map_err(failed)?;
                (y[0], worst)
            }
            ContractionMethod::ExponentialRosenbrock => {
                let (linearised, value) = self.equation(muscle, active_state);
                fast.integrate_on_grid(linearised, value, 0.0, grid, self.start_length)
                    .map_err(failed)?
            }
        };
        counters.integration_steps += grid.len() as u64;
        counters.simulations += 1;
        Ok(((end, muscle.force_at(l1, end)), worst))
    }

    /// The active state whose simulation ends at `force` (N), given the bracket
    /// `(a_lo, f_lo)`, `(a_hi, f_hi)` with f_lo < force < f_hi (the dynamic bounds).
    /// Returns (A, l_ce,i, CE/SE simulations used).
    pub fn search_active_state<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        force: f64,
        lower: (f64, f64),
        upper: (f64, f64),
        work: &mut ContractionWork,
        counters: &mut MuscleCounters,
    ) -> Result<(f64, f64, usize)> {
        let found = increasing_root(
            |a| self.simulate(muscle, a, work, counters).map(|(lce, f)| (f, lce)),
            force,
            lower,
            upper,
            ACTIVE_STATE_TOLERANCE,
            MAX_SEARCH_ITERATIONS,
        )
        .map_err(|e| Error::invalid(format!("the active-state search for F = {force:.6} N failed: {e}")))?;
        counters.count_search(found.2);
        Ok(found)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::muscle::winters_stark::tests::paper_muscle;
    use crate::muscle::{Interval, MuscleModel};

    /// The exponential method keeps the contracts of the default: the bounds are bit-equal to
    /// the discrete step at u = 0 and 1, the inverse recovers the input of a discrete step, and
    /// the bounds agree with the reference to 1e-8 relative (floor 1 N), over rest, rises,
    /// falls, stretch and shortening, low active states and long intervals.
    #[test]
    fn the_exponential_method_keeps_the_contracts_and_meets_the_reference() {
        let m = paper_muscle();
        let work_of = |method| m.new_work_with(method);
        let (mut fast, mut reference) = (
            work_of(ContractionMethod::ExponentialRosenbrock),
            work_of(ContractionMethod::Reference),
        );
        let mut c = MuscleCounters::default();
        let (mut next, mut inv) = ([0.0; 3], [0.0; 3]);
        let mut checked = 0;
        for &dt in &[0.002, 0.01, 0.02] {
            for &(e, a) in &[(0.0, 0.0), (0.6, 0.2), (0.2, 0.7), (1.0, 1.0), (0.01, 0.001)] {
                for &dl in &[-0.004, 0.0, 0.003] {
                    let mut h = [0.0; 3];
                    m.stationary_state(a, 0.3, &mut h);
                    h[0] = e;
                    let interval = Interval {
                        history: &h,
                        lengths: [0.3, 0.3 + dl * dt / 0.01],
                        dt,
                    };
                    let b = m.dynamic_bounds(&interval, &mut fast, &mut c).unwrap();
                    let r = m.dynamic_bounds(&interval, &mut reference, &mut c).unwrap();
                    // 1e-8 relative plus 1e-10 Fmax (0.25 uN): the worst measured is 9e-8 N at
                    // 7.4 N (the lower bound from rest, shortening, DT = 2 ms), 1.3e-8 relative,
                    // and halving the tolerance does not reduce it (open)
                    for (x, y) in [(b.lower, r.lower), (b.upper, r.upper)] {
                        assert!(
                            (x - y).abs() <= 1e-8 * y.abs() + 1e-10 * m.fmax,
                            "dt {dt} e {e} a {a} dl {dl}: {x} vs reference {y}"
                        );
                    }
                    for (u, bound) in [(0.0, b.lower), (1.0, b.upper)] {
                        let f = m.discrete_step(&interval, u, &mut fast, &mut c, &mut next).unwrap();
                        assert_eq!(f.to_bits(), bound.to_bits(), "dt {dt} e {e} a {a} dl {dl} u {u}");
                    }
                    for u in [0.2, 0.55, 0.9] {
                        let f = m.discrete_step(&interval, u, &mut fast, &mut c, &mut next).unwrap();
                        let b = m.dynamic_bounds(&interval, &mut fast, &mut c).unwrap();
                        if f <= b.lower + 1e-6 || f >= b.upper - 1e-6 {
                            continue; // too close to a bound to resolve the input
                        }
                        m.invert(&interval, &b, f, &mut fast, &mut c, &mut inv).unwrap();
                        assert!(
                            (inv[1] - next[1]).abs() < 1e-10,
                            "dt {dt} e {e} a {a} dl {dl} u {u}: A {} vs {}",
                            inv[1],
                            next[1]
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 60, "{checked}");
    }
}
