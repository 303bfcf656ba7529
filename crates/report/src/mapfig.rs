//! Floor-map figures: a map's points as coloured squares on axes in metres (north up), with the
//! targets marked, a legend and a title, as a PNG an engineer can lay beside a floor plan.
//!
//! Invariant: the squares are the map's grid exactly (point (r, c) covers
//! `min_x + c·s .. min_x + (c+1)·s` by `max_y − (r+1)·s .. max_y − r·s`); colours are linear RGB in
//! 0..1, sRGB-encoded like every other picture; no timestamp, so equal input gives equal bytes.
//! Units: m.
use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use sightline_analysis::MapGrid;

use crate::error::{ReportError, Result};
use crate::font::{ensure_font, tick_label, FONT_FAMILY};
use crate::image::{srgb_encode8, write_png_raw, PixelFormat};
use crate::plot::guarded;

/// A legend entry: a colour (linear RGB) and its text.
pub type LegendEntry = ([f32; 3], String);

fn rgb(c: [f32; 3]) -> RGBColor {
    RGBColor(srgb_encode8(c[0]), srgb_encode8(c[1]), srgb_encode8(c[2]))
}

/// Layout (pixels): the title band above the chart, the chart's margin, its label areas, the
/// width of its plotting area, and the legend column.
const TITLE_H: u32 = 24;
const MARGIN: u32 = 14;
const X_LABELS: u32 = 44;
const Y_LABELS: u32 = 56;
const PLOT_W: u32 = 666;
const LEGEND_W: u32 = 260;

/// The parts of a map's figures that do not change from frame to frame (axes, labels, legend),
/// drawn once, and where each point's square and each target's marker fall in pixels; each
/// frame then fills the squares and draws its title and the markers over them. A figure is an
/// 8-bit RGB PNG about 900 pixels wide.
#[derive(Debug, Clone)]
pub struct MapPainter {
    grid: MapGrid,
    size: (u32, u32),
    base: Vec<u8>,
    /// Per point (row-major, row 0 at the largest y), its square: x0, y0, x1, y1 (pixels, ends
    /// excluded).
    squares: Vec<[u32; 4]>,
    /// Targets: name and pixel.
    markers: Vec<(String, (i32, i32))>,
}

impl MapPainter {
    /// The painter of figures of `grid` with these targets and legend; `path` names the figure
    /// in errors.
    pub fn new(
        path: &Path,
        grid: MapGrid,
        markers: &[(String, [f64; 2])],
        legend: &[LegendEntry],
    ) -> Result<MapPainter> {
        if !ensure_font() {
            return Err(ReportError::Plot {
                path: path.to_path_buf(),
                message: "the embedded font was refused".into(),
            });
        }
        let g = grid;
        // The plotting area is PLOT_W pixels wide and as high as the map's aspect makes it, so
        // squares are square (within the clamp for very long or wide maps).
        let (w_m, h_m) = (g.max_xy[0] - g.min_xy[0], g.max_xy[1] - g.min_xy[1]);
        let plot_h = (f64::from(PLOT_W) * h_m / w_m).round().clamp(96.0, 1600.0) as u32;
        let legend_w = LEGEND_W;
        let (w, h) = (
            PLOT_W + Y_LABELS + 2 * MARGIN + legend_w,
            plot_h + TITLE_H + X_LABELS + 2 * MARGIN,
        );
        let mut base = vec![255u8; w as usize * h as usize * 3];
        let mut squares = Vec::with_capacity(g.nx * g.ny);
        let mut marker_px = Vec::with_capacity(markers.len());
        guarded(path, || -> std::result::Result<(), String> {
            let root = BitMapBackend::with_buffer(&mut base, (w, h)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| e.to_string())?;
            let (left, right) = root.split_horizontally(w - legend_w);
            let (_, plot) = left.split_vertically(TITLE_H);
            let mut chart = ChartBuilder::on(&plot)
                .margin(MARGIN)
                .x_label_area_size(X_LABELS)
                .y_label_area_size(Y_LABELS)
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
            let px = |x: f64, y: f64| {
                let (a, b) = chart.backend_coord(&(x, y));
                (a.clamp(0, w as i32) as u32, b.clamp(0, h as i32) as u32)
            };
            for r in 0..g.ny {
                for c in 0..g.nx {
                    let x0 = g.min_xy[0] + c as f64 * s;
                    let y1 = g.max_xy[1] - r as f64 * s;
                    let (a, b) = px(x0, y1);
                    let (c1, d) = px(x0 + s, y1 - s);
                    squares.push([a, b, c1.max(a + 1).min(w), d.max(b + 1).min(h)]);
                }
            }
            for (name, p) in markers {
                let at = (
                    p[0].clamp(g.min_xy[0], g.max_xy[0]),
                    p[1].clamp(g.min_xy[1], g.max_xy[1]),
                );
                marker_px.push((name.clone(), chart.backend_coord(&at)));
            }
            for (k, (colour, text)) in legend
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
        Ok(MapPainter {
            grid,
            size: (w, h),
            base,
            squares,
            markers: marker_px,
        })
    }

    /// Writes the figure with this title and these colours (one per point, linear RGB 0..1,
    /// row-major, row 0 at the largest y) as an 8-bit RGB PNG.
    pub fn write(&self, path: impl AsRef<Path>, title: &str, colours: &[[f32; 3]]) -> Result<()> {
        let path = path.as_ref();
        let g = self.grid;
        if colours.len() != self.squares.len() {
            return Err(ReportError::input(
                path,
                format!("{} colours for a {} × {} map", colours.len(), g.nx, g.ny),
            ));
        }
        let (w, _) = self.size;
        let row_bytes = w as usize * 3;
        // The picture is drawn into this thread's buffer, kept from figure to figure (a fresh
        // one would fault in every page again).
        thread_local! {
            static BUF: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        BUF.with_borrow_mut(|buf| {
            buf.clear();
            buf.extend_from_slice(&self.base);
            // Each square's first row is filled pixel by pixel, its other rows copied from it.
            for (sq, c) in self.squares.iter().zip(colours) {
                let px = [srgb_encode8(c[0]), srgb_encode8(c[1]), srgb_encode8(c[2])];
                let (x0, x1) = (sq[0] as usize * 3, sq[2] as usize * 3);
                let first = sq[1] as usize * row_bytes;
                for p in buf[first + x0..first + x1].chunks_exact_mut(3) {
                    p.copy_from_slice(&px);
                }
                for y in sq[1] + 1..sq[3] {
                    let at = y as usize * row_bytes;
                    buf.copy_within(first + x0..first + x1, at + x0);
                }
            }
            self.finish(path, title, buf)
        })
    }

    /// Draws the title and the markers over the filled squares and writes the PNG.
    fn finish(&self, path: &Path, title: &str, buf: &mut [u8]) -> Result<()> {
        let (w, h) = self.size;
        guarded(path, || -> std::result::Result<(), String> {
            let root = BitMapBackend::with_buffer(buf, (w, h)).into_drawing_area();
            let left_w = (w - LEGEND_W) as i32;
            let title_style = (FONT_FAMILY, 18)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Center));
            root.draw(&Text::new(
                title.to_string(),
                (left_w / 2, TITLE_H as i32 - 2),
                title_style,
            ))
            .map_err(|e| e.to_string())?;
            for (name, at) in &self.markers {
                root.draw(&Circle::new(*at, 7, RGBColor(255, 212, 59).filled()))
                    .map_err(|e| e.to_string())?;
                root.draw(&Circle::new(*at, 7, BLACK.stroke_width(1)))
                    .map_err(|e| e.to_string())?;
                root.draw(&Text::new(
                    format!(" {name}"),
                    *at,
                    (FONT_FAMILY, 14).into_font().color(&BLACK),
                ))
                .map_err(|e| e.to_string())?;
            }
            root.present().map_err(|e| e.to_string())
        })?;
        write_png_raw(path, w, h, PixelFormat::Rgb8, buf)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode(path: &Path) -> (usize, Vec<u8>) {
        let mut d = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
        d.set_transformations(png::Transformations::EXPAND);
        let mut r = d.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        let info = r.next_frame(&mut buf).unwrap();
        (info.width as usize, buf)
    }

    /// Each point's square, at the position the axes give it, shows that point's colour, in
    /// every figure a painter writes; the rest of the picture is the same from frame to frame.
    #[test]
    fn squares_sit_where_the_axes_say_and_take_each_frames_colours() {
        let grid = MapGrid {
            nx: 7,
            ny: 4,
            min_xy: [2.0, -1.0],
            max_xy: [9.0, 3.0],
            spacing_m: 1.0,
        };
        let dir = tempfile::tempdir().unwrap();
        let painter = MapPainter::new(dir.path(), grid, &[("sign".into(), [9.0, 3.0])], &[]).unwrap();
        let frame = |f: usize| -> Vec<[f32; 3]> {
            (0..28)
                .map(|k| [((k * 9 + f) % 28) as f32 / 27.0, 0.5, f as f32 / 3.0])
                .collect()
        };
        let mut pictures = Vec::new();
        for f in 0..2 {
            let path = dir.path().join(format!("m{f}.png"));
            painter.write(&path, &format!("t = {f} s"), &frame(f)).unwrap();
            let (w, px) = decode(&path);
            for (k, c) in frame(f).iter().enumerate() {
                let sq = painter.squares[k];
                let (x, y) = ((sq[0] + sq[2]) as usize / 2, (sq[1] + sq[3]) as usize / 2);
                let want = [srgb_encode8(c[0]), srgb_encode8(c[1]), srgb_encode8(c[2])];
                assert_eq!(&px[(y * w + x) * 3..][..3], &want, "frame {f}, point {k}");
            }
            pictures.push(px);
        }
        // Squares tile the plot area in grid order (columns left to right, rows from the largest
        // y down), all of one size to a pixel, as wide as high: the axes are metric.
        let sq = &painter.squares;
        let side = f64::from(sq[27][2] - sq[0][0]) / 7.0;
        assert!((side - f64::from(PLOT_W) / 7.0).abs() <= 1.0, "{sq:?}");
        assert!((f64::from(sq[27][3] - sq[0][1]) / 4.0 - side).abs() <= 1.0, "{sq:?}");
        for r in 0..4 {
            for c in 0..7 {
                let s = sq[r * 7 + c];
                assert!((f64::from(s[2] - s[0]) - side).abs() <= 1.0, "{s:?}");
                assert!((f64::from(s[3] - s[1]) - side).abs() <= 1.0, "{s:?}");
                if c > 0 {
                    assert_eq!(s[0], sq[r * 7 + c - 1][2]);
                }
                if r > 0 {
                    assert_eq!(s[1], sq[(r - 1) * 7 + c][3]);
                }
            }
        }
        // The legend column, right of the plot, is the same picture in both frames.
        let (w, _) = decode(&dir.path().join("m0.png"));
        for y in 40..200 {
            let row = (y * w + w - LEGEND_W as usize) * 3..(y * w + w) * 3;
            assert!(pictures[0][row.clone()] == pictures[1][row], "legend row {y} differs");
        }
    }
}
