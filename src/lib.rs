//! # sightline — what can a person standing here see through the smoke?
//!
//! The library behind the `sightline` command: a scene file ([`scene`]) is validated once into
//! a [`scene::Plan`], and a job ([`run`]) opens the CFD case, builds the ray table once for the
//! fixed camera and streams every selected frame through it, writing images, arrays, per-frame
//! numbers, plots and a summary. The physics lives in the workspace crates: `sightline-field`
//! (mesh model), `sightline-input` (readers), `sightline-render` (optics, camera, traversal,
//! ray table, compositing), `sightline-analysis` (statistics), `sightline-report` (writers).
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
//! let plan = sightline::Plan::from_str(&scene, Path::new("scene.toml")).unwrap();
//! let summary = sightline::render(&plan, true).unwrap();
//! assert_eq!(summary.frames, 1);
//! let csv = std::fs::read_to_string(out.join("frames.csv")).unwrap();
//! assert!(csv.starts_with("frame,time_s,mean_opacity,std_opacity,obscured_fraction"));
//! # std::fs::remove_dir_all(&out).ok();
//! ```
#![deny(missing_docs)]

pub mod error;
pub mod figures;
pub mod frames;
pub mod inspect;
pub mod key;
pub mod maps;
mod output;
pub mod run;
pub mod scene;
mod tables;

pub use error::{RunError, SceneError};
pub use run::{render, render_case, RunSummary};
pub use scene::Plan;
