//! FDS horizontal 2-D slices (`&SLCF PBZ=…`, `SLCF`/`SLCC` with `K1 = K2`) as smoke sources.
//!
//! Role: [`plane_groups`] gathers the per-mesh pieces of each horizontal plane of a smoke
//! quantity (SOOT DENSITY, EXTINCTION COEFFICIENT, OPTICAL DENSITY, VISIBILITY);
//! [`Slice2dReader`] reads one as a source whose **own domain** is the slab of the plane's cell
//! layer across every mesh it covers: one-cell-thick meshes with the case's solids of that
//! layer, the case's surfaces (same indices, so solid events still apply) and openings. Lines of
//! sight that stay in the slab (maps, targets and beams at heights inside the layer, its bounds
//! included) are then integrated exactly in the plane by the ordinary tracers: cell data give
//! τ = Σ K·length, node data the trilinear weights, constant in z because both node layers of
//! the slab hold the plane's values.
//!
//! Invariants and choices (units m, 1/m, kg/m³, s):
//! * The layer of a cell-centred plane is its cell `K` (FDS 1-based; cell between nodes K−1 and
//!   K, fds.md §3.2: PBZ = 2.0 on a 0.1 m grid gives K = 21, the cell 2.0–2.1 m); the first file
//!   index along x and y is FDS's extra layer and is dropped, as for 3-D slices. A node-centred
//!   plane at node K uses the cell layer above it (below it at a mesh's top).
//! * The slab's height is the intersection of its meshes' layers ([`Slice2dReader::z_range`]);
//!   a line of sight must stay within it.
//! * Values: EXTINCTION COEFFICIENT as K; SOOT DENSITY as ρ_s (α_m applies later); OPTICAL
//!   DENSITY as K = 2.3·OD — FDS writes OD = K/2.3 (fds.md §3.4, its source's constant, not
//!   ln 10 = 2.3026; 0.11 % apart); VISIBILITY as K = C/S with FDS's C (`VISIBILITY_FACTOR`) and
//!   cap S_max (`MAXIMUM_VISIBILITY`) read from `&MISC` of the case's `.fds` when it is beside the
//!   `.smv` (defaults 3 and 30 m). FDS writes S = C/max(C/S_max, K), so where S = S_max, K is
//!   only known to be at most C/S_max: it is taken as that bound (an upper bound on the smoke),
//!   and the samples at the cap are counted over all frames and said in a warning.
//! * A mesh whose piece is missing is left out of the slab (warning): lines of sight are cut at
//!   its boundary as by a wall, and points there have no data. With `missing_mesh_as_clear` it
//!   is kept, smoke-free. Samples of a mesh outside a partial plane's bounds are 0.
//! * A camera view is refused ([`FrameReader::no_camera_view`]) with the FDS input lines that
//!   would give 3-D data over the case's domain.
use super::binary::NamedBy;
use super::slice::{si_factor, slice_role, SliceFile, SliceRole, HEADER_BYTES};
use super::smv::{SliceKind, Smv};
use super::FdsOptions;
use crate::error::{InputError, Place};
use crate::{FrameReader, SourceInfo, SourceKind};
use sightline_field::{Domain, Location, MultiMesh, RectGrid, SmokeFrame, SmokeQuantity};
use std::path::PathBuf;

/// FDS's OPTICAL DENSITY is K/2.3 (fds.md §3.4); K = this × OD.
pub const OPTICAL_DENSITY_FACTOR: f64 = 2.3;
/// FDS's default `VISIBILITY_FACTOR` C.
pub const DEFAULT_VISIBILITY_FACTOR: f64 = 3.0;
/// FDS's default `MAXIMUM_VISIBILITY` (m).
pub const DEFAULT_MAXIMUM_VISIBILITY: f64 = 30.0;

/// How a slice's index bounds lie.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Orientation {
    /// Spans all three axes: a 3-D slice.
    Volume,
    /// `K1 = K2`, spanning x and y: a horizontal plane (`PBZ`), usable here.
    Horizontal,
    /// `I1 = I2` or `J1 = J2`: a vertical plane (`PBX`, `PBY`), not a source.
    Vertical,
    /// Degenerate on two or three axes (a line or a point).
    Other,
}

/// The orientation of index bounds `I1 I2 J1 J2 K1 K2`.
pub fn orientation(b: [i64; 6]) -> Orientation {
    let spans = [b[0] < b[1], b[2] < b[3], b[4] < b[5]];
    match spans {
        [true, true, true] => Orientation::Volume,
        [true, true, false] => Orientation::Horizontal,
        [true, false, true] | [false, true, true] => Orientation::Vertical,
        _ => Orientation::Other,
    }
}

/// True for the slice quantities a 2-D plane can serve as smoke.
pub fn is_plane_role(role: SliceRole) -> bool {
    matches!(
        role,
        SliceRole::Extinction | SliceRole::SootDensity | SliceRole::OpticalDensity | SliceRole::Visibility
    )
}

/// One horizontal plane of one quantity, over the meshes that list a piece of it.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneGroup {
    /// Node- or cell-centred.
    pub kind: SliceKind,
    /// What it holds.
    pub role: SliceRole,
    /// Quantity label, upper case.
    pub label: String,
    slcf_index: Option<i64>,
    id: Option<String>,
    /// Per piece: index into `smv.slices`, 0-based mesh and 0-based cell layer of that mesh.
    pub pieces: Vec<(usize, usize, usize)>,
    /// The slab's height: the intersection of the pieces' layers (m).
    pub z_range: (f64, f64),
}

impl PlaneGroup {
    /// `SOOT VISIBILITY, cell-centred, z = 2.0–2.1 m`, for messages.
    pub fn describe(&self) -> String {
        format!(
            "{}, {}-centred, layer z = {}–{} m",
            self.label,
            if self.kind == SliceKind::Cell { "cell" } else { "node" },
            num(self.z_range.0),
            num(self.z_range.1)
        )
    }

    /// True when height `z` (m) lies in the slab (bounds included, to 1 µm).
    pub fn holds(&self, z: f64) -> bool {
        z >= self.z_range.0 - 1e-6 && z <= self.z_range.1 + 1e-6
    }
}

/// A number as a person writes it: up to 4 decimals, trailing zeros dropped.
pub(crate) fn num(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// The 0-based cell layer of a horizontal piece at index `k` in a mesh with node heights `z`.
pub(crate) fn layer(kind: SliceKind, k: i64, z: &[f64]) -> Option<usize> {
    let nz = z.len().checked_sub(1)? as i64;
    match kind {
        SliceKind::Cell if (1..=nz).contains(&k) => Some((k - 1) as usize),
        SliceKind::Node if (0..=nz).contains(&k) => Some(if k < nz { k as usize } else { (nz - 1) as usize }),
        _ => None,
    }
}

/// The bounds of a slice entry: from its `.smv` line, else from its file's header.
fn entry_bounds(smv: &Smv, ei: usize, limits: &crate::Limits) -> Option<[i64; 6]> {
    let e = &smv.slices[ei];
    e.bounds.or_else(|| {
        SliceFile::open(&smv.file_path(&e.file), None, limits)
            .ok()
            .map(|f| f.bounds)
    })
}

/// The horizontal smoke planes of a `.smv`, grouped: same kind, label, `&SLCF` ordinal and ID,
/// one piece per mesh, overlapping layers. Sorted by role (extinction, soot density, optical
/// density, visibility), cell-centred first, then by height.
pub fn plane_groups(smv: &Smv, limits: &crate::Limits) -> Vec<PlaneGroup> {
    let mut groups: Vec<PlaneGroup> = Vec::new();
    for (ei, e) in smv.slices.iter().enumerate() {
        if !matches!(e.kind, SliceKind::Node | SliceKind::Cell) {
            continue;
        }
        let Some(role) = slice_role(&e.label).filter(|r| is_plane_role(*r)) else {
            continue;
        };
        let Some(b) = entry_bounds(smv, ei, limits) else {
            continue;
        };
        if orientation(b) != Orientation::Horizontal {
            continue;
        }
        let Some(mesh) = e.mesh.checked_sub(1).filter(|&m| m < smv.meshes.len()) else {
            continue;
        };
        let z = &smv.meshes[mesh].nodes[2];
        let Some(k) = layer(e.kind, b[4], z) else { continue };
        let (lo, hi) = (z[k], z[k + 1]);
        let label = e.label.trim().to_ascii_uppercase();
        let found = groups.iter_mut().find(|g| {
            g.kind == e.kind
                && g.label == label
                && g.slcf_index == e.slcf_index
                && g.id == e.id
                && lo < g.z_range.1
                && hi > g.z_range.0
                && !g.pieces.iter().any(|p| p.1 == mesh)
        });
        match found {
            Some(g) => {
                g.pieces.push((ei, mesh, k));
                g.z_range = (g.z_range.0.max(lo), g.z_range.1.min(hi));
            }
            None => groups.push(PlaneGroup {
                kind: e.kind,
                role,
                label,
                slcf_index: e.slcf_index,
                id: e.id.clone(),
                pieces: vec![(ei, mesh, k)],
                z_range: (lo, hi),
            }),
        }
    }
    let rank = |r: SliceRole| match r {
        SliceRole::Extinction => 0,
        SliceRole::SootDensity => 1,
        SliceRole::OpticalDensity => 2,
        _ => 3,
    };
    groups.sort_by(|a, b| {
        (rank(a.role), u8::from(a.kind != SliceKind::Cell))
            .cmp(&(rank(b.role), u8::from(b.kind != SliceKind::Cell)))
            .then(a.z_range.0.total_cmp(&b.z_range.0))
    });
    groups
}

/// FDS's `VISIBILITY_FACTOR` and `MAXIMUM_VISIBILITY` from `&MISC` of `<CHID>.fds` beside the
/// `.smv`, with a note saying where they came from.
pub fn visibility_constants(smv: &Smv) -> (f64, f64, String) {
    let (mut c, mut smax) = (DEFAULT_VISIBILITY_FACTOR, DEFAULT_MAXIMUM_VISIBILITY);
    let chid = smv
        .chid
        .clone()
        .or_else(|| smv.path.file_stem().map(|s| s.to_string_lossy().into_owned()));
    let fds = chid.map(|c| smv.dir().join(format!("{}.fds", c.trim())));
    let Some(text) = fds
        .as_ref()
        .and_then(|p| std::fs::read(p).ok())
        .map(|b| String::from_utf8_lossy(&b).into_owned())
    else {
        return (
            c,
            smax,
            format!(
                "FDS defaults C = 3, S_max = 30 m (no {} beside the .smv)",
                fds.map(|p| p.display().to_string())
                    .unwrap_or_else(|| "<CHID>.fds".into())
            ),
        );
    };
    let upper = text.to_ascii_uppercase();
    let mut found = Vec::new();
    for group in upper.split('&').filter(|g| g.starts_with("MISC")) {
        let body = group.split('/').next().unwrap_or("");
        for (key, slot) in [("VISIBILITY_FACTOR", &mut c), ("MAXIMUM_VISIBILITY", &mut smax)] {
            if let Some(v) = namelist_number(body, key) {
                *slot = v;
                found.push(key);
            }
        }
    }
    let from = fds.map(|p| p.display().to_string()).unwrap_or_default();
    let note = if found.is_empty() {
        format!(
            "C = {}, S_max = {} m (FDS defaults; {from} sets neither)",
            num(c),
            num(smax)
        )
    } else {
        format!(
            "C = {}, S_max = {} m ({} from {from})",
            num(c),
            num(smax),
            found.join(", ")
        )
    };
    (c, smax, note)
}

/// The number after `KEY =` in a namelist body (upper case), if any.
fn namelist_number(body: &str, key: &str) -> Option<f64> {
    let mut from = 0;
    while let Some(i) = body[from..].find(key) {
        let at = from + i;
        from = at + key.len();
        let before_ok = at == 0 || !body.as_bytes()[at - 1].is_ascii_alphanumeric() && body.as_bytes()[at - 1] != b'_';
        let rest = body[from..].trim_start();
        if before_ok {
            if let Some(r) = rest.strip_prefix('=') {
                let tok: String = r
                    .trim_start()
                    .chars()
                    .take_while(|ch| ch.is_ascii_digit() || matches!(ch, '.' | '-' | '+' | 'E' | 'D'))
                    .collect();
                if let Ok(v) = tok.replace('D', "E").parse::<f64>() {
                    if v.is_finite() && v > 0.0 {
                        return Some(v);
                    }
                }
            }
        }
    }
    None
}

/// The lines an FDS input needs for 3-D smoke over `domain`'s bounds.
pub fn lines_for_3d(domain: &MultiMesh) -> String {
    let (lo, hi) = domain.bounds();
    format!(
        "  &SLCF XB={},{},{},{},{},{}, QUANTITY='SOOT DENSITY', CELL_CENTERED=T /   (exact values; scene: source = \"slice3d\")\n  \
         or keep SMOKE3D on (&DUMP SMOKE3D=T /, FDS's default) and keep its .s3d files   (quantised; scene: source = \"smoke3d\")",
        num(lo[0]),
        num(hi[0]),
        num(lo[1]),
        num(hi[1]),
        num(lo[2]),
        num(hi[2])
    )
}

/// The slab of `layers` (0-based mesh, 0-based cell layer) of `domain`: per mesh its x and y
/// nodes, the layer's two z nodes and the layer's blockers; the case's surfaces, openings and
/// vents.
pub fn slab(domain: &MultiMesh, layers: &[(usize, usize)], path: &std::path::Path) -> Result<MultiMesh, InputError> {
    let mut grids = Vec::with_capacity(layers.len());
    for &(m, k) in layers {
        let g = &domain.meshes()[m];
        let z = g.nodes(2);
        let mut s = RectGrid::new(
            g.name.clone(),
            g.nodes(0).to_vec(),
            g.nodes(1).to_vec(),
            vec![z[k], z[k + 1]],
        )
        .map_err(|e| InputError::Mesh {
            path: path.to_path_buf(),
            source: e,
        })?;
        let [nx, ny, _] = g.cells();
        for j in 0..ny {
            for i in 0..nx {
                s.set_blocker(s.cell_index(i, j, 0), g.blockers()[g.cell_index(i, j, k)]);
            }
        }
        grids.push(s);
    }
    let surfaces = domain.surfaces();
    let own = &surfaces[..surfaces.len().saturating_sub(1)];
    let mut mm = MultiMesh::new(grids, own.to_vec(), domain.openings().to_vec()).map_err(|e| InputError::Mesh {
        path: path.to_path_buf(),
        source: e,
    })?;
    mm.set_vents(domain.vents().to_vec());
    Ok(mm)
}

/// How stored values become SI smoke values.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Conversion {
    /// Multiply by a factor (units, and 2.3 for optical density).
    Scale(f32),
    /// K = C / S, S capped at `s_max` (values at the cap give the bound C/s_max).
    Visibility { c: f32 },
}

/// One mesh's piece of a plane, with where its values go in the slab.
#[derive(Debug, Clone)]
struct PlanePiece {
    file: SliceFile,
    /// Global id of the slab mesh's first sample.
    offset: usize,
    /// Samples per row of the slab mesh along x and y (cells, or nodes).
    dims: [usize; 2],
    /// File extent along x and y.
    extent: [usize; 2],
    /// First slab sample index along x and y of the first kept file index.
    start: [usize; 2],
    /// File indices dropped at the start of x and y (1 for cell-centred).
    skip: usize,
    /// Node data: samples per node layer (the values go to both layers).
    node_layer: Option<usize>,
}

impl PlanePiece {
    fn scatter(&self, f: usize, conv: Conversion, out: &mut [f32]) -> Result<(), InputError> {
        let v = self.file.read_frame(f)?;
        let [ex, ey] = self.extent;
        let [dx, _] = self.dims;
        for jj in self.skip..ey {
            let j = self.start[1] + jj - self.skip;
            for ii in self.skip..ex {
                let i = self.start[0] + ii - self.skip;
                let src = ii + ex * jj;
                let Some(&s) = v.get(src) else { continue };
                let k = match conv {
                    Conversion::Scale(x) => s * x,
                    Conversion::Visibility { c } => {
                        if s <= 0.0 {
                            return Err(InputError::malformed(
                                &self.file.path,
                                Place::Offset(self.file.frame_offset(f) + 16 + 4 * src as u64),
                                format!("frame {f}, value {src}: a visibility of {s} m is impossible (FDS writes S = C/K > 0)"),
                            ));
                        }
                        c / s
                    }
                };
                let dst = self.offset + i + dx * j;
                if let Some(d) = out.get_mut(dst) {
                    *d = k;
                }
                if let Some(n) = self.node_layer {
                    if let Some(d) = out.get_mut(dst + n) {
                        *d = k;
                    }
                }
            }
        }
        Ok(())
    }
}

/// A smoke source read from one horizontal 2-D plane, over its own slab domain.
pub struct Slice2dReader {
    info: SourceInfo,
    domain: Domain,
    z_range: (f64, f64),
    pieces: Vec<PlanePiece>,
    conversion: Conversion,
    frames: usize,
    total: usize,
    camera: String,
}

impl std::fmt::Debug for Slice2dReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Slice2dReader")
            .field("label", &self.info.label)
            .field("z_range", &self.z_range)
            .field("pieces", &self.pieces.len())
            .finish()
    }
}

impl Slice2dReader {
    /// Opens plane `g` of `smv` over the case's `domain`. Missing pieces leave their mesh out of
    /// the slab (or, with `missing_mesh_as_clear`, keep it smoke-free); warnings say so.
    pub fn open(
        smv: &Smv,
        domain: &MultiMesh,
        g: &PlaneGroup,
        options: &FdsOptions,
        warnings: &mut Vec<String>,
    ) -> Result<Slice2dReader, InputError> {
        let first_line = g.pieces.first().map(|p| smv.slices[p.0].line).unwrap_or(0);
        let what = format!("2-D slice '{}' ({})", g.label, g.describe());
        // Files first: which meshes the slab holds.
        let mut files: Vec<(usize, usize, Option<SliceFile>)> = Vec::new();
        let mut missing = Vec::new();
        let mut units = String::new();
        for &(ei, mesh, k) in &g.pieces {
            let e = &smv.slices[ei];
            let path = smv.file_path(&e.file);
            let nb = NamedBy {
                file: smv.path.clone(),
                line: e.line,
            };
            match SliceFile::open(&path, Some(&nb), &options.limits) {
                Ok(f) => {
                    if let Some(b) = e.bounds {
                        if b != f.bounds {
                            return Err(InputError::malformed(
                                &path,
                                Place::Offset(HEADER_BYTES - 28),
                                format!(
                                    "the file's index bounds {:?} differ from the .smv's {:?} (line {})",
                                    f.bounds, b, e.line
                                ),
                            ));
                        }
                    }
                    if orientation(f.bounds) != Orientation::Horizontal {
                        return Err(InputError::malformed(
                            &path,
                            Place::Offset(HEADER_BYTES - 28),
                            format!("index bounds {:?} are not a horizontal plane (K1 = K2)", f.bounds),
                        ));
                    }
                    if f.trailing_bytes > 0 {
                        warnings.push(format!(
                            "{}: {} bytes after the last complete frame (a partly written frame) are ignored",
                            path.display(),
                            f.trailing_bytes
                        ));
                    }
                    if units.is_empty() {
                        units = if e.units.is_empty() {
                            f.units.clone()
                        } else {
                            e.units.clone()
                        };
                    }
                    files.push((mesh, k, Some(f)));
                }
                Err(InputError::Missing { path, .. }) => {
                    missing.push((mesh, path));
                    if options.missing_mesh_as_clear {
                        files.push((mesh, k, None));
                    }
                }
                Err(err) => return Err(err),
            }
        }
        if files.iter().all(|f| f.2.is_none()) {
            return Err(InputError::Request {
                message: format!(
                    "{what}: every piece is missing ({})",
                    missing
                        .iter()
                        .map(|m| m.1.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        }
        if !missing.is_empty() {
            let list = missing
                .iter()
                .map(|(m, p)| format!("mesh {} ({})", m + 1, p.display()))
                .collect::<Vec<_>>()
                .join(", ");
            warnings.push(if options.missing_mesh_as_clear {
                format!("{what}: missing pieces of {list} are read as smoke-free (missing_mesh_as_clear)")
            } else {
                format!(
                    "{what}: no file for {list}; the slab leaves those meshes out (lines of sight end at their boundary as at a wall; points there have no data)"
                )
            });
        }
        // The slab and where each piece lands in it.
        let layers: Vec<(usize, usize)> = files.iter().map(|f| (f.0, f.1)).collect();
        let slab = slab(domain, &layers, &smv.path)?;
        let z_range = layers.iter().fold((f64::NEG_INFINITY, f64::INFINITY), |r, &(m, k)| {
            let z = domain.meshes()[m].nodes(2);
            (r.0.max(z[k]), r.1.min(z[k + 1]))
        });
        let location = if g.kind == SliceKind::Cell {
            Location::Cell
        } else {
            Location::Node
        };
        let mut pieces = Vec::new();
        for (s, (_, _, file)) in files.into_iter().enumerate() {
            let Some(file) = file else { continue };
            let grid = &slab.meshes()[s];
            let [nx, ny, _] = grid.cells();
            let b = file.bounds;
            for (a, n) in [(0, nx), (1, ny)] {
                let (lo, hi) = (b[2 * a], b[2 * a + 1]);
                if hi as usize > n || lo >= hi {
                    return Err(InputError::malformed(
                        &file.path,
                        Place::Offset(HEADER_BYTES - 28),
                        format!(
                            "index bounds {b:?} do not lie inside mesh {} ({nx} x {ny} cells in x and y)",
                            layers[s].0 + 1
                        ),
                    ));
                }
            }
            let (offset, dims, node_layer) = match location {
                Location::Cell => (slab.cell_offset(s) as usize, [nx, ny], None),
                Location::Node => (
                    slab.node_offset(s) as usize,
                    [nx + 1, ny + 1],
                    Some((nx + 1) * (ny + 1)),
                ),
            };
            pieces.push(PlanePiece {
                extent: [(b[1] - b[0] + 1) as usize, (b[3] - b[2] + 1) as usize],
                start: [b[0] as usize, b[2] as usize],
                skip: usize::from(location == Location::Cell),
                file,
                offset,
                dims,
                node_layer,
            });
        }
        // Values and units.
        let unit_err = |u: &str| InputError::Unsupported {
            path: smv.path.clone(),
            place: Place::Line(first_line),
            message: format!("units '{u}' of 2-D slice '{}' are not understood", g.label),
        };
        let (quantity, conversion, note) = match g.role {
            SliceRole::SootDensity => (
                SmokeQuantity::SootDensity,
                Conversion::Scale(
                    si_factor(SmokeQuantity::SootDensity, &units, false).ok_or_else(|| unit_err(&units))?,
                ),
                None,
            ),
            SliceRole::Extinction => (
                SmokeQuantity::Extinction,
                Conversion::Scale(si_factor(SmokeQuantity::Extinction, &units, false).ok_or_else(|| unit_err(&units))?),
                None,
            ),
            SliceRole::OpticalDensity => {
                let f = si_factor(SmokeQuantity::Extinction, &units, false).ok_or_else(|| unit_err(&units))?;
                (
                    SmokeQuantity::Extinction,
                    Conversion::Scale(f * OPTICAL_DENSITY_FACTOR as f32),
                    Some(format!("{what}: K = 2.3 x OPTICAL DENSITY (FDS writes OD = K/2.3)")),
                )
            }
            _ => {
                let u = units.trim().to_ascii_lowercase();
                if u != "m" {
                    return Err(unit_err(&units));
                }
                let (c, smax, from) = visibility_constants(smv);
                let capped = count_capped(&pieces, smax)?;
                let mut text = format!("{what}: K = C/S with {from}");
                if capped.0 > 0 {
                    text.push_str(&format!(
                        "; {} of {} samples (all frames) are at MAXIMUM_VISIBILITY, where FDS only says K <= {} 1/m: K is taken as that bound there",
                        capped.0,
                        capped.1,
                        num(c / smax)
                    ));
                }
                if capped.2 > 0 {
                    text.push_str(&format!(
                        "; {} samples exceed S_max = {} m, so FDS used other constants than these: K there is C/S and may be off",
                        capped.2,
                        num(smax)
                    ));
                }
                (
                    SmokeQuantity::Extinction,
                    Conversion::Visibility { c: c as f32 },
                    Some(text),
                )
            }
        };
        warnings.extend(note);
        let frames = pieces.iter().map(|p| p.file.times.len()).min().unwrap_or(0);
        let most = pieces.iter().map(|p| p.file.times.len()).max().unwrap_or(0);
        let head = &pieces[0].file;
        if frames == 0 {
            return Err(InputError::malformed(
                &head.path,
                Place::Offset(HEADER_BYTES),
                "the slice holds no complete frame yet",
            ));
        }
        if most != frames {
            warnings.push(format!(
                "{what}: pieces hold {frames} to {most} frames; only the first {frames} are used"
            ));
        }
        let times = head.times[..frames].to_vec();
        let total = match location {
            Location::Cell => slab.cell_count(),
            Location::Node => slab.node_count(),
        };
        let camera = format!(
            "a camera view needs 3-D smoke data, and the source is {what}, which serves maps, targets and beams inside that layer only. For views, add to the FDS input:\n{}",
            lines_for_3d(domain)
        );
        let files: Vec<PathBuf> = pieces.iter().map(|p| p.file.path.clone()).collect();
        Ok(Slice2dReader {
            info: SourceInfo {
                label: g.label.clone(),
                units,
                quantity,
                location,
                kind: SourceKind::FdsSlice2d,
                times,
                files,
            },
            domain: Domain::Rectilinear(slab),
            z_range,
            pieces,
            conversion,
            frames,
            total,
            camera,
        })
    }

    /// The slab's height (m): lines of sight must stay within it.
    pub fn z_range(&self) -> (f64, f64) {
        self.z_range
    }
}

/// (values at the cap, all values, values above the cap) over every frame of every piece.
fn count_capped(pieces: &[PlanePiece], smax: f64) -> Result<(u64, u64, u64), InputError> {
    let (lo, hi) = ((smax * (1.0 - 1e-5)) as f32, (smax * (1.0 + 1e-4)) as f32);
    let (mut at, mut all, mut above) = (0u64, 0u64, 0u64);
    for p in pieces {
        let [ex, ey] = p.extent;
        for f in 0..p.file.times.len() {
            let frame = p.file.read_frame(f)?;
            // The kept samples only (not FDS's leading layer of a cell-centred plane).
            for v in (p.skip..ey)
                .flat_map(|jj| (p.skip..ex).map(move |ii| ii + ex * jj))
                .filter_map(|k| frame.get(k).copied())
            {
                all += 1;
                if v > hi {
                    above += 1;
                } else if v >= lo {
                    at += 1;
                }
            }
        }
    }
    Ok((at, all, above))
}

impl FrameReader for Slice2dReader {
    fn info(&self) -> &SourceInfo {
        &self.info
    }

    fn read(&self, index: usize) -> Result<SmokeFrame, InputError> {
        if index >= self.frames {
            return Err(InputError::no_frame(
                &format!("2-D slice '{}'", self.info.label),
                index,
                self.frames,
            ));
        }
        let head = &self.pieces[0].file;
        let _charge = head.limits().reserve(
            &head.path,
            Place::File,
            4 * self.total as u64,
            &format!(
                "frame {index} of 2-D slice '{}' ({} samples of 4 bytes)",
                self.info.label, self.total
            ),
        )?;
        let mut a = vec![0f32; self.total];
        for p in &self.pieces {
            p.scatter(index, self.conversion, &mut a)?;
        }
        Ok(match self.info.quantity {
            SmokeQuantity::SootDensity => SmokeFrame::SootDensity(a),
            _ => SmokeFrame::Extinction(a),
        })
    }

    fn domain(&self) -> Option<&Domain> {
        Some(&self.domain)
    }

    fn no_camera_view(&self) -> Option<&str> {
        Some(&self.camera)
    }
}
