//! The report tables (CSV) of the analyses: one simulated gait's links and
//! positions (the `simulate` contract: links CSV
//! `radial,joint,peak_strain,rest_length_mm,area_mm2`, positions CSV
//! `step,radial,joint,x,y,z`), the local sensitivity's joint map, and the
//! Sobol and Morris indices. These column names are contracts.

use crate::analysis::sensitivity::sobol::{MorrisResult, SobolResult};
use crate::analysis::sensitivity::JointGradient;
use crate::io::table::Table;
use crate::model::kinematics::Workspace;
use crate::model::regions::{Limits, RegionSet, Verdict};
use crate::model::skeleton::Skeleton;

/// The contract columns of the links table.
const LINKS_HEADER: &str = "radial,joint,peak_strain,rest_length_mm,area_mm2";

/// The links table `radial,joint,peak_strain,rest_length_mm,area_mm2`.
pub(crate) fn links_csv(skel: &Skeleton, ws: &Workspace) -> String {
    let mut table = Table::new(&[], LINKS_HEADER.split(','));
    for (l, link) in skel.links().iter().enumerate() {
        table.row(&[
            link.radial.into(),
            link.joint.into(),
            ws.peak_strain(l).into(),
            link.rest_length.into(),
            link.area.into(),
        ]);
    }
    table.finish()
}

/// The links table with region columns after the contract columns:
/// `radial,joint,peak_strain,rest_length_mm,area_mm2,region,limit,share_of_limit,failure_probability`.
/// `limit` is the level-k limit of the link's region (fraction; mean - k*SD
/// for a Normal), `share_of_limit` peak strain / limit,
/// `failure_probability` P(threshold <= peak strain) under the region's
/// law. `limits` and `verdict` belong to
/// `set` on `skel` with the gait of `ws`.
pub(crate) fn links_csv_with_regions(
    skel: &Skeleton,
    ws: &Workspace,
    set: &RegionSet,
    limits: &Limits,
    verdict: &Verdict,
) -> String {
    let regions = "region,limit,share_of_limit,failure_probability".split(',');
    let mut table = Table::new(&[], LINKS_HEADER.split(',').chain(regions));
    for (l, link) in skel.links().iter().enumerate() {
        table.row(&[
            link.radial.into(),
            link.joint.into(),
            ws.peak_strain(l).into(),
            link.rest_length.into(),
            link.area.into(),
            (&set.regions[limits.region_of[l]].name).into(),
            limits.link[l].into(),
            verdict.link_share[l].into(),
            verdict.link_failure_probability[l].into(),
        ]);
    }
    table.finish()
}

/// The positions table `step,radial,joint,x,y,z` (mm); step k is phase k/N.
/// Needs a workspace built with `record`.
pub(crate) fn positions_csv(skel: &Skeleton, ws: &Workspace) -> String {
    let mut table = Table::new(&[], "step,radial,joint,x,y,z".split(','));
    for k in 0..ws.samples() {
        for r in 1..=skel.radials() {
            for j in 0..=skel.segments(r) {
                let p = ws.position(k, r, j);
                table.row(&[
                    k.into(),
                    r.into(),
                    j.into(),
                    p[0].into(),
                    p[1].into(),
                    p[2].into(),
                ]);
            }
        }
    }
    table.finish()
}

/// The joint map as CSV `radial,joint,x_mm,y_mm,outward_per_mm,inward_per_mm`.
pub(crate) fn joint_map_csv(map: &[JointGradient]) -> String {
    let mut table = Table::new(
        &[],
        "radial,joint,x_mm,y_mm,outward_per_mm,inward_per_mm".split(','),
    );
    for g in map {
        table.row(&[
            g.radial.into(),
            g.joint.into(),
            g.x_mm.into(),
            g.y_mm.into(),
            g.outward_per_mm.into(),
            g.inward_per_mm.into(),
        ]);
    }
    table.finish()
}

/// The indices as CSV `factor,s1,s1_lo,s1_hi,st,st_lo,st_hi`.
pub(crate) fn sobol_csv(r: &SobolResult) -> String {
    let mut table = Table::new(&[], "factor,s1,s1_lo,s1_hi,st,st_lo,st_hi".split(','));
    for i in &r.indices {
        table.row(&[
            (&i.name).into(),
            i.s1.into(),
            i.s1_lo.into(),
            i.s1_hi.into(),
            i.st.into(),
            i.st_lo.into(),
            i.st_hi.into(),
        ]);
    }
    table.finish()
}

/// The effects as CSV `factor,mu,mu_star,sigma`.
pub(crate) fn morris_csv(r: &MorrisResult) -> String {
    let mut table = Table::new(&[], "factor,mu,mu_star,sigma".split(','));
    for e in &r.effects {
        table.row(&[
            (&e.name).into(),
            e.mu.into(),
            e.mu_star.into(),
            e.sigma.into(),
        ]);
    }
    table.finish()
}
