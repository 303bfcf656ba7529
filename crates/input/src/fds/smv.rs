//! Parser of the FDS `.smv` index file (FDS 6.7–6.9 and master forms).
//!
//! Role: turn the text index into plain data ([`Smv`]): meshes with their node lists, obstructions,
//! vents, surfaces, and every output entry (slices, SMOKE3D, Plot3D) with its file name, quantity
//! and units, plus the obstruction/vent events appended while FDS runs.
//!
//! Invariants: every parsed item keeps the 1-based line it came from; mesh numbers on output
//! entries are 1-based GRID positions and are checked to exist; node coordinates are checked
//! finite and strictly increasing; counts are checked against the lines left before anything is
//! allocated. Lengths are in m, times in s, as FDS writes them.
//!
//! Line rules (see `shared/formats/fds.md` §2): a keyword starts in column 1 and is matched on its
//! whole first token. Known keywords consume exactly their data lines. Lines of keywords this
//! parser does not need are skipped: indented lines, blank lines, and column-1 lines whose first
//! character is a letter, a digit, a sign or a point. Anything else in column 1 (`@`, `{`, a
//! replacement character from bytes that are not text, …), or a control character anywhere, is
//! garbage and an error with its line number. Data lines of the keywords read here must parse.
use crate::error::{InputError, Limits, Place};
use std::path::{Path, PathBuf};

/// Largest `.smv` accepted (bytes). Real `.smv` files are KB to tens of MB.
pub const MAX_SMV_BYTES: u64 = 1 << 30;

/// One `SURFACE` block.
#[derive(Debug, Clone, PartialEq)]
pub struct SmvSurface {
    /// Surface name (`INERT`, `OPEN`, …), trimmed.
    pub name: String,
    /// Smokeview surface type (first integer of the third line; 2 for OPEN, −2 for MIRROR).
    pub surf_type: i64,
    /// Colour, RGB 0..1.
    pub rgb: Option<[f32; 3]>,
    /// Line of the `SURFACE` keyword.
    pub line: usize,
}

/// One obstruction piece of one mesh (`OBST` block, real-space and index-space lines).
#[derive(Debug, Clone, PartialEq)]
pub struct SmvObst {
    /// Real-space box `x1 x2 y1 y2 z1 z2` (m).
    pub xb: [f64; 6],
    /// FDS ordinal (negative for pieces carved by HOLEs).
    pub ordinal: i64,
    /// Surface index of each face, order −x, +x, −y, +y, −z, +z.
    pub surfaces: [i64; 6],
    /// The `! ID` suffix (FDS 6.9.1+), if present.
    pub id: Option<String>,
    /// Node index bounds `i1 i2 j1 j2 k1 k2` (the block spans cells i1+1..i2 in FDS numbering).
    pub ijk: [i64; 6],
    /// Colour index (−1 SURF colours, −2 invisible, −3 explicit RGBA, ≥0 palette).
    pub colour_index: i64,
    /// Block type.
    pub block_type: i64,
    /// Explicit colour when `colour_index == -3`.
    pub rgba: Option<[f32; 4]>,
    /// Line of the real-space line.
    pub line: usize,
    /// Line of the index-space line.
    pub index_line: usize,
}

/// One vent of one mesh (`VENT` block).
#[derive(Debug, Clone, PartialEq)]
pub struct SmvVent {
    /// Real-space box (m); one extent is zero for a planar vent.
    pub xb: [f64; 6],
    /// FDS ordinal.
    pub ordinal: i64,
    /// Surface index (into [`Smv::surfaces`]).
    pub surface: i64,
    /// True for the FDS-generated exterior patches (the last `N_dummy` lines).
    pub dummy: bool,
    /// Node index bounds.
    pub ijk: [i64; 6],
    /// Colour index (negative for OPEN/MIRROR vents, ±99 default colour).
    pub colour_index: i64,
    /// Vent type (0 solid, 2 outline, −2 hidden).
    pub vent_type: i64,
    /// Line of the real-space line.
    pub line: usize,
}

/// One mesh (`GRID` block and what follows it).
#[derive(Debug, Clone, PartialEq)]
pub struct SmvMesh {
    /// Mesh ID (need not be unique).
    pub id: String,
    /// Cells per axis (IBAR, JBAR, KBAR).
    pub cells: [usize; 3],
    /// `PDIM` bounds `xs xf ys yf zs zf` (m), if given.
    pub pdim: Option<[f64; 6]>,
    /// Node coordinates per axis from TRNX/TRNY/TRNZ (m), empty when the block is absent.
    pub nodes: [Vec<f64>; 3],
    /// Obstructions of this mesh.
    pub obsts: Vec<SmvObst>,
    /// Vents of this mesh.
    pub vents: Vec<SmvVent>,
    /// Line of the `GRID` keyword.
    pub line: usize,
    /// Line of each TRN keyword (0 where absent).
    pub trn_lines: [usize; 3],
}

/// Kind of slice entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SliceKind {
    /// `SLCF`: node-centred.
    Node,
    /// `SLCC`: cell-centred.
    Cell,
    /// `SLCT`: terrain-following (not used for 3-D work).
    Terrain,
    /// `BNDS`: geometry slice (not used).
    Geometry,
}

impl SliceKind {
    /// The keyword.
    pub fn keyword(self) -> &'static str {
        match self {
            SliceKind::Node => "SLCF",
            SliceKind::Cell => "SLCC",
            SliceKind::Terrain => "SLCT",
            SliceKind::Geometry => "BNDS",
        }
    }
}

/// One slice entry (one file of one mesh).
#[derive(Debug, Clone, PartialEq)]
pub struct SliceEntry {
    /// Keyword kind.
    pub kind: SliceKind,
    /// 1-based mesh number.
    pub mesh: usize,
    /// `%ID`, if present.
    pub id: Option<String>,
    /// `&` index bounds `i1 i2 j1 j2 k1 k2`, if present.
    pub bounds: Option<[i64; 6]>,
    /// Ordinal of the `&SLCF` line (tail after `!`), if present.
    pub slcf_index: Option<i64>,
    /// Cell-centred flag from the tail, if present.
    pub cc_flag: Option<i64>,
    /// Data file name as written.
    pub file: String,
    /// Quantity label.
    pub label: String,
    /// Short label.
    pub short_label: String,
    /// Units.
    pub units: String,
    /// Line of the keyword.
    pub line: usize,
}

impl SliceEntry {
    /// True when the `.smv` bounds span all three axes (a 3-D slice). `None` when the line has
    /// no bounds (then the file header decides).
    pub fn is_3d(&self) -> Option<bool> {
        self.bounds.map(|b| b[0] < b[1] && b[2] < b[3] && b[4] < b[5])
    }
}

/// Keyword of a SMOKE3D entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Smoke3dKeyword {
    /// `SMOKF3D` (Fortran records).
    F,
    /// `SMOKG3D` (Fortran records, FDS ≤ 6.7.5 for TEMPERATURE / CO₂).
    G,
    /// `SMOKE3D` (C-written by smokezip, no record markers; not read).
    Plain,
}

/// One SMOKE3D entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoke3dEntry {
    /// Keyword.
    pub keyword: Smoke3dKeyword,
    /// 1-based mesh number.
    pub mesh: usize,
    /// Mass extinction coefficient on the line (m²/kg), if present.
    pub mass_extinction: Option<f64>,
    /// File name.
    pub file: String,
    /// Quantity label.
    pub label: String,
    /// Short label.
    pub short_label: String,
    /// Units.
    pub units: String,
    /// Line of the keyword.
    pub line: usize,
}

/// One Plot3D entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Plot3dEntry {
    /// Dump time (s).
    pub time: f64,
    /// 1-based mesh number.
    pub mesh: usize,
    /// File name.
    pub file: String,
    /// The five quantities: (label, short label, units).
    pub quantities: Vec<(String, String, String)>,
    /// Line of the keyword.
    pub line: usize,
}

/// An obstruction or vent appearing / disappearing during the run.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectEvent {
    /// The keyword (`HIDE_OBST`, `SHOW_OBST`, `OPEN_VENT`, `CLOSE_VENT`).
    pub keyword: String,
    /// 1-based mesh number.
    pub mesh: usize,
    /// 1-based obstruction / vent number within that mesh.
    pub number: i64,
    /// Time (s).
    pub time: f64,
    /// Line of the keyword.
    pub line: usize,
}

/// Everything read from a `.smv` file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Smv {
    /// The `.smv` file.
    pub path: PathBuf,
    /// `TITLE`.
    pub title: Option<String>,
    /// `CHID`.
    pub chid: Option<String>,
    /// The `FDSVERSION` (or `VERSION`) line as written.
    pub version: Option<String>,
    /// (major, minor, patch) parsed from the version line.
    pub version_numbers: Option<(u32, u32, u32)>,
    /// `NMESHES` value and its line.
    pub nmeshes: Option<(usize, usize)>,
    /// `TIMES` (T_BEGIN, T_END).
    pub times: Option<(f64, f64)>,
    /// Surfaces in file order (OBST/VENT surface indices refer to this order).
    pub surfaces: Vec<SmvSurface>,
    /// Meshes in GRID order.
    pub meshes: Vec<SmvMesh>,
    /// Slice entries.
    pub slices: Vec<SliceEntry>,
    /// SMOKE3D entries.
    pub smoke3d: Vec<Smoke3dEntry>,
    /// Plot3D entries.
    pub plot3d: Vec<Plot3dEntry>,
    /// `HIDE_OBST`/`SHOW_OBST` events.
    pub obst_events: Vec<ObjectEvent>,
    /// `OPEN_VENT`/`CLOSE_VENT` events.
    pub vent_events: Vec<ObjectEvent>,
}

impl Smv {
    /// Folder the data files are relative to.
    pub fn dir(&self) -> PathBuf {
        self.path.parent().map(Path::to_path_buf).unwrap_or_default()
    }
    /// Full path of a data file named by the `.smv`.
    pub fn file_path(&self, name: &str) -> PathBuf {
        self.dir().join(name)
    }
    /// Version string `FDS a.b.c` (or `FDS (unknown version)`).
    pub fn format_name(&self) -> String {
        match self.version_numbers {
            Some((a, b, c)) => format!("FDS {a}.{b}.{c}"),
            None => "FDS (unknown version)".to_string(),
        }
    }
}

/// Parses `FDS6.7.9-…`, `FDS-6.9.1-…`, `6.7.5` etc. into numbers.
pub fn parse_version(s: &str) -> Option<(u32, u32, u32)> {
    let b = s.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() {
            let rest = &s[i..];
            let mut parts = rest.splitn(3, '.');
            let a = parts.next()?.parse().ok();
            let bb = parts.next().and_then(|p| p.parse().ok());
            let c = parts.next().map(|p| {
                let d: String = p.chars().take_while(|c| c.is_ascii_digit()).collect();
                d.parse().ok()
            });
            if let (Some(a), Some(bb), Some(Some(c))) = (a, bb, c) {
                return Some((a, bb, c));
            }
            return None;
        }
        i += 1;
    }
    None
}

struct Lines<'a> {
    path: &'a Path,
    lines: Vec<&'a str>,
    pos: usize,
}

impl<'a> Lines<'a> {
    /// Next line with its 1-based number.
    fn next(&mut self) -> Option<(usize, &'a str)> {
        let l = self.lines.get(self.pos)?;
        self.pos += 1;
        Some((self.pos, l))
    }
    fn remaining(&self) -> usize {
        self.lines.len().saturating_sub(self.pos)
    }
    fn data(&mut self, what: &str, kw: &str, kw_line: usize) -> Result<(usize, &'a str), InputError> {
        match self.next() {
            Some((n, l)) => {
                check_chars(self.path, n, l)?;
                Ok((n, l))
            }
            None => Err(InputError::malformed(
                self.path,
                Place::Line(self.lines.len() + 1),
                format!("file ends where {what} of {kw} (line {kw_line}) was expected; the .smv is truncated"),
            )),
        }
    }
    fn err(&self, line: usize, msg: impl Into<String>) -> InputError {
        InputError::malformed(self.path, Place::Line(line), msg)
    }
}

fn check_chars(path: &Path, n: usize, l: &str) -> Result<(), InputError> {
    if let Some(c) = l.chars().find(|c| c.is_control() && *c != '\t') {
        return Err(InputError::malformed(
            path,
            Place::Line(n),
            format!(
                "garbage: control character U+{:04X} in a text line; expected .smv text",
                c as u32
            ),
        ));
    }
    Ok(())
}

/// A column-1 token of a keyword this parser skips, or of a data line of one (FDS writes a few
/// data lines unindented: the version string, `Revisio…`, negative RAMP values).
fn is_keyword_like(t: &str) -> bool {
    t.chars().next().is_some_and(|ch| ch.is_ascii_alphabetic())
}

fn is_number_like(t: &str) -> bool {
    t.chars()
        .next()
        .is_some_and(|ch| ch.is_ascii_digit() || matches!(ch, '-' | '+' | '.'))
}

fn show(s: &str) -> String {
    let t: String = s.trim().chars().take(60).collect();
    format!("'{t}'")
}

fn ints(lines: &Lines, n: usize, line: &str, min: usize, what: &str) -> Result<Vec<i64>, InputError> {
    let v: Result<Vec<i64>, _> = line.split_whitespace().map(str::parse::<i64>).collect();
    match v {
        Ok(v) if v.len() >= min => Ok(v),
        _ => Err(lines.err(n, format!("expected {what} ({min} integers), found {}", show(line)))),
    }
}

fn floats(lines: &Lines, n: usize, line: &str, min: usize, what: &str) -> Result<Vec<f64>, InputError> {
    let v: Result<Vec<f64>, _> = line.split_whitespace().take(min).map(str::parse::<f64>).collect();
    match v {
        Ok(v) if v.len() >= min && v.iter().all(|x| x.is_finite()) => Ok(v),
        _ => Err(lines.err(n, format!("expected {what} ({min} numbers), found {}", show(line)))),
    }
}

fn tok_int(lines: &Lines, n: usize, t: Option<&str>, what: &str, line: &str) -> Result<i64, InputError> {
    t.and_then(|t| t.parse::<i64>().ok())
        .ok_or_else(|| lines.err(n, format!("expected {what} (an integer), found {}", show(line))))
}

fn tok_float(lines: &Lines, n: usize, t: Option<&str>, what: &str, line: &str) -> Result<f64, InputError> {
    t.and_then(|t| t.parse::<f64>().ok())
        .filter(|x| x.is_finite())
        .ok_or_else(|| lines.err(n, format!("expected {what} (a number), found {}", show(line))))
}

fn count(lines: &Lines, n: usize, v: i64, per: usize, what: &str) -> Result<usize, InputError> {
    if v < 0 {
        return Err(lines.err(n, format!("{what} count {v} is negative")));
    }
    let need = (v as u64).saturating_mul(per as u64);
    if need > lines.remaining() as u64 {
        return Err(lines.err(
            n,
            format!(
                "{what} count {v} needs {need} more lines but only {} are left; the .smv is truncated or the count is wrong",
                lines.remaining()
            ),
        ));
    }
    Ok(v as usize)
}

fn mesh_number(lines: &Lines, n: usize, t: Option<&str>, line: &str) -> Result<usize, InputError> {
    let v = tok_int(lines, n, t, "a mesh number", line)?;
    if v < 1 {
        return Err(lines.err(n, format!("mesh number {v} must be 1 or more")));
    }
    Ok(v as usize)
}

/// Reads and parses a `.smv` file.
pub fn parse_smv_file(path: &Path, limits: &Limits) -> Result<Smv, InputError> {
    let meta = std::fs::metadata(path).map_err(|e| InputError::io(path, e))?;
    if meta.len() > MAX_SMV_BYTES {
        return Err(InputError::Limit {
            path: path.to_path_buf(),
            place: Place::File,
            message: format!("the .smv has {} bytes", meta.len()),
            limit: MAX_SMV_BYTES,
        });
    }
    let bytes = std::fs::read(path).map_err(|e| InputError::io(path, e))?;
    let text = String::from_utf8_lossy(&bytes);
    parse_smv(path, &text, limits)
}

/// Parses `.smv` text; `path` is used for messages and to resolve data files.
pub fn parse_smv(path: &Path, text: &str, limits: &Limits) -> Result<Smv, InputError> {
    let mut lines = Lines {
        path,
        lines: text.split('\n').map(|l| l.strip_suffix('\r').unwrap_or(l)).collect(),
        pos: 0,
    };
    // A trailing newline leaves one empty last element: harmless.
    let mut smv = Smv {
        path: path.to_path_buf(),
        ..Smv::default()
    };
    if text.trim().is_empty() {
        return Err(InputError::malformed(
            path,
            Place::File,
            "the .smv is empty; expected FDS index text (a run that never started?)",
        ));
    }
    while let Some((n, line)) = lines.next() {
        check_chars(path, n, line)?;
        if line.trim().is_empty() || line.starts_with(' ') || line.starts_with('\t') {
            continue;
        }
        let mut toks = line.split_whitespace();
        let kw = toks.next().unwrap_or("");
        match kw {
            "FDSVERSION" | "VERSION" => {
                let (_, v) = lines.data("the version line", kw, n)?;
                smv.version = Some(v.trim().to_string());
                smv.version_numbers = parse_version(v.trim());
            }
            "TITLE" => {
                let (_, v) = lines.data("the title", kw, n)?;
                smv.title = Some(v.trim().to_string());
            }
            "CHID" => {
                let (_, v) = lines.data("the job id", kw, n)?;
                smv.chid = Some(v.trim().to_string());
            }
            "REVISION" | "INPF" | "ENDF" | "XYZ" | "SURFDEF" => {
                lines.data("its data line", kw, n)?;
            }
            "NMESHES" => {
                let (m, v) = lines.data("the mesh count", kw, n)?;
                let c = ints(&lines, m, v, 1, "the mesh count")?[0];
                if c < 1 {
                    return Err(lines.err(m, format!("NMESHES is {c}; expected 1 or more")));
                }
                smv.nmeshes = Some((c as usize, n));
            }
            "TIMES" => {
                let (m, v) = lines.data("T_BEGIN T_END", kw, n)?;
                let f = floats(&lines, m, v, 2, "T_BEGIN T_END")?;
                smv.times = Some((f[0], f[1]));
            }
            "SURFACE" => smv.surfaces.push(parse_surface(&mut lines, n)?),
            "GRID" => smv.meshes.push(parse_grid(&mut lines, limits, n, line)?),
            "PDIM" => {
                let (m, v) = lines.data("the mesh bounds", kw, n)?;
                let f = floats(&lines, m, v, 6, "XS XF YS YF ZS ZF")?;
                let mesh = last_mesh(&mut smv, &lines, n, kw)?;
                mesh.pdim = Some([f[0], f[1], f[2], f[3], f[4], f[5]]);
            }
            "TRNX" | "TRNY" | "TRNZ" => parse_trn(&mut smv, &mut lines, n, kw)?,
            "OBST" => parse_obst(&mut smv, &mut lines, n)?,
            "VENT" => parse_vent(&mut smv, &mut lines, n)?,
            "SLCF" | "SLCC" | "SLCT" | "BNDS" => smv.slices.push(parse_slice(&mut lines, n, kw, line)?),
            "SMOKF3D" | "SMOKG3D" | "SMOKE3D" => smv.smoke3d.push(parse_smoke3d(&mut lines, n, kw, line, toks)?),
            "PL3D" => smv.plot3d.push(parse_plot3d(&mut lines, n, kw, line, toks)?),
            "HIDE_OBST" | "SHOW_OBST" | "OPEN_VENT" | "CLOSE_VENT" => {
                let ev = parse_event(&mut lines, n, kw, line, toks)?;
                if kw.ends_with("OBST") {
                    smv.obst_events.push(ev);
                } else {
                    smv.vent_events.push(ev);
                }
            }
            other => {
                if !(is_keyword_like(other) || is_number_like(other)) {
                    return Err(lines.err(n, format!("garbage: expected a keyword or data, found {}", show(line))));
                }
            }
        }
    }
    validate(&smv, path)?;
    Ok(smv)
}

/// `SURFACE` (line `n`): name, TMPM and emissivity, type / texture size / RGB, texture file.
fn parse_surface(lines: &mut Lines, n: usize) -> Result<SmvSurface, InputError> {
    let kw = "SURFACE";
    let (_, name) = lines.data("the surface name", kw, n)?;
    let (m1, l1) = lines.data("TMPM and emissivity", kw, n)?;
    floats(lines, m1, l1, 2, "TMPM and emissivity")?;
    let (m2, l2) = lines.data("type, texture size and RGB", kw, n)?;
    let f = floats(lines, m2, l2, 6, "surface type, texture width/height, R G B")?;
    lines.data("the texture file", kw, n)?;
    let rgb = [f[3] as f32, f[4] as f32, f[5] as f32];
    let ok = rgb.iter().all(|c| (0.0..=1.0).contains(c));
    Ok(SmvSurface {
        name: name.trim().to_string(),
        surf_type: f[0] as i64,
        rgb: ok.then_some(rgb),
        line: n,
    })
}

/// `GRID <id>` (line `n`): the cell counts, checked against the limits; nodes, obstructions and
/// vents follow in their own blocks.
fn parse_grid(lines: &mut Lines, limits: &Limits, n: usize, line: &str) -> Result<SmvMesh, InputError> {
    let kw = "GRID";
    let id = line[4..].trim().to_string();
    let (m, v) = lines.data("IBAR JBAR KBAR", kw, n)?;
    let c = ints(lines, m, v, 3, "IBAR JBAR KBAR")?;
    let mut cells = [0usize; 3];
    for a in 0..3 {
        if c[a] < 1 {
            return Err(lines.err(m, format!("GRID cell count {} on axis {a} must be 1 or more", c[a])));
        }
        cells[a] = c[a] as usize;
    }
    let items = (cells[0] as u64 + 1)
        .saturating_mul(cells[1] as u64 + 1)
        .saturating_mul(cells[2] as u64 + 1);
    if items > limits.max_mesh_items {
        return Err(InputError::Limit {
            path: lines.path.to_path_buf(),
            place: Place::Line(m),
            message: format!("GRID {} x {} x {} has {items} nodes", cells[0], cells[1], cells[2]),
            limit: limits.max_mesh_items,
        });
    }
    Ok(SmvMesh {
        id,
        cells,
        pdim: None,
        nodes: [Vec::new(), Vec::new(), Vec::new()],
        obsts: Vec::new(),
        vents: Vec::new(),
        line: n,
        trn_lines: [0; 3],
    })
}

/// `TRNX` / `TRNY` / `TRNZ` (line `n`): the stretching control points (skipped), then one
/// `index coordinate` line per node of the last GRID on that axis, strictly increasing.
fn parse_trn(smv: &mut Smv, lines: &mut Lines, n: usize, kw: &str) -> Result<(), InputError> {
    let axis = match kw {
        "TRNX" => 0,
        "TRNY" => 1,
        _ => 2,
    };
    let (m, v) = lines.data("the stretching control point count", kw, n)?;
    let noc = ints(lines, m, v, 1, "NOC")?[0];
    let noc = count(lines, m, noc, 1, "control point")?;
    for _ in 0..noc {
        lines.data("a control point line", kw, n)?;
    }
    let ncell = match smv.meshes.last() {
        Some(mesh) => mesh.cells[axis],
        None => return Err(lines.err(n, format!("{kw} before any GRID; expected GRID first"))),
    };
    count(lines, n, ncell as i64 + 1, 1, &format!("{kw} node"))?;
    let mut nodes = Vec::with_capacity(ncell + 1);
    for i in 0..=ncell {
        let (m, v) = lines.data("a node coordinate line", kw, n)?;
        let mut t = v.split_whitespace();
        let idx = tok_int(lines, m, t.next(), "the node index", v)?;
        if idx != i as i64 {
            return Err(lines.err(
                m,
                format!("{kw}: expected node index {i} (the GRID has {ncell} cells on this axis), found {idx}"),
            ));
        }
        let x = tok_float(lines, m, t.next(), "the node coordinate", v)?;
        if let Some(&prev) = nodes.last() {
            if x <= prev {
                return Err(lines.err(
                    m,
                    format!(
                        "{kw}: node coordinates out of order: node {i} is at {x} m, not above node {} at {prev} m; they must increase strictly",
                        i - 1
                    ),
                ));
            }
        }
        nodes.push(x);
    }
    let mesh = last_mesh(smv, lines, n, kw)?;
    mesh.nodes[axis] = nodes;
    mesh.trn_lines[axis] = n;
    Ok(())
}

/// `SLCF` / `SLCC` / `SLCT` / `BNDS` (line `n`): mesh, `%ID`, `&` bounds and `!` tail on the
/// keyword line, then the file name, labels and units (a geometry file first for BNDS).
fn parse_slice(lines: &mut Lines, n: usize, kw: &str, line: &str) -> Result<SliceEntry, InputError> {
    let kind = match kw {
        "SLCF" => SliceKind::Node,
        "SLCC" => SliceKind::Cell,
        "SLCT" => SliceKind::Terrain,
        _ => SliceKind::Geometry,
    };
    let (head, tail) = match line.split_once('!') {
        Some((h, t)) => (h, Some(t)),
        None => (line, None),
    };
    let (pre, bounds_s) = match head.split_once('&') {
        Some((p, b)) => (p, Some(b)),
        None => (head, None),
    };
    let mut pt = pre.split_whitespace().skip(1);
    let mesh = mesh_number(lines, n, pt.next(), line)?;
    let id = pre
        .split_whitespace()
        .find(|t| t.starts_with('%'))
        .map(|t| t[1..].to_string());
    let bounds = match bounds_s {
        Some(b) => {
            let v = ints(lines, n, b, 6, "six slice index bounds after '&'")?;
            Some([v[0], v[1], v[2], v[3], v[4], v[5]])
        }
        None => None,
    };
    let (mut slcf_index, mut cc_flag) = (None, None);
    if let Some(t) = tail {
        let v = ints(lines, n, t, 0, "integers after '!'")?;
        slcf_index = v.first().copied();
        cc_flag = v.get(1).copied();
    }
    if kind == SliceKind::Geometry {
        lines.data("the geometry file", kw, n)?;
    }
    let (_, file) = lines.data("the slice file name", kw, n)?;
    let (_, label) = lines.data("the quantity label", kw, n)?;
    let (_, short) = lines.data("the short label", kw, n)?;
    let (_, units) = lines.data("the units", kw, n)?;
    Ok(SliceEntry {
        kind,
        mesh,
        id,
        bounds,
        slcf_index,
        cc_flag,
        file: file.trim().to_string(),
        label: label.trim().to_string(),
        short_label: short.trim().to_string(),
        units: units.trim().to_string(),
        line: n,
    })
}

/// `SMOKF3D` / `SMOKG3D` / `SMOKE3D` (line `n`): mesh and optional mass extinction coefficient
/// (`toks`, after the keyword), then the file name, labels and units.
fn parse_smoke3d(
    lines: &mut Lines,
    n: usize,
    kw: &str,
    line: &str,
    mut toks: std::str::SplitWhitespace<'_>,
) -> Result<Smoke3dEntry, InputError> {
    let keyword = match kw {
        "SMOKF3D" => Smoke3dKeyword::F,
        "SMOKG3D" => Smoke3dKeyword::G,
        _ => Smoke3dKeyword::Plain,
    };
    let mesh = mesh_number(lines, n, toks.next(), line)?;
    let mass_extinction = match toks.next() {
        Some(t) => Some(tok_float(lines, n, Some(t), "the mass extinction coefficient", line)?),
        None => None,
    };
    let (_, file) = lines.data("the SMOKE3D file name", kw, n)?;
    let (_, label) = lines.data("the quantity label", kw, n)?;
    let (_, short) = lines.data("the short label", kw, n)?;
    let (_, units) = lines.data("the units", kw, n)?;
    Ok(Smoke3dEntry {
        keyword,
        mesh,
        mass_extinction,
        file: file.trim().to_string(),
        label: label.trim().to_string(),
        short_label: short.trim().to_string(),
        units: units.trim().to_string(),
        line: n,
    })
}

/// `PL3D` (line `n`): time and mesh (`toks`), then the file name and five quantities.
fn parse_plot3d(
    lines: &mut Lines,
    n: usize,
    kw: &str,
    line: &str,
    mut toks: std::str::SplitWhitespace<'_>,
) -> Result<Plot3dEntry, InputError> {
    let time = tok_float(lines, n, toks.next(), "the Plot3D time", line)?;
    let mesh = mesh_number(lines, n, toks.next(), line)?;
    let (_, file) = lines.data("the Plot3D file name", kw, n)?;
    let mut quantities = Vec::with_capacity(5);
    for _ in 0..5 {
        let (_, l) = lines.data("a Plot3D quantity label", kw, n)?;
        let (_, s) = lines.data("a Plot3D short label", kw, n)?;
        let (_, u) = lines.data("Plot3D units", kw, n)?;
        quantities.push((l.trim().to_string(), s.trim().to_string(), u.trim().to_string()));
    }
    Ok(Plot3dEntry {
        time,
        mesh,
        file: file.trim().to_string(),
        quantities,
        line: n,
    })
}

/// `HIDE_OBST` / `SHOW_OBST` / `OPEN_VENT` / `CLOSE_VENT` (line `n`): mesh (`toks`), then the
/// object number and time.
fn parse_event(
    lines: &mut Lines,
    n: usize,
    kw: &str,
    line: &str,
    mut toks: std::str::SplitWhitespace<'_>,
) -> Result<ObjectEvent, InputError> {
    let mesh = mesh_number(lines, n, toks.next(), line)?;
    let (m, v) = lines.data("the object number and time", kw, n)?;
    let mut t = v.split_whitespace();
    let number = tok_int(lines, m, t.next(), "the object number", v)?;
    let time = tok_float(lines, m, t.next(), "the event time", v)?;
    Ok(ObjectEvent {
        keyword: kw.to_string(),
        mesh,
        number,
        time,
        line: n,
    })
}

fn last_mesh<'s>(smv: &'s mut Smv, lines: &Lines, n: usize, kw: &str) -> Result<&'s mut SmvMesh, InputError> {
    smv.meshes
        .last_mut()
        .ok_or_else(|| lines.err(n, format!("{kw} before any GRID; expected GRID first")))
}

fn parse_obst(smv: &mut Smv, lines: &mut Lines, n: usize) -> Result<(), InputError> {
    let (m, v) = lines.data("the obstruction count", "OBST", n)?;
    let c = ints(lines, m, v, 1, "the obstruction count")?[0];
    let c = count(lines, m, c, 2, "obstruction")?;
    if smv.meshes.is_empty() {
        return Err(lines.err(n, "OBST before any GRID; expected GRID first"));
    }
    let mut obsts = Vec::with_capacity(c);
    for _ in 0..c {
        let (m, v) = lines.data("an obstruction real-space line", "OBST", n)?;
        let (nums, id) = match v.split_once('!') {
            Some((a, b)) => (a, Some(b.trim().to_string()).filter(|s| !s.is_empty())),
            None => (v, None),
        };
        let f = floats(lines, m, nums, 6, "x1 x2 y1 y2 z1 z2")?;
        let t: Vec<&str> = nums.split_whitespace().collect();
        let mut ints7 = [0i64; 7];
        for (k, slot) in ints7.iter_mut().enumerate() {
            *slot = tok_int(
                lines,
                m,
                t.get(6 + k).copied(),
                "the ordinal and six surface indices",
                v,
            )?;
        }
        obsts.push(SmvObst {
            xb: [f[0], f[1], f[2], f[3], f[4], f[5]],
            ordinal: ints7[0],
            surfaces: [ints7[1], ints7[2], ints7[3], ints7[4], ints7[5], ints7[6]],
            id,
            ijk: [0; 6],
            colour_index: -1,
            block_type: -1,
            rgba: None,
            line: m,
            index_line: 0,
        });
    }
    for o in obsts.iter_mut() {
        let (m, v) = lines.data("an obstruction index-space line", "OBST", n)?;
        let nums = v.split_once('!').map_or(v, |(a, _)| a);
        let t: Vec<&str> = nums.split_whitespace().collect();
        let mut iv = [0i64; 8];
        for (k, slot) in iv.iter_mut().enumerate() {
            *slot = tok_int(lines, m, t.get(k).copied(), "i1 i2 j1 j2 k1 k2 colour block-type", v)?;
        }
        o.ijk = [iv[0], iv[1], iv[2], iv[3], iv[4], iv[5]];
        o.colour_index = iv[6];
        o.block_type = iv[7];
        if iv[6] == -3 {
            let mut c = [0f32; 4];
            for (k, slot) in c.iter_mut().enumerate() {
                *slot = tok_float(lines, m, t.get(8 + k).copied(), "R G B alpha (colour index -3)", v)? as f32;
            }
            o.rgba = Some(c);
        }
        o.index_line = m;
    }
    if let Some(mesh) = smv.meshes.last_mut() {
        mesh.obsts.extend(obsts);
    }
    Ok(())
}

fn parse_vent(smv: &mut Smv, lines: &mut Lines, n: usize) -> Result<(), InputError> {
    let (m, v) = lines.data("the vent counts", "VENT", n)?;
    let c = ints(lines, m, v, 2, "N_total N_dummy")?;
    let total = count(lines, m, c[0], 2, "vent")?;
    if c[1] < 0 || c[1] > c[0] {
        return Err(lines.err(m, format!("dummy vent count {} must lie in 0..={}", c[1], c[0])));
    }
    let dummy_from = total - c[1] as usize;
    if smv.meshes.is_empty() {
        return Err(lines.err(n, "VENT before any GRID; expected GRID first"));
    }
    let mut vents = Vec::with_capacity(total);
    for k in 0..total {
        let (m, v) = lines.data("a vent real-space line", "VENT", n)?;
        let nums = v.split_once('!').map_or(v, |(a, _)| a);
        let f = floats(lines, m, nums, 6, "x1 x2 y1 y2 z1 z2")?;
        let t: Vec<&str> = nums.split_whitespace().collect();
        let ordinal = tok_int(lines, m, t.get(6).copied(), "the vent ordinal", v)?;
        let surface = tok_int(lines, m, t.get(7).copied(), "the vent surface index", v)?;
        vents.push(SmvVent {
            xb: [f[0], f[1], f[2], f[3], f[4], f[5]],
            ordinal,
            surface,
            dummy: k >= dummy_from,
            ijk: [0; 6],
            colour_index: 0,
            vent_type: 0,
            line: m,
        });
    }
    for vent in vents.iter_mut() {
        let (m, v) = lines.data("a vent index-space line", "VENT", n)?;
        let nums = v.split_once('!').map_or(v, |(a, _)| a);
        let t: Vec<&str> = nums.split_whitespace().collect();
        let mut iv = [0i64; 8];
        for (k, slot) in iv.iter_mut().enumerate() {
            *slot = tok_int(lines, m, t.get(k).copied(), "i1 i2 j1 j2 k1 k2 colour vent-type", v)?;
        }
        vent.ijk = [iv[0], iv[1], iv[2], iv[3], iv[4], iv[5]];
        vent.colour_index = iv[6];
        vent.vent_type = iv[7];
    }
    if let Some(mesh) = smv.meshes.last_mut() {
        mesh.vents.extend(vents);
    }
    Ok(())
}

fn validate(smv: &Smv, path: &Path) -> Result<(), InputError> {
    let err = |line: usize, msg: String| InputError::malformed(path, Place::Line(line), msg);
    if smv.meshes.is_empty() {
        return Err(InputError::malformed(
            path,
            Place::File,
            "no GRID block found; expected at least one mesh (is this an FDS .smv?)",
        ));
    }
    if let Some((nm, line)) = smv.nmeshes {
        if nm != smv.meshes.len() {
            return Err(err(
                line,
                format!(
                    "NMESHES says {nm} meshes but the file has {} GRID blocks; the .smv is inconsistent",
                    smv.meshes.len()
                ),
            ));
        }
    }
    let nm = smv.meshes.len();
    for (mi, mesh) in smv.meshes.iter().enumerate() {
        for a in 0..3 {
            if mesh.nodes[a].is_empty() {
                return Err(err(
                    mesh.line,
                    format!(
                        "mesh {} ('{}') has no {} block; expected node coordinates for every axis",
                        mi + 1,
                        mesh.id,
                        ["TRNX", "TRNY", "TRNZ"][a]
                    ),
                ));
            }
        }
        if let Some(p) = mesh.pdim {
            for a in 0..3 {
                let nodes = &mesh.nodes[a];
                let (lo, hi) = (nodes[0], nodes[nodes.len() - 1]);
                let tol = 1e-4 * (p[2 * a + 1] - p[2 * a]).abs().max(1.0);
                if (lo - p[2 * a]).abs() > tol || (hi - p[2 * a + 1]).abs() > tol {
                    return Err(err(
                        mesh.trn_lines[a],
                        format!(
                            "mesh {} ('{}'): {} nodes span {lo}..{hi} m but PDIM says {}..{} m",
                            mi + 1,
                            mesh.id,
                            ["TRNX", "TRNY", "TRNZ"][a],
                            p[2 * a],
                            p[2 * a + 1]
                        ),
                    ));
                }
            }
        }
        for o in &mesh.obsts {
            for a in 0..3 {
                let (i1, i2) = (o.ijk[2 * a], o.ijk[2 * a + 1]);
                let max = mesh.cells[a] as i64;
                if i1 < 0 || i2 > max || i1 > i2 {
                    return Err(err(
                        o.index_line,
                        format!(
                            "obstruction {} of mesh {} ('{}') spans node indices {i1}..{i2} on the {} axis, outside the mesh's 0..{max}; FDS clips every obstruction to its mesh, so the file is corrupt",
                            o.id.clone().unwrap_or_else(|| o.ordinal.to_string()),
                            mi + 1,
                            mesh.id,
                            ['x', 'y', 'z'][a]
                        ),
                    ));
                }
            }
        }
    }
    let check_mesh = |mesh: usize, line: usize| -> Result<(), InputError> {
        if mesh > nm {
            return Err(err(line, format!("mesh number {mesh} but the file has {nm} meshes")));
        }
        Ok(())
    };
    for s in &smv.slices {
        check_mesh(s.mesh, s.line)?;
        if let Some(b) = s.bounds {
            let c = smv.meshes[s.mesh - 1].cells;
            for a in 0..3 {
                if b[2 * a] < 0 || b[2 * a + 1] < b[2 * a] || b[2 * a + 1] > c[a] as i64 {
                    return Err(err(
                        s.line,
                        format!(
                            "slice bounds {:?} leave mesh {} (0..{} x 0..{} x 0..{} nodes)",
                            b, s.mesh, c[0], c[1], c[2]
                        ),
                    ));
                }
            }
        }
    }
    for s in &smv.smoke3d {
        check_mesh(s.mesh, s.line)?;
    }
    for s in &smv.plot3d {
        check_mesh(s.mesh, s.line)?;
    }
    for e in smv.obst_events.iter().chain(smv.vent_events.iter()) {
        check_mesh(e.mesh, e.line)?;
    }
    Ok(())
}
