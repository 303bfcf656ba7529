//! Exact voxel stepping (placeholder).
use crate::ray::{Hit, Ray, Segment};
use crate::traverse::TraceError;
use sightline_field::MultiMesh;

/// Traces one ray.
pub fn trace(_m: &MultiMesh, ray: &Ray, _out: &mut Vec<Segment>) -> Result<Hit, TraceError> {
    Err(TraceError::OutsideDomain(ray.origin))
}
