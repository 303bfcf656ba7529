//! Filled contour (heat) maps of a mid-plane field with a colour bar: the paper's Fig. 5 and 6b.
//!
//! Invariant: the field is in *field order*: `values[i + nx * j]`, i along the horizontal axis
//! (from `x_extent.0` to `x_extent.1`, m), j along the vertical axis from the **bottom**
//! (`y_extent.0`) to the top, each value covering one cell of an even nx × ny grid over the
//! extents. Colours come from a [`Colormap`] over `value_range`; with `levels = Some(n)` values are
//! binned into n equal bands (a filled contour plot), else shaded continuously. Non-finite values
//! (no data, solids) are drawn light grey. Output is an 8-bit sRGB PNG, deterministic.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{ReportError, Result};
use crate::font::{ensure_font, tick_label, FONT_FAMILY};
use crate::image::{write_png_raw, PixelFormat};
use crate::plot::{axis_range, guarded, MAX_AXIS_MAGNITUDE};

/// Colour maps for scalar fields. Anchor colours are 8-bit sRGB, interpolated linearly between
/// equally spaced anchors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Colormap {
    /// Perceptually uniform dark purple → green → yellow (matplotlib's viridis, 9 anchors).
    Viridis,
    /// Blue → cyan → green → yellow → red, like Fluent's default contours in the paper's Fig. 5.
    Rainbow,
    /// White (low) → black (high): dense smoke dark, like the opacity images of Fig. 4.
    Greys,
}

const VIRIDIS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [71, 44, 122],
    [59, 81, 139],
    [44, 113, 142],
    [33, 144, 141],
    [39, 173, 129],
    [92, 200, 99],
    [170, 220, 50],
    [253, 231, 37],
];
const RAINBOW: [[u8; 3]; 5] = [[0, 0, 255], [0, 255, 255], [0, 255, 0], [255, 255, 0], [255, 0, 0]];
const GREYS: [[u8; 3]; 2] = [[255, 255, 255], [0, 0, 0]];

/// Colour of no-data cells.
pub const NO_DATA_COLOR: [u8; 3] = [210, 210, 210];

impl Colormap {
    fn anchors(self) -> &'static [[u8; 3]] {
        match self {
            Colormap::Viridis => &VIRIDIS,
            Colormap::Rainbow => &RAINBOW,
            Colormap::Greys => &GREYS,
        }
    }

    /// Colour at `t` in 0..1 (clamped; NaN gives [`NO_DATA_COLOR`]).
    pub fn rgb(self, t: f32) -> [u8; 3] {
        if t.is_nan() {
            return NO_DATA_COLOR;
        }
        let a = self.anchors();
        let last = a.len().saturating_sub(1);
        let s = t.clamp(0.0, 1.0) * last as f32;
        let k = (s.floor() as usize).min(last.saturating_sub(1));
        let f = s - k as f32;
        let (Some(c0), Some(c1)) = (a.get(k), a.get(k + 1).or(a.get(k))) else {
            return NO_DATA_COLOR;
        };
        let mix = |i: usize| (c0[i] as f32 + (c1[i] as f32 - c0[i] as f32) * f).round() as u8;
        [mix(0), mix(1), mix(2)]
    }
}

/// A scalar field on a plane, to be drawn by [`write_contour_png`].
#[derive(Debug, Clone)]
pub struct ContourPlot<'a> {
    /// Cells along the horizontal axis.
    pub nx: usize,
    /// Cells along the vertical axis.
    pub ny: usize,
    /// `nx * ny` values in field order (`i + nx * j`, j = 0 at the bottom).
    pub values: &'a [f32],
    /// Value mapped to the bottom and top of the colour bar; `None`: finite min and max.
    pub value_range: Option<(f32, f32)>,
    /// Colour map.
    pub colormap: Colormap,
    /// `Some(n)`: n equal bands (filled contours, 1..=256); `None`: continuous shading.
    pub levels: Option<usize>,
    /// Label of the colour bar, e.g. "soot mass fraction (-)".
    pub colorbar_label: &'a str,
    /// Horizontal extent (min, max) in m.
    pub x_extent: (f64, f64),
    /// Vertical extent (min, max) in m.
    pub y_extent: (f64, f64),
    /// Horizontal axis description, e.g. "x (m)".
    pub x_label: &'a str,
    /// Vertical axis description, e.g. "z (m)".
    pub y_label: &'a str,
    /// Caption, e.g. "t = 180 s" (may be empty).
    pub title: &'a str,
    /// Image size in pixels; `None`: 900 px wide, height from the extents' aspect ratio.
    pub size: Option<(u32, u32)>,
}

impl<'a> ContourPlot<'a> {
    /// A plot with the Rainbow map, 20 bands, automatic range and size, axes "x (m)" / "z (m)".
    pub fn new(nx: usize, ny: usize, values: &'a [f32], x_extent: (f64, f64), y_extent: (f64, f64)) -> Self {
        ContourPlot {
            nx,
            ny,
            values,
            value_range: None,
            colormap: Colormap::Rainbow,
            levels: Some(20),
            colorbar_label: "",
            x_extent,
            y_extent,
            x_label: "x (m)",
            y_label: "z (m)",
            title: "",
            size: None,
        }
    }

    /// Position of `v` on the colour bar in 0..1 (banded when `levels` is set), NaN for no data.
    fn position(&self, v: f32, lo: f32, hi: f32) -> f32 {
        if !v.is_finite() {
            return f32::NAN;
        }
        let t = ((v - lo) / (hi - lo)).clamp(0.0, 1.0);
        match self.levels {
            Some(n) if n > 0 => {
                let band = ((t * n as f32).floor() as usize).min(n - 1);
                (band as f32 + 0.5) / n as f32
            }
            _ => t,
        }
    }
}

/// Size of the area to the right of the map that holds the colour bar, pixels.
const BAR_AREA: u32 = 130;

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    p: &ContourPlot,
    (lo, hi): (f32, f32),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (w, _) = root.dim_in_pixel();
    let (map_area, bar_area) = root.split_horizontally(w.saturating_sub(BAR_AREA));
    let mut builder = ChartBuilder::on(&map_area);
    builder.margin(14).x_label_area_size(46).y_label_area_size(60);
    if !p.title.is_empty() {
        builder.caption(p.title, (FONT_FAMILY, 20));
    }
    let (x0, x1) = p.x_extent;
    let (y0, y1) = p.y_extent;
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(p.x_label)
        .y_desc(p.y_label)
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .label_style((FONT_FAMILY, 13))
        .axis_desc_style((FONT_FAMILY, 15))
        .draw()?;
    let dx = (x1 - x0) / p.nx as f64;
    let dy = (y1 - y0) / p.ny as f64;
    let cells = p.values.iter().enumerate().map(|(idx, &v)| {
        let (i, j) = (idx % p.nx, idx / p.nx);
        let c = p.colormap.rgb(p.position(v, lo, hi));
        let (ax, ay) = (x0 + dx * i as f64, y0 + dy * j as f64);
        Rectangle::new([(ax, ay), (ax + dx, ay + dy)], RGBColor(c[0], c[1], c[2]).filled())
    });
    chart.draw_series(cells)?;

    // Colour bar: a thin chart whose y axis is the value range, labels on the right.
    let mut bar = ChartBuilder::on(&bar_area);
    bar.margin_top(if p.title.is_empty() { 14 } else { 44 })
        .margin_bottom(60)
        .margin_left(8)
        .margin_right(4)
        .right_y_label_area_size(84);
    let mut bc = bar.build_cartesian_2d(0f64..1f64, lo as f64..hi as f64)?;
    bc.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(p.colorbar_label)
        .y_labels(8)
        .y_label_formatter(&tick_label)
        .label_style((FONT_FAMILY, 12))
        .axis_desc_style((FONT_FAMILY, 14))
        .draw()?;
    let steps = p.levels.filter(|n| *n > 0).unwrap_or(256);
    let span = (hi - lo) as f64;
    bc.draw_series((0..steps).map(|k| {
        let t = (k as f32 + 0.5) / steps as f32;
        let c = p.colormap.rgb(t);
        let v0 = lo as f64 + span * k as f64 / steps as f64;
        let v1 = lo as f64 + span * (k + 1) as f64 / steps as f64;
        Rectangle::new([(0.0, v0), (1.0, v1)], RGBColor(c[0], c[1], c[2]).filled())
    }))?;
    bc.draw_series(std::iter::once(Rectangle::new(
        [(0.0, lo as f64), (1.0, hi as f64)],
        BLACK.stroke_width(1),
    )))?;
    root.present()
}

/// Draws a filled contour map with a colour bar and axes in m as an 8-bit RGB PNG.
pub fn write_contour_png(path: impl AsRef<Path>, plot: &ContourPlot) -> Result<()> {
    let path = path.as_ref();
    let bad = |m: String| Err(ReportError::input(path, m));
    let n = plot.nx.checked_mul(plot.ny);
    if plot.nx == 0 || plot.ny == 0 || n != Some(plot.values.len()) {
        return bad(format!(
            "contour grid {}×{} needs nx·ny values, but {} were given (both counts must be ≥ 1)",
            plot.nx,
            plot.ny,
            plot.values.len()
        ));
    }
    let (x0, x1) = plot.x_extent;
    let (y0, y1) = plot.y_extent;
    if !(x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite() && x1 > x0 && y1 > y0) {
        return bad(format!(
            "extents x {:?}, y {:?} m must be finite with max > min",
            plot.x_extent, plot.y_extent
        ));
    }
    if let Some(l) = plot.levels {
        if l == 0 || l > 256 {
            return bad(format!("levels = {l}, expected 1..=256"));
        }
    }
    let (lo, hi) = match plot.value_range {
        Some((lo, hi)) if hi > lo && axis_range((lo as f64, hi as f64)) == Some((lo as f64, hi as f64)) => (lo, hi),
        Some(r) => {
            return bad(format!(
                "value range {r:?} must be finite with max > min, magnitude ≤ {MAX_AXIS_MAGNITUDE:e} and a span above 1e-9 of it"
            ))
        }
        None => {
            let r = plot
                .values
                .iter()
                .filter(|v| v.is_finite())
                .fold(None, |r: Option<(f32, f32)>, &v| match r {
                    None => Some((v, v)),
                    Some((a, b)) => Some((a.min(v), b.max(v))),
                });
            let (a, b) = r.unwrap_or((0.0, 1.0));
            match axis_range((a as f64, b as f64)) {
                Some((a, b)) => (a as f32, b as f32),
                None => {
                    return bad(format!(
                        "values span {a:e}..{b:e}: beyond the drawable magnitude {MAX_AXIS_MAGNITUDE:e}; give value_range"
                    ))
                }
            }
        }
    };
    let (w, h) = match plot.size {
        Some(s) => s,
        None => {
            let aspect = (y1 - y0) / (x1 - x0);
            let map_w = 900.0 - BAR_AREA as f64 - 90.0;
            let h = (map_w * aspect + 120.0).clamp(260.0, 1400.0);
            (900, h.round() as u32)
        }
    };
    if !(200..=8192).contains(&w) || !(120..=8192).contains(&h) {
        return bad(format!("image size {w}×{h} outside 200..=8192 × 120..=8192 pixels"));
    }
    if !ensure_font() {
        return Err(ReportError::Plot {
            path: path.to_path_buf(),
            message: "the embedded font was refused".into(),
        });
    }
    let mut buf = vec![255u8; w as usize * h as usize * 3];
    guarded(path, || {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(&root, plot, (lo, hi))
    })?;
    write_png_raw(path, w, h, PixelFormat::Rgb8, &buf)
}
