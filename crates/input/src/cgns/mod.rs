//! CGNS/HDF5 reader: the unstructured zones of the first `CGNSBase_t` (coordinates, element
//! sections of any type including `MIXED`, `NGON_n` and `NFACE_n`, boundary conditions) into
//! one [`PolyMesh`], and the cell-centred `FlowSolution_t` fields
//! into frames.
//!
//! Invariants: cells are the volume elements of each zone in element-id order, zones in name
//! order, so frame value `i` is cell `i` (the order of cell-centred solutions); nodes that
//! several zones share (same coordinates, bit for bit) are merged, so faces between zones are
//! internal. Boundary faces that a `BC_t` names (by element range or list, the face elements of
//! its zone) form a patch named after the BC (`BCWall*` stops rays, every other BC type lets
//! them leave); faces of 2-D sections no BC names form a wall patch named after the section;
//! the remaining boundary faces the wall patch `boundary`. Frames: one per cell-centred
//! solution, in the order of `ZoneIterativeData_t/FlowSolutionPointers` with the times of
//! `BaseIterativeData_t/TimeValues` when the file has them, else in name order (times
//! 0, 1, …; one solution: t = 0). A field name `n` of [`FieldOptions`] finds `n`, then `n`
//! ignoring case; the default density `rho` also finds SIDS `Density`. Only 3-D bases are read;
//! structured zones and vertex solutions are reported, not read. ADF files (CGNS's older
//! container) are recognised and refused with the conversion to use (`adf2hdf`). Units: SI as
//! the file stores them (m, kg/m³, kg/kg, 1/m), times in s.
//!
//! Memory: every array is checked against the file's size and [`Limits`] before it is read
//! (the crate's HDF5 module) and charged to the run's budget; the mesh stays charged for the run.
use crate::hdf5::{Attr, H5};
use crate::listing::{FieldEntry, Listing, ZoneEntry};
use crate::vtk::cells::{self, NamedPatch};
use crate::{Case, FieldOptions, FrameReader, InputError, Limits, Place, Reservation, SourceInfo, SourceKind};
use sightline_field::{Domain, Location, Patch, PolyMesh, SmokeFrame, Surface, SurfaceClass};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

mod elements;

use elements::{Section, NFACE, NGON};

/// Bytes kept per cell of the built mesh and used per cell while building it (as the VTK
/// reader's estimates).
const KEPT_PER_CELL: u64 = crate::vtk::POLY_BYTES_PER_CELL;
const SCRATCH_PER_CELL: u64 = 600;

/// What rays do at a boundary of CGNS `BCType_t` `t`: walls stop them, the rest let them leave.
pub fn bc_class(t: &str) -> SurfaceClass {
    if t.starts_with("BCWall") {
        SurfaceClass::Wall
    } else {
        SurfaceClass::Opening
    }
}

/// The label of a node (its `label` attribute).
fn label(h: &H5, obj: &str) -> Option<String> {
    match h.attr(obj, "label").ok()? {
        Some(Attr::Text(v)) => v
            .into_iter()
            .next()
            .map(|s| s.trim_end_matches('\0').trim().to_string()),
        _ => None,
    }
}

/// Child nodes of `obj` with the label `want`, as (name, path), by name.
fn children(h: &H5, obj: &str, want: &str) -> Result<Vec<(String, String)>, InputError> {
    let (groups, _) = h.children(obj)?;
    Ok(groups
        .into_iter()
        .map(|n| {
            let p = if obj == "/" {
                format!("/{n}")
            } else {
                format!("{obj}/{n}")
            };
            (n, p)
        })
        .filter(|(_, p)| label(h, p).as_deref() == Some(want))
        .collect())
}

/// The text data (`C1`) of a node.
fn text(h: &H5, obj: &str) -> Result<String, InputError> {
    Ok(h.read_text(&format!("{obj}/ data"), 1 << 20)?
        .join("")
        .trim_end_matches('\0')
        .trim()
        .to_string())
}

/// The file's first bytes: HDF5, or a clear error (ADF, or not CGNS).
fn check_container(path: &Path, head: &[u8]) -> Result<(), InputError> {
    if crate::hdf5::is_hdf5(head) {
        return Ok(());
    }
    let adf = head.windows(20).any(|w| w == b"ADF Database Version");
    if adf {
        return Err(InputError::Unsupported {
            path: path.to_path_buf(),
            place: Place::Offset(0),
            message: "this CGNS file is in the ADF container; sightline reads CGNS/HDF5. Convert it with \
                      `adf2hdf in.cgns out.cgns` (Debian/Ubuntu package cgns-convert), then open the result"
                .into(),
        });
    }
    Err(InputError::malformed(
        path,
        Place::Offset(0),
        "not a CGNS file (neither HDF5 nor ADF)",
    ))
}

/// A zone as read.
struct Zone {
    name: String,
    path: String,
    /// Point ids of the merged mesh, per zone node.
    point_ids: Vec<u32>,
    cells: usize,
    sections: Vec<Section>,
    /// BCs: (name, type, element ids).
    bcs: Vec<(String, String, Vec<u64>)>,
    /// Cell-centred solutions: (name, path); vertex ones listed by name.
    solutions: Vec<(String, String)>,
    vertex_solutions: Vec<String>,
    pointers: Option<Vec<String>>,
}

struct Mesh {
    points: Vec<[f64; 3]>,
    zones: Vec<Zone>,
    base: String,
    times: Option<Vec<f64>>,
    warnings: Vec<String>,
}

fn read_zones(h: &H5, limits: &Limits, ledger: &Reservation) -> Result<Mesh, InputError> {
    let bases = children(h, "/", "CGNSBase_t")?;
    let (bname, base) = bases
        .first()
        .cloned()
        .ok_or_else(|| h.bad("/", "no CGNSBase_t node: not a CGNS file"))?;
    let mut warnings = Vec::new();
    if bases.len() > 1 {
        warnings.push(format!("{} bases; only the first, '{bname}', is read", bases.len()));
    }
    let dims = h.read_i64(&format!("{base}/ data"), 2, limits, ledger)?.0;
    if dims.len() != 2 || dims[0] != 3 || dims[1] != 3 {
        return Err(InputError::Unsupported {
            path: h.path().to_path_buf(),
            place: Place::File,
            message: format!(
                "base '{bname}' has cell and physical dimensions {dims:?}: a camera view needs a 3-D case (3, 3)"
            ),
        });
    }
    let times = match children(h, &base, "BaseIterativeData_t")?.first() {
        Some((_, p)) if h.is_dataset(&format!("{p}/TimeValues/ data")) => {
            Some(h.read_f64(&format!("{p}/TimeValues/ data"), 1 << 20, limits, ledger)?.0)
        }
        _ => None,
    };
    let zone_nodes = children(h, &base, "Zone_t")?;
    if zone_nodes.is_empty() {
        return Err(h.bad(&base, "no Zone_t node"));
    }
    let mut points: Vec<[f64; 3]> = Vec::new();
    let mut by_coord: HashMap<[u64; 3], u32> = HashMap::new();
    let several = zone_nodes.len() > 1;
    let mut zones = Vec::new();
    for (zname, zp) in zone_nodes {
        let kind = match children(h, &zp, "ZoneType_t")?.first() {
            Some((_, p)) => text(h, p)?,
            None => return Err(h.bad(&zp, "no ZoneType")),
        };
        if kind != "Unstructured" {
            return Err(InputError::Unsupported {
                path: h.path().to_path_buf(),
                place: Place::File,
                message: format!("zone '{zname}' is {kind}; sightline reads unstructured CGNS zones"),
            });
        }
        let size = h.read_i64(&format!("{zp}/ data"), 9, limits, ledger)?.0;
        if size.len() < 2 || size[0] < 1 || size[1] < 1 {
            return Err(h.bad(&zp, format!("zone size {size:?} is not [vertices, cells, …]")));
        }
        let (nv, nc) = (size[0] as u64, size[1] as u64);
        for (n, what) in [(nv, "vertices"), (nc, "cells")] {
            if n > limits.max_mesh_items {
                return Err(InputError::Limit {
                    path: h.path().to_path_buf(),
                    place: Place::File,
                    message: format!("zone '{zname}' claims {n} {what}"),
                    limit: limits.max_mesh_items,
                });
            }
        }
        let grid = children(h, &zp, "GridCoordinates_t")?;
        let gp = grid
            .iter()
            .find(|(n, _)| n == "GridCoordinates")
            .or(grid.first())
            .map(|(_, p)| p.clone())
            .ok_or_else(|| h.bad(&zp, "no GridCoordinates"))?;
        let scratch = limits.budget.reservation();
        let mut xyz = Vec::new();
        for c in ["CoordinateX", "CoordinateY", "CoordinateZ"] {
            let obj = format!("{gp}/{c}/ data");
            if !h.is_dataset(&obj) {
                return Err(h.bad(&format!("{gp}/{c}"), "missing: sightline reads Cartesian coordinates"));
            }
            let (v, _) = h.read_f64(&obj, nv, limits, &scratch)?;
            if v.len() as u64 != nv {
                return Err(h.bad(&obj, format!("{} values for the zone's {nv} vertices", v.len())));
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(h.bad(&obj, format!("vertex {} has a coordinate that is not finite", i + 1)));
            }
            xyz.push(v);
        }
        limits.grow(
            ledger,
            h.path(),
            Place::File,
            nv * (24 + 4 + if several { 40 } else { 0 }),
            "the zone's vertices",
        )?;
        let mut ids = Vec::with_capacity(nv as usize);
        for ((&x, &y), &z) in xyz[0].iter().zip(&xyz[1]).zip(&xyz[2]) {
            let p = [x, y, z];
            let id = if several {
                let key = [p[0].to_bits(), p[1].to_bits(), p[2].to_bits()];
                *by_coord.entry(key).or_insert_with(|| {
                    points.push(p);
                    (points.len() - 1) as u32
                })
            } else {
                points.push(p);
                (points.len() - 1) as u32
            };
            ids.push(id);
        }
        drop(scratch);
        let mut sections = Vec::new();
        for (sname, sp) in children(h, &zp, "Elements_t")? {
            sections.push(elements::read(h, &sp, &sname, limits, ledger)?);
        }
        if sections.is_empty() {
            return Err(h.bad(&zp, "no element sections (Elements_t)"));
        }
        let mut bcs = Vec::new();
        for (_, zbc) in children(h, &zp, "ZoneBC_t")? {
            for (bname, bp) in children(h, &zbc, "BC_t")? {
                let btype = text(h, &bp).unwrap_or_else(|_| "BCTypeNull".into());
                let loc = match children(h, &bp, "GridLocation_t")?.first() {
                    Some((_, p)) => text(h, p)?,
                    None => "Vertex".into(),
                };
                let mut list = None;
                for (key, range) in [
                    ("PointRange", true),
                    ("ElementRange", true),
                    ("PointList", false),
                    ("ElementList", false),
                ] {
                    let obj = format!("{bp}/{key}/ data");
                    if h.is_dataset(&obj) {
                        let v = h.read_i64(&obj, limits.max_mesh_items, limits, ledger)?.0;
                        if v.iter().any(|&x| x < 1) {
                            return Err(h.bad(&obj, "element ids must be ≥ 1"));
                        }
                        let v: Vec<u64> = v.into_iter().map(|x| x as u64).collect();
                        list = Some(if range {
                            if v.len() != 2 || v[1] < v[0] || v[1] - v[0] >= limits.max_mesh_items {
                                return Err(h.bad(&obj, format!("range {v:?} is not start .. end")));
                            }
                            (v[0]..=v[1]).collect()
                        } else {
                            v
                        });
                        break;
                    }
                }
                match (list, loc.as_str()) {
                    (Some(ids), "FaceCenter" | "CellCenter") => bcs.push((bname, btype, ids)),
                    (Some(ids), _) if key_is_element(h, &bp) => bcs.push((bname, btype, ids)),
                    _ => warnings.push(format!(
                        "zone '{zname}': BC '{bname}' ({btype}) is given at {loc}; only BCs on face elements name patches"
                    )),
                }
            }
        }
        let mut solutions = Vec::new();
        let mut vertex_solutions = Vec::new();
        for (sname, sp) in children(h, &zp, "FlowSolution_t")? {
            let loc = match children(h, &sp, "GridLocation_t")?.first() {
                Some((_, p)) => text(h, p)?,
                None => "Vertex".into(),
            };
            if !children(h, &sp, "Rind_t")?.is_empty() {
                return Err(InputError::Unsupported {
                    path: h.path().to_path_buf(),
                    place: Place::File,
                    message: format!("solution '{sname}' of zone '{zname}' has rind cells"),
                });
            }
            if loc == "CellCenter" {
                solutions.push((sname, sp));
            } else {
                vertex_solutions.push(sname);
            }
        }
        let pointers = match children(h, &zp, "ZoneIterativeData_t")?.first() {
            Some((_, p)) if h.is_dataset(&format!("{p}/FlowSolutionPointers/ data")) => {
                let shape = h.shape(&format!("{p}/FlowSolutionPointers/ data"))?;
                let raw = h
                    .read_text(&format!("{p}/FlowSolutionPointers/ data"), 1 << 20)?
                    .join("");
                let width = shape.last().copied().unwrap_or(32).max(1) as usize;
                Some(
                    raw.as_bytes()
                        .chunks(width)
                        .map(|c| String::from_utf8_lossy(c).trim_end_matches('\0').trim().to_string())
                        .filter(|s| !s.is_empty())
                        .collect(),
                )
            }
            _ => None,
        };
        zones.push(Zone {
            name: zname,
            path: zp,
            point_ids: ids,
            cells: nc as usize,
            sections,
            bcs,
            solutions,
            vertex_solutions,
            pointers,
        });
    }
    Ok(Mesh {
        points,
        zones,
        base: bname,
        times,
        warnings,
    })
}

/// A BC given with `ElementRange`/`ElementList` names elements whatever its location.
fn key_is_element(h: &H5, bp: &str) -> bool {
    h.is_dataset(&format!("{bp}/ElementRange/ data")) || h.is_dataset(&format!("{bp}/ElementList/ data"))
}

/// Finds element `id` among a zone's sections: (section, index within it).
fn find(sections: &[Section], id: u64) -> Option<(usize, usize)> {
    sections
        .iter()
        .enumerate()
        .find_map(|(s, sec)| (id >= sec.range.0 && id <= sec.range.1).then(|| (s, (id - sec.range.0) as usize)))
}

/// The zone-local node ids (0-based) of a face element, checked.
fn face_points(h: &H5, z: &Zone, s: usize, k: usize) -> Result<Vec<u32>, InputError> {
    let sec = &z.sections[s];
    let t = sec.type_of(k);
    let stored = sec.element(k);
    let corners = if t == NGON {
        stored.len()
    } else {
        match elements::fixed(t) {
            Some((_, c, 2, _)) => c,
            _ => {
                return Err(h.bad(
                    &z.path,
                    format!(
                        "element {} of section '{}' is not a face",
                        sec.range.0 + k as u64,
                        sec.name
                    ),
                ))
            }
        }
    };
    if corners < 3 || stored.len() < corners {
        return Err(h.bad(
            &z.path,
            format!("face element {} has {} nodes", sec.range.0 + k as u64, stored.len()),
        ));
    }
    stored[..corners]
        .iter()
        .map(|&p| {
            if p < 1 || p as usize > z.point_ids.len() {
                Err(h.bad(
                    &z.path,
                    format!(
                        "section '{}' element {} refers to vertex {p}; the zone has {}",
                        sec.name,
                        sec.range.0 + k as u64,
                        z.point_ids.len()
                    ),
                ))
            } else {
                Ok(z.point_ids[(p - 1) as usize])
            }
        })
        .collect()
}

/// The faces of every volume cell of every zone, in cell order, and the named boundary
/// patches (with their BC types).
#[allow(clippy::type_complexity)]
fn cell_faces(h: &H5, m: &Mesh) -> Result<(Vec<Vec<Vec<u32>>>, Vec<NamedPatch>, Vec<String>), InputError> {
    let mut out = Vec::new();
    let mut named: Vec<NamedPatch> = Vec::new();
    let mut kinds = Vec::new();
    for z in &m.zones {
        let first = out.len();
        // Volume elements in element-id order.
        let mut order: Vec<usize> = (0..z.sections.len()).collect();
        order.sort_by_key(|&s| z.sections[s].range.0);
        for s in order {
            let sec = &z.sections[s];
            for k in 0..sec.len() {
                let t = sec.type_of(k);
                let id = sec.range.0 + k as u64;
                let err = |m: String| h.bad(&z.path, format!("section '{}' element {id}: {m}", sec.name));
                if t == NFACE {
                    let mut faces = Vec::new();
                    for &f in sec.element(k) {
                        let (fs, fk) = find(&z.sections, f.unsigned_abs())
                            .filter(|&(fs, _)| z.sections[fs].kind == NGON)
                            .ok_or_else(|| err(format!("face {f} is not an NGON_n element")))?;
                        faces.push(face_points(h, z, fs, fk)?);
                    }
                    if faces.len() < 4 {
                        return Err(err(format!("a polyhedron of {} faces", faces.len())));
                    }
                    out.push(faces);
                    continue;
                }
                let Some((_, corners, 3, vtk)) = elements::fixed(t) else {
                    continue;
                };
                let stored = sec.element(k);
                let mut pts = Vec::with_capacity(corners);
                for &p in &stored[..corners] {
                    if p < 1 || p as usize > z.point_ids.len() {
                        return Err(err(format!("refers to vertex {p}; the zone has {}", z.point_ids.len())));
                    }
                    pts.push(z.point_ids[(p - 1) as usize] as u64);
                }
                let mut f = Vec::new();
                cells::cell_faces(id as usize, vtk, &pts, &[], &mut f).map_err(|e| err(e.message))?;
                out.push(f);
            }
        }
        if out.len() - first != z.cells {
            return Err(h.bad(
                &z.path,
                format!(
                    "zone '{}' has {} volume elements but its size says {} cells",
                    z.name,
                    out.len() - first,
                    z.cells
                ),
            ));
        }
        // Patches: BCs on face elements, then 2-D sections no BC named.
        let mut claimed = vec![false; z.sections.len()];
        for (bname, btype, ids) in &z.bcs {
            let mut faces = Vec::with_capacity(ids.len());
            for &id in ids {
                let (s, k) = find(&z.sections, id).ok_or_else(|| {
                    h.bad(
                        &z.path,
                        format!("BC '{bname}' names element {id}, which no section holds"),
                    )
                })?;
                faces.push(face_points(h, z, s, k)?);
                claimed[s] = true;
            }
            let name = if m.zones.len() > 1 {
                format!("{}/{bname}", z.name)
            } else {
                bname.clone()
            };
            named.push(NamedPatch {
                name,
                class: bc_class(btype),
                faces,
            });
            kinds.push(btype.clone());
        }
        for (s, sec) in z.sections.iter().enumerate() {
            if claimed[s] || sec.kind == NGON || sec.kind == NFACE {
                continue;
            }
            let two_d: Vec<usize> = (0..sec.len())
                .filter(|&k| matches!(elements::fixed(sec.type_of(k)), Some((_, _, 2, _))))
                .collect();
            if two_d.is_empty() {
                continue;
            }
            let faces = two_d
                .into_iter()
                .map(|k| face_points(h, z, s, k))
                .collect::<Result<Vec<_>, _>>()?;
            let name = if m.zones.len() > 1 {
                format!("{}/{}", z.name, sec.name)
            } else {
                sec.name.clone()
            };
            named.push(NamedPatch {
                name,
                class: SurfaceClass::Wall,
                faces,
            });
            kinds.push("section".into());
        }
    }
    Ok((out, named, kinds))
}

/// The mesh rebuilt with the patch kinds given (cells::build names every patch `vtk`).
fn with_kinds(mesh: PolyMesh, kinds: &[String]) -> Result<PolyMesh, sightline_field::FieldError> {
    let n = mesh.face_count();
    let mut offsets = Vec::with_capacity(n + 1);
    offsets.push(0u32);
    let mut fpts = Vec::new();
    for f in 0..n {
        fpts.extend_from_slice(mesh.face(f));
        offsets.push(fpts.len() as u32);
    }
    let patches: Vec<Patch> = mesh
        .patches()
        .iter()
        .enumerate()
        .map(|(i, p)| Patch {
            kind: kinds.get(i).cloned().unwrap_or_else(|| "unnamed".into()),
            ..p.clone()
        })
        .collect();
    let surfaces: Vec<Surface> = mesh.surfaces().to_vec();
    PolyMesh::new(
        mesh.points().to_vec(),
        offsets,
        fpts,
        mesh.owner().to_vec(),
        mesh.neighbour().to_vec(),
        patches,
        surfaces,
    )
}

/// The frames: per frame, the solution node of each zone, and the times.
#[allow(clippy::type_complexity)]
fn frames(h: &H5, m: &Mesh, warnings: &mut Vec<String>) -> Result<(Vec<Vec<String>>, Vec<f64>), InputError> {
    let first = &m.zones[0];
    let names: Vec<String> = match &first.pointers {
        Some(p) if !p.is_empty() => p.clone(),
        _ => first.solutions.iter().map(|(n, _)| n.clone()).collect(),
    };
    let mut out = Vec::new();
    for n in &names {
        let mut per_zone = Vec::new();
        for z in &m.zones {
            let want = match &z.pointers {
                Some(p) => p.get(out.len()).cloned().unwrap_or_else(|| n.clone()),
                None => n.clone(),
            };
            match z.solutions.iter().find(|(s, _)| *s == want) {
                Some((_, p)) => per_zone.push(p.clone()),
                None => {
                    return Err(h.bad(
                        &z.path,
                        format!(
                            "zone '{}' has no cell-centred solution '{want}' (zone '{}' has)",
                            z.name, first.name
                        ),
                    ))
                }
            }
        }
        out.push(per_zone);
    }
    let times = match &m.times {
        Some(t) if t.len() == out.len() && t.windows(2).all(|w| w[1] > w[0]) && t.iter().all(|x| x.is_finite()) => {
            t.clone()
        }
        Some(t) => {
            if out.len() > 1 {
                warnings.push(format!(
                    "TimeValues holds {} times for {} solutions; frames are numbered 0, 1, …",
                    t.len(),
                    out.len()
                ));
            }
            (0..out.len()).map(|i| i as f64).collect()
        }
        None => (0..out.len()).map(|i| i as f64).collect(),
    };
    Ok((out, times))
}

/// The data arrays of a solution node (its `DataArray_t` children), by name.
fn arrays(h: &H5, sol: &str) -> Result<Vec<String>, InputError> {
    Ok(children(h, sol, "DataArray_t")?.into_iter().map(|(n, _)| n).collect())
}

/// The dataset name a requested field name finds among a solution's arrays.
pub fn resolve(want: &str, available: &[String]) -> Option<String> {
    if let Some(a) = available.iter().find(|a| a.as_str() == want) {
        return Some(a.clone());
    }
    if let Some(a) = available.iter().find(|a| a.eq_ignore_ascii_case(want)) {
        return Some(a.clone());
    }
    (want == "rho")
        .then(|| available.iter().find(|a| a.as_str() == "Density").cloned())
        .flatten()
}

struct CgnsSource {
    info: SourceInfo,
    path: PathBuf,
    /// Per frame, per zone: the solution node.
    frames: Vec<Vec<String>>,
    cells: Vec<usize>,
    fields: Vec<String>,
    limits: Limits,
}

fn read_array(
    h: &H5,
    sol: &str,
    name: &str,
    cells: usize,
    limits: &Limits,
    ledger: &Reservation,
) -> Result<Vec<f64>, InputError> {
    let obj = format!("{sol}/{name}/ data");
    let (v, _) = h.read_f64(&obj, cells as u64, limits, ledger)?;
    if v.len() != cells {
        return Err(h.bad(&obj, format!("{} values for the zone's {cells} cells", v.len())));
    }
    Ok(v)
}

impl FrameReader for CgnsSource {
    fn info(&self) -> &SourceInfo {
        &self.info
    }

    fn read(&self, index: usize) -> Result<SmokeFrame, InputError> {
        let sols = self
            .frames
            .get(index)
            .ok_or_else(|| InputError::no_frame(&self.info.label, index, self.frames.len()))?;
        let h = H5::open(&self.path)?;
        let ledger = self.limits.budget.reservation();
        let total: usize = self.cells.iter().sum();
        let mut out = Vec::new();
        for name in &self.fields {
            self.limits.grow(
                &ledger,
                &self.path,
                Place::File,
                4 * total as u64,
                &format!("field {name}"),
            )?;
            let mut v = Vec::with_capacity(total);
            for (sol, &n) in sols.iter().zip(&self.cells) {
                let a = read_array(&h, sol, name, n, &self.limits, &self.limits.budget.reservation())?;
                for (i, &x) in a.iter().enumerate() {
                    let y = x as f32;
                    if !y.is_finite() {
                        return Err(h.bad(
                            &format!("{sol}/{name}"),
                            format!(
                                "cell {} has value {x}, which is not a finite single-precision number",
                                i + 1
                            ),
                        ));
                    }
                    v.push(y);
                }
            }
            out.push(v);
        }
        crate::frame_from_arrays(self.info.quantity, out).ok_or_else(|| InputError::Request {
            message: format!("{}: too few fields for {}", self.info.label, self.info.quantity.name()),
        })
    }
}

fn read_h5(h: &H5, path: &Path, options: &FieldOptions, inspecting: bool) -> Result<(Case, Listing), InputError> {
    let limits = &options.limits;
    let ledger = limits.budget.reservation();
    let m = read_zones(h, limits, &ledger)?;
    let mut warnings = m.warnings.clone();
    let n_cells: u64 = m.zones.iter().map(|z| z.cells as u64).sum();
    let what = format!("the mesh of {n_cells} cells");
    let kept = limits.reserve(path, Place::File, n_cells.saturating_mul(KEPT_PER_CELL), &what)?;
    let scratch = limits.reserve(
        path,
        Place::File,
        n_cells.saturating_mul(SCRATCH_PER_CELL),
        &format!("building {what}"),
    )?;
    let (faces, named, kinds) = cell_faces(h, &m)?;
    let (mesh, unclaimed) =
        cells::build(m.points.clone(), faces, &named).map_err(|e| h.bad(&format!("/{}", m.base), e))?;
    let mut all_kinds = kinds.clone();
    if unclaimed > 0 {
        all_kinds.push("unnamed".into());
        warnings.push(format!(
            "{unclaimed} boundary faces are in no BC or face section; they form the wall patch 'boundary'"
        ));
    }
    let mut mesh = with_kinds(mesh, &all_kinds).map_err(|source| InputError::Mesh {
        path: path.to_path_buf(),
        source,
    })?;
    drop(scratch);
    for (name, class) in &options.patch_classes {
        if mesh.set_patch_class(name, *class).is_err() {
            let names: Vec<&str> = mesh.patches().iter().map(|p| p.name.as_str()).collect();
            return Err(InputError::Request {
                message: format!(
                    "the scene sets the class of patch '{name}', but {} has only: {}",
                    path.display(),
                    names.join(", ")
                ),
            });
        }
    }
    let (frames, times) = frames(h, &m, &mut warnings)?;
    for z in &m.zones {
        if !z.vertex_solutions.is_empty() {
            warnings.push(format!(
                "zone '{}': solution(s) {} are at vertices; only cell-centred solutions are read",
                z.name,
                z.vertex_solutions.join(", ")
            ));
        }
    }
    // Fields common to every zone's first frame.
    let available: Vec<String> = match frames.first() {
        Some(f) => {
            let mut a = arrays(h, &f[0])?;
            for sol in &f[1..] {
                let b = arrays(h, sol)?;
                a.retain(|n| b.contains(n));
            }
            a
        }
        None => Vec::new(),
    };
    let cells: Vec<usize> = m.zones.iter().map(|z| z.cells).collect();
    let mut listing_fields = Vec::new();
    if inspecting {
        for name in &available {
            let mut all = Vec::new();
            for f in &frames {
                for (sol, &n) in f.iter().zip(&cells) {
                    let l = limits.budget.reservation();
                    all.extend(read_array(h, sol, name, n, limits, &l)?);
                }
            }
            listing_fields.push(FieldEntry::of(name, "cell", 1, &all));
        }
    }
    let mut sources: Vec<Box<dyn FrameReader>> = Vec::new();
    for want in options.wanted() {
        let found: Option<Vec<String>> = want.fields.iter().map(|f| resolve(f, &available)).collect();
        let Some(found) = found else {
            let msg = format!(
                "{}: no cell-centred solution array {} (arrays: {})",
                path.display(),
                want.fields.join(" and "),
                if available.is_empty() {
                    "none".into()
                } else {
                    available.join(", ")
                }
            );
            if want.required && !inspecting {
                return Err(InputError::Request {
                    message: format!("{msg}; name the fields in the scene's [data] section"),
                });
            }
            warnings.push(format!("{msg}; that source is left out"));
            continue;
        };
        sources.push(Box::new(CgnsSource {
            info: SourceInfo {
                label: found.join("*"),
                units: want.units().into(),
                quantity: want.quantity,
                location: Location::Cell,
                kind: SourceKind::Cgns,
                times: times.clone(),
                files: vec![path.to_path_buf()],
            },
            path: path.to_path_buf(),
            frames: frames.clone(),
            cells: cells.clone(),
            fields: found,
            limits: limits.clone(),
        }));
    }
    let mut zones = Vec::new();
    for z in &m.zones {
        zones.push(ZoneEntry {
            name: z.name.clone(),
            holds: "cells",
            kind: "Unstructured".into(),
            count: z.cells as u64,
        });
        for s in &z.sections {
            zones.push(ZoneEntry {
                name: format!("{}/{}", z.name, s.name),
                holds: "elements",
                kind: elements::type_name(s.kind),
                count: s.len() as u64,
            });
        }
    }
    listing_fields.sort_by(|a, b| a.name.cmp(&b.name));
    kept.keep();
    ledger.keep();
    Ok((
        Case {
            domain: Domain::Polyhedral(mesh),
            sources,
            warnings,
            format: "CGNS/HDF5".into(),
            solid_events: Vec::new(),
        },
        Listing {
            dimension: 3,
            zones,
            fields: listing_fields,
            times_s: times,
        },
    ))
}

fn open_file(path: &Path) -> Result<H5, InputError> {
    let mut head = [0u8; 64];
    let n = {
        use std::io::Read;
        let mut f = std::fs::File::open(path).map_err(|e| InputError::io(path, e))?;
        f.read(&mut head).map_err(|e| InputError::io(path, e))?
    };
    check_container(path, &head[..n])?;
    H5::open(path)
}

/// Opens a CGNS/HDF5 file for rendering.
pub fn open(path: &Path, options: &FieldOptions) -> Result<Case, InputError> {
    let h = open_file(path)?;
    read_h5(&h, path, options, false).map(|c| c.0)
}

/// Opens a CGNS/HDF5 file for inspection: the case (smoke sources that are missing left out
/// with a warning) and the listing of its zones, sections and cell-centred fields with ranges.
pub fn inspect(path: &Path, options: &FieldOptions) -> Result<(Case, Listing), InputError> {
    let h = open_file(path)?;
    read_h5(&h, path, options, true)
}

/// Reads a CGNS file from bytes (`path` names it in messages): mesh, listing and every field;
/// returns the cell count. Entry point for tests and fuzzing.
pub fn parse_bytes(path: &Path, bytes: Vec<u8>, limits: &Limits) -> Result<usize, InputError> {
    check_container(path, &bytes[..bytes.len().min(64)])?;
    let h = H5::from_bytes(path, bytes)?;
    let options = FieldOptions {
        limits: limits.clone(),
        ..FieldOptions::default()
    };
    let (case, _) = read_h5(&h, path, &options, true)?;
    Ok(case.domain.cell_count())
}
