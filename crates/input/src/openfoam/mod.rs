//! OpenFOAM case reader: `constant/polyMesh` into a [`PolyMesh`], numeric time directories into
//! lazily read smoke sources.
//!
//! Invariants: cells keep OpenFOAM's order, so frame value `i` belongs to `PolyMesh` cell `i`;
//! faces keep OpenFOAM's order and orientation (normal out of the owner). Every patch becomes
//! one surface named after it: `wall` patches are [`SurfaceClass::Wall`], every other type
//! (`patch`, and whatever boundary condition is applied on it) is an [`SurfaceClass::Opening`],
//! unless [`FoamOptions::patch_classes`] says otherwise. Units: points in m, fields as
//! OpenFOAM writes them (SI: rho kg/m³, Ysoot kg/kg), times in s (the directory names).
//!
//! Time directories: every directory whose name parses as a finite number is a time; they are
//! sorted numerically. A time directory that lacks a field a source needs is left out of that
//! source (with one warning listing such times), so a `0` directory holding only initial
//! conditions does not stop the case from opening. Both the plain and the `.gz` form of every
//! file are read (the plain one wins when both exist), ASCII or binary with any
//! `arch "LSB;label=32|64;scalar=32|64"` (MSB too). Decomposed cases (`processor*`) are not read.
//!
//! Memory: the mesh files, their lists and the [`PolyMesh`] built from them are charged to the
//! run's budget ([`Limits::budget`]) before they are allocated and stay charged for the run; a
//! frame's files and arrays are charged while it is read. A gzipped field may inflate to at
//! most [`FIELD_BYTES_PER_ITEM`] bytes per cell and face of the mesh.
use crate::{Case, FrameReader, InputError, Limits, Place, SourceInfo, SourceKind};
use sightline_field::{Domain, Location, Patch, PolyMesh, SmokeFrame, Surface, SurfaceClass};
use std::path::{Path, PathBuf};

mod field;
mod lexer;
mod list;
mod mesh;

pub use field::InternalField;
pub use mesh::BoundaryEntry;

/// Largest decompressed size of a field file per cell and face of its mesh: an ASCII value
/// takes at most ~25 bytes, and a boundary patch holds a few lists (`value`, `refValue`, …) of
/// one value per face.
pub const FIELD_BYTES_PER_ITEM: u64 = 256;

/// Bytes [`PolyMesh::new`] adds per cell (cell face offsets, centre, volume) and per face
/// (patch index, and two cell-face entries), kept; and per face while it is built (centres and
/// areas).
const POLY_BYTES_PER_CELL: u64 = 4 + 24 + 8;
const POLY_BYTES_PER_FACE: u64 = 4 + 8;
const POLY_SCRATCH_PER_FACE: u64 = 48;

/// What to read from an OpenFOAM case: the shared [`crate::FieldOptions`].
pub type FoamOptions = crate::FieldOptions;

/// The class a patch of OpenFOAM type `kind` gets when the user does not say.
pub fn default_patch_class(kind: &str) -> SurfaceClass {
    if kind == "wall" {
        SurfaceClass::Wall
    } else {
        SurfaceClass::Opening
    }
}

/// Finds `dir/name`, or `dir/name.gz`.
fn find_file(dir: &Path, name: &str) -> Option<PathBuf> {
    let plain = dir.join(name);
    if plain.is_file() {
        return Some(plain);
    }
    let gz = dir.join(format!("{name}.gz"));
    gz.is_file().then_some(gz)
}

fn need_file(dir: &Path, name: &str, case: &Path) -> Result<PathBuf, InputError> {
    find_file(dir, name).ok_or_else(|| InputError::Missing {
        path: dir.join(name),
        named_by: case.to_path_buf(),
        place: Place::File,
        hint: format!("an OpenFOAM mesh needs constant/polyMesh/{name} (or {name}.gz)"),
    })
}

/// Parses the internal field of a volume field from bytes already read (`path` is used in
/// messages only). `want`: 1 scalar, 3 vector, 0 either. Entry point for tests and fuzzing.
pub fn parse_field_bytes(
    path: &Path,
    data: Vec<u8>,
    n_cells: usize,
    want: usize,
    limits: &Limits,
) -> Result<InternalField, InputError> {
    let src = lexer::Source::in_memory(path, data, limits);
    let ledger = limits.budget.reservation();
    field::parse_internal_field(&src, n_cells, want, limits, &ledger)
}

/// Parses a `polyMesh` file from bytes (`kind`: `points`, `faces`, `owner`, `neighbour` or
/// `boundary`) and returns the number of items read. Entry point for tests and fuzzing.
pub fn parse_mesh_bytes(path: &Path, kind: &str, data: Vec<u8>, limits: &Limits) -> Result<usize, InputError> {
    let src = lexer::Source::in_memory(path, data, limits);
    let l = limits.budget.reservation();
    match kind {
        "points" => mesh::parse_points(&src, limits, &l).map(|v| v.len()),
        "faces" => mesh::parse_faces(&src, limits, &l).map(|v| v.0.len().saturating_sub(1)),
        "owner" | "neighbour" => mesh::parse_labels(&src, kind, None, limits, &l).map(|v| v.len()),
        "boundary" => mesh::parse_boundary(&src, limits, &l).map(|v| v.len()),
        other => Err(InputError::Request {
            message: format!("unknown polyMesh file kind '{other}'"),
        }),
    }
}

/// Reads `constant/polyMesh` of `case_dir` into a mesh (patch classes by type, then by
/// `overrides`). The mesh stays charged to the budget of `limits` (it lives for the run).
pub fn read_mesh(
    case_dir: &Path,
    overrides: &[(String, SurfaceClass)],
    limits: &Limits,
) -> Result<(PolyMesh, Vec<String>), InputError> {
    let dir = case_dir.join("constant").join("polyMesh");
    if !dir.is_dir() {
        let decomposed = case_dir.join("processor0").is_dir();
        return Err(InputError::Missing {
            path: dir,
            named_by: case_dir.to_path_buf(),
            place: Place::File,
            hint: if decomposed {
                "this is a decomposed case: run reconstructPar -withZero (sightline reads reconstructed cases)".into()
            } else {
                "an OpenFOAM case folder holds constant/polyMesh; is this the case folder?".into()
            },
        });
    }
    let mut warnings = Vec::new();
    let points_path = need_file(&dir, "points", case_dir)?;
    let faces_path = need_file(&dir, "faces", case_dir)?;
    let owner_path = need_file(&dir, "owner", case_dir)?;
    let neighbour_path = need_file(&dir, "neighbour", case_dir)?;
    let boundary_path = need_file(&dir, "boundary", case_dir)?;
    let ledger = limits.budget.reservation();
    let l = &ledger;
    let points = mesh::parse_points(&lexer::load(&points_path, limits)?, limits, l)?;
    let (offsets, face_points) = mesh::parse_faces(&lexer::load(&faces_path, limits)?, limits, l)?;
    // One owner per face, at most one neighbour per face: a longer claim is refused before the
    // list is allocated.
    let n_faces = offsets.len().saturating_sub(1);
    let most = Some(n_faces as u64);
    let owner = mesh::parse_labels(&lexer::load(&owner_path, limits)?, "owner cells", most, limits, l)?;
    let neighbour = mesh::parse_labels(
        &lexer::load(&neighbour_path, limits)?,
        "neighbour cells",
        most,
        limits,
        l,
    )?;
    let boundary = mesh::parse_boundary(&lexer::load(&boundary_path, limits)?, limits, l)?;
    if let Some((i, &p)) = face_points
        .iter()
        .enumerate()
        .find(|(_, &p)| p as usize >= points.len())
    {
        let face = offsets.partition_point(|&o| o as usize <= i).saturating_sub(1);
        return Err(InputError::malformed(
            &faces_path,
            Place::File,
            format!(
                "face {face} refers to point {p} but {} has {} points: faces and points belong to different meshes",
                points_path.display(),
                points.len()
            ),
        ));
    }
    if owner.len() != n_faces {
        return Err(InputError::malformed(
            &owner_path,
            Place::File,
            format!(
                "{} owner entries for {n_faces} faces (faces in {})",
                owner.len(),
                faces_path.display()
            ),
        ));
    }
    if neighbour.len() > n_faces {
        return Err(InputError::malformed(
            &neighbour_path,
            Place::File,
            format!("{} neighbour entries for only {n_faces} faces", neighbour.len()),
        ));
    }
    let n_cells = owner.iter().chain(&neighbour).map(|&c| c as u64 + 1).max().unwrap_or(0);
    if n_cells > limits.max_mesh_items {
        return Err(InputError::Limit {
            path: owner_path,
            place: Place::File,
            message: format!("the mesh has {n_cells} cells"),
            limit: limits.max_mesh_items,
        });
    }
    let mut patches = Vec::with_capacity(boundary.len());
    let mut surfaces = Vec::with_capacity(boundary.len());
    for (i, b) in boundary.iter().enumerate() {
        let class = default_patch_class(&b.kind);
        if b.kind != "wall" && b.kind != "patch" && b.n_faces > 0 {
            warnings.push(format!(
                "patch '{}' has type '{}'; rays leave the domain there as through an opening",
                b.name, b.kind
            ));
        }
        surfaces.push(Surface::new(b.name.clone(), class));
        patches.push(Patch {
            name: b.name.clone(),
            kind: b.kind.clone(),
            start: b.start_face,
            count: b.n_faces,
            surface: i as u32,
        });
    }
    let what = format!("the mesh of {n_cells} cells and {n_faces} faces (cell centres, volumes and faces)");
    limits.grow(
        &ledger,
        &dir,
        Place::File,
        n_cells * POLY_BYTES_PER_CELL + n_faces as u64 * POLY_BYTES_PER_FACE,
        &what,
    )?;
    let scratch = limits.reserve(
        &dir,
        Place::File,
        n_faces as u64 * POLY_SCRATCH_PER_FACE,
        &format!("building {what}"),
    )?;
    let mut poly =
        PolyMesh::new(points, offsets, face_points, owner, neighbour, patches, surfaces).map_err(|source| {
            InputError::Mesh {
                path: dir.clone(),
                source,
            }
        })?;
    drop(scratch);
    for (name, class) in overrides {
        if poly.set_patch_class(name, *class).is_err() {
            let names: Vec<&str> = boundary.iter().map(|b| b.name.as_str()).collect();
            return Err(InputError::Request {
                message: format!(
                    "the scene sets the class of patch '{name}', but {} has no such patch; its patches are: {}",
                    boundary_path.display(),
                    names.join(", ")
                ),
            });
        }
    }
    ledger.keep();
    Ok((poly, warnings))
}

/// Numeric time directories of a case, sorted by time.
pub fn time_dirs(case_dir: &Path) -> Result<Vec<(f64, PathBuf)>, InputError> {
    let rd = std::fs::read_dir(case_dir).map_err(|e| InputError::io(case_dir, e))?;
    let mut out = Vec::new();
    for e in rd {
        let e = e.map_err(|e| InputError::io(case_dir, e))?;
        let name = e.file_name();
        let Some(name) = name.to_str() else { continue };
        let Ok(t) = name.parse::<f64>() else { continue };
        if t.is_finite() && e.path().is_dir() {
            out.push((t, e.path()));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// One smoke source of an OpenFOAM case: one or two fields per time directory.
struct FoamSource {
    info: SourceInfo,
    /// Per frame: the files to read (one, or density then mass fraction).
    frames: Vec<Vec<PathBuf>>,
    n_cells: usize,
    n_faces: usize,
    limits: Limits,
}

impl FoamSource {
    fn read_scalar(&self, path: &Path) -> Result<Vec<f32>, InputError> {
        let items = (self.n_cells + self.n_faces) as u64;
        let known = (
            FIELD_BYTES_PER_ITEM.saturating_mul(items).saturating_add(1 << 20),
            format!(
                "a field of the mesh's {} cells and {} faces ({FIELD_BYTES_PER_ITEM} bytes each, plus 1 MiB)",
                self.n_cells, self.n_faces
            ),
        );
        let src = lexer::load_capped(path, &self.limits, Some(known))?;
        let ledger = self.limits.budget.reservation();
        let f = field::parse_internal_field(&src, self.n_cells, 1, &self.limits, &ledger)?;
        self.limits.grow(
            &ledger,
            path,
            Place::File,
            4 * f.values.len() as u64,
            &format!("the {} values in single precision", f.values.len()),
        )?;
        let mut out = Vec::with_capacity(f.values.len());
        for (i, &v) in f.values.iter().enumerate() {
            let x = v as f32;
            if !x.is_finite() {
                return Err(InputError::malformed(
                    path,
                    Place::File,
                    format!("cell {i} has value {v}, which is not a finite single-precision number"),
                ));
            }
            out.push(x);
        }
        Ok(out)
    }
}

impl FrameReader for FoamSource {
    fn info(&self) -> &SourceInfo {
        &self.info
    }

    fn read(&self, index: usize) -> Result<SmokeFrame, InputError> {
        let files = self
            .frames
            .get(index)
            .ok_or_else(|| InputError::no_frame(&self.info.label, index, self.frames.len()))?;
        let mut vals = Vec::with_capacity(files.len());
        for f in files {
            vals.push(self.read_scalar(f)?);
        }
        crate::frame_from_arrays(self.info.quantity, vals).ok_or_else(|| InputError::Request {
            message: format!("{}: too few fields for {}", self.info.label, self.info.quantity.name()),
        })
    }
}

/// Opens an OpenFOAM case folder (or the `.foam` marker file inside it).
pub fn open(case_dir: &Path, options: &FoamOptions) -> Result<Case, InputError> {
    let case_dir = if case_dir.is_file() {
        case_dir.parent().unwrap_or(Path::new("."))
    } else {
        case_dir
    };
    let (poly, mut warnings) = read_mesh(case_dir, &options.patch_classes, &options.limits)?;
    let n_cells = poly.cell_count();
    let n_faces = poly.face_count();
    let times = time_dirs(case_dir)?;
    let mut sources: Vec<Box<dyn FrameReader>> = Vec::new();
    for want in options.wanted() {
        let (fields, required) = (want.fields.clone(), want.required);
        let mut frames = Vec::new();
        let mut ts = Vec::new();
        let mut skipped = Vec::new();
        for (t, dir) in &times {
            let files: Option<Vec<PathBuf>> = fields.iter().map(|f| find_file(dir, f)).collect();
            match files {
                Some(f) => {
                    frames.push(f);
                    ts.push(*t);
                }
                None => skipped.push(
                    dir.file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default(),
                ),
            }
        }
        if frames.is_empty() {
            if required {
                return Err(InputError::Request {
                    message: format!(
                        "no time directory of {} holds {} ({} time directories looked at){}",
                        case_dir.display(),
                        fields.join(" and "),
                        times.len(),
                        match times.last() {
                            Some((_, d)) => format!("; the last one, {}, holds: {}", d.display(), list_fields(d)),
                            None => String::new(),
                        }
                    ),
                });
            }
            warnings.push(format!(
                "no time directory holds {}; that source is left out",
                fields.join(" and ")
            ));
            continue;
        }
        if !skipped.is_empty() {
            warnings.push(format!(
                "{}: time(s) {} lack {} and are left out of that source",
                case_dir.display(),
                skipped.join(", "),
                fields.join(" or ")
            ));
        }
        let (quantity, label, units) = (want.quantity, want.label(), want.units());
        let files = frames.iter().flatten().cloned().collect();
        sources.push(Box::new(FoamSource {
            info: SourceInfo {
                label,
                units: units.into(),
                quantity,
                location: Location::Cell,
                kind: SourceKind::OpenFoam,
                times: ts,
                files,
            },
            frames,
            n_cells,
            n_faces,
            limits: options.limits.clone(),
        }));
    }
    Ok(Case {
        domain: Domain::Polyhedral(poly),
        sources,
        warnings,
        format: "OpenFOAM".into(),
        solid_events: Vec::new(),
    })
}

/// The field files in a time directory, for messages.
fn list_fields(dir: &Path) -> String {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .filter(|e| e.path().is_file())
                .map(|e| e.file_name().to_string_lossy().trim_end_matches(".gz").to_string())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    if names.is_empty() {
        "nothing".into()
    } else {
        names.join(", ")
    }
}
