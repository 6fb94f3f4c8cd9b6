//! # Tutorial 11: long trials in constant memory — streaming a solve row by row
//!
//! `solve` returns a [`Solution`](myoinverse::inverse::Solution) that holds every sample of
//! every muscle: about 250 bytes per muscle and sample, 20 GB for ten minutes of a 138-element
//! shoulder at 1 kHz. `solve_into` hands each finished sample to a `SolutionSink` instead, and
//! keeps only the few samples the muscle states are still being found for (docs/performance.md,
//! "Memory flat in the length of a trial"); `myoinverse solve` streams its files that way.
//!
//! This tutorial (1) writes the 138-muscle planar arm (each of the planar arm's six muscles
//! copied 23 times, attachments jittered by 3 mm) as a model file with two motions, 1,000 and
//! 100,000 samples of 0.5 Hz flexion-extension at 100 Hz, for the command line; and (2) solves
//! the short one with a sink of its own that keeps only each muscle's peak force and the worst
//! residual.
//!
//! Run: `cargo run --release --example 11_streaming` (writes out/tutorial11/), then measure a
//! whole command's peak memory, e.g.
//! `/usr/bin/time -v myoinverse solve out/tutorial11/planar_arm_x23.ron out/tutorial11/motion_100000.csv --static -o out/tutorial11/long.csv`.

#[allow(dead_code)]
#[path = "../tests/common/synergists.rs"]
mod synergists;

use std::path::PathBuf;

use myoinverse::inverse::{solve_into, Diagnostics, InverseOptions, SolutionLayout, SolutionRow, SolutionSink};
use myoinverse::{Model, Motion};

/// A sink that keeps each muscle's peak force (N) and the largest |residual| (N m): memory of
/// one number per muscle, whatever the trial's length.
#[derive(Default)]
struct Peaks {
    names: Vec<String>,
    peak: Vec<f64>,
    worst_residual: f64,
    rows: usize,
}

impl SolutionSink for Peaks {
    fn begin(&mut self, layout: &SolutionLayout) -> myoinverse::Result<()> {
        self.names = layout.muscle_names.clone();
        self.peak = vec![0.0; self.names.len()];
        Ok(())
    }

    fn row(&mut self, row: &SolutionRow<'_>) -> myoinverse::Result<()> {
        for (p, f) in self.peak.iter_mut().zip(row.force) {
            *p = p.max(*f);
        }
        for r in row.residual {
            self.worst_residual = self.worst_residual.max(r.abs());
        }
        self.rows += 1;
        Ok(())
    }

    fn finish(&mut self, diagnostics: &Diagnostics) -> myoinverse::Result<()> {
        println!(
            "{} rows streamed, {} load-sharing solves ({} by the fast path)",
            self.rows, diagnostics.load_sharing_solves, diagnostics.fast_path_solves
        );
        Ok(())
    }
}

fn main() -> myoinverse::Result<()> {
    let out = PathBuf::from("out/tutorial11");
    std::fs::create_dir_all(&out).map_err(|e| myoinverse::Error::io(&out, e))?;

    // (1) the model file (its skeleton, the planar arm's URDF, beside it) and two motions
    let spec = synergists::planar_arm_copies_spec(23, 0.003, 11);
    let text = ron::ser::to_string_pretty(
        &spec,
        ron::ser::PrettyConfig::default().extensions(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES),
    )
    .map_err(|e| myoinverse::Error::invalid(format!("the model as RON: {e}")))?;
    let model_path = out.join("planar_arm_x23.ron");
    myoinverse::io::write_atomic(&model_path, text.as_bytes())?;
    let urdf = out.join("planar_arm.urdf");
    std::fs::copy("models/planar_arm/planar_arm.urdf", &urdf).map_err(|e| myoinverse::Error::io(&urdf, e))?;
    let model = Model::from_file(&model_path)?;
    for samples in [1_000usize, 100_000] {
        let end = (samples - 1) as f64 * 0.01;
        let motion = Motion::sinusoid(model.dof_names(), &[0.6, 0.9], &[0.4, 0.5], 0.5, 0.01, end)?;
        let path = out.join(format!("motion_{samples}.csv"));
        motion.to_table().write(&path)?;
        println!(
            "wrote {} ({} samples, {} muscles)",
            path.display(),
            motion.samples(),
            model.muscles.len()
        );
    }

    // (2) the short motion streamed into a sink of its own
    let motion = Motion::sinusoid(model.dof_names(), &[0.6, 0.9], &[0.4, 0.5], 0.5, 0.01, 9.99)?;
    let mut peaks = Peaks::default();
    let options = InverseOptions {
        static_mode: true,
        ..Default::default()
    };
    solve_into(&model, &motion, &options, &mut peaks)?;
    let (strongest, peak) = peaks
        .peak
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, p)| (peaks.names[i].as_str(), *p))
        .unwrap_or(("none", 0.0));
    println!(
        "static mode: the largest force is {peak:.1} N ({strongest}); largest |residual| {:.1e} N m",
        peaks.worst_residual
    );
    Ok(())
}
