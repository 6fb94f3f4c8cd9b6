//! The CE/SE stage along the active state's path: A(t) over the interval as the continuous
//! model has it for a held input, instead of A held constant.
//!
//! In the paper's discrete analogue the state A_{i-1} is held over the CE/SE interval
//! [t_{i-1}, t_i]. For a held input the excitation and active-state stages are exact when
//! A_{i-1} is read as the continuous A at the interval's middle (checked in tests/dt_study.rs:
//! from the continuous A at the middles they return a constant input to 1e-11). The CE/SE
//! stage is not: the CE velocity is not linear in A, and the CE/SE relaxation weighs the end of
//! the interval more, so the A that, held, reaches the continuous l_ce,i lies above the middle A
//! while A rises and below it while A falls (by 1e-4 at DT = 1 ms in a fast rise). The inverse
//! turns that into a persistent input bias (+1.2e-3 at u = 0.9, -1e-5 at u = 0 in the decay),
//! which at u = 1 or u = 0 is past a bound: the maximal-effort infeasibility.
//!
//! Here, for the searched A_{i-1} = `a` (the A at the middle of [t_{i-1}, t_i]), the stage
//! inverses of the paper's analogue give E_{i-2} and the input u_{i-3}; over the interval the
//! input is taken as held at u_{i-3} (the next input is not known yet), so
//!
//! E(s) = u + (E_m - u) exp(-s / T_ne),  E_m = u + (E_{i-2} - u) exp(-DT / (2 T_ne)),
//! A(s) = u + g exp(-s / T_ne) + (a - u - g) exp(-s / T_a),  g = (E_m - u) T_ne / (T_ne - T_a),
//!
//! with s the time from the interval's middle and T_a = T_act while E > A, else T_deact: where
//! E(s) = A(s) inside the interval (at most once; in closed form) the other time constant takes
//! over with A continuous, so A(t), and with it the force, is continuous in the searched a (held
//! on one time constant, the force jumped where E_m = a, and the inverse found a second root
//! there). A(0) = a, so the state keeps its meaning; the
//! search over `a` replaces the search over the held A, and the bounds are the simulations of
//! a at u = 0 and 1, as before.
//!
//! The CE/SE simulation ([`ContractionStep`]) integrates over [0, DT] with the musculotendon
//! length linear in time; [`AlongPath`] reuses it unchanged by passing the time as the "length"
//! (lengths [0, DT]) and mapping it back to the real length and to A(t).

use std::cell::RefCell;

use super::contraction::{ContractileElement, ContractionStep};
use super::ActivationDynamics;

/// One branch of A(s) for the held input u and one time constant T_a:
/// A(s) = u + g exp(-s / T_ne) + c exp(-s / T_a) (s from the interval's middle, s), or
/// A(s) = u + (c + g s / T_a) exp(-s / T_a) when T_ne = T_a.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Branch {
    excitation_part: f64,
    own_part: f64,
    active_time: f64,
    /// True when T_ne = T_a.
    degenerate: bool,
}

impl Branch {
    /// The branch with time constant `ta` (s) through A = `value` at `s` (s from the middle),
    /// E(s) = u + `excitation` exp(-s / `tn`), E - u at the middle.
    fn through(excitation: f64, tn: f64, ta: f64, s: f64, value: f64, input: f64) -> Self {
        let degenerate = (tn - ta).abs() <= 1e-9 * tn;
        if degenerate {
            // A - u = (c + g s / T) exp(-s / T), g = E_m - u
            let own_part = (value - input) * (s / ta).exp() - excitation * s / ta;
            return Self {
                excitation_part: excitation,
                own_part,
                active_time: ta,
                degenerate,
            };
        }
        let excitation_part = excitation * tn / (tn - ta);
        let own_part = (value - input - excitation_part * (-s / tn).exp()) * (s / ta).exp();
        Self {
            excitation_part,
            own_part,
            active_time: ta,
            degenerate,
        }
    }

    fn at(&self, s: f64, input: f64, tn: f64) -> f64 {
        let own = (-s / self.active_time).exp();
        if self.degenerate {
            return input + (self.own_part + self.excitation_part * s / self.active_time) * own;
        }
        input + self.excitation_part * (-s / tn).exp() + self.own_part * own
    }

    fn rate(&self, s: f64, tn: f64) -> f64 {
        let ta = self.active_time;
        let own = (-s / ta).exp();
        if self.degenerate {
            return (self.excitation_part / ta - (self.own_part + self.excitation_part * s / ta) / ta) * own;
        }
        -self.excitation_part / tn * (-s / tn).exp() - self.own_part / ta * own
    }

    /// Where E(s) = A(s) on this branch (s from the middle), if anywhere: E - A =
    /// (E_m - u - g) exp(-s / T_ne) - c exp(-s / T_a) has at most one root.
    fn crossing(&self, excitation: f64, tn: f64) -> Option<f64> {
        let ta = self.active_time;
        if self.degenerate {
            // E - A = (E_m - u - c - g s / T) exp(-s / T), g = E_m - u
            return (self.excitation_part != 0.0)
                .then(|| ta * (excitation - self.own_part) / self.excitation_part)
                .filter(|s| s.is_finite());
        }
        let alpha = excitation - self.excitation_part;
        let ratio = self.own_part / alpha;
        (ratio > 0.0 && ratio.is_finite())
            .then(|| ratio.ln() / (1.0 / ta - 1.0 / tn))
            .filter(|s| s.is_finite())
    }
}

/// A(t) over one CE/SE interval for one searched middle value: the continuous active state of
/// the held input through it, with T_act where E > A and T_deact where E <= A, the E = A
/// crossing located inside the interval (A and dA/dt continuous there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveStatePath {
    middle: f64,
    input: f64,
    excitation_time: f64,
    /// The branch through the middle.
    branch: Branch,
    /// The crossing (s from the middle, inside the interval), whether the branch beyond it
    /// holds after it (else before it), and that branch.
    beyond: Option<(f64, bool, Branch)>,
    /// dA(s)/d middle on the middle's branch and beyond the crossing: the same closed forms
    /// with the derivatives of u and of E - u at the middle (both linear in the middle), and
    /// at the crossing the near branch's derivative as the far one's value (A and dA/dt are
    /// continuous there and dA/dt = 0 on both sides, so the crossing's own shift adds nothing).
    derivative: (Branch, Option<Branch>),
    /// du/d middle (-).
    input_derivative: f64,
    half: f64,
}

impl ActiveStatePath {
    /// The path through A = `middle` (-) at the middle of an interval of `dt` (s), with the
    /// history E_{i-3} = `excitation` and A_{i-2} = `active_state` (the paper's stages).
    pub fn new(dynamics: &ActivationDynamics, excitation: f64, active_state: f64, middle: f64, dt: f64) -> Self {
        let next_excitation = dynamics.excitation_for(active_state, middle, dt);
        let input = dynamics.input_for(excitation, next_excitation, dt);
        let tn = dynamics.excitation_time;
        let half = 0.5 * dt;
        // E - u at the middle
        let excitation = (next_excitation - input) * (-half / tn).exp();
        let rising = input + excitation > middle;
        let (ta, other) = if rising {
            (dynamics.activation_time, dynamics.deactivation_time)
        } else {
            (dynamics.deactivation_time, dynamics.activation_time)
        };
        let branch = Branch::through(excitation, tn, ta, 0.0, middle, input);
        // E_{i-2} and u are linear in the middle (the inverse stages; A's time constant by the
        // sign of the middle against A_{i-2}, as `excitation_for` takes it)
        let next_derivative = 1.0 / dynamics.active_state_coefficient(dt, middle >= active_state);
        let input_derivative = next_derivative / dynamics.excitation_coefficient(dt);
        let excitation_derivative = (next_derivative - input_derivative) * (-half / tn).exp();
        let near = Branch::through(excitation_derivative, tn, ta, 0.0, 1.0, input_derivative);
        let beyond = branch.crossing(excitation, tn).filter(|s| s.abs() <= half).map(|s| {
            // the side of the crossing where E - A has the sign the middle's time constant
            // does not stand for (the crossing may sit at the middle itself, to rounding)
            let probe = s + half;
            let gap = input + excitation * (-probe / tn).exp() - branch.at(probe, input, tn);
            let after = if rising { gap <= 0.0 } else { gap > 0.0 };
            let value = input + excitation * (-s / tn).exp();
            (s, after, Branch::through(excitation, tn, other, s, value, input))
        });
        let far = beyond.map(|(c, _, far)| {
            let value = near.at(c, input_derivative, tn);
            Branch::through(excitation_derivative, tn, far.active_time, c, value, input_derivative)
        });
        Self {
            middle,
            input,
            excitation_time: tn,
            branch,
            beyond,
            derivative: (near, far),
            input_derivative,
            half,
        }
    }

    /// dA/d middle (-) at `t` (s) from the interval's start: how A(t) moves with the searched
    /// middle value (1 at the middle).
    pub fn sensitivity(&self, t: f64) -> f64 {
        let s = t - self.half;
        let branch = match (&self.beyond, &self.derivative.1) {
            (Some((c, after, _)), Some(far)) if (*after && s > *c) || (!*after && s < *c) => far,
            _ => &self.derivative.0,
        };
        branch.at(s, self.input_derivative, self.excitation_time)
    }

    /// The branch at `s` (s from the middle).
    fn branch_at(&self, s: f64) -> &Branch {
        match &self.beyond {
            Some((c, after, far)) if (*after && s > *c) || (!*after && s < *c) => far,
            _ => &self.branch,
        }
    }

    /// A (-) at `t` (s) from the interval's start.
    pub fn at(&self, t: f64) -> f64 {
        let s = t - self.half;
        if s == 0.0 {
            return self.middle;
        }
        self.branch_at(s).at(s, self.input, self.excitation_time)
    }

    /// dA/dt (1/s) at `t` (s) from the interval's start.
    pub fn rate(&self, t: f64) -> f64 {
        let s = t - self.half;
        self.branch_at(s).rate(s, self.excitation_time)
    }
}

/// A contractile element seen by [`ContractionStep`] with the time as its "length": the
/// active-state argument is the searched middle A, and A(t) follows [`ActiveStatePath`].
pub struct AlongPath<'a, C: ContractileElement + ?Sized> {
    element: &'a C,
    dynamics: &'a ActivationDynamics,
    /// E_{i-3} and A_{i-2} (-).
    history: [f64; 2],
    /// l_m at the interval's start and end (m).
    lengths: [f64; 2],
    dt: f64,
    /// The last two paths built and which one to replace next: the bounds' two simulations
    /// run interleaved, stage by stage, with two middles (one entry would rebuild every time).
    last: RefCell<PathCache>,
}

/// [`AlongPath`]'s two latest paths, each with the last A(t) it gave (held in place: a lookup
/// copies nothing).
#[derive(Debug, Default)]
struct PathCache {
    paths: [Option<MemoPath>; 2],
    next: usize,
}

/// A path and its last value: (t, A(t)). Kutta-Merson's second and third stages share a time,
/// and a step's first stage is the last accepted step's end, so one remembered value spares
/// two of a step's five evaluations of A(t) (two exponentials each), the same bits.
#[derive(Debug)]
struct MemoPath {
    path: ActiveStatePath,
    last: Option<(f64, f64)>,
}

impl MemoPath {
    /// [`ActiveStatePath::at`], remembered once.
    fn at(&mut self, time: f64) -> f64 {
        match self.last {
            Some((t, a)) if t.to_bits() == time.to_bits() => a,
            _ => {
                let a = self.path.at(time);
                self.last = Some((time, a));
                a
            }
        }
    }
}

impl<'a, C: ContractileElement + ?Sized> AlongPath<'a, C> {
    /// The element over `step` (its real lengths) with the history E_{i-3} = `excitation` and
    /// A_{i-2} = `active_state`; returns it with the step to simulate (lengths [0, DT]).
    pub fn new(
        element: &'a C,
        dynamics: &'a ActivationDynamics,
        excitation: f64,
        active_state: f64,
        step: ContractionStep,
    ) -> (Self, ContractionStep) {
        (
            Self {
                element,
                dynamics,
                history: [excitation, active_state],
                lengths: step.lengths,
                dt: step.dt,
                last: RefCell::new(PathCache::default()),
            },
            ContractionStep {
                lengths: [0.0, step.dt],
                ..step
            },
        )
    }

    /// Runs `read` on the path through `middle` and its remembered value, built if it is not one
    /// of the last two.
    fn with_path<R>(&self, middle: f64, read: impl FnOnce(&mut MemoPath) -> R) -> R {
        let mut cache = self.last.borrow_mut();
        let found = cache
            .paths
            .iter()
            .position(|p| p.as_ref().is_some_and(|p| p.path.middle.to_bits() == middle.to_bits()));
        let index = found.unwrap_or_else(|| {
            let next = cache.next;
            let path = ActiveStatePath::new(self.dynamics, self.history[0], self.history[1], middle, self.dt);
            cache.paths[next] = Some(MemoPath { path, last: None });
            cache.next = 1 - next;
            next
        });
        read(cache.paths[index].as_mut().expect("the entry was just found or filled"))
    }

    fn path(&self, middle: f64) -> ActiveStatePath {
        self.with_path(middle, |p| p.path)
    }

    /// A(`time`) on the path through `middle`: [`ActiveStatePath::at`], remembered once.
    fn active_at(&self, middle: f64, time: f64) -> f64 {
        self.with_path(middle, |p| p.at(time))
    }

    fn length(&self, t: f64) -> f64 {
        let [l0, l1] = self.lengths;
        l0 + (l1 - l0) * (t / self.dt)
    }
}

impl<C: ContractileElement + ?Sized> ContractileElement for AlongPath<'_, C> {
    fn contractile_velocity(&self, active_state: f64, time: f64, contractile_length: f64) -> f64 {
        let a = self.active_at(active_state, time);
        self.element
            .contractile_velocity(a, self.length(time), contractile_length)
    }

    fn force_at(&self, time: f64, contractile_length: f64) -> f64 {
        self.element.force_at(self.length(time), contractile_length)
    }

    fn contractile_velocity_on_side(
        &self,
        active_state: f64,
        time: f64,
        contractile_length: f64,
        lengthening: bool,
    ) -> f64 {
        let a = self.active_at(active_state, time);
        self.element
            .contractile_velocity_on_side(a, self.length(time), contractile_length, lengthening)
    }

    fn velocity_has_sides(&self) -> bool {
        self.element.velocity_has_sides()
    }

    fn force_scale(&self) -> Option<f64> {
        self.element.force_scale()
    }

    fn contractile_velocity_linearised(&self, active_state: f64, time: f64, contractile_length: f64) -> [f64; 3] {
        let path = self.path(active_state);
        let (a, length) = (path.at(time), self.length(time));
        let [v, by_contractile, by_length] =
            self.element
                .contractile_velocity_linearised(a, length, contractile_length);
        // d/dt along the path: the length's rate and A's
        let h = 1e-7;
        let by_active = (self.element.contractile_velocity(a + h, length, contractile_length)
            - self.element.contractile_velocity(a - h, length, contractile_length))
            / (2.0 * h);
        let rate = (self.lengths[1] - self.lengths[0]) / self.dt;
        [v, by_contractile, by_length * rate + by_active * path.rate(time)]
    }

    /// The element's velocity and its slopes at A(t), the slope in A carried to the searched
    /// middle value by dA(t)/d middle ([`ActiveStatePath::sensitivity`]).
    fn contractile_velocity_sensitivities(
        &self,
        active_state: f64,
        time: f64,
        contractile_length: f64,
    ) -> Option<[f64; 3]> {
        let (a, sensitivity) = self.with_path(active_state, |p| (p.at(time), p.path.sensitivity(time)));
        let [v, by_contractile, by_active] =
            self.element
                .contractile_velocity_sensitivities(a, self.length(time), contractile_length)?;
        Some([v, by_contractile, by_active * sensitivity])
    }

    fn force_and_slope_at(&self, time: f64, contractile_length: f64) -> Option<(f64, f64)> {
        self.element.force_and_slope_at(self.length(time), contractile_length)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> ActivationDynamics {
        ActivationDynamics::happee1994()
    }

    /// The paper's stages, and the same with T_act = T_ne (the degenerate closed form).
    fn both_dynamics() -> [ActivationDynamics; 2] {
        [
            paper(),
            ActivationDynamics {
                activation_time: 0.040,
                ..paper()
            },
        ]
    }

    /// Cases (E_{i-3}, A_{i-2}, middle): `plain`, and middles `steps` x 1e-5 about the one whose
    /// E at the middle meets it for three histories, so that the crossing lies inside the
    /// interval on either side of the middle.
    fn cases(
        dynamics: &ActivationDynamics,
        dt: f64,
        plain: &[(f64, f64, f64)],
        steps: impl IntoIterator<Item = i32> + Clone,
    ) -> Vec<(f64, f64, f64)> {
        let mut cases = plain.to_vec();
        for (e, a) in [(0.5, 0.4), (0.3, 0.5), (1.0, 0.9)] {
            let switch = switching_middle(dynamics, e, a, dt);
            cases.extend(steps.clone().into_iter().map(|k| (e, a, switch + k as f64 * 1e-5)));
        }
        cases
    }

    /// The middle value (-) whose E at the middle equals it, for the history E = `e`, A = `a`,
    /// by bisection between them.
    fn switching_middle(dynamics: &ActivationDynamics, e: f64, a: f64, dt: f64) -> f64 {
        let gap = |middle: f64| {
            let next = dynamics.excitation_for(a, middle, dt);
            let u = dynamics.input_for(e, next, dt);
            u + (next - u) * (-0.5 * dt / dynamics.excitation_time).exp() - middle
        };
        let (mut lo, mut hi) = (a.min(e), a.max(e));
        assert!(gap(lo) * gap(hi) < 0.0, "no switch between {lo} and {hi}");
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if gap(mid) * gap(lo) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The path solves dA/dt = (E - A) / T_a, T_a = T_act where E > A and T_deact elsewhere,
    /// with E(t) the excitation of the held input, and passes through the searched A at the
    /// middle; among the cases some cross E = A inside the interval (then A and dA/dt are
    /// continuous there), with T_ne = T_act as well (the degenerate closed form).
    #[test]
    fn the_path_is_the_continuous_active_state_of_a_held_input() {
        let mut crossings = 0;
        for dynamics in both_dynamics() {
            let dt = 2e-3;
            let plain = [(0.3, 0.1, 0.13), (0.6, 0.7, 0.69), (0.0, 0.0, 0.0), (0.9, 0.2, 0.3)];
            for (e, a, middle) in cases(&dynamics, dt, &plain, -20..=20) {
                let path = ActiveStatePath::new(&dynamics, e, a, middle, dt);
                crossings += usize::from(path.beyond.is_some());
                assert!((path.at(0.5 * dt) - middle).abs() < 1e-15);
                let next = dynamics.excitation_for(a, middle, dt);
                let u = dynamics.input_for(e, next, dt);
                let em = u + (next - u) * (-0.5 * dt / dynamics.excitation_time).exp();
                for k in 0..=64 {
                    let t = k as f64 * dt / 64.0;
                    let s = t - 0.5 * dt;
                    let excitation = u + (em - u) * (-s / dynamics.excitation_time).exp();
                    let h = 1e-8;
                    let numeric = (path.at(t + h) - path.at(t - h)) / (2.0 * h);
                    // the central difference across a crossing sees A'' jump: O(h A'') = 1e-5
                    assert!(
                        (numeric - path.rate(t)).abs() < 1e-4 * (1.0 + numeric.abs()),
                        "{e} {a} {middle}: rate at {t}: {numeric} vs {}",
                        path.rate(t)
                    );
                    let tau = if excitation > path.at(t) {
                        dynamics.activation_time
                    } else {
                        dynamics.deactivation_time
                    };
                    let ode = (excitation - path.at(t)) / tau;
                    assert!(
                        (ode - path.rate(t)).abs() < 1e-6 * (1.0 + ode.abs()),
                        "{e} {a} {middle} at {t}: {ode} vs {}",
                        path.rate(t)
                    );
                }
            }
        }
        assert!(crossings >= 20, "{crossings} paths crossed E = A inside their interval");
    }

    /// dA(t)/d middle against central differences of the path in the middle, over the cases
    /// of the path's test (crossings on either side of the middle among them), away from the
    /// kinks: the middle at A_{i-2} (the active-state stage's time constant switches) and a
    /// crossing that enters or leaves the interval within the difference's step.
    #[test]
    fn the_paths_sensitivity_is_its_derivative_in_the_middle_value() {
        let (mut checked, mut crossing) = (0, 0);
        for dynamics in both_dynamics() {
            let dt = 2e-3;
            let plain = [(0.3, 0.1, 0.13), (0.6, 0.7, 0.69), (0.9, 0.2, 0.3), (0.2, 0.5, 0.4)];
            for (e, a, middle) in cases(&dynamics, dt, &plain, [-20, -7, -3, 3, 7, 20]) {
                let h = 1e-7;
                let (lo, mid, hi) = (
                    ActiveStatePath::new(&dynamics, e, a, middle - h, dt),
                    ActiveStatePath::new(&dynamics, e, a, middle, dt),
                    ActiveStatePath::new(&dynamics, e, a, middle + h, dt),
                );
                if (middle - h < a) != (middle + h < a) || lo.beyond.is_some() != hi.beyond.is_some() {
                    continue;
                }
                crossing += usize::from(mid.beyond.is_some());
                for k in 0..=16 {
                    let t = k as f64 * dt / 16.0;
                    let numeric = (hi.at(t) - lo.at(t)) / (2.0 * h);
                    assert!(
                        (numeric - mid.sensitivity(t)).abs() < 1e-6,
                        "{e} {a} {middle} at {t}: {numeric} vs {}",
                        mid.sensitivity(t)
                    );
                    checked += 1;
                }
                assert_eq!(mid.sensitivity(0.5 * dt), 1.0);
            }
        }
        assert!(
            checked > 300 && crossing >= 6,
            "{checked} points, {crossing} paths with a crossing"
        );
    }

    /// Through the crossing the path is continuous in the searched middle value: where E at
    /// the middle meets it, the path on one time constant jumped (its end values by about
    /// (1 / T_act - 1 / T_deact) (E - A) DT), the located one does not.
    #[test]
    fn the_path_is_continuous_in_the_middle_value_through_the_switch() {
        let dynamics = paper();
        let dt = 5e-3;
        let (e, a) = (1.0, 0.9);
        let end = |middle: f64| ActiveStatePath::new(&dynamics, e, a, middle, dt).at(dt);
        let switch = switching_middle(&dynamics, e, a, dt);
        for step in [1e-6, 1e-8, 1e-10] {
            let jump = (end(switch + step) - end(switch - step)).abs();
            assert!(
                jump < 100.0 * step,
                "the path's end jumps by {jump} across the switch (step {step})"
            );
        }
    }

    /// A contractile element whose velocity is its active state, to read A(t) through
    /// [`AlongPath`].
    struct Echo;

    impl ContractileElement for Echo {
        fn contractile_velocity(&self, active_state: f64, _length: f64, _contractile_length: f64) -> f64 {
            active_state
        }

        fn force_at(&self, _length: f64, _contractile_length: f64) -> f64 {
            0.0
        }
    }

    #[test]
    fn the_remembered_values_are_the_paths_own() {
        // Kutta-Merson's pattern (stage times repeated, a step's start the last one's end) over
        // three middles taking turns in two entries: every value is the path's, bit for bit
        let dynamics = paper();
        let dt = 1e-2;
        let step = ContractionStep {
            start_length: 0.1,
            lengths: [0.3, 0.31],
            dt,
        };
        let (along, _) = AlongPath::new(&Echo, &dynamics, 0.4, 0.3, step);
        let middles = [0.2, 0.5, 0.35];
        let times = [0.0, 1e-3, 1e-3, 2.5e-3, 4e-3, 4e-3, 0.0, 7e-3, dt, dt];
        for (k, &t) in times.iter().cycle().take(60).enumerate() {
            for &m in &middles[..1 + k % 3] {
                let expected = ActiveStatePath::new(&dynamics, 0.4, 0.3, m, dt).at(t);
                let got = along.contractile_velocity(m, t, 0.1);
                assert_eq!(got.to_bits(), expected.to_bits(), "middle {m} at t = {t}");
            }
        }
    }
}
