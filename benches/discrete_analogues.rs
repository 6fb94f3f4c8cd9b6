//! The cost of each discrete analogue: the whole inverse on the demo movement (the bundled
//! reference inputs simulated at DT) at DT = 10 ms and 1 ms, paper against path (whose CE/SE
//! stage evaluates A(t) along its closed-form path), in one process.
//!
//! `cargo bench --bench discrete_analogues`; compare the ratios path / paper at each DT.

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use myoinverse::forward::{simulate, Inputs, SimulationOptions};
use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::io::Table;
use myoinverse::muscle::DiscreteAnalogue;
use myoinverse::Model;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("demo_inverse_by_analogue");
    group.sample_size(10);
    for dt in [0.01, 0.001] {
        for analogue in [
            DiscreteAnalogue::Paper,
            DiscreteAnalogue::Switching,
            DiscreteAnalogue::Path,
        ] {
            let model = Model::load_with_discrete("happee1994_arm", analogue).unwrap();
            let table = Table::read(Path::new("models/happee1994_arm.reference_inputs.csv")).unwrap();
            let inputs = Inputs::from_table(&table, &model.muscle_names()).unwrap();
            let motion = simulate(&model, &inputs, &SimulationOptions::new(1, dt, 0.7))
                .unwrap()
                .motion;
            group.bench_function(format!("{}_dt_{}ms", analogue.name(), dt * 1e3), |b| {
                b.iter(|| solve(black_box(&model), black_box(&motion), &InverseOptions::default()).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
