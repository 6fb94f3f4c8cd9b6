//! Checks of a solution against the data it came from: input RMS against known inputs, force
//! ratios against known forces, and the round trip (forward simulation of the inputs found).

use crate::forward::{simulate, Inputs, Simulation, SimulationOptions};
use crate::inverse::Solution;
use crate::{Error, Model, Motion, Result};

/// RMS (-) of the estimated inputs against `reference` inputs, each estimate compared with the
/// reference at its `input_time` (t_k + 1.5 DT), over every determined input of every muscle.
pub fn input_rms(solution: &Solution, reference: &Inputs) -> f64 {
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
        f64::NAN
    } else {
        (sum / count as f64).sqrt()
    }
}

/// Per muscle: (summed inverse force / summed reference force, peak inverse / peak reference),
/// over the samples the solution and the reference share (the reference sampled at the same
/// times: `reference_force[j * muscles + i]`).
pub fn force_ratios(solution: &Solution, reference_force: &[f64]) -> Vec<(f64, f64)> {
    let n = solution.muscle_names.len();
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
            (s / r, ps / pr)
        })
        .collect()
}

/// The round trip: the inputs found, forward-simulated from rest, against the motion.
#[derive(Debug, Clone)]
pub struct RoundTrip {
    /// Largest |q_simulated - q_motion| over samples and DOFs (rad or m).
    pub max_position_error: f64,
    /// The simulation of the estimated inputs.
    pub simulation: Simulation,
}

/// Simulates the solution's inputs (linear between their input times, held outside) at the
/// motion's sample times, from the motion's first position and velocity and the muscle states
/// the inverse found at the first sample, and compares the positions with the motion's.
pub fn round_trip(model: &Model, solution: &Solution, motion: &Motion) -> Result<RoundTrip> {
    // inputs off [0, 1] by rounding (a force on a bound) are that bound; the simulation takes
    // inputs in [0, 1] only
    let mut table = solution.inputs_table();
    for column in table.columns.iter_mut().skip(1) {
        column.iter_mut().for_each(|u| *u = u.clamp(0.0, 1.0));
    }
    let inputs = Inputs::from_table(&table, &model.muscle_names())?;
    if inputs.time.is_empty() {
        return Err(Error::invalid("the solution has no determined input to simulate"));
    }
    let s = motion.samples();
    let dt = (motion.time[s - 1] - motion.time[0]) / (s - 1) as f64;
    let mut options = SimulationOptions::new(motion.dofs(), dt, motion.time[s - 1] - motion.time[0]);
    options.start = motion.time[0];
    options.initial_position = motion.q(0).to_vec();
    options.initial_velocity = motion.qd(0).to_vec();
    // start from the states the inverse found at the first sample, where all are determined
    let first: Vec<f64> = (0..model.muscles.len())
        .flat_map(|i| solution.states.of_muscle(i).map(move |(_, v)| v[i]))
        .collect();
    if first.iter().all(|v| v.is_finite()) {
        options.initial_muscle_states = Some(first);
    }
    let simulation = simulate(model, &inputs, &options)?;
    let mut worst = 0.0f64;
    let rows = simulation.motion.samples().min(s);
    for j in 0..rows {
        for (a, b) in simulation.motion.q(j).iter().zip(motion.q(j)) {
            worst = worst.max((a - b).abs());
        }
    }
    Ok(RoundTrip {
        max_position_error: worst,
        simulation,
    })
}
