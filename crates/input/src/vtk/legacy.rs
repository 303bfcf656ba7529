//! Legacy `.vtk` files (versions 2.0 to 5.1), ASCII and BINARY (big-endian): STRUCTURED_POINTS,
//! RECTILINEAR_GRID, STRUCTURED_GRID, UNSTRUCTURED_GRID (with polyhedra in the 4.x stream form
//! and 5.1 OFFSETS/CONNECTIVITY), POLYDATA polygons; CELL_DATA and POINT_DATA as SCALARS,
//! VECTORS, NORMALS, TENSORS and FIELD arrays; a dataset-level FIELD (TimeValue) anywhere.
//!
//! Invariant: every count is checked against the limits and the bytes left, and what it asks
//! for charged to the caller's budget reservation, before anything is allocated; errors give the
//! byte offset for binary files and the line for ASCII ones.
//! Values are converted to f64 as stored (no units are implied by the format).
use super::data::{Array, DataSet, Geometry};
use crate::{InputError, Limits, Place, Reservation};
use std::path::Path;

struct Cur<'a> {
    path: &'a Path,
    d: &'a [u8],
    pos: usize,
    binary: bool,
    limits: &'a Limits,
    ledger: &'a Reservation,
}

/// Element width and decoder of a legacy data type name.
fn type_width(t: &str) -> Option<usize> {
    Some(match t {
        "bit" => return None,
        "unsigned_char" | "char" => 1,
        "unsigned_short" | "short" => 2,
        "unsigned_int" | "int" | "float" => 4,
        "unsigned_long" | "long" | "double" | "vtktypeint64" | "vtktypeuint64" | "vtkIdType" => 8,
        _ => return None,
    })
}

fn decode_be(t: &str, b: &[u8]) -> f64 {
    match (t, b.len()) {
        ("unsigned_char", 1) => b[0] as f64,
        ("char", 1) => b[0] as i8 as f64,
        ("unsigned_short", 2) => u16::from_be_bytes([b[0], b[1]]) as f64,
        ("short", 2) => i16::from_be_bytes([b[0], b[1]]) as f64,
        ("unsigned_int", 4) => u32::from_be_bytes([b[0], b[1], b[2], b[3]]) as f64,
        ("int", 4) => i32::from_be_bytes([b[0], b[1], b[2], b[3]]) as f64,
        ("float", 4) => f32::from_be_bytes([b[0], b[1], b[2], b[3]]) as f64,
        ("double", 8) => f64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
        ("unsigned_long" | "vtktypeuint64", 8) => {
            u64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]) as f64
        }
        (_, 8) => i64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]) as f64,
        _ => f64::NAN,
    }
}

impl<'a> Cur<'a> {
    fn place(&self, at: usize) -> Place {
        if self.binary {
            Place::Offset(at as u64)
        } else {
            Place::Line(1 + self.d[..at.min(self.d.len())].iter().filter(|&&c| c == b'\n').count())
        }
    }
    fn err_at(&self, at: usize, m: impl Into<String>) -> InputError {
        InputError::malformed(self.path, self.place(at), m)
    }
    fn err(&self, m: impl Into<String>) -> InputError {
        self.err_at(self.pos, m)
    }
    fn skip_ws(&mut self) {
        while self.pos < self.d.len() && self.d[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }
    /// The next whitespace-separated token, or None at the end.
    fn token(&mut self) -> Option<&'a str> {
        self.skip_ws();
        let s = self.pos;
        while self.pos < self.d.len() && !self.d[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        if s == self.pos {
            return None;
        }
        Some(std::str::from_utf8(&self.d[s..self.pos]).unwrap_or("\u{fffd}"))
    }
    fn need(&mut self, what: &str) -> Result<&'a str, InputError> {
        let at = self.pos;
        self.token()
            .ok_or_else(|| self.err_at(at, format!("end of file where {what} was expected")))
    }
    fn count(&mut self, what: &str) -> Result<u64, InputError> {
        self.skip_ws();
        let at = self.pos;
        let t = self.need(what)?;
        t.parse::<u64>()
            .map_err(|_| self.err_at(at, format!("expected {what} (a non-negative integer), found '{t}'")))
    }
    fn number(&mut self, what: &str) -> Result<f64, InputError> {
        self.skip_ws();
        let at = self.pos;
        let t = self.need(what)?;
        t.parse::<f64>()
            .map_err(|_| self.err_at(at, format!("expected {what} (a number), found '{t}'")))
    }
    /// The rest of the current line (for titles), consuming the newline.
    fn line(&mut self) -> &'a str {
        let s = self.pos;
        while self.pos < self.d.len() && self.d[self.pos] != b'\n' {
            self.pos += 1;
        }
        let l = &self.d[s..self.pos];
        if self.pos < self.d.len() {
            self.pos += 1;
        }
        std::str::from_utf8(l).unwrap_or("").trim_end_matches('\r')
    }
    /// Charges `bytes` for `what` to the budget, before they are allocated.
    fn reserve(&self, bytes: u64, what: &str) -> Result<(), InputError> {
        self.limits
            .grow(self.ledger, self.path, self.place(self.pos), bytes, what)
    }
    /// Checks `n` items of at least `min` bytes each against what is left and `limit`.
    fn check(&self, n: u64, min: u64, limit: u64, what: &str) -> Result<usize, InputError> {
        let left = (self.d.len() - self.pos.min(self.d.len())) as u64;
        InputError::check_claim(self.path, self.place(self.pos), n, min, left, limit, what)
    }
    /// Reads `n` values of type `t` (after the header line).
    fn values(&mut self, n: u64, t: &str, what: &str) -> Result<Vec<f64>, InputError> {
        let at = self.pos;
        let w = type_width(t).ok_or_else(|| {
            self.unsupported(
                at,
                format!("data type '{t}' of {what} (bit arrays and unknown types are not read)"),
            )
        })?;
        if self.binary {
            // Binary data start after the end of the header line (unless the header line has
            // been consumed already).
            if self.pos == 0 || self.d.get(self.pos - 1) != Some(&b'\n') {
                while self.pos < self.d.len() && self.d[self.pos] != b'\n' {
                    self.pos += 1;
                }
                self.pos += 1;
            }
            let n = self.check(n, w as u64, self.limits.max_values, &format!("values of {what}"))?;
            self.reserve(8 * n as u64, &format!("{n} values of {what}"))?;
            let len = n * w;
            let end = self
                .pos
                .checked_add(len)
                .filter(|&e| e <= self.d.len())
                .ok_or_else(|| {
                    self.err(format!(
                        "the binary block of {what} needs {len} bytes but the file ends first"
                    ))
                })?;
            let out = self.d[self.pos..end].chunks_exact(w).map(|b| decode_be(t, b)).collect();
            self.pos = end;
            Ok(out)
        } else {
            let n = self.check(n, 2, self.limits.max_values, &format!("values of {what}"))?;
            self.reserve(8 * n as u64, &format!("{n} values of {what}"))?;
            let mut out = Vec::with_capacity(n);
            for i in 0..n {
                out.push(self.number(&format!("value {i} of {n} of {what}"))?);
            }
            Ok(out)
        }
    }
    fn unsupported(&self, at: usize, m: String) -> InputError {
        InputError::Unsupported {
            path: self.path.to_path_buf(),
            place: self.place(at),
            message: m,
        }
    }
    fn ids(&mut self, n: u64, t: &str, what: &str) -> Result<Vec<u64>, InputError> {
        let at = self.pos;
        let v = self.values(n, t, what)?;
        self.reserve(8 * v.len() as u64, &format!("{} ids of {what}", v.len()))?;
        v.into_iter()
            .map(|x| {
                if x >= 0.0 && x.fract() == 0.0 && x < 9.0e15 {
                    Ok(x as u64)
                } else {
                    Err(self.err_at(at, format!("{what}: {x} is not a valid non-negative integer")))
                }
            })
            .collect()
    }
    fn points(&mut self, what: &str) -> Result<Vec<[f64; 3]>, InputError> {
        let n = self.count("the number of points")?;
        let t = self.need("the point data type")?;
        let n3 = self.check(n, 3, self.limits.max_mesh_items, "points")? as u64 * 3;
        let v = self.values(n3, t, what)?;
        self.reserve(8 * n3, &format!("{n} points"))?;
        Ok(v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
    }
}

/// The header lines: version, title, ASCII/BINARY and `DATASET <kind>`.
struct Header<'a> {
    version: f64,
    kind: &'a str,
    /// Where the dataset type is written (for an unsupported type).
    kind_at: usize,
}

/// Cell offsets (cell `i` is `conn[off[i]..off[i + 1]]`) and connectivity `conn`.
type CellList = (Vec<usize>, Vec<u64>);

/// What the keyword sections of the body have given so far.
struct Sections {
    time: Option<f64>,
    dims: Option<[usize; 3]>,
    origin: [f64; 3],
    spacing: [f64; 3],
    coords: [Option<Vec<f64>>; 3],
    points: Option<Vec<[f64; 3]>>,
    /// Offsets and connectivity (with polyhedron streams inline).
    cells: Option<CellList>,
    types: Option<Vec<u8>>,
    /// Where CELL_TYPES starts.
    types_at: usize,
    /// The OFFSETS of a version 5 file (they replace the offsets in `cells`).
    v5_offsets: Option<Vec<u64>>,
    polys: Option<Vec<Vec<u64>>>,
    cell_data: Vec<Array>,
    point_data: Vec<Array>,
    /// Which attribute section we are in: (is_cell, count).
    section: Option<(bool, u64)>,
}

impl Sections {
    fn new() -> Self {
        Sections {
            time: None,
            dims: None,
            origin: [0.0; 3],
            spacing: [1.0; 3],
            coords: [None, None, None],
            points: None,
            cells: None,
            types: None,
            types_at: 0,
            v5_offsets: None,
            polys: None,
            cell_data: Vec::new(),
            point_data: Vec::new(),
            section: None,
        }
    }
}

/// Parses a legacy VTK file from its bytes.
pub fn parse(path: &Path, d: &[u8], limits: &Limits, ledger: &Reservation) -> Result<DataSet, InputError> {
    let mut c = Cur {
        path,
        d,
        pos: 0,
        binary: false,
        limits,
        ledger,
    };
    let header = read_header(&mut c)?;
    let mut s = Sections::new();
    loop {
        let at = c.pos;
        let Some(kw) = c.token() else { break };
        read_section(&mut c, &mut s, &header, kw, at)?;
    }
    let geometry = geometry(&c, &header, &mut s)?;
    Ok(DataSet {
        geometry,
        cell_data: s.cell_data,
        point_data: s.point_data,
        time: s.time,
    })
}

/// The version line, the title, ASCII or BINARY, and `DATASET <kind>`.
fn read_header<'a>(c: &mut Cur<'a>) -> Result<Header<'a>, InputError> {
    let first = c.line();
    if !first.starts_with("# vtk DataFile Version") {
        return Err(c.err_at(
            0,
            format!(
                "expected '# vtk DataFile Version x.x' on the first line, found '{}'",
                first.chars().take(40).collect::<String>()
            ),
        ));
    }
    let version: f64 = first.rsplit(' ').next().and_then(|v| v.parse().ok()).unwrap_or(3.0);
    let _title = c.line();
    let at = c.pos;
    c.binary = match c.line().trim() {
        "BINARY" => true,
        "ASCII" => false,
        other => return Err(c.err_at(at, format!("expected ASCII or BINARY on line 3, found '{other}'"))),
    };
    let at = c.pos;
    if c.need("DATASET")? != "DATASET" {
        return Err(c.err_at(at, "expected the DATASET keyword (only dataset files are read)"));
    }
    let kind_at = c.pos;
    let kind = c.need("the dataset type")?;
    Ok(Header { version, kind, kind_at })
}

/// One keyword of the body (`at`: where it starts) and the data that follow it.
fn read_section(c: &mut Cur<'_>, s: &mut Sections, h: &Header<'_>, kw: &str, at: usize) -> Result<(), InputError> {
    match kw {
        "FIELD" if s.section.is_none() => {
            let _name = c.need("the field name")?;
            let n = c.count("the number of arrays")?;
            for a in read_field_arrays(c, n)? {
                if a.name == "TimeValue" {
                    s.time = a.values.first().copied();
                }
            }
        }
        "DIMENSIONS" => s.dims = Some(read_dimensions(c, at)?),
        "ORIGIN" => s.origin = [c.number("origin x")?, c.number("origin y")?, c.number("origin z")?],
        "SPACING" | "ASPECT_RATIO" => {
            s.spacing = [c.number("spacing x")?, c.number("spacing y")?, c.number("spacing z")?]
        }
        "X_COORDINATES" | "Y_COORDINATES" | "Z_COORDINATES" => {
            let axis = (kw.as_bytes()[0] - b'X') as usize;
            let n = c.count("the number of coordinates")?;
            let t = c.need("the coordinate type")?;
            let n = c.check(n, 1, c.limits.max_mesh_items, "coordinates")? as u64;
            s.coords[axis] = Some(c.values(n, t, kw)?);
        }
        "POINTS" => s.points = Some(c.points("POINTS")?),
        "CELLS" if h.version >= 5.0 => {
            let (off, conn) = read_cells_v5(c)?;
            s.v5_offsets = Some(off);
            s.cells = Some((Vec::new(), conn));
        }
        "CELLS" => s.cells = Some(read_cells(c, at)?),
        "CELL_TYPES" => {
            s.types_at = at;
            let n = c.count("the number of cell types")?;
            let v = c.ids(n, "int", "cell types")?;
            s.types = Some(v.into_iter().map(|x| x.min(255) as u8).collect());
        }
        "POLYGONS" => s.polys = Some(read_polygons(c, at)?),
        "VERTICES" | "LINES" | "TRIANGLE_STRIPS" => {
            let _n = c.count("a count")?;
            let size = c.count("a list size")?;
            c.ids(size, "int", kw)?;
        }
        "CELL_DATA" | "POINT_DATA" => s.section = Some((kw == "CELL_DATA", c.count("the number of tuples")?)),
        "METADATA" => skip_metadata(c),
        "SCALARS" | "VECTORS" | "NORMALS" | "TENSORS" | "FIELD" => read_attributes(c, s, kw, at)?,
        "LOOKUP_TABLE" | "COLOR_SCALARS" | "TEXTURE_COORDINATES" => {
            return Err(c.unsupported(
                at,
                format!("{kw} sections are not read; write the smoke field as SCALARS or FIELD arrays"),
            ));
        }
        other => {
            return Err(c.err_at(
                at,
                format!(
                    "unexpected keyword '{}' in a {} file",
                    other.chars().take(40).collect::<String>(),
                    h.kind
                ),
            ));
        }
    }
    Ok(())
}

/// `DIMENSIONS nx ny nz`, checked against the limits.
fn read_dimensions(c: &mut Cur<'_>, at: usize) -> Result<[usize; 3], InputError> {
    let d = [c.count("nx")?, c.count("ny")?, c.count("nz")?];
    let total = d.iter().try_fold(1u64, |a, &b| a.checked_mul(b)).unwrap_or(u64::MAX);
    if d.contains(&0) || total > c.limits.max_mesh_items {
        return Err(InputError::Limit {
            path: c.path.into(),
            place: c.place(at),
            message: format!("DIMENSIONS {} {} {}", d[0], d[1], d[2]),
            limit: c.limits.max_mesh_items,
        });
    }
    Ok([d[0] as usize, d[1] as usize, d[2] as usize])
}

/// Version 5 `CELLS n_off n_conn`, then `OFFSETS` and `CONNECTIVITY` arrays.
fn read_cells_v5(c: &mut Cur<'_>) -> Result<(Vec<u64>, Vec<u64>), InputError> {
    let n_off = c.count("the number of offsets")?;
    let n_conn = c.count("the connectivity size")?;
    let at = c.pos;
    if c.need("OFFSETS")? != "OFFSETS" {
        return Err(c.err_at(at, "expected OFFSETS after CELLS in a version 5 file"));
    }
    let t = c.need("the offsets type")?;
    let off = c.ids(n_off, t, "cell offsets")?;
    let at = c.pos;
    if c.need("CONNECTIVITY")? != "CONNECTIVITY" {
        return Err(c.err_at(at, "expected CONNECTIVITY after the offsets"));
    }
    let t = c.need("the connectivity type")?;
    let conn = c.ids(n_conn, t, "cell connectivity")?;
    Ok((off, conn))
}

/// Version 2–4 `CELLS n size`: n-prefixed records, split into offsets and connectivity.
fn read_cells(c: &mut Cur<'_>, at: usize) -> Result<CellList, InputError> {
    let n = c.count("the number of cells")?;
    let size = c.count("the cell list size")?;
    let n = c.check(n, 4, c.limits.max_mesh_items, "cells")?;
    let list = c.ids(size, "int", "the cell list")?;
    c.reserve(
        8 * (n as u64 + 1 + list.len() as u64),
        &format!("the offsets and connectivity of {n} cells"),
    )?;
    // Split the n-prefixed records.
    let mut offsets = Vec::with_capacity(n + 1);
    let mut conn = Vec::with_capacity(list.len().saturating_sub(n));
    let mut i = 0usize;
    offsets.push(0);
    for cell in 0..n {
        let k = *list.get(i).ok_or_else(|| {
            c.err_at(
                at,
                format!("the cell list ends before cell {cell} of {n}: CELLS size is wrong"),
            )
        })? as usize;
        let end = i.checked_add(1 + k).filter(|&e| e <= list.len()).ok_or_else(|| {
            c.err_at(
                at,
                format!("cell {cell} claims {k} entries, past the end of the cell list"),
            )
        })?;
        conn.extend_from_slice(&list[i + 1..end]);
        offsets.push(conn.len());
        i = end;
    }
    if i != list.len() {
        return Err(c.err_at(
            at,
            format!("the cell list has {} entries but the {n} cells use {i}", list.len()),
        ));
    }
    Ok((offsets, conn))
}

/// `POLYGONS n size`: n-prefixed point lists.
fn read_polygons(c: &mut Cur<'_>, at: usize) -> Result<Vec<Vec<u64>>, InputError> {
    let n = c.count("the number of polygons")?;
    let size = c.count("the polygon list size")?;
    let n = c.check(n, 4, c.limits.max_mesh_items, "polygons")?;
    let list = c.ids(size, "int", "the polygon list")?;
    c.reserve(24 * n as u64 + 8 * list.len() as u64, &format!("{n} polygons"))?;
    let mut out = Vec::with_capacity(n);
    let mut i = 0usize;
    for p in 0..n {
        let k = *list
            .get(i)
            .ok_or_else(|| c.err_at(at, format!("the polygon list ends before polygon {p}")))? as usize;
        let end = i
            .checked_add(1 + k)
            .filter(|&e| e <= list.len())
            .ok_or_else(|| c.err_at(at, format!("polygon {p} runs past the end of the list")))?;
        out.push(list[i + 1..end].to_vec());
        i = end;
    }
    Ok(out)
}

/// `METADATA`: skips the rest of its line, then up to the next blank line.
fn skip_metadata(c: &mut Cur<'_>) {
    c.line();
    loop {
        let l = c.line();
        if l.trim().is_empty() || c.pos >= c.d.len() {
            break;
        }
    }
}

/// SCALARS, VECTORS, NORMALS, TENSORS or FIELD arrays of the current CELL_DATA / POINT_DATA
/// section, each checked to have the section's tuple count.
fn read_attributes(c: &mut Cur<'_>, s: &mut Sections, kw: &str, at: usize) -> Result<(), InputError> {
    let Some((is_cell, n)) = s.section else {
        return Err(c.err_at(at, format!("{kw} before CELL_DATA or POINT_DATA")));
    };
    let arrays = if kw == "FIELD" {
        let _name = c.need("the field name")?;
        let k = c.count("the number of arrays")?;
        read_field_arrays(c, k)?
    } else {
        vec![read_attribute(c, kw, n, at)?]
    };
    for a in arrays {
        if a.tuples() as u64 != n {
            return Err(c.err_at(
                at,
                format!("array '{}' has {} tuples but the section has {n}", a.name, a.tuples()),
            ));
        }
        if is_cell {
            s.cell_data.push(a);
        } else {
            s.point_data.push(a);
        }
    }
    Ok(())
}

/// One SCALARS, VECTORS, NORMALS or TENSORS array of `n` tuples.
fn read_attribute(c: &mut Cur<'_>, kw: &str, n: u64, at: usize) -> Result<Array, InputError> {
    let name = c.need("the array name")?.to_string();
    let t = c.need("the data type")?;
    let comps = match kw {
        "SCALARS" => scalars_components(c, &name, at)?,
        "TENSORS" => 9,
        _ => 3,
    };
    let total = n.checked_mul(comps as u64).ok_or_else(|| c.err("array too large"))?;
    Ok(Array {
        name,
        comps,
        values: c.values(total, t, kw)?,
    })
}

/// The rest of a SCALARS line: an optional component count on the same line, then an optional
/// LOOKUP_TABLE line.
fn scalars_components(c: &mut Cur<'_>, name: &str, at: usize) -> Result<usize, InputError> {
    let rest = c.line();
    let comps = match rest.split_ascii_whitespace().next() {
        Some(k) => k
            .parse::<usize>()
            .ok()
            .filter(|k| (1..=4).contains(k))
            .ok_or_else(|| c.err_at(at, format!("SCALARS {name}: '{k}' is not a component count 1..4")))?,
        None => 1,
    };
    let save = c.pos;
    if c.token() == Some("LOOKUP_TABLE") {
        c.need("the lookup table name")?;
    } else {
        c.pos = save;
    }
    Ok(comps)
}

/// The error for a section the data set type needs but the file lacks.
fn missing(c: &Cur<'_>, kind: &str, what: &str) -> InputError {
    c.err_at(c.d.len(), format!("the {kind} data set has no {what}"))
}

/// The geometry of the data set type from the sections read (taken out of `s`).
fn geometry(c: &Cur<'_>, h: &Header<'_>, s: &mut Sections) -> Result<Geometry, InputError> {
    let kind = h.kind;
    Ok(match kind {
        "STRUCTURED_POINTS" => Geometry::Image {
            dims: s.dims.ok_or_else(|| missing(c, kind, "DIMENSIONS"))?,
            origin: s.origin,
            spacing: s.spacing,
        },
        "RECTILINEAR_GRID" => {
            let [x, y, z] = std::mem::take(&mut s.coords);
            let g = Geometry::Rectilinear {
                coords: [
                    x.ok_or_else(|| missing(c, kind, "X_COORDINATES"))?,
                    y.ok_or_else(|| missing(c, kind, "Y_COORDINATES"))?,
                    z.ok_or_else(|| missing(c, kind, "Z_COORDINATES"))?,
                ],
            };
            if let (Some(d), Geometry::Rectilinear { coords }) = (s.dims, &g) {
                if d != [coords[0].len(), coords[1].len(), coords[2].len()] {
                    return Err(c.err_at(0, "DIMENSIONS disagree with the coordinate counts"));
                }
            }
            g
        }
        "STRUCTURED_GRID" => {
            let dims = s.dims.ok_or_else(|| missing(c, kind, "DIMENSIONS"))?;
            let points = s.points.take().ok_or_else(|| missing(c, kind, "POINTS"))?;
            if points.len() != dims[0] * dims[1] * dims[2] {
                return Err(c.err_at(
                    0,
                    format!(
                        "DIMENSIONS give {} points but POINTS has {}",
                        dims[0] * dims[1] * dims[2],
                        points.len()
                    ),
                ));
            }
            Geometry::Structured { dims, points }
        }
        "UNSTRUCTURED_GRID" => unstructured(c, h, s)?,
        "POLYDATA" => Geometry::Poly {
            points: s.points.take().ok_or_else(|| missing(c, kind, "POINTS"))?,
            polys: s.polys.take().unwrap_or_default(),
        },
        other => return Err(c.unsupported(h.kind_at, format!("DATASET {other}"))),
    })
}

/// UNSTRUCTURED_GRID: points, cells and types checked against each other; version 5 offsets
/// applied; polyhedron records split.
fn unstructured(c: &Cur<'_>, h: &Header<'_>, s: &mut Sections) -> Result<Geometry, InputError> {
    let kind = h.kind;
    let points = s.points.take().ok_or_else(|| missing(c, kind, "POINTS"))?;
    let types = s.types.take().ok_or_else(|| missing(c, kind, "CELL_TYPES"))?;
    if h.version >= 5.0 && types.contains(&42) {
        return Err(c.unsupported(
            s.types_at,
            "polyhedra in a version 5 legacy file; write the data as .vtu (XML) or legacy 4.2".into(),
        ));
    }
    let (mut offsets, mut conn) = s.cells.take().ok_or_else(|| missing(c, kind, "CELLS"))?;
    if let Some(off) = s.v5_offsets.take() {
        if off.first() != Some(&0)
            || off.windows(2).any(|w| w[1] < w[0])
            || off.last().copied() != Some(conn.len() as u64)
        {
            return Err(c.err_at(
                0,
                "the OFFSETS must start at 0, never decrease and end at the connectivity size",
            ));
        }
        offsets = off.into_iter().map(|o| o as usize).collect();
    }
    if offsets.len() != types.len() + 1 {
        return Err(c.err_at(
            s.types_at,
            format!(
                "{} cells in CELLS but {} in CELL_TYPES",
                offsets.len().saturating_sub(1),
                types.len()
            ),
        ));
    }
    let mut faces = Vec::new();
    if types.contains(&42) {
        ((offsets, conn), faces) = split_polyhedra(c, &types, &offsets, &conn)?;
    }
    Ok(Geometry::Unstructured {
        points,
        types,
        offsets,
        conn,
        faces,
    })
}

/// Polyhedron records (type 42) hold a face stream: nFaces, (nPts, ids…)…. Returns the new
/// offsets and connectivity (a polyhedron's distinct point ids, sorted) and each cell's face
/// stream (empty for other cells).
fn split_polyhedra(
    c: &Cur<'_>,
    types: &[u8],
    offsets: &[usize],
    conn: &[u64],
) -> Result<(CellList, Vec<Vec<u64>>), InputError> {
    c.reserve(
        32 * types.len() as u64 + 16 * conn.len() as u64,
        &format!("the face streams of {} cells", types.len()),
    )?;
    let mut faces = vec![Vec::new(); types.len()];
    let mut new_conn = Vec::with_capacity(conn.len());
    let mut new_off = Vec::with_capacity(offsets.len());
    new_off.push(0);
    for (i, t) in types.iter().enumerate() {
        let rec = &conn[offsets[i]..offsets[i + 1]];
        if *t == 42 {
            let mut ids: Vec<u64> = Vec::new();
            let mut j = 1usize;
            let nf = *rec.first().unwrap_or(&0) as usize;
            for _ in 0..nf {
                let k = *rec
                    .get(j)
                    .ok_or_else(|| c.err_at(0, format!("polyhedron cell {i}: the face stream is short")))?
                    as usize;
                let f = rec
                    .get(j + 1..j + 1 + k)
                    .ok_or_else(|| c.err_at(0, format!("polyhedron cell {i}: a face runs past the record")))?;
                ids.extend_from_slice(f);
                j += 1 + k;
            }
            faces[i] = rec.to_vec();
            ids.sort_unstable();
            ids.dedup();
            new_conn.extend_from_slice(&ids);
        } else {
            new_conn.extend_from_slice(rec);
        }
        new_off.push(new_conn.len());
    }
    Ok(((new_off, new_conn), faces))
}

fn read_field_arrays(c: &mut Cur<'_>, n: u64) -> Result<Vec<Array>, InputError> {
    let n = c.check(n, 8, 1 << 16, "field arrays")?;
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let at = c.pos;
        let name = c.need("an array name")?.to_string();
        let comps = c.count("the number of components")?;
        let tuples = c.count("the number of tuples")?;
        let t = c.need("the data type")?;
        if comps == 0 || comps > 1024 {
            return Err(c.err_at(at, format!("array '{name}' has {comps} components")));
        }
        let total = comps
            .checked_mul(tuples)
            .ok_or_else(|| c.err_at(at, "array size overflows"))?;
        let values = c.values(total, t, &format!("array '{name}'"))?;
        out.push(Array {
            name,
            comps: comps as usize,
            values,
        });
    }
    Ok(out)
}
