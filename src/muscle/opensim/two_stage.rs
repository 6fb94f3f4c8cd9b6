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
use crate::muscle::{
    ActivationSearch, AlongPath, ContractileElement, ContractionMethod, ContractionStep, ContractionWork,
};
use crate::Result;

/// Largest error on the activation accepted by the inverse's search (-).
const ACTIVATION_TOLERANCE: f64 = 1e-13;
/// [`ACTIVATION_TOLERANCE`] with [`ContractionMethod::Verner`] (-): F(a) on its grid is noisy at
/// about 5e-9 N where the steps are stiff (rounding amplified through the pair's coefficients
/// of up to 207), 3e-11 of the activation at dF/da ~ 150 N, and below that the secant's last
/// steps only chase the noise. Measured on DAS3's first 0.05 s: 7.35 simulations per search
/// at 1e-13, 5.14 at 1e-11, the forces against the reference unchanged (8.2e-11 relative at
/// worst). For DT = 10 ms and above; shorter intervals take it times DT / 10 ms (the
/// activation stages' inverses multiply its error by about (T / DT)^2: at DT = 1 ms and 1e-11
/// the input missed the contract tests' 1e-8).
const VERNER_ACTIVATION_TOLERANCE: f64 = 1e-11;
/// Simulations of the secant search before bisection takes over.
const SEARCH_EVALUATIONS: usize = 60;
/// Largest force error (per N of F_max) of a root found by bisection.
const BISECTION_FORCE_TOLERANCE: f64 = 1e-9;
/// The next history of one step: at most the activation states and the fibre length.
type States = [f64; MAX_ACTIVATION_STATES + 1];
/// The Newton search accepts its step when the step's own error, from the slope's (taken to be
/// [`SLOPE_ERROR`] relative) and from the curvature of F(a), is below this (a tenth of
/// [`ACTIVATION_TOLERANCE`]).
const NEWTON_ACCEPTANCE: f64 = 0.1 * ACTIVATION_TOLERANCE;
/// The relative error allowed for in a sensitivity's dF/da: it is the derivative of the
/// discrete steps themselves, to rounding (measured against central differences of F(a) on
/// the grid: within their own resolution, 1e-7).
const SLOPE_ERROR: f64 = 1e-8;
/// Simulations of the Newton search before the secant search takes over from the bracket.
const NEWTON_EVALUATIONS: usize = 12;

/// A fibre in series with a compliant tendon, with OpenSim's static-optimisation force.
pub trait FibreTendon: Send + Sync + fmt::Debug + 'static {
    /// Maximum isometric force F_max (N).
    fn max_isometric_force(&self) -> f64;
    /// Fibre velocity dl_ce/dt (m/s) at activation `activation` (-), musculotendon length
    /// `length` (m) and fibre length `fiber_length` (m).
    fn fiber_velocity(&self, activation: f64, length: f64, fiber_length: f64) -> f64;
    /// [`FibreTendon::fiber_velocity`] (m/s) on one side of zero velocity: the lengthening
    /// (`lengthening` true) or the shortening force-velocity relation continued across zero,
    /// where the relation switches formula there (Schutte's); by default the velocity itself.
    fn fiber_velocity_on_side(&self, activation: f64, length: f64, fiber_length: f64, lengthening: bool) -> f64 {
        let _ = lengthening;
        self.fiber_velocity(activation, length, fiber_length)
    }
    /// Whether [`FibreTendon::fiber_velocity_on_side`] continues two formulas across zero
    /// velocity (false, the default).
    fn velocity_has_sides(&self) -> bool {
        false
    }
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

    /// [`FibreTendon::fiber_velocity`] (the same bits) with its derivatives by the fibre length
    /// (1/s) and by the activation (m/s): [v, dv/dl_ce, dv/da], where the fibre gives them
    /// analytically. None (the default): the activation search takes the secant.
    fn fiber_velocity_sensitivities(&self, activation: f64, length: f64, fiber_length: f64) -> Option<[f64; 3]> {
        let _ = (activation, length, fiber_length);
        None
    }

    /// [`FibreTendon::tendon_force`] (the same bits) and its derivative by the fibre length
    /// (N/m), where the fibre gives it analytically (else None, the default).
    fn tendon_force_and_slope(&self, length: f64, fiber_length: f64) -> Option<(f64, f64)> {
        let _ = (length, fiber_length);
        None
    }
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
    /// How the activation is searched (`InverseOptions::activation_search`): by default the
    /// bracketed secant on F(a) alone; [`ActivationSearch::Newton`] on the sensitivity where
    /// the fibre gives one.
    pub search: ActivationSearch,
    bound_states: [(f64, States); 2],
    recent: Recent,
}

/// What the last inversions of this muscle found: the start of the next search.
#[derive(Debug, Clone, Copy, Default)]
struct Recent {
    /// The activations of the last inversions, latest first.
    activations: [f64; 3],
    /// How many of `activations` are of consecutive samples ending at `fibre`.
    count: usize,
    /// The fibre length the latest inversion reached (m): the next interval continues it when
    /// its history starts there.
    fibre: f64,
    /// The curvature of F(a) over its slope (1/-) the latest Newton search saw.
    curvature: Option<f64>,
}

impl Recent {
    /// Records an inversion at `history` (the interval's) that reached `activation`, `fibre`.
    fn record(&mut self, history_activation: f64, history_fibre: f64, activation: f64, fibre: f64) {
        if self.count == 0 || !self.continues(history_activation, history_fibre) {
            self.count = 0;
        }
        self.activations = [activation, self.activations[0], self.activations[1]];
        self.count = (self.count + 1).min(3);
        self.fibre = fibre;
    }

    /// Whether an interval starting at `activation`, `fibre` follows the latest inversion.
    fn continues(&self, activation: f64, fibre: f64) -> bool {
        self.count > 0
            && self.activations[0].to_bits() == activation.to_bits()
            && self.fibre.to_bits() == fibre.to_bits()
    }

    /// The activation extrapolated to the interval starting at `activation`, `fibre` (from
    /// the last three, quadratically; two, linearly), or None.
    fn extrapolated(&self, activation: f64, fibre: f64) -> Option<f64> {
        if !self.continues(activation, fibre) {
            return None;
        }
        let [a0, a1, a2] = self.activations;
        match self.count {
            3 => Some(3.0 * a0 - 3.0 * a1 + a2),
            2 => Some(2.0 * a0 - a1),
            _ => None,
        }
    }
}

/// The fibre-tendon system seen by [`ContractionStep`].
struct Contraction<'a, F>(&'a F);

impl<F: FibreTendon> ContractileElement for Contraction<'_, F> {
    fn contractile_velocity(&self, active_state: f64, length: f64, contractile_length: f64) -> f64 {
        self.0.fiber_velocity(active_state, length, contractile_length)
    }
    fn contractile_velocity_on_side(
        &self,
        active_state: f64,
        length: f64,
        contractile_length: f64,
        lengthening: bool,
    ) -> f64 {
        self.0
            .fiber_velocity_on_side(active_state, length, contractile_length, lengthening)
    }
    fn velocity_has_sides(&self) -> bool {
        self.0.velocity_has_sides()
    }
    fn force_scale(&self) -> Option<f64> {
        Some(self.0.max_isometric_force())
    }
    fn force_at(&self, length: f64, contractile_length: f64) -> f64 {
        self.0.tendon_force(length, contractile_length)
    }
    fn contractile_velocity_sensitivities(
        &self,
        active_state: f64,
        length: f64,
        contractile_length: f64,
    ) -> Option<[f64; 3]> {
        self.0
            .fiber_velocity_sensitivities(active_state, length, contractile_length)
    }
    fn force_and_slope_at(&self, length: f64, contractile_length: f64) -> Option<(f64, f64)> {
        self.0.tendon_force_and_slope(length, contractile_length)
    }
}

/// The fibre-tendon system as an interval's simulation sees it: the activation held, or along
/// its path over the interval ([`ActivationStages::along_path`]).
// one per muscle and interval, on the stack: boxing the path (its two cached A paths) would
// allocate in the per-sample loop, which tests/allocations.rs forbids
#[allow(clippy::large_enum_variant)]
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
    fn contractile_velocity_on_side(
        &self,
        active_state: f64,
        length: f64,
        contractile_length: f64,
        lengthening: bool,
    ) -> f64 {
        match self {
            Self::Held(c) => c.contractile_velocity_on_side(active_state, length, contractile_length, lengthening),
            Self::Path(p) => p.contractile_velocity_on_side(active_state, length, contractile_length, lengthening),
        }
    }
    fn velocity_has_sides(&self) -> bool {
        match self {
            Self::Held(c) => c.velocity_has_sides(),
            Self::Path(p) => p.velocity_has_sides(),
        }
    }
    fn force_scale(&self) -> Option<f64> {
        match self {
            Self::Held(c) => c.force_scale(),
            Self::Path(p) => p.force_scale(),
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
    fn contractile_velocity_sensitivities(
        &self,
        active_state: f64,
        length: f64,
        contractile_length: f64,
    ) -> Option<[f64; 3]> {
        match self {
            Self::Held(c) => c.contractile_velocity_sensitivities(active_state, length, contractile_length),
            Self::Path(p) => p.contractile_velocity_sensitivities(active_state, length, contractile_length),
        }
    }
    fn force_and_slope_at(&self, length: f64, contractile_length: f64) -> Option<(f64, f64)> {
        match self {
            Self::Held(c) => c.force_and_slope_at(length, contractile_length),
            Self::Path(p) => p.force_and_slope_at(length, contractile_length),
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
        let (history_activation, history_fibre) = (interval.history[n - 1], interval.history[n]);
        if let Some(side) = bounds.side_of(force) {
            let (input, states) = work.bound_states[side];
            next[..=n].copy_from_slice(&states[..=n]);
            work.recent
                .record(history_activation, history_fibre, states[n - 1], states[n]);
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
        let newton = if work.search == ActivationSearch::Secant {
            NewtonOutcome::NotApplicable
        } else {
            let start = work.recent.extrapolated(history_activation, history_fibre);
            // a simulation that fails inside the search leaves it to the secant (and its
            // bisection), as before
            newton_search(&step, &fibre, force, lower, upper, start, work, counters).unwrap_or(NewtonOutcome::Failed {
                lower,
                upper,
                iterations: 0,
            })
        };
        let (newton_iterations, found) = match newton {
            NewtonOutcome::Found(found) => (0, Ok(found)),
            // the secant search, from the bracket Newton's method narrowed where it ran
            outcome => {
                let (iterations, lower, upper) = match outcome {
                    NewtonOutcome::Failed {
                        lower,
                        upper,
                        iterations,
                    } => (iterations, lower, upper),
                    _ => (0, lower, upper),
                };
                let tolerance = if work.contraction.method == ContractionMethod::Verner {
                    // the activation stages' inverses multiply its error by about (T / DT)^2
                    (VERNER_ACTIVATION_TOLERANCE * (interval.dt / 0.01).min(1.0)).max(ACTIVATION_TOLERANCE)
                } else {
                    ACTIVATION_TOLERANCE
                };
                let found = increasing_root(
                    |a| search(work, counters, a),
                    force,
                    lower,
                    upper,
                    tolerance,
                    SEARCH_EVALUATIONS,
                );
                (iterations, found)
            }
        };
        let (a, lce, iterations) = match found.map(|(a, lce, k)| (a, lce, k + newton_iterations)) {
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
        work.recent.record(history_activation, history_fibre, a, lce);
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

/// How the Newton search ended.
enum NewtonOutcome {
    /// (activation, fibre length, simulations).
    Found((f64, f64, usize)),
    /// No sensitivity here (not Kutta-Merson on a grid, or a fibre without analytic slopes).
    NotApplicable,
    /// Not converged in [`NEWTON_EVALUATIONS`]: the bracket it narrowed to, and the
    /// simulations it took.
    Failed {
        lower: (f64, f64),
        upper: (f64, f64),
        iterations: usize,
    },
}

/// The activation whose simulation ends at `force` (N), by Newton's method on the sensitivity
/// dF/da carried through the interval's grid ([`ContractionStep::simulate_sensitive`]), kept
/// in the bracket `lower`, `upper` ((activation, force) at u = 0 and 1): from `start` (the
/// activation extrapolated from the last inversions) where it lies inside the bracket, else
/// from false position; each simulation gives F and dF/da, and the search ends at the first
/// Newton step whose own error, |step| (SLOPE_ERROR + 2 K |step|) with K the curvature of F(a)
/// over its slope (from this search's last two slopes, or the last search's before a second),
/// is below [`NEWTON_ACCEPTANCE`]: it returns the stepped activation with the fibre length
/// moved along its sensitivity (F is `force` to first order). A step that leaves the bracket
/// is replaced by false position in it.
#[allow(clippy::too_many_arguments)]
fn newton_search<C: ContractileElement>(
    step: &ContractionStep,
    fibre: &C,
    force: f64,
    lower: (f64, f64),
    upper: (f64, f64),
    start: Option<f64>,
    work: &mut OpenSimMuscleWork,
    counters: &mut MuscleCounters,
) -> Result<NewtonOutcome> {
    let ((mut a_lo, mut f_lo), (mut a_hi, mut f_hi)) = (lower, upper);
    let false_position = |(a_lo, f_lo): (f64, f64), (a_hi, f_hi): (f64, f64)| {
        let a = a_lo + (force - f_lo) * (a_hi - a_lo) / (f_hi - f_lo);
        if a > a_lo && a < a_hi {
            a
        } else {
            0.5 * (a_lo + a_hi)
        }
    };
    let mut a = match start {
        Some(a) if a > a_lo && a < a_hi => a,
        _ => false_position(lower, upper),
    };
    let mut curvature = work.recent.curvature;
    let mut last: Option<(f64, f64)> = None;
    let mut used = 0;
    for evaluation in 1..=NEWTON_EVALUATIONS {
        used = evaluation;
        let Some(r) = step.simulate_sensitive(fibre, a, &work.contraction, counters)? else {
            return Ok(if evaluation == 1 {
                NewtonOutcome::NotApplicable
            } else {
                NewtonOutcome::Failed {
                    lower: (a_lo, f_lo),
                    upper: (a_hi, f_hi),
                    iterations: evaluation - 1,
                }
            });
        };
        let residual = r.force - force;
        if residual == 0.0 {
            return Ok(NewtonOutcome::Found((a, r.contractile_length, evaluation)));
        }
        if residual < 0.0 {
            (a_lo, f_lo) = (a, r.force);
        } else {
            (a_hi, f_hi) = (a, r.force);
        }
        let slope = r.force_slope;
        if let Some((a_last, slope_last)) = last {
            let k = (slope - slope_last).abs() / ((a - a_last).abs() * slope.min(slope_last));
            if k.is_finite() && k >= 0.0 {
                curvature = Some(k);
                work.recent.curvature = Some(k);
            }
        }
        let delta = -residual / slope;
        let stepped = a + delta;
        if slope > 0.0 && delta.is_finite() && stepped >= a_lo && stepped <= a_hi {
            last = Some((a, slope));
            let accepted =
                curvature.is_some_and(|k| delta.abs() * (SLOPE_ERROR + 2.0 * k * delta.abs()) <= NEWTON_ACCEPTANCE);
            if accepted {
                return Ok(NewtonOutcome::Found((
                    stepped,
                    r.contractile_length + r.length_slope * delta,
                    evaluation,
                )));
            }
            a = stepped;
        } else {
            last = None;
            a = false_position((a_lo, f_lo), (a_hi, f_hi));
        }
        if a_hi - a_lo <= ACTIVATION_TOLERANCE {
            break;
        }
    }
    Ok(NewtonOutcome::Failed {
        lower: (a_lo, f_lo),
        upper: (a_hi, f_hi),
        iterations: used,
    })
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
