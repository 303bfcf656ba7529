//! A field on an axis-aligned plane, for contour figures (the paper's Fig. 5).
//!
//! Each row of the picture is walked by a ray along the plane's horizontal axis from the low
//! side and, if a solid stops it early, by a second ray from the high side; each pixel takes the
//! value of the cell its centre lies in (the trilinear interpolant for node data). Pixels in
//! solids, outside the domain, or between two solids of one row are NaN (no data).
//!
//! Frames: row 0 of the result is the bottom (lowest vertical coordinate). Units: m; values as
//! given.
use sightline_field::{Domain, Location};
use sightline_render::table::trilinear_basis;
use sightline_render::traverse::{TraceError, Tracer};
use sightline_render::Ray;

/// Width of the sampled picture (pixels); its height follows the plane's aspect.
const PLANE_WIDTH: usize = 480;

/// Values sampled on a plane.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlaneSample {
    /// The axis normal to the plane (0 x, 1 y, 2 z) and its coordinate (m).
    pub plane: (usize, f64),
    /// The horizontal and vertical axes of the picture.
    pub axes: (usize, usize),
    /// Columns.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
    /// Values, row 0 at the bottom; NaN where there is no gas.
    pub values: Vec<f32>,
    /// Horizontal extent (m).
    pub x_extent: (f64, f64),
    /// Vertical extent (m).
    pub y_extent: (f64, f64),
}

/// The picture axes of a plane normal to `axis`: x-normal planes show (y, z), y-normal (x, z),
/// z-normal (x, y).
pub fn plane_axes(axis: usize) -> (usize, usize) {
    match axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

/// Samples `values` (one per cell or node of the tracer's domain, as `location` says) on the
/// plane `axis` = `coord` (m). `tracer` must be exact ([`Tracer::step`] is `None`): the picture
/// takes each pixel's cell from the segments it walks.
pub fn sample_plane(
    tracer: &Tracer,
    location: Location,
    values: &[f32],
    axis: usize,
    coord: f64,
) -> Result<PlaneSample, TraceError> {
    debug_assert!(tracer.step().is_none(), "planes are sampled with the exact traversal");
    let domain = tracer.domain();
    let (lo, hi) = domain.bounds();
    let (ha, va) = plane_axes(axis);
    let (hext, vext) = (hi[ha] - lo[ha], hi[va] - lo[va]);
    let nx = PLANE_WIDTH;
    let ny = ((nx as f64 * vext / hext).round() as usize).clamp(8, 960);
    let mut out = vec![f32::NAN; nx * ny];
    let mut segs = Vec::new();
    let dh = hext / nx as f64;
    // Rays start a hundredth of a pixel inside the domain.
    let inset = 0.01 * dh;
    for r in 0..ny {
        let row = &mut out[r * nx..(r + 1) * nx];
        for forward in [true, false] {
            if !forward && row.last().is_some_and(|v| !v.is_nan()) {
                break;
            }
            let mut origin = [0.0; 3];
            origin[axis] = coord;
            origin[va] = lo[va] + (r as f64 + 0.5) / ny as f64 * vext;
            origin[ha] = if forward { lo[ha] + inset } else { hi[ha] - inset };
            let mut dir = [0.0; 3];
            dir[ha] = if forward { 1.0 } else { -1.0 };
            let Some(ray) = Ray::new(origin, dir) else { continue };
            let Ok(hit) = tracer.trace(&ray, &mut segs) else {
                continue;
            };
            for seg in &segs {
                // Columns whose centres lie in this segment.
                let (a, b) = if forward {
                    (origin[ha] + seg.t0 - lo[ha], origin[ha] + seg.t1 - lo[ha])
                } else {
                    (origin[ha] - seg.t1 - lo[ha], origin[ha] - seg.t0 - lo[ha])
                };
                let first = (a / dh - 0.5).ceil().max(0.0) as usize;
                let last = (b / dh - 0.5).floor();
                if last < 0.0 {
                    continue;
                }
                let last = (last as usize).min(nx - 1);
                for (col, value) in row.iter_mut().enumerate().take(last + 1).skip(first) {
                    if !value.is_nan() {
                        continue;
                    }
                    let t = if forward {
                        (col as f64 + 0.5) * dh - (origin[ha] - lo[ha])
                    } else {
                        (origin[ha] - lo[ha]) - (col as f64 + 0.5) * dh
                    };
                    if t > hit.t {
                        continue;
                    }
                    *value = match (location, domain) {
                        (Location::Cell, _) => values[seg.cell as usize],
                        (Location::Node, Domain::Rectilinear(mm)) => trilinear_basis(mm, seg.cell, ray.at(t))
                            .iter()
                            .map(|&(node, w)| w * f64::from(values[node as usize]))
                            .sum::<f64>() as f32,
                        (Location::Node, Domain::Polyhedral(_)) => f32::NAN,
                    };
                }
            }
        }
    }
    Ok(PlaneSample {
        plane: (axis, coord),
        axes: (ha, va),
        nx,
        ny,
        values: out,
        x_extent: (lo[ha], hi[ha]),
        y_extent: (lo[va], hi[va]),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use sightline_field::{MultiMesh, RectGrid};
    use sightline_render::traverse::Method;

    #[test]
    fn a_linear_node_field_is_sampled_exactly() {
        // f = x + 2z on a 4 × 1 × 2 m box of 0.5 m cells: the y mid-plane shows f itself.
        let grid = RectGrid::uniform("box", [0.0; 3], [4.0, 1.0, 2.0], [8, 2, 4]).unwrap();
        let nodes: Vec<f32> = {
            let mut v = Vec::new();
            for k in 0..5 {
                for _j in 0..3 {
                    for i in 0..9 {
                        v.push((i as f64 * 0.5 + 2.0 * k as f64 * 0.5) as f32);
                    }
                }
            }
            v
        };
        let domain = Domain::Rectilinear(MultiMesh::new(vec![grid], vec![], vec![]).unwrap());
        let tracer = Tracer::new(&domain, Method::Exact).unwrap();
        let s = sample_plane(&tracer, Location::Node, &nodes, 1, 0.5).unwrap();
        assert_eq!((s.axes, s.nx, s.ny), ((0, 2), 480, 240));
        for (r, c) in [(0, 0), (100, 333), (239, 479)] {
            let x = (c as f64 + 0.5) / 480.0 * 4.0;
            let z = (r as f64 + 0.5) / 240.0 * 2.0;
            let v = f64::from(s.values[r * 480 + c]);
            assert!((v - (x + 2.0 * z)).abs() < 1e-5, "({r}, {c}): {v} vs {}", x + 2.0 * z);
        }
    }
}
