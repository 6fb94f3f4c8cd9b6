//! OpenSim's muscles on the muscle seam: an activation stage and a fibre in series with a
//! compliant tendon, in the two forms of docs/muscles.md — the dynamic one of the paper's
//! method (activation at lag 1, fibre length at lag 0, the input two samples behind the force)
//! and OpenSim's static optimisation.

use std::fmt;

use super::ActivationStage;
use crate::muscle::{
    increasing_root, ForceBounds, Interval, InverseStep, MuscleCounters, MuscleModel, Musculotendon, StateInfo,
    StateLayout,
};
use crate::muscle::{ContractileElement, ContractionMethod, ContractionStep, ContractionWork};
use crate::Result;

/// The states: the activation at lag 1, the fibre length at lag 0; the input at lag 2, held
/// over its interval (0.5) and its activation over the next (another 0.5).
const LAYOUT: StateLayout = StateLayout::new(
    &[
        StateInfo {
            name: "activation",
            lag: 1,
            unit: "-",
        },
        StateInfo {
            name: "fiber_length",
            lag: 0,
            unit: "m",
        },
    ],
    2,
    1.0,
);
/// Largest error on the activation accepted by the inverse's search (-).
const ACTIVATION_TOLERANCE: f64 = 1e-13;
const ACT: usize = 0;
const LCE: usize = 1;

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

/// An OpenSim muscle: activation stage `A`, fibre and tendon `F`.
#[derive(Debug, Clone)]
pub struct OpenSimMuscle<A, F> {
    /// The activation dynamics.
    pub activation: A,
    /// The fibre and tendon.
    pub fibre: F,
}

/// Work memory: the fibre-tendon simulations and the states at the bounds ([u, a, l_ce] at
/// u = 0 and u = 1).
#[derive(Debug, Clone, Default)]
pub struct OpenSimMuscleWork {
    /// The fibre-tendon integrator and grid.
    pub contraction: ContractionWork,
    bound_states: [[f64; 3]; 2],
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

impl<A: ActivationStage, F: FibreTendon> OpenSimMuscle<A, F> {
    fn contraction(interval: &Interval) -> ContractionStep {
        ContractionStep {
            start_length: interval.history[LCE],
            lengths: interval.lengths,
            dt: interval.dt,
        }
    }

    /// The activation of the next history (a_{i-1}) reached with input u_{i-2} = `input`.
    fn activation_step(&self, history: &[f64], input: f64, dt: f64) -> f64 {
        self.activation.next(history[ACT], input, dt)
    }

    fn step_on_grid(
        &self,
        interval: &Interval,
        input: f64,
        work: &mut OpenSimMuscleWork,
        counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<f64> {
        let a = self.activation_step(interval.history, input, interval.dt);
        let (lce, force) =
            Self::contraction(interval).simulate(&Contraction(&self.fibre), a, &mut work.contraction, counters)?;
        next[ACT] = a;
        next[LCE] = lce;
        Ok(force)
    }

    fn bounds_grid(
        &self,
        interval: &Interval,
        work: &mut OpenSimMuscleWork,
        counters: &mut MuscleCounters,
    ) -> Result<[(f64, f64, f64); 2]> {
        let (a_lo, a_hi) = (
            self.activation_step(interval.history, 0.0, interval.dt),
            self.activation_step(interval.history, 1.0, interval.dt),
        );
        let ((lce_lo, lower), (lce_hi, upper)) = Self::contraction(interval).bounds(
            &Contraction(&self.fibre),
            a_lo,
            a_hi,
            &mut work.contraction,
            counters,
        )?;
        Ok([(a_lo, lce_lo, lower), (a_hi, lce_hi, upper)])
    }

    /// The tendon force (N) of the isometric equilibrium at activation `a` and length `l`.
    fn isometric_force(&self, a: f64, length: f64) -> f64 {
        self.fibre
            .tendon_force(length, self.fibre.equilibrium_fiber_length(a, length))
    }
}

impl<A: ActivationStage + Clone + 'static, F: FibreTendon + Clone> MuscleModel for OpenSimMuscle<A, F> {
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
        &LAYOUT
    }

    fn max_isometric_force(&self) -> f64 {
        self.fibre.max_isometric_force()
    }

    fn derivatives(&self, input: f64, mt: Musculotendon, state: &[f64], rates: &mut [f64]) {
        rates[ACT] = self.activation.rate(input, state[ACT]);
        rates[LCE] = self.fibre.fiber_velocity(state[ACT], mt.length, state[LCE]);
    }

    fn force(&self, mt: Musculotendon, state: &[f64]) -> f64 {
        self.fibre.tendon_force(mt.length, state[LCE])
    }

    fn stationary_state(&self, activation: f64, length: f64, state: &mut [f64]) {
        state[ACT] = activation;
        state[LCE] = self.fibre.equilibrium_fiber_length(activation, length);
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
        state[ACT] = activation;
        state[LCE] = fiber_length;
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
        let [(a_lo, lce_lo, lower), (a_hi, lce_hi, upper)] = self.bounds_grid(interval, work, counters)?;
        work.bound_states = [[0.0, a_lo, lce_lo], [1.0, a_hi, lce_hi]];
        Ok(ForceBounds {
            lower,
            upper,
            activation: [a_lo, a_hi],
            contractile_length: [lce_lo, lce_hi],
            previous_contractile_length: interval.history[LCE],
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
        if let Some(side) = bounds.side_of(force) {
            let [input, a, lce] = work.bound_states[side];
            next[ACT] = a;
            next[LCE] = lce;
            return Ok(InverseStep { input, iterations: 0 });
        }
        // stage 1: the fibre-tendon system, iteratively (to 1e-13 in the activation: the
        // activation stage's inverse multiplies its error by about tau / DT); stage 2: the
        // activation's input
        let step = Self::contraction(interval);
        let fibre = Contraction(&self.fibre);
        let (a, lce, iterations) = increasing_root(
            |a| {
                step.simulate(&fibre, a, &mut work.contraction, counters)
                    .map(|(lce, f)| (f, lce))
            },
            force,
            (bounds.activation[0], bounds.lower),
            (bounds.activation[1], bounds.upper),
            ACTIVATION_TOLERANCE,
            60,
        )
        .map_err(|e| crate::Error::invalid(format!("the activation search for F = {force:.6} N failed: {e}")))?;
        counters.count_search(iterations);
        let input = self.activation.input_for(interval.history[ACT], a, interval.dt)?;
        next[ACT] = a;
        next[LCE] = lce;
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
