//! The states of a muscle model: their names, and where each falls in the discrete analogue.

/// One state of a muscle model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateInfo {
    /// Name, also the suffix of its CSV columns (`<muscle>.<name>`), e.g. `active_state`.
    pub name: &'static str,
    /// Lag L (samples): choosing the force F_i fixes this state at sample i - L. The paper's
    /// chain has E at lag 2, A at lag 1, l_ce at lag 0.
    pub lag: usize,
    /// Unit, for documentation and plots (`-`, `m`, ...).
    pub unit: &'static str,
}

/// The states of a muscle model and the lag of its input.
#[derive(Debug, Clone, PartialEq)]
pub struct StateLayout {
    /// The states, in the order of every state slice.
    pub states: &'static [StateInfo],
    /// Lag of the neural input: choosing F_i fixes u_{i - input_lag} (3 for the paper's chain,
    /// one more than the slowest state).
    pub input_lag: usize,
    /// Where the discrete input u_k best estimates the continuous input: at t_k + c DT, c (-).
    /// u_k is held over [t_k, t_k+1] (its middle: 0.5), and each stage that holds the previous
    /// stage's output over an interval adds half an interval: 1.5 for the paper's chain
    /// (the excitation held by the active-state stage, the active state by the CE/SE stage),
    /// 0.5 for a model whose one stage is exact for a held input.
    pub input_time: f64,
}

impl StateLayout {
    /// A layout: the states, the input's lag (it must exceed every state's: the input drives
    /// the slowest stage), and c of the input time t_k + c DT.
    pub const fn new(states: &'static [StateInfo], input_lag: usize, input_time: f64) -> Self {
        Self {
            states,
            input_lag,
            input_time,
        }
    }

    /// Number of states.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// True for a model without states (a muscle without dynamics).
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// Index of the state called `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.states.iter().position(|s| s.name == name)
    }

    /// The largest lag of a state or of the input (samples).
    pub fn max_lag(&self) -> usize {
        self.states.iter().map(|s| s.lag).max().unwrap_or(0).max(self.input_lag)
    }
}
