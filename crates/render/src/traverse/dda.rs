//! Exact voxel stepping (Amanatides–Woo) through rectilinear multi-mesh domains.
//!
//! Each crossed gas cell yields one segment with its exact entry and exit distance. Stretched
//! axes are handled by reading the next node coordinate on the axis being crossed, never a fixed
//! spacing. At a mesh's boundary the ray carries on into the mesh whose box it enters, whatever
//! that mesh's resolution; where no mesh continues, it leaves the domain through an opening (if
//! one covers the exit point) or stops at the outer wall. Entering a solid cell stops the ray at
//! the cell face. When a ray crosses several cell faces at the same distance (through an edge or
//! a corner), all those axes step at once, so no zero-length segment is emitted.
//!
//! Units: m. Frames: world coordinates; t is distance along the unit ray.
use crate::ray::{Hit, Ray, Segment};
use crate::traverse::TraceError;
use sightline_field::{MultiMesh, RectGrid, SurfaceClass, GAS};

/// Tolerance (m) for matching exit points to openings and to neighbouring meshes.
const GEOMETRY_TOL: f64 = 1e-7;

/// Parametric interval `[t0, t1]` of `ray` inside the closed box of `grid`, if not empty.
pub(crate) fn box_interval(grid: &RectGrid, ray: &Ray) -> Option<(f64, f64)> {
    let (lo, hi) = (grid.min(), grid.max());
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for a in 0..3 {
        let (o, d) = (ray.origin[a], ray.dir[a]);
        if d == 0.0 {
            if o < lo[a] || o > hi[a] {
                return None;
            }
        } else {
            let (mut ta, mut tb) = ((lo[a] - o) / d, (hi[a] - o) / d);
            if ta > tb {
                std::mem::swap(&mut ta, &mut tb);
            }
            t0 = t0.max(ta);
            t1 = t1.min(tb);
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// The cell along `axis` that holds coordinate `x`, choosing on a node the cell the ray enters
/// (the lower one when `d < 0`).
#[inline]
fn locate_directed(grid: &RectGrid, axis: usize, x: f64, d: f64) -> usize {
    let i = grid.locate_axis(axis, x);
    if d < 0.0 && i > 0 && grid.nodes(axis)[i] >= x {
        i - 1
    } else {
        i
    }
}

/// The mesh (other than `current`) that the ray enters at distance `t`, if any.
fn next_mesh(mm: &MultiMesh, current: usize, ray: &Ray, t: f64) -> Option<usize> {
    let scale = GEOMETRY_TOL * (1.0 + t.abs());
    mm.meshes().iter().enumerate().position(|(m, grid)| {
        m != current && box_interval(grid, ray).is_some_and(|(a, b)| a <= t + scale && b > t + scale)
    })
}

/// Traces `ray` through `mm`, appending its segments to `out`; returns what it stopped at.
pub fn trace(mm: &MultiMesh, ray: &Ray, out: &mut Vec<Segment>) -> Result<Hit, TraceError> {
    let start = ray.origin;
    let mut mesh = mm.mesh_at(start).ok_or(TraceError::OutsideDomain(start))?;
    let mut t = 0.0f64;
    let mut normal = [0.0f64; 3];
    let mut first = true;
    // Mesh changes at one distance without progress (guards against ping-pong on round-off).
    let mut idle_switches = 0usize;
    let mut last_switch_t = f64::NAN;
    // The axes by which the ray left the current mesh at its last step.
    let mut exits: [bool; 3];
    loop {
        let grid = &mm.meshes()[mesh];
        let offset = mm.cell_offset(mesh);
        let cells = grid.cells();
        // Entry cell, chosen in the direction of travel.
        let p = ray.at(t);
        let mut idx = [0usize; 3];
        for a in 0..3 {
            idx[a] = locate_directed(grid, a, p[a], ray.dir[a]);
        }
        let stride = [1isize, cells[0] as isize, (cells[0] * cells[1]) as isize];
        let mut cell = grid.cell_index(idx[0], idx[1], idx[2]);
        let mut t_next = [f64::INFINITY; 3];
        let mut step = [0isize; 3];
        for a in 0..3 {
            let d = ray.dir[a];
            if d > 0.0 {
                step[a] = 1;
                t_next[a] = (grid.nodes(a)[idx[a] + 1] - ray.origin[a]) / d;
            } else if d < 0.0 {
                step[a] = -1;
                t_next[a] = (grid.nodes(a)[idx[a]] - ray.origin[a]) / d;
            }
        }
        let blockers = grid.blockers();
        loop {
            // Solid cell: the ray stops at the face it entered by.
            let b = blockers[cell];
            if b != GAS {
                if first {
                    return Err(TraceError::InsideSolid {
                        point: start,
                        name: mm.surfaces()[b as usize].name.clone(),
                    });
                }
                let class = mm.surfaces()[b as usize].class;
                return Ok(Hit {
                    t,
                    surface: b,
                    class,
                    normal,
                });
            }
            first = false;
            // Leave this cell across the nearest face(s).
            let t_exit = t_next[0].min(t_next[1]).min(t_next[2]);
            if t_exit > t {
                out.push(Segment {
                    cell: offset + cell as u32,
                    t0: t,
                    t1: t_exit,
                });
            }
            t = t.max(t_exit);
            let mut left_mesh = false;
            // On a tie (the exit point lies on several faces, e.g. a wall at a cell row), the
            // face the ray leaves the mesh by gives the normal, not an inner face it also crosses.
            exits = [false; 3];
            for a in 0..3 {
                if t_next[a] == t_exit {
                    normal = [0.0; 3];
                    normal[a] = -(step[a] as f64);
                    let ni = idx[a] as isize + step[a];
                    if ni < 0 || ni >= cells[a] as isize {
                        left_mesh = true;
                        exits[a] = true;
                    } else {
                        idx[a] = ni as usize;
                        cell = (cell as isize + step[a] * stride[a]) as usize;
                        let node = if step[a] > 0 { idx[a] + 1 } else { idx[a] };
                        t_next[a] = (grid.nodes(a)[node] - ray.origin[a]) / ray.dir[a];
                    }
                }
            }
            if left_mesh {
                break;
            }
        }
        // Out of this mesh: into a neighbour, through an opening, or against the outer wall.
        if let Some(m) = next_mesh(mm, mesh, ray, t) {
            idle_switches = if t == last_switch_t { idle_switches + 1 } else { 0 };
            last_switch_t = t;
            if idle_switches > mm.meshes().len() {
                return Err(TraceError::Stalled {
                    origin: start,
                    cell: mm.cell_offset(mesh),
                    t,
                    why: "the ray cannot leave a mesh boundary (overlapping meshes?)".into(),
                });
            }
            mesh = m;
            continue;
        }
        let exit = ray.at(t);
        // On a tie (the exit point lies on several faces: a wall at a cell row or at a mesh
        // boundary), the normal is the face with no mesh beyond it, not an inner face the ray
        // crosses at the same distance.
        let beyond = 4.0 * GEOMETRY_TOL * (1.0 + t) + 1e-9;
        // Just across face `a` (and a little back along the other axes, so that round-off of
        // the exit point does not put it outside already): no mesh there means the outer face.
        let open_beyond = |a: usize| {
            let mut q = exit;
            for (b, qb) in q.iter_mut().enumerate() {
                let s = ray.dir[b].signum();
                *qb += if b == a { beyond * s } else { -beyond * s };
            }
            ray.dir[a] != 0.0 && mm.mesh_at(q).is_none()
        };
        // The axes the ray left by first, then any other (a face reached within the tolerance
        // just after the mesh was left by an inner one).
        let outer = (0..3)
            .rev()
            .find(|&a| exits[a] && open_beyond(a))
            .or_else(|| (0..3).rev().find(|&a| !exits[a] && open_beyond(a)));
        if let Some(a) = outer {
            normal = [0.0; 3];
            normal[a] = -ray.dir[a].signum();
        }
        let (surface, class) = match mm.opening_at(exit, GEOMETRY_TOL * (1.0 + t)) {
            Some(o) => (o.surface, SurfaceClass::Opening),
            None => (mm.boundary_surface(), SurfaceClass::Wall),
        };
        return Ok(Hit {
            t,
            surface,
            class,
            normal,
        });
    }
}
