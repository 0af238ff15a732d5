//! The allocation-free evaluation contract (issue 28, item 2): after
//! warm-up, `evaluate`, a resampling by `Workspace::set_phases` to no more
//! samples than before, and the residuals and Jacobian of one fit
//! iteration (`TrackModel::eval`, the period moving) allocate nothing.
//!
//! Its own test binary, so that its counting allocator is the global one
//! here and nowhere else. The counter is per thread, so tests running side
//! by side do not see each other's allocations.

use raygait::analysis::fit::TrackModel;
use raygait::io::skeleton::read_skeleton;
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::model::skeleton::{Skeleton, SkeletonOptions};
use raygait::synth::track::{synth_track, TrackSynth, DEFAULT_STATIONS};
use raygait::Gait;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: every call is passed to the system allocator unchanged; the
// counter is a const-initialized thread-local, which itself never
// allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made on this thread by `f`.
fn allocations(f: impl FnOnce()) -> u64 {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

fn cownose() -> Skeleton {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/skeletons/cownose.csv");
    read_skeleton(&path, SkeletonOptions::default())
        .expect("shipped skeleton")
        .0
}

#[test]
fn the_counter_sees_an_allocation() {
    let n = allocations(|| drop(std::hint::black_box(vec![1u8; 64])));
    assert_eq!(n, 1);
}

#[test]
fn evaluate_allocates_nothing_after_warm_up() {
    let skel = cownose();
    let gaits = [
        Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.0),
        Gait::from_degrees(2.2, 1.2, 0.0, 2.0, 0.3),
        Gait::from_degrees(7.0, 0.7, -0.4, -3.0, 0.61),
    ];
    for (derivatives, record) in [(false, false), (true, false), (true, true)] {
        let opts = EvalOptions {
            derivatives,
            record,
        };
        let mut ws = Workspace::uniform(&skel, 100, opts).expect("workspace");
        evaluate(&skel, &mut ws, &gaits[0]).expect("warm-up");
        let n = allocations(|| {
            for g in &gaits {
                evaluate(&skel, &mut ws, g).expect("evaluate");
            }
        });
        assert_eq!(n, 0, "{opts:?}");
    }
}

#[test]
fn set_phases_keeps_capacity_and_matches_a_fresh_workspace() {
    let skel = cownose();
    let opts = EvalOptions {
        derivatives: true,
        record: true,
    };
    let g = Gait::from_degrees(2.2, 1.2, 0.0, 2.0, 0.3);
    let uniform = |n: usize| -> Vec<f64> { (0..n).map(|k| k as f64 / n as f64).collect() };
    let mut ws = Workspace::uniform(&skel, 100, opts).expect("workspace");
    evaluate(&skel, &mut ws, &g).expect("warm-up");
    for n in [37, 100, 1] {
        let phases: Vec<f64> = uniform(n).iter().map(|p| 0.9 * p + 0.05).collect();
        let n_alloc = allocations(|| {
            ws.set_phases(&phases).expect("resample");
            evaluate(&skel, &mut ws, &g).expect("evaluate");
        });
        assert_eq!(n_alloc, 0, "{n} samples");
        let mut fresh = Workspace::with_phases(&skel, &phases, opts).expect("fresh");
        evaluate(&skel, &mut fresh, &g).expect("evaluate");
        assert_eq!(ws.phases(), fresh.phases());
        let (a, b) = (
            ws.recording().expect("rec"),
            fresh.recording().expect("rec"),
        );
        let (da, db) = (
            ws.derivatives().expect("d"),
            fresh.derivatives().expect("d"),
        );
        for k in 0..n {
            for r in 1..=skel.radials() {
                assert_eq!(ws.margin_z(k, r).to_bits(), fresh.margin_z(k, r).to_bits());
                assert_eq!(
                    da.margin_z(k, r).expect("dz"),
                    db.margin_z(k, r).expect("dz")
                );
                let j = skel.segments(r);
                assert_eq!(
                    a.position(&skel, k, r, j).ok(),
                    b.position(&skel, k, r, j).ok()
                );
            }
        }
        for l in 0..skel.links().len() {
            assert_eq!(ws.peak_strain(l).to_bits(), fresh.peak_strain(l).to_bits());
            assert_eq!(ws.peak_sample(l), fresh.peak_sample(l));
            assert_eq!(da.peak_strain(l).ok(), db.peak_strain(l).ok());
        }
    }
    assert!(ws.set_phases(&[]).is_err());
    assert!(ws.set_phases(&[0.0, f64::NAN]).is_err());
}

#[test]
fn one_fit_iteration_allocates_nothing_after_warm_up() {
    let skel = cownose();
    let p = TrackSynth {
        gait: Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.3),
        period_s: 1.0,
        stations: DEFAULT_STATIONS.to_vec(),
        frames: 100,
        cycles: 2.0,
        noise: 0.02,
        seed: 7,
    };
    let track = synth_track(&skel, &p)
        .expect("synthetic track")
        .to_track(Path::new("alloc"));
    let mut model = TrackModel::new(&skel, &track, false).expect("model");
    let m = model.len();
    let mut r = vec![0.0; m];
    let mut jac = vec![0.0; m * 6];
    let x = |period: f64| {
        [
            1.45f64.to_radians(),
            0.2,
            0.2,
            0.5f64.to_radians(),
            0.3,
            period,
        ]
    };
    model
        .eval(&x(1.0), &mut r, Some(&mut jac))
        .expect("warm-up");
    let n = allocations(|| {
        // A free-period fit moves T at every step: each is a resampling.
        for period in [1.01, 0.97, 1.0, 1.2] {
            model
                .eval(&x(period), &mut r, Some(&mut jac))
                .expect("eval");
            model.eval(&x(period), &mut r, None).expect("eval");
        }
    });
    assert_eq!(n, 0);
}
