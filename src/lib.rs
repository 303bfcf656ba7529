//! # sightline — what can a person standing here see through the smoke?
//!
//! The library behind the `sightline` command: a scene file ([`scene`]) is validated once into
//! a [`scene::Plan`], and a job ([`run`]) opens the CFD case, builds the ray table once for the
//! fixed camera and streams every selected frame through it, writing images, arrays, per-frame
//! numbers, plots and a summary. The physics lives in the workspace crates: `sightline-field`
//! (mesh model), `sightline-input` (readers), `sightline-render` (optics, camera, traversal,
//! ray table, compositing), `sightline-analysis` (statistics), `sightline-report` (writers).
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
