//! The per-sample loop of the inverse allocates nothing once it has started: a solve of a motion
//! twice as long allocates no more often (a counting global allocator in this test binary).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::{Model, Motion};

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn count(model: &Model, motion: &Motion) -> u64 {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let s = solve(model, motion, &InverseOptions::default()).unwrap();
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert!(s.diagnostics.infeasible.is_empty());
    after - before
}

#[test]
fn a_longer_motion_costs_no_more_allocations() {
    for model in [
        Model::happee1994_arm(),
        Model::from_file("models/planar_arm/planar_arm.ron").unwrap(),
    ] {
        let m = model.dof_names().len();
        let make = |end: f64| {
            let to = if m == 1 { vec![0.8] } else { vec![0.9, 1.4] };
            let from = if m == 1 { vec![0.2] } else { vec![0.2, 0.5] };
            Motion::minimum_jerk(model.dof_names(), &from, &to, 0.2, 0.5, 0.01, end).unwrap()
        };
        let (short, long) = (make(1.0), make(2.0));
        let (a, b) = (count(&model, &short), count(&model, &long));
        println!(
            "{}: {a} allocations for {} samples, {b} for {}",
            model.name,
            short.samples(),
            long.samples()
        );
        assert!(
            b <= a + 20,
            "{}: {a} -> {b} allocations when the samples double",
            model.name
        );
    }
}
