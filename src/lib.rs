//! # sightline — what can a person standing here see through the smoke?
//!
//! The front-ends of the `sightline` command over the in-memory job of `sightline-job`: a
//! scene file ([`scene`]) fills a [`Plan`]; [`render`] opens the case, runs the job and writes
//! the run as a folder of files (`sightline-report`'s `FolderSink`). The physics lives in the
//! workspace crates: `sightline-field` (mesh model), `sightline-input` (readers),
//! `sightline-render` (optics, camera, traversal, ray table, compositing), `sightline-analysis`
//! (statistics, targets, visibility distance, maps), `sightline-job` (the job), and
//! `sightline-report` (writers and the folder sink).
//!
//! ```
//! use std::path::Path;
//! let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/room_fire/data");
//! let out = std::env::temp_dir().join(format!("sightline-doc-{}", std::process::id()));
//! let scene = format!(
//!     "[data]\npath = {:?}\n[optics]\npreset = \"polystyrene\"\n\
//!      [camera]\neye = [0.5, 15.0, 2.0]\nlook_at = [30.0, 15.0, 2.0]\nresolution = [48, 32]\n\
//!      [frames]\ntimes_s = [240.0]\n[output]\ndir = {:?}\nanimation = \"none\"\n",
//!     data, out
//! );
//! let plan = sightline::scene::plan_from_str(&scene, Path::new("scene.toml")).unwrap();
//! let summary = sightline::render(&plan, true).unwrap();
//! assert_eq!(summary.frames, 1);
//! let csv = std::fs::read_to_string(out.join("frames.csv")).unwrap();
//! assert!(csv.starts_with("frame,time_s,mean_opacity,std_opacity,obscured_fraction"));
//! # std::fs::remove_dir_all(&out).ok();
//! ```
#![deny(missing_docs)]

pub mod error;
pub mod run;
pub mod scene;
pub mod view;

pub use error::{RunError, SceneError};
pub use run::{
    merge, render, render_case, render_case_with, render_shard, render_with, MergeSummary, RunOptions, RunSummary,
    ShardSummary,
};
pub use sightline_job::Plan;
