//! VTK export of the deformed fin for ParaView: a time series.
//!
//! `<dir>/fin.pvd` is a VTK collection listing one XML PolyData file
//! `<dir>/fin_NNNN.vtp` per sample, its `timestep` the sample's phase in
//! cycles. Each sample file holds every joint position (mm; eqs. 4-6 of
//! Russo et al. 2015) as points, radial-major (radial 1's joints 0..n_1
//! first), and two kinds of line cells: first every radial segment (radial
//! r, segment s joins joint s-1 to joint s), then every cross-brace link in
//! `Skeleton::links` order. Cell data:
//!
//! - `strain`: the link's strain at that sample (eq. 7, fraction); 0 on
//!   radial segments, which are rigid.
//! - `share_of_limit` (with regions): that strain / the link's limit; 0 on
//!   segments.
//! - `peak_strain`: the link's peak over the cycle; 0 on segments.
//! - `is_link` (1 link, 0 segment), `radial`, `joint` (1-based; a link's
//!   radial r joins r to r+1, a segment's joint is its outer joint).
//!
//! Values are written in Rust's shortest round-trip form, so reading them
//! back gives the computed numbers exactly. Every file is written atomically
//! and the collection last, so it never names a file that is not there.

use crate::error::{Error, Result};
use crate::io::OutputSet;
use crate::model::kinematics::Workspace;
use crate::model::regions::Limits;
use crate::model::skeleton::Skeleton;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Name of the collection file inside the output folder.
pub const PVD_NAME: &str = "fin.pvd";

/// Name of sample `k`'s file when there are `n` samples.
pub fn sample_file_name(k: usize, n: usize) -> String {
    let width = n.saturating_sub(1).to_string().len().max(4);
    format!("fin_{k:0width$}.vtp")
}

fn data_array(out: &mut String, ty: &str, name: &str, values: impl Iterator<Item = String>) {
    let _ = writeln!(
        out,
        "        <DataArray type=\"{ty}\" Name=\"{name}\" format=\"ascii\">"
    );
    out.push_str("          ");
    for (i, v) in values.enumerate() {
        if i > 0 {
            out.push(if i % 12 == 0 { '\n' } else { ' ' });
        }
        out.push_str(&v);
    }
    out.push_str("\n        </DataArray>\n");
}

/// One line cell of a sample file.
struct Cell {
    ends: [usize; 2],
    strain: f64,
    share: f64,
    peak: f64,
    is_link: bool,
    radial: usize,
    joint: usize,
}

/// The PolyData text of sample `k` of `ws` (evaluated with `record`) on `skel`.
pub(crate) fn sample_vtp(
    skel: &Skeleton,
    ws: &Workspace,
    k: usize,
    limits: Option<&Limits>,
) -> String {
    let mut first = Vec::with_capacity(skel.radials() + 1);
    let mut points = Vec::new();
    for r in 1..=skel.radials() {
        first.push(points.len());
        for j in 0..=skel.segments(r) {
            points.push(ws.position(k, r, j));
        }
    }
    let links = skel.links();
    let mut cells = Vec::new();
    for r in 1..=skel.radials() {
        for s in 1..=skel.segments(r) {
            let a = first[r - 1] + s - 1;
            cells.push(Cell {
                ends: [a, a + 1],
                strain: 0.0,
                share: 0.0,
                peak: 0.0,
                is_link: false,
                radial: r,
                joint: s,
            });
        }
    }
    for (l, link) in links.iter().enumerate() {
        let (r, s) = (link.radial, link.joint);
        let e = ws.strain(k, l);
        cells.push(Cell {
            ends: [first[r - 1] + s, first[r] + s],
            strain: e,
            share: limits.map_or(0.0, |m| e / m.link[l]),
            peak: ws.peak_strain(l),
            is_link: true,
            radial: r,
            joint: s,
        });
    }
    let mut out = String::from("<?xml version=\"1.0\"?>\n");
    out.push_str(
        "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <PolyData>\n",
    );
    let _ = writeln!(
        out,
        "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">",
        points.len(),
        cells.len()
    );
    out.push_str("      <Points>\n");
    out.push_str(
        "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" Name=\"position_mm\" format=\"ascii\">\n          ",
    );
    for (i, p) in points.iter().enumerate() {
        if i > 0 {
            out.push_str(if i % 4 == 0 { "\n          " } else { "  " });
        }
        let _ = write!(out, "{} {} {}", p[0], p[1], p[2]);
    }
    out.push_str("\n        </DataArray>\n      </Points>\n      <Lines>\n");
    data_array(
        &mut out,
        "Int64",
        "connectivity",
        cells.iter().flat_map(|c| c.ends.map(|e| e.to_string())),
    );
    data_array(
        &mut out,
        "Int64",
        "offsets",
        (1..=cells.len()).map(|i| (2 * i).to_string()),
    );
    out.push_str("      </Lines>\n      <CellData Scalars=\"strain\">\n");
    data_array(
        &mut out,
        "Float64",
        "strain",
        cells.iter().map(|c| c.strain.to_string()),
    );
    if limits.is_some() {
        data_array(
            &mut out,
            "Float64",
            "share_of_limit",
            cells.iter().map(|c| c.share.to_string()),
        );
    }
    data_array(
        &mut out,
        "Float64",
        "peak_strain",
        cells.iter().map(|c| c.peak.to_string()),
    );
    data_array(
        &mut out,
        "UInt8",
        "is_link",
        cells.iter().map(|c| u8::from(c.is_link).to_string()),
    );
    data_array(
        &mut out,
        "Int32",
        "radial",
        cells.iter().map(|c| c.radial.to_string()),
    );
    data_array(
        &mut out,
        "Int32",
        "joint",
        cells.iter().map(|c| c.joint.to_string()),
    );
    out.push_str("      </CellData>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
    out
}

/// The collection text naming `files` at `timesteps` (cycles).
pub(crate) fn collection_pvd(files: &[String], timesteps: &[f64]) -> String {
    let mut out = String::from("<?xml version=\"1.0\"?>\n");
    out.push_str(
        "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (f, t) in files.iter().zip(timesteps) {
        let _ = writeln!(
            out,
            "    <DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{f}\"/>"
        );
    }
    out.push_str("  </Collection>\n</VTKFile>\n");
    out
}

/// Writes the time series of `ws` (evaluated on `skel` with `record`) into
/// `dir`: one `.vtp` per sample, then `fin.pvd`. With `limits` (for `skel`)
/// the links also carry `share_of_limit`. The folder is rewritten as one
/// [`OutputSet`]. Returns the collection's path and the set's warnings.
pub fn write_series(
    dir: &Path,
    skel: &Skeleton,
    ws: &Workspace,
    limits: Option<&Limits>,
) -> Result<(PathBuf, Vec<String>)> {
    if !ws.options().record {
        return Err(Error::setting(
            "vtk",
            "the workspace keeps no positions: build it with EvalOptions { record: true, .. }",
        ));
    }
    if limits.is_some_and(|m| m.link.len() != skel.links().len()) {
        return Err(Error::setting(
            "vtk",
            "the limits were built for another skeleton",
        ));
    }
    let out = OutputSet::open(dir)?;
    let n = ws.samples();
    let mut files = Vec::with_capacity(n);
    for k in 0..n {
        let name = sample_file_name(k, n);
        out.write(&name, sample_vtp(skel, ws, k, limits).as_bytes())?;
        files.push(name);
    }
    out.write(PVD_NAME, collection_pvd(&files, ws.phases()).as_bytes())?;
    let warnings = out.warnings().to_vec();
    out.commit()?;
    Ok((dir.join(PVD_NAME), warnings))
}
