//! Smoothing measured motion: each method against a known truth (the bundled arm's movement
//! forward-simulated from the reference inputs, plus seeded Gaussian noise of 0.002 rad, at
//! 100 Hz and 1 kHz), the triphasic fit's parameters, the inverse from smoothed angles, and
//! bad input (library and command line).

use std::path::{Path, PathBuf};
use std::process::Command;

use myoinverse::forward::{simulate, Inputs, Simulation, SimulationOptions};
use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::io::Table;
use myoinverse::smoothing::{
    gaussian_noise, smooth_motion, Block, FourierSeries, Lowpass, Period, QuinticSpline, Smoother, Triphasic,
    TriphasicParameters,
};
use myoinverse::{Model, Motion};

const NOISE: f64 = 0.002;

fn reference_inputs(model: &Model) -> Inputs {
    let table = Table::read(Path::new("models/happee1994_arm.reference_inputs.csv")).unwrap();
    Inputs::from_table(&table, &model.muscle_names()).unwrap()
}

/// The arm's movement sampled every `dt` over 0.7 s, and the same with noise.
fn truth_and_noisy(model: &Model, dt: f64) -> (Simulation, Motion) {
    let sim = simulate(model, &reference_inputs(model), &SimulationOptions::new(1, dt, 0.7)).unwrap();
    let mut noisy = sim.motion.clone();
    for (q, e) in noisy
        .position
        .iter_mut()
        .zip(gaussian_noise(42 + (1.0 / dt) as u64, sim.motion.samples(), NOISE))
    {
        *q += e;
    }
    (sim, noisy)
}

fn rms(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len() as f64).sqrt()
}

/// RMS errors of position, velocity, acceleration against the truth.
fn errors(smooth: &Motion, truth: &Motion) -> [f64; 3] {
    [
        rms(&smooth.position, &truth.position),
        rms(&smooth.velocity, &truth.velocity),
        rms(&smooth.acceleration, &truth.acceleration),
    ]
}

fn methods() -> Vec<(&'static str, Box<dyn Smoother>)> {
    vec![
        ("triphasic", Box::new(Triphasic::default())),
        (
            "triphasic T1 >= 20 ms",
            Box::new(Triphasic {
                min_t1: 0.02,
                ..Default::default()
            }),
        ),
        ("spline (GCV)", Box::new(QuinticSpline::default())),
        ("lowpass 10 Hz", Box::new(Lowpass::new(10.0))),
        (
            "fourier 14 mirrored",
            Box::new(FourierSeries {
                harmonics: 14,
                period: Period::Mirrored,
            }),
        ),
    ]
}

/// RMS of two input series where both are known (the last samples' inputs are NaN).
fn input_rms(a: &[f64], b: &[f64]) -> f64 {
    let pairs: Vec<(f64, f64)> = a
        .iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| (*x, *y))
        .collect();
    (pairs.iter().map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / pairs.len() as f64).sqrt()
}

#[test]
fn every_method_recovers_position_velocity_and_acceleration() {
    let model = Model::happee1994_arm();
    // bounds per method and rate: position (rad), velocity (rad/s), acceleration (rad/s^2) RMS
    // (measured: docs/smoothing.md; the bounds are about 1.5 times the measured errors)
    let bounds: [(f64, [[f64; 3]; 5]); 2] = [
        (
            0.01,
            [
                [1.2e-3, 0.10, 11.0],
                [1.4e-3, 0.085, 7.2],
                [1.8e-3, 0.12, 9.0],
                [2.7e-3, 0.15, 11.0],
                [2.5e-3, 0.16, 12.0],
            ],
        ),
        (
            0.001,
            [
                [9e-4, 0.085, 10.0],
                [1.0e-3, 0.08, 7.6],
                [7e-4, 0.055, 4.5],
                [2.7e-3, 0.15, 11.0],
                [2.1e-3, 0.16, 12.0],
            ],
        ),
    ];
    for (dt, limits) in bounds {
        let (sim, noisy) = truth_and_noisy(&model, dt);
        let raw = errors(&noisy, &sim.motion);
        println!("{:.0} Hz: noise {:.4} rad", 1.0 / dt, raw[0]);
        assert!((raw[0] / NOISE - 1.0).abs() < 0.1, "the noise is {} rad", raw[0]);
        for ((name, smoother), limit) in methods().into_iter().zip(limits) {
            let (smooth, reports) = smooth_motion(smoother.as_ref(), &noisy).unwrap();
            let e = errors(&smooth, &sim.motion);
            println!(
                "{:>5.0} Hz {name:22} position {:.2e} rad, velocity {:.3} rad/s, acceleration {:.2} rad/s^2 | {}",
                1.0 / dt,
                e[0],
                e[1],
                e[2],
                reports[0]
            );
            for d in 0..3 {
                assert!(e[d] < limit[d], "{name} at {dt} s: error {e:?} above {limit:?}");
            }
        }
    }
}

/// A movement made by the triphasic model itself, sampled every `dt` over 0.8 s.
fn triphasic_truth() -> TriphasicParameters {
    let block = |height, start, width| Block { height, start, width };
    // contiguous blocks; the last one stops the movement (velocity returns to zero)
    TriphasicParameters {
        initial: 0.1,
        t1: 0.02,
        blocks: [
            block(120.0, 0.20, 0.08),
            block(-150.0, 0.28, 0.08),
            block(60.0, 0.36, 0.04),
        ],
    }
}

#[test]
fn the_triphasic_fit_recovers_t1_and_the_block_timing() {
    let truth = triphasic_truth();
    for dt in [0.01f64, 0.001] {
        let time: Vec<f64> = (0..=(0.8 / dt).round() as usize).map(|j| j as f64 * dt).collect();
        let noise = gaussian_noise(7, time.len(), NOISE);
        let q: Vec<f64> = time
            .iter()
            .zip(&noise)
            .map(|(&t, e)| truth.evaluate(t)[0] + e)
            .collect();
        let (fit, cost, _) = Triphasic::default().fit(&time, &q).unwrap();
        // the fit is a least-squares optimum: no worse than the truth itself
        let truth_cost: f64 = time
            .iter()
            .zip(&q)
            .map(|(&t, v)| (truth.evaluate(t)[0] - v).powi(2))
            .sum();
        assert!(
            cost <= truth_cost * 1.001,
            "cost {cost:.4e} above the truth's {truth_cost:.4e}"
        );
        println!(
            "{:.0} Hz: T1 {:.4} s (truth {:.4}); blocks {:?}",
            1.0 / dt,
            fit.t1,
            truth.t1,
            fit.blocks
        );
        // stated tolerances: T1 within 10 %; the onsets of the agonist and antagonist blocks and
        // the agonist's width within 10 ms; the final burst's centre within 15 ms; the impulses
        // (height x width) of the first two blocks within 15 %. The final burst's height and
        // width apart are not identifiable at this noise (a short high block and a longer low
        // one move the arm alike), so they are not checked.
        assert!(
            (fit.t1 / truth.t1 - 1.0).abs() < 0.1,
            "T1 {} against {}",
            fit.t1,
            truth.t1
        );
        let (f, t) = (&fit.blocks, &truth.blocks);
        for k in 0..2 {
            assert!(
                (f[k].start - t[k].start).abs() < 0.01,
                "block {k} start {} against {}",
                f[k].start,
                t[k].start
            );
            let (fi, ti) = (f[k].height * f[k].width, t[k].height * t[k].width);
            assert!((fi / ti - 1.0).abs() < 0.15, "block {k} impulse {fi} against {ti}");
        }
        assert!(
            (f[0].width - t[0].width).abs() < 0.01,
            "agonist width {} against {}",
            f[0].width,
            t[0].width
        );
        let centre = |b: &Block| b.start + 0.5 * b.width;
        assert!(
            (centre(&f[2]) - centre(&t[2])).abs() < 0.015,
            "final burst at {} against {}",
            centre(&f[2]),
            centre(&t[2])
        );
        // q, q', q'' are the fitted model's: against the truth's
        let worst = time.iter().fold([0.0f64; 3], |mut w, &t| {
            let (a, b) = (fit.evaluate(t), truth.evaluate(t));
            for d in 0..3 {
                w[d] = w[d].max((a[d] - b[d]).abs());
            }
            w
        });
        println!("  largest errors: {worst:?}");
        assert!(worst[0] < 0.003 && worst[1] < 0.1 && worst[2] < 15.0, "{worst:?}");
    }
}

#[test]
fn the_inverse_from_smoothed_noisy_angles_recovers_the_inputs_of_the_clean_motion() {
    let model = Model::happee1994_arm();
    let options = InverseOptions {
        dt: Some(0.01),
        ..Default::default()
    };
    // bounds on the input RMS (-) against the clean motion's inputs, per method and rate
    // measured 0.18, 0.086 and 0.11 at 100 Hz, 0.15, 0.087 and 0.07 at 1 kHz (docs/smoothing.md)
    for (dt, limits) in [(0.01, [0.27, 0.13, 0.17]), (0.001, [0.23, 0.13, 0.11])] {
        let (sim, noisy) = truth_and_noisy(&model, dt);
        let clean = solve(&model, &sim.motion, &options).unwrap();
        let smoothers: [(&str, Box<dyn Smoother>); 3] = [
            ("triphasic", Box::new(Triphasic::default())),
            (
                "triphasic, T1 >= 20 ms",
                Box::new(Triphasic {
                    min_t1: 0.02,
                    ..Default::default()
                }),
            ),
            ("spline", Box::new(QuinticSpline::default())),
        ];
        for ((name, smoother), limit) in smoothers.into_iter().zip(limits) {
            let (smooth, _) = smooth_motion(smoother.as_ref(), &noisy).unwrap();
            let s = solve(&model, &smooth, &options).unwrap();
            assert_eq!(s.time, clean.time);
            assert_eq!(s.input_time, clean.input_time);
            let e = input_rms(&s.input, &clean.input);
            let f = rms(&s.force, &clean.force);
            println!("{:>5.0} Hz {name:10} input RMS {e:.4}, force RMS {f:.1} N", 1.0 / dt);
            assert!(e < limit, "{name} at {dt} s: input RMS {e}");
        }
    }
}

#[test]
fn bad_input_gives_clear_errors_not_panics() {
    let time: Vec<f64> = (0..5).map(|j| j as f64 * 0.01).collect();
    let q = vec![0.0, 0.1, 0.2, 0.3, 0.4];
    let e = QuinticSpline::default().smooth(&time, &q).unwrap_err().to_string();
    assert!(e.contains("at least 6 samples") && e.contains("has 5"), "{e}");
    let e = Triphasic::default().smooth(&time, &q).unwrap_err().to_string();
    assert!(e.contains("at least 22 samples"), "{e}");
    let e = FourierSeries {
        harmonics: 3,
        period: Period::Record,
    }
    .smooth(&time, &q)
    .unwrap_err()
    .to_string();
    assert!(e.contains("samples"), "{e}");

    let mut time: Vec<f64> = (0..40).map(|j| j as f64 * 0.01).collect();
    let q: Vec<f64> = time.iter().map(|t| t * t).collect();
    let e = Lowpass::new(60.0).smooth(&time, &q).unwrap_err().to_string();
    assert!(e.contains("Nyquist frequency 50.0 Hz"), "{e}");
    let e = Lowpass::new(0.0).smooth(&time, &q).unwrap_err().to_string();
    assert!(e.contains("> 0 Hz"), "{e}");
    time[20] += 0.004;
    let e = Lowpass::new(6.0).smooth(&time, &q).unwrap_err().to_string();
    assert!(e.contains("uniform sampling") && e.contains("sample 20"), "{e}");
    // the spline and the triphasic fit take any sampling
    assert!(QuinticSpline::default().smooth(&time, &q).is_ok());
    let mut gap = q.clone();
    gap[7] = f64::NAN;
    let e = QuinticSpline::default().smooth(&time, &gap).unwrap_err().to_string();
    assert!(e.contains("sample 7") && e.contains("--fill-gaps"), "{e}");
}

fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_myoinverse"))
}

fn temp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("myoinverse-smoothing-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// The noisy 100 Hz arm movement as a positions-only CSV; `edit` may change the rows.
fn positions_csv(name: &str, edit: impl Fn(usize, f64, f64) -> String) -> PathBuf {
    let model = Model::happee1994_arm();
    let (_, noisy) = truth_and_noisy(&model, 0.01);
    let mut text = String::from("time,shoulder\n");
    for j in 0..noisy.samples() {
        text.push_str(&edit(j, noisy.time[j], noisy.position[j]));
    }
    temp(name, &text)
}

fn run(args: &[&str], paths: &[&Path]) -> (bool, String, String) {
    let mut c = binary();
    c.args(args);
    for p in paths {
        c.arg(p);
    }
    let out = c.output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_command_line_smooths_and_solves_from_positions_only() {
    let motion = positions_csv("m.csv", |_, t, q| format!("{t},{q}\n"));
    let out = temp("s.csv", "");
    let (ok, stdout, stderr) = run(&["smooth", "--method", "triphasic", "-o"], &[&out, &motion]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("T1 =") && stdout.contains("RMS residual"), "{stdout}");
    let t = Table::read(&out).unwrap();
    assert!(t.column("shoulder.acc").is_some() && t.column("shoulder.measured").is_some());

    // without smoothing the error names both options
    let (ok, _, stderr) = run(&["solve", "happee1994_arm", "-o"], &[&out, &motion]);
    assert!(!ok);
    assert!(
        stderr.contains("--smooth") && stderr.contains("--lowpass") && stderr.contains("shoulder.vel"),
        "{stderr}"
    );
    for options in [
        &["--smooth", "spline"][..],
        &["--lowpass", "10"],
        &["--smooth", "fourier", "--harmonics", "14", "--mirrored"],
    ] {
        let mut args = vec!["solve", "happee1994_arm"];
        args.extend_from_slice(options);
        args.push("-o");
        let (ok, stdout, stderr) = run(&args, &[&out, &motion]);
        assert!(ok, "{options:?}: {stderr}");
        // the smoother's report is in the solution's summary (Diagnostics::smoothing)
        assert!(
            stdout
                .lines()
                .any(|l| l.starts_with("smoothed") && l.contains("shoulder: ")),
            "{stdout}"
        );
        assert!(Table::read(&out).unwrap().column("anteflexor.input").is_some());
    }
}

#[test]
fn the_command_line_explains_bad_smoothing_input() {
    let out = temp("bad-out.csv", "");
    let motion = positions_csv("m2.csv", |_, t, q| format!("{t},{q}\n"));
    let (ok, _, stderr) = run(
        &["smooth", "--method", "lowpass", "--cutoff", "80", "-o"],
        &[&out, &motion],
    );
    assert!(
        !ok && stderr.contains("Nyquist") && stderr.contains("`shoulder`"),
        "{stderr}"
    );
    let (ok, _, stderr) = run(&["smooth", "--method", "lowpass", "-o"], &[&out, &motion]);
    assert!(!ok && stderr.contains("--cutoff"), "{stderr}");
    let (ok, _, stderr) = run(
        &["smooth", "--method", "spline", "--harmonics", "3", "-o"],
        &[&out, &motion],
    );
    assert!(!ok && stderr.contains("does not apply"), "{stderr}");
    let (ok, _, stderr) = run(&["smooth", "--method", "bspline", "-o"], &[&out, &motion]);
    assert!(!ok && stderr.contains("unknown smoothing method"), "{stderr}");

    // a gap of two samples: refused at its line and column, filled with --fill-gaps
    let gappy = positions_csv("gap.csv", |j, t, q| {
        if j == 30 || j == 31 {
            format!("{t},\n")
        } else {
            format!("{t},{q}\n")
        }
    });
    let (ok, _, stderr) = run(&["smooth", "-o"], &[&out, &gappy]);
    assert!(
        !ok && stderr.contains("gap.csv:32:2:") && stderr.contains("--fill-gaps"),
        "{stderr}"
    );
    let (ok, stdout, stderr) = run(&["smooth", "--fill-gaps", "0.05", "-o"], &[&out, &gappy]);
    assert!(ok && stdout.contains("filled 2 missing value(s)"), "{stdout} {stderr}");
    let (ok, _, stderr) = run(&["smooth", "--fill-gaps", "0.02", "-o"], &[&out, &gappy]);
    assert!(!ok && stderr.contains("longer than"), "{stderr}");

    // too few samples, and non-uniform sampling for the filter
    let short = temp("short.csv", "time,shoulder\n0,0\n0.01,0.1\n0.02,0.2\n");
    let (ok, _, stderr) = run(
        &["solve", "happee1994_arm", "--smooth", "spline", "-o"],
        &[&out, &short],
    );
    assert!(!ok && stderr.contains("at least 6 samples"), "{stderr}");
    let uneven = positions_csv("uneven.csv", |j, t, q| {
        format!("{},{q}\n", if j == 10 { t + 0.004 } else { t })
    });
    let (ok, _, stderr) = run(&["solve", "happee1994_arm", "--lowpass", "6", "-o"], &[&out, &uneven]);
    assert!(!ok && stderr.contains("uniform sampling"), "{stderr}");
}
