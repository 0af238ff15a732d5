//! The kernel's widths against each other (bit for bit) and against a
//! plain scalar reading of the model (eqs 4-7, `f64::sin_cos`), on the
//! shipped skeletons and on synthesized ones.

use super::{run_lanes, SimdPath};
use crate::model::gait::Gait;
use crate::model::kinematics::{EvalOptions, Workspace};
use crate::model::skeleton::Skeleton;
use nalgebra::Point3;
use std::f64::consts::TAU;
use std::path::Path;

/// The joints of a shipped skeleton file, by radial (read here, not by
/// `io`, which sits above the model).
fn shipped(name: &str) -> Skeleton {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("data/skeletons/{name}.csv"));
    let text = std::fs::read_to_string(&path).expect("shipped skeleton");
    let mut chains: Vec<Vec<Point3<f64>>> = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let v: Vec<f64> = line
            .split(',')
            .map(|f| f.trim().parse().expect("number"))
            .collect();
        let r = v[0] as usize;
        if chains.len() < r {
            chains.resize(r, Vec::new());
        }
        chains[r - 1].push(Point3::new(v[2], v[3], v[4]));
    }
    Skeleton::from_chains(&chains, &path).expect("skeleton")
}

/// A fin of `radials` nearly parallel radials of uneven lengths (4 to 28
/// segments), wiggling less than their spacing so that none cross.
fn synthesized(radials: usize) -> Skeleton {
    let chains: Vec<Vec<Point3<f64>>> = (0..radials)
        .map(|r| {
            let n = 4 + (r * 7 + 3) % 25;
            (0..=n)
                .map(|j| {
                    let wiggle = 2.0 * ((r * 13 + j * 5) % 7) as f64 / 7.0 - 1.0;
                    Point3::new(30.0 + 9.0 * j as f64, 12.0 * r as f64 + 1.5 * wiggle, 0.0)
                })
                .collect()
        })
        .collect();
    Skeleton::from_chains(&chains, Path::new("<synthesized>")).expect("synthesized skeleton")
}

fn skeletons() -> Vec<(String, Skeleton)> {
    let mut out: Vec<(String, Skeleton)> = ["cownose", "atlantic", "legacy_cownose"]
        .iter()
        .map(|n| (n.to_string(), shipped(n)))
        .collect();
    for r in [7, 33] {
        out.push((format!("synthesized, {r} radials"), synthesized(r)));
    }
    out
}

/// Margin z per (radial, sample) and every link's peak strain, straight
/// from the equations of `MODEL.md`.
fn reference(skel: &Skeleton, phases: &[f64], g: &Gait) -> (Vec<Vec<f64>>, Vec<f64>) {
    let (r_n, s_n) = (skel.radials(), skel.max_segments());
    let (phi, psi) = (TAU * g.nc / r_n as f64, TAU * g.ns / s_n as f64);
    let mut margin = vec![vec![0.0; phases.len()]; r_n];
    let mut peak = vec![f64::NEG_INFINITY; skel.links().len()];
    for (k, tau) in phases.iter().enumerate() {
        let w = TAU * (tau + g.phase);
        let joints: Vec<Vec<[f64; 3]>> = (1..=r_n)
            .map(|r| {
                let p0 = skel.rest_joint(r, 0);
                let mut p = [p0.x, p0.y, 0.0];
                let mut out = vec![p];
                for s in 1..=skel.segments(r) {
                    let (l, b) = skel.segment(r, s);
                    let sf = s as f64;
                    let a = r as f64 * phi + sf * psi;
                    let theta = sf * g.theta_max * (a - w).sin() + sf * g.delta;
                    let (st, ct) = theta.sin_cos();
                    p = [
                        p[0] + l * ct * b.sin(),
                        p[1] + l * ct * b.cos(),
                        p[2] + l * st,
                    ];
                    out.push(p);
                }
                out
            })
            .collect();
        for r in 0..r_n {
            margin[r][k] = joints[r][joints[r].len() - 1][2];
        }
        for (l, link) in skel.links().iter().enumerate() {
            let (a, b) = (
                joints[link.radial - 1][link.joint],
                joints[link.radial][link.joint],
            );
            let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
            peak[l] = peak[l].max(d / link.rest_length - 1.0);
        }
    }
    (margin, peak)
}

fn gaits() -> [Gait; 4] {
    [
        Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.0),
        Gait::from_degrees(2.2, 1.2, 0.0, 2.0, 0.3),
        // Large enough that the outer rows need the full range reduction.
        Gait::from_degrees(7.0, 0.7, -0.4, -3.0, 0.61),
        Gait::from_degrees(0.3, 2.5, 1.1, 0.05, -1.7),
    ]
}

/// Everything an evaluation writes, to compare workspaces bit for bit.
fn outputs(ws: &Workspace) -> Vec<u64> {
    let f = [
        &ws.margin_z,
        &ws.peak,
        &ws.dmargin,
        &ws.dpeak,
        &ws.rec_strain,
    ];
    let mut v: Vec<u64> = f
        .iter()
        .flat_map(|a| a.iter().map(|x| x.to_bits()))
        .collect();
    v.extend(ws.rec_pos.iter().flatten().map(|x| x.to_bits()));
    v.extend(ws.peak_at.iter().map(|&k| k as u64));
    v
}

#[test]
fn every_width_gives_the_same_bits_and_the_equations_answers() {
    let opts = EvalOptions {
        derivatives: true,
        record: true,
    };
    println!("this CPU's path: {}", SimdPath::detect().name());
    for (name, skel) in skeletons() {
        for n in [1, 13, 100] {
            let phases: Vec<f64> = (0..n).map(|k| k as f64 / n as f64).collect();
            for g in gaits() {
                let mut ws = Workspace::with_phases(&skel, &phases, opts).expect("workspace");
                run_lanes::<2>(&mut ws, &g);
                let two = outputs(&ws);
                run_lanes::<4>(&mut ws, &g);
                assert!(
                    outputs(&ws) == two,
                    "{name}, {n} samples, {g:?}: 4 lanes differ"
                );
                run_lanes::<8>(&mut ws, &g);
                assert!(
                    outputs(&ws) == two,
                    "{name}, {n} samples, {g:?}: 8 lanes differ"
                );
                super::run(&mut ws, &g);
                assert!(outputs(&ws) == two, "{name}: the dispatched path differs");
                let (margin, peak) = reference(&skel, &phases, &g);
                for (r, zs) in margin.iter().enumerate() {
                    for (k, z) in zs.iter().enumerate() {
                        let got = ws.margin_z(k, r + 1);
                        assert!(
                            (got - z).abs() < 1e-12,
                            "{name} z r{} k{k}: {got} vs {z}",
                            r + 1
                        );
                    }
                }
                for (l, p) in peak.iter().enumerate() {
                    let got = ws.peak_strain(l);
                    assert!((got - p).abs() < 1e-12, "{name} link {l}: {got} vs {p}");
                }
            }
        }
    }
}
