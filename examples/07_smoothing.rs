//! # Tutorial 7: smoothing a measured movement before the inverse (the paper's Figs. 5 and 6)
//!
//! Inverse dynamics differentiates the measured angle twice, and the inverse muscle model
//! differentiates the force again (the rate of force is what the contraction dynamics
//! limit). Noise of a few milliradians, harmless in the angle, becomes tens of rad/s^2 in the
//! acceleration and wild neural inputs. So measured angles must be smoothed first. This
//! example makes a "measurement" with a known truth and compares the methods:
//!
//! 1. **The measurement.** The bundled arm is forward-simulated from the reference inputs
//!    (the paper's test data) and Gaussian noise of 0.002 rad (a good video system) from a
//!    seeded generator is added, sampled at 100 Hz (pass `1000` for 1 kHz).
//! 2. **The smoothers** (`myoinverse::smoothing`, one `Smoother` trait): the paper's
//!    triphasic movement model (three blocks through a fifth-order filter, fitted by
//!    Gauss-Newton with a Levenberg-Marquardt term), Woltring's quintic spline with the
//!    smoothing chosen by generalised cross-validation (the default of `--smooth`) or from a
//!    known noise variance, OpenSim's zero-lag Butterworth low-pass then spline
//!    (`--lowpass 6`), and a Fourier series of the mirrored record. Each reports what it chose
//!    and its RMS residual.
//! 3. **The inverse** with muscle dynamics from each smoothed motion, against the inverse of
//!    the clean motion: the RMS of the estimated inputs, and the table of position, velocity
//!    and acceleration errors.
//! 4. **The final hold.** Force can fall only as fast as the active state decays, so every
//!    wiggle of leftover acceleration noise in the hold is met by the antagonist, which then
//!    has to be balanced by the agonist: co-contraction builds up and the summed force climbs
//!    while the arm is at rest. The table's last column shows it (summed force over the hold,
//!    against the clean motion's). Smoothing that knows the movement is over avoids it: the
//!    triphasic model has zero acceleration once its filter has settled. Its T1 matters: fitted
//!    freely it comes out at 6-9 ms, faster than the muscles' excitation (40 ms) and activation
//!    (10 ms) dynamics can follow, which costs spikes in the inputs; bounded below at 20 ms
//!    (`min_t1`, `--min-t1 0.02`) it fits as well, its inputs are as close as the spline's and its
//!    hold is like the clean motion's. A spline that smooths more (fewer degrees of freedom) or a low cutoff
//!    also calms the hold, but distorts the fast movement itself (their position errors).
//! 5. **The figure** (like the paper's Fig. 6): acceleration, both estimated inputs and the
//!    summed force per method, the clean motion's in black, in out/tutorial7/figure6.png.
//!
//! Run: `cargo run --release --example 07_smoothing -- [RATE_HZ] [OUT_DIR]` (default 100 and
//! out/tutorial7). The command-line equivalent: `myoinverse solve happee1994_arm angles.csv
//! --smooth triphasic --min-t1 0.02 -o solution.csv`. Details and measured figures: docs/smoothing.md.

use std::path::{Path, PathBuf};

use myoinverse::forward::{simulate, Inputs, SimulationOptions};
use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::io::Table;
use myoinverse::smoothing::{
    gaussian_noise, smooth_motion, FourierSeries, Lowpass, Period, QuinticSpline, Selection, Smoother, Triphasic,
};
use myoinverse::{Error, Model, Motion, Result};
use plotters::prelude::*;
use plotters::style::register_font;

const NOISE: f64 = 0.002;
/// The final hold: after the movement has come to rest (s).
const HOLD: f64 = 0.5;

fn rms(a: &[f64], b: &[f64]) -> f64 {
    let pairs: Vec<f64> = a
        .iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| x - y)
        .collect();
    (pairs.iter().map(|d| d * d).sum::<f64>() / pairs.len().max(1) as f64).sqrt()
}

/// One method's results for the table and the figure.
struct Row {
    label: String,
    motion: Motion,
    input: Vec<f64>,
    input_time: Vec<f64>,
    summed_force: Vec<(f64, f64)>,
}

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let rate: f64 = args
        .next()
        .map_or(Ok(100.0), |a| a.parse())
        .map_err(|_| Error::invalid("RATE_HZ must be a number"))?;
    let out = PathBuf::from(args.next().unwrap_or_else(|| "out/tutorial7".into()));
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;

    // 1. the measurement: a known truth plus noise
    let model = Model::happee1994_arm();
    let muscles = model.muscle_names();
    let inputs = Inputs::from_table(
        &Table::read(Path::new("models/happee1994_arm.reference_inputs.csv"))?,
        &muscles,
    )?;
    let truth = simulate(&model, &inputs, &SimulationOptions::new(1, 1.0 / rate, 0.7))?.motion;
    let mut measured = truth.clone();
    for (q, e) in measured
        .position
        .iter_mut()
        .zip(gaussian_noise(2026, truth.samples(), NOISE))
    {
        *q += e;
    }

    // 3. the inverse at the paper's DT of 10 ms, from the clean motion (the target) ...
    let options = InverseOptions {
        dt: Some(0.01),
        ..Default::default()
    };
    let n = muscles.len();
    let summed = |force: &[f64], time: &[f64]| -> Vec<(f64, f64)> {
        time.iter()
            .enumerate()
            .map(|(j, &t)| (t, force[j * n..(j + 1) * n].iter().sum()))
            .collect()
    };
    let clean = solve(&model, &truth, &options)?;
    let hold_mean = |s: &[(f64, f64)]| {
        let v: Vec<f64> = s.iter().filter(|(t, _)| *t >= HOLD).map(|p| p.1).collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    let clean_sum = summed(&clean.force, &clean.time);

    // 2. ... and from each smoothed measurement
    let smoothers: Vec<(&str, Box<dyn Smoother>)> = vec![
        ("triphasic model", Box::new(Triphasic::default())),
        (
            "triphasic, T1 >= 20 ms",
            Box::new(Triphasic {
                min_t1: 0.02,
                ..Default::default()
            }),
        ),
        ("spline, GCV", Box::new(QuinticSpline::default())),
        (
            "spline, noise variance",
            Box::new(QuinticSpline {
                selection: Selection::Variance(NOISE * NOISE),
            }),
        ),
        ("lowpass 6 Hz + spline", Box::new(Lowpass::new(6.0))),
        (
            "spline, 14 dof",
            Box::new(QuinticSpline {
                selection: Selection::DegreesOfFreedom(14.0),
            }),
        ),
        ("lowpass 12 Hz + spline", Box::new(Lowpass::new(12.0))),
        (
            "fourier 14, mirrored",
            Box::new(FourierSeries {
                harmonics: 14,
                period: Period::Mirrored,
            }),
        ),
    ];
    println!(
        "{rate:.0} Hz, noise {NOISE} rad; the inverse at DT = 10 ms; clean summed force in the hold {:.0} N\n",
        hold_mean(&clean_sum)
    );
    println!(
        "{:24} {:>10} {:>10} {:>12} {:>10} {:>14}",
        "method", "q (rad)", "q' (rad/s)", "q'' (rad/s2)", "input RMS", "hold force (N)"
    );
    let mut rows = Vec::new();
    for (label, smoother) in smoothers {
        let (motion, reports) = smooth_motion(smoother.as_ref(), &measured)?;
        let s = solve(&model, &motion, &options)?;
        let sum = summed(&s.force, &s.time);
        println!(
            "{label:24} {:>10.2e} {:>10.3} {:>12.2} {:>10.3} {:>14.0}",
            rms(&motion.position, &truth.position),
            rms(&motion.velocity, &truth.velocity),
            rms(&motion.acceleration, &truth.acceleration),
            rms(&s.input, &clean.input),
            hold_mean(&sum)
        );
        println!("    {}", reports[0]);
        rows.push(Row {
            label: label.to_string(),
            motion,
            input: s.input,
            input_time: s.input_time,
            summed_force: sum,
        });
    }
    let clean_row = Row {
        label: "clean motion".into(),
        motion: truth,
        input: clean.input,
        input_time: clean.input_time,
        summed_force: clean_sum,
    };
    let figure = out.join("figure6.png");
    plot(&clean_row, &rows, &muscles, &figure)?;
    println!("\nwrote {}", figure.display());
    Ok(())
}

/// Four panels over time: acceleration, the two inputs, the summed force; clean in black.
fn plot(clean: &Row, rows: &[Row], muscles: &[String], path: &Path) -> Result<()> {
    let failed = |e: &dyn std::fmt::Display| Error::invalid(format!("figure {}: {e}", path.display()));
    register_font(
        "sans-serif",
        FontStyle::Normal,
        include_bytes!("../assets/DejaVuSans.ttf"),
    )
    .map_err(|_| failed(&"the embedded font could not be read"))?;
    let root = BitMapBackend::new(path, (900, 1100)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| failed(&e))?;
    let panels = root.split_evenly((4, 1));
    let colours = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(23, 190, 207),
        RGBColor(188, 189, 34),
    ];
    let n = muscles.len();
    type Series = dyn Fn(&Row) -> Vec<(f64, f64)>;
    let acceleration: Box<Series> = Box::new(|r: &Row| {
        r.motion
            .time
            .iter()
            .copied()
            .zip(r.motion.acceleration.iter().copied())
            .collect()
    });
    let input = |i: usize| -> Box<Series> {
        Box::new(move |r: &Row| {
            r.input_time
                .iter()
                .enumerate()
                .map(|(j, &t)| (t, r.input[j * n + i]))
                .filter(|p| p.1.is_finite())
                .collect()
        })
    };
    let force: Box<Series> = Box::new(|r: &Row| r.summed_force.clone());
    let series: [(String, Box<Series>); 4] = [
        ("acceleration (rad/s^2)".into(), acceleration),
        (format!("input {} (-)", muscles[0]), input(0)),
        (format!("input {} (-)", muscles[1]), input(1)),
        ("summed force (N)".into(), force),
    ];
    for (p, (panel, (label, get))) in panels.iter().zip(series.iter()).enumerate() {
        let all: Vec<Vec<(f64, f64)>> = std::iter::once(clean).chain(rows).map(&**get).collect();
        let (lo, hi) = all
            .iter()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &(_, v)| {
                (a.min(v), b.max(v))
            });
        let pad = 0.05 * (hi - lo).max(1e-9);
        let mut chart = ChartBuilder::on(panel)
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..0.7, (lo - pad)..(hi + pad))
            .map_err(|e| failed(&e))?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc(label.as_str())
            .label_style(("sans-serif", 11))
            .draw()
            .map_err(|e| failed(&e))?;
        for (k, (row, points)) in std::iter::once(clean).chain(rows).zip(all).enumerate() {
            let colour = if k == 0 {
                BLACK
            } else {
                colours[(k - 1) % colours.len()]
            };
            let drawn = chart
                .draw_series(LineSeries::new(points, colour.stroke_width(if k == 0 { 3 } else { 1 })))
                .map_err(|e| failed(&e))?;
            if p == 0 {
                drawn
                    .label(row.label.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2)));
            }
        }
        if p == 0 {
            chart
                .configure_series_labels()
                .label_font(("sans-serif", 11))
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(|e| failed(&e))?;
        }
    }
    root.present().map_err(|e| failed(&e))?;
    Ok(())
}
