//! The one error type of sightline-report.
//!
//! Invariant: every variant names the output path it concerns, so a message is enough to find the
//! file; variants are split by whose fault it is (bad arguments from the caller vs the file system
//! or an external program). No units or frames here.

use std::io;
use std::path::PathBuf;

/// Result alias of this crate.
pub type Result<T, E = ReportError> = std::result::Result<T, E>;

/// Everything that can go wrong while writing an output. After any error, the output path is
/// untouched: either the previous file is still there, or nothing is.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// The caller passed data that cannot be written (sizes that disagree, non-finite pixels, …).
    #[error("{path}: invalid input: {message}")]
    Input {
        /// Output that was to be written.
        path: PathBuf,
        /// What was expected and what was found.
        message: String,
    },
    /// The temporary file next to the output could not be created (missing directory, no
    /// permission, read-only file system).
    #[error(
        "{path}: cannot create a temporary file in {dir} (does the directory exist and is it writable?): {source}"
    )]
    CreateTemp {
        /// Output that was to be written.
        path: PathBuf,
        /// Directory where the temporary file was to be created.
        dir: PathBuf,
        /// Underlying error.
        source: io::Error,
    },
    /// Writing, encoding, flushing or syncing the temporary file failed; it has been removed.
    #[error("{path}: {what} failed: {source}")]
    Write {
        /// Output that was to be written.
        path: PathBuf,
        /// The step that failed (e.g. "PNG encoding", "fsync").
        what: &'static str,
        /// Underlying error.
        source: io::Error,
    },
    /// The finished temporary file could not be renamed onto the output path; it has been removed.
    #[error("{path}: cannot rename the finished temporary file into place: {source}")]
    Persist {
        /// Output that was to be written.
        path: PathBuf,
        /// Underlying error.
        source: io::Error,
    },
    /// The plotting library reported an error while drawing.
    #[error("{path}: drawing the plot failed: {message}")]
    Plot {
        /// Output that was to be written.
        path: PathBuf,
        /// The plotting library's message.
        message: String,
    },
    /// An external program (ffmpeg) failed.
    #[error("{path}: {program} failed ({status}); its error output: {stderr}")]
    External {
        /// Output that was to be written.
        path: PathBuf,
        /// Program that was run.
        program: String,
        /// Exit status as text.
        status: String,
        /// Last part of its standard error.
        stderr: String,
    },
}

impl ReportError {
    /// Shorthand for [`ReportError::Input`].
    pub(crate) fn input(path: &std::path::Path, message: impl Into<String>) -> Self {
        ReportError::Input {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    /// The output path this error concerns.
    pub fn path(&self) -> &std::path::Path {
        match self {
            ReportError::Input { path, .. }
            | ReportError::CreateTemp { path, .. }
            | ReportError::Write { path, .. }
            | ReportError::Persist { path, .. }
            | ReportError::Plot { path, .. }
            | ReportError::External { path, .. } => path,
        }
    }
}
