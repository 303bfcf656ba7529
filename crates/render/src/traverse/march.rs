//! Fixed-step marching on rectilinear grids (placeholder).
use crate::ray::{Hit, Ray, Segment};
use crate::traverse::TraceError;
use sightline_field::MultiMesh;

/// Traces one ray.
pub fn trace_rect(_m: &MultiMesh, _step: f64, ray: &Ray, _out: &mut Vec<Segment>) -> Result<Hit, TraceError> {
    Err(TraceError::OutsideDomain(ray.origin))
}
