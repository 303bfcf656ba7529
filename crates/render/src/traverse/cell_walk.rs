//! Exact face-to-face walking through polyhedral cells (placeholder until implemented).
use crate::ray::{Hit, Ray, Segment};
use crate::traverse::TraceError;
use sightline_field::PolyMesh;

/// Prepared walker over one polyhedral mesh.
pub struct CellWalker {}

impl CellWalker {
    /// Prepares the walker.
    pub fn new(_mesh: &PolyMesh) -> Self {
        CellWalker {}
    }
    /// Traces one ray.
    pub fn trace(&self, _mesh: &PolyMesh, ray: &Ray, _out: &mut Vec<Segment>) -> Result<Hit, TraceError> {
        Err(TraceError::OutsideDomain(ray.origin))
    }
}
