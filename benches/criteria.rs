//! Cost of one load-sharing sample per criterion (docs/criteria.md quotes these numbers):
//! the four-synergist model (5 muscles, 1 DOF) and a synthetic 200-muscle, 6-DOF problem.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use myoinverse::criterion::{CriterionSpec, MuscleTerms};
use myoinverse::load_sharing::{LoadSharing, LoadSharingSettings, MomentArms};

const CRITERIA: [&str; 8] = [
    "power(p: 2.0)",
    "power(p: 1.0)",
    "power(p: 3.0, normalise: fmax)",
    "power(p: 2.0, normalise: activation)",
    "min_max()",
    "mechanical_power()",
    "sum([(1.0, activation()), (0.001, mechanical_power())])",
    "sum([(1.0, power(p: 3.0)), (1.0, reserves(weight: 1e6))])",
];

/// n muscles over m DOFs: muscle i spans DOFs i % m and (i + 1) % m, with alternating signs
/// so that every DOF has flexors and extensors; torques at a third of the capacity.
fn problem(n: usize, m: usize) -> (MomentArms, Vec<MuscleTerms>, Vec<f64>) {
    let spans: Vec<Vec<usize>> = (0..n)
        .map(|i| if m == 1 { vec![0] } else { vec![i % m, (i + 1) % m] })
        .collect();
    let refs: Vec<&[usize]> = spans.iter().map(|s| s.as_slice()).collect();
    let mut arms = MomentArms::with_pattern(m, &refs);
    let mut terms = Vec::new();
    for i in 0..n {
        let mut dense = vec![0.0; m];
        let sign = if (i / m) % 2 == 0 { 1.0 } else { -1.0 };
        for (j, &k) in spans[i].iter().enumerate() {
            dense[k] += sign * (0.02 + 0.01 * ((i * 7 + j * 3) % 5) as f64);
        }
        arms.set_column(i, &dense);
        let fmax = 500.0 + 100.0 * (i % 17) as f64;
        let mut t = MuscleTerms::stationary(fmax, Some(fmax / 3e5), Some(fmax / 1e7), 0.02 * fmax, 0.8 * fmax);
        t.active_state = [0.02, 0.8];
        t.contractile_length = [0.2801, 0.2795];
        (t.previous_contractile_length, t.previous_force, t.lengths, t.interval) =
            (0.28, 0.3 * fmax, [0.3, 0.2997], 0.01);
        terms.push(t);
    }
    let mut capacity = vec![0.0; m];
    for i in 0..n {
        for (k, r) in arms.column(i) {
            capacity[k] += if r > 0.0 { r * terms[i].upper } else { 0.0 };
        }
    }
    (arms, terms, capacity.iter().map(|c| c / 3.0).collect())
}

fn bench(c: &mut Criterion) {
    for (label, n, m) in [("5 muscles", 5, 1), ("200 muscles 6 DOF", 200, 6)] {
        let (arms, terms, torque) = problem(n, m);
        let names: Vec<String> = (0..n).map(|i| format!("m{i}")).collect();
        let dofs: Vec<String> = (0..m).map(|k| format!("q{k}")).collect();
        for text in CRITERIA {
            let criterion = CriterionSpec::parse(text).unwrap().build(&names, &dofs).unwrap();
            let mut sharing = LoadSharing::new(&arms, criterion.as_ref(), LoadSharingSettings::default()).unwrap();
            let (mut forces, mut reserves) = (vec![0.0; n], vec![0.0; m]);
            let mut k = 0u32;
            c.bench_function(&format!("{label}: {text}"), |b| {
                b.iter(|| {
                    k += 1;
                    let scale = 1.0 + 0.01 * (k % 7) as f64;
                    let t: Vec<f64> = torque.iter().map(|t| t * scale).collect();
                    black_box(
                        sharing
                            .solve(&arms, &t, &terms, criterion.as_ref(), &mut forces, &mut reserves)
                            .unwrap(),
                    )
                })
            });
        }
    }
}

criterion_group! {
    name = criteria;
    config = Criterion::default().sample_size(20).warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1));
    targets = bench
}
criterion_main!(criteria);
