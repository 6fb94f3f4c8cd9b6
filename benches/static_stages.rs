//! Static mode at 138 muscles, stage by stage, in-process on one core: `solve` of the planar
//! arm with each muscle copied 23 times (tests/common/synergists.rs), on the fast reach (91
//! samples) and on flexion-extension (1001 samples), three times each, with the time per
//! sample of the whole call and of each stage (`Diagnostics::times`).
//!
//! `cargo bench --bench static_stages`; figures in docs/performance.md. The machine's load
//! moves every figure: the least of a stage over the runs is the closest to its unloaded cost.

#[allow(dead_code)]
#[path = "../tests/common/synergists.rs"]
mod synergists;

use std::time::{Duration, Instant};

use myoinverse::inverse::{solve, InverseOptions};

fn main() {
    let model = synergists::planar_arm_copies(23, 0.003, 11);
    let reach = synergists::fast_reach(&model);
    let slow = synergists::slow_flexion_extension(&model);
    let options = InverseOptions {
        static_mode: true,
        ..Default::default()
    };
    for (name, motion) in [("fast reach", &reach), ("flexion-extension", &slow)] {
        for _ in 0..3 {
            let start = Instant::now();
            let solution = solve(&model, motion, &options).unwrap();
            let wall = start.elapsed().as_secs_f64();
            let n = motion.samples() as f64;
            let d = &solution.diagnostics;
            let us = |t: Duration| t.as_secs_f64() * 1e6 / n;
            let t = &d.times;
            println!(
                "{name}, {n} samples: {:.1} us/sample ({:.0} samples/s); geometry {:.1}, inverse dynamics {:.1}, \
                 bounds {:.1}, programme {:.1}, inverse muscle {:.1}, bookkeeping {:.1} us; fast path {}/{}",
                wall * 1e6 / n,
                n / wall,
                us(t.geometry),
                us(t.inverse_dynamics),
                us(t.bounds),
                us(t.programme),
                us(t.inverse_muscle),
                us(t.bookkeeping),
                d.fast_path_solves,
                d.load_sharing_solves
            );
        }
    }
}
