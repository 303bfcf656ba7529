//! The domain a ray travels through: a closed set of mesh kinds.
//!
//! Invariant: sample ids (cells or nodes) are global and dense, `0..sample_count(location)`.
use crate::poly::PolyMesh;
use crate::rect::MultiMesh;
use crate::surface::Surface;

/// Where a field's values sit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Location {
    /// One value per cell (cell-centred, finite-volume).
    Cell,
    /// One value per grid node (FDS SLCF, SMOKE3D, Plot3D); rectilinear meshes only.
    Node,
}

impl Location {
    /// `cell` or `node`.
    pub fn name(self) -> &'static str {
        match self {
            Location::Cell => "cell",
            Location::Node => "node",
        }
    }
}

/// A computational domain.
#[derive(Debug, Clone, PartialEq)]
pub enum Domain {
    /// One or more axis-aligned rectilinear grids (FDS).
    Rectilinear(MultiMesh),
    /// One polyhedral mesh (OpenFOAM, VTK unstructured).
    Polyhedral(PolyMesh),
}

impl Domain {
    /// Total number of cells.
    pub fn cell_count(&self) -> usize {
        match self {
            Domain::Rectilinear(m) => m.cell_count(),
            Domain::Polyhedral(p) => p.cell_count(),
        }
    }

    /// Number of samples at `location` (`None` where that location does not exist, nodes of a
    /// polyhedral mesh).
    pub fn sample_count(&self, location: Location) -> Option<usize> {
        match (self, location) {
            (_, Location::Cell) => Some(self.cell_count()),
            (Domain::Rectilinear(m), Location::Node) => Some(m.node_count()),
            (Domain::Polyhedral(_), Location::Node) => None,
        }
    }

    /// The surfaces hits refer to.
    pub fn surfaces(&self) -> &[Surface] {
        match self {
            Domain::Rectilinear(m) => m.surfaces(),
            Domain::Polyhedral(p) => p.surfaces(),
        }
    }

    /// Coloured vents drawn on surfaces (rectilinear domains; none for polyhedral ones, whose
    /// patches are surfaces themselves).
    pub fn vents(&self) -> &[crate::Vent] {
        match self {
            Domain::Rectilinear(m) => m.vents(),
            Domain::Polyhedral(_) => &[],
        }
    }

    /// Bounding box (m).
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        match self {
            Domain::Rectilinear(m) => m.bounds(),
            Domain::Polyhedral(p) => p.bounds(),
        }
    }
}
