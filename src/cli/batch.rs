//! `myoinverse solve MODEL MOTION... -o DIR`: many trials of one model, solved in parallel over
//! the machine's cores (rayon), each written to `DIR/<motion's stem>.solution.csv`, with a
//! progress bar and a summary table. Each trial is solved alone, so its file does not depend on
//! the number of threads or on the other trials.

use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};
use myoinverse::inverse::{solve_into, InverseOptions};
use myoinverse::{Error, Model, Result};
use rayon::prelude::*;

use super::smooth::{self, SolveSmoothing};
use super::Outcome;

/// One trial's result, for the summary table.
struct Trial {
    samples: usize,
    infeasible: usize,
    faults: usize,
    max_residual: f64,
    time: Duration,
}

/// Solves every motion in `motions` on `model`, writing into the folder `out`.
pub(super) fn run(
    model: &Model,
    motions: &[PathBuf],
    out: &Path,
    options: &InverseOptions,
    smoothing: &SolveSmoothing,
) -> Result<Outcome> {
    let outputs = output_names(motions, out)?;
    super::create_dir(out)?;
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(motions.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} {elapsed:>4} [{bar:24}] {pos}/{len} trials")
            .map_err(|e| Error::invalid(format!("progress bar: {e}")))?
            .progress_chars("=> "),
    );
    let results: Vec<Result<Trial>> = motions
        .par_iter()
        .zip(&outputs)
        .map(|(motion, output)| {
            let start = Instant::now();
            let trial = (|| {
                let (motion, reports) = smooth::solve_motion(motion, model, smoothing)?;
                // streamed: a trial's memory does not grow with its samples
                let mut writer = super::solution_file::SolutionWriter::new(output, options.static_mode);
                let mut d = solve_into(model, &motion, options, &mut writer)?;
                d.smoothing = reports;
                let samples = writer.extent().0;
                writer.commit()?;
                Ok(Trial {
                    samples,
                    infeasible: d.infeasible.len(),
                    faults: d.faults.len(),
                    max_residual: d.max_residual,
                    time: start.elapsed(),
                })
            })();
            bar.inc(1);
            trial
        })
        .collect();
    bar.finish_and_clear();
    println!(
        "{:<28} {:>8} {:>11} {:>7} {:>14} {:>10}",
        "trial", "samples", "infeasible", "faults", "max |residual|", "time (ms)"
    );
    let mut failed = Vec::new();
    let mut degraded = false;
    for (motion, result) in motions.iter().zip(&results) {
        let name = stem(motion);
        match result {
            Ok(t) => {
                degraded |= t.infeasible > 0 || t.faults > 0;
                println!(
                    "{name:<28} {:>8} {:>11} {:>7} {:>10.2e} N m {:>10.1}",
                    t.samples,
                    t.infeasible,
                    t.faults,
                    t.max_residual,
                    t.time.as_secs_f64() * 1e3
                );
            }
            Err(e) => {
                println!("{name:<28} error: {e}");
                failed.push(format!("{}: {e}", motion.display()));
            }
        }
    }
    println!(
        "wrote {} of {} solution(s) into {}",
        results.iter().filter(|r| r.is_ok()).count(),
        motions.len(),
        out.display()
    );
    if !failed.is_empty() {
        return Err(Error::invalid(format!(
            "{} of {} trial(s) failed (the others were written): {}",
            failed.len(),
            motions.len(),
            failed.join("; ")
        )));
    }
    Ok(if degraded { Outcome::Degraded } else { Outcome::Clean })
}

/// A motion file's name without its extension.
fn stem(path: &Path) -> String {
    path.file_stem()
        .map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into_owned())
}

/// `out/<stem>.solution.csv` per motion; two motions of one stem are an error (one would
/// overwrite the other).
fn output_names(motions: &[PathBuf], out: &Path) -> Result<Vec<PathBuf>> {
    let mut names: Vec<String> = Vec::with_capacity(motions.len());
    for m in motions {
        let s = stem(m);
        if let Some(first) = names.iter().position(|n| *n == s) {
            return Err(Error::invalid(format!(
                "{} and {} have the same name `{s}`: their solutions would overwrite each other in {}",
                motions[first].display(),
                m.display(),
                out.display()
            )));
        }
        names.push(s);
    }
    Ok(names.iter().map(|s| out.join(format!("{s}.solution.csv"))).collect())
}
