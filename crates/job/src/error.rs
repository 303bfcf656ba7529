//! Errors of a job, by whose fault: a setting of the plan (named by its key, as the scene file
//! spells it), the CFD data, the ray table, the optics of a frame, or a sink.
use std::path::PathBuf;
use thiserror::Error;

/// Why a job failed.
#[derive(Debug, Error)]
pub enum JobError {
    /// A setting that is impossible, or that the case cannot satisfy. `origin` names where the
    /// settings came from (the scene file) when known.
    #[error("{}key `{key}`: {message}", origin.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default())]
    Setting {
        /// The scene file, if the plan came from one.
        origin: Option<PathBuf>,
        /// The key, as a scene file spells it (`camera.eye`, `map[0] (exit)`).
        key: String,
        /// What is wrong and what to do.
        message: String,
    },
    /// Reading the CFD data.
    #[error(transparent)]
    Input(#[from] sightline_input::InputError),
    /// Building or applying a ray table.
    #[error(transparent)]
    Table(#[from] sightline_render::table::TableError),
    /// Optics on a frame.
    #[error("{file}: frame at t = {time_s} s: {source}")]
    Optics {
        /// Source files.
        file: String,
        /// Frame time (s).
        time_s: f64,
        /// Why.
        #[source]
        source: sightline_render::optics::OpticsError,
    },
    /// A sink could not take the results (writing files, a closed connection).
    #[error(transparent)]
    Sink(Box<dyn std::error::Error + Send + Sync>),
}

impl JobError {
    /// A [`JobError::Setting`].
    pub fn setting(origin: Option<&std::path::Path>, key: impl Into<String>, message: impl Into<String>) -> JobError {
        JobError::Setting {
            origin: origin.map(|p| p.to_path_buf()),
            key: key.into(),
            message: message.into(),
        }
    }
}
