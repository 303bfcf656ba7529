//! Fixed-step nearest-cell-centre marching through polyhedral meshes (placeholder).
use crate::ray::{Hit, Ray, Segment};
use crate::traverse::TraceError;
use sightline_field::PolyMesh;

/// Prepared fixed-step marcher over one polyhedral mesh.
pub struct PolyMarcher {
    step: f64,
}

impl PolyMarcher {
    /// Prepares the marcher.
    pub fn new(_mesh: &PolyMesh) -> Self {
        PolyMarcher { step: 0.0 }
    }
    /// Smallest cell size estimate (m).
    pub fn min_cell_size(&self) -> f64 {
        1.0
    }
    /// Sets the step (m).
    pub fn with_step(mut self, step: f64) -> Self {
        self.step = step;
        self
    }
    /// The step (m).
    pub fn step(&self) -> f64 {
        self.step
    }
    /// Traces one ray.
    pub fn trace(&self, _mesh: &PolyMesh, ray: &Ray, _out: &mut Vec<Segment>) -> Result<Hit, TraceError> {
        Err(TraceError::OutsideDomain(ray.origin))
    }
}
