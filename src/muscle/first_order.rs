//! One first-order activation state driven by the neural input (the activation of most Hill
//! models, e.g. OpenSim's first-order activation): continuous, discrete, inverse.

/// `da/dt = (u - a) / tau`, tau = `activation_time` while u > a, else `deactivation_time`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstOrderActivation {
    /// Activation time constant (s), used while u > a.
    pub activation_time: f64,
    /// Deactivation time constant (s), used while u <= a.
    pub deactivation_time: f64,
    /// Minimal activation a_min (-), in (0, 1): the activation that scales the force is
    /// a_r = a_min + (1 - a_min) a, so a resting muscle keeps a little force and its inverse
    /// never divides by zero.
    pub minimal_activation: f64,
}

impl FirstOrderActivation {
    /// da/dt (1/s) at input `input` (-) and activation `activation` (-).
    pub fn rate(&self, input: f64, activation: f64) -> f64 {
        let tau = if input > activation {
            self.activation_time
        } else {
            self.deactivation_time
        };
        (input - activation) / tau
    }

    /// The rescaled activation a_r (-).
    pub fn rescaled(&self, activation: f64) -> f64 {
        self.minimal_activation + (1.0 - self.minimal_activation) * activation
    }

    /// The activation whose rescaled value is `rescaled`.
    pub fn unscaled(&self, rescaled: f64) -> f64 {
        (rescaled - self.minimal_activation) / (1.0 - self.minimal_activation)
    }

    /// Discrete coefficient 1 - exp(-DT / tau) for a rising or falling activation.
    pub fn coefficient(&self, dt: f64, rising: bool) -> f64 {
        let tau = if rising {
            self.activation_time
        } else {
            self.deactivation_time
        };
        -(-dt / tau).exp_m1()
    }

    /// Discrete step: a_i = a_{i-1} + (u_{i-1} - a_{i-1}) c(u_{i-1} > a_{i-1}), the input
    /// held over the interval (exact for a constant input).
    pub fn next(&self, activation: f64, input: f64, dt: f64) -> f64 {
        activation + (input - activation) * self.coefficient(dt, input > activation)
    }

    /// Inverse of the discrete step: u_{i-1} from a_{i-1} and a_i.
    pub fn input_for(&self, activation: f64, next: f64, dt: f64) -> f64 {
        activation + (next - activation) / self.coefficient(dt, next > activation)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_discrete_step_is_exact_and_inverts() {
        let act = FirstOrderActivation {
            activation_time: 0.015,
            deactivation_time: 0.06,
            minimal_activation: 0.01,
        };
        for &(a, u) in &[(0.0, 1.0), (0.7, 0.1), (0.3, 0.3), (1.0, 0.0)] {
            let dt = 0.004;
            let next = act.next(a, u, dt);
            assert!((act.input_for(a, next, dt) - u).abs() < 1e-12, "a {a} u {u}");
            // exact solution of the ODE under a constant input
            let tau = if u > a { 0.015 } else { 0.06 };
            assert!((next - (u + (a - u) * (-dt / tau).exp())).abs() < 1e-14);
        }
    }
}
