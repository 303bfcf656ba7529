//! The folder of files: the sink that writes a run as `frames.csv`, float arrays with a time
//! axis, per-frame images, tables, plots, the animation, `summary.json` and `run.json`.
//!
//! Invariants: the run is written into a staging folder beside the output folder and published
//! whole ([`crate::Staging`]: one sync, one swap), so the output folder holds exactly one run's
//! files; a sink dropped before that removes its staging folder. An output folder that holds
//! files sightline did not write (not listed in its `run.json`) is refused unless forced; one that
//! holds the case's input is refused. Outputs are deterministic: no timestamps, no absolute paths.
//! File names number frames `NNNN` in output order. Each camera's files (clear scene, arrays,
//! images, `frames.csv`, `targets.csv`, plots, animation, `summary.json`, `report.html`) lie at
//! the top of the folder for a plan's single unnamed camera, in `cameras/<name>/` for named
//! ones; camera-free files (maps, contours, `run.json`) at the top. Units: s, m; τ dimensionless.
use crate::error::Result as ReportResult;
use crate::manifest::{check_run_folder, Manifest};
use crate::mapfig;
use crate::npy::NpyStack;
use crate::publish::Staging;
use crate::{anim, atomic, contour, grid, image, npy, plot, read, table};
use rayon::prelude::*;
use sightline_analysis::MapFrame;
use sightline_analysis::Mark;
use sightline_job::cache::TableCache;
use sightline_job::frames_cache::{FileAt, FramesWriter, FRAMES_CACHE};
use sightline_job::lines_cache::LINES_CACHE;
use sightline_job::{
    Animation, CameraStart, Contour, FramePick, FrameResult, MapLayout, Plan, RunEnd, RunReport, RunStart, Sink,
    SinkError,
};
use std::path::{Path, PathBuf};

/// File stem of frame `n` of a run: `NNNN`.
pub fn frame_stem(n: usize) -> String {
    format!("{n:04}")
}

/// Writes a run into a folder.
#[derive(Debug)]
pub struct FolderSink {
    plan: Plan,
    final_dir: PathBuf,
    force: bool,
    staging: Option<Staging>,
    /// Float arrays with a time axis, by file name.
    stacks: Vec<(String, NpyStack)>,
    /// Input files of the run (for `run.json`).
    inputs: Vec<PathBuf>,
    picks: Vec<FramePick>,
    maps: Vec<MapLayout>,
    /// Per map, the static parts of its per-frame figures (when images are written).
    map_painters: Vec<mapfig::MapPainter>,
    /// Per camera of the plan.
    cams: Vec<CameraRows>,
    map_rows: Vec<Vec<String>>,
    route_rows: Vec<Vec<String>>,
    beam_rows: Vec<Vec<String>>,
    /// The shard folders a merged run was made of (named in `run.json`).
    merged_from: Option<Vec<String>>,
    /// The frames cache being written into the staging folder.
    frames_cache: Option<FramesWriter<std::io::BufWriter<std::fs::File>>>,
}

/// The tables of one camera, as its frames come.
#[derive(Debug, Default)]
struct CameraRows {
    /// Its folder inside the run folder (`""` or `cameras/<name>/`).
    prefix: String,
    rows: Vec<table::FrameRow>,
    target_rows: Vec<Vec<String>>,
    visibility_rows: Vec<Vec<String>>,
}

/// An output-folder problem, naming the folder.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct FolderError {
    /// The folder.
    pub path: PathBuf,
    /// What is wrong.
    pub message: String,
}

fn folder_err(path: &Path, e: impl ToString) -> SinkError {
    Box::new(FolderError {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

impl FolderSink {
    /// A sink writing into the plan's output folder (`plan.output.dir`).
    pub fn new(plan: &Plan) -> FolderSink {
        FolderSink {
            final_dir: plan.output.dir.clone(),
            force: false,
            staging: None,
            stacks: Vec::new(),
            inputs: Vec::new(),
            plan: plan.clone(),
            picks: Vec::new(),
            maps: Vec::new(),
            map_painters: Vec::new(),
            cams: plan
                .cameras
                .iter()
                .map(|c| CameraRows {
                    prefix: c.prefix(),
                    ..CameraRows::default()
                })
                .collect(),
            map_rows: Vec::new(),
            merged_from: None,
            route_rows: Vec::new(),
            beam_rows: Vec::new(),
            frames_cache: None,
        }
    }

    /// A sink writing into `dir` instead of the plan's output folder.
    pub fn with_dir(mut self, dir: impl Into<PathBuf>) -> FolderSink {
        self.final_dir = dir.into();
        self
    }

    /// Name the shard folders this run was merged from in `run.json` (`merged_from`), the only
    /// field in which a merged run differs from an unsplit one.
    pub fn merged_from(mut self, shards: Vec<String>) -> FolderSink {
        self.merged_from = Some(shards);
        self
    }

    /// Replace an output folder even when it holds files sightline did not write.
    pub fn force(mut self, force: bool) -> FolderSink {
        self.force = force;
        self
    }

    /// The output folder.
    pub fn dir(&self) -> &Path {
        &self.final_dir
    }

    fn out(&self, name: &str) -> PathBuf {
        match &self.staging {
            Some(s) => s.path().join(name),
            None => self.final_dir.join(".unstaged").join(name),
        }
    }

    /// The output folder must not hold the case (publishing swaps the whole folder), nor be a
    /// folder a reader would take as input (a numeric time folder of an OpenFOAM case); it may
    /// lie inside or beside the case folder. Unless forced, it must hold only files of an earlier
    /// run of sightline.
    fn check_out_dir(&self) -> Result<(), SinkError> {
        let (out, input) = (normalize(&self.final_dir), normalize(&self.plan.input_root()));
        if input.starts_with(&out) {
            return Err(folder_err(
                &self.final_dir,
                format!(
                    "holds the input {}; publishing a run replaces the whole folder, so choose an output.dir inside or beside the case",
                    input.display()
                ),
            ));
        }
        let numeric = out
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.parse::<f64>().is_ok());
        if numeric && out.parent() == Some(input.as_path()) && self.plan.data.path.is_dir() {
            return Err(folder_err(
                &self.final_dir,
                "a numeric folder inside an OpenFOAM case would be read as a time folder; choose another name",
            ));
        }
        if !self.force {
            check_run_folder(&self.final_dir).map_err(|m| folder_err(&self.final_dir, m))?;
        }
        Ok(())
    }

    /// One frame's files.
    fn write_frame(&self, f: &FrameResult) -> ReportResult<()> {
        let (w, h) = (f.width, f.height);
        let stem = frame_stem(f.ordinal);
        let o = &self.plan.output;
        if let Some(cam) = self.cams.get(f.camera) {
            let p = &cam.prefix;
            if o.arrays && o.per_frame_arrays {
                npy::write_npy_f32(
                    self.out(&format!("{p}optical_depth_{stem}.npy")),
                    h,
                    w,
                    &f.optical_depth,
                )?;
                npy::write_npy_f32(self.out(&format!("{p}opacity_{stem}.npy")), h, w, &f.opacity)?;
                if let Some(v) = &f.visibility {
                    npy::write_npy_f32(
                        self.out(&format!("{p}visibility_distance_{stem}.npy")),
                        h,
                        w,
                        &v.distance_m,
                    )?;
                }
            }
            if let Some(images) = &f.images {
                let (w, h) = (w as u32, h as u32);
                image::write_opacity_png(self.out(&format!("{p}opacity_{stem}.png")), w, h, &f.opacity)?;
                image::write_png_rgba8(self.out(&format!("{p}smoke_{stem}.png")), w, h, &images.smoke)?;
                image::write_png_rgb8(self.out(&format!("{p}view_{stem}.png")), w, h, &images.view)?;
            }
        }
        for (k, (layout, m)) in self.maps.iter().zip(&f.maps).enumerate() {
            let (nx, ny) = (layout.grid.nx, layout.grid.ny);
            let name = format!("map_{}_{stem}", layout.slug);
            if o.arrays && o.per_frame_arrays {
                npy::write_npy_f32(self.out(&format!("{name}.npy")), ny, nx, &m.optical_depth)?;
            }
            if o.images {
                let colours = map_colours(layout, m);
                let title = format!(
                    "{}: sees {} at {} m eye height, t = {} s",
                    layout.spec.name,
                    layout.spec.targets.join(" or "),
                    layout.spec.z_m,
                    round_time(f.time_s)
                );
                let painter = self.map_painters.get(k).ok_or_else(|| {
                    crate::ReportError::input(&self.out(&format!("{name}.png")), "the map figures were not prepared")
                })?;
                painter.write(self.out(&format!("{name}.png")), &title, &colours)?;
            }
        }
        Ok(())
    }

    /// The rows of the tables for one frame.
    fn add_rows(&mut self, f: &FrameResult) {
        let (frame, time) = (f.ordinal.to_string(), format!("{:.6}", f.time_s));
        for (layout, m) in self.maps.iter().zip(&f.maps) {
            self.map_rows.push(vec![
                frame.clone(),
                time.clone(),
                layout.spec.name.clone(),
                layout.spec.targets.join(" "),
                m.points.to_string(),
                format!("{:.6}", m.visible_fraction),
                format!("{:.6}", m.blocked_fraction),
            ]);
        }
        for (spec, m) in self.plan.routes.iter().zip(&f.routes) {
            self.route_rows.push(vec![
                frame.clone(),
                time.clone(),
                spec.name.clone(),
                spec.targets.join(" "),
                m.points.to_string(),
                format!("{:.6}", m.visible_fraction),
                format!("{:.6}", m.blocked_fraction),
            ]);
        }
        for (spec, b) in self.plan.beams.iter().zip(&f.beams) {
            self.beam_rows.push(vec![
                frame.clone(),
                time.clone(),
                spec.name.clone(),
                format!("{:.6}", b.length_m),
                format!("{:.6}", b.optical_depth),
                format!("{:.6}", b.transmission),
                format!("{:.6}", b.obscuration_percent),
                b.blocked.to_string(),
            ]);
        }
        let Some(cam) = self.cams.get_mut(f.camera) else {
            return;
        };
        cam.rows.push(table::FrameRow {
            frame: f.ordinal,
            time_s: f.time_s,
            mean_opacity: f.stats.mean,
            std_opacity: f.stats.std_dev,
            obscured_fraction: f.stats.obscured_fraction,
        });
        for (t, r) in self.plan.targets.iter().zip(&f.targets) {
            let visible = match r.visible {
                None => "",
                Some(true) => "1",
                Some(false) => "0",
            };
            cam.target_rows.push(vec![
                frame.clone(),
                time.clone(),
                t.rect.name.clone(),
                r.pixels.to_string(),
                format!("{:.6}", r.mean_optical_depth),
                format!("{:.6}", r.transmission),
                t.visibility_factor.to_string(),
                visible.to_string(),
            ]);
        }
        if let Some(v) = &f.visibility {
            cam.visibility_rows.push(vec![
                frame,
                time,
                format!("{:.6}", v.mean_m),
                format!("{:.6}", v.limited_fraction),
                self.plan.output.visibility_factor.to_string(),
            ]);
        }
    }

    /// Per-frame tables: `frames.csv`, and `targets.csv`, `maps.csv`, `visibility.csv` when
    /// the run has targets, maps or visibility distances.
    fn write_tables(&self) -> ReportResult<()> {
        for cam in &self.cams {
            self.write_camera_tables(cam)?;
        }
        if !self.maps.is_empty() {
            table::write_csv(
                self.out("maps.csv"),
                &[
                    "frame",
                    "time_s",
                    "map",
                    "target",
                    "points",
                    "visible_fraction",
                    "blocked_fraction",
                ],
                &self.map_rows,
            )?;
        }
        if !self.plan.routes.is_empty() {
            table::write_csv(
                self.out("routes.csv"),
                &[
                    "frame",
                    "time_s",
                    "route",
                    "targets",
                    "points",
                    "visible_fraction",
                    "blocked_fraction",
                ],
                &self.route_rows,
            )?;
        }
        if !self.plan.beams.is_empty() {
            table::write_csv(
                self.out("beams.csv"),
                &[
                    "frame",
                    "time_s",
                    "name",
                    "length_m",
                    "optical_depth",
                    "transmission",
                    "obscuration_percent",
                    "blocked",
                ],
                &self.beam_rows,
            )?;
        }
        Ok(())
    }

    /// One camera's `frames.csv`, `targets.csv` and `visibility.csv`.
    fn write_camera_tables(&self, cam: &CameraRows) -> ReportResult<()> {
        let p = &cam.prefix;
        table::write_frames_csv(self.out(&format!("{p}frames.csv")), &cam.rows)?;
        if !self.plan.targets.is_empty() {
            table::write_csv(
                self.out(&format!("{p}targets.csv")),
                &[
                    "frame",
                    "time_s",
                    "target",
                    "pixels",
                    "mean_optical_depth",
                    "transmission",
                    "visibility_factor",
                    "visible",
                ],
                &cam.target_rows,
            )?;
        }
        if !cam.visibility_rows.is_empty() {
            table::write_csv(
                self.out(&format!("{p}visibility.csv")),
                &[
                    "frame",
                    "time_s",
                    "mean_visibility_distance_m",
                    "limited_fraction",
                    "visibility_factor",
                ],
                &cam.visibility_rows,
            )?;
        }
        Ok(())
    }

    /// Per map, `map_<slug>_time_of_loss.npy` (ny × nx, s; NaN never lost, −1 no data, −2
    /// blocked) and its picture.
    fn write_time_of_loss(&self, end: &RunEnd) -> ReportResult<()> {
        let times: Vec<f64> = self.picks.iter().map(|p| p.time_s).collect();
        for (k, (layout, loss)) in self.maps.iter().zip(&end.losses.maps).enumerate() {
            let (nx, ny) = (layout.grid.nx, layout.grid.ny);
            let name = format!("map_{}_time_of_loss", layout.slug);
            if self.plan.output.arrays {
                npy::write_npy_f32(self.out(&format!("{name}.npy")), ny, nx, loss)?;
            }
            if self.plan.output.images {
                let (colours, legend) = loss_colours(loss, &times);
                let title = format!(
                    "{}: time of loss of {} at {} m eye height",
                    layout.spec.name,
                    layout.spec.targets.join(" or "),
                    layout.spec.z_m
                );
                let path = self.out(&format!("{name}.png"));
                self.map_painter(k, &legend)?.write(&path, &title, &colours)?;
            }
        }
        Ok(())
    }

    /// The painter of map `k`'s figures, its targets marked, with this legend.
    fn map_painter(&self, k: usize, legend: &[mapfig::LegendEntry]) -> ReportResult<mapfig::MapPainter> {
        let layout = &self.maps[k];
        let markers: Vec<(String, [f64; 2])> = self
            .plan
            .targets
            .iter()
            .filter(|t| layout.spec.targets.contains(&t.rect.name))
            .map(|t| {
                let c = sightline_analysis::maps::centre(&t.rect);
                (t.rect.name.clone(), [c[0], c[1]])
            })
            .collect();
        let path = self.out(&format!("map_{}.png", layout.slug));
        mapfig::MapPainter::new(&path, layout.grid, &markers, legend)
    }

    /// λ(t) with the marks of the report, and the opacity series, PNG and SVG.
    fn write_series_plots(&self, cam: &CameraRows, report: &RunReport) -> ReportResult<()> {
        let p = &cam.prefix;
        let t: Vec<f64> = cam.rows.iter().map(|r| r.time_s).collect();
        let lambda: Vec<f64> = cam.rows.iter().map(|r| r.std_opacity).collect();
        let mean: Vec<f64> = cam.rows.iter().map(|r| r.mean_opacity).collect();
        let obscured: Vec<f64> = cam.rows.iter().map(|r| r.obscured_fraction).collect();
        let mark = |m: &sightline_job::report::MarkReport| Mark {
            index: m.frame,
            time_s: m.time_s,
            value: m.lambda,
        };
        let marks = report
            .lambda_max_a
            .as_ref()
            .map(|a| (mark(a), report.lambda_min_after_a_b.as_ref().map(mark)));
        plot::plot_lambda(
            self.out(&format!("{p}lambda.png")),
            self.out(&format!("{p}lambda.svg")),
            &t,
            &lambda,
            marks,
        )?;
        plot::plot_opacity_series(
            self.out(&format!("{p}opacity_series.png")),
            self.out(&format!("{p}opacity_series.svg")),
            &t,
            &mean,
            &obscured,
        )
    }

    /// The animation of the composited views, read back one frame at a time from the run's own
    /// `view_NNNN.png`; MP4 beside it when ffmpeg is on PATH.
    fn write_animation(&self, c: usize) -> ReportResult<()> {
        if self.plan.output.animation == Animation::None {
            return Ok(());
        }
        let camera = &self.plan.cameras[c].camera;
        let pre = &self.cams[c].prefix;
        let (w, h) = (camera.width() as u32, camera.height() as u32);
        let mut err = None;
        let frames = self.picks.iter().map(|p| {
            match read::read_png_rgb8(self.out(&format!("{pre}view_{}.png", frame_stem(p.ordinal)))) {
                Ok((_, _, d)) => d,
                Err(e) => {
                    err.get_or_insert(e);
                    Vec::new()
                }
            }
        });
        let fps = f64::from(self.plan.output.fps);
        let written = anim::write_apng(
            self.out(&format!("{pre}animation.png")),
            w,
            h,
            image::PixelFormat::Rgb8,
            frames,
            fps,
        );
        if let Some(e) = err {
            return Err(e);
        }
        written?;
        anim::write_mp4_if_ffmpeg(
            self.out(&format!("{pre}animation.mp4")),
            self.out(&format!("{pre}view_%04d.png")),
            fps,
        )?;
        Ok(())
    }

    /// The grid of views at the figure times (nearest rendered frame each), the paper's Fig. 4.
    fn write_grid(&self, cam: &CameraRows) -> ReportResult<()> {
        let pre = &cam.prefix;
        let grid_times = &self.plan.figures.grid_times_s;
        if grid_times.is_empty() {
            return Ok(());
        }
        let times: Vec<f64> = self.picks.iter().map(|p| p.time_s).collect();
        let mut images = Vec::new();
        for (k, &t) in grid_times.iter().enumerate() {
            let p = &self.picks[sightline_job::frames::nearest(&times, t)];
            let (w, h, rgb) = read::read_png_rgb8(self.out(&format!("{pre}view_{}.png", frame_stem(p.ordinal))))?;
            let letter = (b'a' + (k % 26) as u8) as char;
            images.push((format!("({letter}) t = {} s", round_time(p.time_s)), w, h, rgb));
        }
        let tiles: Vec<grid::Tile> = images
            .iter()
            .map(|(label, w, h, rgb)| grid::Tile {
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
        grid::write_image_grid_png(self.out(&format!("{pre}grid.png")), &tiles, columns)
    }

    /// Plane contours of the smoke field (the paper's Fig. 5), one colour range for all.
    fn write_contours(&self, contours: &[Contour]) -> ReportResult<()> {
        // The colour range ends at the 98th percentile: the few plume cells would otherwise
        // leave the smoke layer, which decides visibility, in the lowest band.
        let mut all: Vec<f32> = contours
            .iter()
            .flat_map(|c| c.sample.values.iter().copied())
            .filter(|v| v.is_finite())
            .collect();
        all.sort_by(f32::total_cmp);
        let vmax = all.get((all.len() * 98) / 100).copied().unwrap_or(0.0);
        let axis_names = ["x", "y", "z"];
        for c in contours {
            let s = &c.sample;
            let (axis, coord) = s.plane;
            let title = format!(
                "{} on {} = {coord:.2} m, t = {} s",
                c.label,
                axis_names[axis],
                round_time(c.time_s)
            );
            let x_label = format!("{} (m)", axis_names[s.axes.0]);
            let y_label = format!("{} (m)", axis_names[s.axes.1]);
            let plot = contour::ContourPlot {
                nx: s.nx,
                ny: s.ny,
                values: &s.values,
                value_range: Some((0.0, vmax.max(f32::MIN_POSITIVE))),
                colormap: contour::Colormap::Rainbow,
                levels: Some(12),
                colorbar_label: &c.label,
                x_extent: s.x_extent,
                y_extent: s.y_extent,
                x_label: &x_label,
                y_label: &y_label,
                title: &title,
                size: None,
            };
            contour::write_contour_png(self.out(&format!("contour_t{:04}.png", c.time_s.round() as i64)), &plot)?;
        }
        Ok(())
    }

    /// The stacked arrays' planes of the batch: per stack of `self.stacks`, its planes in frame
    /// order (stacks not yet made are made first).
    fn stack_planes<'b>(&mut self, batch: &'b [FrameResult]) -> ReportResult<Vec<Vec<&'b [f32]>>> {
        let mut per_stack: Vec<Vec<&[f32]>> = vec![Vec::new(); self.stacks.len()];
        if !self.plan.output.arrays {
            return Ok(per_stack);
        }
        let frames = self.picks.len();
        for f in batch {
            let mut planes: Vec<(String, usize, usize, &[f32])> = Vec::new();
            if let Some(cam) = self.cams.get(f.camera) {
                let p = &cam.prefix;
                planes.push((format!("{p}optical_depth.npy"), f.height, f.width, &f.optical_depth));
                planes.push((format!("{p}opacity.npy"), f.height, f.width, &f.opacity));
                if let Some(v) = &f.visibility {
                    planes.push((format!("{p}visibility_distance.npy"), f.height, f.width, &v.distance_m));
                }
            }
            for (layout, m) in self.maps.iter().zip(&f.maps) {
                planes.push((
                    format!("map_{}.npy", layout.slug),
                    layout.grid.ny,
                    layout.grid.nx,
                    &m.optical_depth,
                ));
            }
            for (name, rows, cols, data) in planes {
                let i = match self.stacks.iter().position(|(n, _)| *n == name) {
                    Some(i) => i,
                    None => {
                        let stack = NpyStack::create(self.out(&name), frames, rows, cols)?;
                        self.stacks.push((name, stack));
                        per_stack.push(Vec::new());
                        self.stacks.len() - 1
                    }
                };
                per_stack[i].push(data);
            }
        }
        Ok(per_stack)
    }

    /// Closes the stacks, writes `run.json`, syncs and swaps the staged run into the output
    /// folder, then copies the figures to the gallery.
    fn publish(&mut self, end: &RunEnd, inputs: Vec<crate::manifest::FileEntry>) -> Result<(), SinkError> {
        let mut known = crate::manifest::KnownHashes::new();
        for (name, stack) in std::mem::take(&mut self.stacks) {
            known.insert(name, stack.finish()?);
        }
        let staging = self
            .staging
            .take()
            .ok_or_else(|| folder_err(&self.final_dir, "the run was not begun"))?;
        let warnings = end.warnings();
        let mut manifest = Manifest::new(&self.plan, inputs, end.reports, &warnings, staging.path(), &known)?;
        manifest.merged_from = self.merged_from.clone();
        let json = serde_json::to_value(&manifest).map_err(|e| folder_err(&staging.path().join("run.json"), e))?;
        table::write_json(staging.path().join("run.json"), &json)?;
        staging
            .publish()
            .map_err(|e| folder_err(&self.final_dir, format!("publishing the run: {e}")))?;
        self.publish_gallery()
    }

    /// Copies the figures of the published run into the plan's gallery folder, atomically
    /// each: the clear scene, grid, plots, contours, and the maps of the last frame.
    fn publish_gallery(&self) -> Result<(), SinkError> {
        let Some(dir) = &self.plan.figures.gallery_dir else {
            return Ok(());
        };
        let last_map = format!("_{}.png", frame_stem(self.picks.len().saturating_sub(1)));
        std::fs::create_dir_all(dir).map_err(|e| folder_err(dir, e))?;
        let entries = std::fs::read_dir(&self.final_dir).map_err(|e| folder_err(&self.final_dir, e))?;
        let mut names: Vec<String> = entries
            .filter_map(|e| e.ok())
            .filter_map(|e| e.file_name().into_string().ok())
            .collect();
        names.sort();
        const FIGURES: [&str; 6] = [
            "clear.png",
            "grid.png",
            "lambda.png",
            "lambda.svg",
            "opacity_series.png",
            "opacity_series.svg",
        ];
        for name in names {
            let figure = FIGURES.contains(&name.as_str())
                || (name.starts_with("contour_") && name.ends_with(".png"))
                || (name.starts_with("map_") && name.ends_with(&last_map));
            if figure {
                let from = self.final_dir.join(&name);
                let bytes = std::fs::read(&from).map_err(|e| folder_err(&from, e))?;
                atomic::atomic_write(dir.join(&name), |w| w.write_all(&bytes))?;
            }
        }
        Ok(())
    }
}

impl TableCache for FolderSink {
    /// The camera's `ray_table.bin` of the run already in the output folder.
    fn open(&self, camera: usize) -> Option<(Box<dyn std::io::Read>, u64)> {
        let prefix = self.cams.get(camera)?.prefix.clone();
        let f = std::fs::File::open(self.final_dir.join(format!("{prefix}ray_table.bin"))).ok()?;
        let len = f.metadata().ok()?.len();
        Some((Box::new(std::io::BufReader::with_capacity(1 << 20, f)), len))
    }

    /// The `frames_cache.bin` of the run already in the output folder.
    fn frames(&self) -> Option<Box<dyn sightline_job::frames_cache::ReadAt>> {
        let f = FileAt::open(&self.final_dir.join(FRAMES_CACHE)).ok()?;
        Some(Box::new(f))
    }

    /// The `lines_cache.bin` of the run already in the output folder.
    fn lines(&self) -> Option<(Box<dyn std::io::Read>, u64)> {
        let f = std::fs::File::open(self.final_dir.join(LINES_CACHE)).ok()?;
        let len = f.metadata().ok()?.len();
        Some((Box::new(std::io::BufReader::with_capacity(1 << 20, f)), len))
    }
}

impl FolderSink {
    /// The frames cache: the reused one goes on into the new run (hard-linked, else copied);
    /// a new one is started in the staging folder, its records written as the frames come.
    fn begin_frames_cache(&mut self, start: &sightline_job::FramesCacheStart) -> Result<(), SinkError> {
        let staged = self.out(FRAMES_CACHE);
        if let Some(header) = start.to_save {
            let file = std::fs::File::create(&staged).map_err(|e| folder_err(&staged, e))?;
            let w = std::io::BufWriter::with_capacity(1 << 20, file);
            self.frames_cache = Some(FramesWriter::new(w, header).map_err(|e| folder_err(&staged, e))?);
        } else if start.reused {
            // A cache that cannot be taken over (gone since it was read) is only not kept: the
            // next run writes it again.
            let old = self.final_dir.join(FRAMES_CACHE);
            if std::fs::hard_link(&old, &staged).is_err() && std::fs::copy(&old, &staged).is_err() {
                let _ = std::fs::remove_file(&staged);
            }
        }
        Ok(())
    }

    /// The lines cache: freshly traced lines are saved in the staging folder; the reused file
    /// goes on into the new run (hard-linked, else copied; one that cannot be taken over is
    /// only not kept, and the next run traces and saves the lines again).
    fn begin_lines_cache(&self, start: &sightline_job::LinesCacheStart) -> Result<(), SinkError> {
        let staged = self.out(LINES_CACHE);
        if let Some(saved) = &start.to_save {
            atomic::atomic_write(&staged, |f| saved.write_to(f))?;
        } else if start.reused {
            let old = self.final_dir.join(LINES_CACHE);
            if std::fs::hard_link(&old, &staged).is_err() && std::fs::copy(&old, &staged).is_err() {
                let _ = std::fs::remove_file(&staged);
            }
        }
        Ok(())
    }

    /// Closes the frames cache being written; one that did not receive every frame is removed.
    fn finish_frames_cache(&mut self) -> Result<(), SinkError> {
        let Some(w) = self.frames_cache.take() else {
            return Ok(());
        };
        let staged = self.out(FRAMES_CACHE);
        let complete = w.is_complete();
        w.finish().map_err(|e| folder_err(&staged, e))?;
        if !complete {
            std::fs::remove_file(&staged).map_err(|e| folder_err(&staged, e))?;
        }
        Ok(())
    }
}

impl FolderSink {
    /// Camera `c`'s files known before the frames: its ray table, clear scene, hit arrays.
    fn begin_camera(&self, c: usize, cs: &CameraStart) -> Result<(), SinkError> {
        let p = self.cams[c].prefix.clone();
        if !p.is_empty() {
            let dir = self.out(&p);
            std::fs::create_dir_all(&dir).map_err(|e| folder_err(&dir, e))?;
        }
        let camera = &self.plan.cameras[c].camera;
        let (w, h) = (camera.width(), camera.height());
        let table = self.out(&format!("{p}ray_table.bin"));
        let take_over = |old: &Path| -> Result<(), SinkError> {
            if std::fs::hard_link(old, &table).is_err() {
                std::fs::copy(old, &table).map_err(|e| folder_err(old, e))?;
            }
            Ok(())
        };
        if let Some(saved) = &cs.table_to_save {
            atomic::atomic_write(&table, |f| saved.write_to(f))?;
        } else if let Some(file) = &cs.table_file {
            take_over(file)?;
        } else if cs.table_reused {
            // The table came from this folder's cache: it goes on into the new run.
            take_over(&self.final_dir.join(format!("{p}ray_table.bin")))?;
        }
        image::write_png_rgb8(self.out(&format!("{p}clear.png")), w as u32, h as u32, cs.clear)?;
        if self.plan.output.arrays {
            // Where each line of sight ends (m) and what it ends at: 0 wall, 1 obstruction, 2 opening.
            let class: Vec<f32> = cs.hit_class.iter().map(|&c| f32::from(c)).collect();
            npy::write_npy_f32(self.out(&format!("{p}hit_distance_m.npy")), h, w, &cs.hit_distance_m)?;
            npy::write_npy_f32(self.out(&format!("{p}hit_class.npy")), h, w, &class)?;
        }
        Ok(())
    }

    /// Camera `c`'s figures at the end.
    fn camera_figures(&self, c: usize, end: &RunEnd) -> ReportResult<()> {
        let cam = &self.cams[c];
        let report = &end.reports[c];
        let (animation, others) = rayon::join(
            || self.write_animation(c),
            || -> ReportResult<()> {
                self.write_series_plots(cam, report)?;
                self.write_grid(cam)
            },
        );
        animation?;
        others
    }

    /// Camera `c`'s `report.html` (after every figure it may link) and `summary.json`.
    fn camera_pages(
        &self,
        c: usize,
        end: &RunEnd,
        warnings: &[String],
        inputs: &[crate::manifest::FileEntry],
    ) -> ReportResult<()> {
        let cam = &self.cams[c];
        let report = &end.reports[c];
        let p = &cam.prefix;
        // The camera-free rows go with the page at the top of the folder.
        let (maps, map_rows, beams): (&[MapLayout], &[Vec<String>], &[Vec<String>]) = if p.is_empty() {
            (&self.maps, &self.map_rows, &self.beam_rows)
        } else {
            (&[], &[], &[])
        };
        crate::html::write_report_html(
            self.out(&format!("{p}report.html")),
            &crate::html::HtmlReport {
                plan: &self.plan,
                inputs,
                report,
                warnings,
                frames: &cam.rows,
                targets: &cam.target_rows,
                maps,
                map_rows,
                beams,
                dir: &self.out(p),
            },
        )?;
        let summary_path = self.out(&format!("{p}summary.json"));
        let summary = serde_json::to_value(report).map_err(|e| crate::error::ReportError::Write {
            path: summary_path.clone(),
            what: "serialising the summary",
            source: std::io::Error::other(e),
        })?;
        table::write_json(summary_path, &summary)
    }
}

impl Sink for FolderSink {
    fn begin(&mut self, start: &RunStart) -> Result<(), SinkError> {
        self.check_out_dir()?;
        self.staging = Some(Staging::create(&self.final_dir).map_err(|e| folder_err(&self.final_dir, e))?);
        self.picks = start.frames.to_vec();
        self.maps = start.maps.clone();
        if self.plan.output.images {
            self.map_painters = (0..self.maps.len())
                .map(|k| self.map_painter(k, &map_legend(&self.maps[k])))
                .collect::<ReportResult<_>>()?;
        }
        self.inputs = start.inputs.clone();
        for (c, cs) in start.cameras.iter().enumerate() {
            self.begin_camera(c, cs)?;
        }
        self.begin_lines_cache(&start.lines_cache)?;
        self.begin_frames_cache(&start.frames_cache)
    }

    fn frame_alphas(&mut self, batch: &[sightline_job::FrameAlpha]) -> Result<(), SinkError> {
        let staged = self.out(FRAMES_CACHE);
        let Some(w) = &mut self.frames_cache else {
            return Ok(());
        };
        for f in batch {
            match w.push(f.ordinal, &f.alpha, f.negative) {
                Ok(()) => {}
                // Frames the cache cannot hold (α not finite, say): the run goes on without it.
                Err(e) if e.kind() == std::io::ErrorKind::InvalidInput => {
                    self.frames_cache = None;
                    std::fs::remove_file(&staged).map_err(|e| folder_err(&staged, e))?;
                    return Ok(());
                }
                Err(e) => return Err(folder_err(&staged, e)),
            }
        }
        Ok(())
    }

    fn frames(&mut self, batch: &[FrameResult]) -> Result<(), SinkError> {
        // The frames' pictures and each stack's planes (hashed as they go) are written side by
        // side; each stack still takes its planes in order.
        let planes = self.stack_planes(batch)?;
        let mut stacks = std::mem::take(&mut self.stacks);
        let this = &*self;
        let (written, stacked) = rayon::join(
            || batch.par_iter().try_for_each(|f| this.write_frame(f)),
            || {
                stacks
                    .par_iter_mut()
                    .zip(planes)
                    .try_for_each(|((_, stack), planes)| planes.into_iter().try_for_each(|p| stack.push(p)))
            },
        );
        self.stacks = stacks;
        written?;
        stacked?;
        for f in batch {
            self.add_rows(f);
        }
        Ok(())
    }

    fn finish(&mut self, end: &RunEnd) -> Result<(), SinkError> {
        if end.reports.len() != self.cams.len() {
            return Err(folder_err(
                &self.final_dir,
                format!(
                    "{} camera report(s) for {} camera(s)",
                    end.reports.len(),
                    self.cams.len()
                ),
            ));
        }
        self.finish_frames_cache()?;
        self.write_tables()?;
        self.write_time_of_loss(end)?;
        let warnings = end.warnings();
        // The animations (and ffmpeg's MP4s) run beside the other figures; the pages come after
        // all of them, as they link only the figures that are there.
        let (cameras, contours) = rayon::join(
            || {
                (0..self.cams.len())
                    .into_par_iter()
                    .try_for_each(|c| self.camera_figures(c, end))
            },
            || self.write_contours(end.contours),
        );
        cameras?;
        contours?;
        let saved = crate::manifest::HashCache::load(&self.final_dir);
        let (inputs, cache) = crate::manifest::input_entries_cached(&self.plan, &self.inputs, &saved)
            .map_err(|e| folder_err(&self.plan.data.path, format!("hashing the input files: {e}")))?;
        let staged = self.out("");
        cache
            .save(&staged)
            .map_err(|e| folder_err(&staged.join(crate::manifest::HASH_CACHE), e))?;
        for c in 0..self.cams.len() {
            self.camera_pages(c, end, &warnings, &inputs)?;
        }
        self.publish(end, inputs)
    }
}

const MAP_NO_DATA: [f32; 3] = [1.0, 1.0, 1.0];
const MAP_BLOCKED: [f32; 3] = [0.25, 0.25, 0.25];
const MAP_LOST: [f32; 3] = [0.75, 0.05, 0.05];
const MAP_SEEN: [f32; 3] = [0.05, 0.55, 0.05];

/// A floor map's colours at one frame: green where a target is seen (lighter as τ approaches
/// C), red where none is, grey where surfaces block every target, white where no one can stand.
fn map_colours(layout: &MapLayout, m: &MapFrame) -> Vec<[f32; 3]> {
    let c = layout.visibility_factor;
    m.optical_depth
        .iter()
        .zip(&m.sees)
        .map(|(&v, &sees)| match v {
            v if v.is_nan() => MAP_NO_DATA,
            v if v.is_infinite() => MAP_BLOCKED,
            v if sees => {
                let f = (f64::from(v) / c).clamp(0.0, 1.0) as f32;
                [0.05 + 0.5 * f, 0.55 + 0.3 * f, 0.05 + 0.3 * f]
            }
            _ => MAP_LOST,
        })
        .collect()
}

fn map_legend(layout: &MapLayout) -> Vec<mapfig::LegendEntry> {
    vec![
        (MAP_SEEN, "sees a target (τ < C·cos angle)".into()),
        (
            [0.55, 0.85, 0.35],
            format!("seen, τ near C = {}", layout.visibility_factor),
        ),
        (MAP_LOST, "lost in smoke".into()),
        (MAP_BLOCKED, "a surface blocks every target".into()),
        (MAP_NO_DATA, "no one can stand here".into()),
    ]
}

/// A time-of-loss map's colours and legend: dark red lost at the first frame, through orange
/// to pale yellow lost at the last; green never lost; grey blocked; white no data.
fn loss_colours(loss: &[f32], times: &[f64]) -> (Vec<[f32; 3]>, Vec<mapfig::LegendEntry>) {
    let (lo, hi) = times
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| (a.min(t), b.max(t)));
    let span = if hi > lo { hi - lo } else { 1.0 };
    let ramp = |t: f64| {
        let f = ((t - lo) / span).clamp(0.0, 1.0) as f32;
        [0.45 + 0.55 * f, 0.02 + 0.9 * f, 0.02 + 0.5 * f * f]
    };
    let colours = loss
        .iter()
        .map(|&v| match v {
            v if v.is_nan() => MAP_SEEN,
            v if v == sightline_analysis::maps::LOSS_NO_DATA => MAP_NO_DATA,
            v if v == sightline_analysis::maps::LOSS_BLOCKED => MAP_BLOCKED,
            v => ramp(f64::from(v)),
        })
        .collect();
    let mut legend: Vec<mapfig::LegendEntry> = (0..5)
        .map(|k| {
            let t = lo + span * f64::from(k) / 4.0;
            (ramp(t), format!("lost from {} s", round_time(t)))
        })
        .collect();
    legend.push((MAP_SEEN, "never lost".into()));
    legend.push((MAP_BLOCKED, "always blocked".into()));
    legend.push((MAP_NO_DATA, "no one can stand here".into()));
    (colours, legend)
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

/// An absolute path with `.` and `..` resolved, following symbolic links of the part that
/// exists (so two spellings of one folder compare equal even before it is created).
pub fn normalize(p: &Path) -> PathBuf {
    let abs = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(p)
    };
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            std::path::Component::ParentDir => {
                out.pop();
            }
            std::path::Component::CurDir => {}
            other => out.push(other),
        }
    }
    // Resolve links on the longest existing ancestor.
    let mut head = out.clone();
    let mut tail = Vec::new();
    while !head.exists() {
        match head.file_name() {
            Some(n) => tail.push(n.to_os_string()),
            None => break,
        }
        head.pop();
    }
    let mut res = std::fs::canonicalize(&head).unwrap_or(head);
    for n in tail.into_iter().rev() {
        res.push(n);
    }
    res
}
