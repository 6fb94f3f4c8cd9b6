//! Tutorial: one movement, five load-sharing criteria.
//!
//! The four-synergist elbow (models/four_synergists.ron: flexors with moment arms of 5, 4, 3
//! and 2 cm and an extensor) makes a flexion driven by neural inputs we choose; the inverse
//! method then recovers the forces with five criteria, swapped with `Model::with_criterion`
//! exactly as `solve --criterion '<RON>'` does on the command line. Writes a figure of the
//! forces side by side and prints a table.
//!
//! Run: `cargo run --release --example 04_criteria -- [out_dir]` (default out/tutorial4).

use std::path::PathBuf;
use std::time::Instant;

use myoinverse::criterion::CriterionSpec;
use myoinverse::forward::{simulate, Inputs, SimulationOptions};
use myoinverse::inverse::{solve, InverseOptions, Solution};
use myoinverse::{Error, Model, Result};
use plotters::prelude::*;
use plotters::style::register_font;

const CRITERIA: [(&str, &str); 5] = [
    ("p = 1 (LP)", "power(p: 1.0)"),
    ("p = 2 (the paper)", "power(p: 2.0)"),
    ("p = 3, stress", "power(p: 3.0, normalise: stress)"),
    ("min/max of F/Fmax", "min_max()"),
    (
        "activation + CE power",
        "sum([(1.0, activation(weights: volume)), (0.002, mechanical_power())])",
    ),
];

fn main() -> Result<()> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "out/tutorial4".into()));
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/four_synergists.ron");
    let model = Model::from_file(path)?;
    // the movement: a flexion burst, then a hold; made by simulating inputs we choose
    let time = vec![0.0, 0.05, 0.15, 0.3, 0.5];
    let level = [0.02, 0.4, 0.25, 0.15, 0.15];
    let values = level
        .iter()
        .flat_map(|&u| [u, 0.8 * u, 0.6 * u, 0.4 * u, 0.03])
        .collect();
    let inputs = Inputs {
        muscle_names: model.muscle_names(),
        time,
        values,
    };
    let motion = simulate(&model, &inputs, &SimulationOptions::new(1, 0.005, 0.5))?.motion;

    println!(
        "{:<24} {:>6} {:>34} {:>10} {:>10} {:>9}",
        "criterion", "active", "mean force (N) a / b / c / d / ext", "max |res|", "per sample", "flagged"
    );
    let mut solutions = Vec::new();
    for (label, text) in CRITERIA {
        let m = Model::from_file(path)?.with_criterion(CriterionSpec::parse(text)?)?;
        let start = Instant::now();
        let s = solve(&m, &motion, &InverseOptions::default())?;
        let per_sample = start.elapsed().as_secs_f64() / s.samples() as f64;
        let n = s.muscle_names.len();
        let mean: Vec<f64> = (0..n)
            .map(|i| (0..s.samples()).map(|j| s.at(&s.force, j, i)).sum::<f64>() / s.samples() as f64)
            .collect();
        // muscles above their lower bound by 1 N at the peak of the net torque
        let peak = (0..s.samples())
            .max_by(|&a, &b| s.torque[a].abs().total_cmp(&s.torque[b].abs()))
            .unwrap_or(0);
        let active = (0..n)
            .filter(|&i| s.at(&s.force, peak, i) > s.at(&s.force_lb, peak, i) + 1.0)
            .count();
        let flagged = s.diagnostics.infeasible.len() + s.diagnostics.inaccurate;
        let means: Vec<String> = mean.iter().map(|f| format!("{f:.0}")).collect();
        println!(
            "{label:<24} {active:>6} {:>34} {:>10.1e} {:>7.2} ms {flagged:>9}",
            means.join(" / "),
            s.diagnostics.max_residual,
            1e3 * per_sample
        );
        solutions.push((label, s));
    }
    let figure = out.join("criteria_forces.svg");
    plot(&solutions, &figure)?;
    println!("figure     {}", figure.display());
    Ok(())
}

/// One panel per criterion: every muscle's force over time.
fn plot(solutions: &[(&str, Solution)], path: &std::path::Path) -> Result<()> {
    let failed = |e: &dyn std::fmt::Display| Error::invalid(format!("figure {}: {e}", path.display()));
    register_font(
        "sans-serif",
        FontStyle::Normal,
        include_bytes!("../assets/DejaVuSans.ttf"),
    )
    .map_err(|_| failed(&"the embedded font could not be read"))?;
    let root = SVGBackend::new(path, (300 * solutions.len() as u32, 340)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| failed(&e))?;
    let panels = root.split_evenly((1, solutions.len()));
    let top = solutions
        .iter()
        .flat_map(|(_, s)| s.force.iter().copied())
        .fold(1.0, f64::max)
        * 1.05;
    let colours = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(120, 120, 120),
    ];
    for (panel, (label, s)) in panels.iter().zip(solutions) {
        let t_end = *s.time.last().unwrap_or(&1.0);
        let mut chart = ChartBuilder::on(panel)
            .caption(*label, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(45)
            .build_cartesian_2d(0.0..t_end, 0.0..top)
            .map_err(|e| failed(&e))?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("force (N)")
            .label_style(("sans-serif", 11))
            .draw()
            .map_err(|e| failed(&e))?;
        for (i, name) in s.muscle_names.iter().enumerate() {
            let colour = colours[i % colours.len()];
            let points = (0..s.samples()).map(|j| (s.time[j], s.at(&s.force, j, i)));
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                .map_err(|e| failed(&e))?
                .label(name.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 11))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| failed(&e))?;
    }
    root.present().map_err(|e| failed(&e))?;
    Ok(())
}
