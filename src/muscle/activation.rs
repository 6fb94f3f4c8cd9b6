//! Neural excitation and active-state dynamics: two first-order systems in series (the paper's
//! first two stages), continuous and discrete, with their inverses.

/// Neural excitation and active-state dynamics: two first-order systems in series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActivationDynamics {
    /// Neural-excitation time constant T_ne (s).
    pub excitation_time: f64,
    /// Active-state rise time constant T_act (s), used while E > A.
    pub activation_time: f64,
    /// Active-state decay time constant T_deact (s), used while E <= A.
    pub deactivation_time: f64,
    /// Minimal (resting) active state A_min (-), in (0, 1): A_r = A_min + (1 - A_min) A.
    pub minimal_active_state: f64,
}

impl ActivationDynamics {
    /// The paper's time constants (Table 2): T_ne 40 ms, T_act 10 ms, T_deact 50 ms, A_min 0.005.
    pub fn happee1994() -> Self {
        Self {
            excitation_time: 0.040,
            activation_time: 0.010,
            deactivation_time: 0.050,
            minimal_active_state: 0.005,
        }
    }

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
        relaxed(excitation, input, self.excitation_coefficient(dt))
    }

    /// Discrete active state: A_i = A_{i-1} + (E_{i-1} - A_{i-1}) c_a(E_{i-1}, A_{i-1}).
    pub fn next_active_state(&self, active_state: f64, excitation: f64, dt: f64) -> f64 {
        relaxed(
            active_state,
            excitation,
            self.active_state_coefficient(dt, excitation >= active_state),
        )
    }

    /// Inverse of the active-state stage: E_{i-2} from A_{i-2} and A_{i-1}.
    pub fn excitation_for(&self, active_state: f64, next_active_state: f64, dt: f64) -> f64 {
        let rising = next_active_state >= active_state;
        unrelaxed(
            active_state,
            next_active_state,
            self.active_state_coefficient(dt, rising),
        )
    }

    /// Inverse of the excitation stage: u_{i-3} from E_{i-3} and E_{i-2}.
    pub fn input_for(&self, excitation: f64, next_excitation: f64, dt: f64) -> f64 {
        unrelaxed(excitation, next_excitation, self.excitation_coefficient(dt))
    }
}

/// One discrete first-order stage: x_{k+1} = x_k + (target - x_k) c, c = 1 - exp(-DT / T).
fn relaxed(value: f64, target: f64, coefficient: f64) -> f64 {
    value + (target - value) * coefficient
}

/// The stage inverted: the target that takes `value` to `next` with coefficient c.
fn unrelaxed(value: f64, next: f64, coefficient: f64) -> f64 {
    value + (next - value) / coefficient
}

/// The discrete stages' coefficients for one DT, computed once (each is an `expm1`): what
/// [`ActivationDynamics::next_excitation`], [`ActivationDynamics::next_active_state`] and their
/// inverses compute on every call, the same expressions and the same bits (tested).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteCoefficients {
    /// The dynamics they were computed for.
    pub dynamics: ActivationDynamics,
    /// DT (s).
    pub dt: f64,
    /// c_ne (-).
    pub excitation: f64,
    /// c_a while rising and while falling (-).
    pub active_state: [f64; 2],
}

impl ActivationDynamics {
    /// The coefficients of an interval of `dt` (s).
    pub fn coefficients(&self, dt: f64) -> DiscreteCoefficients {
        DiscreteCoefficients {
            dynamics: *self,
            dt,
            excitation: self.excitation_coefficient(dt),
            active_state: [
                self.active_state_coefficient(dt, true),
                self.active_state_coefficient(dt, false),
            ],
        }
    }

    /// The coefficients of `dt` from `kept` where they are these dynamics' for that DT (else
    /// computed and kept).
    pub fn coefficients_kept(&self, dt: f64, kept: &mut Option<DiscreteCoefficients>) -> DiscreteCoefficients {
        match *kept {
            Some(c) if c.dt.to_bits() == dt.to_bits() && c.dynamics == *self => c,
            _ => {
                let c = self.coefficients(dt);
                *kept = Some(c);
                c
            }
        }
    }
}

impl DiscreteCoefficients {
    fn active(&self, rising: bool) -> f64 {
        self.active_state[usize::from(!rising)]
    }

    /// [`ActivationDynamics::next_excitation`].
    pub fn next_excitation(&self, excitation: f64, input: f64) -> f64 {
        relaxed(excitation, input, self.excitation)
    }

    /// [`ActivationDynamics::next_active_state`].
    pub fn next_active_state(&self, active_state: f64, excitation: f64) -> f64 {
        relaxed(active_state, excitation, self.active(excitation >= active_state))
    }

    /// [`ActivationDynamics::excitation_for`].
    pub fn excitation_for(&self, active_state: f64, next_active_state: f64) -> f64 {
        unrelaxed(
            active_state,
            next_active_state,
            self.active(next_active_state >= active_state),
        )
    }

    /// [`ActivationDynamics::input_for`].
    pub fn input_for(&self, excitation: f64, next_excitation: f64) -> f64 {
        unrelaxed(excitation, next_excitation, self.excitation)
    }
}

#[cfg(test)]
mod tests {
    /// The kept coefficients give the bits of the stages that compute them on every call.
    #[test]
    fn kept_coefficients_give_the_same_bits() {
        let act = super::ActivationDynamics::happee1994();
        let mut kept = None;
        for dt in [0.001, 0.01, 0.0137] {
            let c = act.coefficients_kept(dt, &mut kept);
            assert_eq!(kept, Some(c));
            for i in 0..=40 {
                for j in 0..=40 {
                    let (x, y) = (i as f64 / 40.0, j as f64 / 37.0);
                    assert_eq!(
                        c.next_excitation(x, y).to_bits(),
                        act.next_excitation(x, y, dt).to_bits()
                    );
                    assert_eq!(
                        c.next_active_state(x, y).to_bits(),
                        act.next_active_state(x, y, dt).to_bits()
                    );
                    assert_eq!(c.excitation_for(x, y).to_bits(), act.excitation_for(x, y, dt).to_bits());
                    assert_eq!(c.input_for(x, y).to_bits(), act.input_for(x, y, dt).to_bits());
                }
            }
        }
    }

    use super::*;

    #[test]
    fn each_discrete_stage_and_its_inverse_round_trip() {
        let act = ActivationDynamics::happee1994();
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
}
