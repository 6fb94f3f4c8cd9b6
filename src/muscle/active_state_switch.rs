//! The active-state stage through the E = A switch: excitation linear over the interval and the
//! switch between T_act and T_deact located inside it, solved exactly, with its inverse.
//!
//! The paper's stage holds E over the interval and uses one time constant, chosen by the sign
//! of E - A at its start. The continuous model's E keeps moving, and where it crosses A the time
//! constant switches from T_act to T_deact (or back) inside the interval. The held stage cannot
//! follow that, and the inverse amplifies its mismatch by about T_a / DT and T_ne / DT: spikes at
//! small DT (docs/validation.md).
//!
//! Here, over the active-state interval from A_k to A_{k+1} (length DT), the excitation is the
//! line through E_k at the interval's middle with the slope of the last two excitations:
//!
//! E(t) = E_k + s (t - DT/2), s = (E_k - E_{k-1}) / DT, t in [0, DT].
//!
//! E_k keeps the paper's meaning (the excitation of the interval, at its middle), so the lags
//! and the input time t_k + 1.5 DT stay. The gap g = E - A obeys dg/dt = s - g / T_a with
//! T_a = T_act while g > 0 and T_deact while g < 0; with a constant T_a
//! g(t) = s T_a + (g_0 - s T_a) exp(-t / T_a), and it crosses zero at most once in an interval
//! (at t* = T_a ln(1 - g_0 / (s T_a)) when g_0 s < 0), after which the other time constant
//! holds. So A_{k+1} = E(DT) - g(DT) in closed form, continuous in every argument.
//!
//! **Why the slope comes from the past.** An excitation linear between E_{k-1} and E_k (a
//! weighted average w_0 E_{k-1} + w_1 E_k) has an inverse recursion E_k = (.. - w_0 E_{k-1}) / w_1
//! whose coefficient -w_0 / w_1 tends to -1 as DT falls: an almost undamped alternating mode.
//! Centred on E_k, the line's E_{k-1} enters only through the slope: off the switch the
//! coefficient of E_{k-1} in the inverse is about (DT / T_a) / 12 (0.002 at DT = 0.25 ms), and at
//! most 0.24 through a switch (over the test's cases), so an error in one excitation dies out
//! within a sample or two
//! (`the_inverse_recursion_is_damped_at_every_time_step`).

use super::increasing_root;
use super::ActivationDynamics;

/// A stage's answer is polished until its correction is below this (-): far below the 1e-10 to
/// which the stages must invert each other after the T_ne / DT amplification.
const EXCITATION_TOLERANCE: f64 = 1e-15;

impl ActivationDynamics {
    /// A_{k+1} from A_k over an interval of `dt` (s) with the excitation linear through
    /// E_k = `excitation` at the middle, slope (E_k - E_{k-1}) / DT, E_{k-1} =
    /// `previous_excitation`; the E = A switch located inside the interval (-).
    pub fn next_active_state_through_switch(
        &self,
        active_state: f64,
        previous_excitation: f64,
        excitation: f64,
        dt: f64,
    ) -> f64 {
        let slope = (excitation - previous_excitation) / dt;
        let gap = excitation - 0.5 * slope * dt - active_state;
        excitation + 0.5 * slope * dt - self.gap_at_end(gap, slope, dt)
    }

    /// E - A at the end of an interval of `dt` (s) that starts with E - A = `gap` while E
    /// changes at `slope` (1/s).
    fn gap_at_end(&self, gap: f64, slope: f64, dt: f64) -> f64 {
        let rising = gap > 0.0 || (gap == 0.0 && slope > 0.0);
        let (first, second) = if rising {
            (self.activation_time, self.deactivation_time)
        } else {
            (self.deactivation_time, self.activation_time)
        };
        if gap * slope < 0.0 {
            // the gap closes at t* and opens the other way, under the other time constant
            let switch = first * (-gap / (slope * first)).ln_1p();
            if switch < dt {
                return -slope * second * (-(dt - switch) / second).exp_m1();
            }
        }
        gap * (-dt / first).exp() - slope * first * (-dt / first).exp_m1()
    }

    /// Inverse of [`Self::next_active_state_through_switch`]: E_k (-) from A_k, A_{k+1} and
    /// E_{k-1}. A_{k+1} increases strictly with E_k (E(t) does at every t), so the answer is
    /// unique: one of the two single-time-constant stages when its own trajectory does not cross
    /// E = A, else the root of the closed form between the two.
    pub fn excitation_through_switch(
        &self,
        active_state: f64,
        next_active_state: f64,
        previous_excitation: f64,
        dt: f64,
    ) -> f64 {
        let forward = |e: f64| self.next_active_state_through_switch(active_state, previous_excitation, e, dt);
        // dA/dt = max((E - A) / T_act, (E - A) / T_deact): A_{k+1} is at least what either time
        // constant alone gives, so the answer is at most the smaller of their excitations
        let single = |tau: f64| {
            let c = -(-dt / tau).exp_m1();
            let (a, b) = (1.0 + 0.5 * c - c * tau / dt, -1.0 + 0.5 * c + c * tau / dt);
            (
                (next_active_state - (1.0 - c) * active_state - b * previous_excitation) / a,
                a,
            )
        };
        let ((e_act, slope_act), (e_deact, slope_deact)) =
            (single(self.activation_time), single(self.deactivation_time));
        let upper = e_act.min(e_deact);
        let r_upper = forward(upper) - next_active_state;
        if r_upper.abs() <= EXCITATION_TOLERANCE * slope_act.min(slope_deact) {
            return upper;
        }
        // a lower end of the bracket, by a widening step
        let slope = slope_act.min(slope_deact);
        let mut step = 2.0 * r_upper.abs() / slope;
        let mut lower = upper - step;
        let mut r_lower = forward(lower) - next_active_state;
        while r_lower > 0.0 && step < 1e6 {
            step *= 2.0;
            lower = upper - step;
            r_lower = forward(lower) - next_active_state;
        }
        if r_upper < 0.0 || r_lower > 0.0 {
            // rounding at the edge of a regime: the nearer end stands
            return if r_upper.abs() < r_lower.abs() { upper } else { lower };
        }
        match increasing_root(
            |e| Ok((forward(e), ())),
            next_active_state,
            (lower, r_lower + next_active_state),
            (upper, r_upper + next_active_state),
            EXCITATION_TOLERANCE,
            200,
        ) {
            Ok((e, (), _)) => e,
            Err(_) => upper,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> ActivationDynamics {
        ActivationDynamics::happee1994()
    }

    /// The continuous model's A over one interval with E linear, by fine Kutta-Merson steps.
    fn continuous(act: &ActivationDynamics, a0: f64, e_prev: f64, e: f64, dt: f64) -> f64 {
        let slope = (e - e_prev) / dt;
        let mut integrator = crate::integrate::KuttaMerson::new(
            1,
            crate::integrate::Tolerances {
                abs_tol: 1e-14,
                rel_tol: 1e-14,
                min_step: 1e-16,
                max_steps: 10_000_000,
            },
        );
        let mut y = [a0];
        integrator
            .integrate(
                |t, y, d| d[0] = act.active_state_rate(e + slope * (t - 0.5 * dt), y[0]),
                0.0,
                dt,
                &mut y,
                dt / 1000.0,
            )
            .unwrap();
        y[0]
    }

    /// Cases around the switch and away from it: (A_k, E_{k-1}, E_k).
    fn cases() -> Vec<(f64, f64, f64)> {
        let mut cases = Vec::new();
        for &a in &[0.0, 0.2, 0.41, 0.9] {
            for &de in &[-0.3, -0.02, -1e-4, 0.0, 1e-4, 0.02, 0.3] {
                for &offset in &[-0.1, -0.01, -1e-3, 0.0, 1e-3, 0.01, 0.1] {
                    let e = a + offset;
                    cases.push((a, e - de, e));
                }
            }
        }
        cases
    }

    #[test]
    fn the_stage_is_the_continuous_model_for_a_linear_excitation() {
        let act = paper();
        let mut crossed = 0;
        for dt in [0.25e-3, 1e-3, 5e-3, 20e-3] {
            for (a, e_prev, e) in cases() {
                let discrete = act.next_active_state_through_switch(a, e_prev, e, dt);
                let exact = continuous(&act, a, e_prev, e, dt);
                assert!(
                    (discrete - exact).abs() < 1e-11,
                    "dt {dt} a {a} e {e_prev} -> {e}: {discrete} vs {exact}"
                );
                let slope = (e - e_prev) / dt;
                let (start, end) = (e - 0.5 * slope * dt - a, e + 0.5 * slope * dt - discrete);
                crossed += usize::from(start * end < 0.0);
            }
        }
        assert!(crossed > 50, "only {crossed} cases cross E = A inside the interval");
    }

    #[test]
    fn the_stage_and_its_inverse_invert_each_other() {
        let act = paper();
        for dt in [0.25e-3, 0.5e-3, 1e-3, 2e-3, 5e-3, 10e-3, 20e-3] {
            for (a, e_prev, e) in cases() {
                let next = act.next_active_state_through_switch(a, e_prev, e, dt);
                let back = act.excitation_through_switch(a, next, e_prev, dt);
                assert!((back - e).abs() < 1e-12, "dt {dt} a {a} e {e_prev} -> {e}: {back}");
            }
        }
    }

    /// An error in E_{k-1} moves the inverse's E_k by a fraction of it: the recursion of the
    /// inverse is damped at every DT, through the switch too (the linear-between-samples form
    /// has a coefficient near -1 at small DT).
    #[test]
    fn the_inverse_recursion_is_damped_at_every_time_step() {
        let act = paper();
        for dt in [0.25e-3, 0.5e-3, 1e-3, 2e-3, 5e-3, 10e-3, 20e-3] {
            let mut largest: f64 = 0.0;
            for (a, e_prev, e) in cases() {
                let next = act.next_active_state_through_switch(a, e_prev, e, dt);
                let h = 1e-7;
                let moved = act.excitation_through_switch(a, next, e_prev + h, dt);
                largest = largest.max(((moved - e) / h).abs());
            }
            // 0.135 at 20 ms off the switch; through it 0.19 (10 ms) to 0.235 (0.25 ms): far
            // from the ~1 of an excitation linear between samples
            assert!(largest < 0.3, "dt {dt}: recursion coefficient {largest}");
            if dt <= 1e-3 {
                assert!(largest < 0.25, "dt {dt}: recursion coefficient {largest}");
            }
        }
    }

    #[test]
    fn without_a_slope_it_is_the_papers_stage() {
        let act = paper();
        for dt in [0.5e-3, 10e-3] {
            for &(a, e) in &[(0.2, 0.5), (0.5, 0.2), (0.3, 0.3)] {
                let paper = act.next_active_state(a, e, dt);
                let here = act.next_active_state_through_switch(a, e, e, dt);
                assert!((paper - here).abs() < 1e-15, "{paper} {here}");
            }
        }
    }
}
