//! # Solving at the rate the movement was sampled: the discrete analogue at small DT
//!
//! A user who samples at 100 Hz to 4 kHz solves at that rate. This example makes movements as
//! such a user would test the method: inputs of its own (dynamic-optimisation-like bursts, a
//! maximal-effort burst, a slow movement, a reverse movement, co-contraction), forward-simulated
//! by the continuous model at DT, and solved at the same DT, once with each discrete analogue
//! ([`DiscreteAnalogue::Paper`], [`DiscreteAnalogue::Switching`] and [`DiscreteAnalogue::Path`]).
//! The bundled reference inputs (the demo's) come first, for comparison. The movements are feasible by construction (inputs in [0, 1]), so every infeasible sample
//! and every spike is the discrete analogue's.
//!
//! Columns per analogue: `infeas` samples that needed reserve torques; `spikes` inputs more than
//! 0.15 above or below both neighbours where the input used is not; `rms` the input RMS against
//! the inputs used, each estimate at its input time t_k + 1.5 DT.
//!
//! With `--figure OUT.png` it also draws each analogue's inputs of the first movement (the demo's)
//! at 0.25 ms over the inputs used (OUT_paper.png, OUT_switching.png, OUT_path.png), and of the
//! maximal effort at 1 ms (OUT_maximal_1ms_paper.png, ...).
//!
//! `--analogues a,b` and `--movements m,n` restrict the table; `--shortfall` adds, per infeasible
//! solve, the reserves and force shortfalls at its infeasible samples (docs/validation.md,
//! "Maximal effort"); `--round-trip` prints instead the input RMS / round trip (rad) of the demo
//! and the triphasic movements per DT.
//!
//! Run: `cargo run --release --example 10_small_time_steps [-- --figure out/inputs_0.25ms.png]`

use myoinverse::compare::{input_rms, round_trip};
use myoinverse::forward::{simulate, Inputs, Simulation, SimulationOptions};
use myoinverse::inverse::{solve, InverseOptions, Solution};
use myoinverse::muscle::{DiscreteAnalogue, ANALOGUES};
use myoinverse::{Model, Result};

/// Input sets of the study: name, duration (s), and the inputs (nodes linear between).
fn movements(names: &[String]) -> Result<Vec<(&'static str, f64, Inputs)>> {
    let nodes = |rows: &[(f64, f64, f64)]| Inputs {
        muscle_names: names.to_vec(),
        time: rows.iter().map(|r| r.0).collect(),
        values: rows.iter().flat_map(|r| [r.1, r.2]).collect(),
    };
    let bundled = myoinverse::io::Table::parse(
        include_str!("../models/happee1994_arm.reference_inputs.csv"),
        std::path::Path::new("models/happee1994_arm.reference_inputs.csv"),
    )?;
    Ok(vec![
        ("bundled (demo)", 0.7, Inputs::from_table(&bundled, names)?),
        (
            "bursts",
            0.6,
            nodes(&[
                (0.0, 0.0, 0.0),
                (0.10, 0.0, 0.0),
                (0.11, 0.85, 0.0),
                (0.14, 0.7, 0.0),
                (0.18, 0.35, 0.0),
                (0.20, 0.0, 0.0),
                (0.22, 0.0, 0.55),
                (0.25, 0.0, 0.8),
                (0.29, 0.0, 0.3),
                (0.32, 0.0, 0.0),
                (0.34, 0.1, 0.0),
                (0.40, 0.0, 0.0),
                (0.6, 0.0, 0.0),
            ]),
        ),
        (
            "maximal",
            0.5,
            nodes(&[
                (0.0, 0.0, 0.0),
                (0.10, 0.0, 0.0),
                (0.101, 1.0, 0.0),
                (0.15, 1.0, 0.0),
                (0.151, 0.0, 0.0),
                (0.17, 0.0, 0.6),
                (0.22, 0.0, 0.6),
                (0.26, 0.0, 0.0),
                (0.5, 0.0, 0.0),
            ]),
        ),
        (
            "slow",
            1.5,
            nodes(&[
                (0.0, 0.0, 0.0),
                (0.2, 0.0, 0.0),
                (0.5, 0.12, 0.0),
                (0.8, 0.0, 0.0),
                (1.1, 0.0, 0.1),
                (1.5, 0.0, 0.0),
            ]),
        ),
        (
            "reverse",
            0.6,
            nodes(&[
                (0.0, 0.0, 0.0),
                (0.10, 0.0, 0.0),
                (0.12, 0.0, 0.7),
                (0.17, 0.0, 0.4),
                (0.21, 0.0, 0.0),
                (0.23, 0.6, 0.0),
                (0.28, 0.3, 0.0),
                (0.31, 0.0, 0.0),
                (0.6, 0.0, 0.0),
            ]),
        ),
        (
            "co-contraction",
            0.6,
            nodes(&[
                (0.0, 0.3, 0.3),
                (0.10, 0.3, 0.3),
                (0.14, 0.6, 0.4),
                (0.20, 0.35, 0.5),
                (0.26, 0.3, 0.3),
                (0.6, 0.3, 0.3),
            ]),
        ),
    ])
}

/// Infeasible samples, spikes and input RMS of one solve against the inputs used.
fn measure(solution: &Solution, used: &Inputs) -> (usize, Vec<(f64, usize, f64)>, f64) {
    let n = solution.muscle_names.len();
    let s = solution.samples();
    let mut u = vec![0.0; n];
    let refs: Vec<Vec<f64>> = (0..s)
        .map(|k| {
            used.at(solution.input_time[k], &mut u);
            u.clone()
        })
        .collect();
    let stands_out = |x: f64, l: f64, r: f64| (x - l).abs() > 0.15 && (x - r).abs() > 0.15 && (x - l) * (x - r) > 0.0;
    let mut spikes = Vec::new();
    for k in 1..s.saturating_sub(1) {
        for i in 0..n {
            let (a, x, b) = (
                solution.input[(k - 1) * n + i],
                solution.input[k * n + i],
                solution.input[(k + 1) * n + i],
            );
            if a.is_finite()
                && x.is_finite()
                && b.is_finite()
                && stands_out(x, a, b)
                && !stands_out(refs[k][i], refs[k - 1][i], refs[k + 1][i])
            {
                spikes.push((solution.input_time[k], i, x - refs[k][i]));
            }
        }
    }
    (
        solution.diagnostics.infeasible.len(),
        spikes,
        input_rms(solution, used).unwrap_or(f64::NAN),
    )
}

/// The value after `flag` on the command line.
fn option(flag: &str) -> Option<String> {
    std::env::args().skip_while(|a| a != flag).nth(1)
}

/// At maximal effort, the shortfall of one solve at its infeasible samples: (infeasible samples,
/// samples whose input lies on the plateau at u = 1, largest reserve / |net torque|, largest
/// (force needed - upper bound) / Fmax, input time of the first input on the upper bound, of the
/// first infeasible sample's input, and whether every plateau input from that one on is infeasible).
fn shortfall(model: &Model, solution: &Solution, simulation: &Simulation) -> String {
    let n = solution.muscle_names.len();
    let d = solution.dof_names.len();
    let lag = 3; // the input found at sample j is u_{j-3}
    let plateau = |j: usize| j >= lag && (0.101..=0.15).contains(&solution.input_time[j - lag]);
    let infeasible: Vec<usize> = solution.diagnostics.infeasible.iter().map(|r| r.0).collect();
    let (mut reserve, mut short) = (0.0f64, 0.0f64);
    for &j in &infeasible {
        for k in 0..d {
            reserve = reserve.max(solution.residual[j * d + k].abs() / solution.torque[j * d + k].abs());
        }
        for i in 0..n {
            let fmax = model.muscles[i].dynamics.max_isometric_force();
            let needed = simulation.force[j * n + i];
            short = short
                .max((needed - solution.force_ub[j * n + i]) / fmax)
                .max((solution.force_lb[j * n + i] - needed) / fmax);
        }
    }
    let on_bound = (lag..solution.samples()).find(|&j| plateau(j) && solution.force[j * n] >= solution.force_ub[j * n]);
    let first = infeasible.first().copied();
    let rest = first.map(|f| {
        (f..solution.samples())
            .filter(|&j| plateau(j))
            .all(|j| infeasible.contains(&j))
    });
    let at = |j: Option<usize>| j.map_or("-".to_string(), |j| format!("{:.4}", solution.input_time[j - lag]));
    let before: Vec<String> = first
        .map(|f| {
            (f.saturating_sub(3).max(lag)..f)
                .map(|j| format!("{:.3}", solution.input[(j - lag) * n]))
                .collect()
        })
        .unwrap_or_default();
    format!(
        "{:>4}/{:<4} reserve {:.1e} short {:.1e} bound {} first {} rest {} before [{}]",
        infeasible.len(),
        (0..solution.samples()).filter(|&j| plateau(j)).count(),
        reserve,
        short,
        at(on_bound),
        at(first),
        rest.map_or("-", |r| if r { "all" } else { "gaps" }),
        before.join(" ")
    )
}

fn main() -> Result<()> {
    let figure = option("--figure");
    let analogues: Vec<DiscreteAnalogue> = match option("--analogues") {
        Some(list) => list
            .split(',')
            .map(|a| DiscreteAnalogue::parse(a).expect("an analogue's name"))
            .collect(),
        None => ANALOGUES.to_vec(),
    };
    let only = option("--movements");
    let models = analogues
        .iter()
        .map(|&a| Model::load_with_discrete("happee1994_arm", a))
        .collect::<Result<Vec<_>>>()?;
    let paper = Model::load_with_discrete("happee1994_arm", DiscreteAnalogue::Paper)?;
    let names = paper.muscle_names();
    if std::env::args().any(|a| a == "--round-trip") {
        return round_trips(&paper, &analogues, &models);
    }
    let details = std::env::args().any(|a| a == "--shortfall");
    print!("{:<15} {:>7} |", "movement", "DT (ms)");
    for a in &analogues {
        print!(" {:^22} |", a.name());
    }
    println!(
        "\n{:<15} {:>7} |{}",
        "",
        "",
        " infeas spikes     rms |".repeat(analogues.len())
    );
    for (label, duration, inputs) in movements(&names)? {
        if only
            .as_ref()
            .is_some_and(|o| !o.split(',').any(|m| label.starts_with(m)))
        {
            continue;
        }
        for dt_ms in [0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0] {
            let dt = dt_ms * 1e-3;
            let simulation = simulate(&paper, &inputs, &SimulationOptions::new(1, dt, duration))?;
            let motion = &simulation.motion;
            let mut row = format!("{label:<15} {dt_ms:>7} |");
            let mut notes = String::from(" spikes (input time/muscle/error):");
            let mut lines = Vec::new();
            for (model, analogue) in models.iter().zip(&analogues) {
                let solution = solve(model, motion, &InverseOptions::default())?;
                let (infeasible, spikes, rms) = measure(&solution, &inputs);
                row += &format!(" {infeasible:>6} {:>6} {rms:>7.4} |", spikes.len());
                notes += &spikes
                    .iter()
                    .take(3)
                    .map(|(t, i, e)| format!(" {t:.4}/{}/{e:+.2}", &names[*i][..5]))
                    .collect::<String>();
                notes += " |";
                if details && infeasible > 0 {
                    lines.push(format!(
                        "    {:<20} {}",
                        analogue.name(),
                        shortfall(model, &solution, &simulation)
                    ));
                }
                let drawn = match label {
                    "bundled (demo)" if dt_ms == 0.25 => Some(""),
                    "maximal" if dt_ms == 1.0 => Some("_maximal_1ms"),
                    _ => None,
                };
                if let (Some(path), Some(suffix)) = (&figure, drawn) {
                    let analogue = analogue.name();
                    let path = path.replace(".png", &format!("{suffix}_{analogue}.png"));
                    myoinverse::plot::plot_solution(
                        &solution.to_table(),
                        Some(&simulation.to_table()),
                        std::path::Path::new(&path),
                        &myoinverse::plot::PlotOptions::default()
                            .with_title(format!("{label} at DT = {dt_ms} ms, {analogue} discrete analogue")),
                    )?;
                }
            }
            println!("{row}{}", if notes.contains('/') { notes.as_str() } else { "" });
            for line in lines {
                println!("{line}");
            }
        }
    }
    Ok(())
}

/// The round trips: input RMS / round trip (rad) of the demo movement (the bundled reference
/// inputs simulated once at 0.25 ms and subsampled at DT, the round trip against the 0.25 ms
/// motion) and of the tests' triphasic movement (simulated and solved at DT).
fn round_trips(paper: &Model, analogues: &[DiscreteAnalogue], models: &[Model]) -> Result<()> {
    let names = paper.muscle_names();
    let read = |file: &str| -> Result<Inputs> {
        let table = myoinverse::io::Table::read(std::path::Path::new(file))?;
        Inputs::from_table(&table, &names)
    };
    let demo = read("models/happee1994_arm.reference_inputs.csv")?;
    let triphasic = read("models/happee1994_arm.triphasic_inputs.csv")?;
    let fine = simulate(paper, &demo, &SimulationOptions::new(1, 0.25e-3, 0.7))?.motion;
    print!("{:<10} {:>7} |", "movement", "DT (ms)");
    for a in analogues {
        print!(" {:^22} |", a.name());
    }
    println!();
    for dt_ms in [20.0, 10.0, 5.0, 2.0, 1.0, 0.5, 0.25] {
        let dt = dt_ms * 1e-3;
        let mut demo_row = format!("{:<10} {dt_ms:>7} |", "demo");
        for model in models {
            let solution = solve(
                model,
                &fine,
                &InverseOptions {
                    dt: Some(dt),
                    ..Default::default()
                },
            )?;
            demo_row += &cell(model, &solution, &fine, &demo);
        }
        println!("{demo_row}");
        if dt_ms < 1.0 {
            continue;
        }
        let motion = simulate(paper, &triphasic, &SimulationOptions::new(1, dt, 0.7))?.motion;
        let mut row = format!("{:<10} {dt_ms:>7} |", "triphasic");
        for model in models {
            let solution = solve(model, &motion, &InverseOptions::default())?;
            row += &cell(model, &solution, &motion, &triphasic);
        }
        println!("{row}");
    }
    Ok(())
}

/// " RMS / round trip |" of one solve, or why the round trip failed.
fn cell(model: &Model, solution: &Solution, motion: &myoinverse::Motion, used: &Inputs) -> String {
    let rms = input_rms(solution, used).unwrap_or(f64::NAN);
    match round_trip(model, solution, motion) {
        Ok(trip) => format!(" {rms:>7.4} / {:<12.4} |", trip.max_position_error),
        Err(_) => format!(" {rms:>7.4} / {:<12} |", "failed"),
    }
}
