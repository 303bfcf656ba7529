//! The folder-of-files front-end of the job: open the case, run the job into a
//! [`FolderSink`], reusing the output folder's saved ray table when its key matches; or run one
//! shard of it into a [`ShardSink`] ([`render_shard`]), and merge the shards into the run
//! folder ([`merge`]) through the same `FolderSink`.
//!
//! Stages, timed for `--timings`: read mesh (open the case), ray table (`Job::new`), frames
//! (compute and write every frame), figures (the sink's finish: tables, plots, animation,
//! `run.json`, publishing).
use crate::error::RunError;
use indicatif::{ProgressBar, ProgressStyle};
use sightline_input::Case;
use sightline_job::{
    open_for, FrameAlpha, FrameResult, Job, Plan, RunEnd, RunReport, RunStart, Shard, Sink, SinkError,
};
use sightline_report::{normalize, FolderSink, ShardSet, ShardSink};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

/// What a finished run did, for the command's last line.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// The output folder.
    pub out_dir: PathBuf,
    /// Frames rendered.
    pub frames: usize,
    /// The source used, described.
    pub source: String,
    /// Warnings for the user.
    pub warnings: Vec<String>,
    /// Whether a saved ray table was reused.
    pub table_reused: bool,
    /// Entries in the camera's ray table.
    pub table_entries: usize,
    /// Wall-clock seconds since the start at the end of each stage.
    pub stages: Vec<(&'static str, f64)>,
    /// The report of each camera (`summary.json`), in plan order.
    pub reports: Vec<RunReport>,
}

/// How the command runs a plan.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions {
    /// No progress bar, even on a terminal.
    pub quiet: bool,
    /// Replace an output folder even when it holds files sightline did not write.
    pub force: bool,
}

/// Runs a plan into its output folder. `quiet` hides the progress bar even on a terminal.
pub fn render(plan: &Plan, quiet: bool) -> Result<RunSummary, RunError> {
    render_with(plan, &RunOptions { quiet, force: false })
}

/// [`render`] with every option.
pub fn render_with(plan: &Plan, options: &RunOptions) -> Result<RunSummary, RunError> {
    let clock = Instant::now();
    let spin = spinner("reading the case", options.quiet);
    let case = open_for(plan);
    spin.finish_and_clear();
    let case = case?;
    let opened = clock.elapsed().as_secs_f64();
    let mut summary = render_case_with(plan, case, options)?;
    for stage in &mut summary.stages {
        stage.1 += opened;
    }
    summary.stages.insert(0, ("read mesh", opened));
    Ok(summary)
}

/// Runs a plan on a case already opened (or built in memory) into the plan's output folder,
/// which receives the whole run or, on an error, nothing.
pub fn render_case(plan: &Plan, case: Case, quiet: bool) -> Result<RunSummary, RunError> {
    render_case_with(plan, case, &RunOptions { quiet, force: false })
}

/// [`render_case`] with every option.
pub fn render_case_with(plan: &Plan, case: Case, options: &RunOptions) -> Result<RunSummary, RunError> {
    let clock = Instant::now();
    let folder = FolderSink::new(plan).force(options.force);
    let spin = spinner("building the ray tables", options.quiet);
    let job = Job::new(plan.clone(), case, Some(&folder));
    spin.finish_and_clear();
    let job = job?;
    let tables = clock.elapsed().as_secs_f64();
    let bar = progress(job.unit_count(), options.quiet);
    let units = job.unit_count();
    let mut sink = Timed {
        inner: folder,
        finish_s: 0.0,
    };
    let reports = job.run(&mut sink, &|done| {
        bar.set_position(done as u64);
        if done == units {
            bar.set_message("figures");
        }
    })?;
    bar.finish_and_clear();
    let total = clock.elapsed().as_secs_f64();
    let folder = sink.inner;
    let info = job.source();
    Ok(RunSummary {
        out_dir: normalize(folder.dir()),
        frames: job.frames().len(),
        source: format!("'{}' [{}], {}", info.label, info.units, info.kind.describe()),
        warnings: job.warnings(),
        table_reused: job.table_reused(),
        table_entries: job
            .camera_view_of(0)
            .and_then(|v| v.table.as_ref())
            .map_or(0, |t| t.entry_count()),
        stages: vec![
            ("ray table", tables),
            ("frames", total - sink.finish_s),
            ("figures", total),
        ],
        reports,
    })
}

/// What a shard did, for the command's last line.
#[derive(Debug, Clone)]
pub struct ShardSummary {
    /// The shard folder.
    pub dir: PathBuf,
    /// Which shard.
    pub shard: Shard,
    /// Its units of work (frame × camera), `[start, end)`, of `total`.
    pub units: std::ops::Range<usize>,
    /// The units of the whole run.
    pub total: usize,
    /// Warnings for the user.
    pub warnings: Vec<String>,
}

/// Runs shard `shard` of a plan: the shard's equal, contiguous part of the (frame × camera)
/// work, written to `<output.dir>.shard-I-of-N` beside the run folder, and nothing else.
pub fn render_shard(plan: &Plan, shard: Shard, options: &RunOptions) -> Result<ShardSummary, RunError> {
    let case = open_for(plan)?;
    // No table cache: a shard folder keeps only what the merge needs.
    let job = Job::new(plan.clone(), case, None)?;
    let total = job.unit_count();
    let units = shard.units(total);
    let mut sink = ShardSink::new(plan, shard, total).force(options.force);
    let bar = progress(units.len(), options.quiet);
    job.run_part(&mut sink, &|done| bar.set_position(done as u64), units.clone())?;
    bar.finish_and_clear();
    Ok(ShardSummary {
        dir: normalize(sink.dir()),
        shard,
        units,
        total,
        warnings: job.setup_warnings().to_vec(),
    })
}

/// What a merge did.
#[derive(Debug, Clone)]
pub struct MergeSummary {
    /// The run folder written.
    pub out_dir: PathBuf,
    /// The shards merged.
    pub shards: usize,
}

/// Merges the shard folders `shards` (all of one split of one scene, in any order) into the run
/// folder `out`: checks them (scene and input by SHA-256, every shard once), reads the scene
/// file again, and feeds their results into a [`FolderSink`], which writes the folder an
/// unsplit run writes; only `run.json`'s `merged_from` names the shards.
pub fn merge(out: &std::path::Path, shards: &[PathBuf], options: &RunOptions) -> Result<MergeSummary, RunError> {
    let set = ShardSet::open(shards)?;
    let scene = set.scene_path().ok_or_else(|| {
        sightline_report::ShardError::Mismatch(
            "the shards were not rendered from a scene file; merge needs the scene file they name".into(),
        )
    })?;
    let plan = crate::scene::plan_from_file(&scene)?;
    set.check_plan(&plan)?;
    let mut sink = FolderSink::new(&plan)
        .with_dir(out)
        .force(options.force)
        .merged_from(set.names());
    set.replay(&plan, &mut sink)?;
    Ok(MergeSummary {
        out_dir: normalize(out),
        shards: shards.len(),
    })
}

/// A progress bar on a terminal; hidden when stderr is not one or `quiet`.
fn progress(len: usize, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg:>10} [{bar:40}] {pos}/{len} {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message("frames");
    bar
}

/// A spinner with `message` on a terminal, for stages without a count (reading the case,
/// building the ray tables); hidden when stderr is not one or `quiet`.
fn spinner(message: &'static str, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let spin = ProgressBar::new_spinner();
    spin.set_message(message);
    spin.enable_steady_tick(std::time::Duration::from_millis(120));
    spin
}

/// A sink that times the inner sink's finish (the figures stage).
struct Timed<S> {
    inner: S,
    finish_s: f64,
}

impl<S: Sink> Sink for Timed<S> {
    fn begin(&mut self, start: &RunStart) -> Result<(), SinkError> {
        self.inner.begin(start)
    }

    fn frames(&mut self, batch: &[FrameResult]) -> Result<(), SinkError> {
        self.inner.frames(batch)
    }

    fn frame_alphas(&mut self, batch: &[FrameAlpha]) -> Result<(), SinkError> {
        self.inner.frame_alphas(batch)
    }

    fn finish(&mut self, end: &RunEnd) -> Result<(), SinkError> {
        let clock = Instant::now();
        let done = self.inner.finish(end);
        self.finish_s = clock.elapsed().as_secs_f64();
        done
    }
}
