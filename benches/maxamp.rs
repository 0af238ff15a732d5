//! The shipped maxamp question (`problems/maxamp_cownose.toml`): the largest
//! feasible flap of the cownose skeleton at Nc = Ns = 0.2 with delta tied to
//! theta_max (0.3448), tip amplitude, level k = 0. The model and the space
//! are built outside the timed loop; the search is timed.
use criterion::{criterion_group, criterion_main, Criterion};
use raygait::analysis::maxamp::{maximize, MaxAmpSettings, Model, SpaceSpec, Status, Target};
use raygait::io::skeleton::read_skeleton;
use raygait::model::regions::{Limits, RegionSet};
use raygait::model::skeleton::SkeletonOptions;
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
    let limits = Limits::new(&skel, &set, 0.0).expect("limits");
    let model = Model::new(&skel, &limits, Target::Tip).expect("model");
    let space = SpaceSpec {
        fix: [("nc".to_string(), 0.2), ("ns".to_string(), 0.2)].into(),
        bounds: Default::default(),
        free: Vec::new(),
        delta_ratio: Some(0.3448),
    }
    .space()
    .expect("space");
    let settings = MaxAmpSettings::default();
    let answer = maximize(&model, &space, &settings).expect("maxamp");
    assert_eq!(answer.status, Status::Solved, "the question has an answer");
    c.bench_function(
        "maxamp cownose, Table 1 wave numbers, delta ratio 0.3448",
        |b| b.iter(|| maximize(black_box(&model), black_box(&space), &settings).expect("maxamp")),
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
