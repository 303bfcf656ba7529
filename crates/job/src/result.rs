//! One frame's results, in memory: τ and opacity per pixel (H×W f32, row 0 at the top), image
//! statistics, line-of-sight visibility distance, per-target and per-map results, and, when
//! asked for, the composited view and smoke mask. Units: m; τ dimensionless; colours linear RGB.
use sightline_analysis::{BeamResult, ImageStats, LineOfSight, MapFrame, TargetResult};
use sightline_render::compose::Rgb;

/// One frame, computed.
#[derive(Debug, Clone)]
pub struct FrameResult {
    /// Output number (0, 1, …).
    pub ordinal: usize,
    /// Time (s).
    pub time_s: f64,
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
    /// Per map of the plan.
    pub maps: Vec<MapFrame>,
    /// Per route of the plan (its points, from the first waypoint to the last).
    pub routes: Vec<MapFrame>,
    /// Per beam of the plan.
    pub beams: Vec<BeamResult>,
    /// The composited view and the smoke mask, when the plan asks for images.
    pub images: Option<FrameImages>,
}

/// Images of one frame (linear RGB 0..1).
#[derive(Debug, Clone)]
pub struct FrameImages {
    /// The clear scene seen through the smoke: T·clear + (1 − T)·smoke.
    pub view: Vec<Rgb>,
    /// The smoke alone, alpha = opacity.
    pub smoke: Vec<[f32; 4]>,
}
