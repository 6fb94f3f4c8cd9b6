//! The result of an inverse solve: per sample and muscle, forces with their bounds, states and
//! inputs; per sample and DOF, torques and residuals; and the diagnostics of the solve.

use std::fmt;

use super::{GeometryPass, StageTimes};
use crate::io::Table;
use crate::load_sharing::MomentArms;
use crate::muscle::{MuscleWork, StateLayout, StateSeries};
use crate::{Model, Motion};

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
    pub(crate) fn new(model: &Model, motion: &Motion, geometry: &GeometryPass, static_mode: bool) -> Self {
        let (s, n, m) = (motion.samples(), model.muscles.len(), model.dof_names().len());
        // in static mode each input belongs to its own sample
        let input_offsets: Vec<f64> = model
            .muscles
            .iter()
            .map(|mu| {
                if static_mode {
                    0.0
                } else {
                    mu.dynamics.layout().input_time
                }
            })
            .collect();
        let input_time = input_times(&motion.time, input_offsets[0]);
        let nan = vec![f64::NAN; s * n];
        Self {
            dof_names: model.dof_names().to_vec(),
            muscle_names: model.muscle_names(),
            time: motion.time.clone(),
            input_time,
            input_offsets,
            status: vec![SampleStatus::Ok; s],
            torque: geometry.torques.clone(),
            residual: vec![0.0; s * m],
            force: nan.clone(),
            force_lb: nan.clone(),
            force_ub: nan.clone(),
            input: nan,
            states: StateSeries::new(
                &model.muscles.iter().map(|mu| mu.dynamics.layout()).collect::<Vec<_>>(),
                s,
            ),
            static_mode,
            constraint_names: Vec::new(),
            constraint_force: Vec::new(),
            cone_names: Vec::new(),
            cone_dims: Vec::new(),
            cone_values: Vec::new(),
            search_iterations: vec![0; s * n],
            diagnostics: Diagnostics {
                limb_evaluations: geometry.limb_evaluations,
                ..Default::default()
            },
        }
    }

    /// Number of samples.
    pub fn samples(&self) -> usize {
        self.time.len()
    }

    fn muscles(&self) -> usize {
        self.muscle_names.len()
    }

    #[allow(clippy::too_many_arguments)]
    pub(crate) fn record_sharing(
        &mut self,
        j: usize,
        status: SampleStatus,
        forces: &[f64],
        lower: &[f64],
        upper: &[f64],
        arms: &MomentArms,
        others: Option<&[f64]>,
        iterations: u32,
    ) {
        let (n, m) = (self.muscles(), self.dof_names.len());
        self.force[j * n..(j + 1) * n].copy_from_slice(forces);
        self.force_lb[j * n..(j + 1) * n].copy_from_slice(lower);
        self.force_ub[j * n..(j + 1) * n].copy_from_slice(upper);
        // the muscles' torque goes straight into the residual row: no buffer per sample
        let residual = &mut self.residual[j * m..(j + 1) * m];
        arms.torque(forces, residual);
        if let Some(others) = others {
            for k in 0..m {
                residual[k] += others[k];
            }
        }
        for k in 0..m {
            residual[k] = self.torque[j * m + k] - residual[k];
        }
        self.diagnostics.solver_iterations += iterations as u64;
        match &status {
            SampleStatus::Ok => {
                let worst = self.residual[j * m..(j + 1) * m]
                    .iter()
                    .fold(0.0f64, |a, r| a.max(r.abs()));
                self.diagnostics.max_residual = self.diagnostics.max_residual.max(worst);
            }
            SampleStatus::Infeasible { dofs } => {
                let names = dofs.iter().map(|&k| self.dof_names[k].clone()).collect();
                self.diagnostics.infeasible.push((j, self.time[j], names));
            }
            SampleStatus::Inaccurate(_) => self.diagnostics.inaccurate += 1,
            SampleStatus::Fault { .. } => {}
        }
        self.status[j] = status;
    }

    /// Columns for the constraint elements' unknowns.
    pub(crate) fn add_constraints(&mut self, names: Vec<String>) {
        self.constraint_force = vec![f64::NAN; self.samples() * names.len()];
        self.constraint_names = names;
    }

    /// Columns for the constraint elements' cones.
    pub(crate) fn add_cones(&mut self, names: Vec<String>, dims: Vec<usize>) {
        self.cone_values = vec![f64::NAN; self.samples() * dims.iter().sum::<usize>()];
        self.cone_names = names;
        self.cone_dims = dims;
    }

    /// The unknowns of sample j (N).
    pub(crate) fn record_constraints(&mut self, j: usize, unknowns: &[f64]) {
        let u = self.constraint_names.len();
        self.constraint_force[j * u..(j + 1) * u].copy_from_slice(unknowns);
    }

    /// The cones' s at sample j for the variables `x` = [F; lambda] (N).
    pub(crate) fn record_cones(&mut self, j: usize, cones: &[crate::constraint::ConeSample], x: &[f64]) {
        let rows: usize = self.cone_dims.iter().sum();
        let out = &mut self.cone_values[j * rows..(j + 1) * rows];
        let mut at = 0;
        for cone in cones {
            let nv = x.len();
            for r in 0..cone.dim {
                let row = &cone.matrix[r * nv..(r + 1) * nv];
                out[at] = cone.offset[r] - row.iter().zip(x).map(|(a, v)| a * v).sum::<f64>();
                at += 1;
            }
        }
    }

    /// Cone `c`'s s at sample j (see [`Solution::cone_values`]).
    pub fn cone(&self, j: usize, c: usize) -> &[f64] {
        let rows: usize = self.cone_dims.iter().sum();
        let start = j * rows + self.cone_dims[..c].iter().sum::<usize>();
        &self.cone_values[start..start + self.cone_dims[c]]
    }

    /// Counts an infeasible sample whose status says something else first (a fault).
    pub(crate) fn note_infeasible(&mut self, j: usize, dofs: &[usize]) {
        let names = dofs.iter().map(|&k| self.dof_names[k].clone()).collect();
        self.diagnostics.infeasible.push((j, self.time[j], names));
    }

    /// Muscle i's states after sample j (`next`, its layout's order), each written at its own
    /// lag (state s at row j - lag_s), and the input at row j - input lag.
    pub(crate) fn record_states(
        &mut self,
        j: usize,
        i: usize,
        layout: &StateLayout,
        next: &[f64],
        input: f64,
        iterations: usize,
    ) {
        let n = self.muscles();
        if self.static_mode {
            self.states.set_all(j, i, next);
            self.input[j * n + i] = input;
            self.search_iterations[j * n + i] = iterations as u32;
            return;
        }
        for (s, info) in layout.states.iter().enumerate() {
            if let Some(row) = j.checked_sub(info.lag) {
                self.states.set(row, i, s, next[s]);
            }
        }
        if j > 0 {
            if let Some(row) = j.checked_sub(layout.input_lag) {
                self.input[row * n + i] = input;
            }
        }
        self.search_iterations[j * n + i] = iterations as u32;
    }

    pub(crate) fn record_fault(&mut self, j: usize, muscle: &str, stage: FaultStage, message: String) {
        self.diagnostics.faults.push(Fault {
            sample: j,
            time: self.time[j],
            muscle: muscle.to_string(),
            stage,
            message,
        });
    }

    pub(crate) fn finish(&mut self, works: &[MuscleWork], solves: u64, times: StageTimes) {
        let d = &mut self.diagnostics;
        d.load_sharing_solves = solves;
        d.times = times;
        for w in works {
            let c = &w.counters;
            d.muscle_simulations += c.simulations;
            d.muscle_integration_steps += c.integration_steps;
            d.searches += c.searches;
            d.search_iterations += c.search_iterations;
            d.max_search_iterations = d.max_search_iterations.max(c.max_search_iterations);
        }
    }

    /// The samples x muscles matrix of state `name` (NaN where undetermined or where a muscle
    /// has no such state), e.g. `active_state`.
    pub fn state(&self, name: &str) -> Option<&[f64]> {
        self.states.get(name)
    }

    /// The sample's status as written in the `status` column: `ok`, `infeasible(dof+dof)`,
    /// `inaccurate(reason)`.
    pub fn status_text(&self, j: usize) -> String {
        match &self.status[j] {
            SampleStatus::Ok => "ok".into(),
            SampleStatus::Infeasible { dofs } => {
                let names: Vec<&str> = dofs.iter().map(|&k| self.dof_names[k].as_str()).collect();
                format!("infeasible({})", names.join("+"))
            }
            SampleStatus::Inaccurate(why) => format!("inaccurate({why})"),
            SampleStatus::Fault { muscles } => {
                let names: Vec<&str> = muscles.iter().map(|&i| self.muscle_names[i].as_str()).collect();
                format!("fault({})", names.join("+"))
            }
        }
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
        let mut names = vec!["time".to_string(), "input_time".to_string()];
        for d in &self.dof_names {
            names.extend([format!("{d}.torque"), format!("{d}.residual")]);
        }
        names.extend(self.constraint_names.iter().map(|c| format!("{c}.force")));
        for (c, &dim) in self.cone_names.iter().zip(&self.cone_dims) {
            names.extend((0..dim).map(|r| format!("{c}.cone_s{r}")));
        }
        let fields = ["force", "force_lb", "force_ub", "input"];
        // static mode: each muscle's activation (its input) beside its force, and a state of
        // that name (the same number) not written twice
        let own_state = |state: &str| !(self.static_mode && state == "activation");
        for (i, mu) in self.muscle_names.iter().enumerate() {
            names.push(format!("{mu}.force"));
            if self.static_mode {
                names.push(format!("{mu}.activation"));
            }
            names.extend(fields[1..].iter().map(|f| format!("{mu}.{f}")));
            names.extend(
                self.states
                    .of_muscle(i)
                    .filter(|(state, _)| own_state(state))
                    .map(|(state, _)| format!("{mu}.{state}")),
            );
        }
        let mut t = Table::with_names(&names);
        let (n, m) = (self.muscles(), self.dof_names.len());
        for j in 0..self.samples() {
            let mut row = vec![self.time[j], self.input_time[j]];
            for k in 0..m {
                row.extend([self.torque[j * m + k], self.residual[j * m + k]]);
            }
            let u = self.constraint_names.len();
            row.extend_from_slice(&self.constraint_force[j * u..(j + 1) * u]);
            let rows: usize = self.cone_dims.iter().sum();
            row.extend_from_slice(&self.cone_values[j * rows..(j + 1) * rows]);
            for i in 0..n {
                let ix = j * n + i;
                row.push(self.force[ix]);
                if self.static_mode {
                    row.push(self.input[ix]);
                }
                row.extend([self.force_lb[ix], self.force_ub[ix], self.input[ix]]);
                row.extend(
                    self.states
                        .of_muscle(i)
                        .filter(|(state, _)| own_state(state))
                        .map(|(_, values)| values[ix]),
                );
            }
            t.push_row(&row);
        }
        // `status` goes second, after `time`
        let status: Vec<String> = (0..self.samples()).map(|j| self.status_text(j)).collect();
        t.push_text_column("status", status);
        let last = t.names.len() - 1;
        move_to(&mut t.names, last, 1);
        move_to(&mut t.columns, last, 1);
        move_to(&mut t.text, last, 1);
        t
    }
}

/// t_k + c DT_k per sample (s), DT_k the interval after t_k (before it at the last sample).
fn input_times(time: &[f64], c: f64) -> Vec<f64> {
    let s = time.len();
    (0..s)
        .map(|k| {
            let dt = if k + 1 < s {
                time[k + 1] - time[k]
            } else {
                time[k] - time[k - 1]
            };
            time[k] + c * dt
        })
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

fn move_to<T>(v: &mut Vec<T>, from: usize, to: usize) {
    let item = v.remove(from);
    v.insert(to, item);
}

impl fmt::Display for Solution {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d = &self.diagnostics;
        let s = self.samples();
        let dt = if s > 1 {
            (self.time[s - 1] - self.time[0]) / (s - 1) as f64
        } else {
            0.0
        };
        writeln!(
            f,
            "samples            {s} at DT = {:.4} s ({:.3} .. {:.3} s)",
            dt,
            self.time[0],
            self.time[s - 1]
        )?;
        writeln!(f, "max |residual|     {:.2e} N m on feasible samples", d.max_residual)?;
        if d.infeasible.is_empty() {
            writeln!(f, "infeasible         none")?;
        } else {
            let first: Vec<String> = d
                .infeasible
                .iter()
                .take(5)
                .map(|(j, t, dofs)| format!("#{j} t={t:.3}s ({})", dofs.join("+")))
                .collect();
            writeln!(
                f,
                "INFEASIBLE         {} sample(s) needed reserve torques: {}{}",
                d.infeasible.len(),
                first.join(", "),
                if d.infeasible.len() > 5 { ", ..." } else { "" }
            )?;
        }
        for (dof, report) in &d.smoothing {
            writeln!(f, "smoothed           {dof}: {report}")?;
        }
        if d.faults.is_empty() {
            writeln!(f, "faults             none")?;
        } else {
            let first: Vec<String> = d
                .faults
                .iter()
                .take(3)
                .map(|x| {
                    format!(
                        "#{} t={:.3}s {} ({:?}: {})",
                        x.sample, x.time, x.muscle, x.stage, x.message
                    )
                })
                .collect();
            writeln!(
                f,
                "FAULTS             {} muscle-sample(s) recovered: {}{}",
                d.faults.len(),
                first.join("; "),
                if d.faults.len() > 3 { "; ..." } else { "" }
            )?;
        }
        if d.inaccurate > 0 {
            writeln!(
                f,
                "INACCURATE         {} sample(s): the QP solver did not reach its tolerances",
                d.inaccurate
            )?;
        }
        writeln!(
            f,
            "active-state search {:.2} CE/SE simulations per search on average, {} at most ({} searches)",
            d.mean_search_iterations(),
            d.max_search_iterations,
            d.searches
        )?;
        write!(
            f,
            "cost               {} limb evaluations, {} CE/SE simulations, {} load-sharing solves ({} by the \
             exact active-set path, {} by clarabel)",
            d.limb_evaluations,
            d.muscle_simulations,
            d.load_sharing_solves,
            d.fast_path_solves,
            d.load_sharing_solves - d.fast_path_solves
        )
    }
}
