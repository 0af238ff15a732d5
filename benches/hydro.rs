//! One hydrodynamic estimate (`analysis::hydro::estimate`) on the cownose
//! skeleton at the default settings, without and with the exact gradient.

use criterion::{criterion_group, criterion_main, Criterion};
use raygait::analysis::hydro::{estimate, FlowConditions, HydroSettings, HydroWorkspace};
use raygait::io::skeleton::read_skeleton;
use raygait::model::gait::{Gait, COWNOSE_TABLE1};
use raygait::model::skeleton::SkeletonOptions;
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/skeletons/cownose.csv");
    let (skel, _) = read_skeleton(&path, SkeletonOptions::default()).expect("cownose skeleton");
    let gait = Gait::from(COWNOSE_TABLE1);
    let flow = FlowConditions::sea_water(0.688, 1.41);
    for gradient in [false, true] {
        let settings = HydroSettings {
            gradient,
            ..HydroSettings::default()
        };
        let mut ws = HydroWorkspace::new(&skel, settings).expect("workspace");
        let name = if gradient {
            "hydro_cownose_gradient"
        } else {
            "hydro_cownose"
        };
        c.bench_function(name, |b| {
            b.iter(|| {
                estimate(&skel, &mut ws, black_box(&gait), black_box(&flow)).expect("estimate")
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
