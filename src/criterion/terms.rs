//! What a criterion may know of one muscle at one sample.

use crate::muscle::ForceBounds;

/// What a criterion may know of one muscle at one sample: its size, its dynamic bounds and the
/// states that reach them, and the previous sample's state.
///
/// The states at the bounds make the state-based terms exact at the bounds and linear in
/// between: a force F in [F_lb, F_ub] needs the active state
/// `A(F) = A_lb + (F - F_lb) (A_ub - A_lb) / (F_ub - F_lb)`, likewise for l_ce.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MuscleTerms {
    /// Maximal isometric force Fmax (N).
    pub fmax: f64,
    /// Physiological cross-sectional area (m^2), if the model gives it.
    pub pcsa: Option<f64>,
    /// Muscle volume (m^3), if the model gives it.
    pub volume: Option<f64>,
    /// Dynamic lower bound of the force at this sample (N).
    pub lower: f64,
    /// Dynamic upper bound of the force at this sample (N).
    pub upper: f64,
    /// Active state A_{i-1} (-) that puts the force on the lower and on the upper bound.
    pub active_state: [f64; 2],
    /// Contractile length l_ce,i (m) on the lower and on the upper bound.
    pub contractile_length: [f64; 2],
    /// Contractile length at the previous sample, l_ce,{i-1} (m).
    pub previous_contractile_length: f64,
    /// Force at the previous sample, F_{i-1} (N).
    pub previous_force: f64,
    /// Musculotendon length l_m at t_{i-1} and t_i (m).
    pub lengths: [f64; 2],
    /// Sample interval t_i - t_{i-1} (s); 0 at the first sample, which has no interval.
    pub interval: f64,
}

impl MuscleTerms {
    /// Terms of a stationary muscle (the first sample, or static mode): the lower bound at
    /// A = 0, the upper bound at A = 1, no interval.
    pub fn stationary(fmax: f64, pcsa: Option<f64>, volume: Option<f64>, lower: f64, upper: f64) -> Self {
        Self {
            fmax,
            pcsa,
            volume,
            lower,
            upper,
            active_state: [0.0, 1.0],
            contractile_length: [0.0, 0.0],
            previous_contractile_length: 0.0,
            previous_force: 0.0,
            lengths: [0.0, 0.0],
            interval: 0.0,
        }
    }

    /// These terms with the states of a dynamic sample: `bounds` from the muscle's
    /// `dynamic_bounds` (with the activation and l_ce at each bound, and l_ce,{i-1}),
    /// `previous_force` F_{i-1} (N), `lengths` l_m at t_{i-1} and t_i (m), `interval` DT (s).
    pub fn with_dynamics(
        mut self,
        bounds: &ForceBounds,
        previous_force: f64,
        lengths: [f64; 2],
        interval: f64,
    ) -> Self {
        self.lower = bounds.lower;
        self.upper = bounds.upper;
        self.active_state = bounds.activation;
        self.contractile_length = bounds.contractile_length;
        self.previous_contractile_length = bounds.previous_contractile_length;
        self.previous_force = previous_force;
        self.lengths = lengths;
        self.interval = interval;
        self
    }

    /// d/dF of a quantity that is `values[0]` at F_lb and `values[1]` at F_ub, or 0 when the
    /// bounds coincide.
    fn slope(&self, values: [f64; 2]) -> f64 {
        let range = self.upper - self.lower;
        if range > 1e-12 * self.fmax.max(1.0) {
            (values[1] - values[0]) / range
        } else {
            0.0
        }
    }

    /// The active state needed for a force, A(F) = offset + slope F: (offset (-), slope (1/N)).
    pub fn activation_map(&self) -> (f64, f64) {
        let slope = self.slope(self.active_state);
        (self.active_state[0] - slope * self.lower, slope)
    }

    /// The force the muscle reaches at full activation A = 1 in this sample's state (N): the
    /// activation line extended to A = 1 (Fmax at the first sample), or F_ub when the
    /// active state cannot change.
    pub fn full_activation_force(&self) -> f64 {
        let (a, b) = self.activation_map();
        if b > 0.0 {
            (1.0 - a) / b
        } else {
            self.upper
        }
    }

    /// The contractile length reached with a force, l_ce,i(F) = offset + slope F: (m, m/N).
    pub fn contractile_length_map(&self) -> (f64, f64) {
        let slope = self.slope(self.contractile_length);
        (self.contractile_length[0] - slope * self.lower, slope)
    }
}
