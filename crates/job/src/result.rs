//! One frame's results for one camera, in memory: τ and opacity per pixel (H×W f32, row 0 at
//! the top), image statistics, line-of-sight visibility distance, per-target results, and, when
//! asked for, the composited view and smoke mask; and, in the result of the frame's first
//! camera only, the frame's camera-free results (maps). Serialisable without loss (a shard
//! keeps its results this way until they are merged). Units: m; τ dimensionless; colours linear
//! RGB.
use sightline_analysis::{BeamResult, ImageStats, LineOfSight, MapFrame, TargetResult};
use sightline_render::compose::Rgb;

/// One frame as one camera sees it, computed.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct FrameResult {
    /// Output number (0, 1, …).
    pub ordinal: usize,
    /// Time (s).
    pub time_s: f64,
    /// The camera: its index in the plan's cameras (0 when the plan has none: the camera fields
    /// are then empty).
    pub camera: usize,
    /// Image width (pixels).
    pub width: usize,
    /// Image height (pixels).
    pub height: usize,
    /// Optical depth τ per pixel, H×W, row 0 at the top (Eq. 8's exponent).
    pub optical_depth: Vec<f32>,
    /// Opacity 1 − exp(−τ) per pixel (Eqs. 9–10).
    pub opacity: Vec<f32>,
    /// Image statistics: mean opacity, λ, obscured fraction.
    pub stats: ImageStats,
    /// Line-of-sight visibility distance; `None` where the table cannot give distances.
    pub visibility: Option<LineOfSight>,
    /// Per target of the plan.
    pub targets: Vec<TargetResult>,
    /// Per map of the plan, in the result of camera 0; empty in the other cameras' results.
    pub maps: Vec<MapFrame>,
    /// Per route of the plan (its points, from the first waypoint to the last), in the result
    /// of camera 0.
    pub routes: Vec<MapFrame>,
    /// Per beam of the plan, in the result of camera 0.
    pub beams: Vec<BeamResult>,
    /// The composited view and the smoke mask, when the plan asks for images.
    pub images: Option<FrameImages>,
    /// Negative smoke values read for this frame and taken as 0, in the result of camera 0.
    pub negative_values: usize,
}

impl FrameResult {
    /// The result of a frame of a plan without cameras, before its camera-free results.
    pub fn empty(ordinal: usize, time_s: f64) -> FrameResult {
        FrameResult {
            ordinal,
            time_s,
            camera: 0,
            width: 0,
            height: 0,
            optical_depth: Vec::new(),
            opacity: Vec::new(),
            stats: ImageStats::of(&[], 1.0),
            visibility: None,
            targets: Vec::new(),
            maps: Vec::new(),
            routes: Vec::new(),
            beams: Vec::new(),
            images: None,
            negative_values: 0,
        }
    }
}

/// Images of one frame (linear RGB 0..1).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct FrameImages {
    /// The clear scene seen through the smoke: T·clear + (1 − T)·smoke.
    pub view: Vec<Rgb>,
    /// The smoke alone, alpha = opacity.
    pub smoke: Vec<[f32; 4]>,
}
