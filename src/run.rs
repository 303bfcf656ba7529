//! A render job: open the case, build (or reuse) the ray table once for the fixed camera, then
//! stream the selected frames through τ = A·α and write every output.
//!
//! Invariants: only the frames in flight are in memory (a batch of about two per thread); every
//! output is written atomically; outputs are byte-identical whatever the thread count (frames
//! are independent and each ray sums in a fixed order). Nothing is written under the input.
use crate::error::{RunError, SceneError};
use crate::frames::{select_frames, FramePick};
use crate::scene::{Animation, Plan, SourceChoice};
use crate::{figures, key, output, tables};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use sightline_analysis::{peak_and_dip, ImageStats};
use sightline_field::{Domain, Location, SmokeFrame};
use sightline_input::{Case, FrameReader, SourceKind};
use sightline_render::compose::{clear_scene, composite, pixels_seeing, smoke_mask, ClearScene, Palette};
use sightline_render::optics::opacity;
use sightline_render::table::RayTable;
use sightline_render::traverse::{TraceError, Tracer};
use sightline_render::Hit;
use sightline_report as report;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// What a finished run did.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// The output folder.
    pub out_dir: PathBuf,
    /// Frames rendered.
    pub frames: usize,
    /// The source used.
    pub source: String,
    /// Warnings for the user.
    pub warnings: Vec<String>,
    /// Whether a saved ray table was reused.
    pub table_reused: bool,
    /// Entries in the ray table.
    pub table_entries: usize,
    /// Wall-clock seconds since the start at the end of each stage.
    pub stages: Vec<(&'static str, f64)>,
}

/// Opens the case a plan names, whatever its format.
pub fn open_case(plan: &Plan) -> Result<Case, RunError> {
    let path = &plan.data_path;
    let limits = sightline_input::Limits::default();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    if ext == "smv" {
        let prefer = plan.source.map(|s| match s {
            SourceChoice::Slice3d => SourceKind::FdsSlice3d,
            SourceChoice::Smoke3dDensity => SourceKind::FdsSmoke3dDensity,
            SourceChoice::Smoke3d => SourceKind::FdsSmoke3d,
            SourceChoice::Plot3d => SourceKind::FdsPlot3d,
        });
        let options = sightline_input::fds::FdsOptions {
            missing_mesh_as_clear: plan.missing_mesh_as_clear,
            limits,
            prefer,
        };
        return Ok(sightline_input::fds::open(path, &options)?);
    }
    if plan.source.is_some() {
        return Err(SceneError::Value {
            path: plan.scene_path.clone(),
            key: "data.source".into(),
            message: "source kinds apply to FDS cases (.smv) only".into(),
        }
        .into());
    }
    let names = &plan.field_names;
    let options = sightline_input::FieldOptions {
        density: names.density.clone(),
        soot_mass_fraction: names.soot_mass_fraction.clone(),
        extinction: names.extinction.clone(),
        soot_density: names.soot_density.clone(),
        patch_classes: plan.patch_classes.clone(),
        limits,
    };
    if path.is_dir() || name.ends_with(".foam") {
        return Ok(sightline_input::openfoam::open(path, &options)?);
    }
    Ok(sightline_input::vtk::open(path, &options)?)
}

/// Picks the smoke source: the one the scene names (label or its suffix, case-insensitive),
/// else the first (best) one.
pub fn select_source<'c>(plan: &Plan, case: &'c Case) -> Result<&'c dyn FrameReader, RunError> {
    let available = || {
        case.sources
            .iter()
            .map(|s| format!("'{}'", s.info().label))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if case.sources.is_empty() {
        return Err(sightline_input::InputError::Request {
            message: format!(
                "{}: no smoke data found (no soot density, extinction or density × mass fraction)",
                plan.data_path.display()
            ),
        }
        .into());
    }
    match &plan.quantity {
        None => Ok(case.sources[0].as_ref()),
        Some(q) => {
            let want = q.to_ascii_uppercase();
            case.sources
                .iter()
                .find(|s| {
                    let label = s.info().label.to_ascii_uppercase();
                    label == want || label.ends_with(&want)
                })
                .map(|s| s.as_ref())
                .ok_or_else(|| {
                    SceneError::Value {
                        path: plan.scene_path.clone(),
                        key: "data.quantity".into(),
                        message: format!("no source holds '{q}'; available: {}", available()),
                    }
                    .into()
                })
        }
    }
}

fn camera_error(plan: &Plan, e: TraceError) -> RunError {
    SceneError::Value {
        path: plan.scene_path.clone(),
        key: "camera.eye".into(),
        message: e.to_string(),
    }
    .into()
}

/// Reads, interpolates and converts one picked frame to α (1/m).
fn alpha_of(plan: &Plan, reader: &dyn FrameReader, pick: &FramePick) -> Result<(Vec<f32>, SmokeFrame), RunError> {
    let info = reader.info();
    let files = info.files.first().map(|p| p.display().to_string()).unwrap_or_default();
    let optics_err = |source| RunError::Optics {
        file: files.clone(),
        time_s: pick.time_s,
        source,
    };
    let frame = reader.read(pick.index)?;
    let mut alpha = plan.optics.alpha(&frame).map_err(optics_err)?;
    if let Some((other, w)) = pick.blend {
        let frame2 = reader.read(other)?;
        let alpha2 = plan.optics.alpha(&frame2).map_err(optics_err)?;
        for (a, b) in alpha.iter_mut().zip(alpha2) {
            *a = ((1.0 - w) * f64::from(*a) + w * f64::from(b)) as f32;
        }
    }
    Ok((alpha, frame))
}

fn progress(len: usize, what: &str) -> ProgressBar {
    if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(len as u64);
        bar.set_style(
            ProgressStyle::with_template("{msg:>10} [{bar:40}] {pos}/{len} {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_message(what.to_string());
        bar
    } else {
        ProgressBar::hidden()
    }
}

/// The ray table and hits, from `ray_table.bin` of the previous run when its key matches, else
/// traced (after checking the eye) and, if `save`, saved. Creates the output folder once the
/// camera is known to be valid.
fn table_for(
    plan: &Plan,
    previous: &Path,
    domain: &Domain,
    location: Location,
    save: bool,
) -> Result<(RayTable, Vec<Hit>, bool), RunError> {
    let key = key::table_key(&plan.camera, plan.method, location, domain);
    if plan.reuse_table && save {
        if let Ok(bytes) = std::fs::read(previous.join("ray_table.bin")) {
            if let Ok(Some((table, hits))) = key::decode_table(&bytes, &key) {
                if hits.len() == plan.camera.pixel_count()
                    && table.sample_count() == domain.sample_count(location).unwrap_or(0)
                {
                    // Same camera, geometry and method: the eye was valid when it was built.
                    output::check_out_dir(plan, previous)?;
                    return Ok((table, hits, true));
                }
            }
        }
    }
    // Validate the eye once: the centre ray must start in gas inside the domain.
    let tracer = Tracer::new(domain, plan.method).map_err(|e| camera_error(plan, e))?;
    let centre = plan.camera.ray(plan.camera.width() / 2, plan.camera.height() / 2);
    tracer
        .trace(&centre, &mut Vec::new())
        .map_err(|e| camera_error(plan, e))?;
    let (table, hits) = RayTable::build(&tracer, &plan.camera, location).map_err(|e| match e {
        sightline_render::table::TableError::Trace { source, .. }
            if matches!(source, TraceError::OutsideDomain(_) | TraceError::InsideSolid { .. }) =>
        {
            camera_error(plan, source)
        }
        other => other.into(),
    })?;
    output::check_out_dir(plan, previous)?;
    if plan.reuse_table && save {
        let bytes = key::encode_table(&table, &hits, &key);
        report::atomic_write(plan.out_dir.join("ray_table.bin"), |w| w.write_all(&bytes))?;
    }
    Ok((table, hits, false))
}

/// What the camera sees of one geometry state: its ray table, hits, clear scene and the pixels
/// of each target.
struct View {
    table: RayTable,
    /// For node data: the same rays as a cell table, in traversal order (for distances).
    distance_table: Option<RayTable>,
    hits: Vec<Hit>,
    clear: ClearScene,
    target_pixels: Vec<Vec<usize>>,
    maps: Vec<crate::maps::MapView>,
}

/// Everything the camera needs for one geometry state. The table is built (or reused) before the
/// output folder is touched, so an impossible camera leaves nothing behind.
fn build_view(
    plan: &Plan,
    previous: &Path,
    d: &Domain,
    location: Location,
    palette: &Palette,
    save: bool,
) -> Result<(View, bool), RunError> {
    let (table, hits, reused) = table_for(plan, previous, d, location, save)?;
    let clear = clear_scene(&plan.camera, &hits, d.surfaces(), d.vents(), palette, &plan.signs);
    let target_pixels = plan
        .targets
        .iter()
        .map(|(rect, _)| pixels_seeing(&plan.camera, &hits, rect))
        .collect();
    let maps = crate::maps::prepare(plan, d, location)?;
    // Node data: distances along the rays need rows in traversal order, which the node table
    // (merged per node) does not keep; a cell table of the same rays gives them, fed with each
    // cell's mean of its 8 node values.
    let distance_table = match (location, d) {
        (Location::Node, Domain::Rectilinear(_)) => {
            let tracer = Tracer::new(d, plan.method).map_err(|e| camera_error(plan, e))?;
            Some(RayTable::build(&tracer, &plan.camera, Location::Cell)?.0)
        }
        _ => None,
    };
    Ok((
        View {
            table,
            distance_table,
            hits,
            clear,
            target_pixels,
            maps,
        },
        reused,
    ))
}

/// Runs a plan. `quiet` hides the progress bar even on a terminal.
pub fn render(plan: &Plan, quiet: bool) -> Result<RunSummary, RunError> {
    let clock = std::time::Instant::now();
    let case = open_case(plan)?;
    let opened = clock.elapsed().as_secs_f64();
    let mut summary = render_case(plan, case, quiet)?;
    for stage in &mut summary.stages {
        stage.1 += opened;
    }
    summary.stages.insert(0, ("read mesh", opened));
    Ok(summary)
}

/// Runs a plan on a case already opened (or built in memory).
///
/// Everything is written into a staging folder inside the output folder and moved into place
/// only when the whole run has succeeded; on an error the staging folder is removed, so a failed
/// run leaves no partial output (earlier outputs stay as they were).
pub fn render_case(plan: &Plan, case: Case, quiet: bool) -> Result<RunSummary, RunError> {
    let staging = plan.out_dir.join(format!(".sightline-staging-{}", std::process::id()));
    let mut staged = plan.clone();
    staged.out_dir = staging.clone();
    staged.gallery_dir = None;
    let result = render_staged(&staged, &plan.out_dir, case, quiet);
    let moved = result.and_then(|mut summary| {
        let entries = std::fs::read_dir(&staging).map_err(|e| RunError::Output {
            path: staging.clone(),
            message: e.to_string(),
        })?;
        for entry in entries {
            let entry = entry.map_err(|e| RunError::Output {
                path: staging.clone(),
                message: e.to_string(),
            })?;
            let target = plan.out_dir.join(entry.file_name());
            std::fs::rename(entry.path(), &target).map_err(|e| RunError::Output {
                path: target.clone(),
                message: e.to_string(),
            })?;
        }
        summary.out_dir = output::normalize(&plan.out_dir);
        figures::publish_gallery(plan, summary.frames)?;
        Ok(summary)
    });
    let _ = std::fs::remove_dir_all(&staging);
    moved
}

fn render_staged(plan: &Plan, previous: &Path, mut case: Case, quiet: bool) -> Result<RunSummary, RunError> {
    let clock = std::time::Instant::now();
    let mut stages = Vec::new();
    let mut warnings = std::mem::take(&mut case.warnings);
    let reader = select_source(plan, &case)?;
    let info = reader.info().clone();
    let picks = select_frames(plan, &info.times)?;
    let domain = &case.domain;
    if info.location == Location::Node && matches!(domain, Domain::Polyhedral(_)) {
        return Err(sightline_render::table::TableError::NodesOnPolyhedral.into());
    }

    stages.push(("select", clock.elapsed().as_secs_f64()));
    // Geometry states: which solids are removed at each frame's time (FDS HIDE_OBST and
    // SHOW_OBST). Almost always one state; each gets its own table, built once.
    let mut states: Vec<Vec<u32>> = Vec::new();
    let mut pick_state = Vec::with_capacity(picks.len());
    for p in &picks {
        let removed = case.removed_solids_at(p.time_s);
        let i = states.iter().position(|s| *s == removed).unwrap_or_else(|| {
            states.push(removed);
            states.len() - 1
        });
        pick_state.push(i);
    }
    let mut palette = plan.palette.clone();
    (palette.per_surface, palette.per_vent) = figures::surface_colours(plan, domain)?;
    let mut views = Vec::with_capacity(states.len());
    let mut table_reused = false;
    for (i, removed) in states.iter().enumerate() {
        let changed = match domain {
            Domain::Rectilinear(mm) if !removed.is_empty() => Some(Domain::Rectilinear(mm.without_solids(removed))),
            _ => None,
        };
        let d = changed.as_ref().unwrap_or(domain);
        // Only the first state's table is saved for reuse.
        let (view, reused) = build_view(plan, previous, d, info.location, &palette, i == 0)?;
        table_reused |= reused;
        views.push(view);
    }
    if states.len() > 1 {
        warnings.push(format!(
            "obstructions change during the run: {} geometry states, one ray table each",
            states.len()
        ));
    }
    stages.push(("ray table", clock.elapsed().as_secs_f64()));
    let first = &views[0];
    for ((rect, _), px) in plan.targets.iter().zip(&first.target_pixels) {
        if px.is_empty() {
            warnings.push(format!(
                "target '{}' is not seen by any pixel (hidden or outside the view)",
                rect.name
            ));
        }
    }
    let (w, h) = (plan.camera.width(), plan.camera.height());
    report::write_png_rgb8(plan.out_dir.join("clear.png"), w as u32, h as u32, &first.clear.colour)?;
    if plan.arrays {
        // Where each line of sight ends (m) and what it ends at: 0 wall, 1 obstruction, 2 opening.
        let distance: Vec<f32> = first.hits.iter().map(|h| h.t as f32).collect();
        let class: Vec<f32> = first.hits.iter().map(|h| f32::from(h.class.code())).collect();
        report::write_npy_f32(plan.out_dir.join("hit_distance_m.npy"), h, w, &distance)?;
        report::write_npy_f32(plan.out_dir.join("hit_class.npy"), h, w, &class)?;
    }

    // Frames stream in batches of about two per thread: memory stays bounded.
    let batch = 2 * rayon::current_num_threads().max(1);
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        progress(picks.len(), "frames")
    };
    let mut rows = Vec::with_capacity(picks.len());
    let mut target_rows = Vec::with_capacity(picks.len());
    let mut visibility_rows = Vec::with_capacity(picks.len());
    let mut map_rows = Vec::with_capacity(picks.len());
    for (chunk, chunk_states) in picks.chunks(batch).zip(pick_state.chunks(batch)) {
        let results: Vec<Result<FrameResult, RunError>> = chunk
            .par_iter()
            .zip(chunk_states)
            .map(|(pick, &v)| render_frame(plan, reader, domain, &views[v], pick))
            .collect();
        for r in results {
            let r = r?;
            target_rows.push(r.targets);
            visibility_rows.push(r.visibility);
            map_rows.push(r.maps);
            rows.push(r.row);
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    stages.push(("frames", clock.elapsed().as_secs_f64()));

    report::write_frames_csv(plan.out_dir.join("frames.csv"), &rows)?;
    if !plan.targets.is_empty() {
        tables::write_targets_csv(plan, &rows, &target_rows)?;
    }
    if !plan.maps.is_empty() {
        tables::write_maps_csv(plan, &rows, &map_rows)?;
    }
    if visibility_rows.iter().any(Option::is_some) {
        tables::write_visibility_csv(plan, &rows, &visibility_rows)?;
    }
    let times: Vec<f64> = rows.iter().map(|r| r.time_s).collect();
    let lambda: Vec<f64> = rows.iter().map(|r| r.std_opacity).collect();
    let marks = peak_and_dip(&times, &lambda);
    // The animation (and ffmpeg's MP4) runs beside the other figures.
    let (animation, others) = rayon::join(
        || figures::write_animation(plan, &picks),
        || -> Result<(), RunError> {
            figures::write_series_plots(plan, &rows)?;
            figures::write_grid(plan, &picks)?;
            figures::write_contours(plan, domain, reader, &picks, &info)
        },
    );
    animation?;
    others?;
    let summary = figures::summary_json(
        plan,
        &case,
        &info,
        &rows,
        marks,
        table_reused,
        &first.table,
        &first.hits,
        &first.clear,
    );
    report::write_json(plan.out_dir.join("summary.json"), &summary)?;
    stages.push(("figures", clock.elapsed().as_secs_f64()));
    Ok(RunSummary {
        stages,
        out_dir: plan.out_dir.clone(),
        frames: rows.len(),
        source: format!("'{}' [{}], {}", info.label, info.units, info.kind.describe()),
        warnings,
        table_reused,
        table_entries: first.table.entry_count(),
    })
}

struct FrameResult {
    row: report::FrameRow,
    /// Per target: the pixels that see it and their mean optical depth (NaN when none does).
    targets: Vec<(usize, f64)>,
    /// Mean line-of-sight visibility distance (m) and the fraction of pixels it limits.
    visibility: Option<(f64, f64)>,
    /// Per map: points with data, fraction that see the target, fraction blocked.
    maps: Vec<(usize, f64, f64)>,
}

/// File stem of frame `n` of the run: `NNNN`.
pub fn frame_stem(n: usize) -> String {
    format!("{n:04}")
}

fn render_frame(
    plan: &Plan,
    reader: &dyn FrameReader,
    domain: &Domain,
    view: &View,
    pick: &FramePick,
) -> Result<FrameResult, RunError> {
    let (alpha, _frame) = alpha_of(plan, reader, pick)?;
    // τ per pixel, and where along each line of sight τ reaches C (line-of-sight visibility):
    // one pass for cell data, whose rows are in traversal order; for node data the distances
    // come from the cell table of the same rays, fed each cell's mean of its 8 node values.
    let (tau, reach) = match (&view.distance_table, domain) {
        (Some(cells), Domain::Rectilinear(mm)) => {
            let tau = view.table.optical_depth(&alpha)?;
            let means = mm
                .node_to_cell_mean(&alpha)
                .ok_or(sightline_render::table::TableError::FrameSize {
                    found: alpha.len(),
                    expected: mm.node_count(),
                })?;
            (
                tau,
                Some(cells.distance_to_optical_depth(&means, plan.visibility_factor)?),
            )
        }
        _ if view.table.is_ordered() => {
            let (tau, reach) = view.table.optical_depth_and_distance(&alpha, plan.visibility_factor)?;
            (tau, Some(reach))
        }
        _ => (view.table.optical_depth(&alpha)?, None),
    };
    let op: Vec<f64> = tau.iter().map(|&t| opacity(t)).collect();
    let stats = ImageStats::of(&op, plan.obscured_threshold);
    let (w, h) = (plan.camera.width(), plan.camera.height());
    let stem = frame_stem(pick.ordinal);
    let out = &plan.out_dir;
    if plan.arrays {
        let tau32: Vec<f32> = tau.iter().map(|&t| t as f32).collect();
        let op32: Vec<f32> = op.iter().map(|&o| o as f32).collect();
        report::write_npy_f32(out.join(format!("optical_depth_{stem}.npy")), h, w, &tau32)?;
        report::write_npy_f32(out.join(format!("opacity_{stem}.npy")), h, w, &op32)?;
    }
    // Line-of-sight visibility: where τ reaches C, or the surface when it never does.
    let visibility = if let Some(reach) = &reach {
        let limited = reach.iter().filter(|d| d.is_some()).count();
        let dist: Vec<f32> = reach
            .iter()
            .zip(&view.hits)
            .map(|(d, hit)| d.unwrap_or(hit.t) as f32)
            .collect();
        if plan.arrays {
            report::write_npy_f32(out.join(format!("visibility_distance_{stem}.npy")), h, w, &dist)?;
        }
        let mean = dist.iter().map(|&d| f64::from(d)).sum::<f64>() / dist.len().max(1) as f64;
        Some((mean, limited as f64 / dist.len().max(1) as f64))
    } else {
        None
    };
    let op32: Vec<f32> = op.iter().map(|&o| o as f32).collect();
    if plan.images || plan.animation != Animation::None || !plan.grid_times_s.is_empty() {
        report::write_opacity_png(out.join(format!("opacity_{stem}.png")), w as u32, h as u32, &op32)?;
        report::write_png_rgba8(
            out.join(format!("smoke_{stem}.png")),
            w as u32,
            h as u32,
            &smoke_mask(&op, plan.palette.smoke),
        )?;
        report::write_png_rgb8(
            out.join(format!("view_{stem}.png")),
            w as u32,
            h as u32,
            &composite(&view.clear.colour, &op, plan.palette.smoke),
        )?;
    }
    let targets = view
        .target_pixels
        .iter()
        .map(|px| {
            (
                px.len(),
                if px.is_empty() {
                    f64::NAN
                } else {
                    px.iter().map(|&p| tau[p]).sum::<f64>() / px.len() as f64
                },
            )
        })
        .collect();
    let maps = crate::maps::render(plan, &view.maps, &alpha, &stem)?;
    Ok(FrameResult {
        maps,
        visibility,
        targets,
        row: report::FrameRow {
            frame: pick.ordinal,
            time_s: pick.time_s,
            mean_opacity: stats.mean,
            std_opacity: stats.std_dev,
            obscured_fraction: stats.obscured_fraction,
        },
    })
}
