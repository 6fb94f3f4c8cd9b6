//! The 138-muscle slow flexion of `cargo bench --bench scaling -- slow_flexion` (or with `reach`
//! the fast reach), the Needed policy, static mode and the Every policy solved in turn for a
//! number of rounds (`cargo bench --bench cpu_time -- 8`), each timed by the thread's CPU clock
//! (what the process had of its core: robust to sharing it with other builds, where criterion's
//! wall times vary by tens of per cent) and the wall clock, with the least stage times and the
//! per-round ratios to static mode. Figures in docs/performance.md, "Bounds only where needed".
#[path = "common/discard.rs"]
mod discard;
#[allow(dead_code)]
#[path = "../tests/common/synergists.rs"]
mod synergists;

use std::time::Instant;

use discard::Discard;
use myoinverse::inverse::{solve_into, BoundsPolicy, InverseOptions};
use myoinverse::Motion;

/// The thread's CPU time (s), CLOCK_THREAD_CPUTIME_ID of Linux's clock_gettime.
#[repr(C)]
struct Timespec {
    sec: i64,
    nsec: i64,
}
extern "C" {
    fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
}
fn cpu() -> f64 {
    let mut ts = Timespec { sec: 0, nsec: 0 };
    // SAFETY: a valid clock id and a pointer to a live timespec of the C layout
    unsafe { clock_gettime(3, &mut ts) };
    ts.sec as f64 + ts.nsec as f64 * 1e-9
}

fn main() {
    // cargo bench passes `--bench`; the rounds are the first number among the arguments
    let rounds: usize = std::env::args().skip(1).find_map(|s| s.parse().ok()).unwrap_or(8);
    let reach = std::env::args().any(|s| s == "reach");
    let model = synergists::planar_arm_copies(23, 0.003, 11);
    let motion = if reach {
        synergists::fast_reach(&model)
    } else {
        Motion::sinusoid(model.dof_names(), &[0.6, 0.9], &[0.4, 0.5], 0.5, 0.01, 9.99).unwrap()
    };
    let per = (model.muscles.len() * (motion.samples() - 1)) as f64;
    let configs = [
        (
            "needed",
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
        ("every", InverseOptions::default()),
    ];
    // per config: cpu, wall, [bounds, programme, inverse muscle, geometry]
    let mut results: Vec<Vec<(f64, f64, [f64; 4])>> = vec![Vec::new(); configs.len()];
    // `CPU_TIME_ONLY=needed` (or static, every): that policy alone, for a profiler
    let only = std::env::var("CPU_TIME_ONLY").ok();
    for _ in 0..rounds {
        for (k, (name, options)) in configs.iter().enumerate() {
            if only.as_deref().is_some_and(|o| o != *name) {
                results[k].push((1.0, 1.0, [0.0; 4]));
                continue;
            }
            let (c0, w0) = (cpu(), Instant::now());
            let d = solve_into(&model, &motion, options, &mut Discard).unwrap();
            let (c, w) = (cpu() - c0, w0.elapsed().as_secs_f64());
            let t = d.times;
            if results[k].is_empty() {
                eprintln!(
                    "{name}: {:.3} quadratures per muscle and sample, {:.2} evaluations per quadrature",
                    d.muscle_simulations as f64 / per,
                    d.muscle_integration_steps as f64 / d.muscle_simulations.max(1) as f64
                );
            }
            results[k].push((
                c * 1e3,
                w * 1e3,
                [t.bounds, t.programme, t.inverse_muscle, t.geometry].map(|x| x.as_secs_f64() * 1e3),
            ));
        }
    }
    let stat = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (v[0], v[v.len() / 2])
    };
    for (k, (name, _)) in configs.iter().enumerate() {
        let r = &results[k];
        let (cmin, cmed) = stat(r.iter().map(|x| x.0).collect());
        let (wmin, wmed) = stat(r.iter().map(|x| x.1).collect());
        let stages: Vec<String> = (0..4)
            .map(|s| format!("{:.1}", stat(r.iter().map(|x| x.2[s]).collect()).0))
            .collect();
        println!(
            "{name:7} cpu min {cmin:7.1} med {cmed:7.1} ms | wall min {wmin:7.1} med {wmed:7.1} | stage mins bounds/programme/inverse/geometry {}",
            stages.join(" / ")
        );
    }
    let ratio = |a: usize, b: usize| stat((0..rounds).map(|i| results[a][i].0 / results[b][i].0).collect());
    let (nmin, nmed) = ratio(0, 1);
    let (emin, emed) = ratio(2, 1);
    println!("per-round cpu ratio needed/static min {nmin:.3} med {nmed:.3}; every/static min {emin:.3} med {emed:.3}");
}
