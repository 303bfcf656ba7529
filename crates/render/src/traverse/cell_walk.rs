//! Exact face-to-face walking through polyhedral cells ([`crate::traverse::Method::Exact`] on a
//! [`PolyMesh`]).
//!
//! Role: from the cell that holds the eye, follow the ray through shared faces and emit one
//! [`Segment`] per cell crossed with its exact entry and exit distance, up to the first boundary
//! patch (a wall stops the ray; an opening lets it out into clear ambient: both end the walk and
//! give the [`Hit`]).
//!
//! Invariants: segments are contiguous (each `t0` is the previous `t1`), increasing, of positive
//! length, and the last `t1` is `Hit::t`; their lengths therefore add up to the chord from the eye
//! to the boundary. Lengths in m, t is distance along the unit ray, world frame.
//!
//! Numerics (the rules that keep the walk from leaking out of the mesh or stalling):
//! - Every face is one surface shared by its two cells: a planar face is its plane (unit normal
//!   from the area vector, through the face centre; a face whose points all share one
//!   coordinate is exactly that coordinate plane); a non-planar face is the fan of triangles
//!   about its face centre (OpenFOAM's decomposition). Both cells use the same numbers, with the
//!   sign flipped, so a ray can only leave a cell into the cell across the face it crossed.
//! - Convex cells with planar faces, no two in one plane (checked once per cell, relative
//!   tolerance 1e-6 of the face or cell size, so rounded ASCII meshes qualify), use convex
//!   clipping: the exit is the smallest plane distance among the faces the ray points out of
//!   (`n·d > 1e-12`); faces the ray runs parallel to or along are skipped. Other cells
//!   (non-convex, warped or split faces) intersect the face triangles
//!   (barycentric tolerance 1e-9) and take the smallest exit `t ≥ t_entry − tol`, falling back to
//!   plane clipping when no triangle is hit.
//! - Box cells (of those convex cells, the ones with six sides, one facing each of −x, +x, −y,
//!   +y, −z, +z to within `MAX_TILT`, as a blockMesh or any Cartesian grid gives) evaluate only
//!   the sides the ray can leave by: per axis, the one facing the way the ray goes, both when
//!   the ray is within twice the mesh's largest tilt of parallel to that axis's faces. Every
//!   other side has `n·d < 0`, which convex clipping skips, and the sides evaluated are
//!   evaluated as there, so the exit is the same to the bit (the reference is
//!   [`CellWalker::without_box_cells`]; `tests/poly_box.rs` runs both).
//! - Exit distances below the entry distance (rounding at edges and vertices) are clamped to it:
//!   such a cell gets no segment. Ties keep the first face in the cell's face order
//!   (deterministic). The face the ray entered by is never its exit, and while the ray stays at
//!   one point (zero-length visits, a ray through an edge or a vertex shared by many cells) the
//!   cells already visited at that point are no exit at that point, so the walk moves on to the
//!   cell the ray really enters. In a non-convex cell an outgoing crossing at the entry point may
//!   be a touch of a concave edge: the point halfway to the next crossing decides (winding
//!   number). A step counter (4 × cells + 64) ends any other loop with [`TraceError::Stalled`].
//! - The eye's cell: the cell of the nearest centre (k-d tree, [`kiddo`]) if it holds the eye
//!   (half-spaces with tolerance 1e-10 × the mesh diagonal; generalised winding number for
//!   non-convex or warped cells); otherwise the walk itself, from that centre to the eye, with
//!   these same faces (so an eye on a vertex, an edge or a warped face lands in a cell that is
//!   consistent with the walk); otherwise the 16 nearest, then every cell whose box holds the
//!   eye. No cell → [`TraceError::OutsideDomain`].
// Axis-index loops read closer to the formulas than iterator chains here.
#![allow(clippy::needless_range_loop)]
use crate::ray::{Hit, Ray, Segment};
use crate::traverse::TraceError;
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use rayon::prelude::*;
use sightline_field::vec3::{add, cross, dot, norm, scale, sub};
use sightline_field::PolyMesh;
use std::num::NonZeroUsize;

/// Marks a boundary side (no cell across it).
const NO_CELL: u32 = u32::MAX;
/// Marks "no face" (the eye's cell was not entered through a face).
const NO_FACE: u32 = u32::MAX;
/// `|n·d|` at or below this (unit vectors) means the ray runs parallel to the face.
const PARALLEL: f64 = 1e-12;
/// Barycentric tolerance of the ray-triangle test.
const BARY: f64 = 1e-9;
/// Geometric tolerance, relative to the face size (√area) or cell size (∛volume): a face whose
/// points are within it of its plane is planar, a cell whose points are within it inside all its
/// face planes is convex, two faces of a cell whose planes agree to it are coplanar. A mesh
/// written with 7 significant digits still walks on the fast path; faces then move by at most
/// `FLAT` × their size, and both cells of a face use the same plane, so nothing leaks.
const FLAT: f64 = 1e-6;
/// Most cells visited at one point before the walk gives up.
const MAX_RUN: usize = 64;
/// Candidates tried after the nearest centre when locating the eye.
const LOCATE_CANDIDATES: usize = 16;

/// One face of one cell, oriented out of that cell: the plane `n·x = d`, the cell across it.
#[derive(Debug, Clone, Copy)]
struct Side {
    n: [f64; 3],
    d: f64,
    next: u32,
    face: u32,
}

/// A box cell's sides by the axis and way they face (slot `2a` facing −a, `2a + 1` facing +a):
/// the index of each among the cell's sides.
type BoxSlots = [u8; 6];
/// The slots of a cell that is not a box cell.
const NOT_BOX: BoxSlots = [u8::MAX; 6];
/// Largest length of the off-axis part of a box side's unit normal.
const MAX_TILT: f64 = 1e-2;

/// One triangle of a face's fan, in the owner's orientation (`n` unit, out of the owner), with
/// its barycentric constants (`inv_den` is NaN for a degenerate triangle, which never hits).
#[derive(Debug, Clone, Copy)]
struct Tri {
    p0: [f64; 3],
    e1: [f64; 3],
    e2: [f64; 3],
    n: [f64; 3],
    d00: f64,
    d01: f64,
    d11: f64,
    inv_den: f64,
}

/// Bounds of a triangulated face: mean unit normal (owner orientation), an upper bound of
/// `|n_triangle − n|` (so `n·d + warp ≤ 0` means no triangle faces along `d`), centre and
/// radius of a sphere holding the face.
#[derive(Debug, Clone, Copy)]
struct FaceBound {
    n: [f64; 3],
    warp: f64,
    c: [f64; 3],
    r: f64,
}

/// Prepared walker over one polyhedral mesh: oriented face planes per cell, face triangles
/// where needed, and a k-d tree of cell centres.
pub struct CellWalker {
    side_off: Vec<u32>,
    sides: Vec<Side>,
    /// Per side: the cell is the face's neighbour (the stored face orientation points into it).
    side_flip: Vec<bool>,
    fast: Vec<bool>,
    /// Per cell: its sides by the way they face, or `NOT_BOX`.
    box_slots: Vec<BoxSlots>,
    box_count: usize,
    /// Largest off-axis length of a box side's normal (0 on a Cartesian grid).
    box_tilt: f64,
    tri_off: Vec<u32>,
    tris: Vec<Tri>,
    /// Per face where any cell needs triangles (empty when every cell is fast).
    bounds: Vec<FaceBound>,
    tree: Option<ImmutableKdTree<f64, 3>>,
    centres: Vec<[f64; 3]>,
    cell_box: Vec<([f64; 3], [f64; 3])>,
    lo: [f64; 3],
    hi: [f64; 3],
    tol: f64,
    tol_t: f64,
    max_steps: usize,
}

/// The exit found from one cell: distance, index into `sides`, outward unit normal there.
#[derive(Debug, Clone, Copy)]
struct Exit {
    t: f64,
    k: usize,
    n: [f64; 3],
}

// Stages of `CellWalker::new`.

/// A face's plane in the owner's orientation: unit normal, offset `n·x`, face centre.
type Plane = ([f64; 3], f64, [f64; 3]);

/// The plane of every face, and whether the face is planar (all its points within
/// `FLAT` × its size of the plane, and a non-zero area).
fn face_planes(mesh: &PolyMesh, diag: f64) -> (Vec<Plane>, Vec<bool>) {
    let pts = mesh.points();
    (0..mesh.face_count())
        .into_par_iter()
        .map(|f| {
            let (c, a) = mesh.face_centre_and_area(f);
            let mag = norm(a);
            let (n, d) = match axis_plane(mesh.face(f), pts, a) {
                Some(exact) => exact,
                None => {
                    let n = if mag > 0.0 { scale(a, 1.0 / mag) } else { [0.0; 3] };
                    (n, dot(n, c))
                }
            };
            let tol = FLAT * mag.sqrt().max(1e-12 * diag);
            let flat = mesh.face(f).iter().all(|&p| (dot(n, pts[p as usize]) - d).abs() <= tol);
            ((n, d, c), flat && mag > 0.0)
        })
        .unzip()
}

/// The plane of a face whose points all have the same coordinate along one axis: that
/// coordinate plane exactly (unit normal ±e_a the way the area vector `area` points, offset
/// `n·x`), rather than the normalised area vector, whose other components are rounding noise.
fn axis_plane(face: &[u32], pts: &[[f64; 3]], area: [f64; 3]) -> Option<([f64; 3], f64)> {
    let first = pts[*face.first()? as usize];
    let a = (0..3).find(|&a| face.iter().all(|&p| pts[p as usize][a] == first[a]))?;
    let sign = if area[a] > 0.0 {
        1.0
    } else if area[a] < 0.0 {
        -1.0
    } else {
        return None;
    };
    let mut n = [0.0; 3];
    n[a] = sign;
    Some((n, sign * first[a]))
}

/// The sides of every cell, oriented out of it (cell `c`'s are `sides[side_off[c]..side_off[c + 1]]`),
/// and which cells take the fast convex-clipping rule.
struct CellSides {
    side_off: Vec<u32>,
    sides: Vec<Side>,
    side_flip: Vec<bool>,
    fast: Vec<bool>,
}

fn cell_sides(mesh: &PolyMesh, planes: &[Plane], planar: &[bool], diag: f64) -> CellSides {
    let n_cells = mesh.cell_count();
    let (owner, neighbour) = (mesh.owner(), mesh.neighbour());
    // Per cell in parallel (the convexity check is most of the set-up), then concatenated.
    let per_cell: Vec<(Vec<Side>, Vec<bool>, bool)> = (0..n_cells)
        .into_par_iter()
        .map(|c| {
            let cf = mesh.cell_faces(c);
            let mut sides = Vec::with_capacity(cf.len());
            let mut flips = Vec::with_capacity(cf.len());
            let mut ok = true;
            for &f in cf {
                let fu = f as usize;
                let (n, d, _) = planes[fu];
                let is_owner = owner[fu] as usize == c;
                let next = if is_owner {
                    neighbour.get(fu).copied().unwrap_or(NO_CELL)
                } else {
                    owner[fu]
                };
                let (n, d) = if is_owner { (n, d) } else { (scale(n, -1.0), -d) };
                sides.push(Side { n, d, next, face: f });
                flips.push(!is_owner);
                ok &= planar[fu];
            }
            let fast = ok && is_convex_and_distinct(mesh, c, &sides, diag);
            (sides, flips, fast)
        })
        .collect();
    let mut side_off = Vec::with_capacity(n_cells + 1);
    let total: usize = per_cell.iter().map(|(s, _, _)| s.len()).sum();
    let mut sides = Vec::with_capacity(total);
    let mut side_flip = Vec::with_capacity(total);
    let mut fast = Vec::with_capacity(n_cells);
    side_off.push(0u32);
    for (s, f, ok) in per_cell {
        sides.extend(s);
        side_flip.extend(f);
        fast.push(ok);
        side_off.push(sides.len() as u32);
    }
    CellSides {
        side_off,
        sides,
        side_flip,
        fast,
    }
}

/// For a cell with planar faces (its oriented sides `own`): convex, and no two of its faces in
/// one plane.
fn is_convex_and_distinct(mesh: &PolyMesh, c: usize, own: &[Side], diag: f64) -> bool {
    let pts = mesh.points();
    let cf = mesh.cell_faces(c);
    let size = mesh.cell_volumes()[c].cbrt();
    let tol = FLAT * size.max(1e-12 * diag);
    // Convex: every point of the cell lies on the inner side of every face plane.
    for s in own {
        for &f in cf {
            for &p in mesh.face(f as usize) {
                if dot(s.n, pts[p as usize]) - s.d > tol {
                    return false;
                }
            }
        }
    }
    // Two faces in one plane (split faces, hanging nodes): a plane cannot tell which
    // of them the ray crosses, so such cells intersect the face polygons instead.
    !own.iter().enumerate().any(|(i, a)| {
        own[i + 1..]
            .iter()
            .any(|b| dot(a.n, b.n) > 1.0 - FLAT && (a.d - b.d).abs() <= tol)
    })
}

/// Triangles of the faces of slow cells (face `f`'s are `tris[tri_off[f]..tri_off[f + 1]]`),
/// and a bound of every face when any cell is slow (else none).
fn face_triangles(mesh: &PolyMesh, planes: &[Plane], fast: &[bool]) -> (Vec<u32>, Vec<Tri>, Vec<FaceBound>) {
    let n_faces = mesh.face_count();
    let pts = mesh.points();
    let mut need = vec![false; n_faces];
    for c in 0..mesh.cell_count() {
        if !fast[c] {
            for &f in mesh.cell_faces(c) {
                need[f as usize] = true;
            }
        }
    }
    let any_slow = need.iter().any(|&x| x);
    let mut tri_off = Vec::with_capacity(n_faces + 1);
    let mut tris = Vec::new();
    let mut bounds = Vec::with_capacity(if any_slow { n_faces } else { 0 });
    tri_off.push(0u32);
    for f in 0..n_faces {
        let (fn_, _, fc) = planes[f];
        let mut bound = FaceBound {
            n: fn_,
            warp: 0.0,
            c: fc,
            r: 0.0,
        };
        if need[f] {
            let fp = mesh.face(f);
            if fp.len() == 3 {
                let [a, b, c] = [fp[0], fp[1], fp[2]].map(|p| pts[p as usize]);
                tris.push(fan_triangle(a, b, c, &mut bound));
            } else {
                for i in 0..fp.len() {
                    let (p1, p2) = (pts[fp[i] as usize], pts[fp[(i + 1) % fp.len()] as usize]);
                    tris.push(fan_triangle(fc, p1, p2, &mut bound));
                }
            }
        }
        if any_slow {
            bounds.push(bound);
        }
        tri_off.push(tris.len() as u32);
    }
    (tri_off, tris, bounds)
}

/// The triangle `p0 p1 p2` of a face with its barycentric constants; widens the face's
/// `bound` (normal deviation, radius about the face centre) to hold it.
fn fan_triangle(p0: [f64; 3], p1: [f64; 3], p2: [f64; 3], bound: &mut FaceBound) -> Tri {
    let (e1, e2) = (sub(p1, p0), sub(p2, p0));
    let a = cross(e1, e2);
    let m = norm(a);
    let n = if m > 0.0 { scale(a, 1.0 / m) } else { [0.0; 3] };
    let (d00, d01, d11) = (dot(e1, e1), dot(e1, e2), dot(e2, e2));
    let den = d00 * d11 - d01 * d01;
    // A degenerate triangle gets NaN barycentrics: it never hits.
    let inv_den = if den > 0.0 && den.is_finite() {
        1.0 / den
    } else {
        f64::NAN
    };
    bound.warp = bound.warp.max(norm(sub(n, bound.n)));
    for q in [p0, p1, p2] {
        bound.r = bound.r.max(norm(sub(q, bound.c)));
    }
    Tri {
        p0,
        e1,
        e2,
        n,
        d00,
        d01,
        d11,
        inv_den,
    }
}

/// The box cells among the convex ones: six sides, one facing each of −x, +x, −y, +y, −z, +z
/// (the off-axis part of its normal at most `MAX_TILT` long); their slots, count and largest tilt.
fn box_cells(side_off: &[u32], sides: &[Side], fast: &[bool]) -> (Vec<BoxSlots>, usize, f64) {
    let mut slots = vec![NOT_BOX; fast.len()];
    let (mut count, mut tilt) = (0, 0.0f64);
    for c in 0..fast.len() {
        let own = &sides[side_off[c] as usize..side_off[c + 1] as usize];
        if !fast[c] || own.len() != 6 {
            continue;
        }
        let mut b = NOT_BOX;
        let mut cell_tilt = 0.0f64;
        for (k, s) in own.iter().enumerate() {
            let a = (0..3)
                .max_by(|&i, &j| s.n[i].abs().total_cmp(&s.n[j].abs()))
                .unwrap_or(0);
            let off = (0..3).filter(|&o| o != a).map(|o| s.n[o] * s.n[o]).sum::<f64>().sqrt();
            let slot = 2 * a + usize::from(s.n[a] > 0.0);
            if off > MAX_TILT || b[slot] != u8::MAX {
                b = NOT_BOX;
                break;
            }
            b[slot] = k as u8;
            cell_tilt = cell_tilt.max(off);
        }
        if b != NOT_BOX {
            slots[c] = b;
            count += 1;
            tilt = tilt.max(cell_tilt);
        }
    }
    (slots, count, tilt)
}

/// The axis-aligned box of every cell's points.
fn cell_boxes(mesh: &PolyMesh) -> Vec<([f64; 3], [f64; 3])> {
    let pts = mesh.points();
    (0..mesh.cell_count())
        .into_par_iter()
        .map(|c| {
            let mut b = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
            for &f in mesh.cell_faces(c) {
                for &p in mesh.face(f as usize) {
                    for a in 0..3 {
                        b.0[a] = b.0[a].min(pts[p as usize][a]);
                        b.1[a] = b.1[a].max(pts[p as usize][a]);
                    }
                }
            }
            b
        })
        .collect()
}

impl CellWalker {
    /// Prepares the walker: face planes and planarity, per-cell convexity, triangles of the
    /// faces of non-convex or warped cells, the k-d tree of cell centres.
    pub fn new(mesh: &PolyMesh) -> Self {
        let n_cells = mesh.cell_count();
        let (lo, hi) = mesh.bounds();
        let diag = norm(sub(hi, lo)).max(f64::MIN_POSITIVE);
        let (planes, planar) = face_planes(mesh, diag);
        let CellSides {
            side_off,
            sides,
            side_flip,
            fast,
        } = cell_sides(mesh, &planes, &planar, diag);
        let (box_slots, box_count, box_tilt) = box_cells(&side_off, &sides, &fast);
        let (tri_off, tris, bounds) = face_triangles(mesh, &planes, &fast);
        let centres = mesh.cell_centres().to_vec();
        let cell_box = cell_boxes(mesh);
        let tree = ImmutableKdTree::<f64, 3>::new_from_slice(&centres).ok();
        let max_steps = n_cells.saturating_mul(4).saturating_add(64);
        CellWalker {
            side_off,
            sides,
            side_flip,
            fast,
            box_slots,
            box_count,
            box_tilt,
            tri_off,
            tris,
            bounds,
            tree,
            centres,
            cell_box,
            lo,
            hi,
            tol: 1e-10 * diag,
            tol_t: 1e-12 * diag,
            max_steps,
        }
    }

    /// Number of cells walked with the fast convex-clipping rule (convex, planar faces); the rest
    /// use face triangles.
    pub fn convex_cell_count(&self) -> usize {
        self.fast.iter().filter(|&&f| f).count()
    }

    /// Number of convex cells walked as boxes (only the sides facing the way the ray goes).
    pub fn box_cell_count(&self) -> usize {
        self.box_count
    }

    /// The same walker with every box cell walked by general convex clipping: the slow
    /// reference of the box rule, for tests and benchmarks.
    pub fn without_box_cells(mut self) -> Self {
        self.box_slots.iter_mut().for_each(|b| *b = NOT_BOX);
        self.box_count = 0;
        self
    }

    /// Appends to `out` the segments of `ray` from its origin to the first boundary patch, which
    /// it returns (class `Wall`/`Obstruction` where the ray stops at a solid, `Opening` where it
    /// leaves into clear ambient; `normal` points back to the ray's side).
    pub fn trace(&self, mesh: &PolyMesh, ray: &Ray, out: &mut Vec<Segment>) -> Result<Hit, TraceError> {
        let first = out.len();
        self.walk(mesh, ray, &mut |cell, t0, t1| {
            // A non-convex cell left and re-entered at one point gives one segment.
            let mine = out.len() > first;
            match out.last_mut() {
                Some(last) if mine && last.cell == cell && last.t1 == t0 => last.t1 = t1,
                _ => out.push(Segment { cell, t0, t1 }),
            }
        })
    }

    /// The cell holding `p`, if any (see the module doc for the rule).
    pub fn locate(&self, p: [f64; 3]) -> Option<u32> {
        if !p.iter().all(|c| c.is_finite()) {
            return None;
        }
        for a in 0..3 {
            if p[a] < self.lo[a] - self.tol || p[a] > self.hi[a] + self.tol {
                return None;
            }
        }
        let c = self.nearest_centre(p)?;
        if self.contains(c as usize, p) {
            return Some(c);
        }
        // Walk from the nearest centre to p with the walker's own face geometry.
        let ctr = self.centres[c as usize];
        let v = sub(p, ctr);
        let dist = norm(v);
        if self.fast[c as usize] || self.contains(c as usize, ctr) {
            if let Some(r) = Ray::new(ctr, v) {
                match self.walk_from(c, &r, dist, &mut |_, _, _| {}) {
                    Ok(End::Reached(cell)) => return Some(cell),
                    Ok(End::Boundary { t, cell, .. }) if t >= dist - self.tol => return Some(cell),
                    _ => {}
                }
            }
        }
        // Fallback: nearest candidates, then every cell whose box holds p.
        if let (Some(tree), Some(k)) = (&self.tree, NonZeroUsize::new(LOCATE_CANDIDATES.min(self.centres.len()))) {
            for r in tree.query(&p).nearest_n::<SquaredEuclidean<f64>>(k).execute() {
                if self.contains(r.item as usize, p) {
                    return Some(r.item);
                }
            }
        }
        (0..self.centres.len())
            .find(|&c| {
                let (lo, hi) = self.cell_box[c];
                (0..3).all(|a| p[a] >= lo[a] - self.tol && p[a] <= hi[a] + self.tol) && self.contains(c, p)
            })
            .map(|c| c as u32)
    }

    /// The cell whose centre is nearest to `p` (k-d tree; linear scan if the tree could not be
    /// built). `None` only for a mesh without cells.
    pub fn nearest_centre(&self, p: [f64; 3]) -> Option<u32> {
        if let Some(tree) = &self.tree {
            return Some(tree.query(&p).nearest_one::<SquaredEuclidean<f64>>().execute().item);
        }
        let d2 = |c: &[f64; 3]| {
            let v = sub(*c, p);
            dot(v, v)
        };
        self.centres
            .iter()
            .enumerate()
            .min_by(|a, b| d2(a.1).total_cmp(&d2(b.1)))
            .map(|(i, _)| i as u32)
    }

    fn cell_sides(&self, c: usize) -> std::ops::Range<usize> {
        self.side_off[c] as usize..self.side_off[c + 1] as usize
    }

    fn contains(&self, c: usize, p: [f64; 3]) -> bool {
        let r = self.cell_sides(c);
        if self.sides[r.clone()].iter().all(|s| dot(s.n, p) - s.d <= self.tol) {
            return true;
        }
        if self.fast[c] {
            return false;
        }
        self.winding(c, p) > 0.5 - 1e-6
    }

    /// Generalised winding number of cell `c` about `p` (1 inside, 0 outside, ½ on a face):
    /// the solid angles of its outward-oriented face triangles over 4π (Van Oosterom–Strackee).
    fn winding(&self, c: usize, p: [f64; 3]) -> f64 {
        let mut omega = 0.0;
        for k in self.cell_sides(c) {
            let f = self.sides[k].face as usize;
            let flip = self.side_flip[k];
            for t in &self.tris[self.tri_off[f] as usize..self.tri_off[f + 1] as usize] {
                let a = sub(t.p0, p);
                let (b1, b2) = (add(a, t.e1), add(a, t.e2));
                let (b, cc) = if flip { (b2, b1) } else { (b1, b2) };
                let (la, lb, lc) = (norm(a), norm(b), norm(cc));
                let num = dot(a, cross(b, cc));
                let den = la * lb * lc + dot(a, b) * lc + dot(a, cc) * lb + dot(b, cc) * la;
                omega += 2.0 * num.atan2(den);
            }
        }
        omega / (4.0 * std::f64::consts::PI)
    }

    /// Exit from a convex cell with planar faces: smallest plane distance among outward faces.
    /// Cells of the current run (`run`, visited at distance `t0`) are no exit at `t0` itself.
    #[inline]
    fn exit_planes(&self, cell: usize, ray: &Ray, t0: f64, entry: u32, run: &[u32]) -> Option<Exit> {
        let (o, d) = (ray.origin, ray.dir);
        let mut best = f64::INFINITY;
        let mut bk = usize::MAX;
        let skip_run = run.len() > 1;
        for k in self.cell_sides(cell) {
            let s = &self.sides[k];
            let nd = dot(s.n, d);
            if nd <= PARALLEL || s.face == entry {
                continue;
            }
            let t = (s.d - dot(s.n, o)) / nd;
            if t < best && !(skip_run && t <= t0 + self.tol_t && run.contains(&s.next)) {
                best = t;
                bk = k;
            }
        }
        (bk != usize::MAX).then(|| Exit {
            t: best,
            k: bk,
            n: self.sides[bk].n,
        })
    }

    /// [`CellWalker::exit_planes`] of box cell `cell` outside a run of zero-length visits, over
    /// the sides in `wanted` (slots, from [`CellWalker::exit_slots`]) only: every other side has
    /// `n·d < 0`. Ties keep the first side in the cell's order, as there.
    #[inline(always)]
    fn exit_box(&self, cell: usize, slots: &BoxSlots, wanted: &[usize], ray: &Ray, entry: u32) -> Option<Exit> {
        let base = self.side_off[cell] as usize;
        let mut best = f64::INFINITY;
        let mut bk = usize::MAX;
        let mut consider = |slot: usize| {
            let k = base + usize::from(slots[slot]);
            let t = self.side_exit(k, ray, entry);
            if t < best || (t == best && k < bk && bk != usize::MAX) {
                best = t;
                bk = k;
            }
        };
        if let [a, b, c] = *wanted {
            // The usual case (no axis near parallel), unrolled.
            consider(a);
            consider(b);
            consider(c);
        } else {
            wanted.iter().for_each(|&slot| consider(slot));
        }
        (bk != usize::MAX).then(|| Exit {
            t: best,
            k: bk,
            n: self.sides[bk].n,
        })
    }

    /// Exit distance of `ray` through side `k` as convex clipping computes it: infinite (never an
    /// exit) when the ray does not point out of it or entered by it.
    #[inline(always)]
    fn side_exit(&self, k: usize, ray: &Ray, entry: u32) -> f64 {
        let s = &self.sides[k];
        let nd = dot(s.n, ray.dir);
        if nd <= PARALLEL || s.face == entry {
            return f64::INFINITY;
        }
        (s.d - dot(s.n, ray.origin)) / nd
    }

    /// The box-cell sides a ray along `ray.dir` can leave by, as slots, and how many: per axis
    /// `a`, the side facing +a when `d_a` exceeds `clear`, the one facing −a when `−d_a` does,
    /// both otherwise. With `clear = 2·tilt + 2·PARALLEL`, a side facing against the ray has
    /// `n·d ≤ −(1 − tilt²)^½·clear + tilt < PARALLEL`.
    fn exit_slots(&self, ray: &Ray) -> ([usize; 6], usize) {
        let clear = 2.0 * self.box_tilt + 2.0 * PARALLEL;
        let mut out = [0; 6];
        let mut n = 0;
        for a in 0..3 {
            let d = ray.dir[a];
            if d <= clear {
                out[n] = 2 * a;
                n += 1;
            }
            if d >= -clear {
                out[n] = 2 * a + 1;
                n += 1;
            }
        }
        (out, n)
    }

    /// Exit from any cell through its face triangles (barycentric tolerance `BARY`).
    ///
    /// An outgoing crossing at the entry distance (within `tol_t`) may be a mere touch of a
    /// concave edge or vertex while the ray goes on inside the cell: then the point halfway to
    /// the next boundary crossing of any kind decides (generalised winding number), and the
    /// ray either leaves at once or at its first outgoing crossing further on.
    fn exit_triangles(&self, cell: usize, ray: &Ray, t0: f64, entry: u32, run: &[u32]) -> Option<Exit> {
        let (near, far, _) = self.scan_triangles(cell, ray, t0, entry, run, false);
        match (near, far) {
            (Some(nr), Some(fr)) => {
                let (_, _, t_next) = self.scan_triangles(cell, ray, t0, entry, run, true);
                let inside = self.winding(cell, ray.at(0.5 * (t0 + t_next.min(fr.t)))) > 0.5;
                Some(if inside { fr } else { nr })
            }
            (Some(x), None) | (None, Some(x)) => Some(x),
            (None, None) => self.exit_planes(cell, ray, t0, entry, run),
        }
    }

    /// Crossings of the ray with the face triangles of `cell` at `t ≥ t0 − tol_t`: the first
    /// outgoing one at `t0` (near) and beyond it (far), allowed as exits; with `all`, also the
    /// first crossing of any kind beyond `t0` (the third value; infinite otherwise). Faces whose
    /// triangles cannot point along the ray (normal bound) or whose bounding sphere the ray
    /// misses are skipped.
    fn scan_triangles(
        &self,
        cell: usize,
        ray: &Ray,
        t0: f64,
        entry: u32,
        run: &[u32],
        all: bool,
    ) -> (Option<Exit>, Option<Exit>, f64) {
        let (o, d) = (ray.origin, ray.dir);
        let mut near: Option<Exit> = None;
        let mut far: Option<Exit> = None;
        let mut t_next = f64::INFINITY;
        let skip_run = run.len() > 1;
        for k in self.cell_sides(cell) {
            let s = &self.sides[k];
            let entering = s.face == entry;
            let f = s.face as usize;
            let sign = if self.side_flip[k] { -1.0 } else { 1.0 };
            let Some(fb) = self.bounds.get(f) else { continue };
            if !all && (entering || sign * dot(fb.n, d) + fb.warp <= PARALLEL) {
                continue;
            }
            let oc = sub(fb.c, o);
            let along = dot(oc, d);
            let reach = fb.r + self.tol;
            if dot(oc, oc) - along * along > reach * reach || along + reach < t0 - self.tol_t {
                continue;
            }
            let in_run = skip_run && run.contains(&s.next);
            for tri in &self.tris[self.tri_off[f] as usize..self.tri_off[f + 1] as usize] {
                let n = scale(tri.n, sign);
                let nd = dot(n, d);
                if nd.abs() <= PARALLEL {
                    continue;
                }
                let t = dot(n, sub(tri.p0, o)) / nd;
                let beyond = t > t0 + self.tol_t;
                let wanted = nd > 0.0 && !entering && (beyond || !in_run);
                if t < t0 - self.tol_t || !(wanted || (all && beyond && t < t_next)) {
                    continue;
                }
                // Barycentric coordinates of the crossing point.
                let w = sub(ray.at(t), tri.p0);
                let (d20, d21) = (dot(w, tri.e1), dot(w, tri.e2));
                let v = (tri.d11 * d20 - tri.d01 * d21) * tri.inv_den;
                let u = (tri.d00 * d21 - tri.d01 * d20) * tri.inv_den;
                if !(v >= -BARY && u >= -BARY && u + v <= 1.0 + BARY) {
                    continue;
                }
                if beyond {
                    t_next = t_next.min(t);
                }
                if wanted {
                    let slot = if beyond { &mut far } else { &mut near };
                    if slot.is_none_or(|b| t < b.t) {
                        *slot = Some(Exit { t, k, n });
                    }
                }
            }
        }
        (near, far, t_next)
    }

    /// The walk from the eye's cell to the first boundary; `emit(cell, t0, t1)` gets each
    /// positive-length segment in order.
    pub(crate) fn walk<F: FnMut(u32, f64, f64)>(
        &self,
        mesh: &PolyMesh,
        ray: &Ray,
        emit: &mut F,
    ) -> Result<Hit, TraceError> {
        let cell = self.locate(ray.origin).ok_or(TraceError::OutsideDomain(ray.origin))?;
        self.walk_located(mesh, cell, ray, emit)
    }

    /// [`CellWalker::trace`] of a ray whose origin lies in `cell`, as [`CellWalker::locate`]
    /// found it (rays from one eye share it): the same segments and hit, without locating the
    /// origin again.
    pub fn trace_located(
        &self,
        mesh: &PolyMesh,
        cell: u32,
        ray: &Ray,
        out: &mut Vec<Segment>,
    ) -> Result<Hit, TraceError> {
        let first = out.len();
        self.walk_located(mesh, cell, ray, &mut |cell, t0, t1| {
            push_merged(out, first, cell, t0, t1)
        })
    }

    /// The walk from `cell`, which holds the ray's origin, to the first boundary.
    fn walk_located<F: FnMut(u32, f64, f64)>(
        &self,
        mesh: &PolyMesh,
        cell: u32,
        ray: &Ray,
        emit: &mut F,
    ) -> Result<Hit, TraceError> {
        self.hit_of(mesh, ray, self.walk_from(cell, ray, f64::INFINITY, emit))
    }

    /// The hit of a walk of `ray` to the boundary that ended as `end`.
    fn hit_of(
        &self,
        mesh: &PolyMesh,
        ray: &Ray,
        end: Result<End, (u32, f64, &'static str)>,
    ) -> Result<Hit, TraceError> {
        let stalled = |(cell, t, why): (u32, f64, &str)| TraceError::Stalled {
            origin: ray.origin,
            cell,
            t,
            why: why.to_string(),
        };
        match end.map_err(stalled)? {
            End::Reached(cell) => Err(stalled((cell, f64::INFINITY, "the walk never reached the boundary"))),
            End::Boundary { t, k, n, cell } => {
                let face = self.sides[k].face as usize;
                let patch = mesh
                    .face_patch(face)
                    .and_then(|p| mesh.patches().get(p))
                    .ok_or_else(|| stalled((cell, t, "a boundary face belongs to no patch")))?;
                let surface = mesh
                    .surfaces()
                    .get(patch.surface as usize)
                    .ok_or_else(|| stalled((cell, t, "a patch names a missing surface")))?;
                Ok(Hit {
                    t,
                    surface: patch.surface,
                    class: surface.class,
                    normal: scale(n, -1.0),
                })
            }
        }
    }

    /// Walks `ray` from `start` (the cell holding its origin) until the boundary or until the
    /// cell holding distance `t_max`.
    fn walk_from<F: FnMut(u32, f64, f64)>(
        &self,
        start: u32,
        ray: &Ray,
        t_max: f64,
        emit: &mut F,
    ) -> Result<End, (u32, f64, &'static str)> {
        let mut walk = Walk::new(start);
        let (wanted, n_wanted) = self.exit_slots(ray);
        loop {
            if let Some(end) = self.step(&mut walk, ray, &wanted[..n_wanted], t_max, emit) {
                return end;
            }
        }
    }

    /// One cell of `walk`: its exit, the segment to `emit`, and the cell beyond; `Some` when the
    /// walk ends (at the boundary, at the cell holding `t_max`, or stalled). `wanted`: the ray's
    /// [`CellWalker::exit_slots`].
    #[inline(always)]
    fn step<F: FnMut(u32, f64, f64)>(
        &self,
        walk: &mut Walk,
        ray: &Ray,
        wanted: &[usize],
        t_max: f64,
        emit: &mut F,
    ) -> Option<Result<End, (u32, f64, &'static str)>> {
        let Walk {
            cell,
            t0,
            entry,
            run,
            run_len,
            steps,
        } = walk;
        if *steps >= self.max_steps {
            return Some(Err((*cell, *t0, "step limit reached (the walk loops)")));
        }
        *steps += 1;
        let c = *cell as usize;
        let boxed = match self.box_slots.get(c) {
            Some(b) if *b != NOT_BOX && *run_len <= 1 => Some(b),
            _ => None,
        };
        let exit = match self.fast.get(c) {
            Some(true) if boxed.is_some() => boxed.and_then(|b| self.exit_box(c, b, wanted, ray, *entry)),
            Some(true) => self.exit_planes(c, ray, *t0, *entry, &run[..*run_len]),
            Some(false) => self.exit_triangles(c, ray, *t0, *entry, &run[..*run_len]),
            None => return Some(Err((*cell, *t0, "the walk reached a cell id outside the mesh"))),
        };
        let Some(ex) = exit else {
            return Some(Err((
                *cell,
                *t0,
                "no face of the cell lets the ray out (degenerate cell?)",
            )));
        };
        if ex.t >= t_max {
            return Some(Ok(End::Reached(*cell)));
        }
        let t1 = if ex.t > *t0 { ex.t } else { *t0 };
        if t1 > *t0 {
            emit(*cell, *t0, t1);
        }
        let s = self.sides[ex.k];
        if s.next == NO_CELL {
            return Some(Ok(End::Boundary {
                t: t1,
                k: ex.k,
                n: ex.n,
                cell: *cell,
            }));
        }
        if t1 - *t0 > self.tol_t {
            *run_len = 0;
        }
        if *run_len == MAX_RUN {
            return Some(Err((*cell, t1, "too many cells meet at one point of the ray")));
        }
        run[*run_len] = s.next;
        *run_len += 1;
        *entry = s.face;
        *cell = s.next;
        *t0 = t1;
        None
    }
}

/// A walk in progress: the cell the ray is in, the distance it entered at, the face it entered
/// by, the cells visited at that distance, and the cells stepped through so far.
struct Walk {
    cell: u32,
    t0: f64,
    entry: u32,
    run: [u32; MAX_RUN],
    run_len: usize,
    steps: usize,
}

impl Walk {
    fn new(start: u32) -> Walk {
        let mut run = [0u32; MAX_RUN];
        run[0] = start;
        Walk {
            cell: start,
            t0: 0.0,
            entry: NO_FACE,
            run,
            run_len: 1,
            steps: 0,
        }
    }
}

/// Appends the segment `cell, t0..t1` to `out`, merged into the last one when that one, also
/// of this walk (at or after `first`), is of the same cell and ends at `t0` (a non-convex cell
/// left and re-entered at one point gives one segment).
#[inline(always)]
fn push_merged(out: &mut Vec<Segment>, first: usize, cell: u32, t0: f64, t1: f64) {
    let mine = out.len() > first;
    match out.last_mut() {
        Some(last) if mine && last.cell == cell && last.t1 == t0 => last.t1 = t1,
        _ => out.push(Segment { cell, t0, t1 }),
    }
}

/// How a walk ended.
enum End {
    /// At a boundary face: distance, side index, outward normal, last cell.
    Boundary { t: f64, k: usize, n: [f64; 3], cell: u32 },
    /// The cell holding the requested distance.
    Reached(u32),
}
