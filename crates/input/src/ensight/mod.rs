//! EnSight Gold reader (`.case`, Fluent's `.encas`): the case file, its geometry and scalar
//! variable files, ASCII or C Binary, static or transient (time sets, `*` wildcards, file sets
//! of `BEGIN TIME STEP` blocks, `change_coords_only`), into a [`Case`].
//!
//! Role and invariants:
//! * The mesh is the geometry of the first step. Its 3-D elements (tetra4, pyramid5, penta6,
//!   hexa8, nfaced; quadratic ones by their corners) and 3-D structured blocks (curvilinear,
//!   rectilinear, uniform; blanked and ghost cells left out) become the cells of one
//!   [`PolyMesh`](sightline_field::PolyMesh), in file order: part by part, block by block.
//!   Nodes of all parts are merged by their exact coordinates, so parts that share a face are joined (coincident but
//!   distinct nodes, as on a zero-thickness baffle, are merged too). One case whose only part
//!   is a rectilinear or uniform block without blanking becomes a [`RectGrid`] instead, with
//!   node data kept at the nodes.
//! * 2-D elements (tria3, quad4, nsided; tria6/quad8 by their corners) and 2-D structured
//!   blocks are boundary faces: each part's faces form one patch (and surface) named after the
//!   part's description line, class wall unless [`FieldOptions::patch_classes`] says otherwise
//!   (EnSight carries no boundary type). Boundary faces of the volume that no part covers form
//!   the wall patch `boundary`; faces of a part that are not on the volume's boundary are
//!   ignored (with a warning). Points, bars and ghost elements are ignored.
//! * Fields are `scalar per element` (cell values, in cell order) and `scalar per node`
//!   variables (node values; averaged over each cell's nodes on a polyhedral mesh, with a
//!   warning), found by name as [`FieldOptions::wanted`] says. A transient geometry must stay
//!   the same: each frame checks its step's geometry (coordinates only under
//!   `change_coords_only`) against the first and refuses a moving mesh.
//! * Units: as written (coordinates in m, ρ in kg/m³, Y in kg/kg, times in s); values are
//!   single precision in the files and stay so.
//!
//! Memory: a file's bytes, every array a file claims (after checking it against the bytes left
//! and the limits) and the domain are charged to the run's budget before they are allocated;
//! the domain and the cell-to-node table stay charged for the run, a frame's files and arrays
//! while it is read. A single-file series is read whole for each of its steps.
use crate::listing::{FieldEntry, Listing, ZoneEntry};
use crate::vtk::cells::{self, NamedPatch};
use crate::{Case, FieldOptions, FrameReader, InputError, Limits, Place, Reservation, SourceInfo, SourceKind};
use casefile::{CaseFile, StepFile, Variable};
use geo::{Body, Geometry, Part, Shape};
use serde::Serialize;
use sightline_field::{Domain, Location, MultiMesh, RectGrid, SmokeFrame, SurfaceClass};
use std::collections::{HashMap, HashSet};
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use var::{PartShape, VarPart};

pub mod casefile;
mod geo;
mod stream;
mod var;

/// Estimated bytes per cell of a polyhedral mesh built from EnSight elements, kept (faces,
/// owners, neighbours, cell faces, centres, volumes), as for VTK cells.
pub const POLY_BYTES_PER_CELL: u64 = crate::vtk::POLY_BYTES_PER_CELL;
const POLY_SCRATCH_PER_CELL: u64 = 600;
/// Largest case file read (bytes): case files are a few kilobytes.
const MAX_CASE_BYTES: u64 = 16 << 20;

/// A file's bytes, charged to the budget; a missing file names the case file line naming it.
fn read_bytes(
    path: &Path,
    named_by: &Path,
    line: usize,
    limits: &Limits,
) -> Result<(Vec<u8>, Reservation), InputError> {
    let meta = match std::fs::metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(InputError::Missing {
                path: path.into(),
                named_by: named_by.into(),
                place: Place::Line(line),
                hint: "the case file names a file that is not there; restore it or fix the case file (wildcards '*' stand for the step's file number)".into(),
            })
        }
        Err(e) => return Err(InputError::io(path, e)),
    };
    crate::budget::read_file_charged(path, meta.len(), limits)
}

fn load_case(path: &Path, limits: &Limits) -> Result<CaseFile, InputError> {
    let meta = std::fs::metadata(path).map_err(|e| InputError::io(path, e))?;
    if meta.len() > MAX_CASE_BYTES {
        return Err(InputError::Limit {
            path: path.into(),
            place: Place::File,
            message: format!("the case file has {} bytes", meta.len()),
            limit: MAX_CASE_BYTES,
        });
    }
    let _charge = limits.reserve(path, Place::File, meta.len(), "reading the case file")?;
    let bytes = std::fs::read(path).map_err(|e| InputError::io(path, e))?;
    parse_case_bytes(path, &bytes, limits)
}

/// Parses a case file's bytes; entry point for tests and fuzzing (`path` in messages, and the
/// folder the file names resolve in).
pub fn parse_case_bytes(path: &Path, bytes: &[u8], limits: &Limits) -> Result<CaseFile, InputError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&c| c == b'\n').count();
        InputError::malformed(
            path,
            Place::Line(line),
            "not text (invalid UTF-8): not an EnSight case file",
        )
    })?;
    casefile::parse(path, text, limits)
}

/// Parses one geometry file from bytes (ASCII, or C Binary by its first line; a single-file
/// series is parsed step by step) and returns its parts' node and element counts; entry point
/// for tests and fuzzing. Arrays are charged to the budget of `limits` while parsing only.
pub fn parse_geometry_bytes(path: &Path, bytes: &[u8], limits: &Limits) -> Result<Vec<PartSummary>, InputError> {
    let ledger = limits.budget.reservation();
    let binary = stream::is_binary(path, bytes)?;
    let blocks = stream::time_step_blocks(path, bytes, binary)?;
    let geos = if blocks.is_empty() {
        let mut cur = stream::Cursor::new(path, bytes, (0, 0), binary, limits, &ledger);
        vec![geo::parse(&mut cur, binary, false)?]
    } else {
        let mut v = Vec::new();
        for b in &blocks {
            let mut cur = stream::Cursor::new(
                path,
                &bytes[b.start..b.end],
                (b.start, b.lines_before),
                binary,
                limits,
                &ledger,
            );
            v.push(geo::parse(&mut cur, false, false)?);
        }
        v
    };
    Ok(geos.iter().flat_map(|g| g.parts.iter().map(PartSummary::of)).collect())
}

/// Parses a variable file from bytes against the geometry `geometry` (bytes of a geometry file,
/// whose encoding the variable file shares), per node or per element, one component; returns
/// the number of values read. Entry point for tests and fuzzing.
pub fn parse_variable_bytes(
    path: &Path,
    geometry: &[u8],
    variable: &[u8],
    per_node: bool,
    limits: &Limits,
) -> Result<usize, InputError> {
    let ledger = limits.budget.reservation();
    let binary = stream::is_binary(path, geometry)?;
    let mut cur = stream::Cursor::new(path, geometry, (0, 0), binary, limits, &ledger);
    let g = geo::parse(&mut cur, binary, false)?;
    let shapes = var::shapes(&g);
    let mut cur = stream::Cursor::new(path, variable, (0, 0), binary, limits, &ledger);
    let parts = var::parse(&mut cur, &shapes, per_node, 1)?;
    Ok(parts.iter().flat_map(|p| p.pieces.iter()).map(|p| p.values.len()).sum())
}

/// One part as `inspect` lists it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PartSummary {
    /// Part number.
    pub number: i64,
    /// Description line.
    pub name: String,
    /// `volume` (has 3-D cells), `boundary` (2-D elements only) or `other` (points, bars).
    pub role: &'static str,
    /// Nodes.
    pub nodes: usize,
    /// (element type, count) per block (`block` for a structured part).
    pub elements: Vec<(String, usize)>,
    /// Nodes per axis of a structured part.
    pub structured: Option<[usize; 3]>,
}

impl PartSummary {
    fn of(p: &Part) -> PartSummary {
        PartSummary {
            number: p.number,
            name: p.name.clone(),
            role: role(p),
            nodes: p.node_count(),
            elements: p.element_counts(),
            structured: match &p.body {
                Body::Block(s) => Some(s.dims),
                Body::Elements(_) => None,
            },
        }
    }
}

fn role(p: &Part) -> &'static str {
    match &p.body {
        Body::Block(s) => match s.rank() {
            3 => "volume",
            2 => "boundary",
            _ => "other",
        },
        Body::Elements(b) => {
            let live = || b.iter().filter(|b| !b.ghost && b.count > 0);
            if live().any(|b| b.ty.shape == Shape::Volume) {
                "volume"
            } else if live().any(|b| b.ty.shape == Shape::Surface) {
                "boundary"
            } else {
                "other"
            }
        }
    }
}

/// The value range of a scalar variable on one part.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PartRange {
    /// Part number.
    pub part: i64,
    /// Values (defined ones).
    pub count: usize,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

/// One variable as `inspect` lists it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VariableSummary {
    /// Its name.
    pub name: String,
    /// `scalar per element`, `vector per node`, …
    pub kind: String,
    /// Usable as a field (a scalar per node or per element).
    pub field: bool,
    /// Its times (s), empty for a static variable.
    pub times_s: Vec<f64>,
    /// Components (1 scalar, 3 vector, 6 or 9 tensor; 0 for what is not read).
    pub components: usize,
    /// Per part: the range at the inspected step, over all components.
    pub ranges: Vec<PartRange>,
    /// Why its file could not be read, if it could not.
    pub error: Option<String>,
}

/// What an EnSight case holds at one step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inspection {
    /// `EnSight Gold (ASCII)` or `EnSight Gold (C Binary)`.
    pub format: String,
    /// The step inspected (of each time set; the last where a set has fewer).
    pub step: usize,
    /// The geometry's times (s), empty when static.
    pub geometry_times_s: Vec<f64>,
    /// Whether later geometry steps change coordinates only.
    pub change_coords_only: bool,
    /// Parts of the geometry at that step.
    pub parts: Vec<PartSummary>,
    /// Volume cells (3-D elements and structured cells, ghosts and blanked ones left out).
    pub volume_cells: usize,
    /// Bounding box of all nodes (m).
    pub bounds_m: [[f64; 3]; 2],
    /// Variables.
    pub variables: Vec<VariableSummary>,
    /// Entries of the case file that are not used.
    pub ignored: Vec<String>,
}

impl std::fmt::Display for Inspection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{}: {} parts, {} volume cells",
            self.format,
            self.parts.len(),
            self.volume_cells
        )?;
        if !self.geometry_times_s.is_empty() {
            writeln!(
                f,
                "geometry: {} steps{}",
                self.geometry_times_s.len(),
                if self.change_coords_only {
                    " (coordinates change only)"
                } else {
                    ""
                }
            )?;
        }
        for p in &self.parts {
            let el: Vec<String> = p.elements.iter().map(|(t, n)| format!("{n} {t}")).collect();
            writeln!(
                f,
                "  part {} '{}' ({}): {} nodes, {}",
                p.number,
                p.name,
                p.role,
                p.nodes,
                el.join(", ")
            )?;
        }
        for v in &self.variables {
            let span = match (v.times_s.first(), v.times_s.last()) {
                (Some(a), Some(b)) => format!("{} steps, {a} .. {b} s", v.times_s.len()),
                _ => "static".into(),
            };
            let range = v.ranges.iter().fold(None, |acc: Option<(f64, f64)>, r| {
                Some(acc.map_or((r.min, r.max), |(a, b)| (a.min(r.min), b.max(r.max))))
            });
            let range = range.map_or(String::new(), |(a, b)| {
                format!(", range {a:e} .. {b:e} at step {}", self.step)
            });
            let err = v
                .error
                .as_ref()
                .map_or(String::new(), |e| format!(" (unreadable: {e})"));
            writeln!(f, "  variable '{}' ({}): {span}{range}{err}", v.name, v.kind)?;
        }
        Ok(())
    }
}

/// Describes the case at its first step: parts, variables with their ranges, times.
pub fn inspect(path: &Path, limits: &Limits) -> Result<Inspection, InputError> {
    inspect_at(path, 0, limits)
}

/// [`inspect`] at step `step` of each time set (the last step where a set has fewer).
pub fn inspect_at(path: &Path, step: usize, limits: &Limits) -> Result<Inspection, InputError> {
    let case = load_case(path, limits)?;
    let (geo_steps, geo_times) = case.steps(&case.geometry)?;
    let gstep = geo_steps
        .get(step.min(geo_steps.len().saturating_sub(1)))
        .ok_or_else(|| {
            InputError::malformed(
                &case.path,
                Place::Line(case.geometry.line),
                "the geometry's time set has no steps",
            )
        })?;
    let ledger = limits.budget.reservation();
    let (geo, binary) = read_geometry(&case, gstep, gstep != &geo_steps[0], limits, &ledger)?;
    let geo = if case.change_coords_only && gstep != &geo_steps[0] {
        // Coordinates from this step on the connectivity of the first.
        let (first, _) = read_geometry(&case, &geo_steps[0], false, limits, &ledger)?;
        with_coords_of(first, &geo)
    } else {
        geo
    };
    let shapes = var::shapes(&geo);
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &geo.parts {
        for i in 0..p.node_count() {
            let q = p.point(i);
            for k in 0..3 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        }
    }
    let volume_cells = geo.parts.iter().map(volume_cell_count).sum();
    let mut variables = Vec::new();
    for v in &case.variables {
        let mut s = VariableSummary {
            name: v.name.clone(),
            kind: v.kind.clone(),
            field: v.is_scalar_field(),
            times_s: Vec::new(),
            components: 0,
            ranges: Vec::new(),
            error: None,
        };
        if let Some(spec) = &v.file {
            match case.steps(spec) {
                Ok((files, times)) => {
                    s.times_s = times.unwrap_or_default();
                    if let (Some(comps), Some(f)) =
                        (components(&v.kind), files.get(step.min(files.len().saturating_sub(1))))
                    {
                        s.components = comps;
                        let per_node = v.kind.ends_with("per node");
                        match read_variable(&case, spec.line, f, binary, &shapes, (per_node, comps), limits, &ledger) {
                            Ok(parts) => s.ranges = ranges(&parts),
                            Err(e) => s.error = Some(e.to_string()),
                        }
                    }
                }
                Err(e) => s.error = Some(e.to_string()),
            }
        }
        variables.push(s);
    }
    Ok(Inspection {
        format: format!("EnSight Gold ({})", if binary { "C Binary" } else { "ASCII" }),
        step,
        geometry_times_s: geo_times.unwrap_or_default(),
        change_coords_only: case.change_coords_only,
        parts: geo.parts.iter().map(PartSummary::of).collect(),
        volume_cells,
        bounds_m: [lo, hi],
        variables,
        ignored: case.ignored.clone(),
    })
}

fn ranges(parts: &[VarPart]) -> Vec<PartRange> {
    parts
        .iter()
        .filter_map(|p| {
            let vals = p
                .pieces
                .iter()
                .flat_map(|pc| pc.values.iter().filter(move |&&v| Some(v) != pc.undef));
            let (mut n, mut lo, mut hi) = (0, f64::INFINITY, f64::NEG_INFINITY);
            for &v in vals {
                n += 1;
                lo = lo.min(v as f64);
                hi = hi.max(v as f64);
            }
            (n > 0).then_some(PartRange {
                part: p.number,
                count: n,
                min: lo,
                max: hi,
            })
        })
        .collect()
}

fn volume_cell_count(p: &Part) -> usize {
    match &p.body {
        Body::Block(s) if s.rank() == 3 => kept_cells(s).map_or(s.cell_count(), |k| k.len()),
        Body::Block(_) => 0,
        Body::Elements(b) => b
            .iter()
            .filter(|b| !b.ghost && b.ty.shape == Shape::Volume)
            .map(|b| b.count)
            .sum(),
    }
}

/// The geometry `first` with the coordinates of `coords` (a `change_coords_only` step).
fn with_coords_of(mut first: Geometry, coords: &Geometry) -> Geometry {
    for p in first.parts.iter_mut() {
        if let Some(c) = coords.parts.iter().find(|c| c.number == p.number) {
            if c.coords[0].len() == p.coords[0].len() {
                p.coords = c.coords.clone();
            }
        }
    }
    first
}

/// Reads the geometry of one step. `later`: not the first step (a `change_coords_only` step
/// may then hold coordinates only). Returns it and whether the files are C Binary.
fn read_geometry(
    case: &CaseFile,
    step: &StepFile,
    later: bool,
    limits: &Limits,
    ledger: &Reservation,
) -> Result<(Geometry, bool), InputError> {
    let (bytes, _charge) = read_bytes(&step.path, &case.path, case.geometry.line, limits)?;
    let binary = stream::is_binary(&step.path, &bytes)?;
    let coords_step = later && case.change_coords_only;
    let g = match step.block {
        None => {
            let mut cur = stream::Cursor::new(&step.path, &bytes, (0, 0), binary, limits, ledger);
            geo::parse(&mut cur, binary, coords_step)?
        }
        Some(k) => {
            let b = nth_block(&step.path, &bytes, binary, k)?;
            let mut cur = stream::Cursor::new(
                &step.path,
                &bytes[b.start..b.end],
                (b.start, b.lines_before),
                binary,
                limits,
                ledger,
            );
            geo::parse(&mut cur, false, coords_step)?
        }
    };
    Ok((g, binary))
}

fn nth_block(path: &Path, bytes: &[u8], binary: bool, k: usize) -> Result<stream::Block, InputError> {
    let blocks = stream::time_step_blocks(path, bytes, binary)?;
    blocks.get(k).copied().ok_or_else(|| {
        InputError::malformed(
            path,
            Place::File,
            format!(
                "time step {} is asked for but the file holds {} BEGIN TIME STEP blocks: the file is truncated or the case file's FILE section is wrong",
                k + 1,
                blocks.len()
            ),
        )
    })
}

#[allow(clippy::too_many_arguments)]
fn read_variable(
    case: &CaseFile,
    line: usize,
    step: &StepFile,
    binary: bool,
    shapes: &[PartShape],
    (per_node, comps): (bool, usize),
    limits: &Limits,
    ledger: &Reservation,
) -> Result<Vec<VarPart>, InputError> {
    let (bytes, _charge) = read_bytes(&step.path, &case.path, line, limits)?;
    match step.block {
        None => {
            let mut cur = stream::Cursor::new(&step.path, &bytes, (0, 0), binary, limits, ledger);
            var::parse(&mut cur, shapes, per_node, comps)
        }
        Some(k) => {
            let b = nth_block(&step.path, &bytes, binary, k)?;
            let mut cur = stream::Cursor::new(
                &step.path,
                &bytes[b.start..b.end],
                (b.start, b.lines_before),
                binary,
                limits,
                ledger,
            );
            var::parse(&mut cur, shapes, per_node, comps)
        }
    }
}

/// Components of a variable kind (`scalar per node` 1, `vector …` 3, `tensor symm …` 6,
/// `tensor asym …` 9); `None` for constants and complex variables, which are not read.
fn components(kind: &str) -> Option<usize> {
    if kind.starts_with("scalar per") {
        Some(1)
    } else if kind.starts_with("vector per") {
        Some(3)
    } else if kind.starts_with("tensor symm per") {
        Some(6)
    } else if kind.starts_with("tensor asym per") {
        Some(9)
    } else {
        None
    }
}

/// The cells a structured block keeps (none blanked, none ghost), or `None` when it keeps all.
fn kept_cells(s: &geo::Structured) -> Option<Vec<u32>> {
    if s.iblank.is_none() && s.ghost.is_none() {
        return None;
    }
    let [nx, ny, _] = s.dims;
    let hexes = cells::structured_hexes(s.dims);
    let mut keep = Vec::new();
    for (c, h) in hexes.iter().enumerate() {
        let blanked = s
            .iblank
            .as_ref()
            .is_some_and(|ib| h.iter().any(|&p| ib[p as usize] == 0));
        let ghost = s.ghost.as_ref().is_some_and(|g| g[c] != 0);
        if !blanked && !ghost {
            keep.push(c as u32);
        }
    }
    let _ = (nx, ny);
    Some(keep)
}

/// Which values of a variable go to the domain's cells, in order.
#[derive(Debug, Clone)]
struct CellRun {
    part: i64,
    key: String,
    occurrence: usize,
    count: usize,
    keep: Option<Vec<u32>>,
}

/// How the files' values map onto the domain's samples.
#[derive(Debug)]
struct Layout {
    runs: Vec<CellRun>,
    /// Parts whose nodes carry the cells, with their node counts, in raw node order.
    node_parts: Vec<(i64, usize)>,
    /// Polyhedral: per cell its raw node ids (CSR).
    cell_nodes: Option<(Vec<u32>, Vec<u32>)>,
    n_cells: usize,
    n_nodes: usize,
}

fn unique_name(names: &mut HashSet<String>, p: &Part) -> String {
    let base = if p.name.trim().is_empty() {
        format!("part {}", p.number)
    } else {
        p.name.trim().to_string()
    };
    let name = if names.contains(&base) {
        format!("{base} (part {})", p.number)
    } else {
        base
    };
    names.insert(name.clone());
    name
}

/// Builds the domain of the first step's geometry (see the module's invariants).
fn build_domain(
    geo: &Geometry,
    path: &Path,
    options: &FieldOptions,
    warnings: &mut Vec<String>,
) -> Result<(Domain, Layout), InputError> {
    let limits = &options.limits;
    let mesh_err = |m: String| InputError::malformed(path, Place::File, m);
    // One rectilinear or uniform block alone: a rectilinear grid.
    if let [p] = geo.parts.as_slice() {
        if let Body::Block(
            s @ geo::Structured {
                axes: Some(axes),
                iblank: None,
                ghost: None,
                ..
            },
        ) = &p.body
        {
            if s.rank() == 3 {
                let cells = s.cell_count() as u64;
                limits
                    .reserve(
                        path,
                        p.place,
                        cells.saturating_mul(4) + 8 * s.dims.iter().sum::<usize>() as u64,
                        &format!("the grid of part {} ({cells} cells)", p.number),
                    )?
                    .keep();
                let g = RectGrid::new(p.name.clone(), axes[0].clone(), axes[1].clone(), axes[2].clone()).map_err(
                    |source| InputError::Mesh {
                        path: path.into(),
                        source,
                    },
                )?;
                let m = MultiMesh::new(vec![g], Vec::new(), Vec::new()).map_err(|source| InputError::Mesh {
                    path: path.into(),
                    source,
                })?;
                if !options.patch_classes.is_empty() {
                    return Err(InputError::Request {
                        message: format!(
                            "the scene sets patch classes, but {} is one rectilinear block without boundary parts",
                            path.display()
                        ),
                    });
                }
                let layout = Layout {
                    runs: vec![CellRun {
                        part: p.number,
                        key: "block".into(),
                        occurrence: 0,
                        count: cells as usize,
                        keep: None,
                    }],
                    node_parts: vec![(p.number, p.node_count())],
                    cell_nodes: None,
                    n_cells: cells as usize,
                    n_nodes: p.node_count(),
                };
                return Ok((Domain::Rectilinear(m), layout));
            }
        }
    }
    let n_cells: u64 = geo.parts.iter().map(|p| volume_cell_count(p) as u64).sum();
    let n_nodes: u64 = geo.parts.iter().map(|p| p.node_count() as u64).sum();
    if n_cells == 0 {
        let parts: Vec<String> = geo
            .parts
            .iter()
            .map(|p| format!("{} '{}' ({})", p.number, p.name, role(p)))
            .collect();
        return Err(InputError::Unsupported {
            path: path.into(),
            place: Place::File,
            message: format!(
                "the geometry has no 3-D elements (parts: {}); sightline needs the volume mesh: export the cell zones too",
                parts.join(", ")
            ),
        });
    }
    if n_cells > limits.max_mesh_items {
        return Err(InputError::Limit {
            path: path.into(),
            place: Place::File,
            message: format!("the geometry has {n_cells} volume cells"),
            limit: limits.max_mesh_items,
        });
    }
    let what = format!("the mesh of {n_cells} cells and {n_nodes} nodes");
    // Kept: the cells' faces and geometry (as for VTK cells) and per node its point (24 bytes)
    // and cell-to-node entries; scratch: the faces while matching, and per node the merge's hash
    // entry (about 40 bytes) and the part-to-mesh index.
    let kept = limits.reserve(path, Place::File, n_cells * POLY_BYTES_PER_CELL + 56 * n_nodes, &what)?;
    let _scratch = limits.reserve(
        path,
        Place::File,
        n_cells * POLY_SCRATCH_PER_CELL + 64 * n_nodes,
        &format!("building {what}"),
    )?;
    // Merge nodes by exact coordinates.
    let mut index: HashMap<[u64; 3], u32> = HashMap::with_capacity(n_nodes as usize);
    let mut points: Vec<[f64; 3]> = Vec::new();
    let mut merged: Vec<Vec<u32>> = Vec::with_capacity(geo.parts.len());
    for p in &geo.parts {
        let mut m = Vec::with_capacity(p.node_count());
        for i in 0..p.node_count() {
            let q = p.point(i);
            if q.iter().any(|c| !c.is_finite()) {
                return Err(InputError::malformed(
                    path,
                    p.place,
                    format!(
                        "part {}: node {} has a coordinate that is not a finite number",
                        p.number,
                        i + 1
                    ),
                ));
            }
            let key = q.map(|c| if c == 0.0 { 0 } else { c.to_bits() });
            let next = points.len() as u32;
            let id = *index.entry(key).or_insert(next);
            if id == next {
                points.push(q);
            }
            m.push(id);
        }
        merged.push(m);
    }
    drop(index);
    let mut faces_of_cells: Vec<Vec<Vec<u32>>> = Vec::with_capacity(n_cells as usize);
    let mut cn_off: Vec<u32> = Vec::with_capacity(n_cells as usize + 1);
    cn_off.push(0);
    let mut cn: Vec<u32> = Vec::new();
    let mut runs = Vec::new();
    let mut node_parts = Vec::new();
    let mut named: Vec<NamedPatch> = Vec::new();
    let mut names = HashSet::new();
    let mut raw_base = 0u64;
    let mut lines_ignored = 0usize;
    let cell_err = |e: cells::CellError, p: &Part| {
        mesh_err(format!(
            "part {} '{}', element {}: {}",
            p.number,
            p.name,
            e.cell + 1,
            e.message
        ))
    };
    for (pi, p) in geo.parts.iter().enumerate() {
        let m = &merged[pi];
        let volume = role(p) == "volume";
        let base = raw_base;
        if volume {
            node_parts.push((p.number, p.node_count()));
            raw_base += p.node_count() as u64;
            if raw_base > u32::MAX as u64 {
                return Err(mesh_err("more than 2^32 nodes in volume parts".into()));
            }
        }
        let mut surf: Vec<Vec<u32>> = Vec::new();
        let push_face = |f: Vec<u32>, surf: &mut Vec<Vec<u32>>| {
            let mut s = f.clone();
            s.sort_unstable();
            s.dedup();
            if s.len() >= 3 {
                surf.push(f);
            }
        };
        match &p.body {
            Body::Elements(blocks) => {
                let mut seen: Vec<String> = Vec::new();
                for b in blocks {
                    let key = if b.ghost {
                        format!("g_{}", b.ty.name)
                    } else {
                        b.ty.name.to_string()
                    };
                    let occurrence = seen.iter().filter(|k| **k == key).count();
                    seen.push(key.clone());
                    if b.ghost {
                        continue;
                    }
                    match b.ty.shape {
                        Shape::Line => lines_ignored += b.count,
                        Shape::Volume => {
                            runs.push(CellRun {
                                part: p.number,
                                key,
                                occurrence,
                                count: b.count,
                                keep: None,
                            });
                            if b.ty.name == "nfaced" {
                                let (mut fi, mut ci) = (0usize, 0usize);
                                for e in 0..b.count {
                                    let mut stream = vec![b.sizes[e] as u64];
                                    let mut local: Vec<u32> = Vec::new();
                                    for _ in 0..b.sizes[e] {
                                        let k = b.face_sizes[fi] as usize;
                                        fi += 1;
                                        stream.push(k as u64);
                                        for &n in &b.conn[ci..ci + k] {
                                            stream.push(m[n as usize] as u64);
                                            local.push(n);
                                        }
                                        ci += k;
                                    }
                                    let mut f = Vec::new();
                                    cells::cell_faces(e, cells::POLYHEDRON, &[], &stream, &mut f)
                                        .map_err(|e| cell_err(e, p))?;
                                    faces_of_cells.push(f);
                                    local.sort_unstable();
                                    local.dedup();
                                    cn.extend(local.iter().map(|&n| (base + n as u64) as u32));
                                    cn_off.push(cn.len() as u32);
                                }
                            } else {
                                let (nodes, corners) = (b.ty.nodes, b.ty.corners);
                                for e in 0..b.count {
                                    let local = &b.conn[e * nodes..e * nodes + corners];
                                    let pts: Vec<u64> = local.iter().map(|&n| m[n as usize] as u64).collect();
                                    let mut f = Vec::new();
                                    cells::cell_faces(e, b.ty.vtk, &pts, &[], &mut f).map_err(|e| cell_err(e, p))?;
                                    faces_of_cells.push(f);
                                    cn.extend(local.iter().map(|&n| (base + n as u64) as u32));
                                    cn_off.push(cn.len() as u32);
                                }
                            }
                        }
                        Shape::Surface => {
                            if b.ty.name == "nsided" {
                                let mut ci = 0usize;
                                for e in 0..b.count {
                                    let k = b.sizes[e] as usize;
                                    push_face(b.conn[ci..ci + k].iter().map(|&n| m[n as usize]).collect(), &mut surf);
                                    ci += k;
                                }
                            } else {
                                let (nodes, corners) = (b.ty.nodes, b.ty.corners);
                                for e in 0..b.count {
                                    push_face(
                                        b.conn[e * nodes..e * nodes + corners]
                                            .iter()
                                            .map(|&n| m[n as usize])
                                            .collect(),
                                        &mut surf,
                                    );
                                }
                            }
                        }
                    }
                }
            }
            Body::Block(s) => match s.rank() {
                3 => {
                    let keep = kept_cells(s);
                    let hexes = cells::structured_hexes(s.dims);
                    runs.push(CellRun {
                        part: p.number,
                        key: "block".into(),
                        occurrence: 0,
                        count: hexes.len(),
                        keep: keep.clone(),
                    });
                    let mut emit = |c: usize| -> Result<(), InputError> {
                        let h = &hexes[c];
                        let pts: Vec<u64> = h.iter().map(|&n| m[n as usize] as u64).collect();
                        let mut f = Vec::new();
                        cells::cell_faces(c, cells::HEXAHEDRON, &pts, &[], &mut f).map_err(|e| cell_err(e, p))?;
                        faces_of_cells.push(f);
                        cn.extend(h.iter().map(|&n| (base + n) as u32));
                        cn_off.push(cn.len() as u32);
                        Ok(())
                    };
                    match &keep {
                        Some(k) => k.iter().try_for_each(|&c| emit(c as usize))?,
                        None => (0..hexes.len()).try_for_each(emit)?,
                    }
                }
                2 => {
                    let d = s.dims;
                    let axes: Vec<usize> = (0..3).filter(|&a| d[a] > 1).collect();
                    let node = |ijk: [usize; 3]| ijk[0] + d[0] * (ijk[1] + d[1] * ijk[2]);
                    for v in 0..d[axes[1]] - 1 {
                        for u in 0..d[axes[0]] - 1 {
                            let corner = |du: usize, dv: usize| {
                                let mut ijk = [0usize; 3];
                                ijk[axes[0]] = u + du;
                                ijk[axes[1]] = v + dv;
                                node(ijk)
                            };
                            let ids = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                            if s.iblank.as_ref().is_some_and(|ib| ids.iter().any(|&n| ib[n] == 0)) {
                                continue;
                            }
                            push_face(ids.iter().map(|&n| m[n]).collect(), &mut surf);
                        }
                    }
                }
                _ => lines_ignored += s.cell_count(),
            },
        }
        if !surf.is_empty() {
            named.push(NamedPatch {
                name: unique_name(&mut names, p),
                class: SurfaceClass::Wall,
                faces: surf,
            });
        }
    }
    if lines_ignored > 0 {
        warnings.push(format!(
            "{}: {lines_ignored} point and bar elements are ignored (they neither hold smoke nor stop rays)",
            path.display()
        ));
    }
    let n_cells = faces_of_cells.len();
    let (mut mesh, unclaimed) = cells::build_named(points, faces_of_cells, &named, "ensight").map_err(mesh_err)?;
    if !named.is_empty() {
        warnings.push(format!(
            "EnSight parts ({}) carry no boundary type: all are walls unless the scene sets their class ([data.patches])",
            named.iter().map(|p| p.name.as_str()).collect::<Vec<_>>().join(", ")
        ));
        for np in &named {
            let claimed = mesh
                .patches()
                .iter()
                .find(|p| p.name == np.name)
                .map_or(0, |p| p.count as usize);
            if claimed < np.faces.len() {
                warnings.push(format!(
                    "part '{}': {} of its {} faces are not on the boundary of the volume mesh; they are ignored",
                    np.name,
                    np.faces.len() - claimed,
                    np.faces.len()
                ));
            }
        }
        if unclaimed > 0 {
            warnings.push(format!(
                "{unclaimed} boundary faces are in no boundary part; they form the wall patch 'boundary'"
            ));
        }
    }
    for (name, class) in &options.patch_classes {
        if mesh.set_patch_class(name, *class).is_err() {
            let names: Vec<&str> = mesh.patches().iter().map(|p| p.name.as_str()).collect();
            return Err(InputError::Request {
                message: format!(
                    "the scene sets the class of patch '{name}', but {} has only the patches (boundary parts): {}",
                    path.display(),
                    names.join(", ")
                ),
            });
        }
    }
    limits.grow(
        &kept,
        path,
        Place::File,
        4 * (cn.len() + cn_off.len()) as u64,
        "the cells' node lists",
    )?;
    kept.keep();
    let layout = Layout {
        runs,
        node_parts,
        cell_nodes: Some((cn_off, cn)),
        n_cells,
        n_nodes: raw_base as usize,
    };
    Ok((Domain::Polyhedral(mesh), layout))
}

impl Layout {
    /// Cell values from a per-element variable.
    fn cells(&self, parts: &[VarPart], path: &Path, name: &str) -> Result<Vec<f32>, InputError> {
        let mut out = Vec::with_capacity(self.n_cells);
        for r in &self.runs {
            let piece = parts
                .iter()
                .find(|p| p.number == r.part)
                .and_then(|p| {
                    p.pieces
                        .iter()
                        .find(|pc| pc.key == r.key && pc.occurrence == r.occurrence)
                })
                .ok_or_else(|| {
                    InputError::malformed(
                        path,
                        Place::File,
                        format!(
                            "variable '{name}' has no values for the {} {} elements of part {}",
                            r.count, r.key, r.part
                        ),
                    )
                })?;
            let take = |i: usize, out: &mut Vec<f32>| -> Result<(), InputError> {
                let v = piece.values[i];
                check_value(v, piece.undef, path, name, r, i)?;
                out.push(v);
                Ok(())
            };
            match &r.keep {
                Some(k) => k.iter().try_for_each(|&i| take(i as usize, &mut out))?,
                None => (0..r.count).try_for_each(|i| take(i, &mut out))?,
            }
        }
        Ok(out)
    }

    /// Node values in raw node order from a per-node variable.
    fn nodes(&self, parts: &[VarPart], path: &Path, name: &str) -> Result<Vec<f32>, InputError> {
        let mut out = Vec::with_capacity(self.n_nodes);
        for &(part, n) in &self.node_parts {
            let piece = parts
                .iter()
                .find(|p| p.number == part)
                .and_then(|p| p.pieces.first())
                .ok_or_else(|| {
                    InputError::malformed(
                        path,
                        Place::File,
                        format!("variable '{name}' has no values for the {n} nodes of part {part}"),
                    )
                })?;
            let run = CellRun {
                part,
                key: "node".into(),
                occurrence: 0,
                count: n,
                keep: None,
            };
            for (i, &v) in piece.values.iter().enumerate() {
                check_value(v, piece.undef, path, name, &run, i)?;
            }
            out.extend_from_slice(&piece.values);
        }
        Ok(out)
    }
}

fn check_value(v: f32, undef: Option<f32>, path: &Path, name: &str, r: &CellRun, i: usize) -> Result<(), InputError> {
    if Some(v) == undef {
        return Err(InputError::malformed(
            path,
            Place::File,
            format!("variable '{name}': value {} of the {} {} of part {} is undefined ({v}); sightline needs a value in every cell", i + 1, r.count, r.key, r.part),
        ));
    }
    if !v.is_finite() {
        return Err(InputError::malformed(
            path,
            Place::File,
            format!(
                "variable '{name}': value {} of the {} {} of part {} is not a finite number",
                i + 1,
                r.count,
                r.key,
                r.part
            ),
        ));
    }
    Ok(())
}

/// Hashes of a geometry's coordinates and of its connectivity, to tell whether a later step's
/// geometry is the first one's.
fn fingerprint(g: &Geometry) -> (u64, u64) {
    let mut c = std::collections::hash_map::DefaultHasher::new();
    let mut t = std::collections::hash_map::DefaultHasher::new();
    for p in &g.parts {
        p.number.hash(&mut c);
        p.node_count().hash(&mut c);
        for i in 0..p.node_count() {
            p.point(i).map(f64::to_bits).hash(&mut c);
        }
        p.number.hash(&mut t);
        match &p.body {
            Body::Elements(b) => {
                for b in b {
                    (b.ty.name, b.ghost, b.count).hash(&mut t);
                    b.conn.hash(&mut t);
                    b.sizes.hash(&mut t);
                    b.face_sizes.hash(&mut t);
                }
            }
            Body::Block(s) => (s.dims, s.kind, &s.iblank, &s.ghost).hash(&mut t),
        }
    }
    (c.finish(), t.finish())
}

/// The geometry steps of a transient geometry and what the first one was.
struct GeoCheck {
    case: CaseFile,
    steps: Vec<StepFile>,
    times: Vec<f64>,
    first: (u64, u64),
    checked: Mutex<HashSet<usize>>,
}

impl GeoCheck {
    /// Checks that the geometry at time `t` is the first step's.
    fn check(&self, t: f64, limits: &Limits) -> Result<(), InputError> {
        let k = self
            .times
            .iter()
            .rposition(|&g| g <= t + 1e-9 * t.abs().max(1.0))
            .unwrap_or(0);
        if k == 0 || self.steps[k] == self.steps[0] || self.checked.lock().map(|c| c.contains(&k)).unwrap_or(false) {
            return Ok(());
        }
        let ledger = limits.budget.reservation();
        let (g, _) = read_geometry(&self.case, &self.steps[k], true, limits, &ledger)?;
        let fp = fingerprint(&g);
        let same = if self.case.change_coords_only {
            fp.0 == self.first.0
        } else {
            fp == self.first
        };
        if !same {
            return Err(InputError::Unsupported {
                path: self.steps[k].path.clone(),
                place: Place::File,
                message: format!(
                    "the geometry of step {} (t = {} s) differs from the first step's: sightline renders a fixed mesh, not a moving one; export the geometry once (static)",
                    k + 1,
                    self.times[k]
                ),
            });
        }
        if let Ok(mut c) = self.checked.lock() {
            c.insert(k);
        }
        Ok(())
    }
}

/// One scalar field of a source: its files per frame (one file for a static variable).
struct FieldFiles {
    name: String,
    line: usize,
    files: Vec<StepFile>,
    per_node: bool,
}

struct EnsightSource {
    info: SourceInfo,
    case: Arc<CaseFile>,
    fields: Vec<FieldFiles>,
    binary: bool,
    shapes: Arc<Vec<PartShape>>,
    layout: Arc<Layout>,
    /// Node values averaged to cells (polyhedral mesh).
    average: bool,
    geo: Option<Arc<GeoCheck>>,
    limits: Limits,
}

impl FrameReader for EnsightSource {
    fn info(&self) -> &SourceInfo {
        &self.info
    }

    fn read(&self, index: usize) -> Result<SmokeFrame, InputError> {
        let t = *self
            .info
            .times
            .get(index)
            .ok_or_else(|| InputError::no_frame(&self.info.label, index, self.info.times.len()))?;
        if let Some(g) = &self.geo {
            g.check(t, &self.limits)?;
        }
        let mut arrays = Vec::with_capacity(self.fields.len());
        for f in &self.fields {
            let step = &f.files[index.min(f.files.len() - 1)];
            let ledger = self.limits.budget.reservation();
            let parts = read_variable(
                &self.case,
                f.line,
                step,
                self.binary,
                &self.shapes,
                (f.per_node, 1),
                &self.limits,
                &ledger,
            )?;
            let n = if f.per_node && !self.average {
                self.layout.n_nodes
            } else {
                self.layout.n_cells
            };
            self.limits.grow(
                &ledger,
                &step.path,
                Place::File,
                8 * n as u64,
                &format!("frame {index} ({n} values of '{}')", f.name),
            )?;
            let vals = if !f.per_node {
                self.layout.cells(&parts, &step.path, &f.name)?
            } else {
                let nodes = self.layout.nodes(&parts, &step.path, &f.name)?;
                match (&self.layout.cell_nodes, self.average) {
                    (Some((off, ids)), true) => off
                        .windows(2)
                        .map(|w| {
                            let ids = &ids[w[0] as usize..w[1] as usize];
                            let s: f64 = ids.iter().map(|&i| nodes[i as usize] as f64).sum();
                            (s / ids.len().max(1) as f64) as f32
                        })
                        .collect(),
                    _ => nodes,
                }
            };
            arrays.push(vals);
        }
        crate::frame_from_arrays(self.info.quantity, arrays).ok_or_else(|| InputError::Request {
            message: format!("{}: too few fields for {}", self.info.label, self.info.quantity.name()),
        })
    }
}

fn find_variable<'a>(case: &'a CaseFile, name: &str) -> Option<&'a Variable> {
    let scalars = || {
        case.variables
            .iter()
            .filter(|v| v.is_scalar_field() && v.file.is_some())
    };
    scalars().find(|v| v.name == name).or_else(|| {
        let mut m = scalars().filter(|v| v.name.eq_ignore_ascii_case(name));
        match (m.next(), m.next()) {
            (Some(v), None) => Some(v),
            _ => None,
        }
    })
}

/// Opens an EnSight Gold case file (`.case`, `.encas`).
pub fn open(path: &Path, options: &FieldOptions) -> Result<Case, InputError> {
    open_inner(path, options, true)
}

/// Opens a case for `inspect`: as [`open`], but a missing smoke field is a warning, not an
/// error; with the [`Listing`] of its parts (one zone per element block) and of every variable
/// with its range at the first step.
pub fn inspect_case(path: &Path, options: &FieldOptions) -> Result<(Case, Listing), InputError> {
    let case = open_inner(path, options, false)?;
    let ins = inspect(path, &options.limits)?;
    Ok((case, listing(&ins)))
}

/// The shared [`Listing`] of an inspection: a zone per part and element block, a field per
/// variable that was read (range over all parts and components).
pub fn listing(ins: &Inspection) -> Listing {
    let mut zones = Vec::new();
    for p in &ins.parts {
        for (kind, count) in &p.elements {
            let kind = match (kind.as_str(), p.structured) {
                ("block", Some(d)) => format!("block {}x{}x{} nodes", d[0], d[1], d[2]),
                _ => kind.clone(),
            };
            zones.push(ZoneEntry {
                name: format!("{} (part {}, {})", p.name, p.number, p.role),
                holds: "elements",
                kind,
                count: *count as u64,
            });
        }
    }
    let mut fields: Vec<FieldEntry> = ins
        .variables
        .iter()
        .filter(|v| v.components > 0 && v.error.is_none())
        .map(|v| {
            let (mut lo, mut hi, mut n) = (f64::INFINITY, f64::NEG_INFINITY, 0u64);
            for r in &v.ranges {
                lo = lo.min(r.min);
                hi = hi.max(r.max);
                n += r.count as u64;
            }
            let finite = lo.is_finite() && hi.is_finite();
            if n == 0 {
                (lo, hi) = (f64::NAN, f64::NAN);
            }
            FieldEntry {
                name: v.name.clone(),
                location: if v.kind.ends_with("per node") { "node" } else { "cell" },
                components: v.components,
                values: n,
                min: lo,
                max: hi,
                finite: finite || n == 0,
            }
        })
        .collect();
    fields.sort_by(|a, b| a.name.cmp(&b.name));
    let times_s = ins
        .variables
        .iter()
        .find(|v| !v.times_s.is_empty())
        .map(|v| v.times_s.clone())
        .unwrap_or_else(|| ins.geometry_times_s.clone());
    Listing {
        dimension: 3,
        zones,
        fields,
        times_s,
    }
}

fn open_inner(path: &Path, options: &FieldOptions, require: bool) -> Result<Case, InputError> {
    let limits = &options.limits;
    let case = load_case(path, limits)?;
    let mut warnings: Vec<String> = case
        .ignored
        .iter()
        .map(|w| format!("{}: {w}", path.display()))
        .collect();
    let (geo_steps, geo_times) = case.steps(&case.geometry)?;
    if geo_steps.is_empty() {
        return Err(InputError::malformed(
            path,
            Place::Line(case.geometry.line),
            "the geometry's time set has no steps",
        ));
    }
    let ledger = limits.budget.reservation();
    let (geo, binary) = read_geometry(&case, &geo_steps[0], false, limits, &ledger)?;
    let geo_path = geo_steps[0].path.clone();
    let (domain, layout) = build_domain(&geo, &geo_path, options, &mut warnings)?;
    let shapes = Arc::new(var::shapes(&geo));
    let transient = geo_steps.iter().any(|s| s != &geo_steps[0]);
    let geo_check = if transient {
        Some(Arc::new(GeoCheck {
            first: fingerprint(&geo),
            case: case.clone(),
            steps: geo_steps.clone(),
            times: geo_times.clone().unwrap_or_default(),
            checked: Mutex::new(HashSet::new()),
        }))
    } else {
        None
    };
    drop(geo);
    drop(ledger);
    let rect = matches!(domain, Domain::Rectilinear(_));
    let layout = Arc::new(layout);
    let case = Arc::new(case);
    let available = || {
        let v: Vec<String> = case
            .variables
            .iter()
            .filter(|v| v.is_scalar_field())
            .map(|v| format!("{} ({})", v.name, v.kind))
            .collect();
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join(", ")
        }
    };
    let mut sources: Vec<Box<dyn FrameReader>> = Vec::new();
    for want in options.wanted() {
        let found: Vec<Option<&Variable>> = want.fields.iter().map(|f| find_variable(&case, f)).collect();
        if found.iter().any(|f| f.is_none()) {
            if want.required && require {
                return Err(InputError::Request {
                    message: format!(
                        "{} has no scalar variable {} (scalar variables: {})",
                        path.display(),
                        want.fields.join(" and "),
                        available()
                    ),
                });
            }
            warnings.push(format!(
                "{} has no {}; that source is left out",
                path.display(),
                want.fields.join(" and ")
            ));
            continue;
        }
        let vars: Vec<&Variable> = found.into_iter().flatten().collect();
        let per_node = vars[0].kind == "scalar per node";
        if vars.iter().any(|v| (v.kind == "scalar per node") != per_node) {
            return Err(InputError::Unsupported {
                path: path.into(),
                place: Place::File,
                message: format!(
                    "{} mix per-node and per-element values; sightline needs both on the same location",
                    want.fields.join(" and ")
                ),
            });
        }
        let mut times: Option<Vec<f64>> = None;
        let mut fields = Vec::new();
        for v in &vars {
            let spec = v.file.as_ref().expect("scalar fields have files");
            let (files, ts) = case.steps(spec)?;
            if files.is_empty() {
                return Err(InputError::malformed(
                    path,
                    Place::Line(spec.line),
                    format!("variable '{}' has no time steps", v.name),
                ));
            }
            if let Some(ts) = ts {
                match &times {
                    None => times = Some(ts),
                    Some(t) if *t != ts => {
                        return Err(InputError::Unsupported {
                            path: path.into(),
                            place: Place::Line(spec.line),
                            message: format!(
                                "{} have different time sets; sightline needs them at the same times",
                                want.fields.join(" and ")
                            ),
                        })
                    }
                    _ => {}
                }
            }
            fields.push(FieldFiles {
                name: v.name.clone(),
                line: spec.line,
                files,
                per_node,
            });
        }
        let times = times.unwrap_or_else(|| vec![0.0]);
        let average = per_node && !rect;
        if average {
            warnings.push(format!(
                "{}: {} given at nodes; averaged over each cell's nodes to cell values",
                path.display(),
                want.fields.join(" and ")
            ));
        }
        let location = if per_node && rect {
            Location::Node
        } else {
            Location::Cell
        };
        let mut files: Vec<PathBuf> = fields
            .iter()
            .flat_map(|f| f.files.iter().map(|s| s.path.clone()))
            .collect();
        files.dedup();
        sources.push(Box::new(EnsightSource {
            info: SourceInfo {
                label: want.label(),
                units: want.units().into(),
                quantity: want.quantity,
                location,
                kind: SourceKind::EnSight,
                times,
                files,
            },
            case: case.clone(),
            fields,
            binary,
            shapes: shapes.clone(),
            layout: layout.clone(),
            average,
            geo: geo_check.clone(),
            limits: limits.clone(),
        }));
    }
    Ok(Case {
        domain,
        sources,
        warnings,
        format: format!("EnSight Gold ({})", if binary { "C Binary" } else { "ASCII" }),
        solid_events: Vec::new(),
    })
}
