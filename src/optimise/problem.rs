//! The dynamic-optimisation problem as least squares: nodal neural inputs in, the criterion's
//! residuals out (the inputs themselves and the weighted position errors of a forward
//! simulation).

use std::sync::atomic::{AtomicU64, Ordering};

use super::least_squares::LeastSquares;
use crate::forward::{simulate, Inputs, Simulation, SimulationOptions};
use crate::integrate::Tolerances;
use crate::{Error, Model, Result};

/// Neural inputs parameterised by their values at nodal times: linear between the nodes, and
/// ramping linearly to zero over one node spacing before the first node and after the last
/// (hat functions), zero outside. Parameter `k * muscles + i` is muscle i's input (-) at
/// node k, the order of [`Inputs::values`].
#[derive(Debug, Clone, PartialEq)]
pub struct NodalInputs {
    /// Muscle names, in the model's order.
    pub muscle_names: Vec<String>,
    /// Nodal times (s), strictly increasing, at least two.
    pub nodes: Vec<f64>,
}

impl NodalInputs {
    /// Nodes at `times` (s) for `muscle_names`.
    pub fn new(muscle_names: Vec<String>, times: Vec<f64>) -> Result<Self> {
        if times.len() < 2 {
            return Err(Error::invalid(format!(
                "the inputs need at least two nodes, got {}",
                times.len()
            )));
        }
        if times.iter().any(|t| !t.is_finite()) {
            return Err(Error::invalid("a nodal time is not finite"));
        }
        if let Some(k) = times.windows(2).position(|w| !(w[1] > w[0])) {
            return Err(Error::invalid(format!(
                "the nodal times are not strictly increasing at node {}",
                k + 1
            )));
        }
        if muscle_names.is_empty() {
            return Err(Error::invalid("the model has no muscle to drive"));
        }
        Ok(Self {
            muscle_names,
            nodes: times,
        })
    }

    /// Nodes `first, first + step, ...` up to `last` (s; `last` included within 1e-9 step).
    pub fn uniform(muscle_names: Vec<String>, first: f64, last: f64, step: f64) -> Result<Self> {
        if !(step > 0.0 && step.is_finite() && first.is_finite() && last > first) {
            return Err(Error::invalid(format!(
                "nodes {first}:{last}:{step}: need first < last and a positive step"
            )));
        }
        let count = ((last - first) / step + 1e-9).floor() as usize + 1;
        Self::new(muscle_names, (0..count).map(|k| first + k as f64 * step).collect())
    }

    /// Number of parameters: nodes x muscles.
    pub fn parameters(&self) -> usize {
        self.nodes.len() * self.muscle_names.len()
    }

    /// Where the inputs start to rise from zero (s): one spacing before the first node.
    pub fn ramp_start(&self) -> f64 {
        2.0 * self.nodes[0] - self.nodes[1]
    }

    /// Where the inputs are back at zero (s): one spacing after the last node.
    pub fn ramp_end(&self) -> f64 {
        let k = self.nodes.len() - 1;
        2.0 * self.nodes[k] - self.nodes[k - 1]
    }

    /// The inputs of parameters `p` (dim [`NodalInputs::parameters`]), with zero rows at
    /// the ramp ends and, when they lie outside them, at `start` and `end` (s).
    pub fn inputs(&self, p: &[f64], start: f64, end: f64) -> Inputs {
        let n = self.muscle_names.len();
        let mut time = Vec::with_capacity(self.nodes.len() + 4);
        let mut values = Vec::with_capacity((self.nodes.len() + 4) * n);
        let zero_row = |t: f64, time: &mut Vec<f64>, values: &mut Vec<f64>| {
            time.push(t);
            values.extend(std::iter::repeat_n(0.0, n));
        };
        if start < self.ramp_start() {
            zero_row(start, &mut time, &mut values);
        }
        zero_row(self.ramp_start(), &mut time, &mut values);
        time.extend_from_slice(&self.nodes);
        values.extend_from_slice(p);
        zero_row(self.ramp_end(), &mut time, &mut values);
        if end > self.ramp_end() {
            zero_row(end, &mut time, &mut values);
        }
        Inputs {
            muscle_names: self.muscle_names.clone(),
            time,
            values,
        }
    }
}

/// The least-squares form of the criterion `sum u_k^2 + weight * sum (q(t_j) - target)^2`:
/// residuals `[p ; sqrt(weight) (q(t_j) - target) per error time and tracked DOF]`, q from a
/// forward simulation of the whole model from rest at t = `start`. Counts its simulations.
#[derive(Debug)]
pub struct Tracking<'a> {
    model: &'a Model,
    nodal: NodalInputs,
    targets: Vec<(usize, f64)>,
    sqrt_weight: f64,
    options: SimulationOptions,
    first_error_sample: usize,
    error_samples: usize,
    lower: Vec<f64>,
    upper: Vec<f64>,
    simulations: AtomicU64,
    rhs_evaluations: AtomicU64,
}

impl<'a> Tracking<'a> {
    /// The problem for `model`, driven through `nodal`, with `targets` (DOF index, target in
    /// rad or m), errors every `interval` s over [`from`, `to`] weighted by `weight`
    /// (1/rad^2 or 1/m^2), simulated from rest at q = 0 with `tolerances`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: &'a Model,
        nodal: NodalInputs,
        targets: Vec<(usize, f64)>,
        from: f64,
        to: f64,
        interval: f64,
        weight: f64,
        tolerances: Tolerances,
    ) -> Result<Self> {
        let m = model.dof_names().len();
        if nodal.muscle_names != model.muscle_names() {
            return Err(Error::invalid("the nodal inputs' muscles are not the model's"));
        }
        if targets.is_empty() {
            return Err(Error::invalid("give a target for at least one DOF"));
        }
        if let Some(&(k, v)) = targets.iter().find(|(k, v)| *k >= m || !v.is_finite()) {
            return Err(Error::invalid(format!(
                "target {v} for DOF {k}: the model has {m} DOF(s) and targets must be finite"
            )));
        }
        if !(interval > 0.0 && interval.is_finite()) {
            return Err(Error::invalid(format!(
                "the error interval must be > 0 s, got {interval}"
            )));
        }
        if !(from >= 0.0 && to >= from && to.is_finite()) {
            return Err(Error::invalid(format!(
                "the error window [{from}, {to}] s must satisfy 0 <= from <= to"
            )));
        }
        if !(weight >= 0.0 && weight.is_finite()) {
            return Err(Error::invalid(format!("the weight must be >= 0, got {weight}")));
        }
        // simulate on the grid of the error times, starting at or before t = 0 + (from mod interval)
        let start = from - interval * (from / interval + 1e-9).floor();
        if start > nodal.ramp_start() {
            return Err(Error::invalid(format!(
                "the inputs start rising at {:.4} s, before the simulation can start from rest at {start:.4} s",
                nodal.ramp_start()
            )));
        }
        let mut options = SimulationOptions::new(m, interval, to - start);
        options.start = start;
        options.tolerances = tolerances;
        let first_error_sample = ((from - start) / interval + 0.5).floor() as usize;
        let samples = ((to - start) / interval + 1e-9).floor() as usize + 1;
        let p = nodal.parameters();
        Ok(Self {
            model,
            nodal,
            targets,
            sqrt_weight: weight.sqrt(),
            options,
            first_error_sample,
            error_samples: samples - first_error_sample,
            lower: vec![0.0; p],
            upper: vec![1.0; p],
            simulations: AtomicU64::new(0),
            rhs_evaluations: AtomicU64::new(0),
        })
    }

    /// The nodal parameterisation.
    pub fn nodal(&self) -> &NodalInputs {
        &self.nodal
    }

    /// The simulation's options (start, sample interval = error interval, duration).
    pub fn simulation_options(&self) -> &SimulationOptions {
        &self.options
    }

    /// The inputs of parameters `p` over the simulated span.
    pub fn inputs(&self, p: &[f64]) -> Inputs {
        let end = self.options.start + self.options.duration;
        self.nodal.inputs(p, self.options.start, end.max(self.nodal.ramp_end()))
    }

    /// Forward-simulates parameters `p` (counted).
    pub fn simulate(&self, p: &[f64]) -> Result<Simulation> {
        let sim = simulate(self.model, &self.inputs(p), &self.options)?;
        self.simulations.fetch_add(1, Ordering::Relaxed);
        self.rhs_evaluations.fetch_add(sim.evaluations, Ordering::Relaxed);
        Ok(sim)
    }

    /// Largest |q(t_j) - target| (rad or m) over the error times, from residuals `r`.
    pub fn max_position_error(&self, r: &[f64]) -> f64 {
        if self.sqrt_weight == 0.0 {
            return f64::NAN;
        }
        r[self.nodal.parameters()..].iter().fold(0.0f64, |a, v| a.max(v.abs())) / self.sqrt_weight
    }

    /// The two parts of the cost from residuals `r`: (sum of squared inputs, weighted
    /// squared position error).
    pub fn cost_parts(&self, r: &[f64]) -> (f64, f64) {
        let p = self.nodal.parameters();
        (r[..p].iter().map(|v| v * v).sum(), r[p..].iter().map(|v| v * v).sum())
    }

    /// Whole-movement simulations so far.
    pub fn simulations(&self) -> u64 {
        self.simulations.load(Ordering::Relaxed)
    }

    /// Right-hand-side evaluations of the model so far (each one limb and N muscle
    /// evaluations).
    pub fn rhs_evaluations(&self) -> u64 {
        self.rhs_evaluations.load(Ordering::Relaxed)
    }
}

impl LeastSquares for Tracking<'_> {
    fn parameters(&self) -> usize {
        self.nodal.parameters()
    }

    fn residuals(&self) -> usize {
        self.nodal.parameters() + self.error_samples * self.targets.len()
    }

    fn lower(&self) -> &[f64] {
        &self.lower
    }

    fn upper(&self) -> &[f64] {
        &self.upper
    }

    fn evaluate(&self, x: &[f64], r: &mut [f64]) -> Result<()> {
        let p = self.nodal.parameters();
        let sim = self.simulate(x)?;
        r[..p].copy_from_slice(x);
        let mut o = p;
        for j in self.first_error_sample..self.first_error_sample + self.error_samples {
            let q = sim.motion.q(j);
            for &(k, target) in &self.targets {
                r[o] = self.sqrt_weight * (q[k] - target);
                o += 1;
            }
        }
        Ok(())
    }
}
