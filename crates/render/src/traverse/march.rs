//! The paper's fixed-step method on rectilinear grids, kept as the reference beside [`super::dda`].
//!
//! The ray is walked in constant steps of `step` metres (by default half the smallest cell, the
//! paper's "Nyquist" choice); each step takes the value of the cell whose centre is nearest the
//! step's midpoint (the paper's "nearest point average"), and consecutive steps in one cell are
//! merged into one segment. Where the ray stops is surface geometry, separate from the volume
//! data as in the paper: it is the exact hit of [`super::dda`], and the last step is shortened
//! to end there. As the step shrinks the result converges to the exact traversal.
//!
//! Units: m; t is distance along the unit ray.
use crate::ray::{Hit, Ray, Segment};
use crate::traverse::{dda, TraceError};
use sightline_field::{MultiMesh, RectGrid, GAS};

/// Index along `axis` of the cell whose centre is nearest `x`.
fn nearest_centre(grid: &RectGrid, axis: usize, x: f64) -> usize {
    let n = grid.nodes(axis);
    let i = grid.locate_axis(axis, x);
    let centre = |c: usize| 0.5 * (n[c] + n[c + 1]);
    let mut best = i;
    for c in [i.wrapping_sub(1), i + 1] {
        if c < n.len() - 1 && (centre(c) - x).abs() < (centre(best) - x).abs() {
            best = c;
        }
    }
    best
}

/// Global id of the gas cell whose centre is nearest `p` in the mesh holding `p`; where that
/// cell is solid, the cell containing `p` is used.
fn sample_cell(mm: &MultiMesh, hint: &mut usize, p: [f64; 3]) -> Option<u32> {
    if !mm.meshes()[*hint].contains(p) {
        *hint = mm.mesh_at(p)?;
    }
    let grid = &mm.meshes()[*hint];
    let near = grid.cell_index(
        nearest_centre(grid, 0, p[0]),
        nearest_centre(grid, 1, p[1]),
        nearest_centre(grid, 2, p[2]),
    );
    let cell = if grid.blockers()[near] == GAS {
        near
    } else {
        grid.cell_index(
            grid.locate_axis(0, p[0]),
            grid.locate_axis(1, p[1]),
            grid.locate_axis(2, p[2]),
        )
    };
    Some(mm.cell_offset(*hint) + cell as u32)
}

/// Traces `ray` with fixed steps of `step` m, appending merged segments to `out`.
pub fn trace_rect(mm: &MultiMesh, step: f64, ray: &Ray, out: &mut Vec<Segment>) -> Result<Hit, TraceError> {
    let hit = dda::trace(mm, ray, out)?;
    out.clear();
    let mut hint = mm.mesh_at(ray.origin).ok_or(TraceError::OutsideDomain(ray.origin))?;
    let steps = (hit.t / step).ceil() as u64;
    for n in 0..steps {
        let t0 = n as f64 * step;
        let t1 = (t0 + step).min(hit.t);
        if t1 <= t0 {
            break;
        }
        let Some(cell) = sample_cell(mm, &mut hint, ray.at(0.5 * (t0 + t1))) else {
            continue;
        };
        match out.last_mut() {
            Some(last) if last.cell == cell && last.t1 == t0 => last.t1 = t1,
            _ => out.push(Segment { cell, t0, t1 }),
        }
    }
    Ok(hit)
}
