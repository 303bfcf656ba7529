//! Polyhedral meshes in OpenFOAM's face-based form: points, faces, owner and neighbour cells,
//! boundary patches.
//!
//! Invariants: faces `0..n_internal` are internal and have a neighbour; the rest belong to
//! patches in order, each patch a contiguous range. A face's points are listed so that its
//! right-hand normal points out of its owner (into its neighbour). Coordinates in m. Cell
//! centres and volumes are computed once, by pyramid decomposition (as OpenFOAM does).
use crate::error::FieldError;
use crate::surface::{Surface, SurfaceClass};
use crate::vec3::{cross, dot, sub};

/// One boundary patch: a contiguous range of boundary faces.
#[derive(Debug, Clone, PartialEq)]
pub struct Patch {
    /// Patch name (`walls`, `doors`, …).
    pub name: String,
    /// Patch type as the input names it (`wall`, `patch`, …).
    pub kind: String,
    /// First face.
    pub start: u32,
    /// Number of faces.
    pub count: u32,
    /// Surface index: what a ray does when it reaches this patch.
    pub surface: u32,
}

/// A polyhedral mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct PolyMesh {
    points: Vec<[f64; 3]>,
    face_offsets: Vec<u32>,
    face_points: Vec<u32>,
    owner: Vec<u32>,
    neighbour: Vec<u32>,
    patches: Vec<Patch>,
    surfaces: Vec<Surface>,
    cell_count: usize,
    cell_face_offsets: Vec<u32>,
    cell_faces: Vec<u32>,
    cell_centres: Vec<[f64; 3]>,
    cell_volumes: Vec<f64>,
    face_patch: Vec<u32>,
}

impl PolyMesh {
    /// Builds a mesh and checks every index. `face_offsets` has one entry per face plus one;
    /// `neighbour` has one entry per internal face. Every patch names a surface in `surfaces`.
    pub fn new(
        points: Vec<[f64; 3]>,
        face_offsets: Vec<u32>,
        face_points: Vec<u32>,
        owner: Vec<u32>,
        neighbour: Vec<u32>,
        patches: Vec<Patch>,
        surfaces: Vec<Surface>,
    ) -> Result<Self, FieldError> {
        let n_faces = face_offsets.len().saturating_sub(1);
        if owner.len() != n_faces {
            return Err(FieldError::Invalid(format!(
                "{} faces but {} owner entries",
                n_faces,
                owner.len()
            )));
        }
        if neighbour.len() > n_faces {
            return Err(FieldError::Invalid(format!(
                "{} neighbour entries for {} faces",
                neighbour.len(),
                n_faces
            )));
        }
        if face_offsets.first().copied().unwrap_or(0) != 0
            || face_offsets.last().copied().unwrap_or(0) as usize != face_points.len()
        {
            return Err(FieldError::Invalid(
                "face offsets do not span the face point list".into(),
            ));
        }
        for f in 0..n_faces {
            let (a, b) = (face_offsets[f], face_offsets[f + 1]);
            if b < a + 3 {
                return Err(FieldError::Invalid(format!(
                    "face {f} has {} points; at least 3 are needed",
                    b.saturating_sub(a)
                )));
            }
        }
        for &p in &face_points {
            if p as usize >= points.len() {
                return Err(FieldError::IndexOutOfRange {
                    what: "point",
                    index: p as u64,
                    count: points.len() as u64,
                });
            }
        }
        if points.iter().any(|p| p.iter().any(|c| !c.is_finite())) {
            return Err(FieldError::Invalid("a point coordinate is not finite".into()));
        }
        let cell_count = owner
            .iter()
            .chain(neighbour.iter())
            .map(|&c| c as usize + 1)
            .max()
            .unwrap_or(0);
        if cell_count == 0 {
            return Err(FieldError::Invalid("the mesh has no cells".into()));
        }
        let n_internal = neighbour.len();
        let mut face_patch = vec![u32::MAX; n_faces];
        let mut next = n_internal as u64;
        for (pi, p) in patches.iter().enumerate() {
            if p.start as u64 != next && p.count > 0 {
                return Err(FieldError::Invalid(format!(
                    "patch '{}' starts at face {} but the previous faces end at {}",
                    p.name, p.start, next
                )));
            }
            let end = p.start as u64 + p.count as u64;
            if end > n_faces as u64 {
                return Err(FieldError::IndexOutOfRange {
                    what: "patch face",
                    index: end,
                    count: n_faces as u64,
                });
            }
            if p.surface as usize >= surfaces.len() {
                return Err(FieldError::IndexOutOfRange {
                    what: "surface",
                    index: p.surface as u64,
                    count: surfaces.len() as u64,
                });
            }
            for f in p.start..p.start + p.count {
                face_patch[f as usize] = pi as u32;
            }
            if p.count > 0 {
                next = end;
            }
        }
        if next != n_faces as u64 {
            return Err(FieldError::Invalid(format!(
                "{} boundary faces belong to no patch",
                n_faces as u64 - next
            )));
        }
        // Cell → faces table.
        let mut counts = vec![0u32; cell_count + 1];
        for &c in owner.iter().chain(neighbour.iter()) {
            counts[c as usize + 1] += 1;
        }
        for c in 0..cell_count {
            counts[c + 1] += counts[c];
        }
        let mut fill = counts.clone();
        let mut cell_faces = vec![0u32; counts[cell_count] as usize];
        for (f, &c) in owner.iter().enumerate() {
            cell_faces[fill[c as usize] as usize] = f as u32;
            fill[c as usize] += 1;
        }
        for (f, &c) in neighbour.iter().enumerate() {
            cell_faces[fill[c as usize] as usize] = f as u32;
            fill[c as usize] += 1;
        }
        let mut mesh = PolyMesh {
            points,
            face_offsets,
            face_points,
            owner,
            neighbour,
            patches,
            surfaces,
            cell_count,
            cell_face_offsets: counts,
            cell_faces,
            cell_centres: Vec::new(),
            cell_volumes: Vec::new(),
            face_patch,
        };
        mesh.compute_centres()?;
        Ok(mesh)
    }

    /// Face centre and area vector (not unit; points out of the owner), by triangle fan
    /// decomposition about the point average, as OpenFOAM computes them.
    pub fn face_centre_and_area(&self, face: usize) -> ([f64; 3], [f64; 3]) {
        let pts = self.face(face);
        let n = pts.len() as f64;
        let mut avg = [0.0; 3];
        for &p in pts {
            for a in 0..3 {
                avg[a] += self.points[p as usize][a] / n;
            }
        }
        let mut area = [0.0; 3];
        let mut centre = [0.0; 3];
        let mut sum_mag = 0.0;
        for i in 0..pts.len() {
            let p0 = self.points[pts[i] as usize];
            let p1 = self.points[pts[(i + 1) % pts.len()] as usize];
            let a = cross(sub(p0, avg), sub(p1, avg));
            let mag = dot(a, a).sqrt();
            for k in 0..3 {
                area[k] += 0.5 * a[k];
                centre[k] += mag * (avg[k] + p0[k] + p1[k]) / 3.0;
            }
            sum_mag += mag;
        }
        if sum_mag > 0.0 {
            for c in &mut centre {
                *c /= sum_mag;
            }
        } else {
            centre = avg;
        }
        (centre, area)
    }

    /// Cell centres and volumes by pyramid decomposition about each cell's face-centre average.
    /// Faces and cells are independent, so both are computed in parallel; the error names the
    /// lowest bad cell, as a serial pass would.
    fn compute_centres(&mut self) -> Result<(), FieldError> {
        use rayon::prelude::*;
        let faces: Vec<([f64; 3], [f64; 3])> = (0..self.owner.len())
            .into_par_iter()
            .with_min_len(4096)
            .map(|f| self.face_centre_and_area(f))
            .collect();
        let cells: Vec<([f64; 3], f64)> = (0..self.cell_count)
            .into_par_iter()
            .with_min_len(4096)
            .map(|c| {
                let fl = self.cell_faces(c);
                let mut est = [0.0; 3];
                for &f in fl {
                    for a in 0..3 {
                        est[a] += faces[f as usize].0[a] / fl.len() as f64;
                    }
                }
                let mut vol = 0.0;
                let mut cen = [0.0; 3];
                for &f in fl {
                    let (fc, fa) = faces[f as usize];
                    let sign = if self.owner[f as usize] as usize == c {
                        1.0
                    } else {
                        -1.0
                    };
                    let pyr = sign * dot(fa, sub(fc, est)) / 3.0;
                    for a in 0..3 {
                        cen[a] += pyr * (0.75 * fc[a] + 0.25 * est[a]);
                    }
                    vol += pyr;
                }
                ([cen[0] / vol, cen[1] / vol, cen[2] / vol], vol)
            })
            .collect();
        if let Some((c, &(_, vol))) = cells.iter().enumerate().find(|(_, (_, v))| v.is_nan() || *v <= 0.0) {
            return Err(FieldError::Invalid(format!(
                "cell {c} has non-positive volume {vol:e} (faces inverted or not closed)"
            )));
        }
        (self.cell_centres, self.cell_volumes) = cells.into_iter().unzip();
        Ok(())
    }

    /// Point coordinates (m).
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }
    /// Point ids of face `f`, in order.
    pub fn face(&self, f: usize) -> &[u32] {
        &self.face_points[self.face_offsets[f] as usize..self.face_offsets[f + 1] as usize]
    }
    /// Number of faces.
    pub fn face_count(&self) -> usize {
        self.owner.len()
    }
    /// Number of internal faces.
    pub fn internal_face_count(&self) -> usize {
        self.neighbour.len()
    }
    /// Owner cell of each face.
    pub fn owner(&self) -> &[u32] {
        &self.owner
    }
    /// Neighbour cell of each internal face.
    pub fn neighbour(&self) -> &[u32] {
        &self.neighbour
    }
    /// Faces of cell `c`.
    pub fn cell_faces(&self, c: usize) -> &[u32] {
        &self.cell_faces[self.cell_face_offsets[c] as usize..self.cell_face_offsets[c + 1] as usize]
    }
    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.cell_count
    }
    /// Cell centres (m).
    pub fn cell_centres(&self) -> &[[f64; 3]] {
        &self.cell_centres
    }
    /// Cell volumes (m³).
    pub fn cell_volumes(&self) -> &[f64] {
        &self.cell_volumes
    }
    /// Boundary patches.
    pub fn patches(&self) -> &[Patch] {
        &self.patches
    }
    /// Surfaces the patches refer to.
    pub fn surfaces(&self) -> &[Surface] {
        &self.surfaces
    }
    /// Patch index of boundary face `f`, or `None` for an internal face.
    pub fn face_patch(&self, f: usize) -> Option<usize> {
        let p = self.face_patch[f];
        (p != u32::MAX).then_some(p as usize)
    }
    /// Changes what a ray does at a patch (a scene-file override). Unknown names give an error.
    pub fn set_patch_class(&mut self, name: &str, class: SurfaceClass) -> Result<(), FieldError> {
        let p = self
            .patches
            .iter()
            .position(|p| p.name == name)
            .ok_or_else(|| FieldError::Invalid(format!("no patch named '{name}'")))?;
        let s = self.patches[p].surface as usize;
        self.surfaces[s].class = class;
        Ok(())
    }
    /// Lower and upper corners of the bounding box of all points (m).
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.points {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }
}
