//! Floor-map figures: a map's points as coloured squares on axes in metres (north up), with the
//! targets marked, a legend and a title, as a PNG an engineer can lay beside a floor plan.
//!
//! Invariant: the squares are the map's grid exactly (point (r, c) covers
//! `min_x + c·s .. min_x + (c+1)·s` by `max_y − (r+1)·s .. max_y − r·s`); colours are linear RGB in
//! 0..1, sRGB-encoded like every other picture; no timestamp, so equal input gives equal bytes.
//! Units: m.
use std::path::Path;

use plotters::prelude::*;
use sightline_analysis::MapGrid;

use crate::error::{ReportError, Result};
use crate::font::{ensure_font, tick_label, FONT_FAMILY};
use crate::image::{srgb_encode8, write_png_raw, PixelFormat};
use crate::plot::guarded;

/// A legend entry: a colour (linear RGB) and its text.
pub type LegendEntry = ([f32; 3], String);

/// A floor map to draw.
#[derive(Debug, Clone)]
pub struct MapFigure<'a> {
    /// Caption above the map (name, eye height, time).
    pub title: String,
    /// Where the points are.
    pub grid: MapGrid,
    /// Colour of each point (linear RGB 0..1), row-major, row 0 at the largest y.
    pub colours: &'a [[f32; 3]],
    /// Targets: name and horizontal position (m).
    pub markers: Vec<(String, [f64; 2])>,
    /// Legend entries.
    pub legend: Vec<LegendEntry>,
}

fn rgb(c: [f32; 3]) -> RGBColor {
    RGBColor(srgb_encode8(c[0]), srgb_encode8(c[1]), srgb_encode8(c[2]))
}

/// Draws `fig` as an 8-bit RGB PNG about 900 pixels wide.
pub fn write_map_png(path: impl AsRef<Path>, fig: &MapFigure) -> Result<()> {
    let path = path.as_ref();
    let g = fig.grid;
    if fig.colours.len() != g.nx * g.ny {
        return Err(ReportError::input(
            path,
            format!("{} colours for a {} × {} map", fig.colours.len(), g.nx, g.ny),
        ));
    }
    if !ensure_font() {
        return Err(ReportError::Plot {
            path: path.to_path_buf(),
            message: "the embedded font was refused".into(),
        });
    }
    let (w_m, h_m) = (g.max_xy[0] - g.min_xy[0], g.max_xy[1] - g.min_xy[1]);
    let plot_w = 640.0f64;
    let plot_h = (plot_w * h_m / w_m).clamp(120.0, 1600.0);
    let legend_w = 260u32;
    let (w, h) = (plot_w as u32 + 110 + legend_w, plot_h as u32 + 120);
    let mut buf = vec![255u8; w as usize * h as usize * 3];
    guarded(path, || -> std::result::Result<(), String> {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (left, right) = root.split_horizontally(w - legend_w);
        let mut chart = ChartBuilder::on(&left)
            .margin(14)
            .caption(&fig.title, (FONT_FAMILY, 18))
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(g.min_xy[0]..g.max_xy[0], g.min_xy[1]..g.max_xy[1])
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .x_label_formatter(&tick_label)
            .y_label_formatter(&tick_label)
            .label_style((FONT_FAMILY, 13))
            .axis_desc_style((FONT_FAMILY, 15))
            .draw()
            .map_err(|e| e.to_string())?;
        let s = g.spacing_m;
        chart
            .draw_series((0..g.ny).flat_map(|r| (0..g.nx).map(move |c| (r, c))).map(|(r, c)| {
                let x0 = g.min_xy[0] + c as f64 * s;
                let y1 = g.max_xy[1] - r as f64 * s;
                Rectangle::new([(x0, y1 - s), (x0 + s, y1)], rgb(fig.colours[r * g.nx + c]).filled())
            }))
            .map_err(|e| e.to_string())?;
        for (name, p) in &fig.markers {
            let at = (
                p[0].clamp(g.min_xy[0], g.max_xy[0]),
                p[1].clamp(g.min_xy[1], g.max_xy[1]),
            );
            chart
                .draw_series([
                    Circle::new(at, 7, RGBColor(255, 212, 59).filled()),
                    Circle::new(at, 7, BLACK.stroke_width(1)),
                ])
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!(" {name}"),
                    at,
                    (FONT_FAMILY, 14).into_font().color(&BLACK),
                )))
                .map_err(|e| e.to_string())?;
        }
        for (k, (colour, text)) in fig
            .legend
            .iter()
            .chain(std::iter::once(&([1.0, 0.65, 0.05], "target".to_string())))
            .enumerate()
        {
            let y = 60 + 24 * k as i32;
            right
                .draw(&Rectangle::new([(8, y), (24, y + 16)], rgb(*colour).filled()))
                .map_err(|e| e.to_string())?;
            right
                .draw(&Rectangle::new([(8, y), (24, y + 16)], BLACK.stroke_width(1)))
                .map_err(|e| e.to_string())?;
            right
                .draw(&Text::new(text.clone(), (32, y + 2), (FONT_FAMILY, 14).into_font()))
                .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())
    })?;
    write_png_raw(path, w, h, PixelFormat::Rgb8, &buf)
}
