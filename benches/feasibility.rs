//! feasible_probability on the shipped cownose skeleton and region file:
//! Table 1's gait with theta_max and Nc uncertain, default settings
//! (8 shifted replicates of 256 Sobol points, 100 steps per cycle).
use criterion::{criterion_group, criterion_main, Criterion};
use raygait::analysis::feasibility::{feasible_probability, FeasibilitySettings, GaitUncertainty};
use raygait::io::skeleton::read_skeleton;
use raygait::model::gait::{Gait, COWNOSE_TABLE1};
use raygait::model::kinematics::{EvalOptions, Workspace};
use raygait::model::regions::RegionSet;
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
    let ws = Workspace::uniform(&skel, 100, EvalOptions::default()).expect("workspace");
    let mut cov = vec![vec![0.0; 5]; 5];
    cov[0][0] = 0.1_f64.to_radians().powi(2);
    cov[1][1] = 0.02 * 0.02;
    let gait = GaitUncertainty::Normal {
        mean: Gait::from(COWNOSE_TABLE1),
        cov,
    };
    let settings = FeasibilitySettings::default();
    let mut group = c.benchmark_group("feasibility");
    group.sample_size(10);
    group.bench_function("feasible_probability cownose default (2048 gaits)", |b| {
        b.iter(|| {
            feasible_probability(black_box(&skel), &ws, &set, black_box(&gait), &settings)
                .expect("estimate")
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
