//! VTK readers: legacy `.vtk` (ASCII and big-endian binary) and XML `.vti`/`.vtr`/`.vts`/`.vtu`
//! (ASCII, base64, appended raw or base64, zlib-compressed), `.vtm` multiblocks (the volume
//! data set, with `.vtp` patches naming the boundary), single files or time series (`.pvd`,
//! `.vtk.series`, `.vtm.series`), into a [`Case`].
//!
//! Invariants: unstructured and curvilinear grids become a [`PolyMesh`] whose cell `i` is the
//! file's cell `i` (faces derived by [`cells`]); image data and rectilinear grids become one
//! [`RectGrid`] whose cell and node order is VTK's (x fastest). The mesh is read from the
//! first file of a series; each frame re-reads its own file and must have the same number of
//! cells. Boundary faces are one `boundary` wall patch unless per-patch POLYDATA files lie
//! beside a legacy file (`<stem>_boundary_<patch>_t<N>.vtk` next to `<stem>_t<N>.vtk`, as
//! foamToVTK writes them), which name the patches (class wall unless the options say). Point
//! data on a polyhedral mesh is averaged to cells (with a warning). Units: as in the file
//! (m, kg/m³, kg/kg, 1/m), times in s.
//!
//! Memory: a file's bytes and every array parsed from it are charged to the run's budget
//! ([`Limits::budget`]) before they are allocated (compressed arrays at their inflated size,
//! before inflating); the domain is charged before it is built and stays charged for the run
//! (rectilinear: 4 bytes per cell; polyhedral: an estimate per cell and point, see
//! [`POLY_BYTES_PER_CELL`]).
use crate::{Case, FrameReader, InputError, Limits, Place, Reservation, SourceInfo, SourceKind};
use sightline_field::{Domain, Location, MultiMesh, PolyMesh, RectGrid, SmokeFrame, SurfaceClass};
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub mod cells;
pub mod data;
mod legacy;
mod xml;

pub use data::{Array, DataSet, Geometry};

/// What to read from VTK files: the shared [`crate::FieldOptions`].
pub type VtkOptions = crate::FieldOptions;

/// Estimated bytes per cell of a polyhedral mesh built from VTK cells: kept (faces, owners,
/// neighbours, cell faces, centres, volumes) and while building (each cell's faces, oriented
/// copies, the face table).
pub const POLY_BYTES_PER_CELL: u64 = 180;
const POLY_SCRATCH_PER_CELL: u64 = 600;

/// A file's bytes, charged to the budget (the charge lasts as long as the returned reservation).
fn read_bytes(path: &Path, limits: &Limits) -> Result<(Vec<u8>, Reservation), InputError> {
    let meta = std::fs::metadata(path).map_err(|e| InputError::io(path, e))?;
    crate::budget::read_file_charged(path, meta.len(), limits)
}

/// Parses one VTK file (legacy or XML, by its first bytes) from bytes; entry point for tests
/// and fuzzing.
/// The arrays are charged to the budget of `limits` while parsing only.
pub fn parse_bytes(path: &Path, bytes: &[u8], limits: &Limits) -> Result<DataSet, InputError> {
    parse_bytes_in(path, bytes, limits, &limits.budget.reservation())
}

/// [`parse_bytes`], the arrays charged to `ledger`.
fn parse_bytes_in(path: &Path, bytes: &[u8], limits: &Limits, ledger: &Reservation) -> Result<DataSet, InputError> {
    let start = bytes.iter().position(|c| !c.is_ascii_whitespace()).unwrap_or(0);
    if bytes[start..].starts_with(b"<") {
        xml::parse(path, bytes, limits, ledger)
    } else {
        legacy::parse(path, bytes, limits, ledger)
    }
}

/// Parses one VTK file. A `.vtm` multiblock file stands for its volume data set (the one
/// named `internal`, else the first `.vtu`/`.vts`/`.vtr`/`.vti`), with the multiblock's time.
/// Its arrays are charged to the budget of `limits` while parsing only.
pub fn parse_file(path: &Path, limits: &Limits) -> Result<DataSet, InputError> {
    parse_file_in(path, limits, &limits.budget.reservation())
}

/// [`parse_file`], the arrays charged to `ledger` (the file's bytes only while parsing).
fn parse_file_in(path: &Path, limits: &Limits, ledger: &Reservation) -> Result<DataSet, InputError> {
    let (bytes, _charge) = read_bytes(path, limits)?;
    if xml::is_multiblock(&bytes) {
        let (internal, _, time) = resolve_multiblock(path, &bytes, limits)?;
        let mut ds = parse_file_plain(&internal, limits, ledger)?;
        ds.time = ds.time.or(time);
        return Ok(ds);
    }
    parse_bytes_in(path, &bytes, limits, ledger)
}

fn parse_file_plain(path: &Path, limits: &Limits, ledger: &Reservation) -> Result<DataSet, InputError> {
    let (bytes, _charge) = read_bytes(path, limits)?;
    if xml::is_multiblock(&bytes) {
        return Err(InputError::Unsupported {
            path: path.into(),
            place: Place::File,
            message: "a multiblock file inside a multiblock file".into(),
        });
    }
    parse_bytes_in(path, &bytes, limits, ledger)
}

/// The volume data set of a multiblock file, its `.vtp` patch files (named by their data
/// sets) and its time.
#[allow(clippy::type_complexity)]
fn resolve_multiblock(
    path: &Path,
    bytes: &[u8],
    limits: &Limits,
) -> Result<(PathBuf, Vec<(String, PathBuf)>, Option<f64>), InputError> {
    let (entries, time) = xml::multiblock(path, bytes, limits)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let volume = |f: &str| [".vtu", ".vts", ".vtr", ".vti"].iter().any(|e| f.ends_with(e));
    let internal = entries
        .iter()
        .find(|e| e.name == "internal" && volume(&e.file))
        .or_else(|| entries.iter().find(|e| volume(&e.file)))
        .ok_or_else(|| {
            InputError::malformed(
                path,
                Place::File,
                "the multiblock file names no volume data set (.vtu, .vts, .vtr, .vti)",
            )
        })?;
    let internal_path = dir.join(&internal.file);
    if !internal_path.is_file() {
        return Err(InputError::Missing {
            path: internal_path,
            named_by: path.into(),
            place: Place::File,
            hint: "the multiblock file names a data set that is not there".into(),
        });
    }
    let patches = entries
        .iter()
        .filter(|e| e.file.ends_with(".vtp"))
        .map(|e| (e.name.clone(), dir.join(&e.file)))
        .filter(|(_, p)| p.is_file())
        .collect();
    Ok((internal_path, patches, time))
}

/// The files and times of a series (`.pvd`, `.series`) or of one file.
pub fn series(path: &Path, limits: &Limits) -> Result<Vec<(Option<f64>, PathBuf)>, InputError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let dir = path.parent().unwrap_or(Path::new("."));
    let entries: Vec<(Option<f64>, String, Place)> = if name.ends_with(".series") {
        let (bytes, _charge) = read_bytes(path, limits)?;
        let v: serde_json::Value = serde_json::from_slice(&bytes)
            .map_err(|e| InputError::malformed(path, Place::Line(e.line()), format!("not valid JSON: {e}")))?;
        let files = v.get("files").and_then(|f| f.as_array()).ok_or_else(|| {
            InputError::malformed(
                path,
                Place::File,
                "expected a \"files\" array of {\"name\", \"time\"} objects",
            )
        })?;
        let mut out = Vec::new();
        for (i, f) in files.iter().enumerate() {
            let n = f.get("name").and_then(|n| n.as_str()).ok_or_else(|| {
                InputError::malformed(path, Place::File, format!("files[{i}] has no \"name\" string"))
            })?;
            out.push((f.get("time").and_then(|t| t.as_f64()), n.to_string(), Place::File));
        }
        out
    } else if name.ends_with(".pvd") {
        let (bytes, _charge) = read_bytes(path, limits)?;
        xml::pvd(path, &bytes)?
    } else {
        return Ok(vec![(None, path.to_path_buf())]);
    };
    if entries.is_empty() {
        return Err(InputError::malformed(path, Place::File, "the series lists no files"));
    }
    let mut out = Vec::new();
    for (t, n, place) in entries {
        let p = dir.join(&n);
        if !p.is_file() {
            return Err(InputError::Missing {
                path: p,
                named_by: path.to_path_buf(),
                place,
                hint: "the series names a file that is not there; fix the series or restore the file".into(),
            });
        }
        out.push((t, p));
    }
    Ok(out)
}

/// Per-patch boundary files beside a legacy file `<stem>_t<N>.vtk`.
fn patch_files(first: &Path) -> Vec<(String, PathBuf)> {
    let Some(stem) = first
        .file_name()
        .and_then(|n| n.to_str())
        .and_then(|n| n.strip_suffix(".vtk"))
    else {
        return Vec::new();
    };
    let base = match stem.rfind("_t") {
        Some(i) if stem[i + 2..].chars().all(|c| c.is_ascii_digit()) && i + 2 < stem.len() => &stem[..i],
        _ => stem,
    };
    let prefix = format!("{base}_boundary_");
    let dir = first.parent().unwrap_or(Path::new("."));
    let mut best: std::collections::BTreeMap<String, (String, PathBuf)> = Default::default();
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    for e in rd.flatten() {
        let fname = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = fname.strip_prefix(&prefix).and_then(|r| r.strip_suffix(".vtk")) else {
            continue;
        };
        let (name, tag) = match rest.rfind("_t") {
            Some(i) if rest[i + 2..].chars().all(|c| c.is_ascii_digit()) && i + 2 < rest.len() => {
                (&rest[..i], rest[i + 2..].to_string())
            }
            _ => (rest, String::new()),
        };
        // `<stem>_boundary_t000.vtk` holds all patches in one file, without names: no help.
        let all_patches = name
            .strip_prefix('t')
            .is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()));
        if name.is_empty() || all_patches {
            continue;
        }
        // Earliest time tag wins (boundaries do not move).
        let keep = best.get(name).is_none_or(|(t, _)| tag < *t);
        if keep {
            best.insert(name.to_string(), (tag, e.path()));
        }
    }
    best.into_iter().map(|(n, (_, p))| (n, p)).collect()
}

/// The cells' point lists of an unstructured or curvilinear data set (for point → cell
/// averages).
struct CellPoints {
    offsets: Vec<usize>,
    conn: Vec<u64>,
}

/// Points, cell offsets, connectivity, cell types and polyhedron face streams.
type Cells<'a> = (Vec<[f64; 3]>, Vec<usize>, Vec<u64>, Vec<u8>, &'a [Vec<u64>]);

/// Builds the domain of a data set, charging it to the budget for the run; returns it with the
/// cell point lists (polyhedral only).
fn build_domain(
    ds: &DataSet,
    path: &Path,
    options: &VtkOptions,
    warnings: &mut Vec<String>,
) -> Result<(Domain, Option<CellPoints>), InputError> {
    let mesh_err = |m: String| InputError::malformed(path, Place::File, m);
    let limits = &options.limits;
    let (points, offsets, conn, types, streams): Cells<'_> = match &ds.geometry {
        Geometry::Image { dims, origin, spacing } => {
            charge_rect(path, *dims, limits)?;
            let ax = |a: usize| {
                (0..dims[a])
                    .map(|i| origin[a] + spacing[a] * i as f64)
                    .collect::<Vec<_>>()
            };
            return rect_domain(path, [ax(0), ax(1), ax(2)]).map(|d| (d, None));
        }
        Geometry::Rectilinear { coords } => {
            charge_rect(path, [coords[0].len(), coords[1].len(), coords[2].len()], limits)?;
            return rect_domain(path, coords.clone()).map(|d| (d, None));
        }
        Geometry::Structured { dims, points } => {
            let n = ds.geometry.cell_count() as u64;
            // 8 point ids per hexahedron, twice (the cells and their concatenation), offsets.
            let _scratch = limits.reserve(path, Place::File, n * 140, &format!("the {n} hexahedra of the grid"))?;
            let hexes = cells::structured_hexes(*dims);
            let offsets = (0..=hexes.len()).map(|i| 8 * i).collect();
            let n = hexes.len();
            (
                points.clone(),
                offsets,
                hexes.concat(),
                vec![cells::HEXAHEDRON; n],
                &[][..],
            )
        }
        Geometry::Unstructured {
            points,
            types,
            offsets,
            conn,
            faces,
        } => (points.clone(), offsets.clone(), conn.clone(), types.clone(), &faces[..]),
        Geometry::Poly { .. } => {
            return Err(InputError::Unsupported {
                path: path.into(),
                place: Place::File,
                message: "a POLYDATA file holds surfaces, not a volume mesh; open the internal-mesh file".into(),
            })
        }
    };
    let n_cells = types.len() as u64;
    let what = format!("the mesh of {n_cells} cells and {} points", points.len());
    let kept = limits.reserve(
        path,
        Place::File,
        n_cells * POLY_BYTES_PER_CELL + 48 * points.len() as u64,
        &what,
    )?;
    let _scratch = limits.reserve(
        path,
        Place::File,
        n_cells * POLY_SCRATCH_PER_CELL,
        &format!("building {what}"),
    )?;
    let mut faces_of_cells = Vec::with_capacity(types.len());
    for (c, &t) in types.iter().enumerate() {
        let pts = conn.get(offsets[c]..offsets[c + 1]).unwrap_or(&[]);
        if let Some(&p) = pts.iter().find(|&&p| p as usize >= points.len()) {
            return Err(mesh_err(format!(
                "cell {c} refers to point {p} but the file has {} points",
                points.len()
            )));
        }
        let stream = streams.get(c).map(|s| &s[..]).unwrap_or(&[]);
        let mut f = Vec::new();
        cells::cell_faces(c, t, pts, stream, &mut f).map_err(|e| {
            let m = format!("cell {}: {}", e.cell, e.message);
            if m.contains("is not a volume cell") {
                InputError::Unsupported {
                    path: path.into(),
                    place: Place::File,
                    message: m,
                }
            } else {
                mesh_err(m)
            }
        })?;
        faces_of_cells.push(f);
    }
    // Named patches from boundary files.
    let mut named = Vec::new();
    let pf = match std::fs::read(path) {
        Ok(b) if xml::is_multiblock(&b) => resolve_multiblock(path, &b, &options.limits)?.1,
        _ => patch_files(path),
    };
    if !pf.is_empty() {
        let mut by_coord = std::collections::HashMap::with_capacity(points.len());
        for (i, p) in points.iter().enumerate() {
            by_coord.insert([p[0].to_bits(), p[1].to_bits(), p[2].to_bits()], i as u32);
        }
        for (name, file) in &pf {
            let bds = parse_file(file, &options.limits)?;
            let Geometry::Poly { points: bp, polys } = &bds.geometry else {
                warnings.push(format!("{}: not POLYDATA; ignored as a patch file", file.display()));
                continue;
            };
            let mut faces = Vec::with_capacity(polys.len());
            let mut lost = 0;
            for poly in polys {
                let f: Option<Vec<u32>> = poly
                    .iter()
                    .map(|&i| {
                        bp.get(i as usize)
                            .and_then(|p| by_coord.get(&[p[0].to_bits(), p[1].to_bits(), p[2].to_bits()]).copied())
                    })
                    .collect();
                match f {
                    Some(f) => faces.push(f),
                    None => lost += 1,
                }
            }
            if lost > 0 {
                warnings.push(format!(
                    "{}: {lost} polygons do not lie on mesh points; ignored",
                    file.display()
                ));
            }
            named.push(cells::NamedPatch {
                name: name.clone(),
                class: SurfaceClass::Wall,
                faces,
            });
        }
    }
    let (mut mesh, unclaimed) = cells::build(points, faces_of_cells, &named).map_err(mesh_err)?;
    if !named.is_empty() {
        warnings.push(format!(
            "VTK patches ({}) carry no boundary type: all are walls unless the scene sets their class",
            named.iter().map(|p| p.name.as_str()).collect::<Vec<_>>().join(", ")
        ));
        if unclaimed > 0 {
            warnings.push(format!(
                "{unclaimed} boundary faces are in no patch file; they form the wall patch 'boundary'"
            ));
        }
    }
    apply_classes(&mut mesh, &options.patch_classes)?;
    kept.keep();
    Ok((Domain::Polyhedral(mesh), Some(CellPoints { offsets, conn })))
}

/// Every array must hold one tuple per point or cell that the geometry claims. Checked before
/// the domain is built, so a header claiming a huge grid beside small arrays fails here
/// without the grid being allocated.
fn check_array_counts(ds: &DataSet, path: &Path) -> Result<(), InputError> {
    let product = |d: &[usize]| d.iter().fold(1u64, |a, &n| a.saturating_mul(n as u64));
    let (points, cells) = match &ds.geometry {
        Geometry::Image { dims, .. } | Geometry::Structured { dims, .. } => {
            (product(dims), ds.geometry.cell_count() as u64)
        }
        Geometry::Rectilinear { coords } => (
            product(&[coords[0].len(), coords[1].len(), coords[2].len()]),
            ds.geometry.cell_count() as u64,
        ),
        Geometry::Unstructured { points, types, .. } => (points.len() as u64, types.len() as u64),
        Geometry::Poly { .. } => return Ok(()),
    };
    for (list, n, what) in [(&ds.point_data, points, "points"), (&ds.cell_data, cells, "cells")] {
        if let Some(a) = list.iter().find(|a| a.tuples() as u64 != n) {
            return Err(InputError::malformed(
                path,
                Place::File,
                format!(
                    "array '{}' has {} tuples but the grid has {n} {what}: the file's grid and its data disagree",
                    a.name,
                    a.tuples()
                ),
            ));
        }
    }
    Ok(())
}

fn apply_classes(mesh: &mut PolyMesh, overrides: &[(String, SurfaceClass)]) -> Result<(), InputError> {
    for (name, class) in overrides {
        if mesh.set_patch_class(name, *class).is_err() {
            let names: Vec<&str> = mesh.patches().iter().map(|p| p.name.as_str()).collect();
            return Err(InputError::Request {
                message: format!(
                    "the scene sets the class of patch '{name}', but the VTK mesh has only: {}",
                    names.join(", ")
                ),
            });
        }
    }
    Ok(())
}

/// Charges a rectilinear domain of `dims` points per axis for the run (4 bytes per cell, 8 per
/// coordinate), before it is built.
fn charge_rect(path: &Path, dims: [usize; 3], limits: &Limits) -> Result<(), InputError> {
    let cells = dims
        .iter()
        .fold(1u64, |a, &n| a.saturating_mul(n.saturating_sub(1).max(1) as u64));
    let coords: u64 = dims.iter().map(|&n| n as u64).sum();
    let what = format!(
        "the grid of {} x {} x {} points ({cells} cells)",
        dims[0], dims[1], dims[2]
    );
    limits
        .reserve(
            path,
            Place::File,
            cells.saturating_mul(4).saturating_add(8 * coords),
            &what,
        )?
        .keep();
    Ok(())
}

fn rect_domain(path: &Path, coords: [Vec<f64>; 3]) -> Result<Domain, InputError> {
    let [x, y, z] = coords;
    let g = RectGrid::new("vtk", x, y, z).map_err(|source| InputError::Mesh {
        path: path.into(),
        source,
    })?;
    let m = MultiMesh::new(vec![g], Vec::new(), Vec::new()).map_err(|source| InputError::Mesh {
        path: path.into(),
        source,
    })?;
    Ok(Domain::Rectilinear(m))
}

struct VtkSource {
    info: SourceInfo,
    arrays: Vec<String>,
    files: Vec<PathBuf>,
    location_in_file: Location,
    n_samples: usize,
    cell_points: Option<Arc<CellPoints>>,
    limits: Limits,
}

impl VtkSource {
    fn array(&self, ds: &DataSet, path: &Path, name: &str) -> Result<Vec<f32>, InputError> {
        let list = if self.location_in_file == Location::Cell {
            &ds.cell_data
        } else {
            &ds.point_data
        };
        let a = list.iter().find(|a| a.name == name).ok_or_else(|| {
            InputError::malformed(
                path,
                Place::File,
                format!(
                    "no {} array '{name}' (the first file of the series has one); arrays here: {}",
                    self.location_in_file.name(),
                    list.iter().map(|a| a.name.as_str()).collect::<Vec<_>>().join(", ")
                ),
            )
        })?;
        if a.comps != 1 {
            return Err(InputError::malformed(
                path,
                Place::File,
                format!("array '{name}' has {} components; a scalar is needed", a.comps),
            ));
        }
        let vals: Vec<f32> = match (&self.cell_points, self.location_in_file) {
            (Some(cp), Location::Node) => {
                let n_pts = a.values.len();
                let mut out = Vec::with_capacity(cp.offsets.len().saturating_sub(1));
                for w in cp.offsets.windows(2) {
                    let ids = &cp.conn[w[0]..w[1]];
                    let mut s = 0.0;
                    for &p in ids {
                        s += *a.values.get(p as usize).ok_or_else(|| {
                            InputError::malformed(
                                path,
                                Place::File,
                                format!("array '{name}' has {n_pts} point values; too few for the mesh"),
                            )
                        })?;
                    }
                    out.push((s / ids.len().max(1) as f64) as f32);
                }
                out
            }
            _ => a.values.iter().map(|&v| v as f32).collect(),
        };
        if vals.len() != self.n_samples {
            return Err(InputError::malformed(
                path,
                Place::File,
                format!(
                    "array '{name}' has {} values but the mesh (from the first file) has {} samples",
                    vals.len(),
                    self.n_samples
                ),
            ));
        }
        if let Some(i) = vals.iter().position(|v| !v.is_finite()) {
            return Err(InputError::malformed(
                path,
                Place::File,
                format!("array '{name}': value {i} is not a finite number"),
            ));
        }
        Ok(vals)
    }
}

impl FrameReader for VtkSource {
    fn info(&self) -> &SourceInfo {
        &self.info
    }
    fn read(&self, index: usize) -> Result<SmokeFrame, InputError> {
        let path = self
            .files
            .get(index)
            .ok_or_else(|| InputError::no_frame(&self.info.label, index, self.files.len()))?;
        let ledger = self.limits.budget.reservation();
        let ds = parse_file_in(path, &self.limits, &ledger)?;
        self.limits.grow(
            &ledger,
            path,
            Place::File,
            4 * (self.arrays.len() * self.n_samples) as u64,
            &format!(
                "frame {index} ({} arrays of {} samples in single precision)",
                self.arrays.len(),
                self.n_samples
            ),
        )?;
        let arrays = self
            .arrays
            .iter()
            .map(|a| self.array(&ds, path, a))
            .collect::<Result<Vec<_>, _>>()?;
        crate::frame_from_arrays(self.info.quantity, arrays).ok_or_else(|| InputError::Request {
            message: format!("{}: too few arrays for {}", self.info.label, self.info.quantity.name()),
        })
    }
}

/// Opens a VTK file, an XML VTK file, a `.vtm`, a `.pvd` or a `.series` file.
pub fn open(path: &Path, options: &VtkOptions) -> Result<Case, InputError> {
    let list = series(path, &options.limits)?;
    let first = &list[0].1;
    let ds_charge = options.limits.budget.reservation();
    let ds = parse_file_in(first, &options.limits, &ds_charge)?;
    check_array_counts(&ds, first)?;
    let mut warnings = Vec::new();
    let (domain, cell_points) = build_domain(&ds, first, options, &mut warnings)?;
    let cell_points = cell_points.map(Arc::new);
    let polyhedral = matches!(domain, Domain::Polyhedral(_));
    let times: Vec<f64> = if list.len() == 1 {
        vec![list[0].0.or(ds.time).unwrap_or(0.0)]
    } else {
        list.iter()
            .enumerate()
            .map(|(i, (t, _))| t.unwrap_or(i as f64))
            .collect()
    };
    if times
        .windows(2)
        .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(InputError::malformed(
            path,
            Place::File,
            "the series' times must increase",
        ));
    }
    let files: Vec<PathBuf> = list.iter().map(|(_, p)| p.clone()).collect();
    let has = |list: &[Array], n: &str| list.iter().any(|a| a.name == n);
    let mut sources: Vec<Box<dyn FrameReader>> = Vec::new();
    for want in options.wanted() {
        let (arrays, required) = (want.fields.clone(), want.required);
        let loc = if arrays.iter().all(|a| has(&ds.cell_data, a)) {
            Location::Cell
        } else if arrays.iter().all(|a| has(&ds.point_data, a)) {
            Location::Node
        } else {
            if required {
                let names = |l: &[Array]| l.iter().map(|a| a.name.clone()).collect::<Vec<_>>().join(", ");
                return Err(InputError::Request {
                    message: format!(
                        "{} has no array {} (cell arrays: {}; point arrays: {})",
                        first.display(),
                        arrays.join(" and "),
                        names(&ds.cell_data),
                        names(&ds.point_data)
                    ),
                });
            }
            warnings.push(format!(
                "{} has no {}; that source is left out",
                first.display(),
                arrays.join(" and ")
            ));
            continue;
        };
        let (frame_loc, n_samples) = if loc == Location::Node && polyhedral {
            warnings.push(format!(
                "{}: {} given at points; averaged over each cell's points to cell values",
                first.display(),
                arrays.join(" and ")
            ));
            (Location::Cell, domain.cell_count())
        } else {
            let n = domain.sample_count(loc).unwrap_or(0);
            (loc, n)
        };
        let (quantity, label, units) = (want.quantity, want.label(), want.units());
        sources.push(Box::new(VtkSource {
            info: SourceInfo {
                label,
                units: units.into(),
                quantity,
                location: frame_loc,
                kind: SourceKind::Vtk,
                times: times.clone(),
                files: files.clone(),
            },
            arrays,
            files: files.clone(),
            location_in_file: loc,
            n_samples,
            cell_points: if loc == Location::Node && polyhedral {
                cell_points.clone()
            } else {
                None
            },
            limits: options.limits.clone(),
        }));
    }
    Ok(Case {
        domain,
        sources,
        warnings,
        format: "VTK".into(),
        solid_events: Vec::new(),
    })
}
