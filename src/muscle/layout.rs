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
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StateLayout {
    /// The states, in the order of every state slice.
    pub states: &'static [StateInfo],
    /// Lag of the neural input: choosing F_i fixes u_{i - input_lag} (3 for the paper's chain,
    /// one more than the slowest state).
    pub input_lag: usize,
}

impl StateLayout {
    /// A layout; the input's lag must exceed every state's (the input drives the slowest stage).
    pub const fn new(states: &'static [StateInfo], input_lag: usize) -> Self {
        Self { states, input_lag }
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
