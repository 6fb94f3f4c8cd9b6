//! A solve's results row by row, for callers who stream them (to a file, a socket, a plot)
//! instead of holding every sample: [`solve_into`](super::solve_into) hands each finished
//! sample to a [`SolutionSink`]. The in-memory [`Solution`](super::Solution) of
//! [`solve`](super::solve) is one such sink.
//!
//! A row is finished once every state of it is known: muscle states and inputs are found a few
//! samples late (the paper's muscle fixes E_{j-2}, A_{j-1}, l_ce_j and u_{j-3} at sample j), so
//! row r reaches the sink after sample r + the largest lag of any muscle's layout
//! ([`crate::muscle::StateLayout::max_lag`]), and the last rows after the last sample. Rows come
//! in order, each exactly once.

use super::{Diagnostics, SampleStatus};
use crate::Result;

/// The names and sizes every row of a solve has, known before its first sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SolutionLayout {
    /// DOF names.
    pub dof_names: Vec<String>,
    /// Muscle names.
    pub muscle_names: Vec<String>,
    /// Per muscle, the names of its states in its layout's order.
    pub state_names: Vec<Vec<String>>,
    /// Per muscle, c of its input time t_k + c DT (-); see [`super::Solution::input_offsets`].
    pub input_offsets: Vec<f64>,
    /// True for a static-mode solve (states and inputs at their own sample, no lags).
    pub static_mode: bool,
    /// Names of the constraint elements' unknowns (`element.action`).
    pub constraint_names: Vec<String>,
    /// Names of the constraint elements' cones.
    pub cone_names: Vec<String>,
    /// Dimension of each cone.
    pub cone_dims: Vec<usize>,
    /// Number of samples the solve will hand over.
    pub samples: usize,
}

/// One finished sample of a solve (units as in [`super::Solution`]'s fields of the same names).
#[derive(Debug, Clone, Copy)]
pub struct SolutionRow<'a> {
    /// Sample index.
    pub sample: usize,
    /// Sample time (s).
    pub time: f64,
    /// The time the row's inputs estimate the continuous input at (s).
    pub input_time: f64,
    /// How the sample's load sharing ended.
    pub status: &'a SampleStatus,
    /// Net torque per DOF (N m or N).
    pub torque: &'a [f64],
    /// Net torque minus the muscles' (and constraint elements') torque per DOF (N m or N).
    pub residual: &'a [f64],
    /// The constraint elements' unknowns (N).
    pub constraint_force: &'a [f64],
    /// The cones' values, concatenated (units of each cone).
    pub cone_values: &'a [f64],
    /// Chosen force per muscle (N).
    pub force: &'a [f64],
    /// Lower bound per muscle (N).
    pub force_lb: &'a [f64],
    /// Upper bound per muscle (N).
    pub force_ub: &'a [f64],
    /// Input per muscle (-; NaN where undetermined).
    pub input: &'a [f64],
    /// Every muscle's states, each in its layout's order, concatenated (NaN where
    /// undetermined); muscle i's are `states[state_offsets[i]..state_offsets[i + 1]]`.
    pub states: &'a [f64],
    /// Offsets of each muscle's states in `states` (muscles + 1 entries).
    pub state_offsets: &'a [usize],
    /// CE/SE simulations of the active-state search per muscle.
    pub search_iterations: &'a [u32],
}

impl SolutionRow<'_> {
    /// Muscle i's states (its layout's order).
    pub fn states_of(&self, i: usize) -> &[f64] {
        &self.states[self.state_offsets[i]..self.state_offsets[i + 1]]
    }
}

/// Where a solve puts its rows. Errors returned by a sink stop the solve and are its result.
pub trait SolutionSink {
    /// Called once before the first row.
    fn begin(&mut self, layout: &SolutionLayout) -> Result<()>;
    /// Called with each finished row, in order.
    fn row(&mut self, row: &SolutionRow<'_>) -> Result<()>;
    /// Called once after the last row with the solve's diagnostics.
    fn finish(&mut self, diagnostics: &Diagnostics) -> Result<()> {
        let _ = diagnostics;
        Ok(())
    }
}

impl SolutionLayout {
    /// True for the states written as their own column (in static mode a muscle's
    /// `activation` is its input, written once beside its force).
    fn own_state(&self, state: &str) -> bool {
        !(self.static_mode && state == "activation")
    }

    /// The SOLUTION.csv header (docs/file-formats.md): `time`, `status`, `input_time`, per
    /// DOF torque and residual, the constraints' unknowns and cones, then per muscle its
    /// force, (static mode: activation,) bounds, input and states.
    pub fn column_names(&self) -> Vec<String> {
        let mut names = vec!["time".to_string(), "status".to_string(), "input_time".to_string()];
        for d in &self.dof_names {
            names.extend([format!("{d}.torque"), format!("{d}.residual")]);
        }
        names.extend(self.constraint_names.iter().map(|c| format!("{c}.force")));
        for (c, &dim) in self.cone_names.iter().zip(&self.cone_dims) {
            names.extend((0..dim).map(|r| format!("{c}.cone_s{r}")));
        }
        for (mu, states) in self.muscle_names.iter().zip(&self.state_names) {
            names.push(format!("{mu}.force"));
            if self.static_mode {
                names.push(format!("{mu}.activation"));
            }
            names.extend(["force_lb", "force_ub", "input"].iter().map(|f| format!("{mu}.{f}")));
            names.extend(states.iter().filter(|s| self.own_state(s)).map(|s| format!("{mu}.{s}")));
        }
        names
    }

    /// The numbers of `row` in the order of [`SolutionLayout::column_names`] without `status`
    /// (the only text column, second in the file), appended to `out`.
    pub fn row_values(&self, row: &SolutionRow<'_>, out: &mut Vec<f64>) {
        out.extend([row.time, row.input_time]);
        for (t, r) in row.torque.iter().zip(row.residual) {
            out.extend([*t, *r]);
        }
        out.extend_from_slice(row.constraint_force);
        out.extend_from_slice(row.cone_values);
        for (i, states) in self.state_names.iter().enumerate() {
            out.push(row.force[i]);
            if self.static_mode {
                out.push(row.input[i]);
            }
            out.extend([row.force_lb[i], row.force_ub[i], row.input[i]]);
            out.extend(
                states
                    .iter()
                    .zip(row.states_of(i))
                    .filter(|(s, _)| self.own_state(s))
                    .map(|(_, v)| *v),
            );
        }
    }

    /// The `status` column's text of a sample: `ok`, `infeasible(dof+dof)`,
    /// `inaccurate(reason)`, `fault(muscle+muscle)`.
    pub fn status_text(&self, status: &SampleStatus) -> String {
        status_text(status, &self.dof_names, &self.muscle_names)
    }
}

/// The `status` column's text of a sample with these DOFs and muscles.
pub(crate) fn status_text(status: &SampleStatus, dofs: &[String], muscles: &[String]) -> String {
    match status {
        SampleStatus::Ok => "ok".into(),
        SampleStatus::Infeasible { dofs: at } => {
            let names: Vec<&str> = at.iter().map(|&k| dofs[k].as_str()).collect();
            format!("infeasible({})", names.join("+"))
        }
        SampleStatus::Inaccurate(why) => format!("inaccurate({why})"),
        SampleStatus::Fault { muscles: at } => {
            let names: Vec<&str> = at.iter().map(|&i| muscles[i].as_str()).collect();
            format!("fault({})", names.join("+"))
        }
    }
}
