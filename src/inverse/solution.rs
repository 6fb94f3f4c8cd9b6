//! The result of an inverse solve: per sample and muscle, forces with their bounds, states and
//! inputs; per sample and DOF, torques and residuals; and the diagnostics of the solve.

use std::fmt;

use super::{SolutionLayout, SolutionRow, SolutionSink, StageTimes, Summary};
use crate::io::Table;
use crate::muscle::{StateLayout, StateSeries};
use crate::Model;

/// How one sample's load sharing ended.
#[derive(Debug, Clone, PartialEq)]
pub enum SampleStatus {
    /// The muscles deliver the net torque within their dynamic bounds.
    Ok,
    /// The bounds cannot deliver the torque: a reserve torque was added at these DOFs.
    Infeasible {
        /// DOF indices.
        dofs: Vec<usize>,
    },
    /// The solver did not reach its tolerances.
    Inaccurate(String),
    /// A muscle's bounds or inversion failed at this sample and was recovered (the
    /// [`Diagnostics::faults`] say how); the sample may also be infeasible.
    Fault {
        /// Muscle indices.
        muscles: Vec<usize>,
    },
}

/// Which stage of a muscle failed at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultStage {
    /// The dynamic bounds: the muscle was held at its previous force and states.
    Bounds,
    /// The inverse muscle model: the force was moved to its nearest bound.
    Inversion,
}

/// One muscle's failure at one sample, and how the solve recovered.
#[derive(Debug, Clone, PartialEq)]
pub struct Fault {
    /// Sample index.
    pub sample: usize,
    /// Sample time (s).
    pub time: f64,
    /// Muscle name.
    pub muscle: String,
    /// The stage that failed.
    pub stage: FaultStage,
    /// What failed, and the recovery.
    pub message: String,
}

/// Counters and figures of a solve (paper eq. 5: limb + muscle simulations + load-sharing solves).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Diagnostics {
    /// Inverse-dynamics evaluations of the skeleton (one pass over the samples).
    pub limb_evaluations: u64,
    /// CE/SE simulations over one sample interval, all muscles (bounds and searches).
    pub muscle_simulations: u64,
    /// Integration steps of those simulations (accepted and rejected).
    pub muscle_integration_steps: u64,
    /// Load-sharing programmes solved.
    pub load_sharing_solves: u64,
    /// Active-state searches (forces strictly inside their bounds).
    pub searches: u64,
    /// CE/SE simulations of all searches.
    pub search_iterations: u64,
    /// Most CE/SE simulations one search needed.
    pub max_search_iterations: usize,
    /// Interior-point iterations of clarabel, all samples.
    pub solver_iterations: u64,
    /// Load-sharing solves answered by the exact active-set fast path (no clarabel call).
    pub fast_path_solves: u64,
    /// [`super::BoundsPolicy::Needed`]: load-sharing rounds over all dynamic samples after the
    /// first (1 per sample where the first round's answer held; 0 with the Every policy).
    pub bound_rounds: u64,
    /// [`super::BoundsPolicy::Needed`]: samples that computed every bound after all (no
    /// settling in four rounds, or reserves needed).
    pub bound_fallbacks: u64,
    /// Samples whose torque needed reserves: (sample, time in s, DOF names).
    pub infeasible: Vec<(usize, f64, Vec<String>)>,
    /// Samples where the solver did not reach its tolerances.
    pub inaccurate: usize,
    /// Largest |torque residual| (N m) over the feasible samples without faults.
    pub max_residual: f64,
    /// Muscles' failures, sample by sample, with the recovery.
    pub faults: Vec<Fault>,
    /// Wall-clock time per stage of the solve.
    pub times: StageTimes,
    /// How the motion was smoothed before the solve, per DOF (name, report), when it was
    /// (`myoinverse solve --smooth`; a library caller that smooths sets it).
    pub smoothing: Vec<(String, crate::smoothing::SmoothingReport)>,
}

impl Diagnostics {
    /// Mean CE/SE simulations per active-state search.
    pub fn mean_search_iterations(&self) -> f64 {
        if self.searches == 0 {
            0.0
        } else {
            self.search_iterations as f64 / self.searches as f64
        }
    }
}

/// Everything an inverse solve found. Arrays are row-major by sample; NaN marks a value the
/// method cannot determine (the inputs of the last three samples, and so on).
#[derive(Debug, Clone)]
pub struct Solution {
    /// DOF names.
    pub dof_names: Vec<String>,
    /// Muscle names.
    pub muscle_names: Vec<String>,
    /// Sample times (s).
    pub time: Vec<f64>,
    /// Time at which `input` of each row estimates the continuous input (s): t_k + c DT, c
    /// from the first muscle's layout ([`StateLayout::input_time`]; 1.5 for the paper's muscle).
    pub input_time: Vec<f64>,
    /// Per muscle, c of its input time t_k + c DT (-); a muscle whose c differs from the
    /// first's has its inputs interpolated to `input_time` in [`Solution::inputs_table`].
    pub input_offsets: Vec<f64>,
    /// Status per sample.
    pub status: Vec<SampleStatus>,
    /// Net torque per sample and DOF, from inverse dynamics (N m).
    pub torque: Vec<f64>,
    /// Net torque minus the muscles' torque, per sample and DOF (N m): the reserve where infeasible.
    pub residual: Vec<f64>,
    /// Chosen force per sample and muscle (N).
    pub force: Vec<f64>,
    /// Dynamic lower bound (N).
    pub force_lb: Vec<f64>,
    /// Dynamic upper bound (N).
    pub force_ub: Vec<f64>,
    /// Discrete neural input u_k, held over [t_k, t_k+1] (-); in static mode the activation
    /// of the sample's force (written also as the `<muscle>.activation` column).
    pub input: Vec<f64>,
    /// The muscles' states by name, samples x muscles each (`excitation`, `active_state`, `lce`
    /// for the paper's muscle): `states.get("active_state")`.
    pub states: StateSeries,
    /// True for a static-mode solve (every state and input at its own sample, no lags).
    pub static_mode: bool,
    /// Names of the constraint elements' unknowns (`element.action`), if the model has any.
    pub constraint_names: Vec<String>,
    /// The unknowns per sample (N), samples x unknowns: contact normal forces, ligament
    /// tensions.
    pub constraint_force: Vec<f64>,
    /// Names of the constraint elements' cones (the element's name), if the model has any.
    pub cone_names: Vec<String>,
    /// Dimension of each cone.
    pub cone_dims: Vec<usize>,
    /// Each cone's `s = offset - matrix [F; lambda]` at the forces and unknowns of the solution
    /// (SOLUTION.csv: columns `<cone>.cone_s0`, `<cone>.cone_s1`, .. after the unknowns),
    /// samples x (sum of the dimensions), cones concatenated (units of the cone: N for a
    /// joint-reaction cone, whose s is (f.a, f.d1 / tan alpha1, f.d2 / tan alpha2)); inside a
    /// cone where `s_0 >= |(s_1, ..)|`.
    pub cone_values: Vec<f64>,
    /// CE/SE simulations of the active-state search per sample and muscle.
    pub search_iterations: Vec<u32>,
    /// Diagnostics of the solve.
    pub diagnostics: Diagnostics,
}

impl Solution {
    /// An empty solution of `layout.samples` rows (NaN where a row has not been recorded),
    /// the muscles' states as `states` (their layouts) say.
    pub(crate) fn with_layout(layout: &SolutionLayout, states: &[&StateLayout]) -> Self {
        let (s, n, m) = (layout.samples, layout.muscle_names.len(), layout.dof_names.len());
        let nan = vec![f64::NAN; s * n];
        Self {
            dof_names: layout.dof_names.clone(),
            muscle_names: layout.muscle_names.clone(),
            time: Vec::with_capacity(s),
            input_time: Vec::with_capacity(s),
            input_offsets: layout.input_offsets.clone(),
            status: Vec::with_capacity(s),
            torque: vec![0.0; s * m],
            residual: vec![0.0; s * m],
            force: nan.clone(),
            force_lb: nan.clone(),
            force_ub: nan.clone(),
            input: nan,
            states: StateSeries::new(states, s),
            static_mode: layout.static_mode,
            constraint_names: layout.constraint_names.clone(),
            constraint_force: vec![f64::NAN; s * layout.constraint_names.len()],
            cone_names: layout.cone_names.clone(),
            cone_dims: layout.cone_dims.clone(),
            cone_values: vec![f64::NAN; s * layout.cone_dims.iter().sum::<usize>()],
            search_iterations: vec![0; s * n],
            diagnostics: Diagnostics::default(),
        }
    }

    /// The layout of this solution's rows.
    pub fn layout(&self) -> SolutionLayout {
        SolutionLayout {
            dof_names: self.dof_names.clone(),
            muscle_names: self.muscle_names.clone(),
            state_names: (0..self.muscles())
                .map(|i| self.states.of_muscle(i).map(|(name, _)| name.to_string()).collect())
                .collect(),
            input_offsets: self.input_offsets.clone(),
            static_mode: self.static_mode,
            constraint_names: self.constraint_names.clone(),
            cone_names: self.cone_names.clone(),
            cone_dims: self.cone_dims.clone(),
            samples: self.samples(),
        }
    }

    /// Hands every row to `sink`, as the solve did: `begin`, the rows in order, `finish` with
    /// the diagnostics.
    pub fn replay(&self, sink: &mut dyn SolutionSink) -> crate::Result<()> {
        let layout = self.layout();
        sink.begin(&layout)?;
        let (n, m) = (self.muscles(), self.dof_names.len());
        let (u, c) = (self.constraint_names.len(), self.cone_dims.iter().sum::<usize>());
        let mut offsets = vec![0];
        for names in &layout.state_names {
            offsets.push(offsets[offsets.len() - 1] + names.len());
        }
        let mut states = vec![f64::NAN; offsets[n]];
        for j in 0..self.samples() {
            for i in 0..n {
                for (k, (_, values)) in self.states.of_muscle(i).enumerate() {
                    states[offsets[i] + k] = values[j * n + i];
                }
            }
            let row = SolutionRow {
                sample: j,
                time: self.time[j],
                input_time: self.input_time[j],
                status: &self.status[j],
                torque: &self.torque[j * m..(j + 1) * m],
                residual: &self.residual[j * m..(j + 1) * m],
                constraint_force: &self.constraint_force[j * u..(j + 1) * u],
                cone_values: &self.cone_values[j * c..(j + 1) * c],
                force: &self.force[j * n..(j + 1) * n],
                force_lb: &self.force_lb[j * n..(j + 1) * n],
                force_ub: &self.force_ub[j * n..(j + 1) * n],
                input: &self.input[j * n..(j + 1) * n],
                states: &states,
                state_offsets: &offsets,
                search_iterations: &self.search_iterations[j * n..(j + 1) * n],
            };
            sink.row(&row)?;
        }
        sink.finish(&self.diagnostics)
    }

    /// Number of samples.
    pub fn samples(&self) -> usize {
        self.time.len()
    }

    fn muscles(&self) -> usize {
        self.muscle_names.len()
    }

    /// Cone `c`'s s at sample j (see [`Solution::cone_values`]).
    pub fn cone(&self, j: usize, c: usize) -> &[f64] {
        let rows: usize = self.cone_dims.iter().sum();
        let start = j * rows + self.cone_dims[..c].iter().sum::<usize>();
        &self.cone_values[start..start + self.cone_dims[c]]
    }

    /// The samples x muscles matrix of state `name` (NaN where undetermined or where a muscle
    /// has no such state), e.g. `active_state`.
    pub fn state(&self, name: &str) -> Option<&[f64]> {
        self.states.get(name)
    }

    /// The sample's status as written in the `status` column: `ok`, `infeasible(dof+dof)`,
    /// `inaccurate(reason)`.
    pub fn status_text(&self, j: usize) -> String {
        super::sink::status_text(&self.status[j], &self.dof_names, &self.muscle_names)
    }

    /// Value of per-muscle array `values` at sample j for muscle i.
    pub fn at(&self, values: &[f64], j: usize, i: usize) -> f64 {
        values[j * self.muscles() + i]
    }

    /// The estimated inputs as an inputs table (`time` = input_time, one column per muscle),
    /// over the rows where every input is determined: what a forward simulation takes.
    pub fn inputs_table(&self) -> Table {
        let mut names = vec!["time".to_string()];
        names.extend(self.muscle_names.iter().cloned());
        let mut t = Table::with_names(&names);
        let (n, s) = (self.muscles(), self.samples());
        // each muscle's inputs at the first muscle's input times
        let columns: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let own: Vec<f64> = (0..s).map(|k| self.input[k * n + i]).collect();
                if self.input_offsets[i] == self.input_offsets[0] {
                    own
                } else {
                    let times = input_times(&self.time, self.input_offsets[i]);
                    self.input_time
                        .iter()
                        .map(|&at| interpolate(&times, &own, at))
                        .collect()
                }
            })
            .collect();
        for k in 0..s {
            let mut r = vec![self.input_time[k]];
            r.extend(columns.iter().map(|c| c[k]));
            if r.iter().all(|v| v.is_finite()) {
                t.push_row(&r);
            }
        }
        t
    }

    /// The solution as the SOLUTION.csv table (format in docs/file-formats.md).
    pub fn to_table(&self) -> Table {
        let mut table = TableSink::default();
        // (a table sink never fails)
        let _ = self.replay(&mut table);
        table.table
    }
}

/// The rows of a solve into the SOLUTION.csv table.
#[derive(Default)]
struct TableSink {
    table: Table,
    layout: Option<SolutionLayout>,
    values: Vec<f64>,
}

impl SolutionSink for TableSink {
    fn begin(&mut self, layout: &SolutionLayout) -> crate::Result<()> {
        self.table = Table::with_names(&layout.column_names());
        // `status` is the text column, second after `time`
        self.table.text[1] = Some(Vec::with_capacity(layout.samples));
        for c in &mut self.table.columns {
            c.reserve(layout.samples);
        }
        self.layout = Some(layout.clone());
        Ok(())
    }

    fn row(&mut self, row: &SolutionRow<'_>) -> crate::Result<()> {
        let Some(layout) = &self.layout else {
            return Err(crate::Error::invalid("a row before the layout"));
        };
        self.values.clear();
        layout.row_values(row, &mut self.values);
        let t = &mut self.table;
        t.columns[0].push(self.values[0]);
        t.columns[1].push(f64::NAN);
        for (c, &v) in t.columns[2..].iter_mut().zip(&self.values[1..]) {
            c.push(v);
        }
        if let Some(text) = &mut t.text[1] {
            text.push(layout.status_text(row.status));
        }
        Ok(())
    }
}

/// The rows of a solve into an in-memory [`Solution`]: what [`super::solve`] collects.
pub(crate) struct InMemory<'a> {
    states: Vec<&'a StateLayout>,
    pub solution: Option<Solution>,
}

impl<'a> InMemory<'a> {
    pub fn new(model: &'a Model) -> Self {
        Self {
            states: model.muscles.iter().map(|mu| mu.dynamics.layout()).collect(),
            solution: None,
        }
    }
}

impl SolutionSink for InMemory<'_> {
    fn begin(&mut self, layout: &SolutionLayout) -> crate::Result<()> {
        self.solution = Some(Solution::with_layout(layout, &self.states));
        Ok(())
    }

    fn row(&mut self, row: &SolutionRow<'_>) -> crate::Result<()> {
        let Some(s) = &mut self.solution else {
            return Err(crate::Error::invalid("a row before the layout"));
        };
        let (j, n, m) = (row.sample, s.muscle_names.len(), s.dof_names.len());
        let (u, c) = (s.constraint_names.len(), s.cone_dims.iter().sum::<usize>());
        s.time.push(row.time);
        s.input_time.push(row.input_time);
        s.status.push(row.status.clone());
        s.torque[j * m..(j + 1) * m].copy_from_slice(row.torque);
        s.residual[j * m..(j + 1) * m].copy_from_slice(row.residual);
        s.constraint_force[j * u..(j + 1) * u].copy_from_slice(row.constraint_force);
        s.cone_values[j * c..(j + 1) * c].copy_from_slice(row.cone_values);
        s.force[j * n..(j + 1) * n].copy_from_slice(row.force);
        s.force_lb[j * n..(j + 1) * n].copy_from_slice(row.force_lb);
        s.force_ub[j * n..(j + 1) * n].copy_from_slice(row.force_ub);
        s.input[j * n..(j + 1) * n].copy_from_slice(row.input);
        s.search_iterations[j * n..(j + 1) * n].copy_from_slice(row.search_iterations);
        for i in 0..n {
            s.states.set_all(j, i, row.states_of(i));
        }
        Ok(())
    }

    fn finish(&mut self, diagnostics: &Diagnostics) -> crate::Result<()> {
        if let Some(s) = &mut self.solution {
            s.diagnostics = diagnostics.clone();
        }
        Ok(())
    }
}

/// t_k + c DT_k per sample (s), DT_k the interval after t_k (before it at the last sample).
fn input_times(time: &[f64], c: f64) -> Vec<f64> {
    (0..time.len())
        .map(|k| super::recorder::input_time(time, k, c))
        .collect()
}

/// Linear interpolation of (times, values) at `at`; NaN outside, or next to a NaN value.
fn interpolate(times: &[f64], values: &[f64], at: f64) -> f64 {
    let k = times.partition_point(|&t| t <= at);
    if k == 0 || k == times.len() {
        return f64::NAN;
    }
    let w = (at - times[k - 1]) / (times[k] - times[k - 1]);
    values[k - 1] + w * (values[k] - values[k - 1])
}

impl fmt::Display for Solution {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = self.samples();
        let summary = Summary {
            diagnostics: &self.diagnostics,
            samples: s,
            first: self.time.first().copied().unwrap_or(f64::NAN),
            last: self.time.last().copied().unwrap_or(f64::NAN),
        };
        summary.fmt(f)
    }
}
