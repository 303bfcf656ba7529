//! Where results go. A [`Sink`] receives the run's start (the plan, per camera the clear scene
//! and where the lines of sight end, the maps' layout), the frames in output order (frame-major,
//! then camera), in batches, and the run's end (a report per camera and the contour planes). The folder of files (`sightline-report`'s
//! `FolderSink`) is one sink, [`MemorySink`] another; a viewer's server or the Python package
//! are others. Sinks write or keep; they compute no physics.
use crate::frames::FramePick;
use crate::plan::Plan;
use crate::report::RunReport;
use crate::result::FrameResult;
use sightline_analysis::{MapGrid, MapSpec, PlaneSample};
use sightline_input::SourceInfo;
use sightline_render::compose::Rgb;

/// A sink's failure, whatever its kind (the job wraps it into [`crate::JobError::Sink`]).
pub type SinkError = Box<dyn std::error::Error + Send + Sync>;

/// Receives a run's results.
pub trait Sink {
    /// Before the first frame.
    fn begin(&mut self, start: &RunStart) -> Result<(), SinkError>;
    /// The next frames, in output order.
    fn frames(&mut self, batch: &[FrameResult]) -> Result<(), SinkError>;
    /// After the last frame.
    fn finish(&mut self, end: &RunEnd) -> Result<(), SinkError>;
    /// The decoded α of the next frames, in output order, each batch before the results of the
    /// same frames; given only when [`RunStart::frames_cache`] asks the sink to save them
    /// (`frames_cache.bin`). Sinks that keep no cache ignore them.
    fn frame_alphas(&mut self, batch: &[FrameAlpha]) -> Result<(), SinkError> {
        let _ = batch;
        Ok(())
    }
}

/// One frame's decoded α, for the frames cache.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameAlpha {
    /// Output number of the frame.
    pub ordinal: usize,
    /// Extinction coefficient per sample (1/m), after optics and blend.
    pub alpha: Vec<f32>,
    /// Negative values its reading clamped to 0.
    pub negative: usize,
}

/// What a sink is to do with the frames cache ([`crate::frames_cache`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FramesCacheStart {
    /// Save the frames given to [`Sink::frame_alphas`] under this header.
    pub to_save: Option<crate::frames_cache::FramesHeader>,
    /// The frames came from the sink's own cache, verified: the sink keeps its copy.
    pub reused: bool,
}

/// What a sink knows before the frames come.
#[derive(Debug)]
pub struct RunStart<'a> {
    /// The plan.
    pub plan: &'a Plan,
    /// The smoke source in use.
    pub source: &'a SourceInfo,
    /// The frames of the run, in order (a part of a split run gets some of them).
    pub frames: &'a [FramePick],
    /// The input files the run reads (the case file and the source's files), sorted.
    pub inputs: Vec<std::path::PathBuf>,
    /// Per camera of the plan, in order.
    pub cameras: Vec<CameraStart<'a>>,
    /// The floor maps, in plan order.
    pub maps: Vec<MapLayout>,
    /// The frames cache: whether to save one, or keep the one reused.
    pub frames_cache: FramesCacheStart,
    /// The lines of sight of the maps and routes: whether to save them, or keep the file reused.
    pub lines_cache: LinesCacheStart<'a>,
}

/// What a sink that keeps a lines cache ([`crate::lines_cache`]) does with it. Sinks that keep
/// none ignore it.
#[derive(Debug, Clone, Default)]
pub struct LinesCacheStart<'a> {
    /// Freshly traced lines to save for a later run; `None` when they came from the cache,
    /// the plan has none, or it does not reuse tables.
    pub to_save: Option<crate::lines_cache::SavedLines<'a>>,
    /// Whether they came from the sink's cache (the sink keeps its copy).
    pub reused: bool,
}

/// What a sink knows of one camera before the frames come.
#[derive(Debug)]
pub struct CameraStart<'a> {
    /// The clear scene (first geometry state), H×W, row 0 at the top.
    pub clear: &'a [Rgb],
    /// Where each line of sight ends (m), H×W.
    pub hit_distance_m: Vec<f32>,
    /// What it ends at: 0 wall, 1 obstruction, 2 opening, H×W.
    pub hit_class: Vec<u8>,
    /// A freshly built camera table, to keep for a later run ([`crate::cache::SavedTable::write_to`]);
    /// `None` when it came from the cache or the plan does not reuse tables.
    pub table_to_save: Option<crate::cache::SavedTable<'a>>,
    /// Whether the camera table came from the sink's cache (the sink keeps its copy).
    pub table_reused: bool,
    /// A file holding the saved table to take over instead (a merged run takes a shard's).
    pub table_file: Option<std::path::PathBuf>,
}

/// Where a floor map's points are.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MapLayout {
    /// The map as asked for.
    pub spec: MapSpec,
    /// A file-name-safe stem of its name.
    pub slug: String,
    /// Its placed grid.
    pub grid: MapGrid,
    /// The largest C of its targets (the scale pictures shade τ against).
    pub visibility_factor: f64,
}

/// A smoke field on a plane at one time, for a contour figure.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Contour {
    /// Time of the frame (s).
    pub time_s: f64,
    /// What the values are, with units.
    pub label: std::borrow::Cow<'static, str>,
    /// The values on the plane.
    pub sample: PlaneSample,
}

/// What a sink gets at the end.
#[derive(Debug)]
pub struct RunEnd<'a> {
    /// The report of each camera of the plan (`summary.json`), in plan order.
    pub reports: &'a [RunReport],
    /// Plane contours at the plan's figure times.
    pub contours: &'a [Contour],
    /// What the user should know of the job's setup (reader, frames, tables).
    pub setup_warnings: &'a [String],
    /// Negative smoke values read over the run's frames and taken as 0.
    pub negative_values: usize,
    /// Times of loss over the run (the targets: of the first camera).
    pub losses: &'a Losses,
}

impl RunEnd<'_> {
    /// Everything the user should know about the run: the setup's warnings, then the count of
    /// negative values, if any.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = self.setup_warnings.to_vec();
        w.extend(crate::job::negative_values_warning(self.negative_values));
        w
    }
}

/// Times of loss over a run (s; see `sightline_analysis::LossClock`): the first time from which
/// a target, a map point or part of a route is not seen again until the end of the run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Losses {
    /// Per camera target: NaN if still seen at the last frame or never seen by a pixel.
    pub targets: Vec<f64>,
    /// Per map, per point (row-major, row 0 at the largest y): NaN never lost,
    /// `LOSS_NO_DATA` (−1) where no one can stand, `LOSS_BLOCKED` (−2) where surfaces block every
    /// line of sight.
    pub maps: Vec<Vec<f32>>,
    /// Per route: the earliest time of loss of its points; NaN when none is lost.
    pub routes: Vec<f64>,
}

/// Keeps every frame in memory.
#[derive(Debug, Default)]
pub struct MemorySink {
    /// The frames, in output order.
    pub frames: Vec<FrameResult>,
    /// The reports (one per camera), once the run has finished.
    pub reports: Option<Vec<RunReport>>,
}

impl Sink for MemorySink {
    fn begin(&mut self, _start: &RunStart) -> Result<(), SinkError> {
        self.frames.clear();
        self.reports = None;
        Ok(())
    }

    fn frames(&mut self, batch: &[FrameResult]) -> Result<(), SinkError> {
        self.frames.extend_from_slice(batch);
        Ok(())
    }

    fn finish(&mut self, end: &RunEnd) -> Result<(), SinkError> {
        self.reports = Some(end.reports.to_vec());
        Ok(())
    }
}
