//! FDS readers: `.smv` index, 3-D and horizontal 2-D slices (`.sf`), SMOKE3D (`.s3d`, `.s3dd`),
//! Plot3D (`.q`).
//!
//! Role: [`open`] turns what an FDS 6.7–6.9 run left behind into a [`Case`]: the domain
//! ([`Domain::Rectilinear`], one grid per GRID block, global ids in GRID order) and every smoke
//! source found, best first: 3-D slice of EXTINCTION COEFFICIENT, 3-D slice of SOOT DENSITY,
//! 3-D slices of DENSITY + SOOT MASS FRACTION, SMOKE3D density bytes (`.s3dd`), SMOKE3D opacity
//! bytes (`.s3d`), smoke-related Plot3D quantities, then horizontal 2-D slices (extinction, soot
//! density, optical density, visibility; each over its own one-cell-thick slab, see
//! [`Slice2dReader`]) — those only when forced (`prefer` = [`SourceKind::FdsSlice2d`]) or when
//! nothing 3-D can be read. [`inspect`] reports what a case holds without building sources.
//!
//! Invariants: file names come from the `.smv` only (never derived); every error names the file
//! and the line or byte offset; nothing is allocated before a header's claim is checked against
//! the file size and [`Limits`]; frames are read one at a time by seeking. Units are SI (m, s,
//! 1/m, kg/m³). The format facts used are those of `shared/formats/fds.md` (cited as §n).
//!
//! Missing data files: a file the `.smv` names but that does not exist is
//! [`InputError::Missing`]; with [`FdsOptions::missing_mesh_as_clear`] that mesh is read as
//! smoke-free (zeros) and a warning goes to [`Case::warnings`].
//!
//! Decisions (documented where implemented):
//! * An obstruction whose index box leaves its mesh is an error (FDS clips every piece to its
//!   mesh, so such a file is corrupt); thin obstructions are thickened to one cell.
//! * Samples a 3-D slice does not cover (meshes without a piece, parts of a mesh outside the
//!   slice volume) are 0, i.e. smoke-free; a warning says how many meshes a source covers.
//! * A `.s3d.sz` that disagrees with the scanned `.s3d` (frame count beyond one trailing frame,
//!   n_in, n_out, time) is an error naming the `.sz` line.
//! * Errors of the best source are returned; a later source that fails is skipped with a
//!   warning. Within a rank, cell-centred slices come before node-centred ones. A source none of
//!   whose files exist (the `.smv` lists them, the folder lacks them all) is not a candidate: a
//!   warning says so, and the next one is the best.
//! * Messages name source kinds with the scene file's words (`source = "slice3d"`).
//!
//! ```no_run
//! use sightline_input::fds::{open, FdsOptions};
//! let case = open(std::path::Path::new("run/model.smv"), &FdsOptions::default()).unwrap();
//! println!("{} sources, best: {}", case.sources.len(), case.sources[0].info().label);
//! ```
mod binary;
mod geometry;
mod inspect;
mod plot3d;
mod slice;
mod slice2d;
mod smoke3d;
mod smv;

pub use binary::{Endian, NamedBy};
pub use geometry::{build_domain, DomainStats};
pub use inspect::{inspect, InspectOptions, InspectedFile, InspectedMesh, Inspection};
pub use plot3d::{Plot3dFile, Plot3dReader};
pub use slice::{si_factor, slice_role, Slice3dReader, SliceFile, SlicePiece, SliceRole};
pub use slice2d::{
    is_plane_role, lines_for_3d, orientation, plane_groups, slab, visibility_constants, Orientation, PlaneGroup,
    Slice2dReader, DEFAULT_MAXIMUM_VISIBILITY, DEFAULT_VISIBILITY_FACTOR, OPTICAL_DENSITY_FACTOR,
};
pub use smoke3d::{
    byte_to_extinction, decode_rle, FrameEntry, Quantisation, Smoke3dFile, Smoke3dMode, Smoke3dReader, SzFile, SzLine,
};
pub use smv::{
    parse_smv, parse_smv_file, parse_version, ObjectEvent, Plot3dEntry, SliceEntry, SliceKind, Smoke3dEntry,
    Smoke3dKeyword, Smv, SmvMesh, SmvObst, SmvSurface, SmvVent, MAX_SMV_BYTES,
};

use crate::{Case, FrameReader, InputError, Limits, Place, SourceKind};
use sightline_field::{Domain, Location, MultiMesh, SmokeQuantity};
use std::path::Path;

/// Default mass extinction coefficient of soot (m²/kg) when the SMOKF3D line gives none (§4.3,
/// Smokeview's default, FDS 6 User Guide).
pub const DEFAULT_MASS_EXTINCTION: f64 = 8700.0;

/// How to open an FDS case.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FdsOptions {
    /// Read a mesh whose data file is missing as smoke-free (zeros) instead of failing; a warning
    /// is pushed to [`Case::warnings`].
    pub missing_mesh_as_clear: bool,
    /// Limits on what headers may claim.
    pub limits: Limits,
    /// Force one source kind (only sources of that kind are returned; an error when there is none).
    pub prefer: Option<SourceKind>,
    /// With 2-D slices: the height (m) whose layer the plane must hold; needed when the planes
    /// of a forced `slice2d` lie at several heights.
    pub slice_z_m: Option<f64>,
}

/// Opens an FDS case from its `.smv` file.
pub fn open(smv_path: &Path, options: &FdsOptions) -> Result<Case, InputError> {
    let smv = parse_smv_file(smv_path, &options.limits)?;
    let mut warnings = Vec::new();
    let (domain, _stats) = build_domain(&smv, &options.limits, &mut warnings)?;
    let sources = open_sources(&smv, &domain, options, &mut warnings)?;
    if sources.is_empty() {
        warnings.push(format!(
            "{}: no smoke source found (no 3-D slice of extinction coefficient or soot density, no SMOKE3D soot file, no smoke-related Plot3D quantity, no horizontal 2-D slice of a smoke quantity). To add one, put in the FDS input:\n{}\n  or, for floor maps and beams only, a plane at eye height: &SLCF PBZ=2.0, QUANTITY='EXTINCTION COEFFICIENT', CELL_CENTERED=T /   (scene: source = \"slice2d\")",
            smv_path.display(),
            lines_for_3d(&domain)
        ));
    }
    let solid_events = solid_events(&smv, &mut warnings);
    Ok(Case {
        domain: Domain::Rectilinear(domain),
        sources,
        warnings,
        format: smv.format_name(),
        solid_events,
    })
}

/// `HIDE_OBST` / `SHOW_OBST` events as solid events. Obstruction surfaces are numbered mesh by
/// mesh in `.smv` order (see `build_domain`), so event (mesh m, obstruction n) is surface
/// Σ_{k<m} obstructions(k) + n − 1. Events naming an obstruction that does not exist are skipped
/// with a warning.
fn solid_events(smv: &Smv, warnings: &mut Vec<String>) -> Vec<crate::SolidEvent> {
    let mut first = Vec::with_capacity(smv.meshes.len());
    let mut count = 0usize;
    for m in &smv.meshes {
        first.push(count);
        count += m.obsts.len();
    }
    let mut events = Vec::new();
    for e in &smv.obst_events {
        let present = match e.keyword.as_str() {
            "SHOW_OBST" => true,
            "HIDE_OBST" => false,
            _ => continue,
        };
        let n = smv.meshes.get(e.mesh.wrapping_sub(1)).map_or(0, |m| m.obsts.len());
        if e.mesh == 0 || e.number < 1 || e.number as usize > n {
            warnings.push(format!(
                "{}, line {}: {} names obstruction {} of mesh {}, which does not exist; ignored",
                smv.path.display(),
                e.line,
                e.keyword,
                e.number,
                e.mesh
            ));
            continue;
        }
        let surface = (first[e.mesh - 1] + e.number as usize - 1) as u32;
        events.push(crate::SolidEvent {
            time_s: e.time,
            surface,
            present,
        });
    }
    events.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    events
}

fn named_by(smv: &Smv, line: usize) -> NamedBy {
    NamedBy {
        file: smv.path.clone(),
        line,
    }
}

/// Rank of a candidate source (lower is better).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Rank {
    SliceExtinction,
    SliceSootDensity,
    SliceDensityMassFraction,
    Smoke3dDensity,
    Smoke3dOpacity,
    Plot3d,
    Slice2d,
}

impl Rank {
    fn kind(self) -> SourceKind {
        match self {
            Rank::SliceExtinction | Rank::SliceSootDensity | Rank::SliceDensityMassFraction => SourceKind::FdsSlice3d,
            Rank::Smoke3dDensity => SourceKind::FdsSmoke3dDensity,
            Rank::Smoke3dOpacity => SourceKind::FdsSmoke3d,
            Rank::Plot3d => SourceKind::FdsPlot3d,
            Rank::Slice2d => SourceKind::FdsSlice2d,
        }
    }
}

/// Key of one logical slice: pieces with equal keys form one source.
#[derive(Debug, Clone, PartialEq)]
struct SliceGroup {
    kind: SliceKind,
    role: SliceRole,
    label: String,
    slcf_index: Option<i64>,
    id: Option<String>,
    entries: Vec<usize>,
}

/// The 3-D slice entries of a `.smv` (bounds spanning all three axes), grouped into logical
/// slices. Entries without bounds on their line are decided by the file header when it exists.
fn slice_groups(smv: &Smv, limits: &Limits) -> Vec<SliceGroup> {
    let mut groups: Vec<SliceGroup> = Vec::new();
    for (ei, e) in smv.slices.iter().enumerate() {
        if !matches!(e.kind, SliceKind::Node | SliceKind::Cell) {
            continue;
        }
        let Some(role) = slice_role(&e.label) else { continue };
        if matches!(role, SliceRole::OpticalDensity | SliceRole::Visibility) {
            // Read as 2-D planes only (slice2d); 3-D ones are not used.
            continue;
        }
        let is3d = match e.is_3d() {
            Some(b) => b,
            None => SliceFile::open(&smv.file_path(&e.file), None, limits)
                .map(|f| f.bounds[0] < f.bounds[1] && f.bounds[2] < f.bounds[3] && f.bounds[4] < f.bounds[5])
                .unwrap_or(false),
        };
        if !is3d {
            continue;
        }
        let label = e.label.trim().to_ascii_uppercase();
        let found = groups.iter_mut().find(|g| {
            g.kind == e.kind
                && g.label == label
                && g.slcf_index == e.slcf_index
                && g.id == e.id
                && !g.entries.iter().any(|&k| smv.slices[k].mesh == e.mesh)
        });
        match found {
            Some(g) => g.entries.push(ei),
            None => groups.push(SliceGroup {
                kind: e.kind,
                role,
                label,
                slcf_index: e.slcf_index,
                id: e.id.clone(),
                entries: vec![ei],
            }),
        }
    }
    groups
}

fn location_of(kind: SliceKind) -> Location {
    if kind == SliceKind::Cell {
        Location::Cell
    } else {
        Location::Node
    }
}

/// Opens the pieces of one slice group. Missing files: error, or skipped with a warning when
/// `missing_mesh_as_clear`.
fn open_pieces(
    smv: &Smv,
    domain: &MultiMesh,
    g: &SliceGroup,
    options: &FdsOptions,
    warnings: &mut Vec<String>,
) -> Result<(Vec<SlicePiece>, String), InputError> {
    let mut pieces = Vec::new();
    let mut units = String::new();
    for &ei in &g.entries {
        let e = &smv.slices[ei];
        let path = smv.file_path(&e.file);
        let nb = named_by(smv, e.line);
        let file = match SliceFile::open(&path, Some(&nb), &options.limits) {
            Ok(f) => f,
            Err(InputError::Missing { path, .. }) if options.missing_mesh_as_clear => {
                warnings.push(format!(
                    "{} is missing (named at {} line {}): mesh {} is treated as smoke-free for '{}'",
                    path.display(),
                    smv.path.display(),
                    e.line,
                    e.mesh,
                    g.label
                ));
                continue;
            }
            Err(err) => return Err(err),
        };
        if let Some(b) = e.bounds {
            if b != file.bounds {
                return Err(InputError::malformed(
                    &path,
                    Place::Offset(slice::HEADER_BYTES - 28),
                    format!(
                        "the file's index bounds {:?} differ from the .smv's {:?} (line {})",
                        file.bounds, b, e.line
                    ),
                ));
            }
        }
        if file.trailing_bytes > 0 {
            warnings.push(format!(
                "{}: {} bytes after the last complete frame (a partly written frame) are ignored",
                path.display(),
                file.trailing_bytes
            ));
        }
        if units.is_empty() {
            units = if e.units.is_empty() {
                file.units.clone()
            } else {
                e.units.clone()
            };
        }
        pieces.push(SlicePiece::new(domain, e.mesh - 1, file, location_of(e.kind))?);
    }
    Ok((pieces, units))
}

fn slice_source(
    smv: &Smv,
    domain: &MultiMesh,
    g: &SliceGroup,
    partner: Option<&SliceGroup>,
    options: &FdsOptions,
    warnings: &mut Vec<String>,
) -> Result<Box<dyn FrameReader>, InputError> {
    let first_line = g.entries.first().map(|&k| smv.slices[k].line).unwrap_or(0);
    let (pieces, units) = open_pieces(smv, domain, g, options, warnings)?;
    let quantity = match g.role {
        SliceRole::Extinction => SmokeQuantity::Extinction,
        SliceRole::SootDensity => SmokeQuantity::SootDensity,
        _ => SmokeQuantity::DensityAndMassFraction,
    };
    let unit_err = |u: &str| InputError::Unsupported {
        path: smv.path.clone(),
        place: Place::Line(first_line),
        message: format!("units '{u}' of slice '{}' are not understood", g.label),
    };
    let scale = si_factor(quantity, &units, false).ok_or_else(|| unit_err(&units))?;
    let location = location_of(g.kind);
    if pieces.is_empty() && !options.missing_mesh_as_clear {
        return Err(InputError::Request {
            message: format!("3-D slice '{}' has no readable piece", g.label),
        });
    }
    let (label, second, units_all) = match partner {
        Some(p) => {
            let (mf, mf_units) = open_pieces(smv, domain, p, options, warnings)?;
            let s2 = si_factor(quantity, &mf_units, true).ok_or_else(|| unit_err(&mf_units))?;
            (
                format!("{} x {}", g.label, p.label),
                Some((mf, s2)),
                format!("{units} x {mf_units}"),
            )
        }
        None => (g.label.clone(), None, units),
    };
    if pieces.is_empty() {
        return Err(InputError::Request {
            message: format!("3-D slice '{label}': every piece is missing"),
        });
    }
    let r = Slice3dReader::new(
        domain, label, units_all, quantity, location, pieces, scale, second, warnings,
    )?;
    Ok(Box::new(r))
}

/// What [`open`] would consider, best first, without opening anything: one line per candidate
/// source with its kind and how many meshes name a file for it (files may still be missing).
pub fn smoke_candidates(smv: &Smv, limits: &Limits) -> Vec<String> {
    let n = smv.meshes.len();
    let groups = slice_groups(smv, limits);
    let mut out: Vec<(Rank, u8, String)> = Vec::new();
    for g in &groups {
        let rank = match g.role {
            SliceRole::Extinction => Rank::SliceExtinction,
            SliceRole::SootDensity => Rank::SliceSootDensity,
            SliceRole::GasDensity => Rank::SliceDensityMassFraction,
            _ => continue,
        };
        let what = if g.role == SliceRole::GasDensity {
            " (with SOOT MASS FRACTION, if paired)"
        } else {
            ""
        };
        out.push((
            rank,
            u8::from(g.kind != SliceKind::Cell),
            format!(
                "3-D slice {}{what}, {}-centred, {} of {n} meshes",
                g.label,
                if g.kind == SliceKind::Cell { "cell" } else { "node" },
                g.entries.len()
            ),
        ));
    }
    for (mode, rank) in [
        (Smoke3dMode::Density, Rank::Smoke3dDensity),
        (Smoke3dMode::Opacity, Rank::Smoke3dOpacity),
    ] {
        for (label, entries) in smoke3d::soot_groups(smv, mode) {
            let present = entries
                .iter()
                .filter(|&&k| {
                    let p = smv.file_path(&smv.smoke3d[k].file);
                    match mode {
                        Smoke3dMode::Opacity => p.exists(),
                        Smoke3dMode::Density => smoke3d::density_path(&p).exists(),
                    }
                })
                .count();
            out.push((
                rank,
                0,
                format!(
                    "SMOKE3D {label} ({}), {} of {n} meshes, {present} files present",
                    mode.name(),
                    entries.len()
                ),
            ));
        }
    }
    for (label, entries, _) in plot3d::smoke_groups(smv) {
        out.push((Rank::Plot3d, 0, format!("Plot3D {label}, {} dumps", entries.len())));
    }
    for g in plane_groups(smv, limits) {
        let present = g
            .pieces
            .iter()
            .filter(|p| smv.file_path(&smv.slices[p.0].file).exists())
            .count();
        out.push((
            Rank::Slice2d,
            u8::from(g.kind != SliceKind::Cell),
            format!(
                "2-D slice {}, {} of {n} meshes, {present} files present (maps, targets and beams in that layer only; source = \"slice2d\")",
                g.describe(),
                g.pieces.len()
            ),
        ));
    }
    out.sort_by_key(|c| (c.0, c.1));
    out.into_iter().map(|c| c.2).collect()
}

/// Opens the best SMOKE3D soot source (`.s3d` opacity bytes) as its concrete type, for callers
/// that want [`Smoke3dReader::quantisation`]. `None` when the case has no soot SMOKE3D entry.
pub fn open_smoke3d(
    smv: &Smv,
    domain: &MultiMesh,
    options: &FdsOptions,
    warnings: &mut Vec<String>,
) -> Result<Option<Smoke3dReader>, InputError> {
    let mode = Smoke3dMode::Opacity;
    match smoke3d::soot_groups(smv, mode).into_iter().next() {
        Some((label, entries)) => {
            smoke3d::open_source(smv, domain, &label, &entries, mode, options, warnings).map(Some)
        }
        None => Ok(None),
    }
}

/// Opens the Plot3D quantity named `label` (case-insensitive, e.g. a user-defined smoke tracer)
/// as a node source of `as_quantity`, values taken as they are stored (they must already be in
/// the SI units of `as_quantity`). One frame per PL3D time.
pub fn open_plot3d_quantity(
    smv: &Smv,
    domain: &MultiMesh,
    label: &str,
    as_quantity: SmokeQuantity,
    options: &FdsOptions,
    warnings: &mut Vec<String>,
) -> Result<Plot3dReader, InputError> {
    if as_quantity == SmokeQuantity::DensityAndMassFraction {
        return Err(InputError::Request {
            message: "a single Plot3D quantity cannot be read as density x mass fraction".into(),
        });
    }
    let (entries, q) = plot3d::groups_for(smv, label).ok_or_else(|| InputError::Request {
        message: format!(
            "{}: no Plot3D quantity named '{label}' (PL3D entries list: {})",
            smv.path.display(),
            smv.plot3d
                .first()
                .map(|e| e.quantities.iter().map(|x| x.0.clone()).collect::<Vec<_>>().join(", "))
                .unwrap_or_else(|| "none".into())
        ),
    })?;
    plot3d::open_source(smv, domain, label, &entries, q, Some(as_quantity), options, warnings)
}

/// Opens every smoke source of a case, best first. The best source's errors are returned;
/// errors in later sources become warnings (the source is skipped). A candidate none of whose
/// files exist is dropped with a warning. With `prefer`, only that kind is considered and its
/// absence is an error in the scene file's words, listing what the case has. 2-D planes are
/// candidates when forced or when nothing else is.
pub fn open_sources(
    smv: &Smv,
    domain: &MultiMesh,
    options: &FdsOptions,
    warnings: &mut Vec<String>,
) -> Result<Vec<Box<dyn FrameReader>>, InputError> {
    type Build<'a> = Box<dyn Fn(&mut Vec<String>) -> Result<Box<dyn FrameReader>, InputError> + 'a>;
    let groups = slice_groups(smv, &options.limits);
    let planes = plane_groups(smv, &options.limits);
    let slice_files = |g: &SliceGroup| -> Vec<std::path::PathBuf> {
        g.entries.iter().map(|&k| smv.file_path(&smv.slices[k].file)).collect()
    };
    // (rank, tie-break, name, files, builder); within a rank cell-centred slices come first (exact cell
    // values; node values are averages that exclude solid cells).
    let mut candidates: Vec<(Rank, u8, String, Vec<std::path::PathBuf>, Build)> = Vec::new();
    for g in &groups {
        let rank = match g.role {
            SliceRole::Extinction => Rank::SliceExtinction,
            SliceRole::SootDensity => Rank::SliceSootDensity,
            _ => continue,
        };
        candidates.push((
            rank,
            u8::from(g.kind != SliceKind::Cell),
            format!("3-D slice {}", g.label),
            slice_files(g),
            Box::new(move |w: &mut Vec<String>| slice_source(smv, domain, g, None, options, w)),
        ));
    }
    // DENSITY + SOOT MASS FRACTION pairs: same kind, same meshes.
    for g in groups.iter().filter(|g| g.role == SliceRole::GasDensity) {
        let meshes: Vec<usize> = g.entries.iter().map(|&k| smv.slices[k].mesh).collect();
        let partner = groups.iter().find(|p| {
            p.role == SliceRole::SootMassFraction
                && p.kind == g.kind
                && p.entries.iter().map(|&k| smv.slices[k].mesh).collect::<Vec<_>>() == meshes
        });
        if let Some(p) = partner {
            let mut files = slice_files(g);
            files.extend(slice_files(p));
            candidates.push((
                Rank::SliceDensityMassFraction,
                u8::from(g.kind != SliceKind::Cell),
                format!("3-D slices {} x {}", g.label, p.label),
                files,
                Box::new(move |w: &mut Vec<String>| slice_source(smv, domain, g, Some(p), options, w)),
            ));
        }
    }
    for (mode, rank) in [
        (Smoke3dMode::Density, Rank::Smoke3dDensity),
        (Smoke3dMode::Opacity, Rank::Smoke3dOpacity),
    ] {
        for (label, entries) in smoke3d::soot_groups(smv, mode) {
            let files = entries
                .iter()
                .map(|&k| {
                    let p = smv.file_path(&smv.smoke3d[k].file);
                    match mode {
                        Smoke3dMode::Opacity => p,
                        Smoke3dMode::Density => smoke3d::density_path(&p),
                    }
                })
                .collect();
            candidates.push((
                rank,
                0,
                format!("SMOKE3D {label} ({})", mode.name()),
                files,
                Box::new(move |w: &mut Vec<String>| {
                    smoke3d::open_source(smv, domain, &label, &entries, mode, options, w)
                        .map(|r| Box::new(r) as Box<dyn FrameReader>)
                }),
            ));
        }
    }
    for (label, entries, q) in plot3d::smoke_groups(smv) {
        let files = entries.iter().map(|&k| smv.file_path(&smv.plot3d[k].file)).collect();
        candidates.push((
            Rank::Plot3d,
            0,
            format!("Plot3D {label}"),
            files,
            Box::new(move |w: &mut Vec<String>| {
                plot3d::open_source(smv, domain, &label, &entries, q, None, options, w)
                    .map(|r| Box::new(r) as Box<dyn FrameReader>)
            }),
        ));
    }
    // 2-D planes: forced, or the only smoke there is.
    let dead = |files: &[std::path::PathBuf]| !files.is_empty() && files.iter().all(|p| !p.exists());
    let forced_2d = options.prefer == Some(SourceKind::FdsSlice2d);
    let mut plane_note = None;
    let planes_added = forced_2d || candidates.iter().all(|c| dead(&c.3));
    if planes_added {
        let mut chosen: Vec<&PlaneGroup> = planes.iter().collect();
        if let Some(z) = options.slice_z_m {
            // The layer holding z (bounds included); on a shared bound, the one whose centre is
            // nearer (the lower on a tie).
            chosen.retain(|g| g.holds(z));
            let gap = |g: &PlaneGroup| (0.5 * (g.z_range.0 + g.z_range.1) - z).abs();
            if let Some(best) = chosen
                .iter()
                .map(|g| (gap(g), g.z_range))
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1 .0.total_cmp(&b.1 .0)))
            {
                chosen.retain(|g| g.z_range == best.1);
            }
        }
        let mut heights: Vec<(f64, f64)> = chosen.iter().map(|g| g.z_range).collect();
        heights.sort_by(|a, b| a.0.total_cmp(&b.0));
        heights.dedup_by(|a, b| (a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 1e-6);
        let listing = || {
            planes
                .iter()
                .map(|g| format!("  {}", g.describe()))
                .collect::<Vec<_>>()
                .join("\n")
        };
        if forced_2d {
            if let (Some(z), true) = (options.slice_z_m, chosen.is_empty() && !planes.is_empty()) {
                return Err(InputError::Request {
                    message: format!(
                        "{}: no horizontal 2-D smoke slice holds slice_z_m = {} m; the planes are:\n{}",
                        smv.path.display(),
                        slice2d::num(z),
                        listing()
                    ),
                });
            }
            if heights.len() > 1 {
                return Err(InputError::Request {
                    message: format!(
                        "{}: the horizontal 2-D smoke slices lie at {} heights; set [data] slice_z_m to a height inside the layer to use:\n{}",
                        smv.path.display(),
                        heights.len(),
                        listing()
                    ),
                });
            }
        }
        for g in chosen {
            candidates.push((
                Rank::Slice2d,
                u8::from(g.kind != SliceKind::Cell),
                format!("2-D slice {}", g.describe()),
                g.pieces.iter().map(|p| smv.file_path(&smv.slices[p.0].file)).collect(),
                Box::new(move |w: &mut Vec<String>| {
                    Slice2dReader::open(smv, domain, g, options, w).map(|r| Box::new(r) as Box<dyn FrameReader>)
                }),
            ));
        }
    } else if let Some(g) = planes.first() {
        plane_note = Some(format!(
            "the 2-D slice {} serves maps, targets and beams in its layer: set source = \"slice2d\"",
            g.describe()
        ));
    }
    // Candidates with no file at all are not sources, when something else can be read (else
    // the best one's error says which file is missing).
    if candidates.iter().any(|c| !dead(&c.3)) {
        let mut gone = Vec::new();
        candidates.retain(|c| {
            if dead(&c.3) {
                gone.push(format!(
                    "{} ({} files, e.g. {})",
                    c.2,
                    c.3.len(),
                    c.3[0]
                        .file_name()
                        .map(|f| f.to_string_lossy().into_owned())
                        .unwrap_or_default()
                ));
                return false;
            }
            true
        });
        if !gone.is_empty() {
            warnings.push(format!(
                "{}: listed in the .smv but none of their files is in {}, so not sources: {}",
                smv.path.display(),
                smv.dir().display(),
                gone.join("; ")
            ));
        }
    }
    candidates.sort_by_key(|c| (c.0, c.1));
    if let Some(kind) = options.prefer {
        let all = candidates.len();
        let names: Vec<String> = candidates
            .iter()
            .map(|c| match c.0.kind().scene_name() {
                Some(w) => format!("{} (source = \"{w}\")", c.2),
                None => c.2.clone(),
            })
            .collect();
        candidates.retain(|c| c.0.kind() == kind);
        if candidates.is_empty() {
            let word = kind.scene_name().unwrap_or("?");
            let mut have: Vec<String> = names;
            if !planes_added {
                have.extend(
                    planes
                        .iter()
                        .filter(|g| {
                            !dead(
                                &g.pieces
                                    .iter()
                                    .map(|p| smv.file_path(&smv.slices[p.0].file))
                                    .collect::<Vec<_>>(),
                            )
                        })
                        .map(|g| format!("2-D slice {} (source = \"slice2d\")", g.describe())),
                );
            }
            return Err(InputError::Request {
                message: format!(
                    "{}: source = \"{word}\" asks for {}, and this case has none{}",
                    smv.path.display(),
                    kind.describe(),
                    if have.is_empty() && all == 0 {
                        String::from(" (and no other smoke data)")
                    } else {
                        format!("; it has: {}", have.join("; "))
                    }
                ),
            });
        }
    }
    let mut out: Vec<Box<dyn FrameReader>> = Vec::new();
    for (i, (_, _, name, _, build)) in candidates.iter().enumerate() {
        match build(warnings) {
            Ok(r) => out.push(r),
            Err(InputError::Missing {
                path,
                named_by,
                place,
                hint,
            }) if i == 0 => {
                let hint = match &plane_note {
                    Some(n) => format!("{hint}; or: {n}"),
                    None => hint,
                };
                return Err(InputError::Missing {
                    path,
                    named_by,
                    place,
                    hint,
                });
            }
            Err(e) if i == 0 => return Err(e),
            Err(e) => warnings.push(format!("source {name} skipped: {e}")),
        }
    }
    Ok(out)
}
