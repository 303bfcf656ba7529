//! The folder-of-files front-end of the job: open the case, run the job into a
//! [`FolderSink`], reusing the output folder's saved ray table when its key matches.
use crate::error::RunError;
use indicatif::{ProgressBar, ProgressStyle};
use sightline_input::Case;
use sightline_job::{open, Job, Plan, RunReport};
use sightline_report::{normalize, FolderSink};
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
    /// The run's report (`summary.json`).
    pub report: RunReport,
}

/// Runs a plan into its output folder. `quiet` hides the progress bar even on a terminal.
pub fn render(plan: &Plan, quiet: bool) -> Result<RunSummary, RunError> {
    let clock = Instant::now();
    let case = open(&plan.data, plan.origin.as_deref())?;
    let opened = clock.elapsed().as_secs_f64();
    let mut summary = render_case(plan, case, quiet)?;
    for stage in &mut summary.stages {
        stage.1 += opened;
    }
    summary.stages.insert(0, ("read mesh", opened));
    Ok(summary)
}

/// Runs a plan on a case already opened (or built in memory) into the plan's output folder,
/// which receives the whole run or, on an error, nothing.
pub fn render_case(plan: &Plan, case: Case, quiet: bool) -> Result<RunSummary, RunError> {
    let clock = Instant::now();
    let mut sink = FolderSink::new(plan);
    let job = Job::new(plan.clone(), case, Some(&sink))?;
    let tables = clock.elapsed().as_secs_f64();
    let bar = progress(job.frames().len(), quiet);
    let report = job.run(&mut sink, &|done| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    let info = job.source();
    Ok(RunSummary {
        out_dir: normalize(sink.dir()),
        frames: report.frames,
        source: format!("'{}' [{}], {}", info.label, info.units, info.kind.describe()),
        warnings: job.warnings().to_vec(),
        table_reused: job.table_reused(),
        table_entries: job.camera_view().table.entry_count(),
        stages: vec![("ray table", tables), ("frames", clock.elapsed().as_secs_f64())],
        report,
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
