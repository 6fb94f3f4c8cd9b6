//! OpenSim's muscles on the muscle seam: activation stages and a fibre in series with a
//! compliant tendon, in the two forms of docs/muscles.md — the dynamic one of the paper's
//! method (the activation stages' states, the last at lag 1, the fibre length at lag 0; the
//! input two samples behind the force for OpenSim's one activation state, three for the
//! paper's excitation and active state) and OpenSim's static optimisation.

use std::fmt;

use super::{ActivationStages, MAX_ACTIVATION_STATES};
use crate::muscle::{
    increasing_root, ForceBounds, Interval, InverseStep, MuscleCounters, MuscleModel, Musculotendon, StateLayout,
};
use crate::muscle::{AlongPath, ContractileElement, ContractionMethod, ContractionStep, ContractionWork};
use crate::Result;

/// Largest error on the activation accepted by the inverse's search (-).
const ACTIVATION_TOLERANCE: f64 = 1e-13;
/// Simulations of the secant search before bisection takes over.
const SEARCH_EVALUATIONS: usize = 60;
/// Largest force error (per N of F_max) of a root found by bisection.
const BISECTION_FORCE_TOLERANCE: f64 = 1e-9;
/// The next history of one step: at most the activation states and the fibre length.
type States = [f64; MAX_ACTIVATION_STATES + 1];

/// A fibre in series with a compliant tendon, with OpenSim's static-optimisation force.
pub trait FibreTendon: Send + Sync + fmt::Debug + 'static {
    /// Maximum isometric force F_max (N).
    fn max_isometric_force(&self) -> f64;
    /// Fibre velocity dl_ce/dt (m/s) at activation `activation` (-), musculotendon length
    /// `length` (m) and fibre length `fiber_length` (m).
    fn fiber_velocity(&self, activation: f64, length: f64, fiber_length: f64) -> f64;
    /// Tendon force (N), the musculotendon's force, at `length` and `fiber_length` (m).
    fn tendon_force(&self, length: f64, fiber_length: f64) -> f64;
    /// The fibre length (m) of the isometric equilibrium at activation `activation` and
    /// musculotendon length `length` (m): tendon force = fibre force along the tendon.
    fn equilibrium_fiber_length(&self, activation: f64, length: f64) -> f64;
    /// OpenSim's static-optimisation force at full activation, F_opt (N), of the musculotendon
    /// `mt` (`calcInextensibleTendonActiveFiberForce(s, 1.0)`), with the fibre length it
    /// assumes (m).
    fn static_optimal_force(&self, mt: Musculotendon) -> (f64, f64);
    /// The controls' range [min_control, max_control] (-): the activation's bounds in static
    /// optimisation.
    fn control_range(&self) -> [f64; 2];
}

/// An OpenSim muscle: activation stages `A` (OpenSim's one activation state, any
/// [`super::ActivationStage`], or the paper's excitation and active state,
/// [`crate::muscle::ActivationDynamics`]), fibre and tendon `F`; the last activation state drives
/// the fibre.
#[derive(Debug, Clone)]
pub struct OpenSimMuscle<A, F> {
    /// The activation dynamics.
    pub activation: A,
    /// The fibre and tendon.
    pub fibre: F,
}

/// Work memory: the fibre-tendon simulations and the states at the bounds (the input, and the
/// next history at u = 0 and u = 1).
#[derive(Debug, Clone, Default)]
pub struct OpenSimMuscleWork {
    /// The fibre-tendon integrator and grid.
    pub contraction: ContractionWork,
    bound_states: [(f64, States); 2],
}

/// The fibre-tendon system seen by [`ContractionStep`].
struct Contraction<'a, F>(&'a F);

impl<F: FibreTendon> ContractileElement for Contraction<'_, F> {
    fn contractile_velocity(&self, active_state: f64, length: f64, contractile_length: f64) -> f64 {
        self.0.fiber_velocity(active_state, length, contractile_length)
    }
    fn force_at(&self, length: f64, contractile_length: f64) -> f64 {
        self.0.tendon_force(length, contractile_length)
    }
}

/// The fibre-tendon system as an interval's simulation sees it: the activation held, or along
/// its path over the interval ([`ActivationStages::along_path`]).
enum Fibre<'a, F: FibreTendon> {
    Held(&'a Contraction<'a, F>),
    Path(AlongPath<'a, Contraction<'a, F>>),
}

impl<F: FibreTendon> ContractileElement for Fibre<'_, F> {
    fn contractile_velocity(&self, active_state: f64, length: f64, contractile_length: f64) -> f64 {
        match self {
            Self::Held(c) => c.contractile_velocity(active_state, length, contractile_length),
            Self::Path(p) => p.contractile_velocity(active_state, length, contractile_length),
        }
    }
    fn force_at(&self, length: f64, contractile_length: f64) -> f64 {
        match self {
            Self::Held(c) => c.force_at(length, contractile_length),
            Self::Path(p) => p.force_at(length, contractile_length),
        }
    }
    fn contractile_velocity_linearised(&self, active_state: f64, length: f64, contractile_length: f64) -> [f64; 3] {
        match self {
            Self::Held(c) => c.contractile_velocity_linearised(active_state, length, contractile_length),
            Self::Path(p) => p.contractile_velocity_linearised(active_state, length, contractile_length),
        }
    }
}

impl<A: ActivationStages, F: FibreTendon> OpenSimMuscle<A, F> {
    /// The number of activation states: the fibre length's index; the activation's is one less.
    fn fibre_index(&self) -> usize {
        self.activation.layout().len() - 1
    }

    /// The fibre `held` as the interval's simulation sees it, and the step to simulate.
    fn fibre<'a>(&'a self, held: &'a Contraction<'a, F>, interval: &Interval) -> (Fibre<'a, F>, ContractionStep) {
        let step = self.contraction(interval);
        match self.activation.along_path() {
            // the paper's stages: E_{i-3} and A_{i-2} are the history's first two states
            Some(dynamics) => {
                let (path, step) = AlongPath::new(held, dynamics, interval.history[0], interval.history[1], step);
                (Fibre::Path(path), step)
            }
            None => (Fibre::Held(held), step),
        }
    }

    fn contraction(&self, interval: &Interval) -> ContractionStep {
        ContractionStep {
            start_length: interval.history[self.fibre_index()],
            lengths: interval.lengths,
            dt: interval.dt,
        }
    }

    /// The activation stages' next history reached with `input` held; returns the activation
    /// (their last state) that drives the fibre over the interval.
    fn activation_step(&self, history: &[f64], input: f64, dt: f64, next: &mut [f64]) -> f64 {
        self.activation.step(history, input, dt, next);
        next[self.fibre_index() - 1]
    }

    fn step_on_grid(
        &self,
        interval: &Interval,
        input: f64,
        work: &mut OpenSimMuscleWork,
        counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<f64> {
        let a = self.activation_step(interval.history, input, interval.dt, next);
        let held = Contraction(&self.fibre);
        let (fibre, step) = self.fibre(&held, interval);
        let (lce, force) = step.simulate(&fibre, a, &mut work.contraction, counters)?;
        next[self.fibre_index()] = lce;
        Ok(force)
    }

    /// The bounds' forces on the grid of the interval: the next history and force at u = 0 and
    /// at u = 1.
    fn bounds_grid(
        &self,
        interval: &Interval,
        work: &mut OpenSimMuscleWork,
        counters: &mut MuscleCounters,
    ) -> Result<[(States, f64); 2]> {
        let (mut lo, mut hi) = (States::default(), States::default());
        let (a_lo, a_hi) = (
            self.activation_step(interval.history, 0.0, interval.dt, &mut lo),
            self.activation_step(interval.history, 1.0, interval.dt, &mut hi),
        );
        let held = Contraction(&self.fibre);
        let (fibre, step) = self.fibre(&held, interval);
        let ((lce_lo, lower), (lce_hi, upper)) = step.bounds(&fibre, a_lo, a_hi, &mut work.contraction, counters)?;
        let n = self.fibre_index();
        (lo[n], hi[n]) = (lce_lo, lce_hi);
        Ok([(lo, lower), (hi, upper)])
    }

    /// The tendon force (N) of the isometric equilibrium at activation `a` and length `l`.
    fn isometric_force(&self, a: f64, length: f64) -> f64 {
        self.fibre
            .tendon_force(length, self.fibre.equilibrium_fiber_length(a, length))
    }
}

impl<A: ActivationStages, F: FibreTendon + Clone> MuscleModel for OpenSimMuscle<A, F> {
    type Work = OpenSimMuscleWork;

    fn new_work(&self) -> OpenSimMuscleWork {
        OpenSimMuscleWork::default()
    }

    fn new_work_with(&self, method: ContractionMethod) -> OpenSimMuscleWork {
        OpenSimMuscleWork {
            contraction: ContractionWork::with_method(method),
            ..Default::default()
        }
    }

    fn layout(&self) -> &StateLayout {
        self.activation.layout()
    }

    fn max_isometric_force(&self) -> f64 {
        self.fibre.max_isometric_force()
    }

    fn derivatives(&self, input: f64, mt: Musculotendon, state: &[f64], rates: &mut [f64]) {
        let n = self.fibre_index();
        self.activation.rates(input, state, rates);
        rates[n] = self.fibre.fiber_velocity(state[n - 1], mt.length, state[n]);
    }

    fn force(&self, mt: Musculotendon, state: &[f64]) -> f64 {
        self.fibre.tendon_force(mt.length, state[self.fibre_index()])
    }

    fn stationary_state(&self, activation: f64, length: f64, state: &mut [f64]) {
        self.activation.stationary(activation, state);
        state[self.fibre_index()] = self.fibre.equilibrium_fiber_length(activation, length);
    }

    fn stationary_activation(&self, force: f64, length: f64) -> f64 {
        // the isometric force grows with the activation: bisection over [0, 1], ends held
        let (f0, f1) = (self.isometric_force(0.0, length), self.isometric_force(1.0, length));
        if force <= f0 {
            return 0.0;
        }
        if force >= f1 {
            return 1.0;
        }
        super::root_in_bracket(
            |a| self.isometric_force(a, length) - force,
            (0.0, f0 - force),
            (1.0, f1 - force),
        )
    }

    fn static_activation_range(&self) -> [f64; 2] {
        self.fibre.control_range()
    }

    fn static_force(&self, activation: f64, mt: Musculotendon, state: &mut [f64]) -> f64 {
        let (optimal, fiber_length) = self.fibre.static_optimal_force(mt);
        self.activation.stationary(activation, state);
        state[self.fibre_index()] = fiber_length;
        activation * optimal
    }

    fn static_activation(&self, force: f64, mt: Musculotendon) -> f64 {
        let (optimal, _) = self.fibre.static_optimal_force(mt);
        if optimal > 0.0 {
            force / optimal
        } else {
            self.fibre.control_range()[0]
        }
    }

    fn dynamic_bounds(
        &self,
        interval: &Interval,
        work: &mut OpenSimMuscleWork,
        counters: &mut MuscleCounters,
    ) -> Result<ForceBounds> {
        let [(lo, lower), (hi, upper)] = self.bounds_grid(interval, work, counters)?;
        work.bound_states = [(0.0, lo), (1.0, hi)];
        let n = self.fibre_index();
        Ok(ForceBounds {
            lower,
            upper,
            activation: [lo[n - 1], hi[n - 1]],
            contractile_length: [lo[n], hi[n]],
            previous_contractile_length: interval.history[n],
        })
    }

    fn invert(
        &self,
        interval: &Interval,
        bounds: &ForceBounds,
        force: f64,
        work: &mut OpenSimMuscleWork,
        counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<InverseStep> {
        let n = self.fibre_index();
        if let Some(side) = bounds.side_of(force) {
            let (input, states) = work.bound_states[side];
            next[..=n].copy_from_slice(&states[..=n]);
            return Ok(InverseStep { input, iterations: 0 });
        }
        // stage 1: the fibre-tendon system, iteratively (to 1e-13 in the activation: each
        // activation stage's inverse multiplies its error by about tau / DT); then the
        // activation stages' inverses, to the input
        let held = Contraction(&self.fibre);
        let (fibre, step) = self.fibre(&held, interval);
        let search = |work: &mut OpenSimMuscleWork, counters: &mut MuscleCounters, a: f64| {
            step.simulate(&fibre, a, &mut work.contraction, counters)
                .map(|(lce, f)| (f, lce))
        };
        let lower = (bounds.activation[0], bounds.lower);
        let upper = (bounds.activation[1], bounds.upper);
        let (a, lce, iterations) = match increasing_root(
            |a| search(work, counters, a),
            force,
            lower,
            upper,
            ACTIVATION_TOLERANCE,
            SEARCH_EVALUATIONS,
        ) {
            Ok(found) => found,
            // a force that only just leaves a slack tendon's zero: the force rises from zero
            // so steeply past an activation threshold that the secant creeps; bisection
            // halves the bracket down to the tolerance
            Err(e) => bisect(
                |a| search(work, counters, a),
                force,
                lower,
                upper,
                self.max_isometric_force(),
            )
            .map(|(a, lce, k)| (a, lce, SEARCH_EVALUATIONS + k))
            .ok_or_else(|| crate::Error::invalid(format!("the activation search for F = {force:.6} N failed: {e}")))?,
        };
        counters.count_search(iterations);
        let input = self.activation.invert(interval.history, a, interval.dt, next)?;
        next[n] = lce;
        Ok(InverseStep { input, iterations })
    }

    fn discrete_step(
        &self,
        interval: &Interval,
        input: f64,
        work: &mut OpenSimMuscleWork,
        counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<f64> {
        // the grid of the interval comes from the bounds, as in the inverse
        self.bounds_grid(interval, work, counters)?;
        self.step_on_grid(interval, input, work, counters, next)
    }
}

/// The activation (-) whose force `simulate(a) = (force, fibre length)` meets `target` (N), by
/// bisection of the bracket `lower`, `upper` ((activation, force) at each end) down to
/// [`ACTIVATION_TOLERANCE`]; with the fibre length and the simulations it took. `None` when
/// the force there misses the target by more than [`BISECTION_FORCE_TOLERANCE`] F_max (a
/// force that jumps over the target) or a simulation fails.
fn bisect(
    mut simulate: impl FnMut(f64) -> Result<(f64, f64)>,
    target: f64,
    lower: (f64, f64),
    upper: (f64, f64),
    max_isometric_force: f64,
) -> Option<(f64, f64, usize)> {
    let (mut lo, mut hi) = (lower.0, upper.0);
    let mut best: Option<(f64, f64, f64)> = None;
    for k in 1..=200 {
        let mid = 0.5 * (lo + hi);
        let (f, lce) = simulate(mid).ok()?;
        if best.is_none_or(|(_, _, miss)| (f - target).abs() < miss) {
            best = Some((mid, lce, (f - target).abs()));
        }
        if f < target {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= ACTIVATION_TOLERANCE || f == target {
            let (a, lce, miss) = best?;
            return (miss <= BISECTION_FORCE_TOLERANCE * max_isometric_force).then_some((a, lce, k));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A force that is zero up to an activation threshold and then rises as the square root of
    /// the excess (a slack tendon taken up within the interval): the secant search with false
    /// position creeps towards a target just above zero and gives up after its 60 evaluations
    /// (measured: all three targets); the bisection meets each in 41.
    #[test]
    fn bisection_meets_a_target_the_secant_search_gives_up_on() {
        let force = |a: f64| 3.0 * (a - 0.0188).max(0.0).powf(0.5);
        let simulate = |a: f64| Ok((force(a), 0.1 + a));
        let (lower, upper) = ((1.7e-8, force(1.7e-8)), (0.125, force(0.125)));
        let mut checked = 0;
        for target in [1e-6, 1e-5, 1e-4] {
            let secant = increasing_root(
                &simulate,
                target,
                lower,
                upper,
                ACTIVATION_TOLERANCE,
                SEARCH_EVALUATIONS,
            );
            let (a, lce, k) = bisect(simulate, target, lower, upper, 1000.0).expect("bisection");
            assert!(
                (force(a) - target).abs() <= BISECTION_FORCE_TOLERANCE * 1000.0,
                "{target}: {a}"
            );
            assert_eq!(lce, 0.1 + a);
            assert!(k <= 50, "{k} bisections");
            checked += usize::from(secant.is_err());
        }
        assert_eq!(checked, 3, "the secant search met a target: no case for the bisection");
    }
}
