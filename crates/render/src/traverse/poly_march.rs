//! Fixed-step nearest-cell-centre marching through polyhedral meshes: the paper's method
//! ([`crate::traverse::Method::FixedStep`] on a [`PolyMesh`]), kept as the reference.
//!
//! Role: the ray is cut into steps of constant length `h` from its origin (paper Eq. 10, s_i = s);
//! each step is given to the cell whose centre is nearest to the step's midpoint ("nearest point
//! average", found with a k-d tree of cell centres, [`kiddo`]). Consecutive steps given to the same
//! cell are merged into one [`Segment`].
//!
//! Where the ray stops: the paper marches until the point leaves the mesh. Here the boundary
//! crossing is taken exactly from the face walk ([`CellWalker`]): the ray stops at the first
//! boundary patch the exact walker reaches, the last step is cut there (its midpoint is the
//! middle of the cut step), and the [`Hit`] (distance, surface, class, normal) is the walker's.
//! So a uniform field gives exactly α × chord at any step; only the cell attribution is
//! approximate.
//!
//! Invariants: segments are contiguous from t = 0, increasing, end at `Hit::t`. Lengths in m,
//! t is distance along the unit ray, world frame.
use crate::ray::{Hit, Ray, Segment};
use crate::traverse::cell_walk::CellWalker;
use crate::traverse::TraceError;
use sightline_field::PolyMesh;

/// Most steps one ray may take (guards against a step far too small for the domain).
const MAX_STEPS: f64 = 1e9;

/// Prepared fixed-step marcher over one polyhedral mesh.
pub struct PolyMarcher {
    walker: CellWalker,
    step: f64,
    min_cell: f64,
}

impl PolyMarcher {
    /// Prepares the marcher (face walker for the boundary, k-d tree of centres); the step starts
    /// at half the smallest cell size (the paper's Nyquist-like rule).
    pub fn new(mesh: &PolyMesh) -> Self {
        let min_cell = mesh
            .cell_volumes()
            .iter()
            .map(|v| v.cbrt())
            .filter(|s| s.is_finite() && *s > 0.0)
            .fold(f64::INFINITY, f64::min);
        let min_cell = if min_cell.is_finite() { min_cell } else { 1.0 };
        PolyMarcher {
            walker: CellWalker::new(mesh),
            step: 0.5 * min_cell,
            min_cell,
        }
    }

    /// Smallest cell size (m), taken as the cube root of the smallest cell volume (OpenFOAM's
    /// `cubeRootVol` length scale).
    pub fn min_cell_size(&self) -> f64 {
        self.min_cell
    }

    /// Sets the step (m). It is checked when tracing (`TraceError::BadStep`).
    pub fn with_step(mut self, step: f64) -> Self {
        self.step = step;
        self
    }

    /// The step (m).
    pub fn step(&self) -> f64 {
        self.step
    }

    /// The face walker used for the eye's cell and the boundary.
    pub fn walker(&self) -> &CellWalker {
        &self.walker
    }

    /// Appends to `out` the merged fixed-step segments of `ray` up to the first boundary patch,
    /// which it returns.
    pub fn trace(&self, mesh: &PolyMesh, ray: &Ray, out: &mut Vec<Segment>) -> Result<Hit, TraceError> {
        let h = self.step;
        if !(h.is_finite() && h > 0.0) {
            return Err(TraceError::BadStep(h));
        }
        let hit = self.walker.walk(mesh, ray, &mut |_, _, _| {})?;
        let steps = (hit.t / h).ceil();
        if steps.is_nan() || steps > MAX_STEPS {
            return Err(TraceError::Stalled {
                origin: ray.origin,
                cell: 0,
                t: 0.0,
                why: format!(
                    "a step of {h:e} m needs {steps:e} steps to reach the boundary at {:.3} m; use a longer step",
                    hit.t
                ),
            });
        }
        let first = out.len();
        for i in 0..steps as u64 {
            let t0 = i as f64 * h;
            let t1 = ((i + 1) as f64 * h).min(hit.t);
            if t1 <= t0 {
                break;
            }
            let Some(cell) = self.walker.nearest_centre(ray.at(0.5 * (t0 + t1))) else {
                return Err(TraceError::OutsideDomain(ray.origin));
            };
            let mine = out.len() > first;
            match out.last_mut() {
                Some(last) if mine && last.cell == cell => last.t1 = t1,
                _ => out.push(Segment { cell, t0, t1 }),
            }
        }
        Ok(hit)
    }
}
