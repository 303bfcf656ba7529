//! Figures and summaries of a run: λ(t) and opacity plots (the paper's Fig. 6a), the frame grid
//! (Fig. 4), mid-plane contours of the smoke field (Fig. 5), the animation and `summary.json`.
//!
//! Units: s, m. Images read back from the run's own `view_NNNN.png` files are not needed: the
//! frames for animation and grid are re-rendered from the table, one at a time.
use crate::error::{RunError, SceneError};
use crate::frames::{nearest, FramePick};
use crate::run::frame_stem;
use crate::scene::{Animation, Plan};
use serde_json::json;
use sightline_analysis::Mark;
use sightline_field::{Domain, Location, SmokeFrame};
use sightline_input::{Case, FrameReader, SourceInfo};
use sightline_render::compose::{ClearScene, Rgb};
use sightline_render::table::RayTable;
use sightline_render::traverse::{Method, Tracer};
use sightline_render::{Hit, Ray};
use sightline_report as report;
use std::path::Path;

/// Per-surface and per-vent colours from the scene, by name (patch, obstruction or vent). A
/// name that matches nothing is an error listing the names that exist.
#[allow(clippy::type_complexity)]
pub fn surface_colours(plan: &Plan, domain: &Domain) -> Result<(Vec<Option<Rgb>>, Vec<Option<Rgb>>), RunError> {
    let (surfaces, vents) = (domain.surfaces(), domain.vents());
    let mut per_surface = vec![None; surfaces.len()];
    let mut per_vent = vec![None; vents.len()];
    for (name, colour) in &plan.surface_colours {
        let mut found = false;
        for (i, _) in surfaces.iter().enumerate().filter(|(_, s)| &s.name == name) {
            per_surface[i] = Some(*colour);
            found = true;
        }
        for (i, _) in vents.iter().enumerate().filter(|(_, v)| &v.name == name) {
            per_vent[i] = Some(*colour);
            found = true;
        }
        if !found {
            let known: Vec<&str> = surfaces
                .iter()
                .map(|s| s.name.as_str())
                .chain(vents.iter().map(|v| v.name.as_str()))
                .collect();
            return Err(SceneError::Value {
                path: plan.scene_path.clone(),
                key: format!("scene.colours.{name}"),
                message: format!("no surface or vent is named '{name}'; known: {}", known.join(", ")),
            }
            .into());
        }
    }
    Ok((per_surface, per_vent))
}

/// λ(t) and the opacity series, PNG and SVG.
pub fn write_series_plots(plan: &Plan, rows: &[report::FrameRow]) -> Result<(), RunError> {
    let t: Vec<f64> = rows.iter().map(|r| r.time_s).collect();
    let lambda: Vec<f64> = rows.iter().map(|r| r.std_opacity).collect();
    let mean: Vec<f64> = rows.iter().map(|r| r.mean_opacity).collect();
    let obscured: Vec<f64> = rows.iter().map(|r| r.obscured_fraction).collect();
    let out = &plan.out_dir;
    let marks = report::LambdaMarks::find(&t, &lambda);
    report::plot_lambda(out.join("lambda.png"), out.join("lambda.svg"), &t, &lambda, marks)?;
    report::plot_opacity_series(
        out.join("opacity_series.png"),
        out.join("opacity_series.svg"),
        &t,
        &mean,
        &obscured,
    )?;
    Ok(())
}

fn read_rgb8(path: &Path) -> Result<(u32, u32, Vec<u8>), RunError> {
    report::read_png_rgb8(path).map_err(RunError::from)
}

/// The animation of the composited views, read back one frame at a time from `view_NNNN.png`.
pub fn write_animation(plan: &Plan, picks: &[FramePick]) -> Result<(), RunError> {
    if plan.animation == Animation::None {
        return Ok(());
    }
    let out = &plan.out_dir;
    let (w, h) = (plan.camera.width() as u32, plan.camera.height() as u32);
    let frames = FrameFiles {
        out,
        picks,
        next: 0,
        err: None,
    };
    match plan.animation {
        Animation::Apng => report::write_apng(
            out.join("animation.png"),
            w,
            h,
            report::PixelFormat::Rgb8,
            frames,
            f64::from(plan.fps),
        )?,
        Animation::None => {}
    }
    report::write_mp4_if_ffmpeg(
        out.join("animation.mp4"),
        out.join("view_%04d.png"),
        f64::from(plan.fps),
    )?;
    Ok(())
}

struct FrameFiles<'a> {
    out: &'a Path,
    picks: &'a [FramePick],
    next: usize,
    err: Option<RunError>,
}

impl Iterator for FrameFiles<'_> {
    type Item = Vec<u8>;
    fn next(&mut self) -> Option<Vec<u8>> {
        let p = self.picks.get(self.next)?;
        self.next += 1;
        match read_rgb8(&self.out.join(format!("view_{}.png", frame_stem(p.ordinal)))) {
            Ok((_, _, d)) => Some(d),
            Err(e) => {
                self.err = Some(e);
                Some(Vec::new())
            }
        }
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.picks.len() - self.next;
        (n, Some(n))
    }
}
impl ExactSizeIterator for FrameFiles<'_> {}

/// The grid of views at the figure times (nearest rendered frame each), the paper's Fig. 4.
pub fn write_grid(plan: &Plan, picks: &[FramePick]) -> Result<(), RunError> {
    if plan.grid_times_s.is_empty() {
        return Ok(());
    }
    let times: Vec<f64> = picks.iter().map(|p| p.time_s).collect();
    let mut images = Vec::new();
    for (k, &t) in plan.grid_times_s.iter().enumerate() {
        let p = &picks[nearest(&times, t)];
        let (w, h, rgb) = read_rgb8(&plan.out_dir.join(format!("view_{}.png", frame_stem(p.ordinal))))?;
        let letter = (b'a' + (k % 26) as u8) as char;
        images.push((format!("({letter}) t = {} s", round_time(p.time_s)), w, h, rgb));
    }
    let tiles: Vec<report::Tile> = images
        .iter()
        .map(|(label, w, h, rgb)| report::Tile {
            label,
            width: *w,
            height: *h,
            rgb,
        })
        .collect();
    let columns = if tiles.len() > 4 {
        tiles.len().div_ceil(2)
    } else {
        tiles.len()
    };
    report::write_image_grid_png(plan.out_dir.join("grid.png"), &tiles, columns)?;
    Ok(())
}

/// What a contour shows from a frame: label and values per sample.
fn display_field(frame: &SmokeFrame) -> (&'static str, &[f32]) {
    match frame {
        SmokeFrame::DensityAndMassFraction { mass_fraction, .. } => ("soot mass fraction (kg/kg)", mass_fraction),
        SmokeFrame::SootDensity(v) => ("soot density (kg/m³)", v),
        SmokeFrame::FuelConcentration(v) => ("fuel concentration (kg/m³)", v),
        SmokeFrame::Extinction(v) => ("extinction coefficient (1/m)", v),
    }
}

/// Samples `values` on a plane: each row is walked by a ray along the plane's horizontal axis
/// from the low side, and, if a solid stops it early, by a second ray from the high side; each
/// pixel takes the value of the cell its centre lies in (trilinear for node data). Pixels in
/// solids, outside the domain, or between two solids of one row are NaN (no data). Returns
/// (nx, ny, values with row 0 at the bottom, horizontal extent, vertical extent).
#[allow(clippy::type_complexity)]
fn sample_plane(
    domain: &Domain,
    location: Location,
    values: &[f32],
    axis: usize,
    coord: f64,
) -> Result<(usize, usize, Vec<f32>, (f64, f64), (f64, f64)), RunError> {
    let (lo, hi) = domain.bounds();
    let (ha, va) = match axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    let (hext, vext) = (hi[ha] - lo[ha], hi[va] - lo[va]);
    let nx = 480usize;
    let ny = ((nx as f64 * vext / hext).round() as usize).clamp(8, 960);
    let tracer = Tracer::new(domain, Method::Exact).map_err(|e| RunError::Output {
        path: "contour".into(),
        message: e.to_string(),
    })?;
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
                    *value = match location {
                        Location::Cell => values[seg.cell as usize],
                        Location::Node => node_value(domain, values, seg.cell, ray.at(t)),
                    };
                }
            }
        }
    }
    Ok((nx, ny, out, (lo[ha], hi[ha]), (lo[va], hi[va])))
}

fn node_value(domain: &Domain, values: &[f32], cell: u32, p: [f64; 3]) -> f32 {
    let Domain::Rectilinear(mm) = domain else {
        return f32::NAN;
    };
    let (m, local) = mm.mesh_of_cell(cell);
    let g = &mm.meshes()[m];
    let [nx, ny, _] = g.cells();
    let idx = [local % nx, (local / nx) % ny, local / (nx * ny)];
    let f: Vec<f64> = (0..3)
        .map(|a| ((p[a] - g.nodes(a)[idx[a]]) / (g.nodes(a)[idx[a] + 1] - g.nodes(a)[idx[a]])).clamp(0.0, 1.0))
        .collect();
    let mut v = 0.0f64;
    for c in 0..8 {
        let w = (if c & 1 == 1 { f[0] } else { 1.0 - f[0] })
            * (if c & 2 == 2 { f[1] } else { 1.0 - f[1] })
            * (if c & 4 == 4 { f[2] } else { 1.0 - f[2] });
        let node = mm.node_offset(m) as usize
            + g.node_index(idx[0] + (c & 1), idx[1] + ((c >> 1) & 1), idx[2] + ((c >> 2) & 1));
        v += w * f64::from(values[node]);
    }
    v as f32
}

/// Mid-plane contours of the smoke field at the figure times (the paper's Fig. 5).
pub fn write_contours(
    plan: &Plan,
    domain: &Domain,
    reader: &dyn FrameReader,
    picks: &[FramePick],
    info: &SourceInfo,
) -> Result<(), RunError> {
    if plan.contour_times_s.is_empty() {
        return Ok(());
    }
    let (lo, hi) = domain.bounds();
    let (axis, coord) = plan.contour_plane.unwrap_or((1, 0.5 * (lo[1] + hi[1])));
    let axis_names = ["x", "y", "z"];
    let times: Vec<f64> = picks.iter().map(|p| p.time_s).collect();
    // One colour range over all contour frames, so they compare.
    let mut fields = Vec::new();
    for &t in &plan.contour_times_s {
        let p = &picks[nearest(&times, t)];
        let frame = reader.read(p.index)?;
        let (label, values) = display_field(&frame);
        let expected = domain.sample_count(info.location).unwrap_or(0);
        if values.len() != expected {
            return Err(sightline_render::table::TableError::FrameSize {
                found: values.len(),
                expected,
            }
            .into());
        }
        let (nx, ny, img, xe, ye) = sample_plane(domain, info.location, values, axis, coord)?;
        fields.push((p.time_s, label, nx, ny, img, xe, ye));
    }
    // The colour range ends at the 98th percentile: the few plume cells would otherwise leave
    // the smoke layer, which decides visibility, in the lowest band.
    let mut all: Vec<f32> = fields
        .iter()
        .flat_map(|f| f.4.iter().copied())
        .filter(|v| v.is_finite())
        .collect();
    all.sort_by(f32::total_cmp);
    let vmax = all.get((all.len() * 98) / 100).copied().unwrap_or(0.0);
    let (ha, va) = match axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    for (time_s, label, nx, ny, img, xe, ye) in &fields {
        let title = format!(
            "{label} on {} = {coord:.2} m, t = {} s",
            axis_names[axis],
            round_time(*time_s)
        );
        let x_label = format!("{} (m)", axis_names[ha]);
        let y_label = format!("{} (m)", axis_names[va]);
        let plot = report::ContourPlot {
            nx: *nx,
            ny: *ny,
            values: img,
            value_range: Some((0.0, vmax.max(f32::MIN_POSITIVE))),
            colormap: report::Colormap::Rainbow,
            levels: Some(12),
            colorbar_label: label,
            x_extent: *xe,
            y_extent: *ye,
            x_label: &x_label,
            y_label: &y_label,
            title: &title,
            size: None,
        };
        report::write_contour_png(
            plan.out_dir.join(format!("contour_t{:04}.png", time_s.round() as i64)),
            &plot,
        )?;
    }
    Ok(())
}

/// `summary.json`: the run's settings, the source, the table, the marks A and B, and the
/// per-sign visibility at each frame is in `frames.csv`.
#[allow(clippy::too_many_arguments)]
pub fn summary_json(
    plan: &Plan,
    case: &Case,
    info: &SourceInfo,
    rows: &[report::FrameRow],
    marks: Option<(Mark, Option<Mark>)>,
    table_reused: bool,
    table: &RayTable,
    hits: &[Hit],
    clear: &ClearScene,
) -> serde_json::Value {
    let mark = |m: &Mark| json!({ "frame": m.index, "time_s": m.time_s, "lambda": m.value });
    let (a, b) = match &marks {
        Some((a, b)) => (Some(mark(a)), b.as_ref().map(mark)),
        None => (None, None),
    };
    let (hfov, vfov) = plan.camera.field_of_view_deg();
    let mut classes = std::collections::BTreeMap::new();
    for h in hits {
        *classes.entry(h.class.name()).or_insert(0usize) += 1;
    }
    let signs: Vec<serde_json::Value> = plan
        .signs
        .iter()
        .zip(&clear.sign_pixels)
        .map(|(s, px)| json!({ "name": s.name, "pixels_seen": px.len() }))
        .collect();
    json!({
        "sightline_version": env!("CARGO_PKG_VERSION"),
        "scene": plan.scene_path.file_name().map(|n| n.to_string_lossy().to_string()),
        "data": {
            "format": case.format,
            "source": info.label,
            "source_kind": info.kind.describe(),
            "units": info.units,
            "quantity": info.quantity.name(),
            "location": info.location.name(),
            "frames_available": info.times.len(),
            "cells": case.domain.cell_count(),
        },
        "optics": {
            "mass_extinction_m2_per_g": plan.optics.mass_extinction_m2_per_kg / 1000.0,
            "soot_yield": plan.optics.soot_yield,
            "mass_optical_density_m2_per_g": plan.optics.mass_optical_density().map(|d| d / 1000.0),
        },
        "camera": {
            "eye": plan.camera.eye(),
            "forward": plan.camera.forward(),
            "resolution": [plan.camera.width(), plan.camera.height()],
            "field_of_view_deg": [hfov, vfov],
        },
        "trace": { "method": format!("{:?}", plan.method), "table_entries": table.entry_count(), "table_bytes": table.size_bytes(), "table_reused": table_reused },
        "hits": classes,
        "obscured_threshold": plan.obscured_threshold,
        "frames": rows.len(),
        "first_time_s": rows.first().map(|r| r.time_s),
        "last_time_s": rows.last().map(|r| r.time_s),
        "lambda_max_A": a,
        "lambda_min_after_A_B": b,
        "signs": signs,
    })
}

/// Copies the figures of a finished run into the plan's gallery folder, atomically each: the
/// clear scene, grid, plots, contours, and the maps of the last frame.
pub fn publish_gallery(plan: &Plan, frames: usize) -> Result<(), RunError> {
    let last_map = format!("_{}.png", frame_stem(frames.saturating_sub(1)));
    let Some(dir) = &plan.gallery_dir else { return Ok(()) };
    std::fs::create_dir_all(dir).map_err(|e| RunError::Output {
        path: dir.clone(),
        message: e.to_string(),
    })?;
    let entries = std::fs::read_dir(&plan.out_dir).map_err(|e| RunError::Output {
        path: plan.out_dir.clone(),
        message: e.to_string(),
    })?;
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().into_string().ok())
        .collect();
    names.sort();
    for name in names {
        let figure = [
            "clear.png",
            "grid.png",
            "lambda.png",
            "lambda.svg",
            "opacity_series.png",
            "opacity_series.svg",
        ]
        .contains(&name.as_str())
            || (name.starts_with("contour_") && name.ends_with(".png"))
            || (name.starts_with("map_") && name.ends_with(&last_map));
        if figure {
            let bytes = std::fs::read(plan.out_dir.join(&name)).map_err(|e| RunError::Output {
                path: plan.out_dir.join(&name),
                message: e.to_string(),
            })?;
            report::atomic_write(dir.join(&name), |w| w.write_all(&bytes))?;
        }
    }
    Ok(())
}

/// A time for labels: FDS writes times such as 30.0042 s; one decimal at most, no trailing zero.
fn round_time(t: f64) -> String {
    let r = (t * 10.0).round() / 10.0;
    if r.fract() == 0.0 {
        format!("{r:.0}")
    } else {
        format!("{r:.1}")
    }
}
