//! Figures checked by what can be computed of them: sizes of the decoded
//! PNGs, the colour scales the figures report, their panel layouts, which
//! Table 1 gaits an envelope marks, the tick labeller, and the progress
//! counts long runs report.

use crate::common::{shipped, skeleton, temp_dir};
use raygait::analysis::envelope::{Axis, EnvelopeSetup, Study};
use raygait::analysis::maxamp::Param;
use raygait::analysis::sensitivity::sobol::{sobol_indices, Factor, SobolSettings};
use raygait::analysis::sensitivity::LocalSettings;
use raygait::analysis::tensile::analyze;
use raygait::io::tensile::{load_tests, read_sites};
use raygait::model::gait::{ATLANTIC_TABLE1, COWNOSE_TABLE1};
use raygait::model::regions::{Limits, RegionSet};
use raygait::plot::envelope::marked;
use raygait::plot::kit::{snap_tick, tick_label};
use raygait::plot::strainmap::{ColorBy, StrainMap};
use raygait::plot::tensile::Curves;
use raygait::solvers::progress::Counter;
use raygait::studies::experiments::{default_oracle, run_local};
use raygait::studies::swap::{scale_maps, MapScale};
use raygait::{evaluate, EvalOptions, Gait, Workspace};
use std::path::Path;
use std::sync::Mutex;

/// The decoded size of a PNG file.
fn png_dims(path: &Path) -> (u32, u32) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (img.width(), img.height())
}

#[test]
fn tick_labels_read_zero_for_rounding_noise_but_keep_small_real_values() {
    // The joint map's bar spans (-a, a); its centre tick came out as
    // lo + i*step = -6.8e-21 and was printed as such.
    let range = (-3.4e-3, 3.4e-3);
    assert_eq!(tick_label(range, -6.8e-21), "0");
    assert_eq!(tick_label(range, 0.0), "0");
    assert_eq!(tick_label((-1.0, 1.0), -0.0), "0");
    assert_eq!(tick_label(range, 1.7e-3), "1.7e-3");
    assert_eq!(tick_label(range, -1.7e-3), "-1.7e-3");
    assert_eq!(tick_label((0.0, 50.0), 20.0), "20");
    // Snapping is relative to the axis: on an axis of size 1e-12 a value
    // of 1e-12 is the axis end, not noise.
    assert_eq!(snap_tick((-1e-12, 1e-12), 1e-12), 1e-12);
    assert_eq!(snap_tick((-1.0, 1.0), 1e-12), 0.0);
}

/// The four strain maps and four share maps of the shipped swap pairs.
fn swap_maps() -> Vec<(String, StrainMap)> {
    let inputs = [
        ("cownose", Gait::from(COWNOSE_TABLE1)),
        ("atlantic", Gait::from(ATLANTIC_TABLE1)),
    ];
    let mut maps = Vec::new();
    for sk in ["cownose", "atlantic"] {
        let skel = skeleton(sk);
        let set = RegionSet::read(&shipped(&format!("data/regions/{sk}.toml"))).expect("regions");
        let limits = Limits::new(&skel, &set, 0.0).expect("limits");
        for (name, gait) in &inputs {
            let mut ws = Workspace::uniform(&skel, 20, EvalOptions::default()).expect("ws");
            evaluate(&skel, &mut ws, gait).expect("eval");
            for by in [ColorBy::Strain, ColorBy::Share] {
                let map = StrainMap::new(&skel, &ws, Some((&set, &limits)), by, name)
                    .expect("strain map");
                maps.push((format!("{sk}_{name}_{by:?}"), map));
            }
        }
    }
    maps
}

#[test]
fn swap_maps_of_one_kind_share_one_colour_scale_unless_asked_per_map() {
    let per_map = swap_maps();
    let strain = |maps: &[(String, StrainMap)]| -> Vec<(f64, f64)> {
        maps.iter()
            .filter(|(_, m)| m.color_by() == ColorBy::Strain)
            .map(|(_, m)| m.scale())
            .collect()
    };
    let own = strain(&per_map);
    assert_eq!(own.len(), 4);
    // Their own tops differ (otherwise sharing would prove nothing).
    let lo_top = own.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
    let hi_top = own.iter().map(|s| s.1).fold(0.0, f64::max);
    assert!(hi_top > 2.0 * lo_top, "tops {own:?}");

    let shared = scale_maps(per_map.clone(), MapScale::Shared).expect("shared");
    for s in strain(&shared) {
        assert_eq!(s.1, hi_top, "every strain map reaches the largest top");
        assert_eq!(s.0, own.iter().map(|s| s.0).fold(f64::INFINITY, f64::min));
    }
    let shares: Vec<(f64, f64)> = shared
        .iter()
        .filter(|(_, m)| m.color_by() == ColorBy::Share)
        .map(|(_, m)| m.scale())
        .collect();
    assert_eq!(shares.len(), 4);
    assert!(shares.iter().all(|&s| s == shares[0]), "{shares:?}");

    let kept = scale_maps(per_map, MapScale::PerMap).expect("per map");
    assert_eq!(strain(&kept), own);
}

#[test]
fn swap_study_writes_a_share_map_beside_each_strain_map() {
    let dir = temp_dir("plots-swap");
    let p = |rel: &str| format!("{:?}", shipped(rel).to_str().unwrap());
    let text = format!(
        "kind = \"swap\"\nsteps = 12\noutput_dir = \"out\"\n\
         [[skeleton]]\nname = \"cownose\"\nskeleton = {}\nregions = {}\n\
         [[inputs]]\nname = \"atlantic\"\ngait = {{ theta_max_deg = 2.2, nc = 1.2, ns = 0.0, delta_deg = 2.0 }}\n",
        p("data/skeletons/cownose.csv"),
        p("data/regions/cownose.toml"),
    );
    let problem = dir.join("swap.toml");
    std::fs::write(&problem, text).expect("write problem");
    let lp = raygait::studies::problem::load_problem(&problem).expect("load");
    raygait::studies::problem::run_problem(&lp).expect("run");
    for stem in ["map_cownose_atlantic", "share_cownose_atlantic"] {
        let (w, h) = png_dims(&dir.join(format!("out/{stem}.png")));
        assert!(w >= 800 && h >= 800, "{stem}: {w}x{h}");
        assert!(dir.join(format!("out/{stem}.svg")).is_file());
    }
}

#[test]
fn tensile_curves_have_one_panel_per_region_holding_its_samples() {
    let tests = [
        shipped("data/tensile/cownose"),
        shipped("data/tensile/atlantic"),
    ];
    let sites = [
        read_sites(&shipped("data/tensile/cownose/sites.toml")).expect("sites"),
        read_sites(&shipped("data/tensile/atlantic/sites.toml")).expect("sites"),
    ];
    let samples = load_tests(&tests).expect("records");
    let analysis = analyze(&samples, &sites).expect("analysis");
    assert_eq!(analysis.report.species.len(), 2);
    for sp in &analysis.report.species {
        let curves = Curves::new(sp, &samples, &analysis.failures);
        let panels = curves.panels();
        assert_eq!(panels.len(), sp.regions.len(), "{}", sp.species);
        for (caption, region) in panels.iter().zip(&sp.regions) {
            let n = samples
                .iter()
                .filter(|s| s.species == sp.species && s.site == region.name)
                .count();
            assert_eq!(*caption, format!("region {} (n = {n})", region.name));
        }
        let (w, h) = curves.size();
        assert!(w >= 900 && h >= 600, "{w}x{h}");
    }
}

fn envelope_study(regions: &Path, fix: &[(&str, f64)]) -> Study {
    let mut s = EnvelopeSetup::new(shipped("data/skeletons/cownose.csv"), regions.to_path_buf());
    s.x = Axis::new(Param::Nc, 0.0, 1.0, 3).unwrap();
    s.y = Axis::new(Param::Ns, 0.0, 1.0, 3).unwrap();
    s.fix = fix.iter().map(|&(k, v)| (k.to_string(), v)).collect();
    Study::new(&s, Path::new(".")).expect("study")
}

#[test]
fn an_envelope_marks_a_table1_gait_only_for_its_species_and_its_delta() {
    let own = shipped("data/regions/cownose.toml");
    let at_table1 = envelope_study(&own, &[("delta", COWNOSE_TABLE1.delta_deg)]);
    assert_eq!(marked(&at_table1.config), ["cownose"]);
    let other_delta = envelope_study(&own, &[("delta", 3.0)]);
    assert!(marked(&other_delta.config).is_empty());

    // A user's own region file names neither species: no species' gait
    // is its gait.
    let dir = temp_dir("plots-user-regions");
    let text = std::fs::read_to_string(&own).expect("regions");
    let neutral: String = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            if l.starts_with("species") {
                "species = \"my fin\"".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let user = dir.join("mine.toml");
    std::fs::write(&user, neutral).expect("write regions");
    let study = envelope_study(&user, &[("delta", COWNOSE_TABLE1.delta_deg)]);
    assert!(study.config.marks.is_empty(), "{:?}", study.config.marks);
    assert!(marked(&study.config).is_empty());
}

#[test]
fn joint_map_is_large_enough_to_read_at_full_size() {
    let dir = temp_dir("plots-joint-map");
    let skel = skeleton("cownose");
    let mut settings = LocalSettings::new(Gait::from(COWNOSE_TABLE1));
    settings.samples = 12;
    let oracle = default_oracle(&settings.gait, settings.samples);
    let source = shipped("data/skeletons/cownose.csv");
    run_local(&skel, &source, &settings, None, oracle.as_ref(), Some(&dir)).expect("local");
    let (w, h) = png_dims(&dir.join("joint_map.png"));
    // It was 501 x 470, with its text too small to read unzoomed.
    assert!(w >= 600 && h >= 700, "{w}x{h}");
}

#[test]
fn progress_counts_rise_one_by_one_to_the_total_from_parallel_work() {
    let seen = Mutex::new(Vec::new());
    let record = |done: usize, total: usize| seen.lock().unwrap().push((done, total));
    let factors: Vec<Factor> = ["x", "y", "z"]
        .iter()
        .map(|n| Factor {
            name: (*n).into(),
            lo: 0.0,
            hi: 1.0,
        })
        .collect();
    let settings = SobolSettings {
        samples: 64,
        ..Default::default()
    };
    sobol_indices(&factors, &settings, |x| Ok(x[0] + x[1] * x[2]), &record).expect("sobol");
    let seen = seen.into_inner().unwrap();
    let total = 64 * (3 + 2);
    assert_eq!(
        seen.len(),
        total + 1,
        "one call up front, one per evaluation"
    );
    for (i, &(done, t)) in seen.iter().enumerate() {
        assert_eq!((done, t), (i, total));
    }

    // A counter ticked from many threads at once still reports in order.
    let seen = Mutex::new(Vec::new());
    let record = |done: usize, _: usize| seen.lock().unwrap().push(done);
    let counter = Counter::new(4000, &record);
    std::thread::scope(|s| {
        for _ in 0..4 {
            s.spawn(|| (0..1000).for_each(|_| counter.tick()));
        }
    });
    let seen = seen.into_inner().unwrap();
    assert_eq!(seen, (0..=4000).collect::<Vec<_>>());
}

/// The share of a decoded figure's pixels, in the columns `x0..x1` below
/// row `top`, that lie within the bounding box of its ink (non-white
/// pixels): (height share, width share).
fn ink_extent(img: &image::RgbImage, (x0, x1): (u32, u32), top: u32) -> (f64, f64) {
    let (mut lo, mut hi) = ((u32::MAX, u32::MAX), (0, 0));
    for y in top..img.height() {
        for x in x0..x1 {
            let p = img.get_pixel(x, y).0;
            if p.iter().any(|&c| c < 235) {
                lo = (lo.0.min(x), lo.1.min(y));
                hi = (hi.0.max(x), hi.1.max(y));
            }
        }
    }
    (
        f64::from(hi.1.saturating_sub(lo.1)) / f64::from(img.height() - top),
        f64::from(hi.0.saturating_sub(lo.0)) / f64::from(x1 - x0),
    )
}

#[test]
fn deformed_fin_panels_fill_the_figure_and_its_links_carry_the_strain_colours() {
    use raygait::plot::deformed::{DeformedFin, DEFORMED_PHASES};
    use raygait::plot::kit::{viridis, HEADING_H};
    let dir = temp_dir("plots-deformed");
    for (sk, gait) in [("cownose", COWNOSE_TABLE1), ("atlantic", ATLANTIC_TABLE1)] {
        let skel = skeleton(sk);
        let fin = DeformedFin::new(&skel, &Gait::from(gait), &DEFORMED_PHASES, sk).expect("fin");
        let base = dir.join(sk);
        fin.save(&base).expect("save");
        let img = image::open(base.with_extension("png"))
            .expect("png")
            .to_rgb8();
        assert_eq!(img.dimensions(), fin.size());
        let w = fin.panels_width() / DEFORMED_PHASES.len() as u32;
        for p in 0..DEFORMED_PHASES.len() as u32 {
            // Below the heading and the panel's caption line.
            let (tall, wide) = ink_extent(&img, (p * w, (p + 1) * w), HEADING_H + 34);
            // It fills the panel one way (the box is scaled to fit) and
            // most of it the other.
            assert!(
                tall.max(wide) > 0.85 && tall.min(wide) > 0.6,
                "{sk} panel {p}: {tall:.2} x {wide:.2}"
            );
        }
        // The flap's height against the planform, as drawn: at least a
        // third once exaggerated, and the factor is said on the figure.
        let f = fin.exaggeration();
        assert!(f >= 1.0);
        let svg = std::fs::read_to_string(base.with_extension("svg")).expect("svg");
        if f > 1.0 {
            assert!(svg.contains(&format!("z exaggerated {f}x")), "{sk}");
        } else {
            assert!(svg.contains("one scale on all axes"), "{sk}");
        }
        // The links are drawn in the strain scale's colours: pixels near
        // viridis over most of its length.
        let samples: Vec<[i32; 3]> = (0..32)
            .map(|i| {
                let c = viridis(f64::from(i) / 31.0);
                [c.0, c.1, c.2].map(i32::from)
            })
            .collect();
        let mut hit = [0usize; 32];
        for p in img
            .pixels()
            .take((fin.panels_width() * img.height()) as usize)
        {
            let q = p.0.map(i32::from);
            for (i, s) in samples.iter().enumerate() {
                if (0..3).map(|k| (q[k] - s[k]).abs()).max() < Some(8) {
                    hit[i] += 1;
                }
            }
        }
        let spread = hit.iter().filter(|&&n| n > 20).count();
        assert!(spread >= 8, "{sk}: strain colours seen {hit:?}");
        assert!(svg.contains("strain at that phase (%)"));
    }
}

#[test]
fn envelope_figure_names_where_the_amplitude_is_and_its_bars_read_upward() {
    let dir = temp_dir("plots-envelope-label");
    let (code, _, err) = crate::common::raygait(
        &[
            "envelope",
            "--skeleton",
            &shipped("data/skeletons/cownose.csv").display().to_string(),
            "--regions",
            &shipped("data/regions/cownose.toml").display().to_string(),
            "--x",
            "nc:0:1:3",
            "--y",
            "ns:0:0.5:2",
            "--delta-ratio",
            "0.3448",
            "--out",
            &dir.join("env").display().to_string(),
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let svg = std::fs::read_to_string(dir.join("env/envelope.svg")).expect("svg");
    assert!(svg.contains("peak-to-peak at the fin tip (mm)"));
    assert!(svg.contains("Largest peak-to-peak amplitude at the fin tip"));
    for name in ["θmax (deg)", "peak-to-peak at the fin tip (mm)"] {
        let at = svg.find(name).expect(name);
        let tag = &svg[svg[..at].rfind("<text").expect("text tag")..at];
        assert!(
            tag.contains("rotate(270") || tag.contains("rotate(-90"),
            "{name} reads bottom to top: {tag}"
        );
    }
    let png = image::open(dir.join("env/envelope.png"))
        .expect("png")
        .to_rgb8();
    assert!(png.width() > 1000);
}
