//! The tensile analysis on the shipped synthetic set (60 records) and the
//! rigid-segment fit of one 26-segment radial of the shipped example pair.
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Point3;
use raygait::analysis::rigidity::{check_radial, RigidityOptions};
use raygait::analysis::tensile::analyze;
use raygait::io::skeleton::read_joint_table;
use raygait::io::tensile::{load_tests, read_sites};
use std::hint::black_box;
use std::path::{Path, PathBuf};

fn radial(file: &Path, r: u32) -> Vec<Point3<f64>> {
    let mut rows: Vec<_> = read_joint_table(file)
        .expect("shipped pair")
        .into_iter()
        .filter(|j| j.radial == r)
        .collect();
    rows.sort_by_key(|j| j.joint);
    rows.iter().map(|j| j.position).collect()
}

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tests: Vec<PathBuf> = ["cownose", "atlantic"]
        .iter()
        .map(|s| root.join("data/tensile").join(s))
        .collect();
    let sites: Vec<_> = tests
        .iter()
        .map(|d| read_sites(&d.join("sites.toml")).expect("shipped sites"))
        .collect();
    c.bench_function("tensile read 60 records", |b| {
        b.iter(|| load_tests(black_box(&tests)).expect("shipped set"))
    });
    let samples = load_tests(&tests).expect("shipped set");
    c.bench_function("tensile analyze 60 samples (failure, stats)", |b| {
        b.iter(|| analyze(black_box(&samples), black_box(&sites)).expect("analysed"))
    });
    let flat = radial(&root.join("data/rigidity/cownose_flat.csv"), 17);
    let deformed = radial(&root.join("data/rigidity/cownose_deformed.csv"), 17);
    let opts = RigidityOptions::default();
    c.bench_function("rigidity fit radial 17 (26 segments)", |b| {
        b.iter(|| check_radial(17, black_box(&flat), black_box(&deformed), &opts).expect("fits"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
