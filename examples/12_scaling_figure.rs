//! The scaling figures and table of docs/performance.md from the estimates of
//! `cargo bench --bench scaling_linear` (criterion's `target/criterion/.../new/estimates.json`):
//! the inverse's cost per sample against the number of muscles, and per solve against the
//! number of samples, as log-log plots (log10 values on linear axes) with the line of slope 1
//! through the first point, and the table printed in Markdown.
//!
//! Run: `cargo bench --bench scaling_linear && cargo run --release --example 12_scaling_figure`
//! (writes docs/img/scaling_muscles.png and docs/img/scaling_samples.png).

use std::path::{Path, PathBuf};

use myoinverse::plot::{plot_curves, PlotOptions, SeriesPanel};
use myoinverse::{Error, Result};

/// The mean time (s) criterion estimated for `group/function/parameter`.
fn estimate(group: &str, function: &str, parameter: usize) -> Result<f64> {
    let path = PathBuf::from(format!(
        "target/criterion/{group}/{function}/{parameter}/new/estimates.json"
    ));
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    // {"mean":{"confidence_interval":{...},"point_estimate":N,...},...}
    let mean = text
        .find("\"mean\"")
        .and_then(|at| text[at..].find("\"point_estimate\":").map(|p| at + p + 17))
        .ok_or_else(|| Error::invalid(format!("{}: no mean estimate", path.display())))?;
    let end = text[mean..]
        .find([',', '}'])
        .ok_or_else(|| Error::invalid(format!("{}: a truncated estimate", path.display())))?;
    let ns: f64 = text[mean..mean + end]
        .trim()
        .parse()
        .map_err(|_| Error::invalid(format!("{}: the mean is not a number", path.display())))?;
    Ok(ns * 1e-9)
}

/// A panel's named curves.
type Series = Vec<(String, Vec<f64>)>;

/// log10 of each value, and the line of slope 1 through the first point.
fn log_series(counts: &[usize], values: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let logs: Vec<f64> = values.iter().map(|v| v.log10()).collect();
    let x0 = (counts[0] as f64).log10();
    let line = counts.iter().map(|&c| logs[0] + (c as f64).log10() - x0).collect();
    (logs, line)
}

fn figure(out: &Path, title: &str, x_label: &str, counts: &[usize], panels: Vec<(&str, Series)>) -> Result<()> {
    let x: Vec<f64> = counts.iter().map(|&c| (c as f64).log10()).collect();
    let panels: Vec<SeriesPanel> = panels
        .into_iter()
        .map(|(label, series)| SeriesPanel {
            y_label: label.to_string(),
            series,
        })
        .collect();
    let options = PlotOptions::default().with_size(1100, 700).with_title(title);
    plot_curves(x_label, &x, &panels, out, &options)?;
    println!("wrote {}", out.display());
    Ok(())
}

fn main() -> Result<()> {
    let muscles = [2usize, 6, 30, 138, 276];
    let samples = [100usize, 1_000, 10_000];
    println!("| muscles | with dynamics, per sample | per muscle and sample | static mode, per sample | per muscle and sample |");
    println!("| --- | --- | --- | --- | --- |");
    let (mut dynamic, mut statics) = (Vec::new(), Vec::new());
    for &n in &muscles {
        let d = estimate("muscles", "dynamic_200_samples", n)? / 200.0;
        let s = estimate("muscles", "static_200_samples", n)? / 200.0;
        println!(
            "| {n} | {:.1} µs | {:.1} µs | {:.2} µs | {:.3} µs |",
            d * 1e6,
            d * 1e6 / n as f64,
            s * 1e6,
            s * 1e6 / n as f64
        );
        dynamic.push(d);
        statics.push(s);
    }
    println!();
    println!(
        "| samples | 6 muscles with dynamics, per solve | per sample | 138 muscles static, per solve | per sample |"
    );
    println!("| --- | --- | --- | --- | --- |");
    let (mut six, mut many) = (Vec::new(), Vec::new());
    for &s in &samples {
        let a = estimate("samples", "dynamic_6_muscles", s)?;
        let b = estimate("samples", "static_138_muscles", s)?;
        println!(
            "| {s} | {:.2} ms | {:.1} µs | {:.2} ms | {:.1} µs |",
            a * 1e3,
            a * 1e6 / s as f64,
            b * 1e3,
            b * 1e6 / s as f64
        );
        six.push(a);
        many.push(b);
    }
    let (d, d1) = log_series(&muscles, &dynamic);
    let (s, s1) = log_series(&muscles, &statics);
    figure(
        Path::new("docs/img/scaling_muscles.png"),
        "The inverse's cost per sample against the number of muscles (200 samples; log-log)",
        "log10 muscles (2, 6, 30, 138, 276)",
        &muscles,
        vec![(
            "log10 s per sample",
            vec![
                ("with muscle dynamics".into(), d),
                ("slope 1".into(), d1),
                ("static mode".into(), s),
                ("slope 1 ".into(), s1),
            ],
        )],
    )?;
    let (a, a1) = log_series(&samples, &six);
    let (b, b1) = log_series(&samples, &many);
    figure(
        Path::new("docs/img/scaling_samples.png"),
        "The inverse's cost per solve against the number of samples (log-log)",
        "log10 samples (100, 1,000, 10,000)",
        &samples,
        vec![(
            "log10 s per solve",
            vec![
                ("6 muscles, dynamics".into(), a),
                ("slope 1".into(), a1),
                ("138 muscles, static".into(), b),
                ("slope 1 ".into(), b1),
            ],
        )],
    )?;
    Ok(())
}
