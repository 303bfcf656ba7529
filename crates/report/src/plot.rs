//! Line plots of per-frame numbers over time (the paper's Fig. 6a), as PNG and SVG.
//!
//! Invariant: both outputs come from one drawing routine, so PNG and SVG show the same plot; the
//! PNG is drawn into an RGB buffer by plotters' bitmap backend and encoded by [`crate::image`],
//! the SVG is plotters' text output; neither contains a timestamp or random id, so equal input
//! gives equal bytes. Times are in s on the x axis. Non-finite points are left out, breaking the
//! line there. Axis ranges come from the finite data (or are given).

use sightline_analysis::Mark as SeriesMark;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::atomic::atomic_write_as;
use crate::error::{ReportError, Result};
use crate::font::{ensure_font, tick_label, FONT_FAMILY};
use crate::image::{write_png_raw, PixelFormat};

/// One curve of a [`LinePlot`].
#[derive(Debug, Clone, Copy)]
pub struct Series<'a> {
    /// Legend text (shown when the plot has more than one series).
    pub label: &'a str,
    /// x values (e.g. time, s).
    pub x: &'a [f64],
    /// y values, as many as `x`.
    pub y: &'a [f64],
    /// Line colour, 8-bit sRGB.
    pub color: [u8; 3],
}

/// A labelled point drawn as a dot with its label above (e.g. the paper's points A and B).
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    /// Text drawn next to the dot.
    pub label: String,
    /// x coordinate (data units).
    pub x: f64,
    /// y coordinate (data units).
    pub y: f64,
}

/// A 2-D line plot.
#[derive(Debug, Clone)]
pub struct LinePlot<'a> {
    /// Caption above the plot (may be empty).
    pub title: &'a str,
    /// x axis description.
    pub x_label: &'a str,
    /// y axis description.
    pub y_label: &'a str,
    /// Curves.
    pub series: Vec<Series<'a>>,
    /// Labelled points.
    pub marks: Vec<Mark>,
    /// y axis range; `None`: from min(0, y_min) to y_max plus 8 %.
    pub y_range: Option<(f64, f64)>,
    /// Image size in pixels (width, height); also the SVG's size.
    pub size: (u32, u32),
}

/// Default plot size, pixels.
pub const DEFAULT_PLOT_SIZE: (u32, u32) = (800, 500);

fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.filter(|v| v.is_finite()).fold(None, |r, v| match r {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// Largest axis magnitude handed to plotters: its pixel mapping and tick search overflow beyond
/// this (seen with ±1e300), so larger data is refused with an input error.
pub(crate) const MAX_AXIS_MAGNITUDE: f64 = 1e15;

/// An axis range plotters can draw: `None` if not finite or beyond [`MAX_AXIS_MAGNITUDE`];
/// a span that is empty or below 1e-9 of the magnitude (or 1e-12) is widened symmetrically
/// to ±max(0.5, 1e-3 · magnitude) around its middle.
pub(crate) fn axis_range((lo, hi): (f64, f64)) -> Option<(f64, f64)> {
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    let scale = lo.abs().max(hi.abs());
    if !(lo.is_finite() && hi.is_finite()) || scale > MAX_AXIS_MAGNITUDE {
        return None;
    }
    if hi - lo >= (scale * 1e-9).max(1e-12) {
        return Some((lo, hi));
    }
    let mid = 0.5 * (lo + hi);
    let h = (1e-3 * scale).max(0.5);
    Some((mid - h, mid + h))
}

/// Runs plotters drawing code, turning both its errors and any panic inside it into
/// [`ReportError::Plot`] (plotters can panic on extreme ranges; this crate must not).
pub(crate) fn guarded<E: std::fmt::Display>(path: &Path, f: impl FnOnce() -> std::result::Result<(), E>) -> Result<()> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(Ok(())) => Ok(()),
        Ok(Err(e)) => Err(ReportError::Plot {
            path: path.to_path_buf(),
            message: e.to_string(),
        }),
        Err(_) => Err(ReportError::Plot {
            path: path.to_path_buf(),
            message: "the plotting library panicked (extreme axis range?)".into(),
        }),
    }
}

/// Draws `plot` on any plotters backend.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    plot: &LinePlot,
    (xr, yr): ((f64, f64), (f64, f64)),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let mut builder = ChartBuilder::on(root);
    builder.margin(16).x_label_area_size(48).y_label_area_size(72);
    if !plot.title.is_empty() {
        builder.caption(plot.title, (FONT_FAMILY, 22));
    }
    let mut chart = builder.build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
    chart
        .configure_mesh()
        .x_desc(plot.x_label)
        .y_desc(plot.y_label)
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .label_style((FONT_FAMILY, 14))
        .axis_desc_style((FONT_FAMILY, 16))
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()?;
    for s in &plot.series {
        let color = RGBColor(s.color[0], s.color[1], s.color[2]);
        let style = ShapeStyle {
            color: color.to_rgba(),
            filled: false,
            stroke_width: 2,
        };
        // Split at non-finite points so gaps stay gaps.
        let mut first = true;
        let mut run: Vec<(f64, f64)> = Vec::new();
        let pts = s.x.iter().zip(s.y.iter()).map(|(&x, &y)| (x, y));
        for p in pts.chain(std::iter::once((f64::NAN, f64::NAN))) {
            if p.0.is_finite() && p.1.is_finite() {
                run.push(p);
                continue;
            }
            if !run.is_empty() {
                let drawn = chart.draw_series(LineSeries::new(run.drain(..), style))?;
                if first && plot.series.len() > 1 {
                    drawn
                        .label(s.label)
                        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
                }
                first = false;
            }
        }
    }
    for m in &plot.marks {
        if !(m.x.is_finite() && m.y.is_finite()) {
            continue;
        }
        chart.draw_series(std::iter::once(Circle::new((m.x, m.y), 5, BLACK.filled())))?;
        chart.draw_series(std::iter::once(Text::new(
            m.label.clone(),
            (m.x, m.y),
            TextStyle::from((FONT_FAMILY, 16))
                .color(&BLACK)
                .pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Left,
                    plotters::style::text_anchor::VPos::Bottom,
                )),
        )))?;
    }
    if plot.series.len() > 1 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font((FONT_FAMILY, 14))
            .position(SeriesLabelPosition::UpperLeft)
            .draw()?;
    }
    root.present()
}

type Ranges = ((f64, f64), (f64, f64));

/// Checks the plot and computes its axis ranges: x over the finite data and marks, y as given
/// or from min(0, y_min) to y_max plus 8 %.
fn check_plot(path: &Path, plot: &LinePlot) -> Result<Ranges> {
    if plot.size.0 < 64 || plot.size.1 < 64 || plot.size.0 > 8192 || plot.size.1 > 8192 {
        return Err(ReportError::input(
            path,
            format!("plot size {:?} outside 64..=8192 pixels", plot.size),
        ));
    }
    for s in &plot.series {
        if s.x.len() != s.y.len() {
            return Err(ReportError::input(
                path,
                format!(
                    "series {:?} has {} x values but {} y values",
                    s.label,
                    s.x.len(),
                    s.y.len()
                ),
            ));
        }
    }
    let xs = plot
        .series
        .iter()
        .flat_map(|s| s.x.iter().copied())
        .chain(plot.marks.iter().map(|m| m.x));
    let x = finite_range(xs).unwrap_or((0.0, 1.0));
    let y = match plot.y_range {
        Some(r) => r,
        None => {
            let ys = plot
                .series
                .iter()
                .flat_map(|s| s.y.iter().copied())
                .chain(plot.marks.iter().map(|m| m.y));
            let (lo, hi) = finite_range(ys).unwrap_or((0.0, 1.0));
            let lo = lo.min(0.0);
            (lo, hi + 0.08 * (hi - lo))
        }
    };
    let too_big = |axis: &str, r: (f64, f64)| {
        ReportError::input(
            path,
            format!("{axis} axis range {r:?} cannot be drawn: values must be finite with magnitude ≤ {MAX_AXIS_MAGNITUDE:e}"),
        )
    };
    let xr = axis_range(x).ok_or_else(|| too_big("x", x))?;
    let yr = axis_range(y).ok_or_else(|| too_big("y", y))?;
    if !ensure_font() {
        return Err(ReportError::Plot {
            path: path.to_path_buf(),
            message: "the embedded font was refused".into(),
        });
    }
    Ok((xr, yr))
}

/// Draws `plot` as a PNG (8-bit RGB).
pub fn write_line_plot_png(path: impl AsRef<Path>, plot: &LinePlot) -> Result<()> {
    let path = path.as_ref();
    let ranges = check_plot(path, plot)?;
    let (w, h) = plot.size;
    let mut buf = vec![255u8; w as usize * h as usize * 3];
    guarded(path, || {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(&root, plot, ranges)
    })?;
    write_png_raw(path, w, h, PixelFormat::Rgb8, &buf)
}

/// Draws `plot` as an SVG document (text uses `font-family="sans-serif"`).
pub fn write_line_plot_svg(path: impl AsRef<Path>, plot: &LinePlot) -> Result<()> {
    let path = path.as_ref();
    let ranges = check_plot(path, plot)?;
    let mut svg = String::new();
    guarded(path, || {
        let root = SVGBackend::with_string(&mut svg, plot.size).into_drawing_area();
        draw(&root, plot, ranges)
    })?;
    svg.push('\n');
    atomic_write_as(path, "writing SVG", |w| w.write_all(svg.as_bytes()))
}

/// The paper's Fig. 6a: image standard deviation λ against time (s), with the global maximum A
/// and the following minimum B (from `sightline_analysis::peak_and_dip`) marked and labelled
/// ("A (t = 135 s)"). Writes both PNG and SVG.
pub fn plot_lambda(
    path_png: impl AsRef<Path>,
    path_svg: impl AsRef<Path>,
    times: &[f64],
    lambda: &[f64],
    marks: Option<(SeriesMark, Option<SeriesMark>)>,
) -> Result<()> {
    let mut m = Vec::new();
    if let Some((a, b)) = marks {
        for (name, mark) in [("A", Some(a)), ("B", b)] {
            if let Some(mark) = mark {
                m.push(Mark {
                    label: format!(" {name} (t = {} s)", fmt_time(mark.time_s)),
                    x: mark.time_s,
                    y: mark.value,
                });
            }
        }
    }
    let plot = LinePlot {
        title: "Standard deviation of view-port opacity",
        x_label: "time (s)",
        y_label: "standard deviation λ",
        series: vec![Series {
            label: "λ",
            x: times,
            y: lambda,
            color: [31, 119, 180],
        }],
        marks: m,
        y_range: None,
        size: DEFAULT_PLOT_SIZE,
    };
    write_line_plot_png(path_png, &plot)?;
    write_line_plot_svg(path_svg, &plot)
}

/// Mean view-port opacity and obscured fraction against time (s), both on a 0..1 axis, with a
/// legend. Writes both PNG and SVG.
pub fn plot_opacity_series(
    path_png: impl AsRef<Path>,
    path_svg: impl AsRef<Path>,
    times: &[f64],
    mean_opacity: &[f64],
    obscured_fraction: &[f64],
) -> Result<()> {
    let plot = LinePlot {
        title: "View-port opacity over time",
        x_label: "time (s)",
        y_label: "opacity / fraction",
        series: vec![
            Series {
                label: "mean opacity",
                x: times,
                y: mean_opacity,
                color: [31, 119, 180],
            },
            Series {
                label: "obscured fraction",
                x: times,
                y: obscured_fraction,
                color: [214, 39, 40],
            },
        ],
        marks: Vec::new(),
        y_range: Some((0.0, 1.0)),
        size: DEFAULT_PLOT_SIZE,
    };
    write_line_plot_png(path_png, &plot)?;
    write_line_plot_svg(path_svg, &plot)
}

/// Time for a label: whole seconds without decimals, else up to 2 decimals.
fn fmt_time(t: f64) -> String {
    if (t - t.round()).abs() < 1e-9 {
        format!("{t:.0}")
    } else {
        format!("{t:.2}")
    }
}
