//! The FDS domain: meshes, obstructions and open vents from a parsed `.smv`.
//!
//! Role: build a [`MultiMesh`] in GRID order (global ids = mesh offset + local id) whose solid
//! cells are the OBST index boxes of each mesh and whose openings are the OPEN vents on the
//! outer boundary.
//!
//! Invariants and choices (units m):
//! * Node coordinates are the TRN lists (never assumed uniform).
//! * Each obstruction piece of each mesh becomes one [`Surface`] of class Obstruction, named by
//!   its `! ID` (6.9.1+) or `OBST <mesh>.<n>`; its colour is the explicit RGBA (colour index −3)
//!   or the colour of its +z face's SURF, else none. An obstruction spanning meshes is listed by
//!   FDS in each mesh, so each mesh's cells are marked from its own list.
//! * Index box `i1..i2` (nodes) blocks cells `i1..i2−1` (0-based). A thin obstruction (one
//!   zero-width axis) is thickened to one cell on its upper side (the lower side at the mesh's
//!   upper end), so rays cannot slip through partitions; the error is at most one cell.
//! * A zero-width piece on a face a mesh shares with a neighbouring mesh is the trace FDS
//!   writes of a wall that lies in the neighbour (or of a thin wall on the boundary, listed by
//!   both meshes). It is thickened only where the neighbour's cell just across the face is gas
//!   ([`thicken_on_shared_faces`]): a wall ending on a mesh boundary keeps its `.smv` extent, and
//!   a zero-width wall on the boundary becomes one cell (on the upper side, as inside a mesh),
//!   never two.
//! * Obstructions are marked in `.smv` order, a cell keeping the last one that covers it. When
//!   the boxes overlap little (their volumes sum to at most [`DIRECT_FILL_FACTOR`] × the mesh's
//!   cells) each box is filled directly; otherwise a sweep over compressed coordinates marks
//!   every cell once ([`mark_by_sweep`]), so 20,000 boxes spanning a 200³ mesh cost about as
//!   much as the mesh, not 20,000 times it.
//! * The meshes are charged to the run's memory budget (4 bytes per cell for the blockers, 8
//!   per node coordinate), summed over all meshes, before any grid is allocated.
//! * A vent is an opening when its surface is `OPEN` (or its surface index is unknown and its
//!   colour index is negative, FDS's mark for OPEN/MIRROR), it is planar, and it lies on the
//!   outer boundary (no mesh just beyond it). Each becomes an [`Opening`] with its own Surface of
//!   class Opening, without a colour (FDS's OPEN colour is Smokeview's magenta marker). Other vents do not change the traversal and are not turned into surfaces.
use super::smv::{Smv, SmvMesh, SmvObst, SmvVent};
use crate::error::{InputError, Limits, Place};
use sightline_field::{MultiMesh, Opening, RectGrid, Surface, SurfaceClass, Vent, GAS};

/// Boxes whose volumes sum to at most this many times the mesh's cells are filled one by one
/// (cost: their volume); above it, [`mark_by_sweep`] (cost: about 10 × the cells).
pub const DIRECT_FILL_FACTOR: u64 = 4;

/// Counts of what the domain builder did, for summaries.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DomainStats {
    /// Obstruction pieces turned into surfaces.
    pub obstructions: usize,
    /// Thin obstructions thickened to one cell.
    pub thin_obstructions: usize,
    /// Cells of zero-width pieces on a shared mesh face not thickened because the neighbouring
    /// mesh's cell across the face is already solid (or holds the same thin wall).
    pub shared_face_cells_skipped: usize,
    /// Solid cells marked.
    pub solid_cells: usize,
    /// Openings found.
    pub openings: usize,
}

fn is_open_vent(smv: &Smv, v: &SmvVent) -> bool {
    match usize::try_from(v.surface).ok().and_then(|s| smv.surfaces.get(s)) {
        Some(s) => s.name.trim().eq_ignore_ascii_case("OPEN"),
        None => v.colour_index < 0,
    }
}

/// Builds the domain of a parsed `.smv`, charging its meshes to the budget of `limits` first
/// (kept for the run: the domain lives as long as the case).
pub fn build_domain(
    smv: &Smv,
    limits: &Limits,
    warnings: &mut Vec<String>,
) -> Result<(MultiMesh, DomainStats), InputError> {
    charge_meshes(smv, limits)?.keep();
    let mut grids = Vec::with_capacity(smv.meshes.len());
    let mut surfaces: Vec<Surface> = Vec::new();
    let mut stats = DomainStats::default();
    let mut deferred = Vec::new();
    for (mi, m) in smv.meshes.iter().enumerate() {
        grids.push(mesh_grid(smv, mi, m, &mut surfaces, &mut stats, &mut deferred)?);
    }
    thicken_on_shared_faces(&mut grids, &deferred, &mut stats);
    stats.solid_cells = grids
        .iter()
        .map(|g| g.blockers().iter().filter(|&&b| b != GAS).count())
        .sum();
    let openings = openings(smv, &grids, &mut surfaces, &mut stats, warnings);
    let vents = painted_vents(smv);
    let mut mm = MultiMesh::new(grids, surfaces, openings).map_err(|e| InputError::Mesh {
        path: smv.path.clone(),
        source: e,
    })?;
    mm.set_vents(vents);
    Ok((mm, stats))
}

/// Charges the blockers and node coordinates of every mesh, mesh by mesh, before any is
/// allocated: the error names the first GRID that does not fit and the cells summed so far.
fn charge_meshes(smv: &Smv, limits: &Limits) -> Result<crate::Reservation, InputError> {
    let r = limits.budget.reservation();
    let n = smv.meshes.len();
    let mut cells_so_far = 0u64;
    for (mi, m) in smv.meshes.iter().enumerate() {
        let c = m.cells.iter().fold(1u64, |a, &b| a.saturating_mul(b as u64));
        cells_so_far = cells_so_far.saturating_add(c);
        let nodes: u64 = m.cells.iter().map(|&c| c as u64 + 1).sum();
        let bytes = c.saturating_mul(4).saturating_add(nodes.saturating_mul(8));
        let what = format!(
            "mesh {} of {n} ('{}', {} x {} x {} cells; {cells_so_far} cells in meshes 1..={})",
            mi + 1,
            m.id,
            m.cells[0],
            m.cells[1],
            m.cells[2],
            mi + 1
        );
        limits.grow(&r, &smv.path, Place::Line(m.line), bytes, &what)?;
    }
    Ok(r)
}

/// A zero-width obstruction piece lying on a face that mesh `mesh` shares with another mesh,
/// marked after every mesh's other pieces by [`thicken_on_shared_faces`].
#[derive(Debug, Clone)]
struct SharedFacePiece {
    mesh: usize,
    /// The zero-width axis.
    axis: usize,
    /// True on the mesh's upper face along `axis` (thickened into its last cell layer).
    upper: bool,
    /// The one-cell-thick box it would fill.
    cells: CellBox,
    surface: u32,
}

/// True when a mesh other than `mi` holds the point just beyond face `upper` of `axis` of
/// mesh `m`, at the centre of the index box `o` (a zero-width piece on that face).
fn neighbour_beyond(smv: &Smv, mi: usize, m: &SmvMesh, o: &SmvObst, axis: usize, upper: bool) -> bool {
    let mut p = [0.0; 3];
    let mut eps = f64::INFINITY;
    for (a, (pa, n)) in p.iter_mut().zip(&m.nodes).enumerate() {
        let at = |i: i64| n.get(i.clamp(0, n.len() as i64 - 1) as usize).copied().unwrap_or(0.0);
        *pa = 0.5 * (at(o.ijk[2 * a]) + at(o.ijk[2 * a + 1]));
        for w in n.windows(2) {
            eps = eps.min(w[1] - w[0]);
        }
    }
    let n = &m.nodes[axis];
    let face = if upper { n[n.len() - 1] } else { n[0] };
    p[axis] = face + if upper { 1e-3 } else { -1e-3 } * eps.max(1e-9);
    smv.meshes.iter().enumerate().any(|(k, other)| {
        k != mi
            && (0..3).all(|a| {
                let n = &other.nodes[a];
                n.len() >= 2 && p[a] >= n[0] && p[a] <= n[n.len() - 1]
            })
    })
}

/// Marks the zero-width pieces on shared mesh faces, cell by cell, where the neighbouring
/// mesh's cell just across the face is gas. Pieces on lower faces go first (they are
/// thickened upwards, as inside a mesh); a piece on an upper face then finds the neighbour's
/// cell solid when the neighbour listed the same thin wall, so a wall on the boundary is one
/// cell thick, and a wall ending on the boundary is not thickened at all.
fn thicken_on_shared_faces(grids: &mut [RectGrid], deferred: &[SharedFacePiece], stats: &mut DomainStats) {
    for upper_pass in [false, true] {
        for piece in deferred.iter().filter(|d| d.upper == upper_pass) {
            let g = &grids[piece.mesh];
            let a = piece.axis;
            let face = if piece.upper { g.max()[a] } else { g.min()[a] };
            let delta = 1e-3 * g.min_cell_size();
            let mut marks = Vec::new();
            for k in piece.cells[2].0..piece.cells[2].1 {
                for j in piece.cells[1].0..piece.cells[1].1 {
                    for i in piece.cells[0].0..piece.cells[0].1 {
                        let ijk = [i, j, k];
                        let mut p = [0.0; 3];
                        for b in 0..3 {
                            let n = g.nodes(b);
                            p[b] = 0.5 * (n[ijk[b]] + n[ijk[b] + 1]);
                        }
                        p[a] = face + if piece.upper { delta } else { -delta };
                        let across = grids
                            .iter()
                            .enumerate()
                            .find(|(m, o)| *m != piece.mesh && o.contains(p));
                        let solid = across.is_some_and(|(_, o)| {
                            let c =
                                o.cell_index(o.locate_axis(0, p[0]), o.locate_axis(1, p[1]), o.locate_axis(2, p[2]));
                            o.blockers()[c] != GAS
                        });
                        if solid {
                            stats.shared_face_cells_skipped += 1;
                        } else {
                            marks.push(g.cell_index(i, j, k));
                        }
                    }
                }
            }
            let g = &mut grids[piece.mesh];
            for c in marks {
                g.set_blocker(c, piece.surface);
            }
        }
    }
}

/// The grid of mesh `mi` with the cells of each of its obstruction pieces blocked by a new
/// Obstruction surface; zero-width pieces on faces shared with another mesh are pushed to
/// `deferred` instead of being marked.
fn mesh_grid(
    smv: &Smv,
    mi: usize,
    m: &SmvMesh,
    surfaces: &mut Vec<Surface>,
    stats: &mut DomainStats,
    deferred: &mut Vec<SharedFacePiece>,
) -> Result<RectGrid, InputError> {
    let mut g =
        RectGrid::new(m.id.clone(), m.nodes[0].clone(), m.nodes[1].clone(), m.nodes[2].clone()).map_err(|e| {
            InputError::Mesh {
                path: smv.path.clone(),
                source: e,
            }
        })?;
    let cells = g.cells();
    let first = surfaces.len() as u32;
    let mut boxes = Vec::with_capacity(m.obsts.len());
    for (oi, o) in m.obsts.iter().enumerate() {
        let name = o.id.clone().unwrap_or_else(|| format!("OBST {}.{}", mi + 1, oi + 1));
        let colour = match o.rgba {
            Some(c) => Some([c[0], c[1], c[2]]),
            None => usize::try_from(o.surfaces[5])
                .ok()
                .and_then(|k| smv.surfaces.get(k))
                .and_then(|s| s.rgb),
        };
        let surface = surfaces.len() as u32;
        surfaces.push(Surface {
            name,
            class: SurfaceClass::Obstruction,
            colour,
        });
        stats.obstructions += 1;
        let (r, thin) = obstruction_cells(o, cells);
        if thin {
            stats.thin_obstructions += 1;
            // One zero-width axis on a mesh face with a neighbour beyond: decided later.
            let flat: Vec<usize> = (0..3).filter(|&a| o.ijk[2 * a] >= o.ijk[2 * a + 1]).collect();
            if let [a] = flat[..] {
                let i1 = o.ijk[2 * a].max(0) as usize;
                let face = if i1 == 0 {
                    Some(false)
                } else if i1 >= cells[a] {
                    Some(true)
                } else {
                    None
                };
                if let Some(upper) = face.filter(|&u| neighbour_beyond(smv, mi, m, o, a, u)) {
                    deferred.push(SharedFacePiece {
                        mesh: mi,
                        axis: a,
                        upper,
                        cells: r,
                        surface,
                    });
                    // An empty box keeps the numbering of boxes = surfaces.
                    boxes.push([(0, 0); 3]);
                    continue;
                }
            }
        }
        boxes.push(r);
    }
    if !boxes.is_empty() {
        let volume: u64 = boxes.iter().map(box_volume).fold(0, u64::saturating_add);
        let mut set = |c: usize, b: u32| g.set_blocker(c, b);
        if volume <= DIRECT_FILL_FACTOR.saturating_mul(cells.iter().product::<usize>() as u64) {
            mark_directly(cells, &boxes, first, &mut set);
        } else {
            mark_by_sweep(cells, &boxes, first, &mut set);
        }
    }
    Ok(g)
}

/// A cell range per axis, `lo..hi` (cells, 0-based).
type CellBox = [(usize, usize); 3];

fn box_volume(b: &CellBox) -> u64 {
    b.iter().map(|r| (r.1 - r.0) as u64).product()
}

/// Marks `boxes` in a mesh of `cells` in order through `set(cell, surface)` (a cell keeps the
/// last box that covers it; box `n` is surface `first + n`), one box at a time: cost Σ box
/// volumes. The reference for [`mark_by_sweep`].
fn mark_directly(cells: [usize; 3], boxes: &[CellBox], first: u32, set: &mut impl FnMut(usize, u32)) {
    let [nx, ny, _] = cells;
    for (n, r) in boxes.iter().enumerate() {
        let s = first + n as u32;
        for k in r[2].0..r[2].1 {
            for j in r[1].0..r[1].1 {
                let row = nx * (j + ny * k);
                for i in r[0].0..r[0].1 {
                    set(row + i, s);
                }
            }
        }
    }
}

/// The same blockers as [`mark_directly`], at a cost independent of how much the boxes
/// overlap: O(cells + boxes · log³) time, O(plane) extra memory.
///
/// Method: each axis is cut at the boxes' bounds (compressed coordinates; every compressed
/// cell is covered by the same boxes). The axis with the most pieces is swept with a segment
/// tree over its pieces: a box is stored at the O(log) tree nodes that tile its range. A
/// depth-first walk carries a 2-D "max" segment tree over the other two axes (box `n` stored
/// as value `n + 1` at the O(log²) nodes tiling its rectangle, max so the last box wins); at a
/// leaf (one piece of the swept axis) the tree is pushed down to its leaves, which hold the
/// last box over each compressed cell of that slab, and the slab's cells are written.
fn mark_by_sweep(cells: [usize; 3], boxes: &[CellBox], first: u32, set: &mut impl FnMut(usize, u32)) {
    let [nx, ny, _] = cells;
    let boxes: Vec<(usize, &CellBox)> = boxes
        .iter()
        .enumerate()
        .filter(|(_, b)| b.iter().all(|r| r.0 < r.1))
        .collect();
    // Compressed coordinates: the cuts of each axis and each cell's piece.
    let mut cuts: [Vec<usize>; 3] = Default::default();
    for a in 0..3 {
        let c = &mut cuts[a];
        c.push(0);
        c.push(cells[a]);
        for (_, b) in &boxes {
            c.push(b[a].0);
            c.push(b[a].1);
        }
        c.sort_unstable();
        c.dedup();
    }
    let piece = |a: usize, x: usize| cuts[a].partition_point(|&c| c <= x) - 1;
    let pieces = [cuts[0].len() - 1, cuts[1].len() - 1, cuts[2].len() - 1];
    // The swept axis has the most pieces; the 2-D tree covers the other two (rows u, columns
    // v, v the faster-varying axis in memory).
    let s = (0..3).max_by_key(|&a| pieces[a]).unwrap_or(2);
    let (u, v) = match s {
        0 => (2, 1),
        1 => (2, 0),
        _ => (1, 0),
    };
    let (ns, nu, nv) = (pieces[s], pieces[u], pieces[v]);
    // Compressed ranges, indexed by box number (empty boxes get an empty range and are never
    // stored).
    let mut cb = vec![[(0usize, 0usize); 3]; boxes.last().map_or(0, |b| b.0 + 1)];
    // Boxes at the nodes of the swept axis' segment tree (node 1 = all pieces).
    let mut at: Vec<Vec<u32>> = vec![Vec::new(); 4 * ns.max(1)];
    for &(n, b) in &boxes {
        for a in 0..3 {
            cb[n][a] = (piece(a, b[a].0), piece(a, b[a].1 - 1) + 1);
        }
        store(&mut at, 1, 0, ns, cb[n][s].0, cb[n][s].1, n as u32);
    }
    // Piece of every cell index along u and v, for writing the slabs.
    let piece_of = |a: usize| -> Vec<usize> { (0..cells[a]).map(|x| piece(a, x)).collect() };
    let (pu, pv) = (piece_of(u), piece_of(v));
    let width = 2 * nv;
    let plane = 2 * nu * width;
    let depth = usize::BITS as usize - ns.leading_zeros() as usize + 2;
    let mut levels = vec![0u32; plane * (depth + 1)];
    let mut scratch = vec![0u32; plane];
    let mut walk = Walk {
        at: &at,
        cb: &cb,
        axes: (u, v),
        tree: (nu, nv),
        levels: &mut levels,
        scratch: &mut scratch,
    };
    let mut slab = |lo: usize, leaf: &[u32]| {
        // Write the cells of piece `lo` of the swept axis.
        for x in cuts[s][lo]..cuts[s][lo + 1] {
            for (yu, &cu) in pu.iter().enumerate() {
                let row = &leaf[(nu + cu) * width + nv..(nu + cu) * width + 2 * nv];
                for (yv, &cv) in pv.iter().enumerate() {
                    let val = row[cv];
                    if val > 0 {
                        let mut ijk = [0usize; 3];
                        ijk[s] = x;
                        ijk[u] = yu;
                        ijk[v] = yv;
                        set(ijk[0] + nx * (ijk[1] + ny * ijk[2]), first + val - 1);
                    }
                }
            }
        }
    };
    walk.run(1, 0, ns, 0, &mut slab);
}

/// Stores box `n` at the nodes of the segment tree over `lo..hi` that tile `a..b`.
fn store(at: &mut [Vec<u32>], node: usize, lo: usize, hi: usize, a: usize, b: usize, n: u32) {
    if b <= lo || hi <= a {
        return;
    }
    if a <= lo && hi <= b {
        at[node].push(n);
        return;
    }
    let mid = (lo + hi) / 2;
    store(at, 2 * node, lo, mid, a, b, n);
    store(at, 2 * node + 1, mid, hi, a, b, n);
}

/// The depth-first walk of [`mark_by_sweep`]: `levels[d]` is the 2-D tree at depth `d`
/// (rows: `2 nu` nodes of the u tree; each row `2 nv` nodes of the v tree; iterative segment
/// trees, leaves at `n..2n`).
struct Walk<'w> {
    at: &'w [Vec<u32>],
    cb: &'w [[(usize, usize); 3]],
    axes: (usize, usize),
    tree: (usize, usize),
    levels: &'w mut [u32],
    scratch: &'w mut [u32],
}

impl Walk<'_> {
    fn run(&mut self, node: usize, lo: usize, hi: usize, d: usize, slab: &mut dyn FnMut(usize, &[u32])) {
        let (nu, nv) = self.tree;
        let width = 2 * nv;
        let plane = 2 * nu * width;
        let (parent, rest) = self.levels.split_at_mut((d + 1) * plane);
        let cur = &mut rest[..plane];
        cur.copy_from_slice(&parent[d * plane..]);
        // Apply this node's boxes: chmax over the O(log²) nodes tiling each rectangle.
        for &n in &self.at[node] {
            let r = &self.cb[n as usize];
            let (ru, rv) = (r[self.axes.0], r[self.axes.1]);
            let val = n + 1;
            let (mut a, mut b) = (ru.0 + nu, ru.1 + nu);
            while a < b {
                if a & 1 == 1 {
                    chmax_row(&mut cur[a * width..(a + 1) * width], rv, nv, val);
                    a += 1;
                }
                if b & 1 == 1 {
                    b -= 1;
                    chmax_row(&mut cur[b * width..(b + 1) * width], rv, nv, val);
                }
                a >>= 1;
                b >>= 1;
            }
        }
        if hi - lo == 1 {
            // Push down: along u for every column, then along v within the leaf rows.
            let sc = &mut *self.scratch;
            sc.copy_from_slice(cur);
            for p in 1..nu {
                for c in 1..width {
                    let x = sc[p * width + c];
                    for child in [2 * p, 2 * p + 1] {
                        let y = &mut sc[child * width + c];
                        *y = (*y).max(x);
                    }
                }
            }
            for row in nu..2 * nu {
                let r = &mut sc[row * width..(row + 1) * width];
                for p in 1..nv {
                    let x = r[p];
                    r[2 * p] = r[2 * p].max(x);
                    r[2 * p + 1] = r[2 * p + 1].max(x);
                }
            }
            slab(lo, sc);
            return;
        }
        let mid = (lo + hi) / 2;
        self.run(2 * node, lo, mid, d + 1, slab);
        self.run(2 * node + 1, mid, hi, d + 1, slab);
    }
}

/// chmax of `val` over the v-tree nodes tiling `rv` in one row of the 2-D tree.
fn chmax_row(row: &mut [u32], rv: (usize, usize), nv: usize, val: u32) {
    let (mut a, mut b) = (rv.0 + nv, rv.1 + nv);
    while a < b {
        if a & 1 == 1 {
            row[a] = row[a].max(val);
            a += 1;
        }
        if b & 1 == 1 {
            b -= 1;
            row[b] = row[b].max(val);
        }
        a >>= 1;
        b >>= 1;
    }
}

/// Index box → cell ranges per axis (validated inside the mesh by the parser), and whether it
/// was thin (a zero-width axis thickened to one cell).
fn obstruction_cells(o: &SmvObst, cells: [usize; 3]) -> ([(usize, usize); 3], bool) {
    let mut r = [(0usize, 0usize); 3];
    let mut thin = false;
    for a in 0..3 {
        let (i1, i2) = (o.ijk[2 * a].max(0) as usize, o.ijk[2 * a + 1].max(0) as usize);
        let (i1, i2) = (i1.min(cells[a]), i2.min(cells[a]));
        r[a] = if i2 > i1 {
            (i1, i2)
        } else {
            thin = true;
            if i1 < cells[a] {
                (i1, i1 + 1)
            } else {
                (i1 - 1, i1)
            }
        };
    }
    (r, thin)
}

/// Openings: planar OPEN vents with no mesh just beyond them, each with a new Opening surface.
fn openings(
    smv: &Smv,
    grids: &[RectGrid],
    surfaces: &mut Vec<Surface>,
    stats: &mut DomainStats,
    warnings: &mut Vec<String>,
) -> Vec<Opening> {
    let mut openings = Vec::new();
    for (mi, m) in smv.meshes.iter().enumerate() {
        let grid = &grids[mi];
        for (vi, v) in m.vents.iter().enumerate() {
            if !is_open_vent(smv, v) {
                continue;
            }
            let lo = [v.xb[0], v.xb[2], v.xb[4]];
            let hi = [v.xb[1], v.xb[3], v.xb[5]];
            let flat: Vec<usize> = (0..3).filter(|&a| (hi[a] - lo[a]).abs() < 1e-9).collect();
            if flat.len() != 1 {
                warnings.push(format!(
                    "{}, line {}: OPEN vent {} of mesh {} is not planar; ignored",
                    smv.path.display(),
                    v.line,
                    vi + 1,
                    mi + 1
                ));
                continue;
            }
            let a = flat[0];
            let (gmin, gmax) = (grid.min(), grid.max());
            let eps = 1e-3 * grid.min_cell_size();
            let side = if (lo[a] - gmin[a]).abs() <= eps {
                -1.0
            } else if (lo[a] - gmax[a]).abs() <= eps {
                1.0
            } else {
                // An interior OPEN vent is not an opening to ambient for a ray.
                continue;
            };
            let mut c = [0.0; 3];
            for b in 0..3 {
                c[b] = 0.5 * (lo[b] + hi[b]);
            }
            c[a] = lo[a] + side * 2.0 * eps.max(1e-6);
            if grids.iter().any(|g| g.contains(c)) {
                continue;
            }
            let s = surfaces.len() as u32;
            // No colour of its own: FDS's OPEN surface is Smokeview's magenta marker, not what
            // is seen through the opening; the clear scene's opening colour (a pale sky) applies
            // unless the scene colours the vent by name.
            surfaces.push(Surface {
                name: format!("VENT {}.{} (OPEN)", mi + 1, vi + 1),
                class: SurfaceClass::Opening,
                colour: None,
            });
            openings.push(Opening {
                min: lo,
                max: hi,
                surface: s,
            });
            stats.openings += 1;
        }
    }
    openings
}

/// Other planar vents (burners, grilles, doors drawn on walls) are painted in the clear
/// scene; FDS's own exterior patches and hidden vents are left out.
fn painted_vents(smv: &Smv) -> Vec<Vent> {
    let mut vents = Vec::new();
    for (mi, m) in smv.meshes.iter().enumerate() {
        for (vi, v) in m.vents.iter().enumerate() {
            if v.dummy || v.vent_type == -2 || is_open_vent(smv, v) {
                continue;
            }
            let lo = [v.xb[0], v.xb[2], v.xb[4]];
            let hi = [v.xb[1], v.xb[3], v.xb[5]];
            if (0..3).filter(|&a| (hi[a] - lo[a]).abs() < 1e-9).count() != 1 {
                continue;
            }
            let surf = usize::try_from(v.surface).ok().and_then(|k| smv.surfaces.get(k));
            let name = match surf {
                Some(sf) => format!("VENT {}.{} ({})", mi + 1, vi + 1, sf.name),
                None => format!("VENT {}.{}", mi + 1, vi + 1),
            };
            vents.push(Vent {
                name,
                min: lo,
                max: hi,
                colour: surf.and_then(|sf| sf.rgb),
            });
        }
    }
    vents
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blockers(cells: [usize; 3], boxes: &[CellBox], sweep: bool) -> Vec<u32> {
        let mut out = vec![GAS; cells.iter().product()];
        let mut set = |c: usize, b: u32| out[c] = b;
        if sweep {
            mark_by_sweep(cells, boxes, 7, &mut set);
        } else {
            mark_directly(cells, boxes, 7, &mut set);
        }
        out
    }

    /// A small deterministic generator (xorshift), so the cases are the same on every run.
    struct Rng(u64);
    impl Rng {
        fn below(&mut self, n: usize) -> usize {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 % n as u64) as usize
        }
    }

    #[test]
    fn sweep_marks_like_direct_filling() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for case in 0..400 {
            let cells = [1 + rng.below(9), 1 + rng.below(9), 1 + rng.below(9)];
            let n = rng.below(40);
            let boxes: Vec<CellBox> = (0..n)
                .map(|_| {
                    let mut b = [(0, 0); 3];
                    for a in 0..3 {
                        let lo = rng.below(cells[a]);
                        // Mostly non-empty ranges, a few empty ones.
                        let hi = if rng.below(20) == 0 {
                            lo
                        } else {
                            lo + 1 + rng.below(cells[a] - lo)
                        };
                        b[a] = (lo, hi);
                    }
                    b
                })
                .collect();
            assert_eq!(
                blockers(cells, &boxes, true),
                blockers(cells, &boxes, false),
                "case {case}: {cells:?} {boxes:?}"
            );
        }
    }

    #[test]
    fn sweep_handles_stacked_full_boxes() {
        let cells = [5, 4, 3];
        let boxes: Vec<CellBox> = (0..50).map(|_| [(0, 5), (0, 4), (0, 3)]).collect();
        let b = blockers(cells, &boxes, true);
        assert!(b.iter().all(|&x| x == 7 + 49));
        let none = blockers(cells, &[], true);
        assert!(none.iter().all(|&x| x == GAS));
    }
}
