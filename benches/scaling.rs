//! How the inverse's cost grows with the number of muscles: the planar arm with each muscle
//! copied k times (6, 30, 138, 276 muscles; made by tests/common/synergists.rs), the fast reach
//! at DT = 10 ms (91 samples), next to static mode (no muscle dynamics) and the same model's
//! inverse dynamics and geometry alone (the `GeometryPass`).
//!
//! `cargo bench --bench scaling`; per muscle and sample = reported time / (91 x muscles).
//! `cargo bench --bench scaling -- das3`: DAS3's anteflexion, dynamic against static.
//! `cargo bench --bench scaling -- muscles_in_parallel`: one trial's muscles on two threads.
//! Figures in docs/performance.md.

#[path = "common/discard.rs"]
mod discard;
#[allow(dead_code)]
#[path = "../tests/common/synergists.rs"]
mod synergists;

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use discard::Discard;
use myoinverse::inverse::{solve, solve_into, BoundsPolicy, GeometryPass, InverseOptions};
use myoinverse::muscle::ContractionMethod;
use myoinverse::Motion;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("planar_arm_copies_fast_reach_91_samples");
    group.sample_size(10).measurement_time(Duration::from_secs(5));
    for copies in [1, 5, 23, 46] {
        let model = synergists::planar_arm_copies(copies, 0.003, 11);
        let motion = synergists::fast_reach(&model);
        let n = model.muscles.len();
        group.bench_with_input(BenchmarkId::new("inverse_solve", n), &n, |b, _| {
            b.iter(|| solve(black_box(&model), black_box(&motion), &InverseOptions::default()).unwrap())
        });
        let static_mode = InverseOptions {
            static_mode: true,
            ..Default::default()
        };
        group.bench_with_input(BenchmarkId::new("static_solve", n), &n, |b, _| {
            b.iter(|| solve(black_box(&model), black_box(&motion), &static_mode).unwrap())
        });
        group.bench_with_input(BenchmarkId::new("geometry_and_inverse_dynamics", n), &n, |b, _| {
            b.iter(|| GeometryPass::run(black_box(&model), black_box(&motion)))
        });
    }
    group.finish();
}

/// The CE/SE integrators against each other in one process (ratios robust to the machine's
/// load), at 138 muscles: the default Kutta-Merson (1e-9), the exponential Rosenbrock method
/// (1e-10 m), the stretch quadrature (with every bound, and with the bounds only where needed),
/// the reference Kutta-Merson (1e-12), and static mode.
fn integrators(c: &mut Criterion) {
    let mut group = c.benchmark_group("integrators_138_muscles_fast_reach_91_samples");
    group.sample_size(10).measurement_time(Duration::from_secs(5));
    let model = synergists::planar_arm_copies(23, 0.003, 11);
    let motion = synergists::fast_reach(&model);
    for (name, options) in [
        (
            "kutta_merson",
            InverseOptions {
                contraction: Some(ContractionMethod::KuttaMerson),
                ..Default::default()
            },
        ),
        (
            "exponential_rosenbrock",
            InverseOptions {
                contraction: Some(ContractionMethod::ExponentialRosenbrock),
                ..Default::default()
            },
        ),
        (
            "stretch_quadrature",
            InverseOptions {
                contraction: Some(ContractionMethod::StretchQuadrature),
                ..Default::default()
            },
        ),
        (
            "stretch_quadrature_bounds_needed",
            InverseOptions {
                contraction: Some(ContractionMethod::StretchQuadrature),
                bounds: BoundsPolicy::Needed,
                ..Default::default()
            },
        ),
        (
            "reference_kutta_merson",
            InverseOptions {
                contraction: Some(ContractionMethod::Reference),
                ..Default::default()
            },
        ),
        (
            "static",
            InverseOptions {
                static_mode: true,
                ..Default::default()
            },
        ),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| solve(black_box(&model), black_box(&motion), &options).unwrap())
        });
    }
    group.finish();
}

/// The 138-muscle planar arm on 1,000 samples of 0.5 Hz flexion-extension (the motion of
/// `cargo run --release --example 11_streaming`), with muscle dynamics (the default stretch
/// quadrature) and in static mode, streamed into a sink that keeps nothing: samples/s =
/// 1,000 / reported time, and the dynamic / static ratio of the issue; and with the bounds only
/// where needed (`BoundsPolicy::Needed`, docs/performance.md "Bounds only where needed").
fn slow_flexion(c: &mut Criterion) {
    let mut group = c.benchmark_group("slow_flexion_138_muscles_1000_samples");
    group.sample_size(10).measurement_time(Duration::from_secs(5));
    let model = synergists::planar_arm_copies(23, 0.003, 11);
    let motion = Motion::sinusoid(model.dof_names(), &[0.6, 0.9], &[0.4, 0.5], 0.5, 0.01, 9.99).unwrap();
    for (name, options) in [
        ("dynamics", InverseOptions::default()),
        (
            "dynamics_bounds_needed",
            InverseOptions {
                bounds: BoundsPolicy::Needed,
                ..Default::default()
            },
        ),
        (
            "static",
            InverseOptions {
                static_mode: true,
                ..Default::default()
            },
        ),
    ] {
        // the counts of one solve: CE/SE simulations per muscle and sample, load-sharing rounds
        let d = solve_into(&model, &motion, &options, &mut Discard).unwrap();
        let per = (model.muscles.len() * (motion.samples() - 1)) as f64;
        let t = d.times;
        println!(
            "{name}: {:.3} simulations per muscle and sample ({:.3} in searches), {:.3} load-sharing solves per \
             sample, {} samples with every bound; stages (ms) bounds {:.1} programme {:.1} inverse muscle {:.1} \
             geometry {:.1}",
            d.muscle_simulations as f64 / per,
            d.search_iterations as f64 / per,
            d.load_sharing_solves as f64 / motion.samples() as f64,
            d.bound_fallbacks,
            t.bounds.as_secs_f64() * 1e3,
            t.programme.as_secs_f64() * 1e3,
            t.inverse_muscle.as_secs_f64() * 1e3,
            t.geometry.as_secs_f64() * 1e3,
        );
        group.bench_function(name, |b| {
            b.iter(|| solve_into(black_box(&model), black_box(&motion), &options, &mut Discard).unwrap())
        });
    }
    group.finish();
}

/// DAS3 (138 staged Schutte1993 elements, 11 DOF) on its bundled anteflexion (101 samples at
/// DT = 10 ms), with muscle dynamics (the default: Kutta-Merson for OpenSim's fibres, the
/// Newton active-state search; and the secant search, the default before) and in static mode,
/// in one process, streamed into a sink that keeps nothing: samples/s =
/// 101 / reported time, and the dynamic / static ratio of the row "DAS3 with dynamics".
fn das3_anteflexion(c: &mut Criterion) {
    use myoinverse::shoulder;
    let mut group = c.benchmark_group("das3_anteflexion_101_samples");
    group.sample_size(10).measurement_time(Duration::from_secs(5));
    let model = shoulder::shoulder().unwrap();
    let motion = shoulder::anteflexion(&model).unwrap();
    for (name, options) in [
        ("dynamics", InverseOptions::default()),
        (
            "dynamics_secant_search",
            InverseOptions {
                activation_search: myoinverse::muscle::ActivationSearch::Secant,
                ..Default::default()
            },
        ),
        (
            "static",
            InverseOptions {
                static_mode: true,
                ..Default::default()
            },
        ),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| solve_into(black_box(&model), black_box(&motion), &options, &mut Discard).unwrap())
        });
    }
    group.finish();
}

/// Each sample's muscle stages over the muscles on a pool of two threads
/// (`InverseOptions::parallel_muscles`) against the same solve on one (the pool's own thread,
/// so both pay the same dispatch): the planar arm with 6, 24 and 138 muscles on the fast reach
/// (with dynamics, and at 138 in static mode), and DAS3's anteflexion. The ratio is the speed-up
/// of one trial on two cores; docs/performance.md, "Muscles in parallel within a sample".
fn muscles_in_parallel(c: &mut Criterion) {
    let mut group = c.benchmark_group("muscles_in_parallel");
    group.sample_size(10).measurement_time(Duration::from_secs(4));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let mut cases = Vec::new();
    for copies in [1, 4, 23] {
        let model = synergists::planar_arm_copies(copies, 0.003, 11);
        let motion = synergists::fast_reach(&model);
        cases.push((format!("planar_{}_dynamics", model.muscles.len()), model, motion, false));
    }
    let model = synergists::planar_arm_copies(23, 0.003, 11);
    let motion = synergists::fast_reach(&model);
    cases.push(("planar_138_static".to_string(), model, motion, true));
    let model = myoinverse::shoulder::shoulder().unwrap();
    let motion = myoinverse::shoulder::anteflexion(&model).unwrap();
    cases.push(("das3_anteflexion_dynamics".to_string(), model, motion, false));
    for (name, model, motion, static_mode) in &cases {
        for parallel_muscles in [false, true] {
            let options = InverseOptions {
                static_mode: *static_mode,
                parallel_muscles,
                ..Default::default()
            };
            let id = format!("{name}/{}", if parallel_muscles { "two_threads" } else { "one_thread" });
            group.bench_function(id, |b| {
                b.iter(|| {
                    pool.install(|| solve_into(black_box(model), black_box(motion), &options, &mut Discard).unwrap())
                })
            });
        }
    }
    group.finish();
}

criterion_group!(
    benches,
    bench,
    integrators,
    slow_flexion,
    das3_anteflexion,
    muscles_in_parallel
);
criterion_main!(benches);
