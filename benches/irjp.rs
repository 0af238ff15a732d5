//! IRJP studies on the shipped cownose skeleton, 100 samples per cycle:
//! one pattern change, the exact joint-slide derivatives, the bisection
//! amplitude oracle, a whole local-sensitivity report and the transplant.
use criterion::{criterion_group, criterion_main, Criterion};
use oracle::BisectionAmplitude;
use raygait::analysis::sensitivity::{local_sensitivity, LocalSettings, SlideJacobian};
use raygait::geometry::irjp::{apply_pattern, IrjpOptions, Pattern};
use raygait::geometry::transplant::{transplant, TransplantSettings};
use raygait::io::skeleton::read_skeleton;
use raygait::model::gait::{Gait, COWNOSE_TABLE1};
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::model::regions::{Limits, RegionSet};
use raygait::model::skeleton::SkeletonOptions;
use std::hint::black_box;
use std::path::Path;

#[path = "../tests/it/oracle.rs"]
mod oracle;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let load = |n: &str| {
        read_skeleton(
            &root.join(format!("data/skeletons/{n}.csv")),
            SkeletonOptions::default(),
        )
        .expect("shipped skeleton")
        .0
    };
    let (cow, atl) = (load("cownose"), load("atlantic"));
    let set = RegionSet::read(&root.join("data/regions/cownose.toml")).expect("regions");
    let limits = Limits::new(&cow, &set, 0.0).expect("limits");
    let gait = Gait::from(COWNOSE_TABLE1);
    let src = Path::new("<bench>");
    let pattern = Pattern {
        alpha: 0.5f64.to_radians(),
        spacing: 1.005,
        pivot: None,
    };
    c.bench_function("irjp pattern cownose", |b| {
        b.iter(|| {
            apply_pattern(black_box(&cow), &pattern, &IrjpOptions::default(), src).expect("pattern")
        })
    });
    let rec = EvalOptions {
        derivatives: false,
        record: true,
    };
    let mut ws = Workspace::uniform(&cow, 100, rec).expect("workspace");
    c.bench_function("simulate+record+slide jacobian cownose 100 samples", |b| {
        b.iter(|| {
            evaluate(black_box(&cow), &mut ws, &gait).expect("evaluate");
            SlideJacobian::new(&cow, &ws).expect("jacobian")
        })
    });
    let oracle = BisectionAmplitude::for_gait(&gait);
    c.bench_function("bisection amplitude cownose", |b| {
        b.iter(|| oracle.solve(black_box(&cow), &limits).expect("solve"))
    });
    let settings = LocalSettings::new(gait);
    let mut slow = c.benchmark_group("slow");
    slow.sample_size(20);
    slow.bench_function("local sensitivity cownose (regions, amplitude)", |b| {
        b.iter(|| {
            local_sensitivity(
                black_box(&cow),
                src,
                &settings,
                Some((&set, 0.0)),
                Some(&oracle),
            )
            .expect("local")
        })
    });
    slow.bench_function("transplant atlantic into cownose", |b| {
        b.iter(|| {
            transplant(black_box(&atl), &cow, &TransplantSettings::default(), src)
                .expect("transplant")
        })
    });
    slow.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
