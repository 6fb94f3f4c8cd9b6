//! The simulation loop: state x = [q, q', the states of each muscle in its layout's order].

use crate::integrate::{KuttaMerson, Tolerances};
use crate::io::Table;
use crate::muscle::{Musculotendon, StateSeries};
use crate::skeleton::SkeletonData;
use crate::{Error, Model, Motion, Result};

use super::constraints::ForwardConstraints;
use super::{Inputs, LengthLimit, PrescribedForce};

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
    /// Magnitudes over time of the constraint elements' unknowns that have no law in the
    /// forward model (a ligament's unknown tension), by `element.action`; default none. A
    /// model with such an unknown not given here is an error, not a simulation without it. A
    /// contact's normal force named here acts as given instead of as a constraint.
    pub prescribed: Vec<PrescribedForce>,
    /// Tension-only length limits `length(q) <= L(t)` of the ties whose tension is an unknown
    /// with no law (a ligament's), by `element.action`; default none. The tension is the
    /// limit's multiplier, >= 0, found with the contacts' (same stabilisation and tolerance):
    /// it answers the pose, where a prescribed tension does not.
    pub length_limits: Vec<LengthLimit>,
    /// Baumgarte's rate omega (1/s) of the contacts: an active contact's gap follows
    /// gap'' + 2 omega gap' + omega^2 gap = 0 (critically damped, time constant 1/omega); default
    /// 100 1/s.
    pub contact_stabilisation: f64,
    /// A contact takes part in the complementarity problem (held or released) while its gap is
    /// at most this (m); beyond, it is apart. Default 1e-3 m: a measured motion keeps the points
    /// on the surface only to its own accuracy (the bundled shoulder motions to 0.5 mm), and a
    /// point that close is held (pushed, never pulled) onto the surface at the Baumgarte rate.
    pub contact_tolerance: f64,
    /// When the integration fails after the first sample (a step below the smallest, a state
    /// not finite, a contact problem without answer), return the samples up to the failure with
    /// [`Simulation::stopped`] saying why, instead of the error. Default false: a failure is an
    /// error. The round trip sets it, so that a simulation that diverges late still reports its
    /// errors up to there.
    pub keep_partial: bool,
}

impl SimulationOptions {
    /// The forward model's integrator tolerances (Kutta-Merson at 1e-10), also those of the
    /// muscles driven along a motion ([`crate::compare::muscle_round_trip`]).
    pub const TOLERANCES: Tolerances = Tolerances {
        abs_tol: 1e-10,
        rel_tol: 1e-10,
        min_step: 1e-12,
        max_steps: 10_000_000,
    };

    /// Output every `dt` s over `duration` s from t = 0, at rest at q = 0 for `dofs` DOFs.
    pub fn new(dofs: usize, dt: f64, duration: f64) -> Self {
        Self {
            dt,
            start: 0.0,
            duration,
            initial_position: vec![0.0; dofs],
            initial_velocity: vec![0.0; dofs],
            initial_muscle_states: None,
            tolerances: Self::TOLERANCES,
            prescribed: Vec::new(),
            length_limits: Vec::new(),
            contact_stabilisation: 100.0,
            contact_tolerance: 1e-3,
            keep_partial: false,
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
    /// The constraint elements' unknowns, `element.action` (as in the inverse's solution).
    pub constraint_names: Vec<String>,
    /// Per sample and unknown (N): a contact's normal force (its multiplier, 0 when released),
    /// a prescribed force's value.
    pub constraint_force: Vec<f64>,
    /// The unilateral constraints (their elements' names): the contacts, then in the model's
    /// order with them the ties held at a length limit
    /// ([`SimulationOptions::length_limits`]).
    pub contact_names: Vec<String>,
    /// Per sample and unilateral constraint: its gap (m; a contact's: > 0 apart, < 0
    /// penetrating; a tie's: L(t) - length, > 0 slack, < 0 over its limit).
    pub contact_gap: Vec<f64>,
    /// Per sample and unilateral constraint: held by its multiplier (a contact pressing, a tie
    /// taut) or released.
    pub contact_active: Vec<bool>,
    /// How often a contact's state (pressing or released) changed from one output sample to
    /// the next, summed over the contacts.
    pub contact_switches: usize,
    /// Right-hand-side evaluations at which no set of pressing contacts met the
    /// complementarity conditions to rounding (the least violating set was taken).
    pub contact_inexact: u64,
    /// Names of the cones (joint-reaction cones: checks, not constraints).
    pub cone_names: Vec<String>,
    /// Dimension of each cone.
    pub cone_dims: Vec<usize>,
    /// Per sample: every cone's s (as [`crate::inverse::Solution::cone_values`], from the
    /// forward forces), cone after cone.
    pub cone_values: Vec<f64>,
    /// With [`SimulationOptions::keep_partial`]: why the integration stopped before the
    /// duration's end, the samples holding the movement up to the last one reached. `None`
    /// when it ran to the end.
    pub stopped: Option<String>,
}

impl Simulation {
    /// The largest force of every muscle over the simulation (N), in the model's order.
    pub fn peak_forces(&self) -> Vec<f64> {
        let n = self.muscle_names.len();
        (0..n)
            .map(|i| self.force.iter().skip(i).step_by(n).fold(0.0f64, |a, &f| a.max(f)))
            .collect()
    }

    /// Cone `c`'s s at sample j (see [`Simulation::cone_values`]).
    pub fn cone(&self, j: usize, c: usize) -> &[f64] {
        let rows: usize = self.cone_dims.iter().sum();
        let start = j * rows + self.cone_dims[..c].iter().sum::<usize>();
        &self.cone_values[start..start + self.cone_dims[c]]
    }

    /// The MOTION.csv table: the motion's columns, then per DOF `<dof>.torque`, per muscle
    /// `<muscle>.input`, `.force` and one column per state (`.excitation`, `.active_state`,
    /// `.lce` for the paper's muscle); with constraint elements, per unknown
    /// `<element>.<action>.force`, per contact `<element>.gap` and `<element>.active` (1 or
    /// 0), per cone `<cone>.cone_s0`, `.cone_s1`, ...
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
        let u = self.constraint_names.len();
        for (i, name) in self.constraint_names.iter().enumerate() {
            add(
                format!("{name}.force"),
                (0..s).map(|j| self.constraint_force[j * u + i]).collect(),
            );
        }
        let c = self.contact_names.len();
        for (i, name) in self.contact_names.iter().enumerate() {
            add(
                format!("{name}.gap"),
                (0..s).map(|j| self.contact_gap[j * c + i]).collect(),
            );
            add(
                format!("{name}.active"),
                (0..s)
                    .map(|j| f64::from(u8::from(self.contact_active[j * c + i])))
                    .collect(),
            );
        }
        for (k, name) in self.cone_names.iter().enumerate() {
            for r in 0..self.cone_dims[k] {
                add(
                    format!("{name}.cone_s{r}"),
                    (0..s).map(|j| self.cone(j, k)[r]).collect(),
                );
            }
        }
        t
    }
}

struct Scratch<'a> {
    constraints: ForwardConstraints<'a>,
    data: SkeletonData,
    /// Offset of each muscle's states in x (after q and q').
    offsets: Vec<usize>,
    u: Vec<f64>,
    arms: Vec<f64>,
    tau: Vec<f64>,
    forces: Vec<f64>,
    evaluations: u64,
    failure: Option<Error>,
}

/// The right-hand side of the whole model; also returns q'' through `dx[m..2m]`.
fn rhs(model: &Model, inputs: &Inputs, t: f64, x: &[f64], dx: &mut [f64], s: &mut Scratch<'_>) {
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
    if let Err(e) = s
        .constraints
        .accelerations(t, q, qd, &s.tau, &mut s.data, &mut rest[..m])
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
    let constraints = ForwardConstraints::new(
        model,
        &options.prescribed,
        &options.length_limits,
        options.contact_stabilisation,
        options.contact_tolerance,
    )?;
    let mut s = Scratch {
        constraints,
        data: model.skeleton.new_data(),
        offsets,
        u: vec![0.0; n],
        arms: vec![0.0; m],
        tau: vec![0.0; m],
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
        constraint_names: s.constraints.unknown_names(),
        constraint_force: Vec::new(),
        contact_names: s.constraints.contact_names(),
        contact_gap: Vec::new(),
        contact_active: Vec::new(),
        contact_switches: 0,
        contact_inexact: 0,
        cone_names: s.constraints.cones().0,
        cone_dims: s.constraints.cones().1,
        cone_values: Vec::new(),
        stopped: None,
    };
    let mut unknowns = Vec::new();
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
            let mut outcome: Result<()> = Ok(());
            for b in breaks.chain(std::iter::once(t)) {
                outcome = km
                    .integrate(|tt, y, d| rhs(model, inputs, tt, y, d, &mut s), a, b, &mut x, h)
                    .map(|_| ())
                    .map_err(|e| Error::invalid(format!("forward simulation: {e}")));
                if outcome.is_err() {
                    break;
                }
                h = km.last_step;
                a = b;
            }
            let outcome = match (outcome, s.failure.take()) {
                (Err(e), _) | (Ok(()), Some(e)) => Err(e),
                (Ok(()), None) if x.iter().any(|v| !v.is_finite()) => Err(Error::invalid(format!(
                    "forward simulation: a state is not finite at t = {t} s"
                ))),
                (Ok(()), None) => Ok(()),
            };
            if let Err(e) = outcome {
                if options.keep_partial {
                    sim.stopped = Some(e.to_string());
                    break;
                }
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
        if !s.constraints.is_empty() {
            if let Some(e) = s.failure.take() {
                return Err(e);
            }
            s.constraints.unknowns(t, &mut unknowns);
            sim.constraint_force.extend_from_slice(&unknowns);
            let c = sim.contact_names.len();
            if j > 0 {
                let previous = &sim.contact_active[(j - 1) * c..];
                sim.contact_switches += previous
                    .iter()
                    .zip(&s.constraints.active)
                    .filter(|(a, b)| a != b)
                    .count();
            }
            sim.contact_gap.extend_from_slice(&s.constraints.gaps);
            sim.contact_active.extend_from_slice(&s.constraints.active);
            s.constraints.cone_values(
                &x[..m],
                &x[m..2 * m],
                &dx[m..2 * m],
                &s.forces,
                &unknowns,
                &mut sim.cone_values,
            )?;
        }
        if x.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid(format!(
                "forward simulation: a state is not finite at t = {t} s"
            )));
        }
    }
    if sim.stopped.is_some() {
        // a partial simulation's samples: every series as long as its time
        let reached = sim.motion.time.len();
        sim.states.truncate(reached);
        sim.motion.external.truncate(reached * m);
    }
    sim.evaluations = s.evaluations;
    sim.contact_inexact = s.constraints.inexact;
    Ok(sim)
}
