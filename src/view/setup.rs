//! What `sightline view` opens: a scene file's plan as it stands, or, for a bare case, a plan
//! with the defaults of a scene file and an observer placed where one can stand.
//!
//! Units: m. The default observer stands 1.8 m above the floor (or halfway up a lower domain),
//! on the domain's centre line in y, near the low-x end, looking along +x.
use super::ViewError;
use sightline_job::{open, Plan};
use sightline_render::camera::{Aim, Camera, Viewport};
use sightline_render::traverse::Tracer;
use std::path::Path;

/// The plan `sightline view` runs for `input`: a scene file (`.toml`) or a case.
pub fn plan_for(input: &Path) -> Result<Plan, ViewError> {
    let is_scene = input.is_file() && input.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    if is_scene {
        return Ok(crate::scene::plan_from_file(input)?);
    }
    if !input.exists() {
        return Err(ViewError::Input(format!(
            "{}: no such scene file or case",
            input.display()
        )));
    }
    let viewport = Viewport::Plane {
        distance_m: 1.0,
        width_m: 2.4,
        height_m: 1.6,
    };
    let placeholder = Camera::new(
        [0.0; 3],
        Aim::Direction([1.0, 0.0, 0.0]),
        [0.0, 0.0, 1.0],
        viewport,
        [240, 160],
    )
    .map_err(|e| ViewError::Input(e.to_string()))?;
    let mut plan = Plan::new(input, placeholder);
    let case = open(&plan.data, None)?;
    let tracer = Tracer::new(&case.domain, plan.method).map_err(|e| ViewError::Input(e.to_string()))?;
    let (lo, hi) = case.domain.bounds();
    let z = lo[2] + 1.8f64.min(0.5 * (hi[2] - lo[2]));
    // Candidate eyes along the centre line, then a coarse grid: the first from which the centre
    // ray starts in gas.
    let mut candidates = Vec::new();
    for f in [0.05, 0.1, 0.25, 0.5] {
        candidates.push([lo[0] + f * (hi[0] - lo[0]), 0.5 * (lo[1] + hi[1]), z]);
    }
    for k in [0.5, 0.25, 0.75] {
        for j in 1..8 {
            for i in 1..8 {
                candidates.push([
                    lo[0] + i as f64 / 8.0 * (hi[0] - lo[0]),
                    lo[1] + j as f64 / 8.0 * (hi[1] - lo[1]),
                    lo[2] + k * (hi[2] - lo[2]),
                ]);
            }
        }
    }
    for eye in candidates {
        let look = [hi[0], eye[1], eye[2]];
        let Ok(camera) = Camera::new(eye, Aim::LookAt(look), [0.0, 0.0, 1.0], viewport, [240, 160]) else {
            continue;
        };
        let centre = camera.ray(camera.width() / 2, camera.height() / 2);
        if tracer.trace(&centre, &mut Vec::new()).is_ok() {
            plan.cameras = vec![sightline_job::NamedCamera { name: None, camera }];
            return Ok(plan);
        }
    }
    Err(ViewError::Input(format!(
        "{}: found no point in the domain where an observer can stand; write a scene file with a [camera]",
        input.display()
    )))
}
