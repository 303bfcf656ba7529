//! The job: a plan and an opened case, with the ray tables built once, yielding one
//! [`FrameResult`] per requested frame and camera, in memory.
//!
//! Invariants: tables are built once per geometry state (FDS `HIDE_OBST`/`SHOW_OBST` give more
//! than one) and camera, and kept; a camera change rebuilds only the camera tables, never the
//! maps'. A frame is read once for all cameras. Each frame is independent and each ray sums in a
//! fixed order, so results do not depend on the thread count, nor on how the work is split into
//! parts ([`Job::run_part`]: the units of work are (frame, camera) pairs, frame-major; a frame's
//! camera-free results belong to its first unit). Only the frames in flight are in memory (a
//! batch of about two per thread). The job reads the case and writes nothing: results go to a
//! [`Sink`].
use crate::cache::{read_table, table_key, Cached, Expected, SavedTable, TableCache};
use crate::error::JobError;
use crate::frames::{nearest, select_frames, FramePick};
use crate::frames_cache::{FramesHeader, Opened, SavedFrames};
use crate::lines_cache::SavedLines;
use crate::plan::Plan;
use crate::report::RunReport;
use crate::result::{FrameImages, FrameResult};
use crate::sink::{
    CameraStart, Contour, FrameAlpha, FramesCacheStart, LinesCacheStart, Losses, MapLayout, RunEnd, RunStart, Sink,
};
use rayon::prelude::*;
use sightline_analysis::maps::{slug, Looked, MapGrid, MapView, RouteView, LOSS_BLOCKED, LOSS_NO_DATA, MAX_MAP_POINTS};
use sightline_analysis::plane::{plane_cells, sample_plane, PlaneCells};
use sightline_analysis::{BeamView, ImageStats, LineOfSight, LossClock, TargetResult};
use sightline_field::{Domain, Location, SmokeFrame};
use sightline_input::{Case, FrameReader, SourceInfo};
use sightline_render::camera::Camera;
use sightline_render::compose::{clear_scene, composite, pixels_seeing, smoke_mask, ClearScene, Palette, Rgb};
use sightline_render::direct::camera_optical_depth;
use sightline_render::optics::opacity;
use sightline_render::table::{RayTable, TableError};
use sightline_render::traverse::{Method, Prepared, TraceError, Tracer};
use sightline_render::Hit;
use std::sync::atomic::{AtomicUsize, Ordering};

mod batch;
mod observers;

/// What the camera sees of one geometry state.
#[derive(Debug, Clone)]
pub struct CameraView {
    /// The camera's ray table; `None` when it would not fit the memory budget and every frame
    /// is traced without one.
    pub table: Option<RayTable>,
    /// Node data only: the same rays as a cell table in traversal order (for distances).
    pub distance_table: Option<RayTable>,
    /// Where each pixel's line of sight ends.
    pub hits: Vec<Hit>,
    /// The clear scene.
    pub clear: ClearScene,
    /// Per target of the plan, the pixels that see it.
    pub target_pixels: Vec<Vec<usize>>,
}

/// One geometry state: which solids are removed, the domain then, and its views.
struct GeometryState {
    /// Surfaces of the solids removed (sorted).
    removed: Vec<u32>,
    /// The traversal's structures for this state's domain, kept for camera changes; built only
    /// when something traces (a camera table not reused, maps, routes, beams, contours, a camera
    /// change, a view), as their setup is a large part of a rerun whose tables are reused.
    prepared: std::sync::OnceLock<Prepared>,
    /// The domain with those solids removed; `None`: the case's own domain.
    changed: Option<Domain>,
    /// Per camera of the plan.
    cameras: Vec<CameraView>,
    maps: Vec<MapView>,
    routes: Vec<RouteView>,
    /// `None` when the plan has no beams.
    beams: Option<BeamView>,
}

/// A plan running on a case.
pub struct Job {
    plan: Plan,
    case: Case,
    source: usize,
    picks: Vec<FramePick>,
    states: Vec<GeometryState>,
    pick_state: Vec<usize>,
    palette: Palette,
    warnings: Vec<String>,
    /// Per camera: whether its table came from the cache.
    table_reused: Vec<bool>,
    /// Negative values read and clamped to 0 (densities, mass fractions, extinction).
    clamped: AtomicUsize,
    /// The frames cache read, verified (frames then come from it, not the source).
    frames_saved: Option<SavedFrames>,
    /// The header a cache of this run's frames would have, when one may be written (the key
    /// could be made, the source is worth caching, the cache fits the budget).
    frames_header: Option<FramesHeader>,
    /// Frames of a verified cache that failed their check when read again (then read from the
    /// source): (frame, why).
    frames_failed: std::sync::Mutex<Vec<(usize, String)>>,
    /// The key of the first state's lines of sight of the maps and routes, when they are kept
    /// for later runs ([`crate::lines_cache`]).
    lines_key: Option<[u8; 32]>,
    /// Whether those lines came from the lines cache.
    lines_reused: bool,
    /// The cells of the contour plane's pixels in the first state, when they are kept with
    /// those lines (cell data, exact traversal, contour figures asked for).
    contour_cells: Option<PlaneCells>,
    /// The first state's domain digest, the cache keys' part (`None` when the plan does not
    /// reuse tables).
    domain_digest: Option<crate::cache::DomainDigest>,
}

impl std::fmt::Debug for Job {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Job")
            .field("case", &self.case)
            .field("frames", &self.picks.len())
            .field("geometry_states", &self.states.len())
            .finish()
    }
}

impl Job {
    /// Checks the plan against the case, picks the source and frames and builds every ray
    /// table (or takes the camera's from `cache` when its key matches). An impossible camera is
    /// an error here, before any result exists.
    pub fn new(plan: Plan, mut case: Case, cache: Option<&dyn TableCache>) -> Result<Job, JobError> {
        let now = std::time::SystemTime::now();
        plan.check()?;
        let origin = plan.origin.as_deref();
        let reader = crate::case::select_source(&plan.data, origin, &case)?;
        let source = case
            .sources
            .iter()
            .position(|s| std::ptr::addr_eq(s.as_ref(), reader))
            .unwrap_or(0);
        let info = reader.info().clone();
        // A source with its own domain (an FDS 2-D slice's slab) is traced in it.
        let own_domain = crate::case::own_domain(&plan, reader)?;
        let mut frame_notes = Vec::new();
        let picks = select_frames(&plan, &info.times, &mut frame_notes)?;
        if info.location == Location::Node && matches!(case.domain, Domain::Polyhedral(_)) {
            return Err(TableError::NodesOnPolyhedral.into());
        }
        let mut warnings = std::mem::take(&mut case.warnings);
        if let Some(d) = own_domain {
            case.domain = d;
        }
        warnings.append(&mut frame_notes);
        let mut palette = plan.look.palette.clone();
        (palette.per_surface, palette.per_vent) = surface_colours(&plan, &case.domain)?;

        // Geometry states: which solids are removed at each frame's time. Almost always one.
        let mut removed_sets: Vec<Vec<u32>> = Vec::new();
        let mut pick_state = Vec::with_capacity(picks.len());
        // Only rectilinear meshes can drop a solid; a polyhedral mesh keeps its geometry.
        let polyhedral = matches!(case.domain, Domain::Polyhedral(_));
        if polyhedral && !case.solid_events.is_empty() {
            warnings.push(format!(
                "{} obstruction event(s) ignored: solids of a polyhedral mesh cannot appear or disappear",
                case.solid_events.len()
            ));
        }
        for p in &picks {
            let removed = if polyhedral {
                Vec::new()
            } else {
                case.removed_solids_at(p.time_s)
            };
            let i = removed_sets.iter().position(|s| *s == removed).unwrap_or_else(|| {
                removed_sets.push(removed);
                removed_sets.len() - 1
            });
            pick_state.push(i);
        }
        let mut states = Vec::with_capacity(removed_sets.len());
        let mut table_reused = vec![false; plan.cameras.len()];
        // The first state's lines of sight of the maps and routes: their key (when kept for
        // later runs) and whether they came from the lines cache.
        let (mut first_lines_key, mut lines_reused) = (None, false);
        let mut contour_cells = None;
        let mut first_digest = None;
        let mut budget = TableBudget {
            table_bytes: memory_budget(&plan).saturating_sub(case_bytes(&case.domain, info.location)),
            notes: Vec::new(),
        };
        for (i, removed) in removed_sets.iter().enumerate() {
            let changed = match &case.domain {
                Domain::Rectilinear(mm) if !removed.is_empty() => Some(Domain::Rectilinear(mm.without_solids(removed))),
                _ => None,
            };
            let domain = changed.as_ref().unwrap_or(&case.domain);
            // Only the first state's camera tables (and lines) are cached, under keys made
            // from its domain's digest.
            if i == 0 && plan.output.reuse_table {
                first_digest = Some(crate::cache::domain_digest(domain));
            }
            let mut cached_views = Vec::with_capacity(plan.cameras.len());
            for c in 0..plan.cameras.len() {
                let cached = match (cache, &first_digest) {
                    (Some(cache), Some(digest)) if i == 0 => {
                        cached_table(&plan, c, cache, domain, digest, info.location)
                    }
                    _ => Cached::Stale,
                };
                cached_views.push(match cached {
                    Cached::Valid(table, hits) => Some((table, hits)),
                    Cached::Stale => None,
                    Cached::Damaged(why) => {
                        warnings.push(format!(
                            "the saved ray table{} is damaged ({why}); rebuilt and rewritten",
                            camera_label(&plan, c)
                        ));
                        None
                    }
                });
            }
            let groups = observers::observer_groups(&plan, domain)?;
            let sets = observers::line_sets(&groups);
            // Only the first state's lines (and contour plane cells) are cached.
            let plane = if i == 0 {
                kept_contour_plane(&plan, domain, info.location)
            } else {
                None
            };
            let (saved_lines, saved_plane) = if i == 0 {
                first_lines_key = first_digest
                    .as_ref()
                    .and_then(|digest| observers::key_of(&plan, &sets, plane, info.location, domain, digest));
                let saved = match (cache, &first_lines_key) {
                    (Some(cache), Some(key)) => {
                        observers::cached_lines(cache, key, &sets, plane, domain, info.location, &mut warnings)
                    }
                    _ => None,
                };
                lines_reused = saved.is_some();
                saved.map_or((None, None), |(lines, plane)| (Some(lines), plane))
            } else {
                (None, None)
            };
            // The traversal is set up only when this state traces now.
            let traces = cached_views.iter().any(Option::is_none)
                || info.location == Location::Node
                || (!sets.is_empty() && saved_lines.is_none())
                || (plane.is_some() && saved_plane.is_none())
                || !plan.beams.is_empty();
            drop(sets);
            let prepared = std::sync::OnceLock::new();
            if traces {
                let _ = prepared.set(Prepared::new(domain, plan.method).map_err(|e| camera_error(&plan, 0, e))?);
            }
            let tracer = prepared.get().map(|p| tracer_of(domain, p)).transpose()?;
            let mut cameras = Vec::with_capacity(plan.cameras.len());
            for (c, (reused, cached)) in table_reused.iter_mut().zip(cached_views).enumerate() {
                *reused |= cached.is_some();
                let camera = camera_view(
                    &plan,
                    c,
                    domain,
                    tracer.as_ref(),
                    info.location,
                    &palette,
                    cached,
                    &mut budget,
                )?;
                let kept = camera.table.as_ref().map_or(0, |t| t.size_bytes() as u64);
                budget.table_bytes = budget.table_bytes.saturating_sub(kept);
                cameras.push(camera);
            }
            let lines = match (saved_lines, &tracer) {
                (Some(saved), _) => observers::saved_lines(&groups, saved),
                (None, Some(tracer)) => observers::cast_lines(tracer, info.location, &groups)?,
                // No lines to cast (`traces` covers every other case).
                (None, None) => groups.iter().map(|_| Vec::new()).collect(),
            };
            let (maps, routes) = observers::views(groups, lines);
            if let Some((axis, coord)) = plane {
                contour_cells = match (saved_plane, &tracer) {
                    (Some(saved), _) => Some(saved),
                    (None, Some(tracer)) => Some(plane_cells(tracer, axis, coord)),
                    (None, None) => None,
                };
            }
            let beams = match &tracer {
                Some(tracer) if !plan.beams.is_empty() => Some(
                    BeamView::prepare(tracer, info.location, &plan.beams).map_err(|(i, e)| match e {
                        sightline_analysis::beams::BeamError::Table(t) => JobError::Table(t),
                        other => plan.bad(plan.beam_key(i), other.to_string()),
                    })?,
                ),
                _ => None,
            };
            drop(tracer);
            states.push(GeometryState {
                removed: removed.clone(),
                prepared,
                changed,
                cameras,
                maps,
                routes,
                beams,
            });
        }
        warnings.append(&mut budget.notes);
        let (frames_saved, frames_header) = frames_cache(
            &plan,
            &case,
            &info,
            &picks,
            cache,
            budget.table_bytes,
            now,
            &mut warnings,
        );
        warnings.extend(optics_notes(&plan, &info));
        warnings.extend(figure_notes(&plan, &picks));
        if states.len() > 1 {
            warnings.push(format!(
                "obstructions change during the run: {} geometry states, one ray table each",
                states.len()
            ));
        }
        for (c, view) in states[0].cameras.iter().enumerate() {
            for (t, px) in plan.targets.iter().zip(&view.target_pixels) {
                if px.is_empty() {
                    warnings.push(format!(
                        "target '{}' is not seen by any pixel{} (hidden or outside the view)",
                        t.rect.name,
                        camera_label(&plan, c)
                    ));
                }
            }
        }
        Ok(Job {
            plan,
            case,
            source,
            picks,
            states,
            pick_state,
            palette,
            warnings,
            table_reused,
            clamped: AtomicUsize::new(0),
            frames_saved,
            frames_header,
            frames_failed: Default::default(),
            lines_key: first_lines_key,
            lines_reused,
            contour_cells,
            domain_digest: first_digest,
        })
    }

    /// Whether the frames come from a verified frames cache (`frames_cache.bin`).
    pub fn frames_reused(&self) -> bool {
        self.frames_saved.is_some()
    }

    /// The warnings of the run so far: the setup's, then frames of a reused cache that failed
    /// their check when read (read from the source instead).
    fn run_warnings(&self) -> Vec<String> {
        let mut w = self.warnings.clone();
        let failed = self.frames_failed.lock().map(|f| f.clone()).unwrap_or_default();
        if let Some((k, why)) = failed.iter().min_by_key(|(k, _)| *k) {
            w.push(format!(
                "the saved frames cache changed during the run ({} frame(s), first frame {k}: {why}); those frames were read from the source, and the next run rebuilds it",
                failed.len()
            ));
        }
        w
    }

    /// The input files the run reads: the case file (when the case is a file) and the smoke
    /// source's files, sorted, without repeats.
    pub fn input_files(&self) -> Vec<std::path::PathBuf> {
        let mut files = self.source().files.clone();
        if self.plan.data.path.is_file() {
            files.push(self.plan.data.path.clone());
        }
        files.sort();
        files.dedup();
        files
    }

    /// The plan.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The case.
    pub fn case(&self) -> &Case {
        &self.case
    }

    /// The smoke source in use.
    pub fn source(&self) -> &SourceInfo {
        self.reader().info()
    }

    fn reader(&self) -> &dyn FrameReader {
        self.case.sources[self.source].as_ref()
    }

    /// The frames the plan selected, in output order.
    pub fn frames(&self) -> &[FramePick] {
        &self.picks
    }

    /// Things the user should know (from the reader and from the job, including how many
    /// negative values the frames read so far held).
    pub fn warnings(&self) -> Vec<String> {
        let mut w = self.run_warnings();
        w.extend(negative_values_warning(self.clamped.load(Ordering::Relaxed)));
        w
    }

    /// The warnings of the job's setup (reader, frame selection, tables), without the count of
    /// negative values read, which depends on the frames read.
    pub fn setup_warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Whether the first camera's table came from the cache.
    pub fn table_reused(&self) -> bool {
        self.table_reused.first().copied().unwrap_or(false)
    }

    /// What the first camera sees of the first geometry state.
    ///
    /// # Panics
    /// When the plan has no camera.
    pub fn camera_view(&self) -> &CameraView {
        &self.states[0].cameras[0]
    }

    /// What camera `c` of the plan sees of the first geometry state, if there is such a camera.
    pub fn camera_view_of(&self, c: usize) -> Option<&CameraView> {
        self.states[0].cameras.get(c)
    }

    /// The units of work of a run: one per (frame, camera) pair, or one per frame when the plan
    /// has no camera. Unit `u` is frame `u / per_frame`, camera `u % per_frame`, where
    /// `per_frame` is the number of cameras (at least 1).
    pub fn unit_count(&self) -> usize {
        self.picks.len() * self.plan.cameras.len().max(1)
    }

    /// The floor maps of the first geometry state.
    pub fn map_views(&self) -> &[MapView] {
        &self.states[0].maps
    }

    /// The first state's table and hits of camera `c` with their key, to save for a later run
    /// (`None` when the plan does not reuse tables).
    pub fn saved_table(&self, c: usize) -> Option<SavedTable<'_>> {
        if !self.plan.output.reuse_table {
            return None;
        }
        let view = self.states[0].cameras.get(c)?;
        Some(SavedTable {
            key: table_key(
                &self.plan.cameras[c].camera,
                self.plan.method,
                self.source().location,
                self.domain_digest.as_ref()?,
            ),
            table: view.table.as_ref()?,
            hits: &view.hits,
        })
    }

    /// Moves the first observer: rebuilds its camera tables of every geometry state and keeps
    /// the maps and the other cameras. On error the job keeps its old camera.
    pub fn set_camera(&mut self, camera: Camera) -> Result<(), JobError> {
        let mut plan = self.plan.clone();
        match plan.cameras.first_mut() {
            Some(first) => first.camera = camera,
            None => return Err(plan.bad("camera", "the plan has no camera to move")),
        }
        let location = self.source().location;
        let mut budget = TableBudget {
            table_bytes: memory_budget(&plan).saturating_sub(case_bytes(&self.case.domain, location)),
            notes: Vec::new(),
        };
        let mut views = Vec::with_capacity(self.states.len());
        for i in 0..self.states.len() {
            let domain = self.state_domain(i);
            let tracer = tracer_of(domain, self.state_prepared(i)?)?;
            let view = camera_view(
                &plan,
                0,
                domain,
                Some(&tracer),
                location,
                &self.palette,
                None,
                &mut budget,
            )?;
            budget.table_bytes = budget
                .table_bytes
                .saturating_sub(view.table.as_ref().map_or(0, |t| t.size_bytes() as u64));
            views.push(view);
        }
        self.warnings.append(&mut budget.notes);
        for (s, v) in self.states.iter_mut().zip(views) {
            s.cameras[0] = v;
        }
        self.plan = plan;
        self.table_reused[0] = false;
        Ok(())
    }

    /// Reads frame `pick` (interpolating when it blends two) and converts it to α (1/m), with
    /// the number of negative values read and clamped to 0.
    fn alpha(&self, pick: &FramePick) -> Result<(Vec<f32>, usize), JobError> {
        if let Some(saved) = &self.frames_saved {
            match saved.read(pick.ordinal) {
                Ok((alpha, negative)) => {
                    self.clamped.fetch_add(negative, Ordering::Relaxed);
                    return Ok((alpha, negative));
                }
                Err(why) => {
                    if let Ok(mut failed) = self.frames_failed.lock() {
                        failed.push((pick.ordinal, why));
                    }
                }
            }
        }
        let reader = self.reader();
        let files = reader
            .info()
            .files
            .first()
            .map(|p| p.display().to_string())
            .unwrap_or_default();
        let optics_err = |source| JobError::Optics {
            file: files.clone(),
            time_s: pick.time_s,
            source,
        };
        let negative = AtomicUsize::new(0);
        let read = |index: usize| -> Result<SmokeFrame, JobError> {
            let mut frame = reader.read(index)?;
            let clamped = sightline_input::clamp_negative(&mut frame);
            self.clamped.fetch_add(clamped, Ordering::Relaxed);
            negative.fetch_add(clamped, Ordering::Relaxed);
            Ok(frame)
        };
        let frame = read(pick.index)?;
        let mut alpha = self.plan.optics.alpha(&frame).map_err(optics_err)?;
        if let Some((other, w)) = pick.blend {
            let alpha2 = self.plan.optics.alpha(&read(other)?).map_err(optics_err)?;
            for (a, b) in alpha.iter_mut().zip(alpha2) {
                *a = ((1.0 - w) * f64::from(*a) + w * f64::from(b)) as f32;
            }
        }
        Ok((alpha, negative.into_inner()))
    }

    /// Frame `k` of [`Job::frames`], computed, as the first camera sees it, with the frame's
    /// camera-free results (maps).
    pub fn frame(&self, k: usize) -> Result<FrameResult, JobError> {
        self.check_frame(k)?;
        let cameras = 0..self.plan.cameras.len().min(1);
        let mut units = self.compute(k, cameras, true)?;
        Ok(units.swap_remove(0))
    }

    /// Frame `k` as camera `c` of the plan sees it (with the camera-free results only for
    /// camera 0).
    pub fn frame_of(&self, k: usize, c: usize) -> Result<FrameResult, JobError> {
        self.check_frame(k)?;
        if c >= self.plan.cameras.len() {
            return Err(self.plan.bad(
                "camera",
                format!("camera {c} does not exist; the plan has {}", self.plan.cameras.len()),
            ));
        }
        let mut units = self.compute(k, c..c + 1, c == 0)?;
        Ok(units.swap_remove(0))
    }

    fn check_frame(&self, k: usize) -> Result<(), JobError> {
        if k < self.picks.len() {
            return Ok(());
        }
        Err(self.plan.bad(
            "frames",
            format!("frame {k} was not selected; the job has {} frames", self.picks.len()),
        ))
    }

    /// Frame `k`'s extinction coefficients α (1/m, one per sample of the source), as every
    /// result of the job is computed from: read, negative values read as 0, optics (paper
    /// Eq. 7), blended between two frames when interpolating.
    pub fn frame_alpha(&self, k: usize) -> Result<Vec<f32>, JobError> {
        self.check_frame(k)?;
        Ok(self.alpha(&self.picks[k])?.0)
    }

    /// Number of geometry states (sets of solids removed by FDS `HIDE_OBST`/`SHOW_OBST`) among
    /// the selected frames; at least one.
    pub fn geometry_state_count(&self) -> usize {
        self.states.len()
    }

    /// The geometry state of each selected frame.
    pub fn frame_states(&self) -> &[usize] {
        &self.pick_state
    }

    /// Surfaces of the solids removed in geometry state `s` (sorted; empty for the case's own
    /// geometry). Panics if `s` is not below [`Job::geometry_state_count`].
    pub fn removed_solids(&self, s: usize) -> &[u32] {
        &self.states[s].removed
    }

    /// The domain of geometry state `s`. Panics if `s` is not below
    /// [`Job::geometry_state_count`].
    pub fn state_domain(&self, s: usize) -> &Domain {
        self.states[s].changed.as_ref().unwrap_or(&self.case.domain)
    }

    /// A tracer over geometry state `s` with the structures the job prepared for it (the
    /// plan's method). Panics if `s` is not below [`Job::geometry_state_count`].
    pub fn state_tracer(&self, s: usize) -> Result<Tracer<'_>, JobError> {
        tracer_of(self.state_domain(s), self.state_prepared(s)?)
    }

    /// Whether the traversal structures of geometry state `s` are set up: at [`Job::new`] when
    /// something traces there (a camera table not reused, node data, maps, routes, beams), else
    /// on first use ([`Job::state_tracer`], contours, a camera change, a frame traced without a
    /// table). Panics if `s` is not below [`Job::geometry_state_count`].
    pub fn traversal_ready(&self, s: usize) -> bool {
        self.states[s].prepared.get().is_some()
    }

    /// The traversal's structures of geometry state `s`, set up on first use.
    fn state_prepared(&self, s: usize) -> Result<&Prepared, JobError> {
        let state = &self.states[s];
        if let Some(p) = state.prepared.get() {
            return Ok(p);
        }
        let p = Prepared::new(self.state_domain(s), self.plan.method).map_err(|e| camera_error(&self.plan, 0, e))?;
        Ok(state.prepared.get_or_init(|| p))
    }

    /// The frame nearest time `t` (s) of the selected frames.
    pub fn frame_near(&self, t: f64) -> Result<FrameResult, JobError> {
        let times: Vec<f64> = self.picks.iter().map(|p| p.time_s).collect();
        self.frame(nearest(&times, t))
    }

    /// Frame `k` read once and seen by `cameras` (a range of the plan's cameras), in camera
    /// order; `frame_level`: the first result also carries the frame's camera-free results
    /// (maps, the count of negative values). A plan without cameras gives one result with empty
    /// camera fields.
    fn compute(
        &self,
        k: usize,
        cameras: std::ops::Range<usize>,
        frame_level: bool,
    ) -> Result<Vec<FrameResult>, JobError> {
        Ok(self.compute_keeping(k, cameras, frame_level, false)?.0)
    }

    /// [`Job::compute`], also returning the frame's α when `keep` (for the frames cache).
    fn compute_keeping(
        &self,
        k: usize,
        cameras: std::ops::Range<usize>,
        frame_level: bool,
        keep: bool,
    ) -> Result<(Vec<FrameResult>, Option<FrameAlpha>), JobError> {
        let pick = &self.picks[k];
        let state = &self.states[self.pick_state[k]];
        let (alpha, negative) = self.alpha(pick)?;
        let mut out = Vec::with_capacity(cameras.len().max(1));
        if self.plan.cameras.is_empty() {
            out.push(FrameResult::empty(pick.ordinal, pick.time_s));
        }
        for c in cameras {
            out.push(self.camera_frame(pick, state, c, &alpha)?);
        }
        if frame_level {
            let first = &mut out[0];
            first.maps = state
                .maps
                .iter()
                .map(|m| m.frame(&alpha))
                .collect::<Result<Vec<_>, _>>()?;
            first.routes = state
                .routes
                .iter()
                .map(|r| r.observers.frame(&alpha))
                .collect::<Result<Vec<_>, _>>()?;
            first.beams = match &state.beams {
                Some(beams) => beams.frame(&alpha)?,
                None => Vec::new(),
            };
            first.negative_values = negative;
        }
        let kept = keep.then_some(FrameAlpha {
            ordinal: pick.ordinal,
            alpha,
            negative,
        });
        Ok((out, kept))
    }

    /// What camera `c` sees of a frame whose α is `alpha`.
    fn camera_frame(
        &self,
        pick: &FramePick,
        state: &GeometryState,
        c: usize,
        alpha: &[f32],
    ) -> Result<FrameResult, JobError> {
        let view = &state.cameras[c];
        let camera = &self.plan.cameras[c].camera;
        let vf = self.plan.output.visibility_factor;
        // τ per pixel, and where along each line of sight τ reaches C: one pass for cell data,
        // whose rows are in traversal order; for node data the distances come from the cell
        // table of the same rays, fed each cell's mean of its 8 node values.
        let domain = state.changed.as_ref().unwrap_or(&self.case.domain);
        let Some(table) = &view.table else {
            // Over the memory budget: traced for this frame, no distances.
            let tracer = tracer_of(domain, self.state_prepared(self.pick_state[pick.ordinal])?)?;
            let tau = camera_optical_depth(&tracer, camera, self.source().location, alpha)?;
            return Ok(self.finish_frame(pick, view, c, tau, None));
        };
        let (tau, reach) = match (&view.distance_table, domain) {
            (Some(cells), Domain::Rectilinear(mm)) => {
                let tau = table.optical_depth(alpha)?;
                let means = mm.node_to_cell_mean(alpha).ok_or(TableError::FrameSize {
                    found: alpha.len(),
                    expected: mm.node_count(),
                })?;
                (tau, Some(cells.distance_to_optical_depth(&means, vf)?))
            }
            _ if table.is_ordered() => {
                let (tau, reach) = table.optical_depth_and_distance(alpha, vf)?;
                (tau, Some(reach))
            }
            _ => (table.optical_depth(alpha)?, None),
        };
        Ok(self.finish_frame(pick, view, c, tau, reach))
    }

    /// Camera `c`'s results of a frame from its τ per pixel and, where known, the distance per
    /// pixel at which τ reaches C. Camera-free results are left empty.
    fn finish_frame(
        &self,
        pick: &FramePick,
        view: &CameraView,
        c: usize,
        tau: Vec<f64>,
        reach: Option<Vec<Option<f64>>>,
    ) -> FrameResult {
        let camera = &self.plan.cameras[c].camera;
        let op: Vec<f64> = tau.iter().map(|&t| opacity(t)).collect();
        let stats = ImageStats::of(&op, self.plan.output.obscured_threshold);
        let visibility = reach.map(|r| {
            let hit_t: Vec<f64> = view.hits.iter().map(|h| h.t).collect();
            LineOfSight::from_reach(&r, &hit_t)
        });
        let eye = camera.eye();
        let targets = self
            .plan
            .targets
            .iter()
            .zip(&view.target_pixels)
            .map(|(t, px)| {
                let limit = t
                    .facing
                    .tau_limit(t.visibility_factor, sightline_analysis::maps::centre(&t.rect), eye);
                TargetResult::of(px, &tau, limit)
            })
            .collect();
        let images = self.plan.wants_images().then(|| FrameImages {
            view: composite(&view.clear.colour, &op, self.palette.smoke),
            smoke: smoke_mask(&op, self.palette.smoke),
        });
        FrameResult {
            ordinal: pick.ordinal,
            time_s: pick.time_s,
            camera: c,
            width: camera.width(),
            height: camera.height(),
            optical_depth: tau.iter().map(|&t| t as f32).collect(),
            opacity: op.iter().map(|&o| o as f32).collect(),
            stats,
            visibility,
            targets,
            maps: Vec::new(),
            routes: Vec::new(),
            beams: Vec::new(),
            images,
            negative_values: 0,
        }
    }
    /// Plane contours of the smoke field at the plan's figure times (nearest selected frame
    /// each), in the first geometry state.
    pub fn contours(&self) -> Result<Vec<Contour>, JobError> {
        let times: Vec<f64> = self.picks.iter().map(|p| p.time_s).collect();
        let domain = &self.case.domain;
        let (axis, coord) = contour_plane(&self.plan, domain);
        let location = self.source().location;
        // The states' own structures serve when they are exact; otherwise one exact set is made.
        let exact = if matches!(self.plan.method, Method::Exact) || self.plan.figures.contour_times_s.is_empty() {
            None
        } else {
            let prepared: Result<Vec<Prepared>, TraceError> = self
                .states
                .iter()
                .map(|s| Prepared::new(s.changed.as_ref().unwrap_or(domain), Method::Exact))
                .collect();
            Some(prepared.map_err(|e| self.plan.bad("figures.contour_plane", e.to_string()))?)
        };
        let mut out = Vec::new();
        let mut done = Vec::new();
        for &t in &self.plan.figures.contour_times_s {
            let k = nearest(&times, t);
            // Two figure times nearest the same frame make one figure.
            if done.contains(&k) {
                continue;
            }
            done.push(k);
            let p = &self.picks[k];
            let s = self.pick_state[k];
            let frame = self.reader().read(p.index)?;
            let (label, values) = display_field(&frame);
            let expected = domain.sample_count(location).unwrap_or(0);
            if values.len() != expected {
                return Err(TableError::FrameSize {
                    found: values.len(),
                    expected,
                }
                .into());
            }
            let sample = match (&self.contour_cells, s) {
                (Some(cells), 0) => cells.sample(values),
                _ => {
                    let state_domain = self.states[s].changed.as_ref().unwrap_or(domain);
                    let prepared = match &exact {
                        Some(e) => &e[s],
                        None => self.state_prepared(s)?,
                    };
                    let tracer = tracer_of(state_domain, prepared)?;
                    sample_plane(&tracer, location, values, axis, coord)
                        .map_err(|e| self.plan.bad("figures.contour_plane", e.to_string()))?
                }
            };
            out.push(Contour {
                time_s: p.time_s,
                label: label.into(),
                sample,
            });
        }
        Ok(out)
    }

    /// Streams every selected frame into `sink` in output order, in batches of about two per
    /// thread, and closes it with the run's reports. `progress` is told how many frames are
    /// done. Returns the report of each camera of the plan.
    pub fn run(&self, sink: &mut dyn Sink, progress: &dyn Fn(usize)) -> Result<Vec<RunReport>, JobError> {
        self.run_part(sink, progress, 0..self.unit_count())
    }

    /// [`Job::run`] for the units of work `part` only (a range of `0..unit_count()`, see
    /// [`Job::unit_count`]): each frame touched is read once; its camera-free results come with
    /// the frame's first unit, and the contours with unit 0, so the parts of a split run hold
    /// every result exactly once. `progress` is told how many units are done. The reports
    /// cover the frames of the part.
    pub fn run_part(
        &self,
        sink: &mut dyn Sink,
        progress: &dyn Fn(usize),
        part: std::ops::Range<usize>,
    ) -> Result<Vec<RunReport>, JobError> {
        let total = self.unit_count();
        if part.start > part.end || part.end > total {
            return Err(self.plan.bad(
                "shard",
                format!("units {}..{} are not within the run's {total}", part.start, part.end),
            ));
        }
        let first = &self.states[0];
        // The contour plane's cells go into a lines cache this run saves, after the lines.
        let plane_set = match &self.contour_cells {
            Some(cells) if self.lines_key.is_some() && !self.lines_reused => {
                let cells_count = self.state_domain(0).sample_count(Location::Cell).unwrap_or(0);
                Some(observers::plane_set(cells, cells_count)?)
            }
            _ => None,
        };
        let cameras = self
            .plan
            .cameras
            .iter()
            .enumerate()
            .zip(&first.cameras)
            .map(|((c, _), view)| CameraStart {
                clear: &view.clear.colour,
                hit_distance_m: view.hits.iter().map(|h| h.t as f32).collect(),
                hit_class: view.hits.iter().map(|h| h.class.code()).collect(),
                table_to_save: if self.table_reused[c] {
                    None
                } else {
                    self.saved_table(c)
                },
                table_reused: self.table_reused[c],
                table_file: None,
            })
            .collect();
        let start = RunStart {
            plan: &self.plan,
            source: self.source(),
            frames: &self.picks,
            inputs: self.input_files(),
            cameras,
            maps: self
                .plan
                .maps
                .iter()
                .zip(&first.maps)
                .map(|(spec, view)| MapLayout {
                    slug: slug(&spec.name),
                    spec: spec.clone(),
                    grid: view.grid,
                    visibility_factor: spec
                        .targets
                        .iter()
                        .filter_map(|n| self.plan.targets.iter().find(|t| &t.rect.name == n))
                        .map(|t| t.visibility_factor)
                        .fold(0.0, f64::max),
                })
                .collect(),
            frames_cache: FramesCacheStart {
                // Only a whole run saves the cache, and only when it did not come from one.
                to_save: self
                    .frames_header
                    .filter(|_| self.frames_saved.is_none() && part == (0..total)),
                reused: self.frames_saved.is_some(),
            },
            lines_cache: LinesCacheStart {
                to_save: self.lines_key.filter(|_| !self.lines_reused).map(|key| SavedLines {
                    key,
                    sets: observers::state_lines(&first.maps, &first.routes)
                        .into_iter()
                        .chain(plane_set.as_ref().map(|(table, states)| (table, &states[..])))
                        .collect(),
                }),
                reused: self.lines_reused,
            },
        };
        let save_frames = start.frames_cache.to_save.is_some();
        sink.begin(&start).map_err(JobError::Sink)?;
        // The frames the part touches, each with its range of cameras.
        let per = self.plan.cameras.len().max(1);
        let ncam = self.plan.cameras.len();
        let work: Vec<(usize, std::ops::Range<usize>)> = if part.is_empty() {
            Vec::new()
        } else {
            (part.start / per..=(part.end - 1) / per)
                .map(|k| {
                    let lo = part.start.max(k * per) - k * per;
                    let hi = part.end.min((k + 1) * per) - k * per;
                    (k, lo..hi)
                })
                .collect()
        };
        let batch = frame_batch();
        let mut rows: Vec<Vec<(f64, ImageStats)>> = vec![Vec::new(); ncam];
        let (mut done, mut negative) = (0, 0);
        let mut clocks = LossClocks::default();
        // One batch of frames, each table's products for all of them in one pass (see
        // `batch`): the units' results in order, and the frames' α when the sink saves the
        // frames cache.
        let compute = |chunk: &[(usize, std::ops::Range<usize>)]| -> Result<Batch, JobError> {
            let computed = self.compute_batch(chunk, save_frames)?;
            let (results, alphas): (Vec<Vec<FrameResult>>, Vec<Option<FrameAlpha>>) = computed.into_iter().unzip();
            Ok((
                results.into_iter().flatten().collect(),
                alphas.into_iter().flatten().collect(),
            ))
        };
        // Batch k + 1 is computed (in the pool) while batch k is written (on this thread, the
        // sink's own parallel work in the pool too): the sink still receives the batches in
        // order, so outputs do not depend on the overlap nor on the thread count.
        // The contour figures (and the traversal they may set up first) are made in the pool
        // beside the frames; they are only needed at the end.
        let mut contours: Option<Result<Vec<Contour>, JobError>> = None;
        let looped = rayon::in_place_scope(|beside| -> Result<(), JobError> {
            if part.contains(&0) {
                let contours = &mut contours;
                beside.spawn(move |_| *contours = Some(self.contours()));
            }
            let mut chunks = work.chunks(batch);
            let mut ready = chunks.next().map(compute).transpose()?;
            while let Some((results, alphas)) = ready.take() {
                let next = chunks.next();
                let mut computed: Option<Result<Batch, JobError>> = None;
                let written = rayon::in_place_scope(|scope| -> Result<(), JobError> {
                    if let Some(chunk) = next {
                        let (compute, computed) = (&compute, &mut computed);
                        scope.spawn(move |_| *computed = Some(compute(chunk)));
                    }
                    if !alphas.is_empty() {
                        sink.frame_alphas(&alphas).map_err(JobError::Sink)?;
                    }
                    for r in &results {
                        if ncam > 0 {
                            rows[r.camera].push((r.time_s, r.stats));
                        }
                        negative += r.negative_values;
                        clocks.record(r);
                    }
                    sink.frames(&results).map_err(JobError::Sink)?;
                    done += results.len();
                    progress(done);
                    Ok(())
                });
                written?;
                ready = computed.transpose()?;
            }
            Ok(())
        });
        looped?;
        let contours = contours.transpose()?.unwrap_or_default();
        let reports: Vec<RunReport> = (0..ncam)
            .map(|c| {
                let view = &first.cameras[c];
                let mut report = RunReport::new(
                    &self.plan,
                    c,
                    &self.case,
                    self.source(),
                    view.table.as_ref(),
                    &view.hits,
                    &view.clear,
                    self.table_reused[c],
                    &rows[c],
                );
                let beams = first.beams.as_ref().map_or(&[][..], |b| &b.lines[..]);
                report.add_observers(&self.plan, &first.maps, &first.routes, beams, &clocks.finish(c));
                report
            })
            .collect();
        let losses = clocks.finish(0);
        let warnings = self.run_warnings();
        sink.finish(&RunEnd {
            reports: &reports,
            contours: &contours,
            setup_warnings: &warnings,
            negative_values: negative,
            losses: &losses,
        })
        .map_err(JobError::Sink)?;
        Ok(reports)
    }
}

/// The frames cache of a job: the verified cache `cache` offers, if it is this run's, and the
/// header of the one this run may write (`None`: none is kept). Warns when a saved cache is
/// damaged; stays silent when it was saved for other inputs, or the source is raw binary, or
/// the cache would not fit in `budget_left` (bytes of the memory budget left after the tables:
/// the cache is read frame by frame, but a larger one would mostly evict itself from the page
/// cache).
#[allow(clippy::too_many_arguments)]
fn frames_cache(
    plan: &Plan,
    case: &Case,
    info: &SourceInfo,
    picks: &[FramePick],
    cache: Option<&dyn TableCache>,
    budget_left: u64,
    now: std::time::SystemTime,
    warnings: &mut Vec<String>,
) -> (Option<SavedFrames>, Option<FramesHeader>) {
    if !plan.output.cache_frames || !crate::frames_cache::worth_caching(info.kind) {
        return (None, None);
    }
    let Some(samples) = case.domain.sample_count(info.location) else {
        return (None, None);
    };
    let mut inputs = info.files.clone();
    if plan.data.path.is_file() {
        inputs.push(plan.data.path.clone());
    }
    inputs.sort();
    inputs.dedup();
    let Some(key) = crate::frames_cache::frames_key(&inputs, info, picks, &plan.optics, samples, now) else {
        return (None, None);
    };
    let header = FramesHeader {
        key,
        frames: picks.len(),
        samples,
    };
    let saved = match cache.and_then(|c| c.frames()) {
        // Kept in memory when the cache takes at most half of the budget left.
        Some(file) => match crate::frames_cache::open_saved(file, &header, budget_left / 2) {
            Opened::Valid(saved) => Some(saved),
            Opened::Stale => None,
            Opened::Damaged(why) => {
                warnings.push(format!(
                    "the saved frames cache is damaged ({why}); the frames were read from the source and it is rewritten"
                ));
                None
            }
        },
        None => None,
    };
    let fits = header.file_bytes() <= budget_left;
    (saved, fits.then_some(header))
}

/// The contour plane (axis, coordinate in m) whose pixels' cells the job keeps with the lines
/// of sight of the first state: when contour figures are asked for, of cell data, traced
/// exactly. The plane is the plan's, or by default y at the middle of the domain.
fn kept_contour_plane(plan: &Plan, domain: &Domain, location: Location) -> Option<(usize, f64)> {
    if plan.figures.contour_times_s.is_empty() || location != Location::Cell || !matches!(plan.method, Method::Exact) {
        return None;
    }
    Some(contour_plane(plan, domain))
}

/// The plane of the contour figures: the plan's, or y at the middle of the domain.
fn contour_plane(plan: &Plan, domain: &Domain) -> (usize, f64) {
    let (lo, hi) = domain.bounds();
    plan.figures.contour_plane.unwrap_or((1, 0.5 * (lo[1] + hi[1])))
}

/// A batch of computed frames: the results of its units in order, and the α of its frames kept
/// for the frames cache.
type Batch = (Vec<FrameResult>, Vec<FrameAlpha>);

/// The warning for `n` negative values read as 0 (none for 0).
pub fn negative_values_warning(n: usize) -> Option<String> {
    (n > 0).then(|| {
        format!("{n} negative values in the smoke data (densities, mass fractions or extinction) were read as 0")
    })
}

/// ` (camera 'name')` for a named camera of the plan, `""` otherwise: for messages.
fn camera_label(plan: &Plan, c: usize) -> String {
    match plan.cameras.get(c).and_then(|n| n.name.as_deref()) {
        Some(n) => format!(" (camera '{n}')"),
        None => String::new(),
    }
}

/// Times of loss over a run, per camera target, map point and route point, from the frame
/// results in output order (a run's, or a merge's from its shards: the clocks are sized by the
/// first result of each kind).
#[derive(Debug, Default)]
pub struct LossClocks {
    /// Per camera, per target.
    targets: Vec<Vec<LossClock>>,
    maps: Vec<LossClock>,
    routes: Vec<LossClock>,
}

impl LossClocks {
    /// Takes the next frame result (units in output order).
    pub fn record(&mut self, r: &FrameResult) {
        if self.targets.len() <= r.camera {
            self.targets.resize_with(r.camera + 1, Vec::new);
        }
        let targets = &mut self.targets[r.camera];
        if targets.is_empty() {
            *targets = r.targets.iter().map(|_| LossClock::new(1)).collect();
        }
        for (clock, t) in targets.iter_mut().zip(&r.targets) {
            clock.record(r.time_s, &target_point(t));
        }
        // Camera-free results ride on camera 0's units.
        if r.camera != 0 {
            return;
        }
        if self.maps.is_empty() {
            self.maps = r.maps.iter().map(|m| LossClock::new(m.optical_depth.len())).collect();
        }
        if self.routes.is_empty() {
            self.routes = r.routes.iter().map(|m| LossClock::new(m.optical_depth.len())).collect();
        }
        for (clock, m) in self.maps.iter_mut().zip(&r.maps) {
            clock.record(r.time_s, m);
        }
        for (clock, m) in self.routes.iter_mut().zip(&r.routes) {
            clock.record(r.time_s, m);
        }
    }

    /// The times of loss, with camera `camera`'s targets.
    pub fn finish(&self, camera: usize) -> Losses {
        Losses {
            // A target no pixel sees has no time of loss (NaN), not a marker.
            targets: self
                .targets
                .get(camera)
                .map(|t| {
                    t.iter()
                        .map(|c| match c.finish()[0] {
                            t if t == LOSS_NO_DATA || t == LOSS_BLOCKED => f64::NAN,
                            t => f64::from(t),
                        })
                        .collect()
                })
                .unwrap_or_default(),
            maps: self.maps.iter().map(LossClock::finish).collect(),
            routes: self.routes.iter().map(LossClock::earliest).collect(),
        }
    }
}

/// A camera target at one frame as a single observer point: seen while visible; no data when
/// no pixel sees it.
fn target_point(t: &TargetResult) -> sightline_analysis::MapFrame {
    let seen = t.visible == Some(true);
    sightline_analysis::MapFrame {
        optical_depth: vec![if t.pixels == 0 {
            f32::NAN
        } else {
            t.mean_optical_depth as f32
        }],
        sees: vec![seen],
        points: usize::from(t.pixels > 0),
        visible_fraction: if seen { 1.0 } else { 0.0 },
        blocked_fraction: 0.0,
    }
}

/// Figure times that show the same frame, or fall outside the rendered frames (each figure
/// shows the frame nearest its time).
fn figure_notes(plan: &Plan, picks: &[FramePick]) -> Vec<String> {
    let times: Vec<f64> = picks.iter().map(|p| p.time_s).collect();
    let (first, last) = (times[0], times[times.len() - 1]);
    let mut notes = Vec::new();
    for (key, asked, shown) in [
        (
            "figures.grid_times_s",
            &plan.figures.grid_times_s,
            "the panels will be identical",
        ),
        (
            "figures.contour_times_s",
            &plan.figures.contour_times_s,
            "one contour figure shows it",
        ),
    ] {
        let mut by_frame: Vec<(usize, Vec<f64>)> = Vec::new();
        for &t in asked {
            let k = nearest(&times, t);
            match by_frame.iter_mut().find(|(f, _)| *f == k) {
                Some((_, ts)) => ts.push(t),
                None => by_frame.push((k, vec![t])),
            }
        }
        for (k, ts) in by_frame.iter().filter(|(_, ts)| ts.len() > 1) {
            let list: Vec<String> = ts.iter().map(|t| format!("{t} s")).collect();
            notes.push(format!(
                "{key}: {} all show the same frame ({} s); {shown}",
                list.join(", "),
                times[*k]
            ));
        }
        let outside: Vec<String> = asked
            .iter()
            .filter(|&&t| t < first.min(last) - 1e-9 || t > first.max(last) + 1e-9)
            .map(|t| format!("{t} s"))
            .collect();
        if !outside.is_empty() {
            notes.push(format!(
                "{key}: {} outside the rendered frames ({first} s to {last} s); the nearest frame is shown",
                outside.join(", ")
            ));
        }
    }
    notes
}

/// Notes on the optics as applied: α_m not used when the file holds K itself; an α_m outside
/// 1–30 m²/g (measured values for flaming soot are 7–10 m²/g) is likely a unit mistake.
fn optics_notes(plan: &Plan, info: &SourceInfo) -> Vec<String> {
    let am = plan.optics.mass_extinction_m2_per_kg / 1000.0;
    if info.quantity == sightline_field::SmokeQuantity::Extinction {
        return vec![format!(
            "the source holds the extinction coefficient K itself ({}): mass_extinction_m2_per_g is not used",
            info.label
        )];
    }
    if info.quantity == sightline_field::SmokeQuantity::FuelConcentration || (1.0..=30.0).contains(&am) {
        return Vec::new();
    }
    let hint = if am > 30.0 {
        format!(
            "a value in m²/kg typed into the m²/g key? {am} m²/kg is {} m²/g",
            am / 1000.0
        )
    } else {
        "a value in m²/mg or a typo? measured values for soot are 7–10 m²/g (FDS: 8.7)".to_string()
    };
    vec![format!(
        "optics.mass_extinction_m2_per_g = {am} is outside 1–30 m²/g ({hint})"
    )]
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

fn camera_error(plan: &Plan, c: usize, e: TraceError) -> JobError {
    let key = if plan.cameras.is_empty() {
        "trace".to_string()
    } else {
        format!("{}.eye", plan.camera_key(c))
    };
    plan.bad(key, e.to_string())
}

/// The cached table of camera `c`, checked against this camera, method and geometry.
fn cached_table(
    plan: &Plan,
    c: usize,
    cache: &dyn TableCache,
    domain: &Domain,
    digest: &crate::cache::DomainDigest,
    location: Location,
) -> Cached {
    let Some((mut reader, len)) = cache.open(c) else {
        return Cached::Stale;
    };
    let camera = &plan.cameras[c].camera;
    let expected = Expected {
        key: table_key(camera, plan.method, location, digest),
        rays: camera.pixel_count(),
        samples: domain.sample_count(location).unwrap_or(0),
        location,
        surfaces: domain.surfaces().len(),
    };
    read_table(&mut reader, len, &expected)
}

/// Camera `c`'s table (traced after checking the eye, unless `cached`), clear scene and target
/// pixels in `domain`. `tracer` (over `domain`) is needed unless the table is `cached` and of
/// cell data.
#[allow(clippy::too_many_arguments)]
fn camera_view(
    plan: &Plan,
    c: usize,
    domain: &Domain,
    tracer: Option<&Tracer>,
    location: Location,
    palette: &Palette,
    cached: Option<(RayTable, Vec<Hit>)>,
    budget: &mut TableBudget,
) -> Result<CameraView, JobError> {
    let tracer = || {
        tracer.ok_or_else(|| {
            JobError::Table(TableError::Corrupt(
                "the traversal was not prepared for a table to build".into(),
            ))
        })
    };
    let camera = &plan.cameras[c].camera;
    let trace_error = |e: TableError| match e {
        TableError::Trace { source, .. }
            if matches!(source, TraceError::OutsideDomain(_) | TraceError::InsideSolid { .. }) =>
        {
            camera_error(plan, c, source)
        }
        other => other.into(),
    };
    let (table, hits) = match cached {
        // Same camera, geometry and method: the eye was valid when it was built.
        Some((table, hits)) => (Some(table), hits),
        None => {
            let tracer = tracer()?;
            // Validate the eye once: the centre ray must start in gas inside the domain.
            let centre = camera.ray(camera.width() / 2, camera.height() / 2);
            tracer
                .trace(&centre, &mut Vec::new())
                .map_err(|e| camera_error(plan, c, e))?;
            let estimate = table_estimate_bytes(tracer, camera, location);
            if estimate > budget.table_bytes {
                budget.notes.push(format!(
                    "the ray table would need about {:.1} MB, over the {:.1} MB left of the memory budget: every frame is traced without a table (slower; no visibility distances)",
                    estimate as f64 / 1e6,
                    budget.table_bytes as f64 / 1e6
                ));
                (None, hits_only(tracer, camera).map_err(trace_error)?)
            } else {
                let (table, hits) = RayTable::build(tracer, camera, location).map_err(trace_error)?;
                (Some(table), hits)
            }
        }
    };
    let signs: Vec<_> = plan
        .targets
        .iter()
        .filter(|t| t.drawn)
        .map(|t| t.rect.clone())
        .collect();
    let clear = clear_scene(camera, &hits, domain.surfaces(), domain.vents(), palette, &signs);
    let target_pixels = plan
        .targets
        .iter()
        .map(|t| pixels_seeing(camera, &hits, &t.rect))
        .collect();
    // Node data: distances along the rays need rows in traversal order, which the node table
    // (merged per node) does not keep; a cell table of the same rays gives them.
    let distance_table = match (location, domain, &table) {
        (Location::Node, Domain::Rectilinear(_), Some(_)) => {
            Some(RayTable::build(tracer()?, camera, Location::Cell)?.0)
        }
        _ => None,
    };
    Ok(CameraView {
        table,
        distance_table,
        hits,
        clear,
        target_pixels,
    })
}

/// Memory a case holds and the frames in flight need (bytes), as the readers charge it: a
/// rectilinear cell about 16 bytes, a polyhedral one about 200 (its faces and points); per frame
/// in flight (two per thread) a few f32 arrays per sample. What the tables may take is the
/// budget less this.
fn case_bytes(domain: &Domain, location: Location) -> u64 {
    let samples = domain.sample_count(location).unwrap_or(0) as u64;
    let per_cell = match domain {
        Domain::Rectilinear(_) => 16,
        Domain::Polyhedral(_) => 200,
    };
    // Per sample, f32: α of two batches of frames (one computed while the other is written)
    // and the batch's frames interleaved for the products.
    let frames = 2 * frame_batch() as u64 + sightline_render::table::FRAME_BATCH as u64;
    domain.cell_count() as u64 * per_cell + samples * 4 * frames
}

/// Frames computed together in a run: at least the frames one pass over a table serves
/// ([`sightline_render::table::FRAME_BATCH`]), and two per thread.
fn frame_batch() -> usize {
    sightline_render::table::FRAME_BATCH.max(2 * rayon::current_num_threads().max(1))
}

/// What the camera tables may still take of the memory budget, and what was decided.
#[derive(Debug)]
struct TableBudget {
    /// Bytes left for tables.
    table_bytes: u64,
    /// Messages for the user.
    notes: Vec<String>,
}

/// Bytes a camera table would take, from the segments of a sample of at most 1024 rays: each
/// entry is an id and a weight (8 bytes; node rows hold up to 8 entries per segment), each row
/// an offset and a hit (8 + 48 bytes). An estimate, within the spread of the sampled rows.
fn table_estimate_bytes(tracer: &Tracer, camera: &Camera, location: Location) -> u64 {
    let n = camera.pixel_count();
    let step = n.div_ceil(1024).max(1);
    let mut segs = Vec::new();
    let (mut sampled, mut segments) = (0u64, 0u64);
    for p in (0..n).step_by(step) {
        if tracer.trace(&camera.ray_of_pixel(p), &mut segs).is_ok() {
            segments += segs.len() as u64;
        }
        sampled += 1;
    }
    let per_segment = if location == Location::Node { 8 } else { 1 };
    let entries = segments * per_segment * n as u64 / sampled.max(1);
    entries * 8 + n as u64 * (8 + 48)
}

/// Where every pixel's line of sight ends, without keeping its segments.
fn hits_only(tracer: &Tracer, camera: &Camera) -> Result<Vec<Hit>, TableError> {
    (0..camera.pixel_count())
        .into_par_iter()
        .map_init(Vec::new, |segs, p| {
            tracer
                .trace(&camera.ray_of_pixel(p), segs)
                .map_err(|source| TableError::Trace {
                    col: p % camera.width(),
                    row: p / camera.width(),
                    source,
                })
        })
        .collect()
}

/// The memory budget of a run (bytes): the plan's, else half of what this process may use
/// (physical memory, cgroup and address-space limits; `sightline_input::budget::system_budget_bytes`).
pub fn memory_budget(plan: &Plan) -> u64 {
    plan.memory_limit_bytes
        .unwrap_or_else(sightline_input::budget::system_budget_bytes)
}

/// A tracer over `domain` with the structures `prepared` for it.
fn tracer_of<'a>(domain: &'a Domain, prepared: &'a Prepared) -> Result<Tracer<'a>, JobError> {
    Tracer::with(domain, prepared).ok_or_else(|| {
        JobError::Table(TableError::Corrupt(
            "the traversal was prepared for another domain".into(),
        ))
    })
}

/// The targets named, as observers see them (names were checked by [`Plan::check`]).
fn looked<'p>(plan: &'p Plan, names: &[String]) -> Vec<Looked<'p>> {
    names
        .iter()
        .filter_map(|n| plan.targets.iter().find(|t| &t.rect.name == n))
        .map(|t| Looked {
            rect: &t.rect,
            visibility_factor: t.visibility_factor,
            facing: t.facing,
        })
        .collect()
}

/// Per-surface and per-vent colours from the plan, by name (patch, obstruction or vent). A
/// name that matches nothing is an error listing the names that exist.
#[allow(clippy::type_complexity)]
fn surface_colours(plan: &Plan, domain: &Domain) -> Result<(Vec<Option<Rgb>>, Vec<Option<Rgb>>), JobError> {
    let (surfaces, vents) = (domain.surfaces(), domain.vents());
    let mut per_surface = vec![None; surfaces.len()];
    let mut per_vent = vec![None; vents.len()];
    for (name, colour) in &plan.look.surface_colours {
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
            return Err(plan.bad(
                format!("scene.colours.{name}"),
                format!("no surface or vent is named '{name}'; known: {}", known.join(", ")),
            ));
        }
    }
    Ok((per_surface, per_vent))
}
