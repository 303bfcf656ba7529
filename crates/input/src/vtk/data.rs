//! The format-neutral result of parsing one VTK file (legacy or XML): geometry, cell and point
//! arrays, the time stored in the file.
//!
//! Invariant: arrays hold `tuples × comps` values, flattened tuple by tuple, converted to f64;
//! connectivity is checked by the converters in [`super::cells`], not here. Coordinates in the
//! file's units (m for CFD output).

/// One named data array.
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    /// Array name (`rho`, `Ysoot`, …).
    pub name: String,
    /// Components per tuple.
    pub comps: usize,
    /// Values, `comps` per tuple.
    pub values: Vec<f64>,
}

impl Array {
    /// Number of tuples.
    pub fn tuples(&self) -> usize {
        self.values.len() / self.comps.max(1)
    }
}

/// The geometry of a data set.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// Uniform grid: point counts per axis, origin, spacing (STRUCTURED_POINTS, ImageData).
    Image {
        /// Points per axis.
        dims: [usize; 3],
        /// First point.
        origin: [f64; 3],
        /// Point spacing.
        spacing: [f64; 3],
    },
    /// Axis-aligned grid with given point coordinates per axis.
    Rectilinear {
        /// x, y and z point coordinates.
        coords: [Vec<f64>; 3],
    },
    /// Curvilinear grid: points in x-fastest order.
    Structured {
        /// Points per axis.
        dims: [usize; 3],
        /// Points.
        points: Vec<[f64; 3]>,
    },
    /// Unstructured cells.
    Unstructured {
        /// Points.
        points: Vec<[f64; 3]>,
        /// Cell types (VTK numbers).
        types: Vec<u8>,
        /// Cell `c`'s point ids are `conn[offsets[c]..offsets[c+1]]`.
        offsets: Vec<usize>,
        /// Point ids.
        conn: Vec<u64>,
        /// Polyhedron face streams, per cell (empty for other cells): `nFaces, (nPts, ids…)…`.
        faces: Vec<Vec<u64>>,
    },
    /// Polygonal surface (a boundary patch file): points and polygons.
    Poly {
        /// Points.
        points: Vec<[f64; 3]>,
        /// Polygon point ids.
        polys: Vec<Vec<u64>>,
    },
}

/// One parsed VTK file.
#[derive(Debug, Clone, PartialEq)]
pub struct DataSet {
    /// Geometry.
    pub geometry: Geometry,
    /// Cell data arrays.
    pub cell_data: Vec<Array>,
    /// Point data arrays.
    pub point_data: Vec<Array>,
    /// Time the file states (legacy `TimeValue` field), if any.
    pub time: Option<f64>,
}

impl Geometry {
    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        let cells = |d: &[usize; 3]| d.iter().map(|&n| n.saturating_sub(1).max(1)).product::<usize>();
        match self {
            Geometry::Image { dims, .. } | Geometry::Structured { dims, .. } => cells(dims),
            Geometry::Rectilinear { coords } => cells(&[coords[0].len(), coords[1].len(), coords[2].len()]),
            Geometry::Unstructured { types, .. } => types.len(),
            Geometry::Poly { polys, .. } => polys.len(),
        }
    }
}
