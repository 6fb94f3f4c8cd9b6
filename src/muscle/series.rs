//! The states of all muscles of a model over a run, by state name: one samples x muscles matrix
//! per name, NaN where a muscle has no such state (models of several kinds mixed) or where the
//! method cannot determine it.

use super::StateLayout;

/// Per-state matrices (row-major by sample, one column per muscle) for muscles of any kinds.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSeries {
    /// The state names, in order of first appearance over the muscles.
    pub names: Vec<String>,
    /// One matrix per name: `values[s][j * muscles + i]` is state `names[s]` of muscle i at
    /// sample j.
    pub values: Vec<Vec<f64>>,
    /// Per muscle, the index into `names` of each of its states (its layout's order).
    slots: Vec<Vec<usize>>,
    muscles: usize,
}

impl StateSeries {
    /// NaN-filled series for muscles with `layouts`, over `samples` samples.
    pub fn new(layouts: &[&StateLayout], samples: usize) -> Self {
        let mut names: Vec<String> = Vec::new();
        let slots = layouts
            .iter()
            .map(|layout| {
                layout
                    .states
                    .iter()
                    .map(|s| match names.iter().position(|n| n == s.name) {
                        Some(k) => k,
                        None => {
                            names.push(s.name.to_string());
                            names.len() - 1
                        }
                    })
                    .collect()
            })
            .collect();
        let muscles = layouts.len();
        Self {
            values: vec![vec![f64::NAN; samples * muscles]; names.len()],
            names,
            slots,
            muscles,
        }
    }

    /// Keeps the first `samples` samples (a simulation that stopped early).
    pub fn truncate(&mut self, samples: usize) {
        let len = samples * self.muscles;
        self.values.iter_mut().for_each(|v| v.truncate(len));
    }

    /// The samples x muscles matrix of the state `name`, if any muscle has it.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|k| self.values[k].as_slice())
    }

    /// Sets state `state` (index in muscle i's layout) of muscle i at sample j.
    pub fn set(&mut self, j: usize, i: usize, state: usize, value: f64) {
        self.values[self.slots[i][state]][j * self.muscles + i] = value;
    }

    /// Sets every state of muscle i at sample j from `state` (its layout's order).
    pub fn set_all(&mut self, j: usize, i: usize, state: &[f64]) {
        for (s, &v) in state.iter().enumerate() {
            self.set(j, i, s, v);
        }
    }

    /// The names of muscle i's states, with their matrices, in its layout's order.
    pub fn of_muscle(&self, i: usize) -> impl Iterator<Item = (&str, &[f64])> + '_ {
        self.slots[i]
            .iter()
            .map(|&k| (self.names[k].as_str(), self.values[k].as_slice()))
    }
}
