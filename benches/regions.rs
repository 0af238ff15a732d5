//! Regional limits on the shipped cownose skeleton and region file: link
//! assignment (Limits::new), one verdict, and a verdict with its evaluation.
use criterion::{criterion_group, criterion_main, Criterion};
use raygait::io::skeleton::read_skeleton;
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::model::regions::{Limits, RegionSet, Verdict};
use raygait::model::skeleton::SkeletonOptions;
use raygait::Gait;
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (skel, _) = read_skeleton(
        &root.join("data/skeletons/cownose.csv"),
        SkeletonOptions::default(),
    )
    .expect("shipped skeleton");
    let set = RegionSet::read(&root.join("data/regions/cownose.toml")).expect("shipped regions");
    let gait = Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.0);
    let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default()).expect("workspace");
    evaluate(&skel, &mut ws, &gait).expect("evaluate");
    c.bench_function("limits (assign 396 links to 10 regions) cownose", |b| {
        b.iter(|| Limits::new(black_box(&skel), black_box(&set), 0.0).expect("limits"))
    });
    let limits = Limits::new(&skel, &set, 0.0).expect("limits");
    c.bench_function("verdict cownose", |b| {
        b.iter(|| Verdict::new(black_box(&skel), black_box(&ws), &limits))
    });
    c.bench_function("simulate+verdict cownose 100 samples", |b| {
        b.iter(|| {
            evaluate(black_box(&skel), &mut ws, black_box(&gait)).expect("evaluate");
            Verdict::new(&skel, &ws, &limits)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
