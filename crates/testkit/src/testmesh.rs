//! Generated polyhedral box meshes (hexahedra, wedges, tetrahedra) in OpenFOAM's face-based
//! form, for the tests and benches of the polyhedral traversals (`sightline-render`).
//!
//! Invariants of every mesh made here: the
//! cells tile the axis-aligned box spanned by the node coordinates `xs × ys × zs` exactly
//! (conforming: every internal face is shared by exactly two cells), internal faces come
//! first, then six patches in the order `xmin, xmax, ymin, ymax, zmin, zmax`, patch `p` using
//! surface `p`. Face points are ordered so their right-hand normal points out of the owner, and
//! the owner is the lower cell id. Lengths in m, world frame.
// Axis-index loops read closer to the formulas than iterator chains here.
#![allow(clippy::needless_range_loop)]
use sightline_field::vec3::{cross, dot, sub};
use sightline_field::{FieldError, Patch, PolyMesh, Surface, SurfaceClass};
use std::collections::HashMap;

/// Names of the six box patches, in patch (and surface) order.
pub const SIDE_NAMES: [&str; 6] = ["xmin", "xmax", "ymin", "ymax", "zmin", "zmax"];

/// How each hexahedron of the structured lattice is split into cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellShape {
    /// One hexahedron per lattice cell.
    Hex,
    /// Two triangular prisms (wedges) per lattice cell, split along the xy diagonal.
    Prism,
    /// Five tetrahedra per lattice cell (a central one and four corners), mirrored on
    /// alternate cells so that the face diagonals match.
    Tet5,
    /// Six tetrahedra per lattice cell around the main diagonal (Kuhn/Freudenthal split).
    Tet6,
}

/// A box mesh recipe: node coordinates along each axis, the cell shape, the class of each side,
/// and an optional jitter of the interior nodes.
#[derive(Debug, Clone)]
pub struct BoxSpec {
    /// Node x coordinates, strictly increasing (m).
    pub xs: Vec<f64>,
    /// Node y coordinates, strictly increasing (m).
    pub ys: Vec<f64>,
    /// Node z coordinates, strictly increasing (m).
    pub zs: Vec<f64>,
    /// How lattice cells are split.
    pub shape: CellShape,
    /// Surface class of each side, in [`SIDE_NAMES`] order.
    pub classes: [SurfaceClass; 6],
    /// Interior nodes are moved by up to `jitter` times the smallest spacing along each axis
    /// (0 = none). Hex faces then become non-planar; boundary nodes never move.
    pub jitter: f64,
    /// Seed of the jitter.
    pub seed: u64,
}

impl BoxSpec {
    /// A uniform box from `lo` to `hi` with `n` lattice cells per axis, all sides walls.
    pub fn uniform(lo: [f64; 3], hi: [f64; 3], n: [usize; 3], shape: CellShape) -> Self {
        let axis = |a: usize| -> Vec<f64> {
            (0..=n[a])
                .map(|i| lo[a] + (hi[a] - lo[a]) * i as f64 / n[a] as f64)
                .collect()
        };
        BoxSpec {
            xs: axis(0),
            ys: axis(1),
            zs: axis(2),
            shape,
            classes: [SurfaceClass::Wall; 6],
            jitter: 0.0,
            seed: 1,
        }
    }

    /// Lower and upper corner of the box (m).
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let first = |v: &[f64]| v.first().copied().unwrap_or(0.0);
        let last = |v: &[f64]| v.last().copied().unwrap_or(0.0);
        (
            [first(&self.xs), first(&self.ys), first(&self.zs)],
            [last(&self.xs), last(&self.ys), last(&self.zs)],
        )
    }

    /// Builds the mesh.
    pub fn build(&self) -> Result<PolyMesh, FieldError> {
        build(self)
    }
}

/// Deterministic splitmix64 stream in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

// Local corner numbering of a lattice cell: bit 0 = +x, bit 1 = +y, bit 2 = +z.
const HEX_FACES: [[usize; 4]; 6] = [
    [0, 2, 6, 4],
    [1, 3, 7, 5],
    [0, 1, 5, 4],
    [2, 3, 7, 6],
    [0, 1, 3, 2],
    [4, 5, 7, 6],
];

fn tet_faces(t: [usize; 4]) -> Vec<Vec<usize>> {
    vec![
        vec![t[0], t[1], t[2]],
        vec![t[0], t[1], t[3]],
        vec![t[0], t[2], t[3]],
        vec![t[1], t[2], t[3]],
    ]
}

/// Cells of one lattice cell as lists of faces over local corners (orientation fixed later).
fn split(shape: CellShape, parity: bool) -> Vec<Vec<Vec<usize>>> {
    match shape {
        CellShape::Hex => vec![HEX_FACES.iter().map(|f| f.to_vec()).collect()],
        CellShape::Prism => {
            // Split along the diagonal 0-3 (xy), extruded to 4-7.
            let a = vec![
                vec![0, 1, 3],
                vec![4, 5, 7],
                vec![0, 1, 5, 4],
                vec![1, 3, 7, 5],
                vec![0, 3, 7, 4],
            ];
            let b = vec![
                vec![0, 3, 2],
                vec![4, 7, 6],
                vec![0, 2, 6, 4],
                vec![2, 3, 7, 6],
                vec![0, 3, 7, 4],
            ];
            vec![a, b]
        }
        CellShape::Tet6 => {
            // Paths 0 -> 0+ea -> 0+ea+eb -> 7 over all axis orders.
            let orders = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
            orders
                .iter()
                .map(|o| {
                    let a = 1 << o[0];
                    let b = a | (1 << o[1]);
                    tet_faces([0, a, b, 7])
                })
                .collect()
        }
        CellShape::Tet5 => {
            // Even cells: corners 1, 2, 4, 7 are cut off; the central tet is 0-3-5-6. Odd cells
            // are mirrored in x (corner c -> c ^ 1) so shared faces get the same diagonal.
            let m = |c: usize| if parity { c ^ 1 } else { c };
            let tets = [[0, 3, 5, 6], [1, 0, 3, 5], [2, 0, 3, 6], [4, 0, 5, 6], [7, 3, 5, 6]];
            tets.iter()
                .map(|t| tet_faces([m(t[0]), m(t[1]), m(t[2]), m(t[3])]))
                .collect()
        }
    }
}

fn build(spec: &BoxSpec) -> Result<PolyMesh, FieldError> {
    let n = lattice_size(spec)?;
    let points = lattice_points(spec, n);
    let faces = lattice_faces(spec, &points, n)?;
    let (order, counts) = face_order(spec, &points, &faces)?;
    assemble(spec, points, &faces, &order, counts)
}

/// Lattice cells per axis, after checking the node coordinates and that the ids fit in u32.
fn lattice_size(spec: &BoxSpec) -> Result<[usize; 3], FieldError> {
    let (xs, ys, zs) = (&spec.xs, &spec.ys, &spec.zs);
    for (name, v) in [("x", xs), ("y", ys), ("z", zs)] {
        if v.len() < 2
            || v.windows(2)
                .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(FieldError::Invalid(format!(
                "{name} node coordinates must be at least two, strictly increasing"
            )));
        }
    }
    let (nx, ny, nz) = (xs.len() - 1, ys.len() - 1, zs.len() - 1);
    let nodes = (nx + 1)
        .checked_mul(ny + 1)
        .and_then(|v| v.checked_mul(nz + 1))
        .filter(|&v| v < u32::MAX as usize && v.saturating_mul(6) < u32::MAX as usize);
    if nodes.is_none() {
        return Err(FieldError::Invalid(format!(
            "{nx} × {ny} × {nz} lattice cells are too many for u32 point and cell ids"
        )));
    }
    Ok([nx, ny, nz])
}

/// The lattice nodes, x fastest, interior ones jittered.
fn lattice_points(spec: &BoxSpec, [nx, ny, nz]: [usize; 3]) -> Vec<[f64; 3]> {
    let (xs, ys, zs) = (&spec.xs, &spec.ys, &spec.zs);
    let min_d = |v: &[f64]| v.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    let dmin = [min_d(xs), min_d(ys), min_d(zs)];
    let mut rng = Rng(spec.seed);
    let mut points = Vec::with_capacity((nx + 1) * (ny + 1) * (nz + 1));
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                let mut p = [xs[i], ys[j], zs[k]];
                let interior = [i > 0 && i < nx, j > 0 && j < ny, k > 0 && k < nz];
                if spec.jitter > 0.0 && interior.iter().all(|&b| b) {
                    for a in 0..3 {
                        p[a] += spec.jitter * dmin[a] * rng.next();
                    }
                }
                points.push(p);
            }
        }
    }
    points
}

/// The distinct faces of all cells, in order of first use, each oriented out of its owner (the
/// first cell using it), with its neighbour (the second; `None` on the boundary).
#[derive(Default)]
struct Faces {
    faces: Vec<Vec<u32>>,
    owner: Vec<u32>,
    neigh: Vec<Option<u32>>,
    /// Face index by sorted point ids.
    by_key: HashMap<Vec<u32>, usize>,
}

impl Faces {
    /// Adds face `f` (point ids) of `cell`, whose centre is `cen`: the second use of a face
    /// sets its neighbour, the first orients it out of `cell`.
    fn add(&mut self, mut f: Vec<u32>, cell: u32, cen: [f64; 3], points: &[[f64; 3]]) -> Result<(), FieldError> {
        let mut key = f.clone();
        key.sort_unstable();
        match self.by_key.get(&key) {
            Some(&fi) => {
                if self.neigh[fi].is_some() {
                    return Err(FieldError::Invalid(format!("face {fi} shared by three cells")));
                }
                self.neigh[fi] = Some(cell);
            }
            None => {
                // Orient out of this (owner) cell.
                let p = |q: u32| points[q as usize];
                let mut area = [0.0; 3];
                let mut fc = [0.0; 3];
                for (m, &q) in f.iter().enumerate() {
                    let c = cross(p(q), p(f[(m + 1) % f.len()]));
                    for a in 0..3 {
                        area[a] += c[a];
                        fc[a] += p(q)[a] / f.len() as f64;
                    }
                }
                if dot(area, sub(fc, cen)) < 0.0 {
                    f.reverse();
                }
                self.by_key.insert(key, self.faces.len());
                self.faces.push(f);
                self.owner.push(cell);
                self.neigh.push(None);
            }
        }
        Ok(())
    }
}

/// Splits every lattice cell into cells (numbered in lattice order) and collects their faces.
fn lattice_faces(spec: &BoxSpec, points: &[[f64; 3]], [nx, ny, nz]: [usize; 3]) -> Result<Faces, FieldError> {
    let node = |i: usize, j: usize, k: usize| (i + (nx + 1) * (j + (ny + 1) * k)) as u32;
    let mut faces = Faces::default();
    let mut cell = 0u32;
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let corner = |c: usize| node(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
                for cf in split(spec.shape, (i + j + k) % 2 == 1) {
                    let ids: Vec<Vec<u32>> = cf.iter().map(|f| f.iter().map(|&c| corner(c)).collect()).collect();
                    let cen = point_mean(&ids, points);
                    for f in ids {
                        faces.add(f, cell, cen, points)?;
                    }
                    cell += 1;
                }
            }
        }
    }
    Ok(faces)
}

/// The mean of the points of a cell's faces (each point counted once per face).
fn point_mean(ids: &[Vec<u32>], points: &[[f64; 3]]) -> [f64; 3] {
    let mut cen = [0.0; 3];
    let mut n = 0.0;
    for f in ids {
        for &p in f {
            for a in 0..3 {
                cen[a] += points[p as usize][a];
            }
            n += 1.0;
        }
    }
    [cen[0] / n, cen[1] / n, cen[2] / n]
}

/// The final face order (internal faces, then each box side's in [`SIDE_NAMES`] order) and
/// the face count of each side; every boundary face must lie on a side.
fn face_order(spec: &BoxSpec, points: &[[f64; 3]], faces: &Faces) -> Result<(Vec<usize>, [u32; 6]), FieldError> {
    let (lo, hi) = spec.bounds();
    let (list, neigh) = (&faces.faces, &faces.neigh);
    let side_of = |f: &[u32]| -> Option<usize> {
        (0..6).find(|&s| {
            let (a, v) = (s / 2, if s % 2 == 0 { lo[s / 2] } else { hi[s / 2] });
            f.iter().all(|&q| points[q as usize][a] == v)
        })
    };
    let mut order: Vec<usize> = (0..list.len()).filter(|&f| neigh[f].is_some()).collect();
    let mut counts = [0u32; 6];
    for s in 0..6 {
        for f in 0..list.len() {
            if neigh[f].is_none() && side_of(&list[f]) == Some(s) {
                order.push(f);
                counts[s] += 1;
            }
        }
    }
    if order.len() != list.len() {
        return Err(FieldError::Invalid(
            "an unmatched face lies inside the box (non-conforming split)".into(),
        ));
    }
    Ok((order, counts))
}

/// The mesh from the faces in `order`, with one patch and surface per box side.
fn assemble(
    spec: &BoxSpec,
    points: Vec<[f64; 3]>,
    faces: &Faces,
    order: &[usize],
    counts: [u32; 6],
) -> Result<PolyMesh, FieldError> {
    let n_internal = faces.faces.len() - counts.iter().map(|&c| c as usize).sum::<usize>();
    let mut face_offsets = vec![0u32];
    let mut face_points = Vec::new();
    let mut owners = Vec::new();
    let mut neighbours = Vec::new();
    for &f in order {
        face_points.extend_from_slice(&faces.faces[f]);
        face_offsets.push(face_points.len() as u32);
        owners.push(faces.owner[f]);
        if let Some(n) = faces.neigh[f] {
            neighbours.push(n);
        }
    }
    let mut patches = Vec::new();
    let mut start = n_internal as u32;
    for s in 0..6 {
        patches.push(Patch {
            name: SIDE_NAMES[s].to_string(),
            kind: if spec.classes[s] == SurfaceClass::Opening {
                "patch"
            } else {
                "wall"
            }
            .to_string(),
            start,
            count: counts[s],
            surface: s as u32,
        });
        start += counts[s];
    }
    let surfaces = (0..6).map(|s| Surface::new(SIDE_NAMES[s], spec.classes[s])).collect();
    PolyMesh::new(points, face_offsets, face_points, owners, neighbours, patches, surfaces)
}

/// Analytic exit of the ray `o + t·d` (o inside or on the box) from the box `lo..hi`: the
/// distance and every side (in [`SIDE_NAMES`] order) whose plane it leaves through, ties within
/// `1e-12` relative included. `None` if `d` is zero.
pub fn box_exit(lo: [f64; 3], hi: [f64; 3], o: [f64; 3], d: [f64; 3]) -> Option<(f64, Vec<usize>)> {
    let mut cands = Vec::new();
    for a in 0..3 {
        if d[a] > 0.0 {
            cands.push((((hi[a] - o[a]) / d[a]).max(0.0), 2 * a + 1));
        } else if d[a] < 0.0 {
            cands.push((((lo[a] - o[a]) / d[a]).max(0.0), 2 * a));
        }
    }
    let t = cands.iter().map(|c| c.0).fold(f64::INFINITY, f64::min);
    if !t.is_finite() {
        return None;
    }
    let tol = 1e-12 * t.max(1.0);
    Some((t, cands.iter().filter(|c| c.0 <= t + tol).map(|c| c.1).collect()))
}

/// Length of the part of `o + t·d`, `0 ≤ t ≤ t_max`, with `z0 ≤ z ≤ z1` (m).
pub fn slab_length(o: [f64; 3], d: [f64; 3], t_max: f64, z0: f64, z1: f64) -> f64 {
    if d[2] == 0.0 {
        return if o[2] >= z0 && o[2] <= z1 { t_max } else { 0.0 };
    }
    let (ta, tb) = ((z0 - o[2]) / d[2], (z1 - o[2]) / d[2]);
    let (ta, tb) = if ta < tb { (ta, tb) } else { (tb, ta) };
    (tb.min(t_max) - ta.max(0.0)).max(0.0)
}

/// Merges cells into larger polyhedra: old cell `c` becomes new cell `group[c]` (new ids must
/// be `0..G`, each used). Faces between two cells of one group are dropped; the rest keep their
/// points, patches and order (internal first), re-oriented so the owner is the lower new id.
/// Merging an L of three hexes gives a non-convex cell with coplanar faces.
pub fn merge_cells(mesh: &PolyMesh, group: &[u32]) -> Result<PolyMesh, FieldError> {
    if group.len() != mesh.cell_count() {
        return Err(FieldError::Invalid(format!(
            "{} group ids for {} cells",
            group.len(),
            mesh.cell_count()
        )));
    }
    let (owner, neigh) = (mesh.owner(), mesh.neighbour());
    let mut face_offsets = vec![0u32];
    let mut face_points = Vec::new();
    let (mut owners, mut neighbours) = (Vec::new(), Vec::new());
    let mut push = |pts: &[u32], reverse: bool| {
        if reverse {
            face_points.extend(pts.iter().rev());
        } else {
            face_points.extend_from_slice(pts);
        }
        face_offsets.push(face_points.len() as u32);
    };
    for f in 0..mesh.internal_face_count() {
        let (a, b) = (group[owner[f] as usize], group[neigh[f] as usize]);
        if a != b {
            push(mesh.face(f), a > b);
            owners.push(a.min(b));
            neighbours.push(a.max(b));
        }
    }
    let n_internal = neighbours.len() as u32;
    let mut patches = mesh.patches().to_vec();
    let mut start = n_internal;
    for p in &mut patches {
        for f in p.start..p.start + p.count {
            push(mesh.face(f as usize), false);
            owners.push(group[owner[f as usize] as usize]);
        }
        p.start = start;
        start += p.count;
    }
    PolyMesh::new(
        mesh.points().to_vec(),
        face_offsets,
        face_points,
        owners,
        neighbours,
        patches,
        mesh.surfaces().to_vec(),
    )
}
