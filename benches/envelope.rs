//! A 41 x 21 (Nc x Ns) envelope of the shipped cownose skeleton at level 0,
//! 100 samples per cycle, on all cores: the cells alone, and the whole run
//! (cells, checkpoint, JSON, CSV and heatmap); and the 3-D envelope of
//! issue 28, 41 x 21 x 11 (Nc x Ns x delta from 0 to 2 deg), as eleven
//! 41 x 21 slices of fixed delta, on 2 threads.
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
    let slices: Vec<Study> = (0..11)
        .map(|i| {
            let mut s = setup.clone();
            s.fix.insert("delta".into(), 0.2 * i as f64);
            Study::new(&s, root).expect("slice")
        })
        .collect();
    g.bench_function("cownose 41x21x11 cells (Nc x Ns x delta), 2 threads", |b| {
        b.iter(|| {
            for study in &slices {
                study
                    .compute(black_box(&all), 2, &|_| Ok(()))
                    .expect("cells");
            }
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&out);
}

criterion_group!(benches, bench);
criterion_main!(benches);
