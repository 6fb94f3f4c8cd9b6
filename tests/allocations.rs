//! The per-sample loop of the inverse allocates nothing once it has started: a solve of a motion
//! twice as long allocates no more often (a counting global allocator in this test binary).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

#[allow(dead_code)]
#[path = "common/synergists.rs"]
mod synergists;

use myoinverse::inverse::{solve, solve_into, BoundsPolicy, InverseOptions, SolutionLayout, SolutionRow, SolutionSink};
use myoinverse::{Model, Motion};

struct Counting;

thread_local! {
    /// Allocations made by this thread: a solve runs on its caller's thread, and the test
    /// harness's own threads (printing the other test's result) must not count.
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// Allocations made by every thread (for a solve whose muscles run on a pool's threads).
static ALL_THREADS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

fn counted() {
    // `try_with`: a thread being torn down may still allocate
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
    ALL_THREADS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        counted();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        counted();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The tests of this binary count one global number: they run one at a time.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn count(model: &Model, motion: &Motion) -> u64 {
    let before = allocations();
    let s = solve(model, motion, &InverseOptions::default()).unwrap();
    let after = allocations();
    assert!(s.diagnostics.infeasible.is_empty());
    after - before
}

#[test]
fn a_longer_motion_costs_no_more_allocations() {
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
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

/// A sink that only counts its rows.
struct Count(usize);

impl SolutionSink for Count {
    fn begin(&mut self, _layout: &SolutionLayout) -> myoinverse::Result<()> {
        Ok(())
    }

    fn row(&mut self, _row: &SolutionRow<'_>) -> myoinverse::Result<()> {
        self.0 += 1;
        Ok(())
    }
}

fn count_streamed(model: &Model, motion: &Motion, options: &InverseOptions) -> u64 {
    let mut sink = Count(0);
    let before = allocations();
    let d = solve_into(model, motion, options, &mut sink).unwrap();
    let after = allocations();
    assert_eq!(sink.0, motion.samples());
    assert!(d.infeasible.is_empty() && d.faults.is_empty());
    after - before
}

#[test]
fn a_streamed_solve_allocates_as_often_at_1000_samples_as_at_100() {
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let static_mode = InverseOptions {
        static_mode: true,
        ..Default::default()
    };
    let needed = InverseOptions {
        bounds: BoundsPolicy::Needed,
        ..Default::default()
    };
    let planar = || Model::from_file("models/planar_arm/planar_arm.ron").unwrap();
    let many = synergists::planar_arm_copies(23, 0.003, 11);
    for (model, options) in [
        (Model::happee1994_arm(), InverseOptions::default()),
        (planar(), InverseOptions::default()),
        (planar(), needed),
        (planar(), static_mode),
        (many, static_mode),
    ] {
        let m = model.dof_names().len();
        let make = |end: f64| {
            let (mean, amplitude) = if m == 1 {
                (vec![0.5], vec![0.3])
            } else {
                (vec![0.6, 0.9], vec![0.4, 0.5])
            };
            Motion::sinusoid(model.dof_names(), &mean, &amplitude, 0.5, 0.01, end).unwrap()
        };
        let (short, long) = (make(0.99), make(9.99));
        let (a, b) = (
            count_streamed(&model, &short, &options),
            count_streamed(&model, &long, &options),
        );
        println!(
            "{} ({} muscles, static {}, {:?}): {a} allocations for {} samples, {b} for {}",
            model.name,
            model.muscles.len(),
            options.static_mode,
            options.bounds,
            short.samples(),
            long.samples()
        );
        // nothing per sample: the count may differ only by clarabel's occasional own solves
        assert!(
            b <= a + 20,
            "{}: {a} -> {b} allocations for ten times the samples",
            model.name
        );
    }
}

/// DAS3 in static mode, the bundled shoulder with its contacts, conoid and glenohumeral cone
/// (103 OpenSim paths with wrap objects, whose polylines the cone reads): the first 21 and all
/// 101 samples of the anteflexion allocate about as often (clarabel's own solves may allocate;
/// the fast path answers all but the first sample).
#[test]
fn a_wrapping_model_with_constraints_allocates_nothing_per_sample() {
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let model = myoinverse::shoulder::shoulder().unwrap();
    let motion = myoinverse::shoulder::anteflexion(&model).unwrap();
    let static_mode = InverseOptions {
        static_mode: true,
        ..Default::default()
    };
    let short = motion.window(None, Some(0.2)).unwrap();
    let (a, b) = (
        count_streamed(&model, &short, &static_mode),
        count_streamed(&model, &motion, &static_mode),
    );
    println!(
        "{} ({} muscles, static): {a} allocations for {} samples, {b} for {}",
        model.name,
        model.muscles.len(),
        short.samples(),
        motion.samples()
    );
    assert!(
        b <= a + 20,
        "{}: {a} -> {b} allocations for five times the samples",
        model.name
    );
}

/// DAS3 with muscle dynamics, by either active-state search of its OpenSim muscles (the
/// secant; Newton's method on the sensitivity carried through the Kutta-Merson steps): the
/// first 11 and the first 51 samples of the anteflexion allocate about as often.
#[test]
fn das3_with_dynamics_allocates_nothing_per_sample_by_either_search() {
    use myoinverse::muscle::ActivationSearch;
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let model = myoinverse::shoulder::shoulder().unwrap();
    let motion = myoinverse::shoulder::anteflexion(&model).unwrap();
    for activation_search in [ActivationSearch::Secant, ActivationSearch::Newton] {
        let options = InverseOptions {
            activation_search,
            ..Default::default()
        };
        let (short, long) = (
            motion.window(None, Some(0.1)).unwrap(),
            motion.window(None, Some(0.5)).unwrap(),
        );
        let (a, b) = (
            count_streamed(&model, &short, &options),
            count_streamed(&model, &long, &options),
        );
        println!(
            "DAS3 with dynamics, {activation_search:?}: {a} allocations for {} samples, {b} for {}",
            short.samples(),
            long.samples()
        );
        assert!(
            b <= a + 20,
            "{activation_search:?}: {a} -> {b} allocations for five times the samples"
        );
    }
}

/// With the muscles in parallel (`InverseOptions::parallel_muscles`, every thread counted) a
/// longer motion costs no more allocations either, solved on a pool's thread or from outside
/// rayon's global pool (as the CLI does): the stages split the muscles by halves on the stack.
#[test]
fn muscles_in_parallel_allocate_nothing_per_sample() {
    use std::sync::atomic::Ordering;
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let model = synergists::planar_arm_copies(23, 0.004, 7);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let options = InverseOptions {
        parallel_muscles: true,
        ..Default::default()
    };
    for in_pool in [true, false] {
        let count_all = |end: f64| {
            let motion =
                Motion::minimum_jerk(model.dof_names(), &[0.2, 0.5], &[0.9, 1.4], 0.2, 0.5, 0.01, end).unwrap();
            let run = || {
                if in_pool {
                    pool.install(|| solve(&model, &motion, &options).unwrap())
                } else {
                    solve(&model, &motion, &options).unwrap()
                }
            };
            // a warm pool: its threads' first allocations are not the solve's
            run();
            let before = ALL_THREADS.load(Ordering::SeqCst);
            let s = run();
            let after = ALL_THREADS.load(Ordering::SeqCst);
            assert!(s.diagnostics.infeasible.is_empty());
            (after - before, motion.samples())
        };
        let ((a, short), (b, long)) = (count_all(1.0), count_all(3.0));
        println!("138 muscles in parallel (in a pool: {in_pool}): {a} allocations for {short} samples, {b} for {long}");
        assert!(b <= a + 20, "{a} -> {b} allocations for three times the samples");
    }
}
