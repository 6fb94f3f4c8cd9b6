//! The inverse's cost against the number of muscles and the number of samples, to show it
//! linear in both (issue 16): solve_into with a sink that keeps nothing, so the result's memory
//! plays no part.
//!
//! - `muscles`: 200 samples of 0.5 Hz flexion-extension at 100 Hz, with muscle dynamics and in
//!   static mode, over 2 (the paper's arm), 6, 30, 138 and 276 muscles (the planar arm with
//!   each muscle copied 1, 5, 23, 46 times, tests/common/synergists.rs);
//! - `samples`: 100, 1,000 and 10,000 samples of the same motion: the planar arm (6 muscles)
//!   with muscle dynamics, its 138-muscle copy in static mode (with dynamics 10,000 samples of
//!   138 muscles take about 40 s per solve, too long for a benchmark's repetitions).
//!
//! `cargo bench --bench scaling_linear`; then `cargo run --release --example 12_scaling_figure`
//! draws the table and the log-log figures of docs/performance.md from criterion's estimates.

#[path = "common/discard.rs"]
mod discard;
#[allow(dead_code)]
#[path = "../tests/common/synergists.rs"]
mod synergists;

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use discard::Discard;
use myoinverse::inverse::{solve_into, InverseOptions};
use myoinverse::{Model, Motion};

/// `samples` samples of 0.5 Hz flexion-extension at 100 Hz for `model` (one or two DOFs).
fn motion(model: &Model, samples: usize) -> Motion {
    let end = (samples - 1) as f64 * 0.01;
    let (mean, amplitude) = if model.dof_names().len() == 1 {
        (vec![0.5], vec![0.3])
    } else {
        (vec![0.6, 0.9], vec![0.4, 0.5])
    };
    Motion::sinusoid(model.dof_names(), &mean, &amplitude, 0.5, 0.01, end).unwrap()
}

fn run(model: &Model, motion: &Motion, options: &InverseOptions) {
    let d = solve_into(black_box(model), black_box(motion), options, &mut Discard).unwrap();
    black_box(d.load_sharing_solves);
}

fn models() -> Vec<Model> {
    let mut models = vec![Model::happee1994_arm()];
    models.extend([1, 5, 23, 46].map(|copies| synergists::planar_arm_copies(copies, 0.003, 11)));
    models
}

fn muscles(c: &mut Criterion) {
    let mut group = c.benchmark_group("muscles");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    let static_mode = InverseOptions {
        static_mode: true,
        ..Default::default()
    };
    for model in models() {
        let n = model.muscles.len();
        let motion = motion(&model, 200);
        group.bench_with_input(BenchmarkId::new("dynamic_200_samples", n), &n, |b, _| {
            b.iter(|| run(&model, &motion, &InverseOptions::default()))
        });
        group.bench_with_input(BenchmarkId::new("static_200_samples", n), &n, |b, _| {
            b.iter(|| run(&model, &motion, &static_mode))
        });
    }
    group.finish();
}

fn samples(c: &mut Criterion) {
    let mut group = c.benchmark_group("samples");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    let static_mode = InverseOptions {
        static_mode: true,
        ..Default::default()
    };
    let planar = synergists::planar_arm_copies(1, 0.0, 11);
    let many = synergists::planar_arm_copies(23, 0.003, 11);
    for s in [100usize, 1_000, 10_000] {
        let (a, b) = (motion(&planar, s), motion(&many, s));
        group.bench_with_input(BenchmarkId::new("dynamic_6_muscles", s), &s, |bench, _| {
            bench.iter(|| run(&planar, &a, &InverseOptions::default()))
        });
        group.bench_with_input(BenchmarkId::new("static_138_muscles", s), &s, |bench, _| {
            bench.iter(|| run(&many, &b, &static_mode))
        });
    }
    group.finish();
}

criterion_group!(benches, muscles, samples);
criterion_main!(benches);
