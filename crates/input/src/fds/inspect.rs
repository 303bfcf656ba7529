//! `inspect`: what an FDS case holds, for people (Display) and tools (JSON).
//!
//! Role: parse the `.smv`, build the domain, and describe every mesh, obstruction count, vent,
//! slice / SMOKE3D / Plot3D entry (quantity, units, frames, times, value range) and the
//! obstruction/vent events. A data file that is missing or unreadable does not stop the
//! inspection: its entry gets a status line saying so.
//!
//! Every file also says what it can serve (`serves`): camera views, maps, targets and beams,
//! or why not (not a smoke quantity, a vertical plane, a 3-D visibility slice, a missing
//! file), naming the scene file's `source = "…"` that forces it.
//!
//! Invariants: value ranges come from reading every frame (exact; SMOKE3D soot bytes converted to
//! K in 1/m, other SMOKE3D quantities reported as bytes 0..254) unless `scan_values` is false or
//! the byte budget is spent; then FDS's own summaries (`.sf.bnd` time/min/max lines, `.s3d.sz`
//! frame maxima) give the range and the status says so.
//! Units as the files state them.
use super::binary::NamedBy;
use super::geometry::build_domain;
use super::plot3d::Plot3dFile;
use super::slice::{slice_role, SliceFile, SliceRole};
use super::slice2d::{orientation, Orientation};
use super::smoke3d::{byte_to_extinction, density_path, is_soot_entry, Smoke3dFile, SzFile};
use super::smv::{parse_smv_file, ObjectEvent, Plot3dEntry, SliceEntry, SliceKind, Smoke3dEntry, Smoke3dKeyword, Smv};
use crate::error::{InputError, Limits};
use serde::Serialize;
use sightline_field::MultiMesh;
use std::fmt;
use std::path::{Path, PathBuf};

/// Options of [`inspect`].
#[derive(Debug, Clone, PartialEq)]
pub struct InspectOptions {
    /// Limits on what headers may claim.
    pub limits: Limits,
    /// Read every frame to report value ranges (default true).
    pub scan_values: bool,
    /// Data bytes read for value ranges at most (default 1 GiB); files beyond it take their
    /// range from FDS's `.sf.bnd` / `.s3d.sz` summaries when present.
    pub max_scan_bytes: u64,
}

impl Default for InspectOptions {
    fn default() -> Self {
        InspectOptions {
            limits: Limits::default(),
            scan_values: true,
            max_scan_bytes: 1 << 30,
        }
    }
}

/// One mesh.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InspectedMesh {
    /// 1-based mesh number.
    pub number: usize,
    /// Mesh ID.
    pub id: String,
    /// Cells per axis.
    pub cells: [usize; 3],
    /// Lower corner (m).
    pub min: [f64; 3],
    /// Upper corner (m).
    pub max: [f64; 3],
    /// True when an axis has unequal cell widths.
    pub stretched: bool,
    /// Smallest cell width (m).
    pub min_cell: f64,
    /// Obstruction pieces listed for this mesh.
    pub obstructions: usize,
    /// Vents listed for this mesh.
    pub vents: usize,
}

/// One data file named by the `.smv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InspectedFile {
    /// Keyword (`SLCF`, `SLCC`, `SMOKF3D`, `PL3D`, …).
    pub keyword: String,
    /// 1-based mesh.
    pub mesh: usize,
    /// File name as the `.smv` gives it.
    pub file: String,
    /// `.smv` line.
    pub line: usize,
    /// Quantity label(s).
    pub quantity: String,
    /// Units.
    pub units: String,
    /// For slices: index bounds; for the others empty.
    pub bounds: Vec<i64>,
    /// For slices: spans all three axes.
    pub is_3d: bool,
    /// `ok`, or why the file could not be read (missing, malformed …).
    pub status: String,
    /// Frames found.
    pub frames: usize,
    /// Frame times (s).
    pub times: Vec<f64>,
    /// Value range (min, max) over all frames, in `range_units`.
    pub range: Option<[f64; 2]>,
    /// Units of `range`.
    pub range_units: String,
    /// Mass extinction coefficient on a SMOKF3D line (m²/kg).
    pub mass_extinction: Option<f64>,
    /// A `.s3dd` density file is present.
    pub has_density_file: bool,
    /// What it can serve (views, maps, targets, beams) and with which `source = "…"`, or why
    /// it serves nothing.
    pub serves: String,
}

/// One obstruction piece.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InspectedObstruction {
    /// 1-based mesh.
    pub mesh: usize,
    /// `! ID` or `OBST <mesh>.<n>`.
    pub id: String,
    /// Lower corner (m).
    pub min: [f64; 3],
    /// Upper corner (m).
    pub max: [f64; 3],
    /// Colour (RGB 0..1) when the file gives one.
    pub colour: Option<[f32; 3]>,
}

/// One vent.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InspectedVent {
    /// 1-based mesh.
    pub mesh: usize,
    /// Surface name (or the index when unknown).
    pub surface: String,
    /// Lower corner (m).
    pub min: [f64; 3],
    /// Upper corner (m).
    pub max: [f64; 3],
    /// FDS-generated exterior patch.
    pub dummy: bool,
}

/// A quantity's range over all files that hold it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QuantityRange {
    /// Keyword family (`slice`, `smoke3d`, `plot3d`).
    pub family: String,
    /// Quantity label.
    pub quantity: String,
    /// Units.
    pub units: String,
    /// Min over all readable files.
    pub min: f64,
    /// Max over all readable files.
    pub max: f64,
    /// Files counted.
    pub files: usize,
}

/// An obstruction or vent event.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InspectedEvent {
    /// Keyword.
    pub keyword: String,
    /// 1-based mesh.
    pub mesh: usize,
    /// 1-based number within the mesh.
    pub number: i64,
    /// Time (s).
    pub time: f64,
}

/// What a case holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inspection {
    /// The `.smv`.
    pub smv: PathBuf,
    /// `FDS a.b.c`.
    pub format: String,
    /// The version line as written.
    pub version: Option<String>,
    /// CHID.
    pub chid: Option<String>,
    /// TITLE.
    pub title: Option<String>,
    /// T_BEGIN, T_END.
    pub times: Option<[f64; 2]>,
    /// Meshes.
    pub meshes: Vec<InspectedMesh>,
    /// Domain bounds, lower corner (m).
    pub domain_min: [f64; 3],
    /// Domain bounds, upper corner (m).
    pub domain_max: [f64; 3],
    /// Total cells.
    pub cells: usize,
    /// Obstruction pieces (over all meshes).
    pub obstructions: usize,
    /// Thin obstructions (thickened to one cell).
    pub thin_obstructions: usize,
    /// Solid cells.
    pub solid_cells: usize,
    /// Vents (over all meshes).
    pub vents: usize,
    /// Every obstruction piece.
    pub obstruction_list: Vec<InspectedObstruction>,
    /// Every vent.
    pub vent_list: Vec<InspectedVent>,
    /// Openings on the outer boundary.
    pub openings: usize,
    /// Surface names in file order.
    pub surfaces: Vec<String>,
    /// Every slice, SMOKE3D and Plot3D file.
    pub files: Vec<InspectedFile>,
    /// Ranges per quantity.
    pub quantities: Vec<QuantityRange>,
    /// HIDE_OBST / SHOW_OBST events.
    pub obstruction_events: Vec<InspectedEvent>,
    /// OPEN_VENT / CLOSE_VENT events.
    pub vent_events: Vec<InspectedEvent>,
    /// Smoke sources `open` would consider, best first.
    pub smoke_sources: Vec<String>,
    /// Things to know (missing files, partly written frames, …).
    pub messages: Vec<String>,
}

impl Inspection {
    /// JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}

/// True when an axis has unequal cell widths beyond the rounding of the `.smv`'s 5-decimal node
/// coordinates (each width is then off by at most 1e-5 m).
fn is_stretched(g: &sightline_field::RectGrid) -> bool {
    (0..3).any(|a| {
        let n = g.nodes(a);
        let first = n[1] - n[0];
        n.windows(2)
            .any(|w| ((w[1] - w[0]) - first).abs() > 2e-5 + 1e-6 * first.abs())
    })
}

/// (min, max) over the lines `time min max` of a `.sf.bnd` file.
fn bnd_range(path: &Path) -> Option<[f64; 2]> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut r = None;
    for l in text.lines() {
        let v: Vec<f64> = l.split_whitespace().filter_map(|x| x.parse().ok()).collect();
        if let [_, a, b] = v[..] {
            range_add(&mut r, a, b);
        }
    }
    r
}

fn range_add(r: &mut Option<[f64; 2]>, a: f64, b: f64) {
    *r = Some(match *r {
        None => [a, b],
        Some([x, y]) => [x.min(a), y.max(b)],
    });
}

fn status_of(e: &InputError) -> String {
    match e {
        InputError::Missing { .. } => "missing (the file does not exist)".to_string(),
        other => format!("unreadable: {other}"),
    }
}

/// The data bytes value ranges may still read ([`InspectOptions::max_scan_bytes`]), shared by
/// the slice and SMOKE3D files in file order.
struct ScanBudget {
    on: bool,
    max: u64,
    scanned: u64,
}

impl ScanBudget {
    /// True (and `size` charged) when value scanning is on and `size` more bytes fit.
    fn take(&mut self, size: u64) -> bool {
        if self.on && self.scanned.saturating_add(size) <= self.max {
            self.scanned += size;
            true
        } else {
            false
        }
    }
}

/// Inspects an FDS case. Only `.smv` and domain errors fail; data-file problems are reported
/// per file.
pub fn inspect(smv_path: &Path, options: &InspectOptions) -> Result<Inspection, InputError> {
    let smv = parse_smv_file(smv_path, &options.limits)?;
    let mut messages = Vec::new();
    let (domain, stats) = build_domain(&smv, &options.limits, &mut messages)?;
    let meshes = inspect_meshes(&smv, &domain);
    let mut files = Vec::new();
    let mut budget = ScanBudget {
        on: options.scan_values,
        max: options.max_scan_bytes,
        scanned: 0,
    };
    for e in &smv.slices {
        let mut f = inspect_slice(&smv, e, options, &mut budget, &mut messages);
        f.serves = with_status(&f.status, serves_slice(&smv, e, &f));
        files.push(f);
    }
    for e in &smv.smoke3d {
        let mut f = inspect_smoke3d(&smv, &domain, e, options, &mut budget, &mut messages);
        f.serves = with_status(&f.status, serves_smoke3d(e, &f));
        files.push(f);
    }
    for e in &smv.plot3d {
        let mut f = inspect_plot3d(&smv, e, options);
        f.serves = with_status(&f.status, serves_plot3d(e));
        files.push(f);
    }
    let smoke_sources = super::smoke_candidates(&smv, &options.limits);
    if smoke_sources.is_empty() {
        messages.push(format!(
            "no smoke quantity in this case (no 3-D slice, SMOKE3D soot, Plot3D or horizontal plane of soot density, extinction, optical density or visibility). To add one, put in the FDS input:\n{}\n  or, for floor maps and beams only, a plane at eye height: &SLCF PBZ=2.0, QUANTITY='EXTINCTION COEFFICIENT', CELL_CENTERED=T /   (scene: source = \"slice2d\")",
            super::lines_for_3d(&domain)
        ));
    }
    let quantities = quantity_ranges(&files);
    let (lo, hi) = domain.bounds();
    Ok(Inspection {
        smv: smv.path.clone(),
        format: smv.format_name(),
        version: smv.version.clone(),
        chid: smv.chid.clone(),
        title: smv.title.clone(),
        times: smv.times.map(|(a, b)| [a, b]),
        meshes,
        domain_min: lo,
        domain_max: hi,
        cells: domain.cell_count(),
        obstructions: stats.obstructions,
        thin_obstructions: stats.thin_obstructions,
        solid_cells: stats.solid_cells,
        vents: smv.meshes.iter().map(|m| m.vents.len()).sum(),
        obstruction_list: obstruction_list(&smv),
        vent_list: vent_list(&smv),
        openings: stats.openings,
        surfaces: smv.surfaces.iter().map(|s| s.name.clone()).collect(),
        files,
        quantities,
        obstruction_events: events(&smv.obst_events),
        vent_events: events(&smv.vent_events),
        smoke_sources,
        messages,
    })
}

/// What can be served: views, maps, targets and beams.
const ALL: &str = "camera views, maps, targets and beams";

/// `serves` of a file that cannot be read now: nothing, and what it would serve.
fn with_status(status: &str, serves: String) -> String {
    if status.starts_with("ok") || serves.starts_with("nothing") {
        serves
    } else {
        let why = if status.starts_with("missing") {
            "the file is missing"
        } else {
            "the file is unreadable"
        };
        format!("nothing now: {why}; with it: {serves}")
    }
}

/// What a slice entry can serve.
fn serves_slice(smv: &Smv, e: &SliceEntry, f: &InspectedFile) -> String {
    if !matches!(e.kind, SliceKind::Node | SliceKind::Cell) {
        return "nothing: not a structured slice".into();
    }
    let Some(role) = slice_role(&e.label) else {
        return format!("nothing: {} is not a smoke quantity", e.label.trim());
    };
    let b: Option<[i64; 6]> = f.bounds.clone().try_into().ok().or(e.bounds);
    let Some(b) = b else {
        return "unknown: no index bounds (the file is unreadable and the .smv gives none)".into();
    };
    let plane_only = matches!(role, SliceRole::OpticalDensity | SliceRole::Visibility);
    let pair = matches!(role, SliceRole::GasDensity | SliceRole::SootMassFraction);
    match orientation(b) {
        Orientation::Volume if plane_only => format!(
            "nothing: a 3-D {} slice is not read (use EXTINCTION COEFFICIENT or SOOT DENSITY for 3-D)",
            e.label.trim()
        ),
        Orientation::Volume if pair => format!(
            "{ALL}, paired with the {} slice of the same meshes (source = \"slice3d\")",
            if role == SliceRole::GasDensity { "SOOT MASS FRACTION" } else { "DENSITY" }
        ),
        Orientation::Volume => format!("{ALL} (source = \"slice3d\")"),
        Orientation::Horizontal if pair => format!(
            "nothing: a 2-D {} plane is not read (write SOOT DENSITY or EXTINCTION COEFFICIENT)",
            e.label.trim()
        ),
        Orientation::Horizontal => {
            let layer = e
                .mesh
                .checked_sub(1)
                .and_then(|m| smv.meshes.get(m))
                .and_then(|m| super::slice2d::layer(e.kind, b[4], &m.nodes[2]).map(|k| (m.nodes[2][k], m.nodes[2][k + 1])));
            match layer {
                Some((lo, hi)) => format!(
                    "maps, targets and beams inside its layer z = {}–{} m (source = \"slice2d\"); no camera views: they need 3-D data",
                    super::slice2d::num(lo),
                    super::slice2d::num(hi)
                ),
                None => format!("nothing: plane index K = {} lies outside mesh {}", b[4], e.mesh),
            }
        }
        Orientation::Vertical => "nothing: a vertical plane (PBX/PBY) only holds lines of sight inside it; maps and beams are read from horizontal planes (PBZ), views from 3-D data".into(),
        Orientation::Other => "nothing: a line or a point, not a plane or volume".into(),
    }
}

/// What a SMOKE3D entry can serve.
fn serves_smoke3d(e: &Smoke3dEntry, f: &InspectedFile) -> String {
    if e.keyword == Smoke3dKeyword::Plain {
        return "nothing: a smokezip SMOKE3D file (no record markers) is not read".into();
    }
    if !is_soot_entry(&e.label, e.mass_extinction) {
        return format!("nothing: {} is not soot", e.label.trim());
    }
    if f.has_density_file {
        format!("{ALL} (source = \"smoke3d\", or \"smoke3d-density\" from its .s3dd)")
    } else {
        format!("{ALL} (source = \"smoke3d\")")
    }
}

/// What a Plot3D entry can serve.
fn serves_plot3d(e: &Plot3dEntry) -> String {
    let smoke: Vec<&str> = e
        .quantities
        .iter()
        .filter(|q| matches!(slice_role(&q.0), Some(SliceRole::Extinction | SliceRole::SootDensity)))
        .map(|q| q.0.trim())
        .collect();
    if smoke.is_empty() {
        format!(
            "nothing: none of its quantities ({}) is smoke",
            e.quantities.iter().map(|q| q.0.trim()).collect::<Vec<_>>().join(", ")
        )
    } else {
        format!("{ALL} from its {} (source = \"plot3d\")", smoke.join(", "))
    }
}

/// Every mesh of the domain, with its `.smv` ID and counts.
fn inspect_meshes(smv: &Smv, domain: &MultiMesh) -> Vec<InspectedMesh> {
    smv.meshes
        .iter()
        .zip(domain.meshes())
        .enumerate()
        .map(|(i, (m, g))| InspectedMesh {
            number: i + 1,
            id: m.id.clone(),
            cells: g.cells(),
            min: g.min(),
            max: g.max(),
            stretched: is_stretched(g),
            min_cell: g.min_cell_size(),
            obstructions: m.obsts.len(),
            vents: m.vents.len(),
        })
        .collect()
}

fn named_by(smv: &Smv, line: usize) -> NamedBy {
    NamedBy {
        file: smv.path.clone(),
        line,
    }
}

/// One slice entry: header, frames, and the value range (read, or from the `.sf.bnd`).
fn inspect_slice(
    smv: &Smv,
    e: &SliceEntry,
    options: &InspectOptions,
    budget: &mut ScanBudget,
    messages: &mut Vec<String>,
) -> InspectedFile {
    let mut f = InspectedFile {
        keyword: e.kind.keyword().to_string(),
        mesh: e.mesh,
        file: e.file.clone(),
        line: e.line,
        quantity: e.label.clone(),
        units: e.units.clone(),
        bounds: e.bounds.map(|b| b.to_vec()).unwrap_or_default(),
        is_3d: e.is_3d().unwrap_or(false),
        status: "ok".into(),
        frames: 0,
        times: Vec::new(),
        range: None,
        range_units: e.units.clone(),
        mass_extinction: None,
        has_density_file: false,
        serves: String::new(),
    };
    if !matches!(e.kind, SliceKind::Node | SliceKind::Cell | SliceKind::Terrain) {
        f.status = "not read (geometry slice)".into();
        return f;
    }
    match SliceFile::open(&smv.file_path(&e.file), Some(&named_by(smv, e.line)), &options.limits) {
        Ok(sf) => {
            f.frames = sf.times.len();
            f.times = sf.times.clone();
            f.bounds = sf.bounds.to_vec();
            let b = sf.bounds;
            f.is_3d = b[0] < b[1] && b[2] < b[3] && b[4] < b[5];
            if sf.trailing_bytes > 0 {
                messages.push(format!(
                    "{}: {} bytes of a partly written last frame ignored",
                    e.file, sf.trailing_bytes
                ));
            }
            let size = sf.frame_bytes.saturating_mul(sf.times.len() as u64);
            if budget.take(size) {
                match sf.value_range() {
                    Ok(Some((a, b))) => f.range = Some([a as f64, b as f64]),
                    Ok(None) => {}
                    Err(err) => f.status = status_of(&err),
                }
            } else if let Some(r) = bnd_range(&smv.file_path(&format!("{}.bnd", e.file))) {
                f.range = Some(r);
                f.status = "ok (range from .sf.bnd)".into();
            }
        }
        Err(err) => f.status = status_of(&err),
    }
    f
}

/// One SMOKE3D entry: frames, the `.sz` check, and the value range (read, or from the `.sz`
/// maxima).
fn inspect_smoke3d(
    smv: &Smv,
    domain: &MultiMesh,
    e: &Smoke3dEntry,
    options: &InspectOptions,
    budget: &mut ScanBudget,
    messages: &mut Vec<String>,
) -> InspectedFile {
    let path = smv.file_path(&e.file);
    let soot = is_soot_entry(&e.label, e.mass_extinction);
    let keyword = match e.keyword {
        Smoke3dKeyword::F => "SMOKF3D",
        Smoke3dKeyword::G => "SMOKG3D",
        Smoke3dKeyword::Plain => "SMOKE3D",
    };
    let mut f = InspectedFile {
        keyword: keyword.to_string(),
        mesh: e.mesh,
        file: e.file.clone(),
        line: e.line,
        quantity: e.label.clone(),
        units: e.units.clone(),
        bounds: Vec::new(),
        is_3d: true,
        status: "ok".into(),
        frames: 0,
        times: Vec::new(),
        range: None,
        range_units: if soot {
            "1/m (K from opacity bytes)".into()
        } else {
            "byte (0..254)".into()
        },
        mass_extinction: e.mass_extinction,
        has_density_file: density_path(&path).exists(),
        serves: String::new(),
    };
    if e.keyword == Smoke3dKeyword::Plain {
        f.status = "not read (smokezip SMOKE3D file without record markers)".into();
        return f;
    }
    match Smoke3dFile::open(&path, Some(&named_by(smv, e.line)), &options.limits) {
        Ok(sf) => {
            f.frames = sf.frames.len();
            f.times = sf.frames.iter().map(|x| x.time).collect();
            let szp = super::smoke3d::sz_path(&path);
            if szp.exists() {
                if let Err(err) = SzFile::open(&szp).and_then(|sz| sz.check(&sf)) {
                    messages.push(format!("{}: {err}", e.file));
                }
            }
            let mesh = domain.meshes().get(e.mesh - 1);
            let dx = mesh.map(|g| g.nodes(0)[1] - g.nodes(0)[0]).unwrap_or(1.0);
            let size: u64 = sf.frames.iter().map(|x| x.n_out as u64).sum();
            if !budget.take(size) {
                if let (true, Ok(sz)) = (soot, SzFile::open(&szp)) {
                    let hi = sz.lines.iter().map(|l| l.max_value).fold(0.0, f64::max);
                    f.range = Some([0.0, byte_to_extinction(hi.round().clamp(0.0, 254.0) as u8, dx)]);
                    f.status = "ok (range from .sz maxima)".into();
                }
            } else {
                smoke3d_range(&sf, soot, dx, &mut f);
            }
        }
        Err(err) => {
            if matches!(err, InputError::Missing { .. }) {
                messages.push(format!(
                    "{} (mesh {}, {}) is missing: the .smv names it at line {}",
                    e.file, e.mesh, e.label, e.line
                ));
            }
            f.status = status_of(&err);
        }
    }
    f
}

/// The range of every frame's bytes (as K in 1/m for soot, as bytes otherwise) into `f.range`;
/// a frame that cannot be read ends the scan and sets `f.status`.
fn smoke3d_range(sf: &Smoke3dFile, soot: bool, dx: f64, f: &mut InspectedFile) {
    let mut r: Option<[f64; 2]> = None;
    for fi in 0..sf.frames.len() {
        match sf.frame_bytes(fi) {
            Ok(bytes) => {
                let lo = bytes.iter().copied().min().unwrap_or(0);
                let hi = bytes.iter().copied().max().unwrap_or(0);
                if soot {
                    range_add(&mut r, byte_to_extinction(lo, dx), byte_to_extinction(hi, dx));
                } else {
                    range_add(&mut r, lo as f64, hi as f64);
                }
            }
            Err(err) => {
                f.status = status_of(&err);
                break;
            }
        }
    }
    f.range = r;
}

/// One Plot3D entry: header, and each quantity's range in the status.
fn inspect_plot3d(smv: &Smv, e: &Plot3dEntry, options: &InspectOptions) -> InspectedFile {
    let labels: Vec<String> = e.quantities.iter().map(|q| q.0.clone()).collect();
    let units: Vec<String> = e.quantities.iter().map(|q| q.2.clone()).collect();
    let mut f = InspectedFile {
        keyword: "PL3D".into(),
        mesh: e.mesh,
        file: e.file.clone(),
        line: e.line,
        quantity: labels.join(", "),
        units: units.join(", "),
        bounds: Vec::new(),
        is_3d: true,
        status: "ok".into(),
        frames: 0,
        times: vec![e.time],
        range: None,
        range_units: units.first().cloned().unwrap_or_default(),
        mass_extinction: None,
        has_density_file: false,
        serves: String::new(),
    };
    match Plot3dFile::open(&smv.file_path(&e.file), Some(&named_by(smv, e.line)), &options.limits) {
        Ok(q) => {
            f.frames = 1;
            if options.scan_values {
                plot3d_ranges(&q, &labels, &units, &mut f);
            }
        }
        Err(err) => f.status = status_of(&err),
    }
    f
}

/// Reads the five quantities: the first one's range into `f.range`, all of them into the
/// status (or the status of the first that cannot be read).
fn plot3d_ranges(q: &Plot3dFile, labels: &[String], units: &[String], f: &mut InspectedFile) {
    let mut ranges = Vec::new();
    for k in 0..5 {
        match q.read_quantity(k) {
            Ok(v) => {
                let lo = v.iter().copied().fold(f32::INFINITY, f32::min) as f64;
                let hi = v.iter().copied().fold(f32::NEG_INFINITY, f32::max) as f64;
                if k == 0 {
                    f.range = Some([lo, hi]);
                }
                ranges.push(format!(
                    "{}: {lo:.4}..{hi:.4} {}",
                    labels.get(k).map(String::as_str).unwrap_or("?"),
                    units.get(k).map(String::as_str).unwrap_or("")
                ));
            }
            Err(err) => {
                f.status = status_of(&err);
                break;
            }
        }
    }
    if f.status == "ok" {
        f.status = format!("ok ({})", ranges.join("; "));
    }
}

/// Per-quantity ranges over the files that have one, in order of first appearance.
fn quantity_ranges(files: &[InspectedFile]) -> Vec<QuantityRange> {
    let mut quantities: Vec<QuantityRange> = Vec::new();
    for f in files {
        let Some([a, b]) = f.range else { continue };
        let family = match f.keyword.as_str() {
            "PL3D" => "plot3d",
            "SMOKF3D" | "SMOKG3D" | "SMOKE3D" => "smoke3d",
            _ => "slice",
        };
        let q = if family == "plot3d" {
            f.quantity.split(", ").next().unwrap_or("").to_string()
        } else {
            f.quantity.clone()
        };
        match quantities
            .iter_mut()
            .find(|x| x.family == family && x.quantity == q && x.units == f.range_units)
        {
            Some(x) => {
                x.min = x.min.min(a);
                x.max = x.max.max(b);
                x.files += 1;
            }
            None => quantities.push(QuantityRange {
                family: family.into(),
                quantity: q,
                units: f.range_units.clone(),
                min: a,
                max: b,
                files: 1,
            }),
        }
    }
    quantities
}

fn events(v: &[ObjectEvent]) -> Vec<InspectedEvent> {
    v.iter()
        .map(|e| InspectedEvent {
            keyword: e.keyword.clone(),
            mesh: e.mesh,
            number: e.number,
            time: e.time,
        })
        .collect()
}

/// Every obstruction piece, mesh by mesh, with its colour (explicit, else its +z face's SURF).
fn obstruction_list(smv: &Smv) -> Vec<InspectedObstruction> {
    let mut out = Vec::new();
    for (mi, m) in smv.meshes.iter().enumerate() {
        for (oi, o) in m.obsts.iter().enumerate() {
            let colour = o.rgba.map(|c| [c[0], c[1], c[2]]).or_else(|| {
                usize::try_from(o.surfaces[5])
                    .ok()
                    .and_then(|k| smv.surfaces.get(k))
                    .and_then(|s| s.rgb)
            });
            out.push(InspectedObstruction {
                mesh: mi + 1,
                id: o.id.clone().unwrap_or_else(|| format!("OBST {}.{}", mi + 1, oi + 1)),
                min: [o.xb[0], o.xb[2], o.xb[4]],
                max: [o.xb[1], o.xb[3], o.xb[5]],
                colour,
            });
        }
    }
    out
}

/// Every vent, mesh by mesh, with its surface name.
fn vent_list(smv: &Smv) -> Vec<InspectedVent> {
    let surf_name = |k: i64| {
        usize::try_from(k)
            .ok()
            .and_then(|k| smv.surfaces.get(k))
            .map_or_else(|| format!("surface #{k}"), |s| s.name.clone())
    };
    let mut out = Vec::new();
    for (mi, m) in smv.meshes.iter().enumerate() {
        for v in &m.vents {
            out.push(InspectedVent {
                mesh: mi + 1,
                surface: surf_name(v.surface),
                min: [v.xb[0], v.xb[2], v.xb[4]],
                max: [v.xb[1], v.xb[3], v.xb[5]],
                dummy: v.dummy,
            });
        }
    }
    out
}

fn times_text(t: &[f64]) -> String {
    match t {
        [] => "no frames".into(),
        [a] => format!("1 frame at t = {a} s"),
        [a, .., b] => format!("{} frames, t = {a} … {b} s", t.len()),
    }
}

impl fmt::Display for Inspection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{}: {}", self.smv.display(), self.format)?;
        if let Some(v) = &self.version {
            writeln!(f, "  version line: {v}")?;
        }
        if let Some(c) = &self.chid {
            writeln!(f, "  CHID: {c}")?;
        }
        if let Some([a, b]) = self.times {
            writeln!(f, "  run time: {a} … {b} s")?;
        }
        writeln!(
            f,
            "  domain: ({:.3}, {:.3}, {:.3}) … ({:.3}, {:.3}, {:.3}) m, {} meshes, {} cells",
            self.domain_min[0],
            self.domain_min[1],
            self.domain_min[2],
            self.domain_max[0],
            self.domain_max[1],
            self.domain_max[2],
            self.meshes.len(),
            self.cells
        )?;
        for m in &self.meshes {
            writeln!(
                f,
                "  mesh {:>3} '{}': {} x {} x {} cells, ({:.3}, {:.3}, {:.3}) … ({:.3}, {:.3}, {:.3}) m, {}, min cell {:.4} m, {} obstructions, {} vents",
                m.number,
                m.id,
                m.cells[0],
                m.cells[1],
                m.cells[2],
                m.min[0],
                m.min[1],
                m.min[2],
                m.max[0],
                m.max[1],
                m.max[2],
                if m.stretched { "stretched" } else { "uniform" },
                m.min_cell,
                m.obstructions,
                m.vents
            )?;
        }
        writeln!(
            f,
            "  obstructions: {} pieces ({} thin), {} solid cells; vents: {}, openings to ambient: {}",
            self.obstructions, self.thin_obstructions, self.solid_cells, self.vents, self.openings
        )?;
        let mut tally: Vec<(String, usize)> = Vec::new();
        for v in self.vent_list.iter().filter(|v| !v.dummy) {
            match tally.iter_mut().find(|t| t.0 == v.surface) {
                Some(t) => t.1 += 1,
                None => tally.push((v.surface.clone(), 1)),
            }
        }
        if !tally.is_empty() {
            let t: Vec<String> = tally.iter().map(|(n, c)| format!("{n} x{c}")).collect();
            writeln!(f, "  user vents by surface: {}", t.join(", "))?;
        }
        writeln!(f, "  files:")?;
        for x in &self.files {
            let range = match x.range {
                Some([a, b]) => format!(", range {a:.6} … {b:.6} {}", x.range_units),
                None => String::new(),
            };
            let extra = match (x.keyword.as_str(), x.is_3d) {
                ("SLCF" | "SLCC", true) => " 3-D",
                ("SLCF" | "SLCC", false) => " plane",
                _ => "",
            };
            let km = x.mass_extinction.map(|k| format!(", K_m {k}")).unwrap_or_default();
            writeln!(
                f,
                "    {}{extra} mesh {} {} [{} {}]{km}: {}{range} — {}",
                x.keyword,
                x.mesh,
                x.file,
                x.quantity,
                x.units,
                times_text(&x.times),
                x.status
            )?;
            writeln!(f, "      serves: {}", x.serves)?;
        }
        if !self.quantities.is_empty() {
            writeln!(f, "  value ranges:")?;
            for q in &self.quantities {
                writeln!(
                    f,
                    "    {} {}: {:.6} … {:.6} {} ({} files)",
                    q.family, q.quantity, q.min, q.max, q.units, q.files
                )?;
            }
        }
        if self.smoke_sources.is_empty() {
            writeln!(f, "  smoke sources: none")?;
        } else {
            writeln!(f, "  smoke sources (best first):")?;
            for (i, s) in self.smoke_sources.iter().enumerate() {
                writeln!(f, "    {}. {s}", i + 1)?;
            }
        }
        for e in self.obstruction_events.iter().chain(self.vent_events.iter()) {
            writeln!(
                f,
                "  event: {} mesh {} #{} at t = {} s",
                e.keyword, e.mesh, e.number, e.time
            )?;
        }
        for m in &self.messages {
            writeln!(f, "  note: {m}")?;
        }
        Ok(())
    }
}
