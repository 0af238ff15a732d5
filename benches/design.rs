//! A design over 3 continuous variables on the shipped cownose (issue 30,
//! item 3): the reconstructed cownose preset (`data/skeletons/cownose.csv`)
//! under its regional limits at the Table 1 wave numbers and up:down ratio,
//! amplitude at the tip, varying irjp_alpha, irjp_gamma and
//! segment_length. The space and the inner problem are built outside the
//! timed loop; the count of inner maxamp solves is printed once.
use criterion::{criterion_group, criterion_main, Criterion};
use raygait::analysis::design::{
    design, DesignSettings, DesignSpace, Inner, LimitSource, Variable,
};
use raygait::analysis::maxamp::{MaxAmpSettings, Objective, SpaceSpec, Target};
use raygait::model::regions::RegionSet;
use raygait::synth::skeleton::SynthParams;
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let set = RegionSet::read(&root.join("data/regions/cownose.toml")).expect("shipped regions");
    let space = DesignSpace::new(
        SynthParams::reconstructed_cownose(),
        vec![
            (Variable::IrjpAlpha, [-30.0, 30.0]),
            (Variable::IrjpGamma, [-0.6, 0.3]),
            (Variable::SegmentLength, [8.0, 18.0]),
        ],
    )
    .expect("design space");
    let inner = Inner {
        limits: LimitSource::Regions { set, level: 0.0 },
        target: Target::Tip,
        objective: Objective::Amplitude,
        flow: None,
        space: SpaceSpec {
            fix: [("nc".to_string(), 0.2), ("ns".to_string(), 0.2)].into(),
            bounds: Default::default(),
            free: Vec::new(),
            delta_ratio: Some(0.3448),
        }
        .space()
        .expect("gait space"),
        settings: MaxAmpSettings::default(),
    };
    let settings = DesignSettings::default();
    let started = std::time::Instant::now();
    let once = design(&space, &inner, &settings).expect("design");
    eprintln!(
        "design over 3 variables: {} inner maxamp solves, {:.1} s, amplitude {:.2} mm",
        once.inner_solves(),
        started.elapsed().as_secs_f64(),
        once.value
    );
    let mut group = c.benchmark_group("design");
    group.sample_size(10);
    group.bench_function("design cownose, 3 continuous variables", |b| {
        b.iter(|| design(black_box(&space), black_box(&inner), &settings).expect("design"))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
