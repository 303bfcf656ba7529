//! EnSight Gold geometry files: the header (node and element id modes, extents) and the parts,
//! unstructured (coordinates and element blocks) or structured (`block` curvilinear,
//! rectilinear or uniform, with iblanking, ghost flags and ranges).
//!
//! Invariants: connectivity is converted to 0-based indices into the part's own node list and
//! every index is checked against it; given or ignored ids are skipped (EnSight Gold
//! connectivity is by position in the part, never by id); counts are checked against the bytes
//! left and the limits, and charged to the ledger, before each array is read. Coordinates as
//! stored (f32; m for the solvers sightline reads).
use super::stream::Cursor;
use crate::{InputError, Place};

/// What an element is, for rays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// 0-D or 1-D (point, bar): ignored.
    Line,
    /// 2-D (tria, quad, n-sided): a boundary face.
    Surface,
    /// 3-D (tetra, pyramid, penta, hexa, n-faced): a cell.
    Volume,
}

/// One EnSight element type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ElemType {
    /// Its keyword, e.g. `hexa8`.
    pub name: &'static str,
    /// Nodes per element (0: given per element, `nsided`/`nfaced`).
    pub nodes: usize,
    /// Corner nodes (quadratic elements list their corners first).
    pub corners: usize,
    /// Point/line, surface or volume.
    pub shape: Shape,
    /// The VTK cell type of the corner cell (volume types), for the face tables.
    pub vtk: u8,
}

const fn t(name: &'static str, nodes: usize, corners: usize, shape: Shape, vtk: u8) -> ElemType {
    ElemType {
        name,
        nodes,
        corners,
        shape,
        vtk,
    }
}

/// Every element type of EnSight Gold (their ghost forms are `g_` + the name).
pub const TYPES: &[ElemType] = &[
    t("point", 1, 1, Shape::Line, 0),
    t("bar2", 2, 2, Shape::Line, 0),
    t("bar3", 3, 2, Shape::Line, 0),
    t("tria3", 3, 3, Shape::Surface, 0),
    t("tria6", 6, 3, Shape::Surface, 0),
    t("quad4", 4, 4, Shape::Surface, 0),
    t("quad8", 8, 4, Shape::Surface, 0),
    t("nsided", 0, 0, Shape::Surface, 0),
    t("tetra4", 4, 4, Shape::Volume, 10),
    t("tetra10", 10, 4, Shape::Volume, 10),
    t("pyramid5", 5, 5, Shape::Volume, 14),
    t("pyramid13", 13, 5, Shape::Volume, 14),
    t("penta6", 6, 6, Shape::Volume, 13),
    t("penta15", 15, 6, Shape::Volume, 13),
    t("hexa8", 8, 8, Shape::Volume, 12),
    t("hexa20", 20, 8, Shape::Volume, 12),
    t("nfaced", 0, 0, Shape::Volume, 42),
];

/// The element type of a keyword (`hexa8`, `g_hexa8`), and whether it is a ghost type.
pub fn elem_type(word: &str) -> Option<(&'static ElemType, bool)> {
    let w = word.to_ascii_lowercase();
    let (ghost, name) = match w.strip_prefix("g_") {
        Some(n) => (true, n.to_string()),
        None => (false, w),
    };
    TYPES.iter().find(|t| t.name == name).map(|t| (t, ghost))
}

/// How ids are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ids {
    /// `off`: not written.
    Off,
    /// `assign`: not written (the reader numbers them).
    Assign,
    /// `given`: written, used as labels.
    Given,
    /// `ignore`: written, not used.
    Ignore,
}

impl Ids {
    fn written(self) -> bool {
        matches!(self, Ids::Given | Ids::Ignore)
    }
}

/// One block of elements of one type.
#[derive(Debug, Clone, PartialEq)]
pub struct ElemBlock {
    /// The type.
    pub ty: &'static ElemType,
    /// A ghost block (`g_…`): not part of the domain.
    pub ghost: bool,
    /// Elements.
    pub count: usize,
    /// Node indices (0-based, into the part's nodes), `nodes` per element or as `sizes` say.
    pub conn: Vec<u32>,
    /// `nsided`: nodes per element; `nfaced`: faces per element.
    pub sizes: Vec<u32>,
    /// `nfaced`: nodes per face.
    pub face_sizes: Vec<u32>,
}

/// A structured part.
#[derive(Debug, Clone, PartialEq)]
pub struct Structured {
    /// Nodes per axis (i fastest).
    pub dims: [usize; 3],
    /// `curvilinear`, `rectilinear` or `uniform`.
    pub kind: &'static str,
    /// Rectilinear and uniform: coordinates along each axis.
    pub axes: Option<[Vec<f64>; 3]>,
    /// Iblank flag per node (0: blanked out).
    pub iblank: Option<Vec<i32>>,
    /// Ghost flag per cell (non-zero: a ghost cell).
    pub ghost: Option<Vec<i32>>,
}

impl Structured {
    /// Cells (products of `dims - 1`, axes of one node counting 1).
    pub fn cell_count(&self) -> usize {
        self.dims.iter().map(|&n| n.saturating_sub(1).max(1)).product()
    }
    /// Axes with more than one node.
    pub fn rank(&self) -> usize {
        self.dims.iter().filter(|&&n| n > 1).count()
    }
}

/// What a part holds.
#[derive(Debug, Clone, PartialEq)]
pub enum Body {
    /// Element blocks.
    Elements(Vec<ElemBlock>),
    /// A structured block.
    Block(Structured),
}

/// One part.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Its number.
    pub number: i64,
    /// Its description line.
    pub name: String,
    /// Node coordinates (empty for rectilinear and uniform blocks, which have `axes`).
    pub coords: [Vec<f32>; 3],
    /// Elements or block.
    pub body: Body,
    /// Where the part starts.
    pub place: Place,
}

impl Part {
    /// Nodes.
    pub fn node_count(&self) -> usize {
        match &self.body {
            Body::Block(s) => s.dims.iter().product(),
            Body::Elements(_) => self.coords[0].len(),
        }
    }
    /// Coordinates of node `i`.
    pub fn point(&self, i: usize) -> [f64; 3] {
        if let Body::Block(Structured {
            axes: Some(a), dims, ..
        }) = &self.body
        {
            let (x, r) = (i % dims[0], i / dims[0]);
            let (y, z) = (r % dims[1], r / dims[1]);
            return [a[0][x], a[1][y], a[2][z]];
        }
        [
            self.coords[0][i] as f64,
            self.coords[1][i] as f64,
            self.coords[2][i] as f64,
        ]
    }
    /// (type keyword, count) of each element block; `block` and the cell count for a
    /// structured part.
    pub fn element_counts(&self) -> Vec<(String, usize)> {
        match &self.body {
            Body::Block(s) => vec![("block".into(), s.cell_count())],
            Body::Elements(b) => b
                .iter()
                .map(|b| {
                    let n = if b.ghost {
                        format!("g_{}", b.ty.name)
                    } else {
                        b.ty.name.to_string()
                    };
                    (n, b.count)
                })
                .collect(),
        }
    }
}

/// A parsed geometry file (or time-step block).
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Node id mode.
    pub node_ids: Ids,
    /// Element id mode.
    pub element_ids: Ids,
    /// Parts in file order.
    pub parts: Vec<Part>,
}

fn ids_mode(cur: &Cursor<'_>, line: &str, what: &str) -> Result<Ids, InputError> {
    let l = line.to_ascii_lowercase();
    let mode = l.strip_prefix(what).map(|r| r.trim().to_string()).ok_or_else(|| {
        cur.err(format!(
            "expected '{what} <off|given|assign|ignore>', found '{}'",
            clip(line)
        ))
    })?;
    Ok(match mode.as_str() {
        "off" => Ids::Off,
        "assign" => Ids::Assign,
        "given" => Ids::Given,
        "ignore" => Ids::Ignore,
        _ => {
            return Err(cur.err(format!(
                "'{what}' must be off, given, assign or ignore, not '{}'",
                clip(&mode)
            )))
        }
    })
}

/// `block` followed by block options only (not a description that starts with "block").
fn is_block_line(s: &str) -> bool {
    let mut w = s.split_whitespace();
    w.next().is_some_and(|f| f.eq_ignore_ascii_case("block"))
        && w.all(|o| {
            [
                "curvilinear",
                "rectilinear",
                "uniform",
                "iblanked",
                "with_ghost",
                "range",
            ]
            .iter()
            .any(|k| o.eq_ignore_ascii_case(k))
        })
}

fn clip(t: &str) -> String {
    t.chars().take(60).collect()
}

/// Parses a geometry file: `C Binary` (binary only), two description lines, the id modes,
/// optional extents, then parts to the end. `coords_step`: a later step of a
/// `change_coords_only` geometry, whose parts may lack their description line.
pub fn parse(cur: &mut Cursor<'_>, header_c_binary: bool, coords_step: bool) -> Result<Geometry, InputError> {
    if header_c_binary {
        let s = cur.string(false)?;
        if !s.to_ascii_lowercase().starts_with("c binary") {
            return Err(cur.err(format!("expected 'C Binary', found '{}'", clip(&s))));
        }
    }
    cur.string(false)?;
    cur.string(false)?;
    let l = cur.string(true)?;
    let node_ids = ids_mode(cur, &l, "node id")?;
    let l = cur.string(true)?;
    let element_ids = ids_mode(cur, &l, "element id")?;
    let mut parts = Vec::new();
    if cur.peek_keyword().is_some_and(|k| k.eq_ignore_ascii_case("extents")) {
        cur.string(true)?;
        for _ in 0..6 {
            cur.float("extents")?;
        }
    }
    while !cur.at_end() {
        parts.push(part(cur, node_ids, element_ids, coords_step)?);
    }
    Ok(Geometry {
        node_ids,
        element_ids,
        parts,
    })
}

fn part(cur: &mut Cursor<'_>, node_ids: Ids, element_ids: Ids, coords_step: bool) -> Result<Part, InputError> {
    let place = cur.place();
    let kw = cur.string(true)?;
    if !kw.eq_ignore_ascii_case("part") {
        return Err(cur.err(format!("expected 'part', found '{}'", clip(&kw))));
    }
    let number = cur.int("part number")?;
    // The description line; absent in the coordinates-only steps of some writers.
    let name = match cur.peek_keyword() {
        Some(k) if coords_step && (k.eq_ignore_ascii_case("coordinates") || is_block_line(&k)) => {
            format!("part {number}")
        }
        _ => cur.string(false)?,
    };
    let kw = cur.string(true)?;
    let lower = kw.to_ascii_lowercase();
    if lower == "coordinates" {
        let per_node = if node_ids.written() { 16 } else { 12 };
        let limit = cur.limits.max_mesh_items;
        let nn = cur.count("nodes", per_node, limit)?;
        if node_ids.written() {
            cur.skip_values(nn, "node ids")?;
        }
        let x = cur.floats(nn, "x coordinates")?;
        let y = cur.floats(nn, "y coordinates")?;
        let z = cur.floats(nn, "z coordinates")?;
        let mut blocks = Vec::new();
        while let Some(k) = cur.peek_keyword() {
            if k.eq_ignore_ascii_case("part") || cur.at_end() {
                break;
            }
            blocks.push(elements(cur, nn, element_ids)?);
        }
        return Ok(Part {
            number,
            name,
            coords: [x, y, z],
            body: Body::Elements(blocks),
            place,
        });
    }
    if lower.starts_with("block") {
        let s = structured(cur, &lower, node_ids, element_ids)?;
        let coords = s.1;
        return Ok(Part {
            number,
            name,
            coords,
            body: Body::Block(s.0),
            place,
        });
    }
    Err(cur.err(format!(
        "part {number}: expected 'coordinates' or 'block', found '{}'",
        clip(&kw)
    )))
}

fn elements(cur: &mut Cursor<'_>, nn: usize, element_ids: Ids) -> Result<ElemBlock, InputError> {
    let kw = cur.string(true)?;
    let word = kw.split_whitespace().next().unwrap_or("");
    let (ty, ghost) = elem_type(word).ok_or_else(|| {
        cur.err(format!(
            "expected an element type (tria3, quad4, nsided, tetra4, pyramid5, penta6, hexa8, nfaced, …) or 'part', found '{}'",
            clip(&kw)
        ))
    })?;
    let ids = if element_ids.written() { 4 } else { 0 };
    let min = ids + 4 * ty.nodes.max(1) as u64;
    let what = format!("{} elements", ty.name);
    let ne = cur.count(&what, min, cur.limits.max_mesh_items)?;
    if element_ids.written() {
        cur.skip_values(ne, "element ids")?;
    }
    let check = |cur: &Cursor<'_>, raw: Vec<i32>| -> Result<Vec<u32>, InputError> {
        let mut out = raw;
        for v in out.iter_mut() {
            if *v < 1 || *v as usize > nn {
                return Err(cur.err(format!(
                    "{what}: node {v} is not one of the part's {nn} nodes (1..{nn})"
                )));
            }
            *v -= 1;
        }
        // Same bits, now 0-based and non-negative.
        Ok(out.into_iter().map(|v| v as u32).collect())
    };
    let sizes_of = |cur: &mut Cursor<'_>, n: usize, min: i32, what: &str| -> Result<(Vec<u32>, u64), InputError> {
        let v = cur.ints(n, what)?;
        let mut total = 0u64;
        for &s in &v {
            if s < min {
                return Err(cur.err(format!("{what}: {s} (at least {min} needed)")));
            }
            total += s as u64;
        }
        Ok((v.into_iter().map(|s| s as u32).collect(), total))
    };
    let total_check = |cur: &Cursor<'_>, total: u64, what: &str| -> Result<usize, InputError> {
        let min = if cur.binary() { 4 } else { 2 };
        InputError::check_claim(
            cur.path,
            cur.place(),
            total,
            min,
            cur.left(),
            cur.limits.max_values.max(cur.limits.max_mesh_items).saturating_mul(32),
            what,
        )
    };
    match ty.name {
        "nsided" => {
            let (sizes, total) = sizes_of(cur, ne, 3, "nodes per n-sided element")?;
            let total = total_check(cur, total, "n-sided connectivity entries")?;
            let raw = cur.ints(total, "n-sided connectivity")?;
            let conn = check(cur, raw)?;
            Ok(ElemBlock {
                ty,
                ghost,
                count: ne,
                conn,
                sizes,
                face_sizes: Vec::new(),
            })
        }
        "nfaced" => {
            let (sizes, faces) = sizes_of(cur, ne, 4, "faces per n-faced element")?;
            let faces = total_check(cur, faces, "n-faced faces")?;
            let (face_sizes, total) = sizes_of(cur, faces, 3, "nodes per n-faced face")?;
            let total = total_check(cur, total, "n-faced connectivity entries")?;
            let raw = cur.ints(total, "n-faced connectivity")?;
            let conn = check(cur, raw)?;
            Ok(ElemBlock {
                ty,
                ghost,
                count: ne,
                conn,
                sizes,
                face_sizes,
            })
        }
        _ => {
            let raw = cur.ints(ne * ty.nodes, &format!("{} connectivity", ty.name))?;
            let conn = check(cur, raw)?;
            Ok(ElemBlock {
                ty,
                ghost,
                count: ne,
                conn,
                sizes: Vec::new(),
                face_sizes: Vec::new(),
            })
        }
    }
}

#[allow(clippy::type_complexity)]
fn structured(
    cur: &mut Cursor<'_>,
    line: &str,
    node_ids: Ids,
    element_ids: Ids,
) -> Result<(Structured, [Vec<f32>; 3]), InputError> {
    let (mut kind, mut iblanked, mut ghost, mut range) = ("curvilinear", false, false, false);
    for w in line.split_whitespace().skip(1) {
        match w {
            "curvilinear" => kind = "curvilinear",
            "rectilinear" => kind = "rectilinear",
            "uniform" => kind = "uniform",
            "iblanked" => iblanked = true,
            "with_ghost" => ghost = true,
            "range" => range = true,
            other => return Err(cur.unsupported(format!("block option '{}'", clip(other)))),
        }
    }
    let mut dims = [0usize; 3];
    for d in dims.iter_mut() {
        let n = if range {
            let lo = cur.int("block range")?;
            let hi = cur.int("block range")?;
            hi - lo + 1
        } else {
            cur.int("block dimension")?
        };
        if n < 1 || n as u64 > cur.limits.max_mesh_items {
            return Err(cur.err(format!(
                "block dimension {n}: expected 1 to {}",
                cur.limits.max_mesh_items
            )));
        }
        *d = n as usize;
    }
    let n = dims
        .iter()
        .try_fold(1u64, |a, &d| a.checked_mul(d as u64))
        .unwrap_or(u64::MAX);
    let s0 = Structured {
        dims,
        kind,
        axes: None,
        iblank: None,
        ghost: None,
    };
    let cells = s0.cell_count() as u64;
    let limit = cur.limits.max_mesh_items;
    let what = format!("the block's {} x {} x {} nodes", dims[0], dims[1], dims[2]);
    let coord_values = match kind {
        "curvilinear" => n.saturating_mul(3),
        "rectilinear" => dims.iter().map(|&d| d as u64).sum(),
        _ => 6,
    };
    // Node and element ids of a block are optional (`node_ids`/`element_ids` records), so
    // only the iblank flags count here.
    let extra = if iblanked { n } else { 0 };
    let min = if cur.binary() { 4 } else { 2 };
    InputError::check_claim(cur.path, cur.place(), n, 0, 0, limit, &what)?;
    InputError::check_claim(
        cur.path,
        cur.place(),
        coord_values.saturating_add(extra),
        min,
        cur.left(),
        u64::MAX,
        &what,
    )?;
    let n = n as usize;
    let mut coords: [Vec<f32>; 3] = Default::default();
    let mut axes = None;
    match kind {
        "curvilinear" => {
            for (a, c) in coords.iter_mut().enumerate() {
                *c = cur.floats(n, ["x coordinates", "y coordinates", "z coordinates"][a])?;
            }
        }
        "rectilinear" => {
            let mut ax: [Vec<f64>; 3] = Default::default();
            for a in 0..3 {
                ax[a] = cur
                    .floats(dims[a], "axis coordinates")?
                    .into_iter()
                    .map(|v| v as f64)
                    .collect();
            }
            axes = Some(ax);
        }
        _ => {
            let mut o = [0f64; 3];
            let mut d = [0f64; 3];
            for v in o.iter_mut() {
                *v = cur.float("block origin")? as f64;
            }
            for v in d.iter_mut() {
                *v = cur.float("block spacing")? as f64;
            }
            cur.charge(8 * dims.iter().sum::<usize>() as u64, "the block's axes")?;
            axes = Some([0, 1, 2].map(|a| (0..dims[a]).map(|i| o[a] + d[a] * i as f64).collect()));
        }
    }
    let iblank = if iblanked {
        Some(cur.ints(n, "iblank flags")?)
    } else {
        None
    };
    let ghost_flags = if ghost {
        let k = cur.string(true)?;
        if !k.eq_ignore_ascii_case("ghost_flags") {
            return Err(cur.err(format!("expected 'ghost_flags', found '{}'", clip(&k))));
        }
        Some(cur.ints(cells as usize, "ghost flags")?)
    } else {
        None
    };
    if node_ids.written() && cur.peek_keyword().is_some_and(|k| k.eq_ignore_ascii_case("node_ids")) {
        cur.string(true)?;
        cur.skip_values(n, "node ids")?;
    }
    if element_ids.written()
        && cur
            .peek_keyword()
            .is_some_and(|k| k.eq_ignore_ascii_case("element_ids"))
    {
        cur.string(true)?;
        cur.skip_values(cells as usize, "element ids")?;
    }
    Ok((
        Structured {
            dims,
            kind,
            axes,
            iblank,
            ghost: ghost_flags,
        },
        coords,
    ))
}
