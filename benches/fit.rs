//! One full fit (screen, multi-start Gauss-Newton, statistics) of a
//! 6-station x 100-frame synthetic cownose track, as the issue asks.
use criterion::{criterion_group, criterion_main, Criterion};
use raygait::analysis::fit::{fit_track, Constraint, FitSettings};
use raygait::io::skeleton::read_skeleton;
use raygait::model::regions::{Limits, RegionSet};
use raygait::model::skeleton::SkeletonOptions;
use raygait::synth::track::{synth_track, TrackSynth, DEFAULT_STATIONS};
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
    let synth = |gait: Gait| {
        let p = TrackSynth {
            gait,
            period_s: 1.0,
            stations: DEFAULT_STATIONS.to_vec(),
            frames: 100,
            cycles: 2.0,
            noise: 0.02,
            seed: 7,
        };
        synth_track(&skel, &p)
            .expect("synthetic track")
            .to_track(Path::new("bench"))
    };
    let track = synth(Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.3));
    let mut given = FitSettings::default();
    given.fix.period_s = Some(1.0);
    c.bench_function("fit cownose 6x100, period given", |b| {
        b.iter(|| fit_track(black_box(&skel), black_box(&track), None, &given).expect("fit"))
    });
    let fitted = FitSettings::default();
    c.bench_function("fit cownose 6x100, period fitted", |b| {
        b.iter(|| fit_track(black_box(&skel), black_box(&track), None, &fitted).expect("fit"))
    });
    let set = RegionSet::read(&root.join("data/regions/cownose.toml")).expect("shipped regions");
    let limits = Limits::new(&skel, &set, 0.0).expect("limits");
    let hard = synth(Gait::from_degrees(2.2, 1.2, 0.0, 2.0, 0.3));
    let constraint = Some(Constraint { limits: &limits });
    let mut group = c.benchmark_group("constrained");
    group.sample_size(10);
    group.bench_function(
        "fit cownose 6x100 within limits, Atlantic gait, period given",
        |b| {
            b.iter(|| {
                fit_track(black_box(&skel), black_box(&hard), constraint, &given).expect("fit")
            })
        },
    );
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
