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
//! * A vent is an opening when its surface is `OPEN` (or its surface index is unknown and its
//!   colour index is negative, FDS's mark for OPEN/MIRROR), it is planar, and it lies on the
//!   outer boundary (no mesh just beyond it). Each becomes an [`Opening`] with its own Surface of
//!   class Opening. Other vents do not change the traversal and are not turned into surfaces.
use super::smv::{Smv, SmvMesh, SmvObst, SmvVent};
use crate::error::InputError;
use sightline_field::{MultiMesh, Opening, RectGrid, Surface, SurfaceClass, Vent};

/// Counts of what the domain builder did, for summaries.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DomainStats {
    /// Obstruction pieces turned into surfaces.
    pub obstructions: usize,
    /// Thin obstructions thickened to one cell.
    pub thin_obstructions: usize,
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

/// Builds the domain of a parsed `.smv`.
pub fn build_domain(smv: &Smv, warnings: &mut Vec<String>) -> Result<(MultiMesh, DomainStats), InputError> {
    let mut grids = Vec::with_capacity(smv.meshes.len());
    let mut surfaces: Vec<Surface> = Vec::new();
    let mut stats = DomainStats::default();
    for (mi, m) in smv.meshes.iter().enumerate() {
        grids.push(mesh_grid(smv, mi, m, &mut surfaces, &mut stats)?);
    }
    let openings = openings(smv, &grids, &mut surfaces, &mut stats, warnings);
    let vents = painted_vents(smv);
    let mut mm = MultiMesh::new(grids, surfaces, openings).map_err(|e| InputError::Mesh {
        path: smv.path.clone(),
        source: e,
    })?;
    mm.set_vents(vents);
    Ok((mm, stats))
}

/// The grid of mesh `mi` with the cells of each of its obstruction pieces blocked by a new
/// Obstruction surface.
fn mesh_grid(
    smv: &Smv,
    mi: usize,
    m: &SmvMesh,
    surfaces: &mut Vec<Surface>,
    stats: &mut DomainStats,
) -> Result<RectGrid, InputError> {
    let mut g =
        RectGrid::new(m.id.clone(), m.nodes[0].clone(), m.nodes[1].clone(), m.nodes[2].clone()).map_err(|e| {
            InputError::Mesh {
                path: smv.path.clone(),
                source: e,
            }
        })?;
    let cells = g.cells();
    for (oi, o) in m.obsts.iter().enumerate() {
        let s = surfaces.len() as u32;
        let name = o.id.clone().unwrap_or_else(|| format!("OBST {}.{}", mi + 1, oi + 1));
        let colour = match o.rgba {
            Some(c) => Some([c[0], c[1], c[2]]),
            None => usize::try_from(o.surfaces[5])
                .ok()
                .and_then(|k| smv.surfaces.get(k))
                .and_then(|s| s.rgb),
        };
        surfaces.push(Surface {
            name,
            class: SurfaceClass::Obstruction,
            colour,
        });
        stats.obstructions += 1;
        let (r, thin) = obstruction_cells(o, cells);
        if thin {
            stats.thin_obstructions += 1;
        }
        for k in r[2].0..r[2].1 {
            for j in r[1].0..r[1].1 {
                for i in r[0].0..r[0].1 {
                    let c = g.cell_index(i, j, k);
                    g.set_blocker(c, s);
                    stats.solid_cells += 1;
                }
            }
        }
    }
    Ok(g)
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
            let colour = usize::try_from(v.surface)
                .ok()
                .and_then(|k| smv.surfaces.get(k))
                .and_then(|s| s.rgb);
            surfaces.push(Surface {
                name: format!("VENT {}.{} (OPEN)", mi + 1, vi + 1),
                class: SurfaceClass::Opening,
                colour,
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
