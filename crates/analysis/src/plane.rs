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

/// Where each pixel of a plane picture falls: its cell, found by the exact traversal once, so
/// that any number of cell-centred frames are then sampled by indexing ([`PlaneCells::sample`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneCells {
    /// The picture: its plane, axes, size and extents (its values empty).
    pub picture: PlaneSample,
    /// Per pixel (row 0 at the bottom), its cell, or [`PlaneCells::NO_CELL`] where there is no
    /// gas.
    pub cells: Vec<u32>,
}

impl PlaneCells {
    /// The cell of a pixel with no gas (in a solid, outside the domain, between two solids).
    pub const NO_CELL: u32 = u32::MAX;

    /// The plane `axis` = `coord` (m) through `domain` with these cells per pixel (as
    /// [`plane_cells`] would give them, saved by an earlier run): checked to be one per pixel
    /// of the picture, each a cell of the domain or [`PlaneCells::NO_CELL`].
    pub fn with_cells(domain: &Domain, axis: usize, coord: f64, cells: Vec<u32>) -> Result<PlaneCells, String> {
        let picture = picture(domain, axis, coord);
        let pixels = picture.nx * picture.ny;
        if cells.len() != pixels {
            return Err(format!("{} pixels where the picture has {pixels}", cells.len()));
        }
        let count = domain.sample_count(Location::Cell).unwrap_or(0);
        if let Some(p) = cells.iter().position(|&c| c != Self::NO_CELL && c as usize >= count) {
            return Err(format!("pixel {p} names cell {} of {count}", cells[p]));
        }
        Ok(PlaneCells { picture, cells })
    }

    /// The picture of cell-centred `values` (one per cell).
    pub fn sample(&self, values: &[f32]) -> PlaneSample {
        let values = self
            .cells
            .iter()
            .map(|&c| values.get(c as usize).copied().unwrap_or(f32::NAN))
            .collect();
        PlaneSample {
            values,
            ..self.picture.clone()
        }
    }
}

/// The picture of the plane `axis` = `coord` (m) through `domain`, its values empty: 480
/// pixels wide, as high as the plane's aspect makes it (8 to 960).
fn picture(domain: &Domain, axis: usize, coord: f64) -> PlaneSample {
    let (lo, hi) = domain.bounds();
    let (ha, va) = plane_axes(axis);
    let nx = PLANE_WIDTH;
    let ny = ((nx as f64 * (hi[va] - lo[va]) / (hi[ha] - lo[ha])).round() as usize).clamp(8, 960);
    PlaneSample {
        plane: (axis, coord),
        axes: (ha, va),
        nx,
        ny,
        values: Vec::new(),
        x_extent: (lo[ha], hi[ha]),
        y_extent: (lo[va], hi[va]),
    }
}

/// The number of pixels of the plane picture normal to `axis` through `domain` (what
/// [`plane_cells`] gives and a saved [`PlaneCells`] must hold).
pub fn plane_pixel_count(domain: &Domain, axis: usize) -> usize {
    let p = picture(domain, axis, 0.0);
    p.nx * p.ny
}

/// Fills `out` (one value per pixel of `picture`, row 0 at the bottom) by walking each row with
/// a ray from the low side and, if a solid stops it short of the high side, one from the high
/// side: each pixel whose centre lies in a segment before the solid, and is still `empty`, gets
/// `fill(segment, ray, distance along the ray in m)`.
fn fill_pixels<T>(
    tracer: &Tracer,
    picture: &PlaneSample,
    out: &mut [T],
    empty: impl Fn(&T) -> bool,
    mut fill: impl FnMut(&sightline_render::Segment, &Ray, f64) -> T,
) {
    let ((axis, coord), (ha, va), (nx, ny)) = (picture.plane, picture.axes, (picture.nx, picture.ny));
    let ((h_lo, h_hi), (v_lo, v_hi)) = (picture.x_extent, picture.y_extent);
    let dh = (h_hi - h_lo) / nx as f64;
    // Rays start a hundredth of a pixel inside the domain.
    let inset = 0.01 * dh;
    let mut segs = Vec::new();
    for (r, row) in out.chunks_exact_mut(nx).enumerate().take(ny) {
        for forward in [true, false] {
            // The high side is walked only when the low side's ray stopped short of it.
            if !forward && row.last().is_some_and(|v| !empty(v)) {
                break;
            }
            let mut origin = [0.0; 3];
            origin[axis] = coord;
            origin[va] = v_lo + (r as f64 + 0.5) / ny as f64 * (v_hi - v_lo);
            origin[ha] = if forward { h_lo + inset } else { h_hi - inset };
            let mut dir = [0.0; 3];
            dir[ha] = if forward { 1.0 } else { -1.0 };
            let Some(ray) = Ray::new(origin, dir) else { continue };
            let Ok(hit) = tracer.trace(&ray, &mut segs) else {
                continue;
            };
            let start = origin[ha] - h_lo;
            for seg in &segs {
                // Columns whose centres lie in this segment.
                let (a, b) = if forward {
                    (start + seg.t0, start + seg.t1)
                } else {
                    (start - seg.t1, start - seg.t0)
                };
                let first = (a / dh - 0.5).ceil().max(0.0) as usize;
                let last = (b / dh - 0.5).floor();
                if last < 0.0 {
                    continue;
                }
                for (col, value) in row.iter_mut().enumerate().take(last as usize + 1).skip(first) {
                    if !empty(value) {
                        continue;
                    }
                    let t = if forward {
                        (col as f64 + 0.5) * dh - start
                    } else {
                        start - (col as f64 + 0.5) * dh
                    };
                    if t <= hit.t {
                        *value = fill(seg, &ray, t);
                    }
                }
            }
        }
    }
}

/// The cell of every pixel of the plane `axis` = `coord` (m). `tracer` must be exact
/// ([`Tracer::step`] is `None`): each pixel takes the cell of the segment its centre lies in.
pub fn plane_cells(tracer: &Tracer, axis: usize, coord: f64) -> PlaneCells {
    debug_assert!(tracer.step().is_none(), "planes are sampled with the exact traversal");
    let picture = picture(tracer.domain(), axis, coord);
    let mut cells = vec![PlaneCells::NO_CELL; picture.nx * picture.ny];
    fill_pixels(
        tracer,
        &picture,
        &mut cells,
        |&c| c == PlaneCells::NO_CELL,
        |seg, _, _| seg.cell,
    );
    PlaneCells { picture, cells }
}

/// Samples `values` (one per cell or node of the tracer's domain, as `location` says) on the
/// plane `axis` = `coord` (m). `tracer` must be exact ([`Tracer::step`] is `None`): the picture
/// takes each pixel's cell from the segments it walks (cell data: [`plane_cells`] then
/// [`PlaneCells::sample`]; node data: the trilinear interpolant at the pixel's centre).
pub fn sample_plane(
    tracer: &Tracer,
    location: Location,
    values: &[f32],
    axis: usize,
    coord: f64,
) -> Result<PlaneSample, TraceError> {
    debug_assert!(tracer.step().is_none(), "planes are sampled with the exact traversal");
    let domain = tracer.domain();
    if location == Location::Cell {
        return Ok(plane_cells(tracer, axis, coord).sample(values));
    }
    let picture = picture(domain, axis, coord);
    let mut out = vec![f32::NAN; picture.nx * picture.ny];
    fill_pixels(
        tracer,
        &picture,
        &mut out,
        |v| v.is_nan(),
        |seg, ray, t| match domain {
            Domain::Rectilinear(mm) => trilinear_basis(mm, seg.cell, ray.at(t))
                .iter()
                .map(|&(node, w)| w * f64::from(values[node as usize]))
                .sum::<f64>() as f32,
            Domain::Polyhedral(_) => f32::NAN,
        },
    );
    Ok(PlaneSample { values: out, ..picture })
}

#[cfg(test)]
mod tests {
    use super::*;
    use sightline_field::{MultiMesh, RectGrid};
    use sightline_render::traverse::Method;

    #[test]
    fn each_pixel_takes_the_cell_its_centre_lies_in() {
        // A 4 x 1 x 2 m box of 0.5 m cells, the plane y = 0.3 (cell layer j = 0): pixel (r, c)
        // lies in cell (floor(x / 0.5), 0, floor(z / 0.5)); the values are the cell indices.
        let grid = RectGrid::uniform("box", [0.0; 3], [4.0, 1.0, 2.0], [8, 2, 4]).unwrap();
        let index = |i: usize, k: usize| grid.cell_index(i, 0, k) as u32;
        let cells = 8 * 2 * 4;
        let values: Vec<f32> = (0..cells).map(|c| c as f32).collect();
        let expected: Vec<u32> = (0..240)
            .flat_map(|r| {
                (0..480).map(move |c| {
                    let (x, z) = ((c as f64 + 0.5) / 480.0 * 4.0, (r as f64 + 0.5) / 240.0 * 2.0);
                    ((x / 0.5) as usize, (z / 0.5) as usize)
                })
            })
            .map(|(i, k)| index(i, k))
            .collect();
        let domain = Domain::Rectilinear(MultiMesh::new(vec![grid.clone()], vec![], vec![]).unwrap());
        let tracer = Tracer::new(&domain, Method::Exact).unwrap();
        let planes = plane_cells(&tracer, 1, 0.3);
        assert_eq!(
            (planes.picture.axes, planes.picture.nx, planes.picture.ny),
            ((0, 2), 480, 240)
        );
        assert_eq!(planes.cells.len(), plane_pixel_count(&domain, 1));
        assert_eq!(planes.cells, expected);
        // Cell data is sampled by indexing: the same picture as sample_plane's.
        let sample = sample_plane(&tracer, Location::Cell, &values, 1, 0.3).unwrap();
        assert_eq!(sample, planes.sample(&values));
        let as_values: Vec<f32> = expected.iter().map(|&c| c as f32).collect();
        assert_eq!(sample.values, as_values);
        // A pixel with no cell is no data.
        let mut holed = planes.clone();
        holed.cells[7] = PlaneCells::NO_CELL;
        assert!(holed.sample(&values).values[7].is_nan());
    }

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
