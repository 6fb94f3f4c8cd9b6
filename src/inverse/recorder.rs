//! The bookkeeping of a solve: each sample's forces, bounds, residual, status, states and
//! inputs into a ring of the rows not yet finished, the diagnostics alongside, and each row to
//! the [`SolutionSink`] once its last state is known. Its memory is the ring (the largest lag
//! of a muscle's layout plus one rows), not the motion.

use super::{Diagnostics, Fault, FaultStage, SampleStatus, SolutionLayout, SolutionRow, SolutionSink, StageTimes};
use crate::load_sharing::MomentArms;
use crate::muscle::{MuscleWork, StateLayout};
use crate::{Model, Result};

/// The rows of a solve between their first and last value.
pub(crate) struct Recorder {
    pub layout: SolutionLayout,
    pub diagnostics: Diagnostics,
    /// Rows in the ring: sample j in slot j % ring.
    ring: usize,
    /// Samples after which a row is finished.
    lag: usize,
    /// The time of the sample in each slot (s).
    times: Vec<f64>,
    /// Samples recorded so far.
    recorded: usize,
    offsets: Vec<usize>,
    status: Vec<SampleStatus>,
    torque: Vec<f64>,
    residual: Vec<f64>,
    constraint_force: Vec<f64>,
    cone_values: Vec<f64>,
    force: Vec<f64>,
    force_lb: Vec<f64>,
    force_ub: Vec<f64>,
    input: Vec<f64>,
    states: Vec<f64>,
    search_iterations: Vec<u32>,
}

impl Recorder {
    pub fn new(model: &Model, samples: usize, static_mode: bool) -> Self {
        let layouts: Vec<&StateLayout> = model.muscles.iter().map(|mu| mu.dynamics.layout()).collect();
        // in static mode each input belongs to its own sample
        let input_offsets = layouts
            .iter()
            .map(|l| if static_mode { 0.0 } else { l.input_time })
            .collect();
        // (at least one: a row's input time needs the next sample's time)
        let lag = if static_mode {
            1
        } else {
            layouts.iter().map(|l| l.max_lag()).max().unwrap_or(0).max(1)
        };
        let mut offsets = vec![0];
        for l in &layouts {
            offsets.push(offsets[offsets.len() - 1] + l.states.len());
        }
        let layout = SolutionLayout {
            dof_names: model.dof_names().to_vec(),
            muscle_names: model.muscle_names(),
            state_names: layouts
                .iter()
                .map(|l| l.states.iter().map(|s| s.name.to_string()).collect())
                .collect(),
            input_offsets,
            static_mode,
            constraint_names: Vec::new(),
            cone_names: Vec::new(),
            cone_dims: Vec::new(),
            samples,
        };
        let (ring, n, m) = (lag + 1, model.muscles.len(), model.dof_names().len());
        let nan = vec![f64::NAN; ring * n];
        Self {
            layout,
            diagnostics: Diagnostics::default(),
            ring,
            lag,
            times: vec![f64::NAN; ring],
            recorded: 0,
            status: vec![SampleStatus::Ok; ring],
            torque: vec![0.0; ring * m],
            residual: vec![0.0; ring * m],
            constraint_force: Vec::new(),
            cone_values: Vec::new(),
            force: nan.clone(),
            force_lb: nan.clone(),
            force_ub: nan.clone(),
            input: nan,
            states: vec![f64::NAN; ring * offsets[n]],
            offsets,
            search_iterations: vec![0; ring * n],
        }
    }

    /// Columns for the constraint elements' unknowns.
    pub fn add_constraints(&mut self, names: Vec<String>) {
        self.constraint_force = vec![f64::NAN; self.ring * names.len()];
        self.layout.constraint_names = names;
    }

    /// Columns for the constraint elements' cones.
    pub fn add_cones(&mut self, names: Vec<String>, dims: Vec<usize>) {
        self.cone_values = vec![f64::NAN; self.ring * dims.iter().sum::<usize>()];
        self.layout.cone_names = names;
        self.layout.cone_dims = dims;
    }

    fn muscles(&self) -> usize {
        self.layout.muscle_names.len()
    }

    fn dofs(&self) -> usize {
        self.layout.dof_names.len()
    }

    fn cone_rows(&self) -> usize {
        self.layout.cone_dims.iter().sum()
    }

    /// Sample j's forces and bounds, its residual `torque - (R F + others)` and its status.
    #[allow(clippy::too_many_arguments)]
    pub fn record_sharing(
        &mut self,
        j: usize,
        time: f64,
        status: SampleStatus,
        torque: &[f64],
        forces: &[f64],
        lower: &[f64],
        upper: &[f64],
        arms: &MomentArms,
        others: Option<&[f64]>,
        iterations: u32,
    ) {
        let (n, m, slot) = (self.muscles(), self.dofs(), j % self.ring);
        self.force[slot * n..(slot + 1) * n].copy_from_slice(forces);
        self.force_lb[slot * n..(slot + 1) * n].copy_from_slice(lower);
        self.force_ub[slot * n..(slot + 1) * n].copy_from_slice(upper);
        self.torque[slot * m..(slot + 1) * m].copy_from_slice(torque);
        // the muscles' torque goes straight into the residual row: no buffer per sample
        let residual = &mut self.residual[slot * m..(slot + 1) * m];
        arms.torque(forces, residual);
        if let Some(others) = others {
            for k in 0..m {
                residual[k] += others[k];
            }
        }
        for k in 0..m {
            residual[k] = torque[k] - residual[k];
        }
        let d = &mut self.diagnostics;
        d.solver_iterations += iterations as u64;
        match &status {
            SampleStatus::Ok => {
                let worst = residual.iter().fold(0.0f64, |a, r| a.max(r.abs()));
                d.max_residual = d.max_residual.max(worst);
            }
            SampleStatus::Infeasible { dofs } => {
                let names = dofs.iter().map(|&k| self.layout.dof_names[k].clone()).collect();
                d.infeasible.push((j, time, names));
            }
            SampleStatus::Inaccurate(_) => d.inaccurate += 1,
            SampleStatus::Fault { .. } => {}
        }
        self.status[slot] = status;
    }

    /// The unknowns of sample j (N).
    pub fn record_constraints(&mut self, j: usize, unknowns: &[f64]) {
        let (u, slot) = (self.layout.constraint_names.len(), j % self.ring);
        self.constraint_force[slot * u..(slot + 1) * u].copy_from_slice(unknowns);
    }

    /// The cones' s at sample j for the variables `x` = [F; lambda] (N).
    pub fn record_cones(&mut self, j: usize, cones: &[crate::constraint::ConeSample], x: &[f64]) {
        let (rows, slot) = (self.cone_rows(), j % self.ring);
        let out = &mut self.cone_values[slot * rows..(slot + 1) * rows];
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

    /// Counts an infeasible sample whose status says something else first (a fault).
    pub fn note_infeasible(&mut self, j: usize, time: f64, dofs: &[usize]) {
        let names = dofs.iter().map(|&k| self.layout.dof_names[k].clone()).collect();
        self.diagnostics.infeasible.push((j, time, names));
    }

    /// Muscle i's states after sample j (`next`, its layout's order), each written at its own
    /// lag (state s at row j - lag_s), and the input at row j - input lag.
    pub fn record_states(
        &mut self,
        j: usize,
        i: usize,
        layout: &StateLayout,
        next: &[f64],
        input: f64,
        iterations: usize,
    ) {
        let (n, ring) = (self.muscles(), self.ring);
        let slot = j % ring;
        self.search_iterations[slot * n + i] = iterations as u32;
        let states = |row: usize| self.offsets[n] * (row % ring) + self.offsets[i];
        if self.layout.static_mode {
            let at = states(j);
            self.states[at..at + next.len()].copy_from_slice(next);
            self.input[slot * n + i] = input;
            return;
        }
        for (s, info) in layout.states.iter().enumerate() {
            if let Some(row) = j.checked_sub(info.lag) {
                let at = states(row);
                self.states[at + s] = next[s];
            }
        }
        if j > 0 {
            if let Some(row) = j.checked_sub(layout.input_lag) {
                self.input[(row % ring) * n + i] = input;
            }
        }
    }

    pub fn record_fault(&mut self, j: usize, time: f64, muscle: &str, stage: FaultStage, message: String) {
        self.diagnostics.faults.push(Fault {
            sample: j,
            time,
            muscle: muscle.to_string(),
            stage,
            message,
        });
    }

    /// Sample j, at `time` (s), is recorded: the row it finished (j - the largest lag), if any,
    /// to `sink`.
    pub fn sample_done(&mut self, j: usize, time: f64, sink: &mut dyn SolutionSink) -> Result<()> {
        self.times[j % self.ring] = time;
        self.recorded = j + 1;
        match j.checked_sub(self.lag) {
            Some(row) => self.emit(row, sink),
            None => Ok(()),
        }
    }

    /// After the last sample: the rows still open, in order, to `sink`.
    pub fn flush(&mut self, sink: &mut dyn SolutionSink) -> Result<()> {
        let s = self.recorded;
        for row in s.saturating_sub(self.lag)..s {
            self.emit(row, sink)?;
        }
        Ok(())
    }

    /// Row r to `sink`, then its slot cleared for row r + ring.
    fn emit(&mut self, r: usize, sink: &mut dyn SolutionSink) -> Result<()> {
        let (n, m, slot) = (self.muscles(), self.dofs(), r % self.ring);
        let (u, c, states) = (self.layout.constraint_names.len(), self.cone_rows(), self.offsets[n]);
        let muscles = slot * n..(slot + 1) * n;
        let dofs = slot * m..(slot + 1) * m;
        // t_r + c DT_r, DT_r the interval after t_r (before it at the last sample), as
        // `input_time` computes it over a whole motion
        let at = |k: usize| self.times[k % self.ring];
        let offset = self.layout.input_offsets.first().copied().unwrap_or(0.0);
        let dt = if r + 1 < self.recorded {
            at(r + 1) - at(r)
        } else {
            at(r) - at(r - 1)
        };
        let row = SolutionRow {
            sample: r,
            time: at(r),
            input_time: at(r) + offset * dt,
            status: &self.status[slot],
            torque: &self.torque[dofs.clone()],
            residual: &self.residual[dofs],
            constraint_force: &self.constraint_force[slot * u..(slot + 1) * u],
            cone_values: &self.cone_values[slot * c..(slot + 1) * c],
            force: &self.force[muscles.clone()],
            force_lb: &self.force_lb[muscles.clone()],
            force_ub: &self.force_ub[muscles.clone()],
            input: &self.input[muscles.clone()],
            states: &self.states[slot * states..(slot + 1) * states],
            state_offsets: &self.offsets,
            search_iterations: &self.search_iterations[muscles.clone()],
        };
        let sent = sink.row(&row);
        for v in [&mut self.force, &mut self.force_lb, &mut self.force_ub, &mut self.input] {
            v[muscles.clone()].fill(f64::NAN);
        }
        self.states[slot * states..(slot + 1) * states].fill(f64::NAN);
        self.constraint_force[slot * u..(slot + 1) * u].fill(f64::NAN);
        self.cone_values[slot * c..(slot + 1) * c].fill(f64::NAN);
        self.search_iterations[muscles].fill(0);
        self.status[slot] = SampleStatus::Ok;
        sent
    }
}

impl Recorder {
    /// The solve's counters into the diagnostics: the muscles' (from their work memory), the
    /// load sharing's solves, the stage times and the skeleton's evaluations.
    pub fn finish(&mut self, works: &[MuscleWork], solves: u64, times: StageTimes, limb_evaluations: u64) {
        let d = &mut self.diagnostics;
        d.limb_evaluations = limb_evaluations;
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
}

/// t_k + c DT_k (s), DT_k the interval after t_k (before it at the last sample).
pub(crate) fn input_time(time: &[f64], k: usize, c: f64) -> f64 {
    let s = time.len();
    let dt = if k + 1 < s {
        time[k + 1] - time[k]
    } else {
        time[k] - time[k - 1]
    };
    time[k] + c * dt
}
