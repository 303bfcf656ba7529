//! # sightline-analysis — numbers from lines of sight
//!
//! Computation only, no I/O: what the job and every front-end report is computed here, once.
//! [`stats`] gives the statistics of one opacity image (the paper's image standard deviation
//! λ, the mean opacity, the obscured fraction); [`series`] marks the paper's points A and B on
//! λ(t); [`targets`] decides whether an exit sign or opening is visible (τ ≤ C of S = C/K);
//! [`visibility`] summarises the line-of-sight visibility distance; [`maps`] casts observer grids
//! and routes to their targets and gives τ per point and each point's time of loss; [`beams`]
//! gives the optical depth and obscuration of straight beams like FDS's beam detector;
//! [`plane`] samples a field on a plane for contours.
//!
//! Units: opacities and τ are dimensionless (opacity in 0..1); times in s; lengths in m.
//!
//! ```
//! use sightline_analysis::{peak_and_dip, ImageStats};
//! let s = ImageStats::of(&[0.0, 0.5, 1.0], 0.5);
//! assert_eq!(s.mean, 0.5);
//! assert!((s.std_dev - 0.5).abs() < 1e-12); // N − 1 in the denominator
//! assert!((s.obscured_fraction - 2.0 / 3.0).abs() < 1e-12);
//! let (a, b) = peak_and_dip(&[0.0, 5.0, 10.0], &[0.1, 0.4, 0.2]).unwrap();
//! assert_eq!((a.time_s, b.unwrap().time_s), (5.0, 10.0));
//! ```
#![deny(missing_docs)]

pub mod beams;
pub mod maps;
pub mod plane;
pub mod series;
pub mod stats;
pub mod targets;
pub mod visibility;

pub use beams::{BeamResult, BeamSpec, BeamView};
pub use maps::{LossClock, MapFrame, MapGrid, MapSpec, MapView, Observers, PointState, RouteSpec, RouteView};
pub use plane::PlaneSample;
pub use series::{peak_and_dip, Mark};
pub use stats::ImageStats;
pub use targets::{Facing, TargetResult};
pub use visibility::LineOfSight;
