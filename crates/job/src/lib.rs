//! # sightline-job — the sightline job as an in-memory API
//!
//! Every front-end (the `sightline` command, a viewer, the Python package, sharded runs) drives
//! this one job, and none of them computes physics:
//!
//! 1. a [`Plan`] holds the settings as typed SI values, one type per section of a scene file,
//!    built in code or by a front-end, checked once by [`Plan::check`];
//! 2. [`open`] opens a case of any format (FDS, OpenFOAM, VTK); [`inspect`] describes one as a
//!    [`CaseReport`];
//! 3. a [`Job`] picks the smoke source and frames, builds the ray tables once (per geometry
//!    state; a camera change rebuilds only the camera's) and computes a [`FrameResult`] per
//!    frame: τ and opacity (H×W f32), image statistics, visibility distance, targets, maps;
//! 4. [`Job::run`] streams the frames into a [`Sink`]: [`MemorySink`] keeps them, the folder
//!    of files is `sightline-report`'s `FolderSink`.
//!
//! Units: m, s, m²/kg; τ dimensionless; images row 0 at the top.
//!
//! ```
//! use sightline_job::{open, Job, Plan};
//! use sightline_render::camera::{Aim, Camera, Viewport};
//! let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/room_fire/data");
//! let camera = Camera::new(
//!     [0.5, 15.0, 2.0],
//!     Aim::LookAt([30.0, 15.0, 2.0]),
//!     [0.0, 0.0, 1.0],
//!     Viewport::Plane { distance_m: 1.0, width_m: 2.4, height_m: 1.6 },
//!     [48, 32],
//! )
//! .unwrap();
//! let mut plan = Plan::new(&data, camera);
//! plan.optics.mass_extinction_m2_per_kg = 10_000.0; // 10 m²/g
//! plan.frames = sightline_job::FrameSpec::Times { times_s: vec![240.0], interpolate: false };
//! let case = open(&plan.data, None).unwrap();
//! let job = Job::new(plan, case, None).unwrap();
//! let frame = job.frame(0).unwrap();
//! assert_eq!(frame.optical_depth.len(), 48 * 32);
//! assert!(frame.stats.mean > 0.0 && frame.stats.mean < 1.0);
//! ```
#![deny(missing_docs)]

pub mod cache;
pub mod case;
pub mod error;
pub mod frames;
pub mod frames_cache;
pub mod job;
pub mod lines_cache;
pub mod memory;
pub mod plan;
pub mod report;
pub mod result;
pub mod shard;
pub mod sink;

pub use case::{inspect, open, open_for, open_with, select_source, CaseReport, Format};
pub use error::JobError;
pub use frames::FramePick;
pub use job::{negative_values_warning, CameraView, Job, LossClocks};
pub use plan::{
    Animation, CameraSpec, DataSpec, FieldNames, FiguresSpec, FrameSpec, Look, NamedCamera, OutputSpec, Plan,
    SourceChoice, TargetSpec,
};
pub use report::RunReport;
pub use result::{FrameImages, FrameResult};
pub use shard::Shard;
pub use sightline_analysis::{BeamSpec, Facing, MapSpec, RouteSpec};
pub use sink::{
    CameraStart, Contour, FrameAlpha, FramesCacheStart, LinesCacheStart, Losses, MapLayout, MemorySink, RunEnd,
    RunStart, Sink, SinkError,
};
