//! Rectilinear grids (FDS meshes), possibly stretched, and several of them assembled into one
//! domain ([`MultiMesh`]).
//!
//! Invariants: node coordinates per axis are finite and strictly increasing, in m; a grid of
//! `nx × ny × nz` cells has `(nx+1)(ny+1)(nz+1)` nodes. Local cell index `i + nx (j + ny k)`
//! (i fastest, FDS/Fortran order); local node index `i + (nx+1) (j + (ny+1) k)`. Global ids add
//! the mesh's offset ([`MultiMesh::cell_offset`], [`MultiMesh::node_offset`]). A cell is gas when
//! its blocker is [`GAS`], otherwise it is solid and the blocker is the index of its surface.
use crate::error::FieldError;
use crate::surface::{Surface, SurfaceClass};

/// Blocker value of a gas (non-solid) cell.
pub const GAS: u32 = u32::MAX;

/// One axis-aligned rectilinear grid.
#[derive(Debug, Clone, PartialEq)]
pub struct RectGrid {
    /// Mesh name (FDS mesh ID; need not be unique).
    pub name: String,
    nodes: [Vec<f64>; 3],
    blocker: Vec<u32>,
}

fn check_axis(mesh: &str, axis: char, nodes: &[f64]) -> Result<(), FieldError> {
    if nodes.len() < 2 {
        return Err(FieldError::TooFewNodes {
            mesh: mesh.to_string(),
            axis,
            nodes: nodes.len(),
        });
    }
    for (index, w) in nodes.windows(2).enumerate() {
        if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
            return Err(FieldError::NodesNotIncreasing {
                mesh: mesh.to_string(),
                axis,
                index: index + 1,
                value: w[1],
            });
        }
    }
    Ok(())
}

impl RectGrid {
    /// A grid from its node coordinates along x, y and z (m). All cells start as gas.
    pub fn new(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>, z: Vec<f64>) -> Result<Self, FieldError> {
        let name = name.into();
        check_axis(&name, 'x', &x)?;
        check_axis(&name, 'y', &y)?;
        check_axis(&name, 'z', &z)?;
        let cells = (x.len() as u64 - 1) * (y.len() as u64 - 1) * (z.len() as u64 - 1);
        let nodes = x.len() as u64 * y.len() as u64 * z.len() as u64;
        if nodes >= u32::MAX as u64 {
            return Err(FieldError::TooLarge {
                what: "nodes",
                count: nodes,
                limit: u32::MAX as u64 - 1,
            });
        }
        Ok(RectGrid {
            name,
            nodes: [x, y, z],
            blocker: vec![GAS; cells as usize],
        })
    }

    /// A uniform grid between `min` and `max` with `cells` cells per axis.
    pub fn uniform(
        name: impl Into<String>,
        min: [f64; 3],
        max: [f64; 3],
        cells: [usize; 3],
    ) -> Result<Self, FieldError> {
        let axis = |a: usize| -> Vec<f64> {
            (0..=cells[a])
                .map(|i| min[a] + (max[a] - min[a]) * i as f64 / cells[a].max(1) as f64)
                .collect()
        };
        Self::new(name, axis(0), axis(1), axis(2))
    }

    /// Node coordinates along `axis` (0 = x, 1 = y, 2 = z), m.
    pub fn nodes(&self, axis: usize) -> &[f64] {
        &self.nodes[axis]
    }

    /// Cells per axis.
    pub fn cells(&self) -> [usize; 3] {
        [
            self.nodes[0].len() - 1,
            self.nodes[1].len() - 1,
            self.nodes[2].len() - 1,
        ]
    }

    /// Total cell count.
    pub fn cell_count(&self) -> usize {
        self.blocker.len()
    }

    /// Total node count.
    pub fn node_count(&self) -> usize {
        self.nodes.iter().map(Vec::len).product()
    }

    /// Lower corner (m).
    pub fn min(&self) -> [f64; 3] {
        [self.nodes[0][0], self.nodes[1][0], self.nodes[2][0]]
    }

    /// Upper corner (m).
    pub fn max(&self) -> [f64; 3] {
        [
            *self.nodes[0].last().unwrap(),
            *self.nodes[1].last().unwrap(),
            *self.nodes[2].last().unwrap(),
        ]
    }

    /// Smallest cell width over all axes (m).
    pub fn min_cell_size(&self) -> f64 {
        self.nodes
            .iter()
            .flat_map(|n| n.windows(2).map(|w| w[1] - w[0]))
            .fold(f64::INFINITY, f64::min)
    }

    /// True when an axis has unequal cell widths (beyond 1e-6 relative).
    pub fn is_stretched(&self) -> bool {
        self.nodes.iter().any(|n| {
            let first = n[1] - n[0];
            n.windows(2)
                .any(|w| ((w[1] - w[0]) - first).abs() > 1e-6 * first.abs().max(1e-12))
        })
    }

    /// Local cell index of cell (i, j, k).
    #[inline]
    pub fn cell_index(&self, i: usize, j: usize, k: usize) -> usize {
        let [nx, ny, _] = self.cells();
        i + nx * (j + ny * k)
    }

    /// Local node index of node (i, j, k).
    #[inline]
    pub fn node_index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.nodes[0].len() * (j + self.nodes[1].len() * k)
    }

    /// Blocker of every cell: [`GAS`] or the surface index of the solid that fills it.
    pub fn blockers(&self) -> &[u32] {
        &self.blocker
    }

    /// Fills the cells whose centres lie inside the box `min..max` with `surface`. Returns the
    /// number of cells filled. FDS obstructions are node-aligned, so centre tests are exact there.
    pub fn block_box(&mut self, min: [f64; 3], max: [f64; 3], surface: u32) -> usize {
        let ranges: Vec<(usize, usize)> = (0..3)
            .map(|a| {
                let n = &self.nodes[a];
                let lo = n
                    .windows(2)
                    .position(|w| 0.5 * (w[0] + w[1]) > min[a])
                    .unwrap_or(n.len() - 1);
                let hi = n
                    .windows(2)
                    .rposition(|w| 0.5 * (w[0] + w[1]) < max[a])
                    .map_or(0, |p| p + 1);
                (lo, hi)
            })
            .collect();
        let mut filled = 0;
        for k in ranges[2].0..ranges[2].1 {
            for j in ranges[1].0..ranges[1].1 {
                for i in ranges[0].0..ranges[0].1 {
                    let c = self.cell_index(i, j, k);
                    self.blocker[c] = surface;
                    filled += 1;
                }
            }
        }
        filled
    }

    /// Marks one cell solid with `surface`, or gas with [`GAS`].
    pub fn set_blocker(&mut self, cell: usize, surface: u32) {
        self.blocker[cell] = surface;
    }

    /// The cell along `axis` that holds coordinate `x`, clamped to the grid (a point on an
    /// inner node belongs to the upper cell).
    #[inline]
    pub fn locate_axis(&self, axis: usize, x: f64) -> usize {
        let n = &self.nodes[axis];
        let last = n.len() - 2;
        match n.binary_search_by(|probe| probe.partial_cmp(&x).unwrap_or(std::cmp::Ordering::Less)) {
            Ok(i) => i.min(last),
            Err(0) => 0,
            Err(i) => (i - 1).min(last),
        }
    }

    /// True when `p` lies inside the closed box of the grid.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        let (lo, hi) = (self.min(), self.max());
        (0..3).all(|a| p[a] >= lo[a] && p[a] <= hi[a])
    }
}

/// An opening to ambient on the domain's outer boundary: an axis-aligned rectangle (one of
/// its extents is zero, or very thin). A ray leaving the domain through it records "opening".
#[derive(Debug, Clone, PartialEq)]
pub struct Opening {
    /// Lower corner (m).
    pub min: [f64; 3],
    /// Upper corner (m).
    pub max: [f64; 3],
    /// Index of its surface.
    pub surface: u32,
}

impl Opening {
    /// True when `p` lies in the rectangle, widened by `tol` metres on every side.
    pub fn contains(&self, p: [f64; 3], tol: f64) -> bool {
        (0..3).all(|a| p[a] >= self.min[a] - tol && p[a] <= self.max[a] + tol)
    }
}

/// A coloured rectangle lying on a surface (an FDS vent that is not an opening: a burner, a
/// supply grille, a door drawn on a wall). Rays are not affected; the clear scene paints it.
#[derive(Debug, Clone, PartialEq)]
pub struct Vent {
    /// Name, for scene colours (`VENT 1.3 (BURNER)`).
    pub name: String,
    /// Lower corner (m).
    pub min: [f64; 3],
    /// Upper corner (m); one extent equals the lower one (the vent is planar).
    pub max: [f64; 3],
    /// Colour from the input, linear RGB 0..1, if any.
    pub colour: Option<[f32; 3]>,
}

impl Vent {
    /// True when `p` lies on the rectangle, widened by `tol` m on every side.
    pub fn contains(&self, p: [f64; 3], tol: f64) -> bool {
        (0..3).all(|a| p[a] >= self.min[a] - tol && p[a] <= self.max[a] + tol)
    }
}

/// Several rectilinear grids forming one domain, with the surfaces their solids refer to and
/// the openings on the outer boundary.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiMesh {
    meshes: Vec<RectGrid>,
    cell_offsets: Vec<u32>,
    node_offsets: Vec<u32>,
    surfaces: Vec<Surface>,
    openings: Vec<Opening>,
    boundary_surface: u32,
    vents: Vec<Vent>,
}

impl MultiMesh {
    /// Assembles grids. A wall surface named `outer boundary` is appended to `surfaces`; it is
    /// what a ray records when it leaves the domain anywhere but through an opening.
    pub fn new(meshes: Vec<RectGrid>, mut surfaces: Vec<Surface>, openings: Vec<Opening>) -> Result<Self, FieldError> {
        if meshes.is_empty() {
            return Err(FieldError::Invalid("a domain needs at least one mesh".into()));
        }
        let boundary_surface = surfaces.len() as u32;
        surfaces.push(Surface::new("outer boundary", SurfaceClass::Wall));
        let mut cell_offsets = Vec::with_capacity(meshes.len() + 1);
        let mut node_offsets = Vec::with_capacity(meshes.len() + 1);
        let (mut cells, mut nodes) = (0u64, 0u64);
        for m in &meshes {
            cell_offsets.push(cells as u32);
            node_offsets.push(nodes as u32);
            cells += m.cell_count() as u64;
            nodes += m.node_count() as u64;
            if nodes >= u32::MAX as u64 {
                return Err(FieldError::TooLarge {
                    what: "nodes",
                    count: nodes,
                    limit: u32::MAX as u64 - 1,
                });
            }
            for &b in m.blockers() {
                if b != GAS && b as usize >= surfaces.len() {
                    return Err(FieldError::IndexOutOfRange {
                        what: "surface",
                        index: b as u64,
                        count: surfaces.len() as u64,
                    });
                }
            }
        }
        cell_offsets.push(cells as u32);
        node_offsets.push(nodes as u32);
        for o in &openings {
            if o.surface as usize >= surfaces.len() {
                return Err(FieldError::IndexOutOfRange {
                    what: "surface",
                    index: o.surface as u64,
                    count: surfaces.len() as u64,
                });
            }
        }
        Ok(MultiMesh {
            meshes,
            cell_offsets,
            node_offsets,
            surfaces,
            openings,
            boundary_surface,
            vents: Vec::new(),
        })
    }

    /// The grids, in input order.
    pub fn meshes(&self) -> &[RectGrid] {
        &self.meshes
    }

    /// Global id of the first cell of mesh `m`; `cell_offset(meshes().len())` is the total.
    pub fn cell_offset(&self, m: usize) -> u32 {
        self.cell_offsets[m]
    }

    /// Global id of the first node of mesh `m`; `node_offset(meshes().len())` is the total.
    pub fn node_offset(&self, m: usize) -> u32 {
        self.node_offsets[m]
    }

    /// The mesh that holds global cell `cell`, and the local index within it.
    pub fn mesh_of_cell(&self, cell: u32) -> (usize, usize) {
        let m = self.cell_offsets.partition_point(|&o| o <= cell) - 1;
        (m, (cell - self.cell_offsets[m]) as usize)
    }

    /// Total cells.
    pub fn cell_count(&self) -> usize {
        *self.cell_offsets.last().unwrap() as usize
    }

    /// Total nodes (interface nodes shared by two meshes are counted once per mesh).
    pub fn node_count(&self) -> usize {
        *self.node_offsets.last().unwrap() as usize
    }

    /// All surfaces; the last one is the outer boundary.
    pub fn surfaces(&self) -> &[Surface] {
        &self.surfaces
    }

    /// Openings on the outer boundary.
    pub fn openings(&self) -> &[Opening] {
        &self.openings
    }

    /// Coloured vents drawn on surfaces (they do not change what rays do).
    pub fn vents(&self) -> &[Vent] {
        &self.vents
    }

    /// Sets the coloured vents.
    pub fn set_vents(&mut self, vents: Vec<Vent>) {
        self.vents = vents;
    }

    /// Surface index recorded when a ray leaves the domain not through an opening.
    pub fn boundary_surface(&self) -> u32 {
        self.boundary_surface
    }

    /// Smallest cell width over all meshes (m).
    pub fn min_cell_size(&self) -> f64 {
        self.meshes
            .iter()
            .map(RectGrid::min_cell_size)
            .fold(f64::INFINITY, f64::min)
    }

    /// Lower and upper corners of the bounding box of all meshes (m).
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for m in &self.meshes {
            let (a, b) = (m.min(), m.max());
            for k in 0..3 {
                lo[k] = lo[k].min(a[k]);
                hi[k] = hi[k].max(b[k]);
            }
        }
        (lo, hi)
    }

    /// The first mesh (in input order) whose closed box contains `p`.
    pub fn mesh_at(&self, p: [f64; 3]) -> Option<usize> {
        self.meshes.iter().position(|m| m.contains(p))
    }

    /// A copy in which the cells of the solids with the given surface indices are gas: the
    /// domain after those obstructions were removed (FDS `HIDE_OBST`). A cell blocked by two
    /// overlapping obstructions records only the last one, so removing that one frees the cell.
    pub fn without_solids(&self, removed: &[u32]) -> MultiMesh {
        let mut out = self.clone();
        for g in &mut out.meshes {
            for b in &mut g.blocker {
                if *b != GAS && removed.contains(b) {
                    *b = GAS;
                }
            }
        }
        out
    }

    /// Cell values from node values: each cell gets the mean of its 8 corner nodes, which is
    /// the mean of the trilinear interpolant over the cell. `None` if `nodes` has the wrong
    /// length.
    pub fn node_to_cell_mean(&self, nodes: &[f32]) -> Option<Vec<f32>> {
        if nodes.len() != self.node_count() {
            return None;
        }
        let mut out = Vec::with_capacity(self.cell_count());
        for (m, g) in self.meshes.iter().enumerate() {
            let base = self.node_offsets[m] as usize;
            let [nx, ny, nz] = g.cells();
            for k in 0..nz {
                for j in 0..ny {
                    for i in 0..nx {
                        let mut sum = 0.0f64;
                        for c in 0..8 {
                            let n = g.node_index(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
                            sum += f64::from(nodes[base + n]);
                        }
                        out.push((sum / 8.0) as f32);
                    }
                }
            }
        }
        Some(out)
    }

    /// The opening whose rectangle holds boundary point `p` (tolerance `tol` m), if any.
    pub fn opening_at(&self, p: [f64; 3], tol: f64) -> Option<&Opening> {
        self.openings.iter().find(|o| o.contains(p, tol))
    }
}
