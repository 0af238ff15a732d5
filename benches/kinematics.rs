//! Forward model on the shipped cownose skeleton, 100 samples per cycle.
use criterion::{criterion_group, criterion_main, Criterion};
use raygait::io::skeleton::read_skeleton;
use raygait::model::kinematics::{evaluate, EvalOptions, SimdPath, Workspace};
use raygait::model::skeleton::SkeletonOptions;
use raygait::Gait;
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    println!("kinematics kernel path: {}", SimdPath::detect().name());
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/skeletons/cownose.csv");
    let (skel, _) = read_skeleton(&path, SkeletonOptions::default()).expect("shipped skeleton");
    let gait = Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.0);
    let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default()).expect("workspace");
    c.bench_function("simulate+strain cownose 100 samples", |b| {
        b.iter(|| evaluate(black_box(&skel), &mut ws, black_box(&gait)).expect("evaluate"))
    });
    let opts = EvalOptions {
        derivatives: true,
        record: false,
    };
    let mut wsd = Workspace::uniform(&skel, 100, opts).expect("workspace");
    c.bench_function("simulate+strain+derivatives cownose 100 samples", |b| {
        b.iter(|| evaluate(black_box(&skel), &mut wsd, black_box(&gait)).expect("evaluate"))
    });
    // Larger angles: the rows past s = 10, over a third of them, need the
    // full range reduction of sin_cos.
    let wide = Gait::from_degrees(2.2, 1.2, 0.0, 2.0, 0.0);
    c.bench_function("simulate+strain cownose atlantic-gait 100 samples", |b| {
        b.iter(|| evaluate(black_box(&skel), &mut ws, black_box(&wide)).expect("evaluate"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
