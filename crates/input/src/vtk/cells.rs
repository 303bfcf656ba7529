//! Cells to faces: turns VTK cells (tetrahedra, hexahedra, voxels, wedges, pyramids,
//! polyhedra) or a curvilinear grid into a face-based [`PolyMesh`].
//!
//! Invariants: each cell's faces come from the VTK face tables, listed so that the right-hand
//! normal points out of the cell; a face whose normal points towards the cell's point average
//! is reversed (inverted or inconsistently written cells are repaired, not rejected). Faces are
//! matched between cells by their sorted point ids: a face met twice is internal (owner = the
//! lower cell, orientation of the owner), once is boundary, three times is an error. Internal
//! faces come first in owner order, then boundary faces grouped by patch. Cell ids are the
//! file's cell order. Coordinates in m.
use sightline_field::vec3::sub;
use sightline_field::{Patch, PolyMesh, Surface, SurfaceClass};
use std::collections::HashMap;

/// VTK cell type numbers read as volume cells.
pub const TETRA: u8 = 10;
/// VTK_VOXEL.
pub const VOXEL: u8 = 11;
/// VTK_HEXAHEDRON.
pub const HEXAHEDRON: u8 = 12;
/// VTK_WEDGE.
pub const WEDGE: u8 = 13;
/// VTK_PYRAMID.
pub const PYRAMID: u8 = 14;
/// VTK_POLYHEDRON.
pub const POLYHEDRON: u8 = 42;

const HEX_FACES: &[&[usize]] = &[
    &[0, 3, 2, 1],
    &[4, 5, 6, 7],
    &[0, 1, 5, 4],
    &[1, 2, 6, 5],
    &[2, 3, 7, 6],
    &[3, 0, 4, 7],
];
const TET_FACES: &[&[usize]] = &[&[0, 2, 1], &[0, 1, 3], &[1, 2, 3], &[2, 0, 3]];
const WEDGE_FACES: &[&[usize]] = &[&[0, 1, 2], &[3, 5, 4], &[0, 3, 4, 1], &[1, 4, 5, 2], &[2, 5, 3, 0]];
const PYRAMID_FACES: &[&[usize]] = &[&[0, 3, 2, 1], &[0, 1, 4], &[1, 2, 4], &[2, 3, 4], &[3, 0, 4]];
/// Voxel point order → hexahedron point order.
const VOXEL_TO_HEX: [usize; 8] = [0, 1, 3, 2, 4, 5, 7, 6];

/// A problem with a cell, in the file's numbering.
#[derive(Debug, Clone, PartialEq)]
pub struct CellError {
    /// Cell index.
    pub cell: usize,
    /// What is wrong.
    pub message: String,
}

/// Point count a fixed cell type needs.
pub fn points_of(t: u8) -> Option<usize> {
    match t {
        TETRA => Some(4),
        VOXEL | HEXAHEDRON => Some(8),
        WEDGE => Some(6),
        PYRAMID => Some(5),
        _ => None,
    }
}

/// The outward faces of one cell, as point ids, appended to `out`.
pub fn cell_faces(cell: usize, t: u8, pts: &[u64], stream: &[u64], out: &mut Vec<Vec<u32>>) -> Result<(), CellError> {
    let err = |m: String| CellError { cell, message: m };
    let id = |p: u64| u32::try_from(p).map_err(|_| err(format!("point id {p} is too large")));
    let table = match t {
        TETRA => TET_FACES,
        HEXAHEDRON | VOXEL => HEX_FACES,
        WEDGE => WEDGE_FACES,
        PYRAMID => PYRAMID_FACES,
        POLYHEDRON => {
            let nf = *stream
                .first()
                .ok_or_else(|| err("polyhedron without a face stream".into()))? as usize;
            let mut j = 1;
            for f in 0..nf {
                let k = *stream
                    .get(j)
                    .ok_or_else(|| err(format!("polyhedron face {f}: stream ends")))? as usize;
                let ids = stream
                    .get(j + 1..j + 1 + k)
                    .ok_or_else(|| err(format!("polyhedron face {f} runs past the stream")))?;
                if k < 3 {
                    return Err(err(format!("polyhedron face {f} has {k} points")));
                }
                out.push(ids.iter().map(|&p| id(p)).collect::<Result<_, _>>()?);
                j += 1 + k;
            }
            if nf < 4 {
                return Err(err(format!("a polyhedron needs at least 4 faces, found {nf}")));
            }
            return Ok(());
        }
        other => {
            return Err(err(format!(
            "VTK cell type {other} is not a volume cell sightline reads (tetra 10, voxel 11, hexahedron 12, wedge 13, \
                 pyramid 14, polyhedron 42)"
        )))
        }
    };
    let need = points_of(t).unwrap_or(0);
    if pts.len() != need {
        return Err(err(format!("cell type {t} needs {need} points, found {}", pts.len())));
    }
    for f in table {
        let mut face = Vec::with_capacity(f.len());
        for &k in *f {
            let k = if t == VOXEL { VOXEL_TO_HEX[k] } else { k };
            face.push(id(pts[k])?);
        }
        out.push(face);
    }
    Ok(())
}

/// Newell area vector of a polygon (twice the area, any polygon).
fn area(points: &[[f64; 3]], face: &[u32]) -> [f64; 3] {
    let mut n = [0.0; 3];
    for i in 0..face.len() {
        let a = points[face[i] as usize];
        let b = points[face[(i + 1) % face.len()] as usize];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    n
}

fn centroid(points: &[[f64; 3]], ids: impl Iterator<Item = u32>) -> [f64; 3] {
    let mut c = [0.0; 3];
    let mut n = 0.0;
    for p in ids {
        let q = points[p as usize];
        for k in 0..3 {
            c[k] += q[k];
        }
        n += 1.0;
    }
    if n > 0.0 {
        for x in &mut c {
            *x /= n;
        }
    }
    c
}

#[derive(Hash, PartialEq, Eq)]
enum Key {
    Small([u32; 4]),
    Big(Box<[u32]>),
}

fn key(face: &[u32]) -> Key {
    if face.len() <= 4 {
        let mut k = [u32::MAX; 4];
        k[..face.len()].copy_from_slice(face);
        k.sort_unstable();
        Key::Small(k)
    } else {
        let mut v = face.to_vec().into_boxed_slice();
        v.sort_unstable();
        Key::Big(v)
    }
}

/// A named set of boundary faces (by point ids), e.g. from a patch POLYDATA file.
#[derive(Debug, Clone)]
pub struct NamedPatch {
    /// Patch name.
    pub name: String,
    /// Class of the surface.
    pub class: SurfaceClass,
    /// Faces as mesh point ids.
    pub faces: Vec<Vec<u32>>,
}

/// Builds a [`PolyMesh`] from the faces of each cell (`cell_faces[c]`, outward or repaired
/// here). Boundary faces found in `named` go to those patches; the rest to a `boundary` wall
/// patch. Returns the mesh and the number of boundary faces no named patch claimed.
pub fn build(
    points: Vec<[f64; 3]>,
    faces_of_cells: Vec<Vec<Vec<u32>>>,
    named: &[NamedPatch],
) -> Result<(PolyMesh, usize), String> {
    build_named(points, faces_of_cells, named, "vtk")
}

/// [`build`], with the patches' type (`Patch::kind`) given: the format they come from.
pub fn build_named(
    points: Vec<[f64; 3]>,
    faces_of_cells: Vec<Vec<Vec<u32>>>,
    named: &[NamedPatch],
    kind: &str,
) -> Result<(PolyMesh, usize), String> {
    for (c, faces) in faces_of_cells.iter().enumerate() {
        for f in faces {
            if let Some(&p) = f.iter().find(|&&p| p as usize >= points.len()) {
                return Err(format!(
                    "cell {c} refers to point {p} but there are {} points",
                    points.len()
                ));
            }
        }
    }
    // Orient and match.
    let mut seen: HashMap<Key, (u32, u32)> = HashMap::new(); // key -> (cell, local face)
    let mut internal: Vec<(u32, u32, u32)> = Vec::new(); // owner, local face, neighbour
    let mut oriented: Vec<Vec<Vec<u32>>> = Vec::with_capacity(faces_of_cells.len());
    for (c, faces) in faces_of_cells.into_iter().enumerate() {
        let cc = centroid(&points, faces.iter().flatten().copied());
        let mut fs = faces;
        for f in fs.iter_mut() {
            let fc = centroid(&points, f.iter().copied());
            let a = area(&points, f);
            let d = sub(fc, cc);
            if a[0] * d[0] + a[1] * d[1] + a[2] * d[2] < 0.0 {
                f.reverse();
            }
        }
        for (l, f) in fs.iter().enumerate() {
            match seen.entry(key(f)) {
                std::collections::hash_map::Entry::Vacant(v) => {
                    v.insert((c as u32, l as u32));
                }
                std::collections::hash_map::Entry::Occupied(mut o) => {
                    let (oc, ol) = *o.get();
                    if oc == u32::MAX {
                        return Err(format!("a face of cell {c} is shared by more than two cells"));
                    }
                    if oc as usize == c {
                        return Err(format!("cell {c} has the same face twice"));
                    }
                    internal.push((oc, ol, c as u32));
                    o.insert((u32::MAX, u32::MAX));
                }
            }
        }
        oriented.push(fs);
    }
    let n_cells = oriented.len();
    if n_cells == 0 {
        return Err("the data set has no cells".into());
    }
    internal.sort_unstable();
    // Boundary faces: still unmatched entries.
    let mut boundary: Vec<(u32, u32)> = seen.values().copied().filter(|v| v.0 != u32::MAX).collect();
    boundary.sort_unstable();
    let mut patch_of: HashMap<Key, usize> = HashMap::new();
    for (i, p) in named.iter().enumerate() {
        for f in &p.faces {
            patch_of.insert(key(f), i);
        }
    }
    let mut groups: Vec<Vec<(u32, u32)>> = vec![Vec::new(); named.len() + 1];
    for &(c, l) in &boundary {
        let g = patch_of
            .get(&key(&oriented[c as usize][l as usize]))
            .copied()
            .unwrap_or(named.len());
        groups[g].push((c, l));
    }
    let unclaimed = groups[named.len()].len();
    let mut offsets = vec![0u32];
    let mut fpts: Vec<u32> = Vec::new();
    let mut owner = Vec::new();
    let mut neighbour = Vec::new();
    let push = |f: &[u32], offsets: &mut Vec<u32>, fpts: &mut Vec<u32>| -> Result<(), String> {
        fpts.extend_from_slice(f);
        offsets.push(u32::try_from(fpts.len()).map_err(|_| "too many face points".to_string())?);
        Ok(())
    };
    for &(o, l, n) in &internal {
        push(&oriented[o as usize][l as usize], &mut offsets, &mut fpts)?;
        owner.push(o);
        neighbour.push(n);
    }
    let mut patches = Vec::new();
    let mut surfaces = Vec::new();
    for (g, faces) in groups.iter().enumerate() {
        if faces.is_empty() && g == named.len() {
            continue;
        }
        let (name, class) = match named.get(g) {
            Some(p) => (p.name.clone(), p.class),
            None => ("boundary".to_string(), SurfaceClass::Wall),
        };
        let start = owner.len() as u32;
        for &(c, l) in faces {
            push(&oriented[c as usize][l as usize], &mut offsets, &mut fpts)?;
            owner.push(c);
        }
        patches.push(Patch {
            name: name.clone(),
            kind: kind.into(),
            start,
            count: faces.len() as u32,
            surface: surfaces.len() as u32,
        });
        surfaces.push(Surface::new(name, class));
    }
    let used: Vec<bool> = {
        let mut u = vec![false; n_cells];
        for &o in owner.iter().chain(&neighbour) {
            u[o as usize] = true;
        }
        u
    };
    if let Some(c) = used.iter().position(|&u| !u) {
        return Err(format!("cell {c} has no faces"));
    }
    let mesh = PolyMesh::new(points, offsets, fpts, owner, neighbour, patches, surfaces).map_err(|e| e.to_string())?;
    Ok((mesh, unclaimed))
}

/// The cells of a curvilinear grid (`dims` points per axis, x fastest) as hexahedra.
pub fn structured_hexes(dims: [usize; 3]) -> Vec<[u64; 8]> {
    let [nx, ny, nz] = dims;
    let p = |i: usize, j: usize, k: usize| (i + nx * (j + ny * k)) as u64;
    let mut out = Vec::new();
    for k in 0..nz.saturating_sub(1) {
        for j in 0..ny.saturating_sub(1) {
            for i in 0..nx.saturating_sub(1) {
                out.push([
                    p(i, j, k),
                    p(i + 1, j, k),
                    p(i + 1, j + 1, k),
                    p(i, j + 1, k),
                    p(i, j, k + 1),
                    p(i + 1, j, k + 1),
                    p(i + 1, j + 1, k + 1),
                    p(i, j + 1, k + 1),
                ]);
            }
        }
    }
    out
}
