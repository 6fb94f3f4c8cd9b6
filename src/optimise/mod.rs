//! Dynamic optimisation (optimal control) of neural inputs: the method the inverse method is
//! measured against (Happee 1994, section "test data"; `model-and-method.md` section 8).
//!
//! The parameters are the neural inputs of every muscle at nodal times, linear between the
//! nodes and zero outside ([`NodalInputs`]). The criterion is
//!
//! ```text
//! J(u) = sum_k sum_i u_ik^2  +  weight * sum_j sum_dof (q_dof(t_j) - target_dof)^2
//! ```
//!
//! with the position error sampled every `error_interval` over [`from`, `to`], q from a forward
//! simulation of the whole model ([`crate::forward::simulate`]) from rest. Inputs are bounded
//! to [0, 1]. J is a sum of squares, so it is minimised by Gauss-Newton with a
//! Levenberg-Marquardt term ([`levenberg_marquardt`]), finite-difference Jacobians (one
//! simulation per parameter, in parallel) and an active set for the bounds.
//!
//! Every evaluation is a whole-movement simulation: one limb simulation and N muscle
//! simulations. The [`OptimisationReport`] counts them, for eq. 6 of the paper:
//! `Iter (N NT + 1) (CPU_limb + N CPU_mus)`.
//!
//! ```no_run
//! use myoinverse::optimise::{optimise, DynamicOptimisation};
//! use myoinverse::Model;
//! let model = Model::happee1994_arm();
//! let spec = DynamicOptimisation::paper("shoulder", 1.0);
//! let report = optimise(&model, &spec, |p| {
//!     println!("{} {:.3} {:.2e}", p.iteration, p.cost, p.position_error);
//!     true
//! })?;
//! println!("{}", report.termination);
//! # Ok::<(), myoinverse::Error>(())
//! ```
//!
//! [`from`]: DynamicOptimisation::from
//! [`to`]: DynamicOptimisation::to

pub mod box_qp;
pub mod least_squares;
pub mod levenberg_marquardt;
mod problem;

pub use least_squares::{central_difference_jacobian, forward_difference_jacobian, LeastSquares};
pub use levenberg_marquardt::{minimise, Iteration, LevenbergMarquardt, Report, Termination};
pub use problem::{NodalInputs, Tracking};

use crate::forward::{Inputs, Simulation};
use crate::integrate::Tolerances;
use crate::{Error, Model, Result};

/// What to optimise: nodes, targets, the error window and its weight, and the solver's
/// settings. [`DynamicOptimisation::paper`] gives the paper's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicOptimisation {
    /// Nodal times of the inputs (s), strictly increasing, at least two.
    pub nodes: Vec<f64>,
    /// Target position per tracked DOF: (DOF name, rad or m).
    pub targets: Vec<(String, f64)>,
    /// Start of the position-error window (s).
    pub from: f64,
    /// End of the position-error window (s); also the end of the simulation.
    pub to: f64,
    /// Sample interval of the position error (s).
    pub error_interval: f64,
    /// Weight of the squared position error against the squared inputs (1/rad^2 or 1/m^2).
    pub weight: f64,
    /// Starting value of every nodal input (-), in [0, 1].
    pub initial_input: f64,
    /// Tolerances of the forward simulations.
    pub tolerances: Tolerances,
    /// Solver settings.
    pub solver: LevenbergMarquardt,
}

impl DynamicOptimisation {
    /// The paper's problem towards `target` (rad or m) of DOF `dof`: nodes 0.21, 0.22, ...,
    /// 0.45 s, position error every 10 ms over 0.40-0.70 s with weight 1e5.
    pub fn paper(dof: &str, target: f64) -> Self {
        Self {
            nodes: (0..25).map(|k| 0.21 + 0.01 * k as f64).collect(),
            targets: vec![(dof.to_string(), target)],
            from: 0.40,
            to: 0.70,
            error_interval: 0.01,
            weight: 1e5,
            initial_input: 0.0,
            tolerances: Tolerances {
                abs_tol: 1e-10,
                rel_tol: 1e-10,
                min_step: 1e-12,
                max_steps: 10_000_000,
            },
            solver: LevenbergMarquardt::default(),
        }
    }

    /// The least-squares problem on `model` (checks DOF names and settings).
    pub fn problem<'a>(&self, model: &'a Model) -> Result<Tracking<'a>> {
        let dofs = model.dof_names();
        let mut targets = Vec::with_capacity(self.targets.len());
        for (name, value) in &self.targets {
            let k = dofs.iter().position(|d| d == name).ok_or_else(|| {
                Error::invalid(format!("target for `{name}`: the model's DOFs are {}", dofs.join(", ")))
            })?;
            if targets.iter().any(|&(j, _)| j == k) {
                return Err(Error::invalid(format!("two targets for DOF `{name}`")));
            }
            targets.push((k, *value));
        }
        let nodal = NodalInputs::new(model.muscle_names(), self.nodes.clone())?;
        Tracking::new(
            model,
            nodal,
            targets,
            self.from,
            self.to,
            self.error_interval,
            self.weight,
            self.tolerances,
        )
    }
}

/// Progress of a run, after each accepted iteration (and once at the start).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Iteration (0 at the start).
    pub iteration: usize,
    /// Cost J (-).
    pub cost: f64,
    /// Norm of the accepted step (-, inputs).
    pub step: f64,
    /// Largest |q - target| over the error window (rad or m).
    pub position_error: f64,
    /// Whole-movement simulations so far.
    pub simulations: u64,
    /// Levenberg-Marquardt lambda (-).
    pub damping: f64,
    /// Inputs held on a bound in the iteration.
    pub active_bounds: usize,
}

/// The outcome of [`optimise`].
#[derive(Debug, Clone)]
pub struct OptimisationReport {
    /// The optimal inputs: nodal values, zero rows at the ramp ends, at t = 0 and at `to`.
    pub inputs: Inputs,
    /// The nodal parameters (row-major: node, muscle).
    pub parameters: Vec<f64>,
    /// Final cost J (-).
    pub cost: f64,
    /// Its input part, sum of squared inputs (-).
    pub input_cost: f64,
    /// Its position part, weight x sum of squared errors (-).
    pub position_cost: f64,
    /// Largest |q - target| over the error window (rad or m).
    pub max_position_error: f64,
    /// Why the solver stopped.
    pub termination: Termination,
    /// Iterations (Jacobians).
    pub iterations: usize,
    /// Cost at the start and after each accepted iteration.
    pub cost_history: Vec<f64>,
    /// Whole-movement simulations (criterion evaluations), the final one included.
    pub simulations: u64,
    /// Limb simulations (paper eq. 6: one per whole-movement simulation).
    pub limb_simulations: u64,
    /// Muscle simulations (paper eq. 6: N per whole-movement simulation).
    pub muscle_simulations: u64,
    /// Right-hand-side evaluations of the whole model over all simulations.
    pub rhs_evaluations: u64,
    /// Trial points whose simulation failed (treated as worse points), with the first message.
    pub failed_evaluations: (usize, Option<String>),
    /// Forward simulation of the optimal inputs over the simulated span at `error_interval`.
    pub simulation: Simulation,
}

/// Runs the dynamic optimisation of `spec` on `model`. `progress` sees every accepted
/// iteration and returns `false` to stop early (the report then says
/// [`Termination::Stopped`]). Never prints.
pub fn optimise<F>(model: &Model, spec: &DynamicOptimisation, mut progress: F) -> Result<OptimisationReport>
where
    F: FnMut(&Progress) -> bool,
{
    if !(0.0..=1.0).contains(&spec.initial_input) {
        return Err(Error::invalid(format!(
            "the initial input must lie in [0, 1], got {}",
            spec.initial_input
        )));
    }
    let problem = spec.problem(model)?;
    let x0 = vec![spec.initial_input; problem.parameters()];
    let lm = minimise(&problem, &x0, &spec.solver, |it| {
        progress(&Progress {
            iteration: it.iteration,
            cost: it.cost,
            step: it.step,
            position_error: problem.max_position_error(it.residuals),
            simulations: problem.simulations(),
            damping: it.damping,
            active_bounds: it.active,
        })
    })?;
    let simulation = problem.simulate(&lm.x)?;
    let (input_cost, position_cost) = problem.cost_parts(&lm.residuals);
    let simulations = problem.simulations();
    let options = problem.simulation_options();
    let inputs = problem
        .nodal()
        .inputs(&lm.x, 0.0f64.min(options.start), options.start + options.duration);
    Ok(OptimisationReport {
        inputs,
        max_position_error: problem.max_position_error(&lm.residuals),
        parameters: lm.x,
        cost: lm.cost,
        input_cost,
        position_cost,
        termination: lm.termination,
        iterations: lm.iterations,
        cost_history: lm.cost_history,
        simulations,
        limb_simulations: simulations,
        muscle_simulations: simulations * model.muscles.len() as u64,
        rhs_evaluations: problem.rhs_evaluations(),
        failed_evaluations: (lm.failed_evaluations, lm.first_failure),
        simulation,
    })
}
