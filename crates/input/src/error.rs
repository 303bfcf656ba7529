//! The one error type of the input crate, split by whose fault it is, and the limits on what a
//! header may claim and on the memory a run may take.
use crate::budget::{human_bytes, Budget, Reservation};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Limits checked before any allocation a file header asks for, and the run's memory budget.
///
/// One `Limits` (and so one [`Budget`]) per run: clones share the budget, so every reader of
/// the run charges the same counter. Built with [`Limits::default`] and the `with_*` methods:
///
/// ```
/// use sightline_input::Limits;
/// let limits = Limits::default().with_memory_limit(8 << 30); // --memory-limit 8G
/// assert_eq!(limits.memory_budget_bytes(), 8 << 30);
/// let per_file = Limits::default().with_max_values(1 << 20).with_max_mesh_items(1 << 20);
/// assert_eq!(per_file.max_values, 1 << 20);
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Limits {
    /// Largest number of values one frame (or one array) may hold.
    pub max_values: u64,
    /// Largest number of cells, nodes, points or faces in a mesh.
    pub max_mesh_items: u64,
    /// The memory budget of the run, charged by every reader before it allocates: meshes
    /// (cells summed over all meshes, node/face/point arrays), decompressed bytes, arrays and
    /// frame buffers. Default: [`Budget::from_system`] (half of what the process may use).
    pub budget: Budget,
}

impl Default for Limits {
    fn default() -> Self {
        // 2^28 values is 1 GiB of f32 per frame: far above any case this tool is meant for.
        Limits {
            max_values: 1 << 28,
            max_mesh_items: 1 << 28,
            budget: Budget::from_system(),
        }
    }
}

impl Limits {
    /// These limits with a fresh memory budget of `bytes` (what `--memory-limit` sets).
    pub fn with_memory_limit(self, bytes: u64) -> Self {
        self.with_budget(Budget::new(bytes))
    }

    /// These limits charging `budget` (to share one budget with other parts of a run, such as
    /// the ray table).
    pub fn with_budget(mut self, budget: Budget) -> Self {
        self.budget = budget;
        self
    }

    /// These limits with `max_values` set.
    pub fn with_max_values(mut self, n: u64) -> Self {
        self.max_values = n;
        self
    }

    /// These limits with `max_mesh_items` set.
    pub fn with_max_mesh_items(mut self, n: u64) -> Self {
        self.max_mesh_items = n;
        self
    }

    /// The memory budget's limit, bytes.
    pub fn memory_budget_bytes(&self) -> u64 {
        self.budget.limit()
    }

    /// Charges `bytes` for `what` (read from `path` at `place`) to the run's budget, before
    /// allocating them; the bytes return when the reservation is dropped. An
    /// [`InputError::Budget`] naming the file, the request and the budget otherwise.
    pub fn reserve(&self, path: &Path, place: Place, bytes: u64, what: &str) -> Result<Reservation, InputError> {
        let r = self.budget.reservation();
        self.grow(&r, path, place, bytes, what)?;
        Ok(r)
    }

    /// Charges `bytes` more to `r` (see [`Limits::reserve`]).
    pub fn grow(&self, r: &Reservation, path: &Path, place: Place, bytes: u64, what: &str) -> Result<(), InputError> {
        r.grow(bytes).map_err(|e| InputError::Budget {
            path: path.to_path_buf(),
            place,
            what: what.to_string(),
            requested: e.requested,
            used: e.used,
            limit: e.limit,
        })
    }
}

/// Where in a file something went wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// 1-based line of a text file.
    Line(usize),
    /// Byte offset of a binary file.
    Offset(u64),
    /// The whole file.
    File,
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Place::Line(l) => write!(f, "line {l}"),
            Place::Offset(o) => write!(f, "byte offset {o}"),
            Place::File => write!(f, "file"),
        }
    }
}

/// Why input could not be read.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum InputError {
    /// The file could not be opened or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A file the case names does not exist.
    #[error("{path}: missing; it is named by {named_by} ({place}). {hint}")]
    Missing {
        /// The missing file.
        path: PathBuf,
        /// The file that names it.
        named_by: PathBuf,
        /// Where it is named.
        place: Place,
        /// What the user can do.
        hint: String,
    },
    /// The file's contents are malformed: the user's data is at fault.
    #[error("{path}, {place}: {message}")]
    Malformed {
        /// The file.
        path: PathBuf,
        /// Where.
        place: Place,
        /// What is wrong: expected vs found.
        message: String,
    },
    /// The file is well-formed but uses something sightline does not read.
    #[error("{path}, {place}: not supported: {message}")]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// Where.
        place: Place,
        /// What is not supported.
        message: String,
    },
    /// A header claims more than the file holds or more than the limits allow.
    #[error("{path}, {place}: {message} (limit {limit})")]
    Limit {
        /// The file.
        path: PathBuf,
        /// Where.
        place: Place,
        /// What was claimed.
        message: String,
        /// The limit that was exceeded.
        limit: u64,
    },
    /// Reading would take more memory than the run's budget has left (the data may be fine:
    /// the machine, or the limit the user set, is too small for it).
    #[error(
        "{path}, {place}: {what} needs {} but the memory budget is {} ({} already in use); raise --memory-limit or use a coarser output",
        human_bytes(*.requested),
        human_bytes(*.limit),
        human_bytes(*.used)
    )]
    Budget {
        /// The file.
        path: PathBuf,
        /// Where its claim is.
        place: Place,
        /// What needs the memory, e.g. `mesh 3 ('MESH_03', 600 x 600 x 600 cells)`.
        what: String,
        /// Bytes asked for.
        requested: u64,
        /// Bytes already charged to the budget.
        used: u64,
        /// The budget (bytes).
        limit: u64,
    },
    /// The caller asked for something the case does not have (an unknown quantity, a field
    /// name that does not exist).
    #[error("{message}")]
    Request {
        /// What was asked and what exists.
        message: String,
    },
    /// The pieces read are inconsistent as a mesh.
    #[error("{path}: {source}")]
    Mesh {
        /// The file (or case folder).
        path: PathBuf,
        /// What is inconsistent.
        #[source]
        source: sightline_field::FieldError,
    },
}

impl InputError {
    /// Shorthand for [`InputError::Malformed`].
    pub fn malformed(path: impl Into<PathBuf>, place: Place, message: impl Into<String>) -> Self {
        InputError::Malformed {
            path: path.into(),
            place,
            message: message.into(),
        }
    }
    /// The error for asking a source of `frames` frames for frame `index`.
    pub fn no_frame(source: &str, index: usize, frames: usize) -> Self {
        InputError::Request {
            message: format!("{source}: frame {index} requested but there are {frames}"),
        }
    }

    /// Checks a count a header claims, before anything is allocated: at most `limit`, and `n`
    /// items of at least `min_bytes` each must fit in the `left` bytes that remain after
    /// `place`. Returns the count as `usize`.
    pub fn check_claim(
        path: &std::path::Path,
        place: Place,
        n: u64,
        min_bytes: u64,
        left: u64,
        limit: u64,
        what: &str,
    ) -> Result<usize, InputError> {
        if n > limit {
            return Err(InputError::Limit {
                path: path.to_path_buf(),
                place,
                message: format!("the file claims {n} {what}"),
                limit,
            });
        }
        if n.saturating_mul(min_bytes) > left {
            return Err(InputError::malformed(
                path,
                place,
                format!(
                    "the file claims {n} {what} ({} bytes at least) but only {left} bytes are left: the file is truncated or its count is wrong",
                    n.saturating_mul(min_bytes)
                ),
            ));
        }
        usize::try_from(n).map_err(|_| InputError::malformed(path, place, format!("{n} {what} do not fit in memory")))
    }

    /// Shorthand for [`InputError::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        InputError::Io {
            path: path.into(),
            source,
        }
    }
}
