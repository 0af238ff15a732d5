//! A 41 x 21 (Nc x Ns) envelope of the shipped cownose skeleton at level 0,
//! 100 samples per cycle, on all cores: the cells alone, and the whole run
//! (cells, checkpoint, JSON, CSV and heatmap).
use criterion::{criterion_group, criterion_main, Criterion};
use raygait::analysis::envelope::{EnvelopeSetup, Study, DEFAULT_X, DEFAULT_Y};
use raygait::request::envelope::sweep as envelope;
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut setup = EnvelopeSetup::new(
        root.join("data/skeletons/cownose.csv"),
        root.join("data/regions/cownose.toml"),
    );
    setup.x = DEFAULT_X;
    setup.y = DEFAULT_Y;
    let study = Study::new(&setup, root).expect("study");
    let all: Vec<usize> = (0..study.config.cells()).collect();
    let mut g = c.benchmark_group("envelope");
    g.sample_size(10);
    g.bench_function("cownose 41x21 cells", |b| {
        b.iter(|| {
            study
                .compute(black_box(&all), 0, &|_| Ok(()))
                .expect("cells")
        })
    });
    let out = std::env::temp_dir().join(format!("raygait-bench-envelope-{}", std::process::id()));
    g.bench_function("cownose 41x21 run with outputs", |b| {
        b.iter(|| {
            envelope::run(black_box(&study), &out, None, 0, &|_, _| {}, &|| Ok(())).expect("run")
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&out);
}

criterion_group!(benches, bench);
criterion_main!(benches);
