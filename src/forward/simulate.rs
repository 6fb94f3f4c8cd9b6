//! The simulation loop: state x = [q, q', the states of each muscle in its layout's order].

use crate::integrate::{KuttaMerson, Tolerances};
use crate::io::Table;
use crate::muscle::{Musculotendon, StateSeries};
use crate::skeleton::SkeletonData;
use crate::{Error, Model, Motion, Result};

use super::Inputs;

/// Options of a forward simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// Output sample interval (s).
    pub dt: f64,
    /// Start time (s).
    pub start: f64,
    /// Duration (s).
    pub duration: f64,
    /// Initial q (dim DOFs); the muscles start in the stationary state of their first input.
    pub initial_position: Vec<f64>,
    /// Initial q' (dim DOFs); default zero (at rest).
    pub initial_velocity: Vec<f64>,
    /// Initial muscle states, each muscle's in its layout's order, one after the other; `None`
    /// (the default): each muscle stationary at its first input.
    pub initial_muscle_states: Option<Vec<f64>>,
    /// Integrator tolerances.
    pub tolerances: Tolerances,
}

impl SimulationOptions {
    /// Output every `dt` s over `duration` s from t = 0, at rest at q = 0 for `dofs` DOFs.
    pub fn new(dofs: usize, dt: f64, duration: f64) -> Self {
        Self {
            dt,
            start: 0.0,
            duration,
            initial_position: vec![0.0; dofs],
            initial_velocity: vec![0.0; dofs],
            initial_muscle_states: None,
            tolerances: Tolerances {
                abs_tol: 1e-10,
                rel_tol: 1e-10,
                min_step: 1e-12,
                max_steps: 10_000_000,
            },
        }
    }
}

/// A simulated movement with the muscles' states.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The movement (q, q', q'' with no external load).
    pub motion: Motion,
    /// Muscle names.
    pub muscle_names: Vec<String>,
    /// Input per sample and muscle (-).
    pub input: Vec<f64>,
    /// Force per sample and muscle (N).
    pub force: Vec<f64>,
    /// The muscles' states by name (samples x muscles each).
    pub states: StateSeries,
    /// Muscles' net generalised force per sample and DOF (N m).
    pub torque: Vec<f64>,
    /// Right-hand-side evaluations of the whole model (each is one limb and N muscle evaluations).
    pub evaluations: u64,
}

impl Simulation {
    /// The largest force of every muscle over the simulation (N), in the model's order.
    pub fn peak_forces(&self) -> Vec<f64> {
        let n = self.muscle_names.len();
        (0..n)
            .map(|i| self.force.iter().skip(i).step_by(n).fold(0.0f64, |a, &f| a.max(f)))
            .collect()
    }

    /// The MOTION.csv table: the motion's columns, then per DOF `<dof>.torque`, per muscle
    /// `<muscle>.input`, `.force` and one column per state (`.excitation`, `.active_state`,
    /// `.lce` for the paper's muscle).
    pub fn to_table(&self) -> Table {
        let mut t = self.motion.to_table();
        let (s, n, m) = (self.motion.samples(), self.muscle_names.len(), self.motion.dofs());
        let mut add = |name: String, values: Vec<f64>| {
            t.names.push(name);
            t.columns.push(values);
            t.text.push(None);
        };
        for (k, d) in self.motion.dof_names.iter().enumerate() {
            add(format!("{d}.torque"), (0..s).map(|j| self.torque[j * m + k]).collect());
        }
        for (i, mu) in self.muscle_names.iter().enumerate() {
            add(format!("{mu}.input"), (0..s).map(|j| self.input[j * n + i]).collect());
            add(format!("{mu}.force"), (0..s).map(|j| self.force[j * n + i]).collect());
            for (name, values) in self.states.of_muscle(i) {
                add(format!("{mu}.{name}"), (0..s).map(|j| values[j * n + i]).collect());
            }
        }
        t
    }
}

struct Scratch {
    data: SkeletonData,
    /// Offset of each muscle's states in x (after q and q').
    offsets: Vec<usize>,
    u: Vec<f64>,
    arms: Vec<f64>,
    tau: Vec<f64>,
    zero: Vec<f64>,
    forces: Vec<f64>,
    evaluations: u64,
    failure: Option<Error>,
}

/// The right-hand side of the whole model; also returns q'' through `dx[m..2m]`.
fn rhs(model: &Model, inputs: &Inputs, t: f64, x: &[f64], dx: &mut [f64], s: &mut Scratch) {
    let m = model.dof_names().len();
    let (q, qd) = (&x[..m], &x[m..2 * m]);
    inputs.at(t, &mut s.u);
    model.skeleton.kinematics(q, &mut s.data);
    s.tau.iter_mut().for_each(|v| *v = 0.0);
    for (i, muscle) in model.muscles.iter().enumerate() {
        let length = muscle.path.evaluate(q, &s.data, &mut s.arms);
        // r_k = -dl/dq_k, so dl/dt = -sum_k r_k q'_k
        let velocity = -(0..m).map(|k| s.arms[k] * qd[k]).sum::<f64>();
        let mt = Musculotendon { length, velocity };
        let (o, end) = (s.offsets[i], s.offsets[i + 1]);
        let f = muscle.dynamics.force(mt, &x[o..end]);
        s.forces[i] = f;
        for k in 0..m {
            s.tau[k] += s.arms[k] * f;
        }
        muscle.dynamics.derivatives(s.u[i], mt, &x[o..end], &mut dx[o..end]);
    }
    dx[..m].copy_from_slice(qd);
    let (_, rest) = dx.split_at_mut(m);
    if let Err(e) = model
        .skeleton
        .forward_dynamics(q, qd, &s.tau, &s.zero, &mut s.data, &mut rest[..m])
    {
        s.failure.get_or_insert(e);
        rest[..m].iter_mut().for_each(|v| *v = 0.0);
    }
    s.evaluations += 1;
}

/// Simulates `model` driven by `inputs`, sampled every `options.dt`.
pub fn simulate(model: &Model, inputs: &Inputs, options: &SimulationOptions) -> Result<Simulation> {
    let m = model.dof_names().len();
    let n = model.muscles.len();
    if inputs.muscle_names != model.muscle_names() {
        return Err(Error::invalid("the inputs' muscles are not the model's"));
    }
    if !(options.dt > 0.0 && options.duration > 0.0 && options.dt.is_finite() && options.duration.is_finite()) {
        return Err(Error::invalid(format!(
            "time step ({} s) and duration ({} s) must be positive",
            options.dt, options.duration
        )));
    }
    if options.initial_position.len() != m || options.initial_velocity.len() != m {
        return Err(Error::invalid(format!(
            "the initial position and velocity need {m} values each"
        )));
    }
    if !(options.duration / options.dt < 1e8) {
        return Err(Error::invalid(format!(
            "a duration of {:e} s at {:e} s steps is more than 1e8 output samples: expected a longer time step",
            options.duration, options.dt
        )));
    }
    let samples = (options.duration / options.dt + 1e-9).floor() as usize + 1;
    let mut offsets = vec![2 * m];
    for muscle in &model.muscles {
        offsets.push(offsets.last().copied().unwrap_or(0) + muscle.dynamics.layout().len());
    }
    let mut s = Scratch {
        data: model.skeleton.new_data(),
        offsets,
        u: vec![0.0; n],
        arms: vec![0.0; m],
        tau: vec![0.0; m],
        zero: vec![0.0; m],
        forces: vec![0.0; n],
        evaluations: 0,
        failure: None,
    };
    // initial state: at q0 at rest, each muscle stationary at its first input
    let mut x = vec![0.0; s.offsets[n]];
    x[..m].copy_from_slice(&options.initial_position);
    x[m..2 * m].copy_from_slice(&options.initial_velocity);
    inputs.at(options.start, &mut s.u);
    model.skeleton.kinematics(&options.initial_position, &mut s.data);
    match &options.initial_muscle_states {
        Some(states) => {
            if states.len() != s.offsets[n] - 2 * m || states.iter().any(|v| !v.is_finite()) {
                return Err(Error::invalid(format!(
                    "the initial muscle states need {} finite values (the muscles' states one after the other)",
                    s.offsets[n] - 2 * m
                )));
            }
            x[2 * m..].copy_from_slice(states);
        }
        None => {
            for (i, muscle) in model.muscles.iter().enumerate() {
                let l = muscle.path.evaluate(&options.initial_position, &s.data, &mut s.arms);
                muscle
                    .dynamics
                    .stationary_state(s.u[i], l, &mut x[s.offsets[i]..s.offsets[i + 1]]);
            }
        }
    }
    let mut sim = Simulation {
        motion: Motion {
            dof_names: model.dof_names().to_vec(),
            time: Vec::with_capacity(samples),
            position: Vec::with_capacity(samples * m),
            velocity: Vec::with_capacity(samples * m),
            acceleration: Vec::with_capacity(samples * m),
            external: vec![0.0; samples * m],
        },
        muscle_names: model.muscle_names(),
        input: Vec::with_capacity(samples * n),
        force: Vec::with_capacity(samples * n),
        states: StateSeries::new(
            &model.muscles.iter().map(|mu| mu.dynamics.layout()).collect::<Vec<_>>(),
            samples,
        ),
        torque: Vec::with_capacity(samples * m),
        evaluations: 0,
    };
    let mut dx = vec![0.0; x.len()];
    let mut km = KuttaMerson::new(x.len(), options.tolerances);
    let mut h = options.dt / 4.0;
    for j in 0..samples {
        let t = options.start + j as f64 * options.dt;
        if j > 0 {
            // integrate from the previous sample, stopping at input breakpoints (kinks of u)
            let t_prev = options.start + (j - 1) as f64 * options.dt;
            let mut a = t_prev;
            let breaks = inputs.time.iter().copied().filter(|&b| b > t_prev && b < t);
            for b in breaks.chain(std::iter::once(t)) {
                km.integrate(|tt, y, d| rhs(model, inputs, tt, y, d, &mut s), a, b, &mut x, h)
                    .map_err(|e| Error::invalid(format!("forward simulation: {e}")))?;
                h = km.last_step;
                a = b;
            }
            if let Some(e) = s.failure.take() {
                return Err(e);
            }
        }
        rhs(model, inputs, t, &x, &mut dx, &mut s);
        sim.motion.time.push(t);
        sim.motion.position.extend_from_slice(&x[..m]);
        sim.motion.velocity.extend_from_slice(&x[m..2 * m]);
        sim.motion.acceleration.extend_from_slice(&dx[m..2 * m]);
        sim.torque.extend_from_slice(&s.tau);
        sim.input.extend_from_slice(&s.u);
        sim.force.extend_from_slice(&s.forces);
        for i in 0..n {
            sim.states.set_all(j, i, &x[s.offsets[i]..s.offsets[i + 1]]);
        }
        if x.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid(format!(
                "forward simulation: a state is not finite at t = {t} s"
            )));
        }
    }
    sim.evaluations = s.evaluations;
    Ok(sim)
}
