//! The lumped Hill-type muscle of Winters and Stark, as used by Happee (1994), Table 1: the
//! paper's three-stage chain (excitation E, active state A, contractile length l_ce).

use std::sync::Arc;

use super::activation::DiscreteCoefficients;
use super::contraction::needed::{bound_slopes, RangeEnd, UnboundedSearch};
use super::contraction::{ContractileElement, ContractionMethod, ContractionStep, ContractionWork, StretchEquation};
use super::root::increasing_root;
use super::{
    ActivationDynamics, ActiveForceLength, AlongPath, DiscreteAnalogue, ForceBounds, ForceVelocity, Interval,
    InverseStep, MuscleCounters, MuscleModel, Musculotendon, ParallelElastic, SeriesElastic, StateInfo, StateLayout,
    BOUND_SNAP_RELATIVE,
};
use crate::Result;

/// The paper's states: E at lag 2, A at lag 1, l_ce at lag 0; the input three samples behind.
const LAYOUT: StateLayout = StateLayout::new(
    &[
        StateInfo {
            name: "excitation",
            lag: 2,
            unit: "-",
        },
        StateInfo {
            name: "active_state",
            lag: 1,
            unit: "-",
        },
        StateInfo {
            name: "lce",
            lag: 0,
            unit: "m",
        },
    ],
    3,
    1.5,
);
const E: usize = 0;
const A: usize = 1;
const LCE: usize = 2;

/// The Winters-Stark muscle: activation dynamics, a contractile element with a force-velocity
/// relation (and optionally an active force-length relation), a series elastic element and an
/// optional parallel elastic element.
///
/// CE force: `F_ce = A_r Fmax f_l(l_ce) f_v(dl_ce/dt)`, solved for the velocity:
/// `dl_ce/dt = v((F_se - F_pe) / (A_r Fmax f_l(l_ce)))`. Without a force-length relation
/// (`f_l = 1`, the paper's model) this is Happee's Table 1.
#[derive(Debug, Clone)]
pub struct WintersStarkMuscle {
    /// Maximal isometric force Fmax (N).
    pub fmax: f64,
    /// Excitation and active-state dynamics.
    pub activation: ActivationDynamics,
    /// The discrete analogue of the activation dynamics the inverse method inverts.
    pub discrete: DiscreteAnalogue,
    /// CE force-velocity relation.
    pub force_velocity: Arc<dyn ForceVelocity>,
    /// CE active force-length relation (None: f_l = 1, as in the paper).
    pub force_length: Option<Arc<dyn ActiveForceLength>>,
    /// Series elastic element.
    pub series_elastic: Arc<dyn SeriesElastic>,
    /// Parallel elastic element (None: F_pe = 0, as in the paper).
    pub parallel_elastic: Option<Arc<dyn ParallelElastic>>,
}

/// A force within this of a bound (N) is that bound: no search is run for it.
pub const BOUND_SNAP: f64 = 1e-9;

/// Work memory of a Winters-Stark muscle: the CE/SE simulations and the states at the bounds
/// of the current interval (input, E, A, l_ce at u = 0 and at u = 1).
#[derive(Debug, Clone, Default)]
pub struct WintersStarkWork {
    /// The CE/SE integrator and grid.
    pub contraction: ContractionWork,
    /// [u, E_{i-2}, A_{i-1}, l_ce,i] at the lower and the upper bound.
    bound_states: [[f64; 4]; 2],
    /// The current interval without its bounds (`BoundsPolicy::Needed`).
    needed: Needed,
    /// The discrete stages' coefficients of the latest DT.
    coefficients: Option<DiscreteCoefficients>,
}

/// What [`MuscleModel::estimate_bounds`] and the calls after it keep of one interval, and the
/// latest computed bounds as the next interval's estimates.
#[derive(Debug, Clone)]
struct Needed {
    /// The floor of the quadratures' point counts (an index into the counts; each takes its own
    /// first count above it), raised where one fails.
    count: usize,
    /// A at u = 0 and u = 1.
    range: [f64; 2],
    /// E at u = 0 and u = 1.
    excitation: [f64; 2],
    /// The ends computed in this interval.
    ends: [Option<RangeEnd>; 2],
    /// (F, dF/dA) at each bound, as last computed (NaN before any).
    latest: [(f64, f64); 2],
    /// The active states of the histories of the last three intervals, the latest first: the
    /// search's first guess extrapolates them.
    seen: [f64; 3],
    /// The curvature of F(A) over its slope (1/A) the last search saw (NaN before any).
    curvature: f64,
}

impl Default for Needed {
    fn default() -> Self {
        Self {
            count: 0,
            range: [f64::NAN; 2],
            excitation: [f64::NAN; 2],
            ends: [None; 2],
            latest: [(f64::NAN, f64::NAN); 2],
            seen: [f64::NAN; 3],
            curvature: f64::NAN,
        }
    }
}

impl ContractileElement for WintersStarkMuscle {
    fn contractile_velocity(&self, active_state: f64, length: f64, contractile_length: f64) -> f64 {
        let mut force = self.force_at(length, contractile_length);
        if let Some(pe) = &self.parallel_elastic {
            force -= pe.force(contractile_length);
        }
        let relative =
            force / (self.activation.rescaled(active_state) * self.fmax * self.length_factor(contractile_length));
        self.force_velocity.velocity(relative)
    }

    fn force_at(&self, length: f64, contractile_length: f64) -> f64 {
        WintersStarkMuscle::force_at(self, length, contractile_length)
    }

    fn contractile_velocity_linearised(&self, active_state: f64, length: f64, contractile_length: f64) -> [f64; 3] {
        if self.parallel_elastic.is_some() || self.force_length.is_some() {
            return super::contraction::linearised_by_differences(self, active_state, length, contractile_length);
        }
        // v(F_se(l_m - l_ce) / (A_r Fmax)): d/dl_m = -d/dl_ce = v' k_se / (A_r Fmax)
        let stretch = length - contractile_length;
        let isometric = self.activation.rescaled(active_state) * self.fmax;
        let (force, stiffness) = self.series_elastic.force_and_stiffness(stretch);
        let (velocity, slope) = self.force_velocity.velocity_and_slope(force / isometric);
        let slope = slope * stiffness / isometric;
        [velocity, -slope, slope]
    }

    fn stretch_equation(&self, active_state: f64) -> Option<StretchEquation<'_>> {
        if self.parallel_elastic.is_some() || self.force_length.is_some() {
            return None;
        }
        Some(StretchEquation {
            force_velocity: &*self.force_velocity,
            series_elastic: &*self.series_elastic,
            isometric_force: self.activation.rescaled(active_state) * self.fmax,
            isometric_force_slope: (1.0 - self.activation.minimal_active_state) * self.fmax,
        })
    }
}

impl WintersStarkMuscle {
    /// Musculotendon force (N) when l_m = `length` and l_ce = `contractile_length`: the SE force.
    pub fn force_at(&self, length: f64, contractile_length: f64) -> f64 {
        self.series_elastic.force(length - contractile_length)
    }

    /// The active force-length factor f_l(l_ce) (-), 1 without a force-length relation.
    pub fn length_factor(&self, contractile_length: f64) -> f64 {
        self.force_length
            .as_ref()
            .map_or(1.0, |fl| fl.factor(contractile_length))
    }

    /// Stages 2 and 3 inverted after the CE/SE stage found A_{k+1} = `active_state` and l_ce =
    /// `contractile_length`: the next states into `next`, and the input u (-).
    fn activation_stages_inverted(
        &self,
        interval: &Interval,
        active_state: f64,
        contractile_length: f64,
        work: &mut WintersStarkWork,
        next: &mut [f64],
    ) -> f64 {
        let history = interval.history;
        let (excitation, input) = self.discrete.invert_kept(
            &self.activation,
            history[E],
            history[A],
            active_state,
            interval.dt,
            &mut work.coefficients,
        );
        next[E] = excitation;
        next[A] = active_state;
        next[LCE] = contractile_length;
        input
    }

    fn passive(&self, contractile_length: f64) -> f64 {
        self.parallel_elastic
            .as_ref()
            .map_or(0.0, |pe| pe.force(contractile_length))
    }

    /// l_ce (m) where the SE carries `A_r Fmax f_l(l_ce) factor + F_pe(l_ce)` at musculotendon
    /// length `length` (m): in closed form with neither a PE nor a force-length relation, else
    /// by bisection (the residual falls with l_ce).
    fn equilibrium_length(&self, activation: f64, length: f64, velocity_factor: f64) -> f64 {
        // F_se(l_m - l_ce) = A_r Fmax f_l(l_ce) f_v + F_pe(l_ce)
        let active = self.activation.rescaled(activation) * self.fmax * velocity_factor;
        let mut lce = length - self.series_elastic.stretch(active);
        if self.parallel_elastic.is_some() || self.force_length.is_some() {
            let residual = |l: f64| self.force_at(length, l) - active * self.length_factor(l) - self.passive(l);
            let (mut lo, mut hi) = (lce, lce);
            let mut widen = 0;
            while residual(lo) < 0.0 && widen < 200 {
                lo -= 0.01;
                widen += 1;
            }
            while residual(hi) > 0.0 && widen < 400 {
                hi += 0.01;
                widen += 1;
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
        lce
    }

    /// The force-velocity factor of static mode at musculotendon velocity `velocity` (m/s):
    /// the relative CE force of that CE velocity, not below zero.
    fn static_velocity_factor(&self, velocity: f64) -> f64 {
        self.force_velocity.relative_force(velocity).max(0.0)
    }

    /// The step of the CE/SE stage over `interval`.
    fn contraction(interval: &Interval) -> ContractionStep {
        ContractionStep {
            start_length: interval.history[LCE],
            lengths: interval.lengths,
            dt: interval.dt,
        }
    }

    /// The CE/SE stage's element and step: the muscle with A held, or along A's path
    /// ([`DiscreteAnalogue::Path`]).
    fn along_path<'a>(&'a self, interval: &Interval) -> (AlongPath<'a, Self>, ContractionStep) {
        AlongPath::new(
            self,
            &self.activation,
            interval.history[E],
            interval.history[A],
            Self::contraction(interval),
        )
    }

    /// [`ContractionStep::simulate`] of the CE/SE stage at (middle) active state `active_state`.
    fn contraction_simulate(
        &self,
        interval: &Interval,
        active_state: f64,
        work: &mut WintersStarkWork,
        counters: &mut MuscleCounters,
    ) -> Result<(f64, f64)> {
        if self.discrete == DiscreteAnalogue::Path {
            let (element, step) = self.along_path(interval);
            return step.simulate(&element, active_state, &mut work.contraction, counters);
        }
        Self::contraction(interval).simulate(self, active_state, &mut work.contraction, counters)
    }

    /// [`ContractionStep::bounds`] of the CE/SE stage.
    fn contraction_bounds(
        &self,
        interval: &Interval,
        a_lo: f64,
        a_hi: f64,
        work: &mut WintersStarkWork,
        counters: &mut MuscleCounters,
    ) -> Result<((f64, f64), (f64, f64))> {
        if self.discrete == DiscreteAnalogue::Path {
            let (element, step) = self.along_path(interval);
            return step.bounds(&element, a_lo, a_hi, &mut work.contraction, counters);
        }
        Self::contraction(interval).bounds(self, a_lo, a_hi, &mut work.contraction, counters)
    }

    /// [`ContractionStep::search_active_state`] of the CE/SE stage.
    fn contraction_search(
        &self,
        interval: &Interval,
        force: f64,
        lower: (f64, f64),
        upper: (f64, f64),
        work: &mut WintersStarkWork,
        counters: &mut MuscleCounters,
    ) -> Result<(f64, f64, usize)> {
        if self.discrete == DiscreteAnalogue::Path {
            let (element, step) = self.along_path(interval);
            return step.search_active_state(&element, force, lower, upper, &mut work.contraction, counters);
        }
        Self::contraction(interval).search_active_state(self, force, lower, upper, &mut work.contraction, counters)
    }

    /// E_{i-2} and A_{i-1} reached from the history with input u_{i-3} = `input`.
    fn activation_step(&self, history: &[f64], input: f64, dt: f64) -> (f64, f64) {
        self.discrete.step(&self.activation, history[E], history[A], input, dt)
    }

    /// [`WintersStarkMuscle::activation_step`] with the coefficients kept in `work` (the same
    /// bits, without their two `expm1` on every call).
    fn activation_step_kept(&self, history: &[f64], input: f64, dt: f64, work: &mut WintersStarkWork) -> (f64, f64) {
        self.discrete.step_kept(
            &self.activation,
            history[E],
            history[A],
            input,
            dt,
            &mut work.coefficients,
        )
    }

    /// The discrete step on the grid already in `work` (built for the same interval).
    fn step_on_grid(
        &self,
        interval: &Interval,
        input: f64,
        work: &mut WintersStarkWork,
        counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<f64> {
        let (excitation, active_state) = self.activation_step_kept(interval.history, input, interval.dt, work);
        let (contractile_length, force) = self.contraction_simulate(interval, active_state, work, counters)?;
        next[E] = excitation;
        next[A] = active_state;
        next[LCE] = contractile_length;
        Ok(force)
    }
}

impl MuscleModel for WintersStarkMuscle {
    type Work = WintersStarkWork;

    fn new_work(&self) -> WintersStarkWork {
        WintersStarkWork::default()
    }

    fn new_work_with(&self, method: ContractionMethod) -> WintersStarkWork {
        WintersStarkWork {
            contraction: ContractionWork::with_method(method),
            ..Default::default()
        }
    }

    fn layout(&self) -> &StateLayout {
        &LAYOUT
    }

    fn max_isometric_force(&self) -> f64 {
        self.fmax
    }

    fn derivatives(&self, input: f64, mt: Musculotendon, state: &[f64], rates: &mut [f64]) {
        rates[E] = self.activation.excitation_rate(input, state[E]);
        rates[A] = self.activation.active_state_rate(state[E], state[A]);
        rates[LCE] = self.contractile_velocity(state[A], mt.length, state[LCE]);
    }

    fn force(&self, mt: Musculotendon, state: &[f64]) -> f64 {
        self.force_at(mt.length, state[LCE])
    }

    fn stationary_state(&self, activation: f64, length: f64, state: &mut [f64]) {
        state[E] = activation;
        state[A] = activation;
        state[LCE] = self.equilibrium_length(activation, length, 1.0);
    }

    fn stationary_activation(&self, force: f64, length: f64) -> f64 {
        let lce = length - self.series_elastic.stretch(force);
        self.activation
            .unscaled((force - self.passive(lce)) / (self.fmax * self.length_factor(lce)))
    }

    /// Static mode: E = A = u, and the CE at the length where the SE carries the CE force
    /// `A_r Fmax f_l(l_ce) f_v + F_pe(l_ce)`, with the force-velocity factor f_v at the
    /// musculotendon's velocity (the SE's own rate of stretch neglected, as a rigid tendon
    /// would). At rest this is the stationary isometric state.
    fn static_force(&self, activation: f64, mt: Musculotendon, state: &mut [f64]) -> f64 {
        let factor = self.static_velocity_factor(mt.velocity);
        state[E] = activation;
        state[A] = activation;
        state[LCE] = self.equilibrium_length(activation, mt.length, factor);
        self.force_at(mt.length, state[LCE])
    }

    fn static_activation(&self, force: f64, mt: Musculotendon) -> f64 {
        let lce = mt.length - self.series_elastic.stretch(force);
        let full = self.fmax * self.length_factor(lce) * self.static_velocity_factor(mt.velocity);
        let active = force - self.passive(lce);
        if full > 0.0 {
            self.activation.unscaled(active / full)
        } else if active > 0.0 {
            1.0
        } else {
            0.0
        }
    }

    fn dynamic_bounds(
        &self,
        interval: &Interval,
        work: &mut WintersStarkWork,
        counters: &mut MuscleCounters,
    ) -> Result<ForceBounds> {
        let ((e_lo, a_lo), (e_hi, a_hi)) = (
            self.activation_step_kept(interval.history, 0.0, interval.dt, work),
            self.activation_step_kept(interval.history, 1.0, interval.dt, work),
        );
        let ((lce_lo, lower), (lce_hi, upper)) = self.contraction_bounds(interval, a_lo, a_hi, work, counters)?;
        work.bound_states = [[0.0, e_lo, a_lo, lce_lo], [1.0, e_hi, a_hi, lce_hi]];
        let [s_lo, s_hi] = bound_slopes(&work.contraction);
        work.needed.latest = [(lower, s_lo), (upper, s_hi)];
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
        work: &mut WintersStarkWork,
        counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<InverseStep> {
        if let Some(step) = on_bound(bounds, force, work, next) {
            return Ok(step);
        }
        // stage 1: the CE/SE system, iteratively
        let (active_state, contractile_length, iterations) = self.contraction_search(
            interval,
            force,
            (bounds.activation[0], bounds.lower),
            (bounds.activation[1], bounds.upper),
            work,
            counters,
        )?;
        // stages 2 and 3: active state and excitation, analytically
        let input = self.activation_stages_inverted(interval, active_state, contractile_length, work, next);
        Ok(InverseStep { input, iterations })
    }

    fn invert_one_stage(
        &self,
        interval: &Interval,
        bounds: &ForceBounds,
        force: f64,
        work: &mut WintersStarkWork,
        counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<InverseStep> {
        if let Some(step) = on_bound(bounds, force, work, next) {
            return Ok(step);
        }
        let mut state = [0.0; 3];
        let (input, found, iterations) = increasing_root(
            |u| {
                self.step_on_grid(interval, u, work, counters, &mut state)
                    .map(|f| (f, state))
            },
            force,
            (0.0, bounds.lower),
            (1.0, bounds.upper),
            super::ACTIVE_STATE_TOLERANCE,
            60,
        )?;
        counters.count_search(iterations);
        next[..3].copy_from_slice(&found);
        Ok(InverseStep { input, iterations })
    }

    /// Where the stretch quadrature applies over the whole interval (the paper's analogue, not
    /// the path's; [`ContractionStep::quadrature_start`]): the range of A in closed form, and
    /// the latest computed bounds as estimates (0 and Fmax before any).
    fn estimate_bounds(&self, interval: &Interval, work: &mut WintersStarkWork) -> Option<ForceBounds> {
        if work.contraction.method != ContractionMethod::StretchQuadrature || self.discrete == DiscreteAnalogue::Path {
            return None;
        }
        let ((e_lo, a_lo), (e_hi, a_hi)) = (
            self.activation_step_kept(interval.history, 0.0, interval.dt, work),
            self.activation_step_kept(interval.history, 1.0, interval.dt, work),
        );
        // the active states seen, whether or not this interval can do without its bounds
        let needed = &mut work.needed;
        needed.seen = [interval.history[A], needed.seen[0], needed.seen[1]];
        // whether the quadrature applies; each quadrature then takes its own first count
        // (`checked`), the interval's only raised where one fails
        Self::contraction(interval).quadrature_start(self, a_lo, a_hi, &mut work.contraction.shared)?;
        let needed = &mut work.needed;
        needed.count = 0;
        needed.range = [a_lo, a_hi];
        needed.excitation = [e_lo, e_hi];
        needed.ends = [None; 2];
        let [(lower, _), (upper, _)] = needed.latest;
        let upper = if upper.is_finite() { upper } else { self.fmax };
        let lower = if lower.is_finite() {
            lower.min(upper)
        } else {
            0.0_f64.min(upper)
        };
        Some(ForceBounds {
            lower,
            upper,
            activation: [a_lo, a_hi],
            contractile_length: [f64::NAN; 2],
            previous_contractile_length: interval.history[LCE],
        })
    }

    fn exact_bound(
        &self,
        interval: &Interval,
        side: usize,
        bounds: &mut ForceBounds,
        work: &mut WintersStarkWork,
        counters: &mut MuscleCounters,
    ) -> Result<()> {
        let needed = &mut work.needed;
        let end = Self::contraction(interval).range_end(
            self,
            needed.range[side],
            &mut needed.count,
            &mut work.contraction.shared,
            counters,
        )?;
        work.keep_end(side, end, bounds);
        Ok(())
    }

    fn invert_unbounded(
        &self,
        interval: &Interval,
        bounds: &mut ForceBounds,
        known: &mut [bool; 2],
        force: f64,
        work: &mut WintersStarkWork,
        counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<Option<InverseStep>> {
        // whether a force near a computed bound is on it depends on the true gap between the
        // bounds ([`ForceBounds::side_of`]): where it may be, the other bound is computed too
        if known.iter().any(|k| !k) {
            let generous =
                BOUND_SNAP + BOUND_SNAP_RELATIVE * (bounds.upper - bounds.lower).max(0.0).max(2.0 * self.fmax);
            let distances = [force - bounds.lower, bounds.upper - force];
            for side in 0..2 {
                let near = distances[side] <= generous && distances[side] > BOUND_SNAP;
                if known[side] && !known[1 - side] && near {
                    self.exact_bound(interval, 1 - side, bounds, work, counters)?;
                    known[1 - side] = true;
                }
            }
        }
        if let Some(step) = on_known_bound(bounds, *known, force, work, next) {
            return Ok(Some(step));
        }
        let needed = &mut work.needed;
        let found = Self::contraction(interval).search_unbounded(
            self,
            force,
            needed.range,
            needed.ends,
            needed.latest,
            needed.extrapolated(),
            &mut needed.curvature,
            &mut needed.count,
            &mut work.contraction.shared,
            counters,
        )?;
        match found {
            UnboundedSearch::Found(active_state, contractile_length, iterations) => {
                let input = self.activation_stages_inverted(interval, active_state, contractile_length, work, next);
                Ok(Some(InverseStep { input, iterations }))
            }
            UnboundedSearch::End(side, end) => {
                work.keep_end(side, end, bounds);
                known[side] = true;
                // beyond the bound by more than the load sharing's own error: solved again
                let beyond = if side == 0 {
                    force < end.force - BOUND_SNAP
                } else {
                    force > end.force + BOUND_SNAP
                };
                if beyond {
                    return Ok(None);
                }
                Ok(on_known_bound(bounds, *known, force, work, next))
            }
        }
    }

    fn discrete_step(
        &self,
        interval: &Interval,
        input: f64,
        work: &mut WintersStarkWork,
        counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<f64> {
        // the grid of the interval comes from the bounds, as in the inverse
        let (_, a_lo) = self.activation_step(interval.history, 0.0, interval.dt);
        let (_, a_hi) = self.activation_step(interval.history, 1.0, interval.dt);
        self.contraction_bounds(interval, a_lo, a_hi, work, counters)?;
        self.step_on_grid(interval, input, work, counters, next)
    }
}

impl Needed {
    /// The next active state extrapolated from those seen (NaN without two).
    fn extrapolated(&self) -> f64 {
        let [a0, a1, a2] = self.seen;
        if a2.is_finite() {
            3.0 * a0 - 3.0 * a1 + a2
        } else {
            2.0 * a0 - a1
        }
    }
}

impl WintersStarkWork {
    /// A computed end of the active-state range: the bound on `side`, its states, and the next
    /// interval's estimate.
    fn keep_end(&mut self, side: usize, end: RangeEnd, bounds: &mut ForceBounds) {
        let needed = &mut self.needed;
        needed.ends[side] = Some(end);
        needed.latest[side] = (end.force, end.slope);
        self.bound_states[side] = [
            side as f64,
            needed.excitation[side],
            end.active_state,
            end.contractile_length,
        ];
        // an estimate of the other bound kept on its side of this one
        let other = needed.ends[1 - side].is_none();
        if side == 0 {
            bounds.lower = end.force;
            if other {
                bounds.upper = bounds.upper.max(end.force);
            }
        } else {
            bounds.upper = end.force;
            if other {
                bounds.lower = bounds.lower.min(end.force);
            }
        }
        bounds.contractile_length[side] = end.contractile_length;
    }
}

/// The states of a force on a bound that is `known` (within the snap of
/// [`ForceBounds::side_of`]): that bound's, no search.
fn on_known_bound(
    bounds: &ForceBounds,
    known: [bool; 2],
    force: f64,
    work: &WintersStarkWork,
    next: &mut [f64],
) -> Option<InverseStep> {
    let side = bounds.side_of(force).filter(|&side| known[side])?;
    let [input, e, a, lce] = work.bound_states[side];
    next[E] = e;
    next[A] = a;
    next[LCE] = lce;
    Some(InverseStep { input, iterations: 0 })
}

/// The states of a force on a bound ([`ForceBounds::side_of`]): that bound's, no search.
fn on_bound(bounds: &ForceBounds, force: f64, work: &WintersStarkWork, next: &mut [f64]) -> Option<InverseStep> {
    let side = bounds.side_of(force)?;
    let [input, e, a, lce] = work.bound_states[side];
    next[E] = e;
    next[A] = a;
    next[LCE] = lce;
    Some(InverseStep { input, iterations: 0 })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::muscle::{
        ExponentialSeriesElastic, GaussianForceLength, MuscleDynamics, MuscleWork, TangentForceVelocity,
    };

    /// The force at the end of `interval` from its l_ce (`interval.history[LCE]`) with A(t)
    /// `active_state` (t in s from the interval's start): an independent reference, Kutta-Merson
    /// at 1e-12 (1000 times finer than the default) on the continuous CE/SE equation.
    fn fine_force(m: &WintersStarkMuscle, interval: &Interval, active_state: impl Fn(f64) -> f64) -> f64 {
        let mut reference = crate::integrate::KuttaMerson::new(
            1,
            crate::integrate::Tolerances {
                abs_tol: 1e-12,
                rel_tol: 1e-12,
                min_step: 1e-14,
                max_steps: 10_000_000,
            },
        );
        let ([l0, l1], dt) = (interval.lengths, interval.dt);
        let mut y = [interval.history[LCE]];
        reference
            .integrate(
                |t, y, d| d[0] = m.contractile_velocity(active_state(t), l0 + (l1 - l0) * t / dt, y[0]),
                0.0,
                dt,
                &mut y,
                dt / 100.0,
            )
            .unwrap();
        m.force_at(l1, y[0])
    }

    /// The paper's muscle (Table 2).
    pub(crate) fn paper_muscle() -> WintersStarkMuscle {
        WintersStarkMuscle {
            fmax: 2500.0,
            activation: ActivationDynamics::happee1994(),
            discrete: DiscreteAnalogue::default(),
            force_velocity: Arc::new(TangentForceVelocity::happee1994(1.0)),
            force_length: None,
            series_elastic: Arc::new(ExponentialSeriesElastic::new(2500.0, 0.0201, 3.0)),
            parallel_elastic: None,
        }
    }

    fn stationary(m: &WintersStarkMuscle, a: f64, l: f64) -> [f64; 3] {
        let mut s = [0.0; 3];
        MuscleModel::stationary_state(m, a, l, &mut s);
        s
    }

    /// A history [E, A, l_ce] with excitation `e` and active state `a`, l_ce stationary at `a`.
    fn history(m: &WintersStarkMuscle, e: f64, a: f64, l: f64) -> [f64; 3] {
        let mut h = stationary(m, a, l);
        h[E] = e;
        h
    }

    #[test]
    fn rest_holds_12_5_newton_isometrically() {
        let m = paper_muscle();
        let s = stationary(&m, 0.0, 0.3);
        assert!((MuscleModel::force(&m, Musculotendon::still(0.3), &s) - 12.5).abs() < 1e-12);
        let mut d = [1.0; 3];
        MuscleModel::derivatives(&m, 0.0, Musculotendon::still(0.3), &s, &mut d);
        assert!(d[LCE].abs() < 1e-13 && d[E] == 0.0 && d[A] == 0.0);
        assert!((MuscleModel::stationary_activation(&m, 12.5, 0.3)).abs() < 1e-12);
    }

    #[test]
    fn the_static_force_is_the_stationary_one_at_rest_and_follows_the_force_velocity_relation() {
        let mut m = paper_muscle();
        let (mut s, mut t) = ([0.0; 3], [0.0; 3]);
        for with_length_relation in [false, true] {
            if with_length_relation {
                m.force_length = Some(Arc::new(GaussianForceLength {
                    optimal_length: 0.28,
                    width: 0.5,
                    floor: 0.01,
                }));
            }
            for u in [0.0, 0.3, 1.0] {
                let rest = MuscleModel::static_force(&m, u, Musculotendon::still(0.3), &mut s);
                let stationary = stationary(&m, u, 0.3);
                assert_eq!(s, stationary, "at rest the static state is the stationary one");
                assert_eq!(rest, MuscleModel::force(&m, Musculotendon::still(0.3), &stationary));
                let shortening = Musculotendon {
                    length: 0.3,
                    velocity: -0.2,
                };
                let f = MuscleModel::static_force(&m, u, shortening, &mut t);
                assert!(f < rest, "u {u}: shortening {f} vs rest {rest}");
                assert_eq!((t[E], t[A]), (u, u));
                let back = MuscleModel::static_activation(&m, f, shortening);
                assert!((back - u).abs() < 1e-6, "u {u}: {back}");
            }
        }
    }

    #[test]
    fn ce_se_stage_inverse_recovers_the_active_state_in_few_iterations() {
        let m = paper_muscle();
        let dt = 0.01;
        let mut work = MuscleDynamics::new_work(&m);
        let h = history(&m, 0.4, 0.3, 0.3);
        let interval = Interval {
            history: &h,
            lengths: [0.3, 0.298],
            dt,
        };
        let (mut next, mut inv) = ([0.0; 3], [0.0; 3]);
        for u in [0.1, 0.37, 0.5, 0.83] {
            let force = MuscleDynamics::discrete_step(&m, &interval, u, &mut work, &mut next).unwrap();
            let bounds = MuscleDynamics::dynamic_bounds(&m, &interval, &mut work).unwrap();
            let step = MuscleDynamics::invert(&m, &interval, &bounds, force, &mut work, &mut inv).unwrap();
            assert!((inv[A] - next[A]).abs() < 1e-10, "u {u}: {inv:?} vs {next:?}");
            assert!(step.iterations <= 7, "u {u}: {} iterations", step.iterations);
            assert!((step.input - u).abs() < 1e-6, "u {u}: {}", step.input);
        }
    }

    #[test]
    fn bounds_contain_every_reachable_force_and_are_reached_by_u_0_and_1() {
        let m = paper_muscle();
        let dt = 0.01;
        let mut work = MuscleDynamics::new_work(&m);
        let mut next = [0.0; 3];
        for (e, a, dl) in [
            (0.0, 0.0, 0.0),
            (0.6, 0.2, -0.003),
            (0.2, 0.7, 0.002),
            (1.0, 1.0, 0.004),
        ] {
            let h = history(&m, e, a, 0.3);
            let interval = Interval {
                history: &h,
                lengths: [0.3, 0.3 + dl],
                dt,
            };
            let b = MuscleDynamics::dynamic_bounds(&m, &interval, &mut work).unwrap();
            let f0 = MuscleDynamics::discrete_step(&m, &interval, 0.0, &mut work, &mut next).unwrap();
            let f1 = MuscleDynamics::discrete_step(&m, &interval, 1.0, &mut work, &mut next).unwrap();
            assert!(
                (f0 - b.lower).abs() < 1e-12 && (f1 - b.upper).abs() < 1e-12,
                "{f0} {f1} {b:?}"
            );
            for k in 0..=20 {
                let u = k as f64 / 20.0;
                let f = MuscleDynamics::discrete_step(&m, &interval, u, &mut work, &mut next).unwrap();
                assert!(f >= b.lower - 1e-9 && f <= b.upper + 1e-9, "u {u} f {f} not in {b:?}");
            }
        }
    }

    /// Every discrete analogue keeps the inverse exact: the bounds are bit-equal to the
    /// discrete step at u = 0 and 1, and the stage inverse of a discrete step's force gives back
    /// its states to 1e-10 (and its input), over rises, falls, stretch, shortening, rest and
    /// DT from 0.25 to 20 ms, with both CE/SE integrators.
    #[test]
    fn every_analogue_inverts_its_discrete_step_and_is_bounded_by_u_0_and_1() {
        let mut checked = 0;
        for analogue in [
            DiscreteAnalogue::Paper,
            DiscreteAnalogue::Switching,
            DiscreteAnalogue::Path,
        ] {
            let m = WintersStarkMuscle {
                discrete: analogue,
                ..paper_muscle()
            };
            for method in [ContractionMethod::KuttaMerson, ContractionMethod::ExponentialRosenbrock] {
                let mut work = MuscleDynamics::new_work_with(&m, method);
                let (mut next, mut inv) = ([0.0; 3], [0.0; 3]);
                for dt in [0.25e-3, 1e-3, 5e-3, 0.02] {
                    for (e, a, dl) in [
                        (0.0, 0.0, 0.0),
                        (0.6, 0.2, -0.003),
                        (0.2, 0.7, 0.002),
                        (1.0, 1.0, 0.0),
                        (0.35, 0.3, 0.001),
                    ] {
                        let h = history(&m, e, a, 0.3);
                        let interval = Interval {
                            history: &h,
                            lengths: [0.3, 0.3 + dl * dt / 0.01],
                            dt,
                        };
                        let label = format!("{analogue:?} {method:?} dt {dt} e {e} a {a} dl {dl}");
                        let b = MuscleDynamics::dynamic_bounds(&m, &interval, &mut work).unwrap();
                        for (u, bound) in [(0.0, b.lower), (1.0, b.upper)] {
                            let f = MuscleDynamics::discrete_step(&m, &interval, u, &mut work, &mut next).unwrap();
                            assert_eq!(f.to_bits(), bound.to_bits(), "{label} u {u}");
                        }
                        for u in [0.1, 0.45, 0.8] {
                            let f = MuscleDynamics::discrete_step(&m, &interval, u, &mut work, &mut next).unwrap();
                            let b = MuscleDynamics::dynamic_bounds(&m, &interval, &mut work).unwrap();
                            if f <= b.lower + 1e-6 || f >= b.upper - 1e-6 {
                                continue; // too close to a bound to resolve the input
                            }
                            let step = MuscleDynamics::invert(&m, &interval, &b, f, &mut work, &mut inv).unwrap();
                            // A and l_ce to the search's 1e-10; E = A_k + (A_k+1 - A_k) / c_a
                            // carries that times T_a / DT
                            let tolerances = [1e-10 * (1.0 + 0.05 / dt), 1e-10, 1e-10];
                            for k in 0..3 {
                                assert!(
                                    (inv[k] - next[k]).abs() < tolerances[k],
                                    "{label} u {u}: {inv:?} vs {next:?}"
                                );
                            }
                            assert!((step.input - u).abs() < 1e-5, "{label} u {u}: {}", step.input);
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert!(checked > 200, "{checked}");
    }

    /// The path analogue's CE/SE stage follows A(t) instead of holding it: at the same history
    /// and input its force differs from the paper analogue's while A changes, and not at rest.
    #[test]
    fn the_path_analogue_differs_from_the_held_active_state_only_while_a_moves() {
        let (paper, path) = (
            paper_muscle(),
            WintersStarkMuscle {
                discrete: DiscreteAnalogue::Path,
                ..paper_muscle()
            },
        );
        let (mut w0, mut w1) = (MuscleDynamics::new_work(&paper), MuscleDynamics::new_work(&path));
        let mut next = [0.0; 3];
        let dt = 1e-3;
        for (e, a, u, moves) in [(0.0, 0.0, 0.0, false), (0.4, 0.4, 0.4, false), (0.3, 0.1, 0.9, true)] {
            let h = history(&paper, e, a, 0.3);
            let interval = Interval {
                history: &h,
                lengths: [0.3, 0.3],
                dt,
            };
            let f0 = MuscleDynamics::discrete_step(&paper, &interval, u, &mut w0, &mut next).unwrap();
            let f1 = MuscleDynamics::discrete_step(&path, &interval, u, &mut w1, &mut next).unwrap();
            assert_eq!((f1 - f0).abs() > 1e-6, moves, "e {e} a {a} u {u}: {f0} vs {f1}");
        }
    }

    /// The path analogue over the same low active states, long intervals, stretch and slack
    /// histories: finite bounds, ordered while the tendon is taut, and the lower bound equal to
    /// an independent fine integration of the CE along A's path at u = 0.
    #[test]
    fn the_path_analogues_bounds_never_fail_and_meet_a_fine_integration_along_the_path() {
        let m = WintersStarkMuscle {
            discrete: DiscreteAnalogue::Path,
            ..paper_muscle()
        };
        let mut work = MuscleWork::new(WintersStarkWork::default());
        let mut checked = 0;
        for &dt in &[0.00025, 0.001, 0.01, 0.02] {
            for &a in &[0.0, 0.001, 0.05, 0.6] {
                for &e in &[0.0, 0.01, 1.0] {
                    for &dl in &[-0.02, 0.0, 0.02] {
                        for &offset in &[-0.003, 0.0, 0.007] {
                            let mut h = history(&m, e, a, 0.3);
                            h[LCE] += offset;
                            let interval = Interval {
                                history: &h,
                                lengths: [0.3, 0.3 + dl * dt / 0.01],
                                dt,
                            };
                            let label = format!("dt {dt} a {a} e {e} dl {dl} {offset}");
                            let b = MuscleDynamics::dynamic_bounds(&m, &interval, &mut work)
                                .unwrap_or_else(|err| panic!("{label}: {err}"));
                            let taut = m.force_at(0.3, h[LCE]) > 0.0 && b.lower > 0.0;
                            assert!(
                                b.lower.is_finite() && b.upper.is_finite() && (b.lower <= b.upper || !taut),
                                "{label}: {b:?}"
                            );
                            let (_, a_lo) = m.activation_step(&h, 0.0, dt);
                            let path = super::super::ActiveStatePath::new(&m.activation, h[E], h[A], a_lo, dt);
                            let exact = fine_force(&m, &interval, |t| path.at(t));
                            assert!(
                                (b.lower - exact).abs() <= 1e-6 * m.fmax,
                                "{label}: F_lb {} vs {exact}",
                                b.lower
                            );
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert!(checked >= 400, "{checked}");
    }

    /// Low active states make the CE/SE equation stiff (A_r = A_min: 200 times the stiffness of
    /// A = 1); an explicit replay of the lower bound on the grid of the upper one can diverge.
    /// Every such interval must give finite bounds that are the forces of u = 0 and 1, and agree
    /// with an independent fine-tolerance integration.
    #[test]
    fn bounds_at_low_active_state_and_long_intervals_never_fail() {
        let m = paper_muscle();
        let mut work = MuscleWork::new(WintersStarkWork::default());
        let mut checked = 0;
        for &dt in &[0.001, 0.005, 0.01, 0.02] {
            for &a in &[0.0, 0.001, 0.01, 0.05, 0.6] {
                for &e in &[0.0, 0.01, 1.0] {
                    for &dl in &[-0.02, -0.005, 0.0, 0.005, 0.02] {
                        for &offset in &[-0.003, 0.0, 0.007] {
                            let mut h = history(&m, e, a, 0.3);
                            h[LCE] += offset;
                            let interval = Interval {
                                history: &h,
                                lengths: [0.3, 0.3 + dl * dt / 0.01],
                                dt,
                            };
                            let b = MuscleDynamics::dynamic_bounds(&m, &interval, &mut work)
                                .unwrap_or_else(|err| panic!("dt {dt} a {a} e {e} dl {dl} {offset}: {err}"));
                            // ordered while the series elastic element is taut: pushed slack (a
                            // negative force, the exponential continued), a higher active state
                            // slows the CE and the order can flip; the inverse reports such
                            // bounds as a fault
                            let taut = m.force_at(0.3, h[LCE]) > 0.0 && b.lower > 0.0;
                            assert!(
                                b.lower.is_finite() && b.upper.is_finite() && (b.lower <= b.upper || !taut),
                                "dt {dt} a {a} e {e} dl {dl} {offset}: {b:?}"
                            );
                            // an independent reference: the same ODE at a tolerance 1000 times finer
                            let (_, a_lo) = m.activation_step(&h, 0.0, dt);
                            let exact = fine_force(&m, &interval, |_| a_lo);
                            assert!(
                                (b.lower - exact).abs() <= 1e-6 * m.fmax,
                                "dt {dt} a {a} e {e} dl {dl}: F_lb {} vs {exact}",
                                b.lower
                            );
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(checked, 900);
    }

    #[test]
    fn a_force_length_relation_lowers_the_force_away_from_the_optimum_and_still_inverts() {
        let mut m = paper_muscle();
        let l = 0.3;
        let plain = stationary(&m, 1.0, l);
        m.force_length = Some(Arc::new(GaussianForceLength {
            optimal_length: plain[LCE] * 0.8,
            width: 0.5,
            floor: 0.01,
        }));
        let s = stationary(&m, 1.0, l);
        let f = MuscleModel::force(&m, Musculotendon::still(l), &s);
        let expected = m.fmax * m.length_factor(s[LCE]);
        assert!((f - expected).abs() < 1e-6, "{f} vs {expected}");
        assert!(f < 0.9 * m.fmax);
        assert!((MuscleModel::stationary_activation(&m, f, l) - 1.0).abs() < 1e-6);
        // the discrete step and its inverse still meet
        let mut work = MuscleDynamics::new_work(&m);
        let h = history(&m, 0.5, 0.4, l);
        let interval = Interval {
            history: &h,
            lengths: [l, l - 0.002],
            dt: 0.01,
        };
        let (mut next, mut inv) = ([0.0; 3], [0.0; 3]);
        let force = MuscleDynamics::discrete_step(&m, &interval, 0.6, &mut work, &mut next).unwrap();
        let bounds = MuscleDynamics::dynamic_bounds(&m, &interval, &mut work).unwrap();
        let step = MuscleDynamics::invert(&m, &interval, &bounds, force, &mut work, &mut inv).unwrap();
        assert!((step.input - 0.6).abs() < 1e-6 && (inv[LCE] - next[LCE]).abs() < 1e-9);
    }
}
