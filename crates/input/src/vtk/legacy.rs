//! Legacy `.vtk` files (versions 2.0 to 5.1), ASCII and BINARY (big-endian): STRUCTURED_POINTS,
//! RECTILINEAR_GRID, STRUCTURED_GRID, UNSTRUCTURED_GRID (with polyhedra in the 4.x stream form
//! and 5.1 OFFSETS/CONNECTIVITY), POLYDATA polygons; CELL_DATA and POINT_DATA as SCALARS,
//! VECTORS, NORMALS, TENSORS and FIELD arrays; a dataset-level FIELD (TimeValue) anywhere.
//!
//! Invariant: every count is checked against the limits and the bytes left before anything is
//! allocated; errors give the byte offset for binary files and the line for ASCII ones.
//! Values are converted to f64 as stored (no units are implied by the format).
use super::data::{Array, DataSet, Geometry};
use crate::{InputError, Limits, Place};
use std::path::Path;

struct Cur<'a> {
    path: &'a Path,
    d: &'a [u8],
    pos: usize,
    binary: bool,
    limits: Limits,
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
        Ok(v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
    }
}

/// Parses a legacy VTK file from its bytes.
pub fn parse(path: &Path, d: &[u8], limits: &Limits) -> Result<DataSet, InputError> {
    let mut c = Cur {
        path,
        d,
        pos: 0,
        binary: false,
        limits: *limits,
    };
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
    let at = c.pos;
    let kind = c.need("the dataset type")?;
    let mut time = None;
    let mut dims = None;
    let (mut origin, mut spacing) = ([0.0; 3], [1.0; 3]);
    let mut coords: [Option<Vec<f64>>; 3] = [None, None, None];
    let mut points: Option<Vec<[f64; 3]>> = None;
    let mut cells: Option<(Vec<usize>, Vec<u64>)> = None; // offsets, conn (with polyhedron streams inline)
    let mut types: Option<Vec<u8>> = None;
    let mut polys: Option<Vec<Vec<u64>>> = None;
    let mut cell_data = Vec::new();
    let mut point_data = Vec::new();
    // Which attribute section we are in: (is_cell, count)
    let mut section: Option<(bool, u64)> = None;
    let mut v5_offsets: Option<Vec<u64>> = None;
    let mut types_at = 0usize;
    loop {
        let at = c.pos;
        let Some(kw) = c.token() else { break };
        match kw {
            "FIELD" if section.is_none() => {
                let _name = c.need("the field name")?;
                let n = c.count("the number of arrays")?;
                for a in read_field_arrays(&mut c, n)? {
                    if a.name == "TimeValue" {
                        time = a.values.first().copied();
                    }
                }
            }
            "DIMENSIONS" => {
                let d = [c.count("nx")?, c.count("ny")?, c.count("nz")?];
                let total = d.iter().try_fold(1u64, |a, &b| a.checked_mul(b)).unwrap_or(u64::MAX);
                if d.contains(&0) || total > limits.max_mesh_items {
                    return Err(InputError::Limit {
                        path: path.into(),
                        place: c.place(at),
                        message: format!("DIMENSIONS {} {} {}", d[0], d[1], d[2]),
                        limit: limits.max_mesh_items,
                    });
                }
                dims = Some([d[0] as usize, d[1] as usize, d[2] as usize]);
            }
            "ORIGIN" => origin = [c.number("origin x")?, c.number("origin y")?, c.number("origin z")?],
            "SPACING" | "ASPECT_RATIO" => {
                spacing = [c.number("spacing x")?, c.number("spacing y")?, c.number("spacing z")?]
            }
            "X_COORDINATES" | "Y_COORDINATES" | "Z_COORDINATES" => {
                let axis = (kw.as_bytes()[0] - b'X') as usize;
                let n = c.count("the number of coordinates")?;
                let t = c.need("the coordinate type")?;
                let n = c.check(n, 1, limits.max_mesh_items, "coordinates")? as u64;
                coords[axis] = Some(c.values(n, t, kw)?);
            }
            "POINTS" => points = Some(c.points("POINTS")?),
            "CELLS" if version >= 5.0 => {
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
                v5_offsets = Some(off);
                cells = Some((Vec::new(), conn));
            }
            "CELLS" => {
                let n = c.count("the number of cells")?;
                let size = c.count("the cell list size")?;
                let n = c.check(n, 4, limits.max_mesh_items, "cells")?;
                let list = c.ids(size, "int", "the cell list")?;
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
                cells = Some((offsets, conn));
            }
            "CELL_TYPES" => {
                types_at = at;
                let n = c.count("the number of cell types")?;
                let v = c.ids(n, "int", "cell types")?;
                types = Some(v.into_iter().map(|x| x.min(255) as u8).collect());
            }
            "POLYGONS" => {
                let n = c.count("the number of polygons")?;
                let size = c.count("the polygon list size")?;
                let n = c.check(n, 4, limits.max_mesh_items, "polygons")?;
                let list = c.ids(size, "int", "the polygon list")?;
                let mut out = Vec::with_capacity(n);
                let mut i = 0usize;
                for p in 0..n {
                    let k = *list
                        .get(i)
                        .ok_or_else(|| c.err_at(at, format!("the polygon list ends before polygon {p}")))?
                        as usize;
                    let end = i
                        .checked_add(1 + k)
                        .filter(|&e| e <= list.len())
                        .ok_or_else(|| c.err_at(at, format!("polygon {p} runs past the end of the list")))?;
                    out.push(list[i + 1..end].to_vec());
                    i = end;
                }
                polys = Some(out);
            }
            "VERTICES" | "LINES" | "TRIANGLE_STRIPS" => {
                let _n = c.count("a count")?;
                let size = c.count("a list size")?;
                c.ids(size, "int", kw)?;
            }
            "CELL_DATA" | "POINT_DATA" => section = Some((kw == "CELL_DATA", c.count("the number of tuples")?)),
            "METADATA" => {
                // Skip the rest of this line, then to the next blank line.
                c.line();
                loop {
                    let l = c.line();
                    if l.trim().is_empty() || c.pos >= c.d.len() {
                        break;
                    }
                }
            }
            "SCALARS" | "VECTORS" | "NORMALS" | "TENSORS" | "FIELD" => {
                let Some((is_cell, n)) = section else {
                    return Err(c.err_at(at, format!("{kw} before CELL_DATA or POINT_DATA")));
                };
                let arrays = if kw == "FIELD" {
                    let _name = c.need("the field name")?;
                    let k = c.count("the number of arrays")?;
                    read_field_arrays(&mut c, k)?
                } else {
                    let name = c.need("the array name")?.to_string();
                    let t = c.need("the data type")?;
                    let comps = match kw {
                        "SCALARS" => {
                            // An optional component count on the same line, then an optional
                            // LOOKUP_TABLE line.
                            let rest = c.line();
                            let comps = match rest.split_ascii_whitespace().next() {
                                Some(k) => {
                                    k.parse::<usize>().ok().filter(|k| (1..=4).contains(k)).ok_or_else(|| {
                                        c.err_at(at, format!("SCALARS {name}: '{k}' is not a component count 1..4"))
                                    })?
                                }
                                None => 1,
                            };
                            let save = c.pos;
                            if c.token() == Some("LOOKUP_TABLE") {
                                c.need("the lookup table name")?;
                            } else {
                                c.pos = save;
                            }
                            comps
                        }
                        "TENSORS" => 9,
                        _ => 3,
                    };
                    let total = n.checked_mul(comps as u64).ok_or_else(|| c.err("array too large"))?;
                    vec![Array {
                        name,
                        comps,
                        values: c.values(total, t, kw)?,
                    }]
                };
                for a in arrays {
                    if a.tuples() as u64 != n {
                        return Err(c.err_at(
                            at,
                            format!("array '{}' has {} tuples but the section has {n}", a.name, a.tuples()),
                        ));
                    }
                    if is_cell {
                        cell_data.push(a);
                    } else {
                        point_data.push(a);
                    }
                }
            }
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
                        "unexpected keyword '{}' in a {kind} file",
                        other.chars().take(40).collect::<String>()
                    ),
                ));
            }
        }
    }
    let missing = |what: &str| c.err_at(c.d.len(), format!("the {kind} data set has no {what}"));
    let geometry = match kind {
        "STRUCTURED_POINTS" => Geometry::Image {
            dims: dims.ok_or_else(|| missing("DIMENSIONS"))?,
            origin,
            spacing,
        },
        "RECTILINEAR_GRID" => {
            let [x, y, z] = coords;
            let g = Geometry::Rectilinear {
                coords: [
                    x.ok_or_else(|| missing("X_COORDINATES"))?,
                    y.ok_or_else(|| missing("Y_COORDINATES"))?,
                    z.ok_or_else(|| missing("Z_COORDINATES"))?,
                ],
            };
            if let (Some(d), Geometry::Rectilinear { coords }) = (dims, &g) {
                if d != [coords[0].len(), coords[1].len(), coords[2].len()] {
                    return Err(c.err_at(0, "DIMENSIONS disagree with the coordinate counts"));
                }
            }
            g
        }
        "STRUCTURED_GRID" => {
            let dims = dims.ok_or_else(|| missing("DIMENSIONS"))?;
            let points = points.ok_or_else(|| missing("POINTS"))?;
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
        "UNSTRUCTURED_GRID" => {
            let points = points.ok_or_else(|| missing("POINTS"))?;
            let types = types.ok_or_else(|| missing("CELL_TYPES"))?;
            if version >= 5.0 && types.contains(&42) {
                return Err(c.unsupported(
                    types_at,
                    "polyhedra in a version 5 legacy file; write the data as .vtu (XML) or legacy 4.2".into(),
                ));
            }
            let (mut offsets, mut conn) = cells.ok_or_else(|| missing("CELLS"))?;
            if let Some(off) = v5_offsets {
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
                    types_at,
                    format!(
                        "{} cells in CELLS but {} in CELL_TYPES",
                        offsets.len().saturating_sub(1),
                        types.len()
                    ),
                ));
            }
            // Polyhedron records (type 42) hold a face stream: nFaces, (nPts, ids…)…
            let mut faces = Vec::new();
            if types.contains(&42) {
                faces = vec![Vec::new(); types.len()];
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
                            let f = rec.get(j + 1..j + 1 + k).ok_or_else(|| {
                                c.err_at(0, format!("polyhedron cell {i}: a face runs past the record"))
                            })?;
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
                conn = new_conn;
                offsets = new_off;
            }
            Geometry::Unstructured {
                points,
                types,
                offsets,
                conn,
                faces,
            }
        }
        "POLYDATA" => Geometry::Poly {
            points: points.ok_or_else(|| missing("POINTS"))?,
            polys: polys.unwrap_or_default(),
        },
        other => return Err(c.unsupported(at, format!("DATASET {other}"))),
    };
    Ok(DataSet {
        geometry,
        cell_data,
        point_data,
        time,
    })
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
