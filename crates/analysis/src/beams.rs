//! Beams: the optical depth along a straight line between two points, as FDS's beam detector
//! (`QUANTITY='PATH OBSCURATION'`) measures it.
//!
//! A beam from `from` to `to` integrates the extinction coefficient along the segment (Bouguer,
//! paper Eq. 8: T = exp(−τ), τ = ∫K ds) and reports FDS's path obscuration 100·(1 − exp(−τ)) %.
//! It stops at the first surface strictly between its ends: then it is `blocked` and τ is
//! integrated up to that surface. An end point on a wall or an opening does not block (beam
//! detectors are mounted on walls). Units: m; τ dimensionless; obscuration in %.
use sightline_field::{vec3, Location};
use sightline_render::table::{RayTable, TableError};
use sightline_render::traverse::{TraceError, Tracer};
use sightline_render::Ray;

/// A beam as asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamSpec {
    /// Name.
    pub name: String,
    /// One end (m).
    pub from: [f64; 3],
    /// The other end (m).
    pub to: [f64; 3],
}

/// Why a beam cannot be prepared.
#[derive(Debug, thiserror::Error)]
pub enum BeamError {
    /// The ends are the same point or not finite.
    #[error("from and to must be two different, finite points")]
    Degenerate,
    /// `from` is not in the gas of the domain.
    #[error("from = {0:?} lies inside a solid or outside the domain")]
    Outside([f64; 3]),
    /// Building the line.
    #[error(transparent)]
    Table(#[from] TableError),
}

/// The beams of a plan prepared for one geometry.
#[derive(Debug, Clone)]
pub struct BeamView {
    /// Per beam: its length (m), where it stops (m from `from`) and whether a surface blocks it.
    pub lines: Vec<BeamLine>,
    /// One row per beam.
    pub table: RayTable,
}

/// One prepared beam.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamLine {
    /// |to − from| (m).
    pub length_m: f64,
    /// Whether a surface strictly between the ends stops the beam.
    pub blocked: bool,
    /// Where the beam stops, from `from` (m): `length_m`, or the blocking surface.
    pub stop_m: f64,
}

/// A beam at one frame.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BeamResult {
    /// |to − from| (m).
    pub length_m: f64,
    /// τ along the beam up to where it stops.
    pub optical_depth: f64,
    /// exp(−τ).
    pub transmission: f64,
    /// FDS's PATH OBSCURATION: 100·(1 − exp(−τ)) %.
    pub obscuration_percent: f64,
    /// Whether a surface strictly between the ends stops it.
    pub blocked: bool,
}

impl BeamView {
    /// Traces every beam through the tracer's domain.
    pub fn prepare(tracer: &Tracer, location: Location, beams: &[BeamSpec]) -> Result<BeamView, (usize, BeamError)> {
        let mut rays = Vec::with_capacity(beams.len());
        let mut limits = Vec::with_capacity(beams.len());
        let mut lengths = Vec::with_capacity(beams.len());
        let mut segs = Vec::new();
        for (i, b) in beams.iter().enumerate() {
            let length = vec3::norm(vec3::sub(b.to, b.from));
            let ray = Ray::new(b.from, vec3::sub(b.to, b.from))
                .filter(|_| length.is_finite() && length > 0.0)
                .ok_or((i, BeamError::Degenerate))?;
            // An end on a wall or a solid's face: start just inside the gas.
            let nudge = 1e-7 * length.max(1.0);
            let ray = match tracer.trace(&ray, &mut segs) {
                Ok(_) => ray,
                Err(TraceError::OutsideDomain(_) | TraceError::InsideSolid { .. }) => {
                    let moved = Ray {
                        origin: vec3::add(ray.origin, vec3::scale(ray.dir, nudge)),
                        dir: ray.dir,
                    };
                    tracer
                        .trace(&moved, &mut segs)
                        .map_err(|_| (i, BeamError::Outside(b.from)))?;
                    moved
                }
                Err(e) => {
                    return Err((
                        i,
                        BeamError::Table(TableError::Trace {
                            col: i,
                            row: 0,
                            source: e,
                        }),
                    ))
                }
            };
            let along = length - vec3::norm(vec3::sub(ray.origin, b.from));
            rays.push(ray);
            limits.push(along);
            lengths.push((length, along, length - along));
        }
        let (table, hits) = RayTable::build_rays(tracer, &rays, &limits, location).map_err(|e| (0, e.into()))?;
        let lines = hits
            .iter()
            .zip(&lengths)
            .enumerate()
            .map(|(i, (hit, &(length_m, along, offset)))| {
                let hit = hit.ok_or((i, BeamError::Outside(beams[i].from)))?;
                // A surface within a hair of the far end is the wall the end is mounted on.
                let blocked = hit.t < along - 1e-6 * length_m.max(1.0);
                Ok(BeamLine {
                    length_m,
                    blocked,
                    stop_m: if blocked { offset + hit.t } else { length_m },
                })
            })
            .collect::<Result<Vec<_>, (usize, BeamError)>>()?;
        Ok(BeamView { lines, table })
    }

    /// Every beam at the frame whose extinction is `alpha` (1/m).
    pub fn frame(&self, alpha: &[f32]) -> Result<Vec<BeamResult>, TableError> {
        let tau = self.table.optical_depth(alpha)?;
        Ok(self
            .lines
            .iter()
            .zip(tau)
            .map(|(l, t)| BeamResult {
                length_m: l.length_m,
                optical_depth: t,
                transmission: (-t).exp(),
                obscuration_percent: 100.0 * (1.0 - (-t).exp()),
                blocked: l.blocked,
            })
            .collect())
    }
}
