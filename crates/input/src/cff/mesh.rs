//! The mesh of a Fluent CFF case file (`/meshes/1`): node coordinates, face nodes, the cells on
//! each side of a face (`c0`, `c1`), face and cell zones, into a [`PolyMesh`].
//!
//! Invariants: cell `i` of the mesh is Fluent cell `i + 1` (so `.dat.h5` values keep their
//! order); faces of `interior` zones are internal (owner `c0`, neighbour `c1`); the faces of
//! every other face zone form one patch named after the zone, in zone order; a face of such a
//! zone with a cell on both sides (a two-sided wall) is a boundary face of each cell. Every
//! face is oriented out of its owner by the side its owner's centre lies on (Fluent's node
//! order is not relied on). A 2-D mesh (inspection only) is extruded by [`DEPTH_2D_M`] along
//! z, as Fluent solves 2-D cases per metre of depth, with two caps `2d-front`/`2d-back`.
//! Every count and id is checked against `/meshes/1`'s counts, the file and the limits before
//! anything is allocated. Units: m.
use crate::hdf5::H5;
use crate::listing::ZoneEntry;
use crate::{InputError, Limits, Place, Reservation};
use sightline_field::vec3::sub;
use sightline_field::{Patch, PolyMesh, Surface, SurfaceClass};

/// Depth (m) a 2-D mesh is extruded to when it is inspected.
pub const DEPTH_2D_M: f64 = 1.0;

/// Most edges a 2-D cell may have.
const MAX_2D_CELL_EDGES: usize = 4096;

/// Bytes kept per cell and per face of the built mesh (see the OpenFOAM reader's estimate).
const KEPT_PER_CELL: u64 = 4 + 24 + 8 + 8;
const KEPT_PER_FACE: u64 = 4 + 8 + 8 + 4 + 4;
/// Bytes used per face while the mesh is built (centres, areas, sort keys).
const SCRATCH_PER_FACE: u64 = 96;

/// The name of a Fluent face zone type.
pub fn face_zone_type(t: i64) -> &'static str {
    match t {
        2 => "interior",
        3 => "wall",
        4 => "pressure-inlet",
        5 => "pressure-outlet",
        7 => "symmetry",
        8 => "periodic-shadow",
        9 => "pressure-far-field",
        10 => "velocity-inlet",
        12 => "periodic",
        14 => "fan",
        20 => "mass-flow-inlet",
        24 => "interface",
        31 => "parent",
        36 => "outflow",
        37 => "axis",
        _ => "unknown",
    }
}

/// The name of a Fluent cell zone type.
pub fn cell_zone_type(t: i64) -> &'static str {
    match t {
        1 => "fluid",
        17 => "solid",
        _ => "unknown",
    }
}

/// What rays do at a face zone of Fluent type `t`: walls stop them, inlets, outlets and every
/// other boundary let them leave (as OpenFOAM patches other than `wall`).
pub fn default_zone_class(t: i64) -> SurfaceClass {
    if t == 3 {
        SurfaceClass::Wall
    } else {
        SurfaceClass::Opening
    }
}

/// One zone of `/meshes/1/{faces,cells}/zoneTopology`.
#[derive(Debug, Clone, PartialEq)]
pub struct Zone {
    /// Zone id.
    pub id: i64,
    /// Name.
    pub name: String,
    /// Fluent zone type number.
    pub kind: i64,
    /// First item (1-based).
    pub min_id: u64,
    /// Last item (1-based).
    pub max_id: u64,
}

/// A CFF mesh as read, before it becomes a [`PolyMesh`].
#[derive(Debug)]
pub struct CffMesh {
    /// 2 or 3.
    pub dimension: u32,
    /// Node coordinates (x, y[, z]; z = 0 in 2-D), m.
    pub nodes: Vec<[f64; 3]>,
    /// Face offsets into `face_nodes` (faces + 1 entries).
    pub face_offsets: Vec<u32>,
    /// 0-based node ids of each face.
    pub face_nodes: Vec<u32>,
    /// Cell on side 0 of each face (1-based).
    pub c0: Vec<u32>,
    /// Cell on side 1 of each face (1-based, 0 for none).
    pub c1: Vec<u32>,
    /// Cells in all.
    pub cells: u64,
    /// Face zones.
    pub face_zones: Vec<Zone>,
    /// Cell zones.
    pub cell_zones: Vec<Zone>,
}

impl CffMesh {
    /// Zones for a listing.
    pub fn zone_entries(&self) -> Vec<ZoneEntry> {
        let mut out: Vec<ZoneEntry> = self
            .cell_zones
            .iter()
            .map(|z| ZoneEntry {
                name: z.name.clone(),
                holds: "cells",
                kind: cell_zone_type(z.kind).into(),
                count: z.max_id + 1 - z.min_id,
            })
            .collect();
        out.extend(self.face_zones.iter().map(|z| ZoneEntry {
            name: z.name.clone(),
            holds: "faces",
            kind: face_zone_type(z.kind).into(),
            count: z.max_id + 1 - z.min_id,
        }));
        out
    }
}

/// Sections of a group: its child names that are positive integers, in numeric order.
fn sections(h: &H5, group: &str, groups: bool) -> Result<Vec<String>, InputError> {
    let (g, d) = h.children(group)?;
    let mut s: Vec<(u64, String)> = if groups { g } else { d }
        .into_iter()
        .filter_map(|n| n.parse::<u64>().ok().map(|i| (i, n)))
        .collect();
    s.sort();
    if s.is_empty() {
        return Err(h.bad(group, "holds no sections (1, 2, …)"));
    }
    Ok(s.into_iter().map(|(_, n)| n).collect())
}

/// The `[minId, maxId]` range (1-based, inclusive) of a section, checked to lie in `1..=count`
/// and to span `n` items when `n` is given.
pub(crate) fn id_range(h: &H5, object: &str, count: u64, n: Option<u64>) -> Result<(u64, u64), InputError> {
    let lo = h.attr_int(object, "minId")?;
    let hi = h.attr_int(object, "maxId")?;
    if lo < 1 || hi < lo || hi as u64 > count {
        return Err(h.bad(
            object,
            format!("ids {lo}..{hi} are not within 1..{count} of the mesh's header"),
        ));
    }
    let (lo, hi) = (lo as u64, hi as u64);
    if let Some(n) = n {
        if hi - lo + 1 != n {
            return Err(h.bad(object, format!("ids {lo}..{hi} but {n} items stored")));
        }
    }
    Ok((lo, hi))
}

fn header_count(h: &H5, name: &str, limits: &Limits) -> Result<u64, InputError> {
    let v = h.attr_int("/meshes/1", name)?;
    if v < 0 {
        return Err(h.bad("/meshes/1", format!("{name} is {v}")));
    }
    let v = v as u64;
    if v > limits.max_mesh_items {
        return Err(InputError::Limit {
            path: h.path().to_path_buf(),
            place: Place::File,
            message: format!("/meshes/1 claims {v} {name}"),
            limit: limits.max_mesh_items,
        });
    }
    Ok(v)
}

fn zones(h: &H5, group: &str, count: u64, limits: &Limits, ledger: &Reservation) -> Result<Vec<Zone>, InputError> {
    let lim = 1 << 16;
    let int = |name: &str| -> Result<Vec<i64>, InputError> {
        Ok(h.read_i64(&format!("{group}/{name}"), lim, limits, ledger)?.0)
    };
    let (id, lo, hi, kind) = (int("id")?, int("minId")?, int("maxId")?, int("zoneType")?);
    let names: Vec<String> = h
        .read_text(&format!("{group}/name"), 1 << 20)?
        .join(";")
        .split(';')
        .map(str::to_string)
        .collect();
    let n = id.len();
    if lo.len() != n || hi.len() != n || kind.len() != n {
        return Err(h.bad(group, "its id, minId, maxId and zoneType lists differ in length"));
    }
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        if lo[i] < 1 || hi[i] < lo[i] || hi[i] as u64 > count {
            return Err(h.bad(
                group,
                format!("zone {} spans {}..{}, not within 1..{count}", id[i], lo[i], hi[i]),
            ));
        }
        out.push(Zone {
            id: id[i],
            name: names
                .get(i)
                .filter(|s| !s.is_empty())
                .cloned()
                .unwrap_or_else(|| format!("zone-{}", id[i])),
            kind: kind[i],
            min_id: lo[i] as u64,
            max_id: hi[i] as u64,
        });
    }
    Ok(out)
}

/// Reads `/meshes/1` of a case file; the arrays stay charged to `ledger`.
pub(crate) fn read(h: &H5, limits: &Limits, ledger: &Reservation) -> Result<CffMesh, InputError> {
    if !h.is_group("/meshes/1") {
        return Err(h.bad(
            "/meshes/1",
            "missing: a Fluent CFF case file (.cas.h5) holds its mesh there; is this a data file (.dat.h5)?",
        ));
    }
    let dim = h.attr_int("/meshes/1", "dimension")?;
    if dim != 2 && dim != 3 {
        return Err(h.bad("/meshes/1", format!("dimension is {dim}; 2 or 3 expected")));
    }
    let d = dim as usize;
    let n_nodes = header_count(h, "nodeCount", limits)?;
    let n_faces = header_count(h, "faceCount", limits)?;
    let n_cells = header_count(h, "cellCount", limits)?;
    if n_nodes == 0 || n_faces == 0 || n_cells == 0 {
        return Err(h.bad("/meshes/1", "the mesh has no nodes, faces or cells"));
    }
    if (n_nodes > u32::MAX as u64) || (n_faces > u32::MAX as u64) || (n_cells >= u32::MAX as u64) {
        return Err(h.bad("/meshes/1", "more than 2^32 nodes, faces or cells"));
    }
    // Nodes.
    limits.grow(
        ledger,
        h.path(),
        Place::File,
        24 * n_nodes,
        "the mesh's node coordinates",
    )?;
    let mut nodes = vec![[f64::NAN; 3]; n_nodes as usize];
    let mut seen = 0u64;
    for s in sections(h, "/meshes/1/nodes/coords", false)? {
        let obj = format!("/meshes/1/nodes/coords/{s}");
        let scratch = limits.budget.reservation();
        let (v, shape) = h.read_f64(&obj, n_nodes.saturating_mul(3), limits, &scratch)?;
        if shape.len() != 2 || shape[1] as usize != d {
            return Err(h.bad(&obj, format!("shape {shape:?}; (nodes, {d}) expected")));
        }
        let (lo, _) = id_range(h, &obj, n_nodes, Some(shape[0]))?;
        for (k, c) in v.chunks_exact(d).enumerate() {
            if c.iter().any(|x| !x.is_finite()) {
                return Err(h.bad(
                    &obj,
                    format!("node {} has a coordinate that is not finite", lo + k as u64),
                ));
            }
            let p = &mut nodes[(lo - 1) as usize + k];
            *p = [c[0], c[1], if d == 3 { c[2] } else { 0.0 }];
        }
        seen += shape[0];
    }
    if let Some(i) = nodes.iter().position(|p| p[0].is_nan()) {
        return Err(h.bad("/meshes/1/nodes/coords", format!("node {} has no coordinates", i + 1)));
    }
    if seen != n_nodes {
        return Err(h.bad("/meshes/1/nodes/coords", "node sections overlap"));
    }
    // Face nodes.
    let mut counts = vec![0u32; n_faces as usize];
    let mut per_face: Vec<Vec<u32>> = Vec::new();
    let mut starts: Vec<(u64, usize)> = Vec::new();
    limits.grow(ledger, h.path(), Place::File, 4 * n_faces, "the faces' node counts")?;
    for s in sections(h, "/meshes/1/faces/nodes", true)? {
        let obj = format!("/meshes/1/faces/nodes/{s}");
        let (lo, hi) = id_range(h, &obj, n_faces, None)?;
        let (nn, _) = h.read_i64(&format!("{obj}/nnodes"), n_faces, limits, ledger)?;
        if nn.len() as u64 != hi - lo + 1 {
            return Err(h.bad(&obj, format!("{} node counts for faces {lo}..{hi}", nn.len())));
        }
        let min = if d == 2 { 2 } else { 3 };
        let mut total = 0u64;
        for (k, &c) in nn.iter().enumerate() {
            if c < min || (d == 2 && c != 2) || c > 1 << 16 {
                return Err(h.bad(&obj, format!("face {} has {c} nodes", lo + k as u64)));
            }
            if counts[(lo - 1) as usize + k] != 0 {
                return Err(h.bad(&obj, format!("face {} is in two sections", lo + k as u64)));
            }
            counts[(lo - 1) as usize + k] = c as u32;
            total += c as u64;
        }
        let (ids, _) = h.read_i64(
            &format!("{obj}/nodes"),
            limits.max_mesh_items.saturating_mul(16),
            limits,
            ledger,
        )?;
        if ids.len() as u64 != total {
            return Err(h.bad(
                &format!("{obj}/nodes"),
                format!("{} node ids where the node counts add up to {total}", ids.len()),
            ));
        }
        if let Some(&bad) = ids.iter().find(|&&i| i < 1 || i as u64 > n_nodes) {
            return Err(h.bad(
                &format!("{obj}/nodes"),
                format!("node id {bad} is not within 1..{n_nodes}"),
            ));
        }
        starts.push((lo, per_face.len()));
        per_face.push(ids.into_iter().map(|i| (i - 1) as u32).collect());
    }
    if let Some(f) = counts.iter().position(|&c| c == 0) {
        return Err(h.bad("/meshes/1/faces/nodes", format!("face {} has no nodes", f + 1)));
    }
    let total: u64 = counts.iter().map(|&c| c as u64).sum();
    if total > u32::MAX as u64 {
        return Err(h.bad("/meshes/1/faces/nodes", "more than 2^32 face nodes"));
    }
    limits.grow(
        ledger,
        h.path(),
        Place::File,
        4 * (n_faces + 1 + total),
        "the faces' nodes",
    )?;
    let mut face_offsets = Vec::with_capacity(n_faces as usize + 1);
    face_offsets.push(0u32);
    for &c in &counts {
        let last = *face_offsets.last().unwrap_or(&0);
        face_offsets.push(last + c);
    }
    let mut face_nodes = vec![0u32; total as usize];
    starts.sort();
    for (lo, k) in starts {
        let ids = &per_face[k];
        let at = face_offsets[(lo - 1) as usize] as usize;
        face_nodes[at..at + ids.len()].copy_from_slice(ids);
    }
    drop(per_face);
    // Cells beside each face.
    let side = |name: &str, need: bool| -> Result<Vec<u32>, InputError> {
        let mut v = vec![0u32; n_faces as usize];
        let group = format!("/meshes/1/faces/{name}");
        if !h.is_group(&group) {
            return if need {
                Err(h.bad(&group, "missing: the cells beside each face"))
            } else {
                Ok(v)
            };
        }
        for s in sections(h, &group, false)? {
            let obj = format!("{group}/{s}");
            let scratch = limits.budget.reservation();
            let (c, _) = h.read_i64(&obj, n_faces, limits, &scratch)?;
            let (lo, _) = id_range(h, &obj, n_faces, Some(c.len() as u64))?;
            for (k, &x) in c.iter().enumerate() {
                if x < 0 || x as u64 > n_cells || (need && x == 0) {
                    return Err(h.bad(
                        &obj,
                        format!("face {} names cell {x}, not within 1..{n_cells}", lo + k as u64),
                    ));
                }
                v[(lo - 1) as usize + k] = x as u32;
            }
        }
        Ok(v)
    };
    limits.grow(ledger, h.path(), Place::File, 8 * n_faces, "the cells beside the faces")?;
    let c0 = side("c0", true)?;
    let c1 = side("c1", false)?;
    if let Some(f) = c0.iter().position(|&c| c == 0) {
        return Err(h.bad("/meshes/1/faces/c0", format!("face {} has no cell c0", f + 1)));
    }
    let face_zones = zones(h, "/meshes/1/faces/zoneTopology", n_faces, limits, ledger)?;
    let cell_zones = zones(h, "/meshes/1/cells/zoneTopology", n_cells, limits, ledger)?;
    Ok(CffMesh {
        dimension: dim as u32,
        nodes,
        face_offsets,
        face_nodes,
        c0,
        c1,
        cells: n_cells,
        face_zones,
        cell_zones,
    })
}

/// A face to be placed: its nodes, owner, neighbour (if internal) and group.
struct Item {
    nodes: Vec<u32>,
    owner: u32,
    neighbour: Option<u32>,
}

fn newell(points: &[[f64; 3]], f: &[u32]) -> [f64; 3] {
    let mut n = [0.0; 3];
    for i in 0..f.len() {
        let a = points[f[i] as usize];
        let b = points[f[(i + 1) % f.len()] as usize];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    n
}

fn centroid(points: &[[f64; 3]], f: &[u32]) -> [f64; 3] {
    let mut c = [0.0; 3];
    for &p in f {
        for k in 0..3 {
            c[k] += points[p as usize][k];
        }
    }
    let n = f.len().max(1) as f64;
    [c[0] / n, c[1] / n, c[2] / n]
}

/// Builds the [`PolyMesh`] of a read mesh (a 2-D one extruded, see the module notes) with the
/// zone classes, then `overrides` by zone name. Returns the mesh and warnings.
pub(crate) fn build(
    m: CffMesh,
    path: &std::path::Path,
    overrides: &[(String, SurfaceClass)],
    limits: &Limits,
) -> Result<(PolyMesh, Vec<String>), InputError> {
    let bad = |msg: String| InputError::malformed(path, Place::File, msg);
    let n_faces = m.c0.len();
    let n_cells = m.cells as usize;
    let two_d = m.dimension == 2;
    let n_nodes = m.nodes.len();
    let mut warnings = Vec::new();
    let extra_faces = if two_d { 2 * n_cells } else { 0 };
    let kept = limits.reserve(
        path,
        Place::File,
        (n_cells as u64) * KEPT_PER_CELL + (n_faces + extra_faces) as u64 * KEPT_PER_FACE,
        &format!("the mesh of {n_cells} cells and {n_faces} faces"),
    )?;
    let _scratch = limits.reserve(
        path,
        Place::File,
        (n_faces + extra_faces) as u64 * SCRATCH_PER_FACE + (n_cells as u64) * 32,
        "building the mesh",
    )?;
    let points: Vec<[f64; 3]> = if two_d {
        m.nodes
            .iter()
            .map(|p| [p[0], p[1], 0.0])
            .chain(m.nodes.iter().map(|p| [p[0], p[1], DEPTH_2D_M]))
            .collect()
    } else {
        m.nodes.clone()
    };
    let face = |f: usize| -> Vec<u32> {
        let ids = &m.face_nodes[m.face_offsets[f] as usize..m.face_offsets[f + 1] as usize];
        if two_d {
            let (a, b) = (ids[0], ids[1]);
            vec![a, b, b + n_nodes as u32, a + n_nodes as u32]
        } else {
            ids.to_vec()
        }
    };
    // Zone of each face.
    let mut zone_of = vec![u32::MAX; n_faces];
    for (zi, z) in m.face_zones.iter().enumerate() {
        for f in z.min_id..=z.max_id {
            let slot = &mut zone_of[(f - 1) as usize];
            if *slot != u32::MAX {
                return Err(bad(format!("face {f} is in two face zones")));
            }
            *slot = zi as u32;
        }
    }
    if let Some(f) = zone_of.iter().position(|&z| z == u32::MAX) {
        return Err(bad(format!("face {} is in no face zone", f + 1)));
    }
    // Groups: internal, then one per boundary zone, then the 2-D caps.
    let boundary_zones: Vec<usize> = (0..m.face_zones.len()).filter(|&z| m.face_zones[z].kind != 2).collect();
    let mut group_of = vec![None; m.face_zones.len()];
    for (g, &z) in boundary_zones.iter().enumerate() {
        group_of[z] = Some(g);
    }
    let n_groups = boundary_zones.len() + if two_d { 2 } else { 0 };
    let mut internal: Vec<Item> = Vec::new();
    let mut groups: Vec<Vec<Item>> = (0..n_groups).map(|_| Vec::new()).collect();
    let mut skipped_parent = 0usize;
    for (f, &z) in zone_of.iter().enumerate() {
        let z = z as usize;
        let zone = &m.face_zones[z];
        let (a, b) = (m.c0[f] - 1, m.c1[f]);
        if zone.kind == 31 {
            skipped_parent += 1;
            continue;
        }
        match group_of[z] {
            None => {
                if b == 0 {
                    return Err(bad(format!(
                        "face {} is in interior zone '{}' but has a cell on one side only",
                        f + 1,
                        zone.name
                    )));
                }
                if b - 1 == a {
                    return Err(bad(format!("face {} has cell {} on both sides", f + 1, a + 1)));
                }
                internal.push(Item {
                    nodes: face(f),
                    owner: a,
                    neighbour: Some(b - 1),
                });
            }
            Some(g) => {
                groups[g].push(Item {
                    nodes: face(f),
                    owner: a,
                    neighbour: None,
                });
                if b != 0 {
                    groups[g].push(Item {
                        nodes: face(f).into_iter().rev().collect(),
                        owner: b - 1,
                        neighbour: None,
                    });
                }
            }
        }
    }
    if skipped_parent > 0 {
        warnings.push(format!(
            "{skipped_parent} faces of hanging-node parent zones are left out (their child faces are read)"
        ));
    }
    if two_d {
        // Each cell's edges chained into its outline: the front (z = 0) and back caps.
        let mut edges: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n_cells];
        for f in 0..n_faces {
            if m.face_zones[zone_of[f] as usize].kind == 31 {
                continue;
            }
            let ids = &m.face_nodes[m.face_offsets[f] as usize..m.face_offsets[f + 1] as usize];
            let e = (ids[0], ids[1]);
            edges[(m.c0[f] - 1) as usize].push(e);
            if m.c1[f] != 0 {
                edges[(m.c1[f] - 1) as usize].push(e);
            }
        }
        for (c, es) in edges.iter().enumerate() {
            // Chaining is quadratic in the edges of a cell: a polygon of more than this many is
            // a damaged file, not a mesh.
            if es.len() > MAX_2D_CELL_EDGES {
                return Err(bad(format!(
                    "cell {} has {} edges; a 2-D cell of more than {MAX_2D_CELL_EDGES} is not read",
                    c + 1,
                    es.len()
                )));
            }
            let outline = chain(es).ok_or_else(|| {
                bad(format!(
                    "cell {}: its {} edges do not form one closed outline",
                    c + 1,
                    es.len()
                ))
            })?;
            let back: Vec<u32> = outline.iter().map(|&p| p + n_nodes as u32).collect();
            groups[n_groups - 2].push(Item {
                nodes: outline,
                owner: c as u32,
                neighbour: None,
            });
            groups[n_groups - 1].push(Item {
                nodes: back,
                owner: c as u32,
                neighbour: None,
            });
        }
    }
    // Cell centres (mean of face centroids) to orient every face out of its owner.
    let mut sum = vec![[0.0f64; 3]; n_cells];
    let mut cnt = vec![0u32; n_cells];
    let mut faces_of = vec![0u32; n_cells];
    for it in internal.iter().chain(groups.iter().flatten()) {
        let c = centroid(&points, &it.nodes);
        for cell in std::iter::once(it.owner).chain(it.neighbour) {
            let s = &mut sum[cell as usize];
            for k in 0..3 {
                s[k] += c[k];
            }
            cnt[cell as usize] += 1;
            faces_of[cell as usize] += 1;
        }
    }
    let need = if two_d { 3 + 2 } else { 4 };
    if let Some(c) = faces_of.iter().position(|&n| n < need) {
        return Err(bad(format!(
            "cell {} has {} faces; a {}-D cell needs at least {}",
            c + 1,
            faces_of[c],
            m.dimension,
            if two_d { 3 } else { 4 }
        )));
    }
    let centre = |c: u32| {
        let s = sum[c as usize];
        let n = cnt[c as usize].max(1) as f64;
        [s[0] / n, s[1] / n, s[2] / n]
    };
    let mut offsets = Vec::with_capacity(internal.len() + groups.iter().map(Vec::len).sum::<usize>() + 1);
    offsets.push(0u32);
    let mut fpts: Vec<u32> = Vec::new();
    let mut owner = Vec::new();
    let mut neighbour = Vec::new();
    let mut place = |mut it: Item, offsets: &mut Vec<u32>, fpts: &mut Vec<u32>| -> Result<(), InputError> {
        let n = newell(&points, &it.nodes);
        let d = sub(centroid(&points, &it.nodes), centre(it.owner));
        if n[0] * d[0] + n[1] * d[1] + n[2] * d[2] < 0.0 {
            it.nodes.reverse();
        }
        fpts.extend_from_slice(&it.nodes);
        offsets.push(u32::try_from(fpts.len()).map_err(|_| bad("more than 2^32 face nodes".into()))?);
        owner.push(it.owner);
        if let Some(nb) = it.neighbour {
            neighbour.push(nb);
        }
        Ok(())
    };
    for it in internal {
        place(it, &mut offsets, &mut fpts)?;
    }
    let mut patches = Vec::new();
    let mut surfaces = Vec::new();
    let n_internal = offsets.len() - 1;
    let mut start = n_internal as u32;
    for (g, items) in groups.into_iter().enumerate() {
        let (name, kind, class) = if g < boundary_zones.len() {
            let z = &m.face_zones[boundary_zones[g]];
            let class = default_zone_class(z.kind);
            let t = face_zone_type(z.kind);
            if !matches!(z.kind, 3 | 4 | 5 | 9 | 10 | 20 | 36) {
                warnings.push(format!(
                    "face zone '{}' has type '{t}'; rays leave the domain there as through an opening",
                    z.name
                ));
            }
            (z.name.clone(), t.to_string(), class)
        } else {
            let side = if g == boundary_zones.len() {
                "2d-front"
            } else {
                "2d-back"
            };
            (side.to_string(), "extrusion".to_string(), SurfaceClass::Opening)
        };
        let count = items.len() as u32;
        for it in items {
            place(it, &mut offsets, &mut fpts)?;
        }
        patches.push(Patch {
            name: name.clone(),
            kind,
            start,
            count,
            surface: surfaces.len() as u32,
        });
        surfaces.push(Surface::new(name, class));
        start += count;
    }
    let mut poly = PolyMesh::new(points, offsets, fpts, owner, neighbour, patches, surfaces).map_err(|source| {
        InputError::Mesh {
            path: path.to_path_buf(),
            source,
        }
    })?;
    if poly.cell_count() != n_cells {
        return Err(bad(format!(
            "the faces name {} cells but /meshes/1 says {n_cells}",
            poly.cell_count()
        )));
    }
    for (name, class) in overrides {
        if poly.set_patch_class(name, *class).is_err() {
            let names: Vec<&str> = poly.patches().iter().map(|p| p.name.as_str()).collect();
            return Err(InputError::Request {
                message: format!(
                    "the scene sets the class of patch '{name}', but {} has no such face zone; its boundary zones are: {}",
                    path.display(),
                    names.join(", ")
                ),
            });
        }
    }
    kept.keep();
    Ok((poly, warnings))
}

/// Chains edges into one closed loop of node ids, `None` when they do not form one.
fn chain(edges: &[(u32, u32)]) -> Option<Vec<u32>> {
    if edges.len() < 3 {
        return None;
    }
    let mut used = vec![false; edges.len()];
    let mut out = vec![edges[0].0, edges[0].1];
    used[0] = true;
    for _ in 1..edges.len() {
        let last = *out.last()?;
        let (i, next) = edges.iter().enumerate().find_map(|(i, &(a, b))| {
            if used[i] {
                None
            } else if a == last {
                Some((i, b))
            } else if b == last {
                Some((i, a))
            } else {
                None
            }
        })?;
        used[i] = true;
        out.push(next);
    }
    (out.first() == out.last()).then(|| {
        out.pop();
        out
    })
}
