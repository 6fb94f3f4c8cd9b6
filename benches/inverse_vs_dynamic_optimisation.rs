//! The paper's cost comparison (eqs. 5 and 6): the inverse method against dynamic optimisation
//! on the same movement, in one process.
//!
//! The movement is the demo's: the bundled reference inputs simulated at DT = 10 ms over
//! 0 .. 0.7 s. The inverse method solves it (criterion loop, then a median of 21 solves). The
//! dynamic optimisation that made those inputs (target 1.0 rad, weight 1e5, 50 nodal inputs)
//! takes seconds, too long for a criterion loop, so the loop times a short run of
//! `SHORT_ITERATIONS` iterations from u = 0, and the ratio comes from two figures:
//!
//! * **measured**: the full run, once, in this process (skip it with `MYOINVERSE_BENCH_QUICK=1`):
//!   its iterations and whole-movement simulations are counted, not assumed (the bundled inputs
//!   took 62 iterations, 3170 simulations when they were made, models/README.md; the integrator
//!   has changed since, and the count with it);
//! * **derived**: `wall(short) / simulations(short) * simulations(full)`, with simulations(full)
//!   the measured run's count and the paper's eq. 6, Iter (N NT + 1) with Iter = 40 and N, NT
//!   from the model and the nodes (40 x 51 = 2040 for the bundled arm). An estimate: the cost of
//!   a simulation varies with the inputs (stronger bursts need more integration steps) and with
//!   the machine's load.
//!
//! `cargo bench --bench inverse_vs_dynamic_optimisation`; `RAYON_NUM_THREADS=1` for the ratio of
//! CPU times (both methods on one core).

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use criterion::Criterion;
use myoinverse::forward::{simulate, Inputs, SimulationOptions};
use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::io::Table;
use myoinverse::optimise::{optimise, DynamicOptimisation};
use myoinverse::Model;

const SHORT_ITERATIONS: usize = 2;
/// The paper's iteration count in eq. 6.
const PAPER_ITERATIONS: f64 = 40.0;

fn median_seconds(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[runs / 2]
}

fn main() {
    let model = Model::happee1994_arm();
    let table = Table::read(Path::new("models/happee1994_arm.reference_inputs.csv")).expect("bundled inputs");
    let inputs = Inputs::from_table(&table, &model.muscle_names()).expect("bundled inputs");
    let motion = simulate(&model, &inputs, &SimulationOptions::new(1, 0.01, 0.7))
        .expect("simulation")
        .motion;
    let spec = DynamicOptimisation::paper("shoulder", 1.0);
    let mut short = spec.clone();
    short.solver.max_iterations = SHORT_ITERATIONS;

    let mut c = Criterion::default().configure_from_args().sample_size(10);
    let mut group = c.benchmark_group("inverse_vs_dynamic_optimisation");
    group.bench_function("inverse_solve_71_samples", |b| {
        b.iter(|| solve(black_box(&model), black_box(&motion), &InverseOptions::default()).unwrap())
    });
    group.bench_function("dynamic_optimisation_2_iterations", |b| {
        b.iter(|| optimise(black_box(&model), &short, |_| true).unwrap())
    });
    group.finish();

    // the figures for the ratio, measured here (medians) so that they can be printed
    let solution = solve(&model, &motion, &InverseOptions::default()).unwrap();
    let t_inverse = median_seconds(21, || {
        black_box(solve(&model, &motion, &InverseOptions::default()).unwrap());
    });
    let short_report = optimise(&model, &short, |_| true).unwrap();
    let t_short = median_seconds(5, || {
        black_box(optimise(&model, &short, |_| true).unwrap());
    });
    let per_simulation = t_short / short_report.simulations as f64;
    let d = &solution.diagnostics;
    let intervals = (motion.samples() - 1) as f64;
    let n = model.muscles.len() as f64;
    println!("\n== inverse method against dynamic optimisation (paper eqs. 5 and 6) ==");
    println!(
        "movement: {} samples at DT = 10 ms, {} muscles, 50 nodal inputs; the optimiser's Jacobian on {} thread(s) \
         (RAYON_NUM_THREADS), the inverse on one",
        motion.samples(),
        model.muscles.len(),
        rayon::current_num_threads()
    );
    println!(
        "inverse:      {:.3} ms wall; {} limb evaluations (= 1 limb simulation), {} CE/SE interval simulations \
         (= {:.2} whole-movement muscle simulations, {:.2} per muscle), {} load-sharing solves",
        t_inverse * 1e3,
        d.limb_evaluations,
        d.muscle_simulations,
        d.muscle_simulations as f64 / intervals,
        d.muscle_simulations as f64 / intervals / n,
        d.load_sharing_solves
    );
    println!(
        "optimiser:    {SHORT_ITERATIONS} iterations, {} simulations in {:.3} s wall = {:.3} ms per whole-movement simulation",
        short_report.simulations,
        t_short,
        per_simulation * 1e3
    );
    // eq. 6: Iter (N NT + 1) whole-movement simulations, N muscles, NT nodal inputs each
    let paper_simulations = PAPER_ITERATIONS * (n * spec.nodes.len() as f64 + 1.0);
    let mut runs = vec![(
        format!("paper eq. 6 ({PAPER_ITERATIONS} iterations)"),
        paper_simulations,
    )];
    let full = if std::env::var("MYOINVERSE_BENCH_QUICK").is_ok_and(|v| v == "1") {
        None
    } else {
        let start = Instant::now();
        let report = optimise(&model, &spec, |_| true).unwrap();
        let wall = start.elapsed().as_secs_f64();
        runs.insert(
            0,
            (
                format!("full run ({} iterations, counted)", report.iterations),
                report.simulations as f64,
            ),
        );
        Some((report, wall))
    };
    for (label, sims) in &runs {
        let t_full = per_simulation * sims;
        println!(
            "{label}: {sims} limb + {} muscle simulations, {:.2} s wall (derived) => wall ratio {:.0}, \
             limb-simulation ratio {sims}, muscle-simulation ratio {:.0}",
            sims * n,
            t_full,
            t_full / t_inverse,
            sims * n / (d.muscle_simulations as f64 / intervals)
        );
    }
    if let Some((full, t_full)) = full {
        let per_simulation = t_full / full.simulations as f64;
        println!(
            "full run (measured): {} iterations, {} simulations, {:.2} s wall = {:.3} ms per simulation => wall ratio {:.0}; \
             at the paper's {paper_simulations} simulations {:.2} s => wall ratio {:.0}",
            full.iterations,
            full.simulations,
            t_full,
            per_simulation * 1e3,
            t_full / t_inverse,
            per_simulation * paper_simulations,
            per_simulation * paper_simulations / t_inverse
        );
    }
    c.final_summary();
}
