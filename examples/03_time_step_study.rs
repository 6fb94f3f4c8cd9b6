//! # The time-step (DT) study, three-stage against one-stage inversion
//!
//! The inverse method discretises the muscle's activation dynamics at the sample interval DT.
//! The paper chose DT = 10 ms: precision got worse above it, and "slight fluctuations" appeared
//! below 0.5 ms; iterating the neural input directly through all three systems (one-stage
//! inversion) was unstable below 10 ms. This example checks both claims on the demo movement.
//!
//! 1. The reference inputs (`models/happee1994_arm.reference_inputs.csv`, made by dynamic
//!    optimisation) are simulated once at a fine resolution, 0.25 ms.
//! 2. For each DT in 0.25, 0.5, 1, 2, 5, 10, 20 ms, [`InverseOptions::dt`] resamples that motion
//!    (exact subsampling: every DT is a multiple of 0.25 ms) and the inverse problem is solved
//!    with [`Inversion::ThreeStage`] and [`Inversion::OneStage`].
//! 3. Each solution is compared with the reference inputs ([`input_rms`], every estimate at its
//!    input time t_k + 1.5 DT) and simulated back ([`round_trip`]: largest angle error against
//!    the fine motion).
//!
//! Columns: `rms` input RMS (-); `max err` the largest |u - u_ref| (-) with its time (s) and
//! muscle; `trip` the round-trip error (rad); `nan` undetermined inputs beyond the last three
//! samples (which the method never determines); `infeas` samples whose bounds could not deliver
//! the torque; `search` the most CE/SE simulations of one active-state search; `flips`
//! consecutive inputs that jump between <= 0.05 and >= 0.95 (0/1 alternation); `spikes`
//! inputs that stand out from both neighbours by more than 0.15 while the reference does not,
//! listed with the nearest sample interval in which a muscle's excitation E crosses its active
//! state A (where the continuous model switches between activation and deactivation).
//!
//! Run: `cargo run --release --example 03_time_step_study`

use std::path::Path;
use std::time::Instant;

use myoinverse::compare::{input_rms, round_trip};
use myoinverse::forward::{simulate, Inputs, SimulationOptions};
use myoinverse::inverse::{solve, InverseOptions, Inversion, Solution};
use myoinverse::io::Table;
use myoinverse::{Model, Result};

const REFERENCE: &str = include_str!("../models/happee1994_arm.reference_inputs.csv");

/// A spike: input time (s), muscle, and the nearest E = A crossing (time in s, muscle).
type Spike = (f64, usize, Option<(f64, usize)>);

/// What one solve gave.
struct Row {
    rms: f64,
    worst: (f64, f64, usize),
    trip: String,
    nan: usize,
    infeasible: usize,
    search: usize,
    flips: usize,
    /// (input time, muscle, nearest E = A crossing: (time, muscle)).
    spikes: Vec<Spike>,
    millis: f64,
}

fn measure(model: &Model, solution: &Solution, reference: &Inputs, fine: &myoinverse::Motion, millis: f64) -> Row {
    let n = solution.muscle_names.len();
    let s = solution.samples();
    let mut u_ref = vec![0.0; n];
    let mut worst = (0.0, 0.0, 0);
    let mut nan = 0;
    let (mut flips, mut spikes) = (0, Vec::new());
    let refs: Vec<Vec<f64>> = (0..s)
        .map(|k| {
            reference.at(solution.input_time[k], &mut u_ref);
            u_ref.clone()
        })
        .collect();
    // where a muscle's excitation crosses its active state (between samples k and k + 1)
    let (excitation, active_state) = (
        solution.state("excitation").unwrap(),
        solution.state("active_state").unwrap(),
    );
    let gap = |k: usize, i: usize| excitation[k * n + i] - active_state[k * n + i];
    let crossings: Vec<(f64, usize)> = (0..s.saturating_sub(1))
        .flat_map(|k| (0..n).map(move |i| (k, i)))
        .filter(|&(k, i)| gap(k, i) * gap(k + 1, i) < 0.0)
        .map(|(k, i)| (0.5 * (solution.time[k] + solution.time[k + 1]), i))
        .collect();
    for k in 0..s {
        for i in 0..n {
            let u = solution.input[k * n + i];
            if !u.is_finite() {
                nan += usize::from(k + 3 < s);
                continue;
            }
            let e = (u - refs[k][i]).abs();
            if e > worst.0 {
                worst = (e, solution.input_time[k], i);
            }
            if k + 1 < s {
                let v = solution.input[(k + 1) * n + i];
                if v.is_finite() && ((u <= 0.05 && v >= 0.95) || (u >= 0.95 && v <= 0.05)) {
                    flips += 1;
                }
            }
            if k >= 1 && k + 1 < s {
                let (a, b) = (solution.input[(k - 1) * n + i], solution.input[(k + 1) * n + i]);
                let stands_out =
                    |x: f64, l: f64, r: f64| (x - l).abs() > 0.15 && (x - r).abs() > 0.15 && (x - l) * (x - r) > 0.0;
                if a.is_finite()
                    && b.is_finite()
                    && stands_out(u, a, b)
                    && !stands_out(refs[k][i], refs[k - 1][i], refs[k + 1][i])
                {
                    let t = solution.time[k];
                    let nearest = crossings
                        .iter()
                        .copied()
                        .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()));
                    spikes.push((solution.input_time[k], i, nearest));
                }
            }
        }
    }
    let trip = match round_trip(model, solution, fine) {
        Ok(t) => format!("{:.4}", t.max_position_error),
        Err(e) => format!("failed: {e}"),
    };
    Row {
        rms: input_rms(solution, reference).unwrap_or(f64::NAN),
        worst,
        trip,
        nan,
        infeasible: solution.diagnostics.infeasible.len(),
        search: solution.diagnostics.max_search_iterations,
        flips,
        spikes,
        millis,
    }
}

fn main() -> Result<()> {
    let model = Model::happee1994_arm();
    let table = Table::parse(REFERENCE, Path::new("models/happee1994_arm.reference_inputs.csv"))?;
    let reference = Inputs::from_table(&table, &model.muscle_names())?;
    let fine = simulate(&model, &reference, &SimulationOptions::new(1, 0.25e-3, 0.7))?.motion;
    println!(
        "demo movement: reference inputs simulated at 0.25 ms, 0 .. 0.7 s ({} samples)\n",
        fine.samples()
    );
    println!(
        "{:>7} {:>6} | {:>7} {:>22} {:>8} {:>4} {:>6} {:>6} {:>5} {:>6} {:>7}",
        "DT (ms)",
        "stages",
        "rms",
        "max err (at s, muscle)",
        "trip",
        "nan",
        "infeas",
        "search",
        "flips",
        "spikes",
        "ms"
    );
    let names = model.muscle_names();
    for dt_ms in [0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0] {
        let mut three_stage: Option<Vec<f64>> = None;
        for (inversion, label) in [(Inversion::ThreeStage, "three"), (Inversion::OneStage, "one")] {
            let options = InverseOptions {
                dt: Some(dt_ms * 1e-3),
                inversion,
                ..Default::default()
            };
            let start = Instant::now();
            match solve(&model, &fine, &options) {
                Ok(solution) => {
                    let r = measure(
                        &model,
                        &solution,
                        &reference,
                        &fine,
                        start.elapsed().as_secs_f64() * 1e3,
                    );
                    let worst = format!("{:.3} ({:.4}, {})", r.worst.0, r.worst.1, names[r.worst.2]);
                    let spikes: Vec<String> = r
                        .spikes
                        .iter()
                        .take(3)
                        .map(|(t, i, crossing)| {
                            let short = |i: usize| names[i].chars().take(5).collect::<String>();
                            match crossing {
                                Some((tc, ic)) => format!("{t:.4}/{} (E=A of {} at {tc:.5})", short(*i), short(*ic)),
                                None => format!("{t:.4}/{}", short(*i)),
                            }
                        })
                        .collect();
                    let diff = match &three_stage {
                        Some(u) => {
                            let d = u
                                .iter()
                                .zip(&solution.input)
                                .filter(|(a, b)| a.is_finite() && b.is_finite());
                            format!(
                                "  max |one - three| {:.1e}",
                                d.fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                            )
                        }
                        None => String::new(),
                    };
                    three_stage.get_or_insert_with(|| solution.input.clone());
                    println!(
                        "{dt_ms:>7} {label:>6} | {:>7.4} {worst:>22} {:>8} {:>4} {:>6} {:>6} {:>5} {:>6} {:>7.1}{diff}{}",
                        r.rms,
                        r.trip,
                        r.nan,
                        r.infeasible,
                        r.search,
                        r.flips,
                        r.spikes.len(),
                        r.millis,
                        if spikes.is_empty() { String::new() } else { format!("  spikes at {}", spikes.join(", ")) }
                    );
                }
                Err(e) => println!("{dt_ms:>7} {label:>6} | solve failed: {e}"),
            }
        }
    }
    Ok(())
}
