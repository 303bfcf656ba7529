//! Traversal: walk a ray through the domain and yield the segments it spends in each cell, up to
//! the first surface it hits. Traversal never computes light.
//!
//! Methods: [`Method::Exact`] gives each crossed cell's exact entry and exit distance (voxel
//! stepping on rectilinear grids, [`dda`]; face-to-face walking on polyhedral meshes,
//! [`cell_walk`]). [`Method::FixedStep`] is the paper's method, kept as the reference: constant
//! steps, each step's length given to the cell nearest its midpoint ([`march`] on
//! rectilinear grids, [`poly_march`] on polyhedral meshes with a k-d tree).
//!
//! Invariant: segments come out in increasing t, never overlap, and end at or before `Hit::t`.
use crate::ray::{Hit, Ray, Segment};
use sightline_field::Domain;
use thiserror::Error;

/// The revision of what the tracers yield (segments, hits, normals). Saved ray tables carry it
/// in their key, so a table built by tracers that behaved differently is never reused: bump it
/// whenever a tracer's output changes. 3: DDA ties at a wall report the wall's normal.
pub const REVISION: u32 = 3;

pub mod cell_walk;
pub mod dda;
pub mod march;
pub mod poly_march;

/// How rays are integrated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Exact cell entry and exit distances.
    Exact,
    /// Fixed steps of `step_m` metres (the paper's method); `None` means half the smallest cell.
    FixedStep {
        /// Step length (m).
        step_m: Option<f64>,
    },
}

/// Why a ray could not be traced.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum TraceError {
    /// The ray starts outside every mesh.
    #[error("the point ({:.3}, {:.3}, {:.3}) m is outside the domain", .0[0], .0[1], .0[2])]
    OutsideDomain([f64; 3]),
    /// The ray starts inside a solid.
    #[error("the point ({:.3}, {:.3}, {:.3}) m is inside the solid '{name}'", .point[0], .point[1], .point[2])]
    InsideSolid {
        /// The point (m).
        point: [f64; 3],
        /// Name of the solid's surface.
        name: String,
    },
    /// A step size that cannot be used.
    #[error("fixed step must be a positive finite length in m, got {0}")]
    BadStep(f64),
    /// The walk could not go on (a mesh defect the walker cannot cross).
    #[error("the ray from ({:.3}, {:.3}, {:.3}) m stalled in cell {cell} at t = {t:.6} m: {why}", .origin[0], .origin[1], .origin[2])]
    Stalled {
        /// Ray origin (m).
        origin: [f64; 3],
        /// Cell where the walk stopped.
        cell: u32,
        /// Distance reached (m).
        t: f64,
        /// What went wrong.
        why: String,
    },
}

/// A traversal prepared for one domain and method (acceleration structures built once).
pub struct Tracer<'a> {
    domain: &'a Domain,
    kind: KindRef<'a>,
}

/// A tracer's acceleration structures, owned apart from the domain, so that whoever owns the
/// domain can keep them and make a [`Tracer`] again at no cost ([`Tracer::with`]).
pub struct Prepared {
    kind: TracerKind,
    cells: usize,
}

enum KindRef<'a> {
    Owned(Box<TracerKind>),
    Borrowed(&'a TracerKind),
}

enum TracerKind {
    Dda,
    RectMarch { step: f64 },
    CellWalk(cell_walk::CellWalker),
    PolyMarch(poly_march::PolyMarcher),
}

impl Prepared {
    /// Builds the structures of `method` over `domain`.
    pub fn new(domain: &Domain, method: Method) -> Result<Prepared, TraceError> {
        let kind = match (domain, method) {
            (Domain::Rectilinear(_), Method::Exact) => TracerKind::Dda,
            (Domain::Rectilinear(m), Method::FixedStep { step_m }) => TracerKind::RectMarch {
                step: check_step(step_m.unwrap_or(0.5 * m.min_cell_size()))?,
            },
            (Domain::Polyhedral(p), Method::Exact) => TracerKind::CellWalk(cell_walk::CellWalker::new(p)),
            (Domain::Polyhedral(p), Method::FixedStep { step_m }) => {
                let marcher = poly_march::PolyMarcher::new(p);
                let step = check_step(step_m.unwrap_or(0.5 * marcher.min_cell_size()))?;
                TracerKind::PolyMarch(marcher.with_step(step))
            }
        };
        Ok(Prepared {
            kind,
            cells: domain.cell_count(),
        })
    }

    /// Whether these structures were built for a domain of `domain`'s kind and size.
    fn fits(&self, domain: &Domain) -> bool {
        let kind_fits = matches!(
            (&self.kind, domain),
            (TracerKind::Dda | TracerKind::RectMarch { .. }, Domain::Rectilinear(_))
                | (
                    TracerKind::CellWalk(_) | TracerKind::PolyMarch(_),
                    Domain::Polyhedral(_)
                )
        );
        kind_fits && self.cells == domain.cell_count()
    }
}

impl<'a> Tracer<'a> {
    /// Prepares `method` over `domain`.
    pub fn new(domain: &'a Domain, method: Method) -> Result<Self, TraceError> {
        Ok(Tracer {
            domain,
            kind: KindRef::Owned(Box::new(Prepared::new(domain, method)?.kind)),
        })
    }

    /// A tracer over `domain` with structures prepared for it earlier; `None` when `prepared`
    /// was built for a domain of another kind or size.
    pub fn with(domain: &'a Domain, prepared: &'a Prepared) -> Option<Self> {
        prepared.fits(domain).then_some(Tracer {
            domain,
            kind: KindRef::Borrowed(&prepared.kind),
        })
    }

    fn kind(&self) -> &TracerKind {
        match &self.kind {
            KindRef::Owned(k) => k,
            KindRef::Borrowed(k) => k,
        }
    }

    /// The domain this tracer walks.
    pub fn domain(&self) -> &Domain {
        self.domain
    }

    /// Step length of a fixed-step tracer (m), `None` for exact tracers.
    pub fn step(&self) -> Option<f64> {
        match self.kind() {
            TracerKind::RectMarch { step } => Some(*step),
            TracerKind::PolyMarch(m) => Some(m.step()),
            _ => None,
        }
    }

    /// Clears `out`, then appends the segments of `ray` up to the first surface, which it returns.
    pub fn trace(&self, ray: &Ray, out: &mut Vec<Segment>) -> Result<Hit, TraceError> {
        out.clear();
        match (self.kind(), self.domain) {
            (TracerKind::Dda, Domain::Rectilinear(m)) => dda::trace(m, ray, out),
            (TracerKind::RectMarch { step }, Domain::Rectilinear(m)) => march::trace_rect(m, *step, ray, out),
            (TracerKind::CellWalk(w), Domain::Polyhedral(p)) => w.trace(p, ray, out),
            (TracerKind::PolyMarch(w), Domain::Polyhedral(p)) => w.trace(p, ray, out),
            _ => unreachable!("a tracer is built for its own domain kind"),
        }
    }
}

/// Where rays from one point start (a camera's eye): for the face walker of polyhedral meshes
/// the cell holding the point, found once ([`Tracer::start`]) instead of once per ray; other
/// tracers locate each ray's start cheaply and keep nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    origin: [f64; 3],
    cell: Option<u32>,
}

impl Tracer<'_> {
    /// The start of rays from `origin` (m).
    pub fn start(&self, origin: [f64; 3]) -> Start {
        let cell = match self.kind() {
            TracerKind::CellWalk(w) => w.locate(origin),
            _ => None,
        };
        Start { origin, cell }
    }

    /// [`Tracer::trace`] of a ray from `start`'s point: the same segments, hit and errors, with
    /// the origin's cell taken from `start`. A ray from elsewhere is traced as by `trace`.
    pub fn trace_from(&self, start: &Start, ray: &Ray, out: &mut Vec<Segment>) -> Result<Hit, TraceError> {
        match (self.kind(), self.domain, start.cell) {
            (TracerKind::CellWalk(w), Domain::Polyhedral(p), Some(cell)) if ray.origin == start.origin => {
                out.clear();
                w.trace_located(p, cell, ray, out)
            }
            _ => self.trace(ray, out),
        }
    }
}

fn check_step(step: f64) -> Result<f64, TraceError> {
    if step.is_finite() && step > 0.0 {
        Ok(step)
    } else {
        Err(TraceError::BadStep(step))
    }
}
