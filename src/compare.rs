//! Checks of a solution against the data it came from: input RMS against known inputs, force
//! ratios against known forces, and the round trip (forward simulation of the inputs found).

use crate::forward::{
    simulate, simulate_muscles_along, unknowns_without_law, Inputs, LengthLimit, MuscleSimulation, PrescribedForce,
    Simulation, SimulationOptions,
};
use crate::inverse::Solution;
use crate::{Error, Model, Motion, Result};

/// RMS (-) of the estimated inputs against `reference` inputs, each estimate compared with the
/// reference at its `input_time` (t_k + 1.5 DT), over every determined input of every muscle.
/// An error when the solution has no determined input (too few samples): there is no RMS.
pub fn input_rms(solution: &Solution, reference: &Inputs) -> Result<f64> {
    let n = solution.muscle_names.len();
    let mut u = vec![0.0; n];
    let (mut sum, mut count) = (0.0, 0usize);
    for k in 0..solution.samples() {
        reference.at(solution.input_time[k], &mut u);
        for i in 0..n {
            let v = solution.input[k * n + i];
            if v.is_finite() {
                sum += (v - u[i]).powi(2);
                count += 1;
            }
        }
    }
    if count == 0 {
        return Err(Error::invalid(format!(
            "input RMS: the solution ({} samples) has no determined input to compare",
            solution.samples()
        )));
    }
    Ok((sum / count as f64).sqrt())
}

/// Per muscle: (summed inverse force / summed reference force, peak inverse / peak reference),
/// over the samples the solution and the reference share (the reference sampled at the same
/// times: `reference_force[j * muscles + i]`, N). An error when the sizes differ or a muscle's
/// reference force is nowhere positive (the ratios would be NaN or infinite).
pub fn force_ratios(solution: &Solution, reference_force: &[f64]) -> Result<Vec<(f64, f64)>> {
    let n = solution.muscle_names.len();
    if reference_force.len() != solution.samples() * n {
        return Err(Error::invalid(format!(
            "force ratios: {} reference forces for {} samples x {n} muscles",
            reference_force.len(),
            solution.samples()
        )));
    }
    (0..n)
        .map(|i| {
            let (mut s, mut r, mut ps, mut pr) = (0.0, 0.0, 0.0f64, 0.0f64);
            for j in 0..solution.samples() {
                let (a, b) = (solution.force[j * n + i], reference_force[j * n + i]);
                s += a;
                r += b;
                ps = ps.max(a);
                pr = pr.max(b);
            }
            if !(r > 0.0 && pr > 0.0 && r.is_finite()) {
                return Err(Error::invalid(format!(
                    "force ratios: the reference force of `{}` sums to {r} N, peaks at {pr} N: expected positive forces",
                    solution.muscle_names[i]
                )));
            }
            Ok((s / r, ps / pr))
        })
        .collect()
}

/// The round trip: the inputs found, forward-simulated from rest, against the motion.
///
/// A simulation that stops early (`simulation.stopped`: it diverged until the integrator gave
/// up) gives the errors over the motion's samples it reached.
#[derive(Debug, Clone)]
pub struct RoundTrip {
    /// Largest |q_simulated - q_motion| over samples and DOFs (rad or m).
    pub max_position_error: f64,
    /// Per DOF: largest |q_simulated - q_motion| over the samples (rad or m).
    pub dof_max_error: Vec<f64>,
    /// Per DOF: RMS of q_simulated - q_motion over the samples (rad or m).
    pub dof_rms_error: Vec<f64>,
    /// Per constraint unknown (the solution's `constraint_names`): RMS (N) of the forward
    /// force (a contact's or a tie's multiplier; a prescribed force is the inverse's by
    /// construction) minus the inverse's, over the solution's samples with a finite value.
    pub constraint_rms: Vec<f64>,
    /// The simulation of the estimated inputs.
    pub simulation: Simulation,
}

/// How the round trip's forward model treats a tie's tension that the inverse found as an
/// unknown with no law (the shoulder's conoid): docs/shoulder.md, "The round trip".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Ties {
    /// A tension-only, rheonomic length constraint `length(q) <= L(t)`, L(t) the tie's length
    /// in the motion solved ([`LengthLimit::from_motion`]); the tension is its multiplier and
    /// answers the pose. The default.
    #[default]
    Length,
    /// The tension as the inverse found it, applied over time whatever the pose
    /// ([`PrescribedForce`]): pose-blind, for comparison.
    Force,
}

impl Ties {
    /// `length` or `force` (the command line's `--ties`).
    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "length" => Some(Ties::Length),
            "force" => Some(Ties::Force),
            _ => None,
        }
    }
}

/// The solution's inputs as the forward model takes them (off [0, 1] by rounding, a force on a
/// bound, they are that bound) and the muscle states the inverse found at the first sample
/// (None where not all are determined), where both round trips start.
fn inputs_and_first_states(model: &Model, solution: &Solution) -> Result<(Inputs, Option<Vec<f64>>)> {
    let mut table = solution.inputs_table();
    for column in table.columns.iter_mut().skip(1) {
        column.iter_mut().for_each(|u| *u = u.clamp(0.0, 1.0));
    }
    let inputs = Inputs::from_table(&table, &model.muscle_names())?;
    if inputs.time.is_empty() {
        return Err(Error::invalid("the solution has no determined input to simulate"));
    }
    let first: Vec<f64> = (0..model.muscles.len())
        .flat_map(|i| solution.states.of_muscle(i).map(move |(_, v)| v[i]))
        .collect();
    Ok((inputs, first.iter().all(|v| v.is_finite()).then_some(first)))
}

/// What [`round_trip`] simulates: the solution's inputs (clamped to [0, 1]) and the options
/// (the motion's grid and start, the inverse's first muscle states, the unknowns without a
/// forward law held at their length in the motion or prescribed from the solution, by
/// `ties`). For studies of the forward simulation itself, e.g. its sensitivity to the start
/// (examples/09_shoulder.rs).
pub fn round_trip_set_up(
    model: &Model,
    solution: &Solution,
    motion: &Motion,
    ties: Ties,
) -> Result<(Inputs, SimulationOptions)> {
    let (inputs, first) = inputs_and_first_states(model, solution)?;
    let s = motion.samples();
    if s < 2 {
        return Err(Error::invalid("the round trip needs a motion of at least 2 samples"));
    }
    let (t0, t1) = (motion.time[0], motion.time[s - 1]);
    let dt = motion
        .time
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    let steps = ((t1 - t0) / dt - 1e-9).ceil().max(1.0);
    let dt = (t1 - t0) / steps;
    let mut options = SimulationOptions::new(motion.dofs(), dt, t1 - t0);
    options.start = t0;
    options.initial_position = motion.q(0).to_vec();
    options.initial_velocity = motion.qd(0).to_vec();
    options.initial_muscle_states = first;
    let u = solution.constraint_names.len();
    for name in unknowns_without_law(model) {
        if ties == Ties::Length {
            options
                .length_limits
                .push(LengthLimit::from_motion(model, &name, motion)?);
            continue;
        }
        let i = solution
            .constraint_names
            .iter()
            .position(|n| *n == name)
            .ok_or_else(|| {
                Error::invalid(format!(
                    "the round trip needs `{name}` from the solution, which has no such unknown"
                ))
            })?;
        let values: Vec<f64> = (0..solution.samples())
            .map(|j| solution.constraint_force[j * u + i])
            .collect();
        options
            .prescribed
            .push(PrescribedForce::new(name, &solution.time, &values)?);
    }
    Ok((inputs, options))
}

/// Simulates the solution's inputs (linear between their input times, held outside) from the
/// motion's first position and velocity and the muscle states the inverse found at the first
/// sample, and compares the positions with the motion's at the motion's own times: the
/// simulation runs on a uniform grid at the motion's shortest sample interval, read at each
/// motion time by cubic Hermite interpolation of its positions and velocities (exact at grid
/// times, error O(h^4) between), so a non-uniformly sampled motion is compared where it was
/// measured. The simulation returned is the grid one.
///
/// With constraint elements: contacts are simulated as unilateral constraints, and every
/// unknown the forward model has no law for ([`unknowns_without_law`], e.g. the conoid's
/// tension) is a tie held at its length in the motion ([`Ties::Length`]), so the round trip
/// asks whether the inputs reproduce the motion; [`round_trip_with`] takes the other treatment.
pub fn round_trip(model: &Model, solution: &Solution, motion: &Motion) -> Result<RoundTrip> {
    round_trip_with(model, solution, motion, Ties::default())
}

/// [`round_trip`] with the ties treated as `ties` says: [`Ties::Force`] prescribes their
/// tension as the solution found it (linear between its samples), so the round trip asks
/// whether the inputs and those forces reproduce the motion.
pub fn round_trip_with(model: &Model, solution: &Solution, motion: &Motion, ties: Ties) -> Result<RoundTrip> {
    let (inputs, mut options) = round_trip_set_up(model, solution, motion, ties)?;
    options.keep_partial = true;
    let simulation = simulate(model, &inputs, &options)?;
    let grid = &simulation.motion;
    // the motion's samples the simulation reached (all of them unless it stopped)
    let reached = grid.time.last().copied().unwrap_or(f64::NEG_INFINITY) + 1e-9 * options.dt;
    let s = motion.time.partition_point(|&t| t <= reached).max(1);
    let m = motion.dofs();
    let mut q = vec![0.0; m];
    let mut worst = 0.0f64;
    let (mut dof_max_error, mut squares) = (vec![0.0f64; m], vec![0.0; m]);
    for j in 0..s {
        hermite_at(grid, motion.time[j], &mut q);
        for (k, (a, b)) in q.iter().zip(motion.q(j)).enumerate() {
            let e = (a - b).abs();
            worst = worst.max(e);
            dof_max_error[k] = dof_max_error[k].max(e);
            squares[k] += e * e;
        }
    }
    let dof_rms_error = squares.iter().map(|v| (v / s as f64).sqrt()).collect();
    let constraint_rms = constraint_rms(solution, &simulation, reached);
    if !worst.is_finite() {
        return Err(Error::invalid(format!(
            "the round trip's simulation left the finite numbers (largest angle error {worst})"
        )));
    }
    Ok(RoundTrip {
        max_position_error: worst,
        dof_max_error,
        dof_rms_error,
        constraint_rms,
        simulation,
    })
}

/// The muscle round trip: the inputs found, simulated through the muscles alone along the
/// measured motion, against the forces found; and what the force differences make of the
/// joint torques. The whole round trip ([`round_trip`]) integrates the skeleton as well, which
/// turns a torque error on a lightly held DOF into degrees within a second; this one tells the
/// inverse's own error (its discrete analogue against the continuous model) from that
/// amplification.
#[derive(Debug, Clone)]
pub struct MuscleRoundTrip {
    /// Per muscle: RMS of F_forward - F_inverse (N) over the samples compared.
    pub force_rms: Vec<f64>,
    /// Per DOF: RMS of sum_i r_ik (F_forward,i - F_inverse,i) (N m or N), the torque error.
    pub torque_rms: Vec<f64>,
    /// Per DOF: mean of the torque error (N m or N), its bias.
    pub torque_mean: Vec<f64>,
    /// Per DOF: largest |torque error| (N m or N).
    pub torque_max: Vec<f64>,
    /// Per DOF: RMS of the inverse's muscle torque sum_i r_ik F_inverse,i (N m or N), the scale.
    pub muscle_torque_rms: Vec<f64>,
    /// The samples compared: every one with all forces determined.
    pub samples: usize,
    /// The muscles' simulation along the motion.
    pub simulation: MuscleSimulation,
}

/// Simulates the solution's inputs (as [`round_trip`] takes them, from the same first muscle
/// states) through the muscles alone along `motion`, the motion solved ([`MuscleRoundTrip`]).
pub fn muscle_round_trip(model: &Model, solution: &Solution, motion: &Motion) -> Result<MuscleRoundTrip> {
    let (m, n) = (motion.dofs(), model.muscles.len());
    if solution.samples() != motion.samples() || solution.muscle_names.len() != n {
        return Err(Error::invalid(format!(
            "the muscle round trip: the solution has {} samples of {} muscles, the motion {} samples, the model {n} muscles",
            solution.samples(),
            solution.muscle_names.len(),
            motion.samples()
        )));
    }
    let (inputs, first) = inputs_and_first_states(model, solution)?;
    let simulation = simulate_muscles_along(model, &inputs, motion, first.as_deref(), SimulationOptions::TOLERANCES)?;
    let mut data = model.skeleton.new_data();
    let (mut arms, mut error, mut torque) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    let (mut force_sq, mut count) = (vec![0.0; n], 0usize);
    let (mut sq, mut sum, mut max, mut scale) = (vec![0.0; m], vec![0.0; m], vec![0.0f64; m], vec![0.0; m]);
    for j in 0..motion.samples() {
        let inverse = &solution.force[j * n..(j + 1) * n];
        if !inverse.iter().all(|f| f.is_finite()) {
            continue;
        }
        let forward = &simulation.force[j * n..(j + 1) * n];
        model.skeleton.kinematics(motion.q(j), &mut data);
        error.iter_mut().chain(torque.iter_mut()).for_each(|v| *v = 0.0);
        for (i, muscle) in model.muscles.iter().enumerate() {
            muscle.path.evaluate(motion.q(j), &data, &mut arms);
            let d = forward[i] - inverse[i];
            force_sq[i] += d * d;
            for k in 0..m {
                error[k] += arms[k] * d;
                torque[k] += arms[k] * inverse[i];
            }
        }
        for k in 0..m {
            sq[k] += error[k] * error[k];
            sum[k] += error[k];
            max[k] = max[k].max(error[k].abs());
            scale[k] += torque[k] * torque[k];
        }
        count += 1;
    }
    if count == 0 {
        return Err(Error::invalid(
            "the muscle round trip: no sample has all its forces determined",
        ));
    }
    let c = count as f64;
    Ok(MuscleRoundTrip {
        force_rms: force_sq.iter().map(|v| (v / c).sqrt()).collect(),
        torque_rms: sq.iter().map(|v| (v / c).sqrt()).collect(),
        torque_mean: sum.iter().map(|v| v / c).collect(),
        torque_max: max,
        muscle_torque_rms: scale.iter().map(|v| (v / c).sqrt()).collect(),
        samples: count,
        simulation,
    })
}

/// Per unknown of the solution: RMS (N) of the simulation's force, linear between its samples,
/// minus the solution's, over the solution's samples up to `reached` (s) with finite values (NaN
/// when none).
fn constraint_rms(solution: &Solution, simulation: &Simulation, reached: f64) -> Vec<f64> {
    let (u, v) = (solution.constraint_names.len(), simulation.constraint_names.len());
    let grid = &simulation.motion.time;
    solution
        .constraint_names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let Some(f) = simulation.constraint_names.iter().position(|n| n == name) else {
                return f64::NAN;
            };
            let (mut sum, mut count) = (0.0, 0usize);
            for j in 0..solution.samples() {
                let (t, inverse) = (solution.time[j], solution.constraint_force[j * u + i]);
                if !inverse.is_finite() || grid.is_empty() || t > reached {
                    continue;
                }
                let b = grid
                    .partition_point(|&x| x < t)
                    .clamp(1, grid.len().max(2) - 1)
                    .min(grid.len() - 1);
                let a = b.saturating_sub(1);
                let w = if b > a {
                    ((t - grid[a]) / (grid[b] - grid[a])).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let forward =
                    (1.0 - w) * simulation.constraint_force[a * v + f] + w * simulation.constraint_force[b * v + f];
                sum += (forward - inverse).powi(2);
                count += 1;
            }
            if count == 0 {
                f64::NAN
            } else {
                (sum / count as f64).sqrt()
            }
        })
        .collect()
}

/// q at time `t` (s) of a uniformly sampled `motion`, by cubic Hermite interpolation of its
/// positions and velocities (held at the ends outside its times).
fn hermite_at(motion: &Motion, t: f64, q: &mut [f64]) {
    let last = motion.samples() - 1;
    let (t0, tn) = (motion.time[0], motion.time[last]);
    if last == 0 || t <= t0 || t >= tn {
        q.copy_from_slice(motion.q(if t <= t0 { 0 } else { last }));
        return;
    }
    let h = (tn - t0) / last as f64;
    let j = (((t - t0) / h).floor() as usize).min(last - 1);
    let (ta, tb) = (motion.time[j], motion.time[j + 1]);
    let (h, x) = (tb - ta, (t - ta) / (tb - ta));
    let (x2, x3) = (x * x, x * x * x);
    let (h00, h10, h01, h11) = (
        2.0 * x3 - 3.0 * x2 + 1.0,
        x3 - 2.0 * x2 + x,
        -2.0 * x3 + 3.0 * x2,
        x3 - x2,
    );
    for k in 0..q.len() {
        q[k] =
            h00 * motion.q(j)[k] + h10 * h * motion.qd(j)[k] + h01 * motion.q(j + 1)[k] + h11 * h * motion.qd(j + 1)[k];
    }
}
