//! Errors of a sightline run, by stage; the CLI prints the chain and exits with code 2.
use std::path::PathBuf;
use thiserror::Error;

/// A scene file that cannot be used.
#[derive(Debug, Error)]
pub enum SceneError {
    /// The scene file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The scene file.
        path: PathBuf,
        /// OS error.
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax, an unknown key or a wrong type (the message names the key and the line).
    #[error("{path}: {message}")]
    Parse {
        /// The scene file.
        path: PathBuf,
        /// What toml/serde said.
        message: String,
    },
    /// A value that is impossible.
    #[error("{path}: key `{key}`: {message}")]
    Value {
        /// The scene file.
        path: PathBuf,
        /// The key.
        key: String,
        /// What is wrong and what to do.
        message: String,
    },
}

/// Why a run failed.
#[derive(Debug, Error)]
pub enum RunError {
    /// The scene file.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// Reading the CFD data.
    #[error(transparent)]
    Input(#[from] sightline_input::InputError),
    /// Building or applying the ray table.
    #[error(transparent)]
    Table(#[from] sightline_render::table::TableError),
    /// Optics on a frame.
    #[error("{file}: frame at t = {time_s} s: {source}")]
    Optics {
        /// Source files.
        file: String,
        /// Frame time.
        time_s: f64,
        /// Why.
        #[source]
        source: sightline_render::optics::OpticsError,
    },
    /// Writing outputs.
    #[error(transparent)]
    Report(#[from] sightline_report::ReportError),
    /// Output folder problems (not inside an input folder, cannot be created).
    #[error("{path}: {message}")]
    Output {
        /// The folder.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}
