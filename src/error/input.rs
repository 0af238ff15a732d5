//! What is wrong with an input file: one variant per class of fault, each
//! with the fields (radial, joint, column, key...) a caller can match on.

use super::{CellFault, PolygonFault};

/// What is wrong with an input file. Each variant is one class of fault.
/// New classes may be added: match with a `_` arm.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// The file holds no data rows.
    #[error("the file is empty: it needs a header `{expected}` and at least one data row")]
    Empty {
        /// The header the file should start with.
        expected: String,
    },
    /// The file is not text.
    #[error("the file is not UTF-8 text (binary data?): export it as a plain CSV/TOML file")]
    NotText,
    /// An HDF5 file (DeepLabCut's default output) where a CSV is read.
    #[error("this is an HDF5 file (DeepLabCut's default output), which the command line does not read: read it from Python (`pip install \"raygait[dlc]\"`, then `raygait.read_deeplabcut(path, ...)`), or have DeepLabCut write a CSV beside it (`deeplabcut.analyze_videos(..., save_as_csv=True)`) and give that")]
    Hdf5,
    /// The file is larger than any input may be.
    #[error("the file is larger than the {max_mb} MB an input may be (see docs/reference-exit-codes.md#limits-of-the-counts)")]
    TooLarge {
        /// The limit, MB.
        max_mb: u64,
    },
    /// A file holds more items than any input may.
    #[error(
        "more than {max} {item}: the limit (see docs/reference-exit-codes.md#limits-of-the-counts)"
    )]
    TooMany {
        /// What is counted (`joints`, `regions`).
        item: String,
        /// The limit.
        max: usize,
    },
    /// A folder (or other non-file) was given where a file is read.
    #[error("is a folder, not a file: name the file inside it")]
    NotAFile,
    /// The header line is missing or misspelled.
    #[error("header is `{found}`, expected `{expected}`: fix the header line")]
    BadHeader {
        /// The header wanted.
        expected: String,
        /// The header found.
        found: String,
    },
    /// A row has the wrong number of fields.
    #[error(
        "row has {found} fields, expected {expected}: remove stray columns or fill missing ones"
    )]
    FieldCount {
        /// Fields wanted.
        expected: usize,
        /// Fields found.
        found: usize,
    },
    /// A field is not a number.
    #[error("column `{column}`: `{value}` is not a number")]
    NotNumeric {
        /// Column name.
        column: String,
        /// Text found.
        value: String,
    },
    /// A field is NaN, infinite or overflows f64.
    #[error("column `{column}`: `{value}` is not a finite number")]
    NonFinite {
        /// Column name.
        column: String,
        /// Text found.
        value: String,
    },
    /// A field should be a non-negative integer index.
    #[error("column `{column}`: `{value}` is not a whole number >= {min}")]
    NotIndex {
        /// Column name.
        column: String,
        /// Text found.
        value: String,
        /// Smallest allowed value.
        min: u32,
    },
    /// The same (radial, joint) appears twice.
    #[error(
        "radial {radial}, joint {joint} appears twice (first on line {first_line}): delete one row"
    )]
    DuplicateJoint {
        /// Radial number.
        radial: u32,
        /// Joint number.
        joint: u32,
        /// Line of the first occurrence.
        first_line: usize,
    },
    /// A radial's joints are not numbered 0..n without gaps.
    #[error("radial {radial}: joint {missing} is missing (joints must be numbered 0, 1, 2, ... without gaps)")]
    JointGap {
        /// Radial number.
        radial: u32,
        /// First missing joint number.
        missing: u32,
    },
    /// Radials are not numbered 1..R without gaps.
    #[error("radial {missing} is missing: radials must be numbered 1..R from the leading edge without gaps")]
    RadialGap {
        /// First missing radial number.
        missing: u32,
    },
    /// A radial has fewer than two joints.
    #[error("radial {radial} has {joints} joint(s): a radial needs a root joint 0 and at least one more")]
    TooFewJoints {
        /// Radial number.
        radial: u32,
        /// Joints found.
        joints: usize,
    },
    /// Fewer than two radials.
    #[error("the skeleton has {radials} radial(s): cross-bracing needs at least two")]
    TooFewRadials {
        /// Radials found.
        radials: usize,
    },
    /// Two consecutive joints of a radial coincide in the plane.
    #[error("radial {radial}, segment {segment} (joints {a}-{b}) has zero length: joints coincide; remove the duplicate joint")]
    ZeroSegment {
        /// Radial number.
        radial: u32,
        /// Segment number (1-based).
        segment: u32,
        /// Inner joint.
        a: u32,
        /// Outer joint.
        b: u32,
    },
    /// A cross-brace link has zero rest length.
    #[error("cross-brace link radial {radial}-{next}, joint {joint} has zero rest length: the joints of neighbouring radials coincide")]
    ZeroLink {
        /// Radial number of the inner side.
        radial: u32,
        /// The next radial.
        next: u32,
        /// Joint number.
        joint: u32,
    },
    /// The rest pose is not flat.
    #[error("radial {radial}, joint {joint}: rest z = {z} mm exceeds the flatness tolerance {tol} mm; digitize the fin flat or raise the tolerance (--max-rest-z)")]
    NotFlat {
        /// Radial number.
        radial: u32,
        /// Joint number.
        joint: u32,
        /// Rest z found (mm).
        z: f64,
        /// Tolerance (mm).
        tol: f64,
    },
    /// A rest coordinate beyond any fin's size (squared lengths would
    /// overflow, and no fin is that large).
    #[error("radial {radial}, joint {joint}: {axis} = {value:e} mm is beyond the +-{max:e} mm a coordinate may be (see docs/reference-exit-codes.md#limits-of-the-counts); coordinates are millimetres")]
    CoordinateTooLarge {
        /// Radial number.
        radial: u32,
        /// Joint number.
        joint: u32,
        /// The axis (`x`, `y`, `z`).
        axis: String,
        /// The value found (mm).
        value: f64,
        /// The limit (mm).
        max: f64,
    },
    /// No joint lies outward of the body midline (x > 0): a left fin, or
    /// x measured from the tip.
    /// Reported at the line of the joint with the largest x.
    #[error("every joint lies at x <= 0 (the largest x, on this line, is {x_max} mm): x is measured outward from the body midline, so a right fin has positive x; mirror a left fin (x -> -x)")]
    NoSpan {
        /// The largest x (mm).
        x_max: f64,
    },
    /// The joints span no chord (all at one y).
    #[error("every joint lies at y = {y} mm: the fin has no chord; y runs chord-wise, from the leading edge toward the tail")]
    NoChord {
        /// The y of every joint (mm).
        y: f64,
    },
    /// A radial whose joint 0 is not its joint nearest the body.
    #[error("radial {radial}: joint {joint} (x = {x} mm) is nearer the body than the root joint 0 (x = {root_x} mm): number each radial's joints from the fin root outward (is the radial reversed?)")]
    RootNotInnermost {
        /// Radial number.
        radial: u32,
        /// A joint nearer the body than joint 0.
        joint: u32,
        /// Its x (mm).
        x: f64,
        /// The x of joint 0 (mm).
        root_x: f64,
    },
    /// Two radials cross each other in the rest pose.
    #[error("radial {radial}, segment {segment} crosses radial {other}, segment {other_segment} in the rest pose near (x, y) = ({x:.3}, {y:.3}) mm: radials of a fin do not cross; fix the joint order or pass --allow-crossing-radials")]
    CrossingRadials {
        /// Radial number.
        radial: u32,
        /// Its segment (1-based).
        segment: u32,
        /// The radial it crosses.
        other: u32,
        /// That radial's segment.
        other_segment: u32,
        /// The crossing point, x (mm).
        x: f64,
        /// The crossing point, y (mm).
        y: f64,
    },
    /// A TOML document could not be parsed, or a value has the wrong type, or
    /// a key is missing or repeated (see [`InputError::toml`]).
    #[error("{reason}")]
    Toml {
        /// The key the fault names, when the parser names one (a missing or
        /// repeated key).
        key: Option<String>,
        /// The parser's message.
        reason: String,
    },
    /// A value is outside its allowed range.
    #[error("`{item}` = {value}: {reason}")]
    OutOfRange {
        /// The key or item.
        item: String,
        /// The value found, as text.
        value: String,
        /// What is allowed.
        reason: String,
    },
    /// A file that an input points to does not exist or cannot be read.
    #[error("`{item}` points to `{target}`, which cannot be read: {reason}")]
    MissingFile {
        /// The key naming the file.
        item: String,
        /// The file it names.
        target: String,
        /// The I/O reason.
        reason: String,
    },
    /// An IRJP change would move a joint onto or past its neighbour on the
    /// radial (or past the root or margin joint, which stay fixed).
    #[error("radial {radial}: joint {joint} would move onto or past joint {past}{}; use a smaller change", if *past == 0 { " (the root joint, which stays fixed)" } else if *is_margin { " (the margin joint, which stays fixed)" } else { "" })]
    JointCrossing {
        /// Radial number.
        radial: u32,
        /// The joint that moves.
        joint: u32,
        /// The neighbouring joint it would reach or pass.
        past: u32,
        /// Whether `past` is the margin joint.
        is_margin: bool,
    },
    /// An IRJP change would leave a segment shorter than the tolerance.
    #[error("radial {radial}, segment {segment} (joints {}-{segment}) would be {length:.4} mm long, below the tolerance {min:.4} mm; use a smaller change or lower the tolerance", segment - 1)]
    SegmentTooShort {
        /// Radial number.
        radial: u32,
        /// Segment number (1-based).
        segment: u32,
        /// Its length after the change (mm).
        length: f64,
        /// The tolerance (mm).
        min: f64,
    },
    /// A key the file format does not know (often a misspelling).
    #[error("unknown key `{key}`: allowed keys here are {allowed}")]
    UnknownKey {
        /// The key found.
        key: String,
        /// The keys allowed at that place.
        allowed: String,
    },
    /// A region file defines no region.
    #[error("the file defines no [[region]]: add at least one with name, polygon, mean, sd and n")]
    NoRegions,
    /// A region name that cannot be shown as it is.
    #[error(
        "region name `{name}`: a name is 1 to 80 printable characters (no control characters)"
    )]
    RegionName {
        /// The name, escaped and clipped.
        name: String,
    },
    /// Two regions of one file share a name.
    #[error("region `{name}` is defined twice: give each region its own name")]
    DuplicateRegion {
        /// The name.
        name: String,
    },
    /// A region's polygon has no proper interior.
    #[error("region `{region}`: degenerate polygon: {fault}")]
    DegeneratePolygon {
        /// The region.
        region: String,
        /// What is wrong with it.
        fault: PolygonFault,
    },
    /// Two regions share area.
    #[error("regions `{a}` and `{b}` overlap near (u, v) = ({u:.4}, {v:.4}): regions may share edges but not area")]
    OverlappingRegions {
        /// The region listed first.
        a: String,
        /// The region listed second.
        b: String,
        /// A point (u = x/span) inside both.
        u: f64,
        /// A point (v = (y - y_min)/chord) inside both.
        v: f64,
    },
    /// A region's mean failure strain is not a positive fraction.
    #[error("region `{region}`: mean failure strain {mean} must be a fraction in (0, 10] (e.g. 0.0989 for 9.89%, not 9.89)")]
    RegionMean {
        /// The region.
        region: String,
        /// The value found.
        mean: f64,
    },
    /// A region's SD of the failure strain is negative or not finite.
    #[error("region `{region}`: SD {sd} must be a finite fraction >= 0")]
    RegionSd {
        /// The region.
        region: String,
        /// The value found.
        sd: f64,
    },
    /// A Weibull region's SD / mean is outside what its shape can be solved for.
    #[error("region `{region}`: a Weibull failure strain needs SD / mean in [{lo}, {hi}], not {cv:.4e}: give SD = 0 for a fixed limit, or another distribution")]
    RegionSpread {
        /// The region.
        region: String,
        /// SD / mean found.
        cv: f64,
        /// The smallest accepted.
        lo: f64,
        /// The largest accepted.
        hi: f64,
    },
    /// A region has no tensile samples.
    #[error("region `{region}`: n = 0: a limit needs at least one tensile sample")]
    RegionSamples {
        /// The region.
        region: String,
    },
    /// No region contains any link of the skeleton.
    #[error("the regions cover none of the fin (all {links} link midpoints lie outside every polygon): polygons are in u = x/span, v = (y - y_min)/chord, both 0..1")]
    RegionsMissFin {
        /// Links of the skeleton.
        links: usize,
    },
    /// A tensile record's header lacks a column the analysis needs.
    #[error("no {column} column in the header `{header}`: name the columns time, load and extensometer displacement, with units, e.g. `time_s,load_N,displacement_mm`")]
    MissingColumn {
        /// The role missing (`time`, `load`, `displacement`).
        column: String,
        /// The header found.
        header: String,
    },
    /// More than one header column could serve one role.
    #[error("columns {candidates} could each be the {column} column: rename all but one (a crosshead column is skipped by name)")]
    AmbiguousColumn {
        /// The role.
        column: String,
        /// The candidate headers, quoted and comma-separated.
        candidates: String,
    },
    /// A header column names a unit raygait does not convert.
    #[error("column `{column}`: unit `{unit}` is not understood; use one of {allowed}")]
    UnknownUnit {
        /// The header cell.
        column: String,
        /// The unit found.
        unit: String,
        /// The units accepted for that column.
        allowed: String,
    },
    /// Time does not increase from one row to the next.
    #[error("time {time} s is not after {previous} s on line {previous_line}: rows must be in recording order with strictly increasing time")]
    TimeNotIncreasing {
        /// Time on this row (s).
        time: f64,
        /// Time on the previous row (s).
        previous: f64,
        /// Line of the previous row.
        previous_line: usize,
    },
    /// The load never rises above zero.
    #[error("the load never rises above zero (largest {largest} N): check the load column and its sign (tension positive)")]
    NoPeakLoad {
        /// The largest load (N).
        largest: f64,
    },
    /// The load never drops to the failure fraction of its peak.
    #[error("the load never drops to {percent}% of its peak {peak} N (line {peak_line}): after the peak it falls only to {lowest} N ({lowest_percent:.1}% of the peak) by the last row; the test stopped before failure: record until the tissue fails, or leave this sample out")]
    NoFailure {
        /// The failure fraction, percent (40).
        percent: f64,
        /// Peak load (N).
        peak: f64,
        /// Line of the peak.
        peak_line: usize,
        /// Lowest load after the peak (N).
        lowest: f64,
        /// That load as a percentage of the peak.
        lowest_percent: f64,
    },
    /// The extensometer never reads above its first value.
    #[error("the displacement never rises above its first value {first} mm (largest {largest} mm): a reversed or stuck extensometer? check the displacement column and its sign (extension positive)")]
    DisplacementNeverRises {
        /// First displacement (mm).
        first: f64,
        /// Largest displacement (mm).
        largest: f64,
    },
    /// A strain no tissue reaches: the gauge length is too small.
    #[error("displacement {displacement} mm over the gauge length {gauge} mm is a strain of {strain:e}, beyond the {max} a record may reach: give the gauge length in mm")]
    StrainTooLarge {
        /// The strain (fraction).
        strain: f64,
        /// The displacement from the first row (mm).
        displacement: f64,
        /// The gauge length (mm).
        gauge: f64,
        /// The limit (fraction).
        max: f64,
    },
    /// The failure point lies at or below the starting displacement.
    #[error("the failure strain is {strain}, not above zero: the displacement at failure is not above its first value; check the displacement column")]
    FailureStrainNotPositive {
        /// The failure strain (fraction).
        strain: f64,
    },
    /// A record has too few rows to find a peak and a failure.
    #[error("the record has {rows} data row(s): a tensile test needs at least {min}")]
    TooFewRows {
        /// Data rows found.
        rows: usize,
        /// Rows needed.
        min: usize,
    },
    /// A sample lacks one of its descriptors (gauge length, species, fin, site).
    #[error("the sample has no `{key}`: give it in the record's header (`# {key}: ...`) or in a `samples.toml` entry for this file")]
    MissingMetadata {
        /// The key missing.
        key: String,
    },
    /// A sidecar entry and the record's own header disagree (reported at the
    /// sidecar's line).
    #[error("`{key}` is `{sidecar}` here but `{header}` in the header of the record this entry names (its line {header_line}): make them agree or give it in one place only")]
    MetadataConflict {
        /// The key.
        key: String,
        /// Value in the record's header.
        header: String,
        /// 1-based line of that value in the record.
        header_line: usize,
        /// Value in the sidecar.
        sidecar: String,
    },
    /// A sample names a site its species' sites file does not define.
    #[error("site `{site}` is not in {sites_file}, the sites file of the sample's species (its sites: {known}): fix the sample's site or add the site")]
    UnknownSite {
        /// The site named by the sample.
        site: String,
        /// The sites file of the sample's species.
        sites_file: String,
        /// The sites it defines.
        known: String,
    },
    /// Samples of a species that no sites file describes.
    #[error("species `{species}` has no sites file (sites files are given for: {known}): pass its SITES.toml with --sites, or leave its records out")]
    UnknownSpecies {
        /// The species.
        species: String,
        /// Species with a sites file.
        known: String,
    },
    /// A radial of a flat/deformed pair is missing or does not match.
    #[error("radial {radial}: {what}")]
    RadialMismatch {
        /// Radial number.
        radial: u32,
        /// What is wrong and what would fix it.
        what: String,
    },
    /// An envelope file is malformed or inconsistent.
    #[error("{}{reason}", lead(item, ": "))]
    Envelope {
        /// The part of the file at fault, when it is one part: a key
        /// (`config.x`) or a cell (`cell 17`).
        item: Option<String>,
        /// What is wrong and what would fix it.
        reason: String,
    },
    /// An envelope checkpoint is damaged or belongs to another run.
    #[error("checkpoint: {}{reason}", lead(&cell.map(|k| format!("cell {k}")), " "))]
    Checkpoint {
        /// The cell a record holds, when the fault is in that cell's record.
        cell: Option<usize>,
        /// What is wrong and what would fix it.
        reason: String,
    },
    /// A shard's file was given where the whole envelope is needed (a
    /// query): a shard holds every `count`-th cell only.
    #[error("is shard {index}/{count} of an envelope: it holds only every {count}th cell, so a query would take the other shards' cells for infeasible; join all {count} shard files with `raygait envelope merge` and query the merged envelope.json")]
    ShardQuery {
        /// The shard's index (1-based).
        index: usize,
        /// Number of shards.
        count: usize,
    },
    /// A cell of an envelope file (`index`: its place in `cells`) or of a
    /// checkpoint (`index` absent; the line is the record's) that parses
    /// but cannot be right.
    #[error("{}cell {k}: {fault}: the file was edited or damaged; recompute it (delete a checkpoint to start over)", index.map_or(String::new(), |i| format!("cells[{i}], ")))]
    BadCell {
        /// Place in the envelope file's `cells` list (0-based).
        index: Option<usize>,
        /// The cell number k.
        k: usize,
        /// What is wrong (boxed: it is the largest fault, and errors stay
        /// small on the happy path).
        fault: Box<CellFault>,
    },
    /// A track's chord station is not a fraction of the chord.
    #[error("column `station`: {value} is not a chord fraction in [0, 1] (0 = leading edge, 1 = trailing edge): give stations as fractions of the chord, not mm")]
    StationOutOfRange {
        /// The station found.
        value: f64,
    },
    /// Two samples of one station share a time.
    #[error(
        "station {station}: t = {t} s appears twice (first on line {first_line}): delete one row"
    )]
    DuplicateSample {
        /// Chord station.
        station: f64,
        /// Time (s).
        t: f64,
        /// Line of the first occurrence.
        first_line: usize,
    },
    /// A station's samples go back in time.
    #[error("station {station}: t = {t} s comes after t = {previous} s (line {previous_line}): rows of one station must be in time order (concatenated trials? split them into separate files)")]
    TimeOrder {
        /// Chord station.
        station: f64,
        /// Time found (s).
        t: f64,
        /// Time of the previous row of this station (s).
        previous: f64,
        /// Line of that row.
        previous_line: usize,
    },
    /// A station has no usable sample.
    #[error("station {station}: no usable sample (every z is empty, NaN or below the likelihood cutoff): drop the station or lower the cutoff")]
    NoUsableSamples {
        /// Chord station, or the body part and its station.
        station: String,
    },
    /// A DeepLabCut file's header has the wrong number of rows.
    #[error("DeepLabCut header has {found} row(s) before the first frame; expected 3 (scorer, bodyparts, coords) or 4 (scorer, individuals, bodyparts, coords)")]
    DlcHeaderDepth {
        /// Header rows found.
        found: usize,
    },
    /// A DeepLabCut file's `coords` row is not x, y, likelihood per body part.
    #[error("DeepLabCut column {column}: coords `{found}`, expected `{expected}` (each body part has x, y, likelihood in that order)")]
    DlcCoords {
        /// 1-based column.
        column: usize,
        /// The coordinate name found.
        found: String,
        /// The coordinate name expected.
        expected: String,
    },
    /// A body part named in the station map is not in the DeepLabCut file.
    #[error("body part `{bodypart}` (in the station map) is not in the file; it has: {available}")]
    DlcMissingBodypart {
        /// The body part.
        bodypart: String,
        /// The body parts the file has.
        available: String,
    },
    /// The DeepLabCut individual to use is not determined: the one asked for
    /// is not in the file, or none was asked for and the file tracks several.
    #[error("{}", match asked {
        Some(i) => format!("individual `{i}` is not in the file; it has: {}", available.join(", ")),
        None => format!(
            "the file tracks {} individuals ({}): choose one with --dlc-individual or `individual`",
            available.len(),
            available.join(", ")
        ),
    })]
    DlcIndividual {
        /// The individual asked for (`--dlc-individual`, `individual`).
        asked: Option<String>,
        /// The individuals the file has (when none was asked for, the
        /// animals only, without DeepLabCut's `single`).
        available: Vec<String>,
    },
    /// DeepLabCut frame indices repeat or go back.
    #[error("frame {frame} comes after frame {previous}: frame indices must increase")]
    FrameOrder {
        /// Frame index found.
        frame: u64,
        /// Previous frame index.
        previous: u64,
    },
    /// A CSV row the reader cannot split into fields (an unclosed quote, a
    /// stray byte).
    #[error("unreadable CSV row: {reason}")]
    UnreadableRow {
        /// The CSV reader's message.
        reason: String,
    },
    /// Any other fault, stated in words.
    #[error("{}{reason}", lead(item, ": "))]
    Other {
        /// The entry at fault (`[box.cownose]`, `radial 3, joint 2`), when
        /// the fault is in one entry.
        item: Option<String>,
        /// What is wrong and what would fix it.
        reason: String,
    },
}

impl InputError {
    /// The fault of key `item` naming `target`, which is not a readable
    /// file: a folder is said to be one, anything else missing.
    pub fn missing_file(item: &str, target: &std::path::Path) -> Self {
        let reason = if target.is_dir() {
            "is a folder, not a file"
        } else {
            "no such file"
        };
        InputError::MissingFile {
            item: item.into(),
            target: crate::error::shown_path(target),
            reason: reason.into(),
        }
    }

    /// A TOML fault from the parser's `message`; the key is taken from the
    /// message where serde names one (`missing field `k``, `duplicate key
    /// `k``, `duplicate field `k``).
    pub fn toml(message: impl Into<String>) -> Self {
        let reason = message.into();
        let key = ["missing field `", "duplicate key `", "duplicate field `"]
            .iter()
            .find_map(|p| reason.split_once(p))
            .and_then(|(_, rest)| rest.split_once('`'))
            .map(|(k, _)| k.to_string());
        InputError::Toml { key, reason }
    }

    /// A fault with no variant of its own, in the entry `item` if it is in one.
    pub fn other(item: Option<String>, reason: impl Into<String>) -> Self {
        InputError::Other {
            item,
            reason: reason.into(),
        }
    }
}

/// `item` and `sep` when there is an item, else nothing: the lead-in of a
/// message that names its item.
fn lead(item: &Option<String>, sep: &str) -> String {
    item.as_ref().map_or(String::new(), |i| format!("{i}{sep}"))
}
