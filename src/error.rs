//! Errors of the front-end: the scene file, then whatever the job says; the CLI prints the chain
//! and exits with code 2.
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

/// Why a command failed.
#[derive(Debug, Error)]
pub enum RunError {
    /// The scene file.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The job: settings the case cannot satisfy, the data, the ray table, a sink.
    #[error(transparent)]
    Job(#[from] sightline_job::JobError),
    /// Shard folders that cannot be merged.
    #[error(transparent)]
    Shard(#[from] sightline_report::ShardError),
}
