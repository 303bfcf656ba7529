//! Fortran unformatted sequential records, read by seeking.
//!
//! Role: the one place that touches FDS binary bytes: open a file (turning "not found" into
//! [`InputError::Missing`]), read a byte range that must lie inside the file, and read one record
//! (4-byte length, payload, the same 4-byte length) checking both markers.
//!
//! Invariants: nothing is allocated before the requested range has been checked against the file
//! length; every error names the file and the byte offset. Byte order is detected from the first
//! marker of each file (little-endian in every real file seen; big-endian accepted).
use crate::error::{InputError, Place};
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// Byte order of a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Endian {
    /// Little-endian (all real FDS output seen).
    Little,
    /// Big-endian.
    Big,
}

impl Endian {
    /// Reads an i32 from 4 bytes.
    pub fn i32(self, b: [u8; 4]) -> i32 {
        match self {
            Endian::Little => i32::from_le_bytes(b),
            Endian::Big => i32::from_be_bytes(b),
        }
    }
    /// Reads an f32 from 4 bytes.
    pub fn f32(self, b: [u8; 4]) -> f32 {
        match self {
            Endian::Little => f32::from_le_bytes(b),
            Endian::Big => f32::from_be_bytes(b),
        }
    }
    /// Detects the byte order from a first marker that must equal `expected`.
    pub fn detect(b: [u8; 4], expected: i32) -> Option<Endian> {
        if i32::from_le_bytes(b) == expected {
            Some(Endian::Little)
        } else if i32::from_be_bytes(b) == expected {
            Some(Endian::Big)
        } else {
            None
        }
    }
}

/// Reads i32 number `k` of a byte slice (caller guarantees length).
pub fn word_i32(e: Endian, b: &[u8], k: usize) -> i32 {
    let mut w = [0u8; 4];
    if let Some(s) = b.get(4 * k..4 * k + 4) {
        w.copy_from_slice(s);
    }
    e.i32(w)
}

/// Reads f32 number `k` of a byte slice (caller guarantees length).
pub fn word_f32(e: Endian, b: &[u8], k: usize) -> f32 {
    let mut w = [0u8; 4];
    if let Some(s) = b.get(4 * k..4 * k + 4) {
        w.copy_from_slice(s);
    }
    e.f32(w)
}

/// Where a data file was named (for [`InputError::Missing`]).
#[derive(Debug, Clone, PartialEq)]
pub struct NamedBy {
    /// The `.smv`.
    pub file: PathBuf,
    /// Its line.
    pub line: usize,
}

/// An open binary file with its length.
pub struct BinFile {
    /// The file path.
    pub path: PathBuf,
    file: File,
    /// Length in bytes.
    pub len: u64,
}

impl BinFile {
    /// Opens `path`; a file that does not exist becomes [`InputError::Missing`] naming the `.smv`
    /// line that names it.
    pub fn open(path: &Path, named_by: Option<&NamedBy>) -> Result<BinFile, InputError> {
        let file = match File::open(path) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(match named_by {
                    Some(nb) => missing(path, nb),
                    None => InputError::io(path, e),
                })
            }
            Err(e) => return Err(InputError::io(path, e)),
        };
        let len = file.metadata().map_err(|e| InputError::io(path, e))?.len();
        Ok(BinFile {
            path: path.to_path_buf(),
            file,
            len,
        })
    }

    /// The byte order of a Fortran record file whose first record marker must be `expected`
    /// (every FDS binary starts with a record of known size); an error naming `kind` (e.g. "an
    /// FDS slice file") and `what_record` (what that first record holds) otherwise.
    pub fn detect_endian(&mut self, expected: i32, kind: &str, what_record: &str) -> Result<Endian, InputError> {
        let mut first = [0u8; 4];
        self.read_at(0, &mut first, &format!("the header of {kind}"))?;
        Endian::detect(first, expected).ok_or_else(|| {
            InputError::malformed(
                &self.path,
                Place::Offset(0),
                format!(
                    "not {kind}: the first record marker is {}, expected {expected} ({what_record})",
                    i32::from_le_bytes(first)
                ),
            )
        })
    }

    /// Reads `buf.len()` bytes at `offset`; a range past the end is a truncation error naming
    /// `what`.
    pub fn read_at(&mut self, offset: u64, buf: &mut [u8], what: &str) -> Result<(), InputError> {
        let end = offset.checked_add(buf.len() as u64);
        if end.is_none_or(|e| e > self.len) {
            return Err(InputError::malformed(
                &self.path,
                Place::Offset(offset),
                format!(
                    "{what} needs {} bytes here but the file ends at byte {}; the file is truncated (a run still writing, or a crashed run)",
                    buf.len(),
                    self.len
                ),
            ));
        }
        self.file
            .seek(SeekFrom::Start(offset))
            .and_then(|_| self.file.read_exact(buf))
            .map_err(|e| InputError::io(&self.path, e))
    }

    /// Reads a 4-byte record marker at `offset` and checks it is `expected` (when given), not
    /// negative, and that the record fits the file. Returns the payload length.
    pub fn marker(&mut self, e: Endian, offset: u64, expected: Option<u32>, what: &str) -> Result<u32, InputError> {
        let mut b = [0u8; 4];
        self.read_at(offset, &mut b, &format!("the record marker of {what}"))?;
        let m = e.i32(b);
        if m < 0 {
            return Err(InputError::Unsupported {
                path: self.path.clone(),
                place: Place::Offset(offset),
                message: format!(
                    "negative record marker {m} at {what}: a Fortran sub-record (records over 2 GiB) or a corrupt file"
                ),
            });
        }
        if let Some(x) = expected {
            if m as u32 != x {
                return Err(InputError::malformed(
                    &self.path,
                    Place::Offset(offset),
                    format!("record-length mismatch: {what} should be a {x}-byte record but its marker says {m} bytes"),
                ));
            }
        }
        let end = offset.saturating_add(8).saturating_add(m as u64);
        if end > self.len {
            return Err(InputError::malformed(
                &self.path,
                Place::Offset(offset),
                format!(
                    "{what}: the record marker claims {m} bytes (record ends at byte {end}) but the file has only {} bytes; truncated file or bad header",
                    self.len
                ),
            ));
        }
        Ok(m as u32)
    }

    /// Reads one whole record at `offset` into `buf` (resized to the payload length, which must
    /// equal `expected` when given). Returns the offset after the record.
    pub fn record(
        &mut self,
        e: Endian,
        offset: u64,
        expected: Option<u32>,
        what: &str,
        buf: &mut Vec<u8>,
    ) -> Result<u64, InputError> {
        let m = self.marker(e, offset, expected, what)?;
        buf.clear();
        buf.resize(m as usize + 4, 0);
        self.read_at(offset + 4, buf, what)?;
        let tail = [
            buf[m as usize],
            buf[m as usize + 1],
            buf[m as usize + 2],
            buf[m as usize + 3],
        ];
        let m2 = e.i32(tail);
        if m2 != m as i32 {
            return Err(InputError::malformed(
                &self.path,
                Place::Offset(offset + 4 + m as u64),
                format!("record-length mismatch: {what} starts with marker {m} but ends with marker {m2}"),
            ));
        }
        buf.truncate(m as usize);
        Ok(offset + 8 + m as u64)
    }
}

/// The [`InputError::Missing`] for a data file.
pub fn missing(path: &Path, nb: &NamedBy) -> InputError {
    InputError::Missing {
        path: path.to_path_buf(),
        named_by: nb.file.clone(),
        place: Place::Line(nb.line),
        hint: "copy the file next to the .smv, or set missing_mesh_as_clear (treat that mesh as smoke-free)"
            .to_string(),
    }
}
