//! τ of every pixel of a camera traced and summed in one pass, without a table: for a camera
//! that is used once (a viewer's moving camera), where building and keeping a ray table would
//! cost more than the one frame it serves.
//!
//! Invariant: each pixel's τ is the sum, in traversal order, of the weights of
//! [`crate::table::segment_weights`] times α, over the segments [`Tracer::trace`] gives its ray:
//! what [`crate::table::optical_depth_direct`] computes (the same bits for cell data; for node
//! data the same terms, summed without first merging a node's weights, so equal to rounding),
//! with the cell holding the eye found once for all rays ([`Tracer::start`]) instead of once
//! per ray. Units: α in 1/m, lengths in m, τ dimensionless.
use crate::camera::Camera;
use crate::table::{check_frame_for, segment_weights, TableError};
use crate::traverse::Tracer;
use rayon::prelude::*;
use sightline_field::Location;

/// τ of every pixel of `camera` for extinction coefficients `alpha` (1/m, one per sample at
/// `location`), row 0 at the top. Parallel over pixels; deterministic whatever the thread count.
pub fn camera_optical_depth(
    tracer: &Tracer,
    camera: &Camera,
    location: Location,
    alpha: &[f32],
) -> Result<Vec<f64>, TableError> {
    check_frame_for(tracer, location, alpha)?;
    let start = tracer.start(camera.eye());
    let domain = tracer.domain();
    (0..camera.pixel_count())
        .into_par_iter()
        .map_init(
            || (Vec::new(), Vec::new()),
            |(segs, pairs), p| {
                let ray = camera.ray_of_pixel(p);
                tracer
                    .trace_from(&start, &ray, segs)
                    .map_err(|source| TableError::Trace {
                        col: p % camera.width(),
                        row: p / camera.width(),
                        source,
                    })?;
                pairs.clear();
                for s in segs.iter() {
                    segment_weights(domain, location, &ray, s, pairs)?;
                }
                Ok(pairs.iter().map(|&(id, w)| w * f64::from(alpha[id as usize])).sum())
            },
        )
        .collect()
}
