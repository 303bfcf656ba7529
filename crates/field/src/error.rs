//! Errors raised when a mesh or field is built from inconsistent parts.
//!
//! Readers turn these into their own error with the file and place; the messages here say what
//! is inconsistent and what was expected.
use thiserror::Error;

/// A mesh or field that cannot be built as given.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FieldError {
    /// Node coordinates along an axis are not finite and strictly increasing.
    #[error("mesh '{mesh}': {axis} node coordinates must be finite and strictly increasing (node {index}: {value})")]
    NodesNotIncreasing {
        /// Mesh name.
        mesh: String,
        /// Axis name, `x`, `y` or `z`.
        axis: char,
        /// Offending node index.
        index: usize,
        /// Offending coordinate (m).
        value: f64,
    },
    /// An axis needs at least one cell (two nodes).
    #[error("mesh '{mesh}': the {axis} axis has {nodes} node(s); at least 2 are needed")]
    TooFewNodes {
        /// Mesh name.
        mesh: String,
        /// Axis name.
        axis: char,
        /// Node count found.
        nodes: usize,
    },
    /// The total cell or node count does not fit the `u32` ids.
    #[error("the domain has {count} {what}; at most {limit} are supported")]
    TooLarge {
        /// What was counted (cells, nodes, faces).
        what: &'static str,
        /// Count found.
        count: u64,
        /// Limit.
        limit: u64,
    },
    /// An index refers to something that does not exist.
    #[error("{what} {index} is out of range (there are {count})")]
    IndexOutOfRange {
        /// What the index points at.
        what: &'static str,
        /// Offending index.
        index: u64,
        /// Number of items.
        count: u64,
    },
    /// A frame's sample count disagrees with the domain.
    #[error("a frame has {found} values but the domain has {expected} {location} samples")]
    FrameSize {
        /// Samples found.
        found: usize,
        /// Samples expected.
        expected: usize,
        /// `cell` or `node`.
        location: &'static str,
    },
    /// Anything else that makes a mesh invalid.
    #[error("invalid mesh: {0}")]
    Invalid(String),
}
