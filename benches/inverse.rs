//! The per-sample cost of the inverse method on the paper's arm (DT = 10 ms, 71 samples), next to
//! its parts and to one forward simulation of the same movement, all in one process; and the same
//! movement at DT = 1 ms (701 samples), where the speed issue asks for 200,000 samples/s, beside
//! static mode on it as the baseline.
//!
//! `cargo bench --bench inverse`; per-sample figures = reported time / 71 (or / 701).

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use myoinverse::forward::{simulate, Inputs, SimulationOptions};
use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::io::Table;
use myoinverse::muscle::Interval;
use myoinverse::Model;

fn demo_inputs(model: &Model) -> Inputs {
    let table = Table::read(Path::new("models/happee1994_arm.triphasic_inputs.csv")).unwrap();
    Inputs::from_table(&table, &model.muscle_names()).unwrap()
}

fn bench(c: &mut Criterion) {
    let model = Model::happee1994_arm();
    let inputs = demo_inputs(&model);
    let options = SimulationOptions::new(1, 0.01, 0.7);
    let sim = simulate(&model, &inputs, &options).unwrap();
    let mut group = c.benchmark_group("arm_demo_movement_71_samples");
    group.bench_function("inverse_solve", |b| {
        b.iter(|| solve(black_box(&model), black_box(&sim.motion), &InverseOptions::default()).unwrap())
    });
    let clarabel_only = InverseOptions {
        load_sharing: myoinverse::load_sharing::LoadSharingSettings {
            fast_path: false,
            ..Default::default()
        },
        ..Default::default()
    };
    group.bench_function("inverse_solve_clarabel_only", |b| {
        b.iter(|| solve(black_box(&model), black_box(&sim.motion), &clarabel_only).unwrap())
    });
    group.bench_function("forward_simulation", |b| {
        b.iter(|| simulate(&model, black_box(&inputs), &options).unwrap())
    });
    group.finish();

    let fine = SimulationOptions::new(1, 0.001, 0.7);
    let sim_fine = simulate(&model, &inputs, &fine).unwrap();
    assert_eq!(sim_fine.motion.samples(), 701);
    let mut group = c.benchmark_group("arm_demo_movement_dt_1ms_701_samples");
    group.bench_function("inverse_solve", |b| {
        b.iter(|| {
            solve(
                black_box(&model),
                black_box(&sim_fine.motion),
                &InverseOptions::default(),
            )
            .unwrap()
        })
    });
    group.bench_function("static_mode", |b| {
        b.iter(|| {
            solve(
                black_box(&model),
                black_box(&sim_fine.motion),
                &InverseOptions {
                    static_mode: true,
                    ..Default::default()
                },
            )
            .unwrap()
        })
    });
    group.finish();

    // the muscle's share: bounds (2 CE/SE simulations) and one inversion strictly inside them
    let muscle = &model.muscles[0].dynamics;
    let mut history = vec![0.0; muscle.layout().len()];
    muscle.stationary_state(0.3, 0.3, &mut history);
    let mut next = history.clone();
    let interval = Interval {
        history: &history,
        lengths: [0.3, 0.298],
        dt: 0.01,
    };
    let mut work = muscle.new_work();
    let bounds = muscle.dynamic_bounds(&interval, &mut work).unwrap();
    let inside = 0.5 * (bounds.lower + bounds.upper);
    let mut group = c.benchmark_group("one_muscle_one_sample");
    group.bench_function("dynamic_bounds", |b| {
        b.iter(|| muscle.dynamic_bounds(black_box(&interval), &mut work).unwrap())
    });
    // (the work keeps the interval's grid from the bounds, as in the inverse)
    group.bench_function("invert_inside_bounds", |b| {
        b.iter(|| {
            muscle
                .invert(black_box(&interval), &bounds, black_box(inside), &mut work, &mut next)
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
