//! The lumped Hill-type muscle of Winters and Stark, as used by Happee (1994), Table 1.

use std::sync::Arc;

use super::contraction::{ContractionStep, ACTIVE_STATE_TOLERANCE};
use super::root::increasing_root;
use super::{
    BoundState, ForceBounds, ForceVelocity, Interval, InverseStep, MuscleDynamics, MuscleState, MuscleWork,
    ParallelElastic, SeriesElastic,
};
use crate::Result;

/// Neural excitation and active-state dynamics: two first-order systems in series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActivationDynamics {
    /// Neural-excitation time constant T_ne (s).
    pub excitation_time: f64,
    /// Active-state rise time constant T_act (s), used while E > A.
    pub activation_time: f64,
    /// Active-state decay time constant T_deact (s), used while E <= A.
    pub deactivation_time: f64,
    /// Minimal (resting) active state A_min (-): A_r = A_min + (1 - A_min) A.
    pub minimal_active_state: f64,
}

impl ActivationDynamics {
    /// dE/dt = (u - E) / T_ne (1/s).
    pub fn excitation_rate(&self, input: f64, excitation: f64) -> f64 {
        (input - excitation) / self.excitation_time
    }

    /// dA/dt = (E - A) / T_a with T_a = T_act if E > A else T_deact (1/s).
    pub fn active_state_rate(&self, excitation: f64, active_state: f64) -> f64 {
        let tau = if excitation > active_state {
            self.activation_time
        } else {
            self.deactivation_time
        };
        (excitation - active_state) / tau
    }

    /// The rescaled active state A_r (-), never below A_min.
    pub fn rescaled(&self, active_state: f64) -> f64 {
        self.minimal_active_state + (1.0 - self.minimal_active_state) * active_state
    }

    /// The active state whose rescaled value is `rescaled`.
    pub fn unscaled(&self, rescaled: f64) -> f64 {
        (rescaled - self.minimal_active_state) / (1.0 - self.minimal_active_state)
    }

    /// Discrete coefficient of excitation, c_ne = 1 - exp(-DT / T_ne).
    pub fn excitation_coefficient(&self, dt: f64) -> f64 {
        -(-dt / self.excitation_time).exp_m1()
    }

    /// Discrete coefficient of the active state, c_a = 1 - exp(-DT / T_a), T_a by the sign of E - A.
    pub fn active_state_coefficient(&self, dt: f64, rising: bool) -> f64 {
        let tau = if rising {
            self.activation_time
        } else {
            self.deactivation_time
        };
        -(-dt / tau).exp_m1()
    }

    /// Discrete excitation: E_i = E_{i-1} + (u_{i-1} - E_{i-1}) c_ne.
    pub fn next_excitation(&self, excitation: f64, input: f64, dt: f64) -> f64 {
        excitation + (input - excitation) * self.excitation_coefficient(dt)
    }

    /// Discrete active state: A_i = A_{i-1} + (E_{i-1} - A_{i-1}) c_a(E_{i-1}, A_{i-1}).
    pub fn next_active_state(&self, active_state: f64, excitation: f64, dt: f64) -> f64 {
        active_state + (excitation - active_state) * self.active_state_coefficient(dt, excitation >= active_state)
    }

    /// Inverse of the active-state stage: E_{i-2} from A_{i-2} and A_{i-1}.
    pub fn excitation_for(&self, active_state: f64, next_active_state: f64, dt: f64) -> f64 {
        let rising = next_active_state >= active_state;
        active_state + (next_active_state - active_state) / self.active_state_coefficient(dt, rising)
    }

    /// Inverse of the excitation stage: u_{i-3} from E_{i-3} and E_{i-2}.
    pub fn input_for(&self, excitation: f64, next_excitation: f64, dt: f64) -> f64 {
        excitation + (next_excitation - excitation) / self.excitation_coefficient(dt)
    }
}

/// The Winters-Stark muscle: activation dynamics, a contractile element with a force-velocity
/// relation, a series elastic element and an optional parallel elastic element.
#[derive(Debug, Clone)]
pub struct WintersStarkMuscle {
    /// Maximal isometric force Fmax (N).
    pub fmax: f64,
    /// Excitation and active-state dynamics.
    pub activation: ActivationDynamics,
    /// CE force-velocity relation.
    pub force_velocity: Arc<dyn ForceVelocity>,
    /// Series elastic element.
    pub series_elastic: Arc<dyn SeriesElastic>,
    /// Parallel elastic element (None: F_pe = 0, as in the paper).
    pub parallel_elastic: Option<Arc<dyn ParallelElastic>>,
}

/// A force within this of a bound (N) is that bound: no search is run for it.
pub const BOUND_SNAP: f64 = 1e-9;

impl WintersStarkMuscle {
    /// Musculotendon force (N) when l_m = `length` and l_ce = `contractile_length`: the SE force.
    pub fn force_at(&self, length: f64, contractile_length: f64) -> f64 {
        self.series_elastic.force(length - contractile_length)
    }

    /// dl_ce/dt (m/s) with active state `active_state` held, at l_m = `length`.
    pub fn contractile_velocity(&self, active_state: f64, length: f64, contractile_length: f64) -> f64 {
        let mut force = self.force_at(length, contractile_length);
        if let Some(pe) = &self.parallel_elastic {
            force -= pe.force(contractile_length);
        }
        let relative = force / (self.activation.rescaled(active_state) * self.fmax);
        self.force_velocity.velocity(relative)
    }

    fn passive(&self, contractile_length: f64) -> f64 {
        self.parallel_elastic
            .as_ref()
            .map_or(0.0, |pe| pe.force(contractile_length))
    }
}

impl MuscleDynamics for WintersStarkMuscle {
    fn max_isometric_force(&self) -> f64 {
        self.fmax
    }

    fn derivatives(&self, input: f64, length: f64, state: &MuscleState) -> MuscleState {
        MuscleState {
            excitation: self.activation.excitation_rate(input, state.excitation),
            active_state: self.activation.active_state_rate(state.excitation, state.active_state),
            contractile_length: self.contractile_velocity(state.active_state, length, state.contractile_length),
        }
    }

    fn force(&self, length: f64, state: &MuscleState) -> f64 {
        self.force_at(length, state.contractile_length)
    }

    fn stationary_state(&self, activation: f64, length: f64) -> MuscleState {
        // F_se(l_m - l_ce) = A_r Fmax + F_pe(l_ce): without a PE in closed form, else by bisection
        let active = self.activation.rescaled(activation) * self.fmax;
        let mut lce = length - self.series_elastic.stretch(active);
        if self.parallel_elastic.is_some() {
            let residual = |l: f64| self.force_at(length, l) - active - self.passive(l);
            let (mut lo, mut hi) = (lce, lce);
            while residual(lo) < 0.0 {
                lo -= 0.01;
            }
            while residual(hi) > 0.0 {
                hi += 0.01;
            }
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if residual(mid) > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lce = 0.5 * (lo + hi);
        }
        MuscleState {
            excitation: activation,
            active_state: activation,
            contractile_length: lce,
        }
    }

    fn stationary_activation(&self, force: f64, length: f64) -> f64 {
        let lce = length - self.series_elastic.stretch(force);
        self.activation.unscaled((force - self.passive(lce)) / self.fmax)
    }

    fn dynamic_bounds(&self, interval: &Interval, work: &mut MuscleWork) -> Result<ForceBounds> {
        let Interval { history, lengths, dt } = *interval;
        let history = &history;
        let step = ContractionStep {
            start_length: history.contractile_length,
            lengths,
            dt,
        };
        let states = |input: f64| {
            let excitation = self.activation.next_excitation(history.excitation, input, dt);
            (
                excitation,
                self.activation.next_active_state(history.active_state, excitation, dt),
            )
        };
        let ((e_lo, a_lo), (e_hi, a_hi)) = (states(0.0), states(1.0));
        let ((lce_lo, lower), (lce_hi, upper)) = step.bounds(self, a_lo, a_hi, work)?;
        let lower_state = BoundState {
            input: 0.0,
            excitation: e_lo,
            active_state: a_lo,
            contractile_length: lce_lo,
        };
        let upper_state = BoundState {
            input: 1.0,
            excitation: e_hi,
            active_state: a_hi,
            contractile_length: lce_hi,
        };
        Ok(ForceBounds {
            lower,
            upper,
            lower_state,
            upper_state,
        })
    }

    fn invert(
        &self,
        interval: &Interval,
        bounds: &ForceBounds,
        force: f64,
        work: &mut MuscleWork,
    ) -> Result<InverseStep> {
        let Interval { history, lengths, dt } = *interval;
        let history = &history;
        if let Some(step) = bounds.step_on_bound(force, BOUND_SNAP) {
            return Ok(step);
        }
        // stage 1: the CE/SE system, iteratively
        let step = ContractionStep {
            start_length: history.contractile_length,
            lengths,
            dt,
        };
        let (active_state, contractile_length, iterations) = step.search_active_state(
            self,
            force,
            (bounds.lower_state.active_state, bounds.lower),
            (bounds.upper_state.active_state, bounds.upper),
            work,
        )?;
        // stages 2 and 3: active state and excitation, analytically
        let excitation = self.activation.excitation_for(history.active_state, active_state, dt);
        let input = self.activation.input_for(history.excitation, excitation, dt);
        Ok(InverseStep {
            input,
            excitation,
            active_state,
            contractile_length,
            iterations,
        })
    }

    fn invert_one_stage(
        &self,
        interval: &Interval,
        bounds: &ForceBounds,
        force: f64,
        work: &mut MuscleWork,
    ) -> Result<InverseStep> {
        let Interval { history, lengths, dt } = *interval;
        let history = &history;
        if let Some(step) = bounds.step_on_bound(force, BOUND_SNAP) {
            return Ok(step);
        }
        let (input, next, iterations) = increasing_root(
            |u| {
                self.step_on_grid(history, u, lengths, dt, work)
                    .map(|(next, f)| (f, next))
            },
            force,
            (0.0, bounds.lower),
            (1.0, bounds.upper),
            ACTIVE_STATE_TOLERANCE,
            60,
        )?;
        work.search_iterations += iterations as u64;
        work.searches += 1;
        work.max_search_iterations = work.max_search_iterations.max(iterations);
        Ok(InverseStep {
            input,
            excitation: next.excitation,
            active_state: next.active_state,
            contractile_length: next.contractile_length,
            iterations,
        })
    }

    fn discrete_step(&self, interval: &Interval, input: f64, work: &mut MuscleWork) -> Result<(MuscleState, f64)> {
        let Interval { history, lengths, dt } = *interval;
        let history = &history;
        // the grid of the interval comes from the bounds, as in the inverse
        let bound = |u: f64| {
            let e = self.activation.next_excitation(history.excitation, u, dt);
            self.activation.next_active_state(history.active_state, e, dt)
        };
        let step = ContractionStep {
            start_length: history.contractile_length,
            lengths,
            dt,
        };
        step.bounds(self, bound(0.0), bound(1.0), work)?;
        self.step_on_grid(history, input, lengths, dt, work)
    }
}

impl WintersStarkMuscle {
    /// The discrete step on the grid already in `work` (built for the same interval).
    fn step_on_grid(
        &self,
        history: &MuscleState,
        input: f64,
        lengths: [f64; 2],
        dt: f64,
        work: &mut MuscleWork,
    ) -> Result<(MuscleState, f64)> {
        let excitation = self.activation.next_excitation(history.excitation, input, dt);
        let active_state = self.activation.next_active_state(history.active_state, excitation, dt);
        let step = ContractionStep {
            start_length: history.contractile_length,
            lengths,
            dt,
        };
        let (contractile_length, force) = step.simulate(self, active_state, work)?;
        Ok((
            MuscleState {
                excitation,
                active_state,
                contractile_length,
            },
            force,
        ))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::muscle::{ExponentialSeriesElastic, TangentForceVelocity};

    /// The paper's muscle (Table 2).
    pub(crate) fn paper_muscle() -> WintersStarkMuscle {
        WintersStarkMuscle {
            fmax: 2500.0,
            activation: ActivationDynamics {
                excitation_time: 0.040,
                activation_time: 0.010,
                deactivation_time: 0.050,
                minimal_active_state: 0.005,
            },
            force_velocity: Arc::new(TangentForceVelocity::happee1994(1.0)),
            series_elastic: Arc::new(ExponentialSeriesElastic {
                fmax: 2500.0,
                stretch_at_fmax: 0.0201,
                shape: 3.0,
            }),
            parallel_elastic: None,
        }
    }

    #[test]
    fn rest_holds_12_5_newton_isometrically() {
        let m = paper_muscle();
        let s = m.stationary_state(0.0, 0.3);
        assert!((m.force(0.3, &s) - 12.5).abs() < 1e-12);
        let d = m.derivatives(0.0, 0.3, &s);
        assert!(d.contractile_length.abs() < 1e-13 && d.excitation == 0.0 && d.active_state == 0.0);
        assert!((m.stationary_activation(12.5, 0.3)).abs() < 1e-12);
    }

    #[test]
    fn each_discrete_stage_and_its_inverse_round_trip() {
        let act = paper_muscle().activation;
        for dt in [0.0005, 0.001, 0.01, 0.02] {
            for &(e, u) in &[(0.0, 1.0), (0.3, 0.1), (0.9, 0.0), (0.5, 0.5)] {
                let next = act.next_excitation(e, u, dt);
                assert!((act.input_for(e, next, dt) - u).abs() < 1e-12, "dt {dt} e {e} u {u}");
                let a = 0.4;
                let na = act.next_active_state(a, e, dt);
                assert!((act.excitation_for(a, na, dt) - e).abs() < 1e-12, "dt {dt} a {a} e {e}");
            }
        }
    }

    #[test]
    fn ce_se_stage_inverse_recovers_the_active_state_in_few_iterations() {
        let m = paper_muscle();
        let dt = 0.01;
        let mut work = MuscleWork::new();
        let history = MuscleState {
            excitation: 0.4,
            active_state: 0.3,
            ..m.stationary_state(0.3, 0.3)
        };
        let lengths = [0.3, 0.298];
        let bounds = m.dynamic_bounds(&Interval { history, lengths, dt }, &mut work).unwrap();
        for u in [0.1, 0.37, 0.5, 0.83] {
            let (next, force) = m
                .discrete_step(&Interval { history, lengths, dt }, u, &mut work)
                .unwrap();
            let inv = m
                .invert(&Interval { history, lengths, dt }, &bounds, force, &mut work)
                .unwrap();
            assert!(
                (inv.active_state - next.active_state).abs() < 1e-10,
                "u {u}: {inv:?} vs {next:?}"
            );
            assert!(inv.iterations <= 7, "u {u}: {} iterations", inv.iterations);
            assert!((inv.input - u).abs() < 1e-6, "u {u}: {}", inv.input);
        }
    }

    #[test]
    fn bounds_contain_every_reachable_force_and_are_reached_by_u_0_and_1() {
        let m = paper_muscle();
        let dt = 0.01;
        let mut work = MuscleWork::new();
        for (e, a, dl) in [
            (0.0, 0.0, 0.0),
            (0.6, 0.2, -0.003),
            (0.2, 0.7, 0.002),
            (1.0, 1.0, 0.004),
        ] {
            let history = MuscleState {
                excitation: e,
                active_state: a,
                ..m.stationary_state(a, 0.3)
            };
            let lengths = [0.3, 0.3 + dl];
            let b = m.dynamic_bounds(&Interval { history, lengths, dt }, &mut work).unwrap();
            let (_, f0) = m
                .discrete_step(&Interval { history, lengths, dt }, 0.0, &mut work)
                .unwrap();
            let (_, f1) = m
                .discrete_step(&Interval { history, lengths, dt }, 1.0, &mut work)
                .unwrap();
            assert!(
                (f0 - b.lower).abs() < 1e-12 && (f1 - b.upper).abs() < 1e-12,
                "{f0} {f1} {b:?}"
            );
            for k in 0..=20 {
                let (_, f) = m
                    .discrete_step(&Interval { history, lengths, dt }, k as f64 / 20.0, &mut work)
                    .unwrap();
                assert!(
                    f >= b.lower - 1e-9 && f <= b.upper + 1e-9,
                    "u {} f {f} not in {b:?}",
                    k as f64 / 20.0
                );
            }
        }
    }
}
