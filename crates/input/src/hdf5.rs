//! The one door to HDF5 files (Fluent CFF, CGNS/HDF5): a file opened read-only, objects named
//! by their paths, attributes as integers or text, datasets read whole after their claimed size
//! has been checked.
//!
//! Role: wraps the pure-Rust `hdf5-pure` crate so that no other module sees it (no C libhdf5:
//! the build needs no system library, and the readers are fuzzed through this module alone).
//!
//! Invariants: before a dataset is read, its element count is checked against the caller's
//! limit, its stored bytes against the file's length (at most [`MAX_INFLATION`] times the file
//! for a compressed dataset), its chunks against [`MAX_CHUNK_BYTES`], and the values it becomes
//! are charged to the run's budget; an object that is missing, of the wrong type or damaged is
//! an [`InputError`] naming the file and the HDF5 path. Nothing here panics on a file's bytes.
//! Units: whatever the file stores (the callers give them meaning).
use crate::{InputError, Limits, Place, Reservation};
use hdf5_pure::{AttrValue, DType, File};
use std::path::{Path, PathBuf};

/// The 8 bytes every HDF5 file starts with (at offset 0, 512, 1024, … for a user block).
pub(crate) const MAGIC: [u8; 8] = *b"\x89HDF\r\n\x1a\n";

/// Largest ratio of a compressed dataset's values to the file's bytes (deflate reaches ~1032:1).
pub(crate) const MAX_INFLATION: u64 = 1100;

/// Largest chunk (bytes) a dataset may declare: far above what CFD writers use (Fluent writes
/// one chunk per section, CGNS contiguous arrays), small enough to be allocated safely.
pub(crate) const MAX_CHUNK_BYTES: u64 = 1 << 30;

/// True when `head` (a file's first bytes) is an HDF5 file at offset 0.
pub(crate) fn is_hdf5(head: &[u8]) -> bool {
    head.len() >= 8 && head[..8] == MAGIC
}

/// An HDF5 file opened for reading.
pub(crate) struct H5 {
    file: File,
    path: PathBuf,
    len: u64,
}

/// The values of an integer or text attribute.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Attr {
    /// Integers (any width, signed or not, within i64).
    Ints(Vec<i64>),
    /// Floating point.
    Floats(Vec<f64>),
    /// Text.
    Text(Vec<String>),
    /// A type these readers do not use.
    Other,
}

fn attr_of(v: AttrValue) -> Attr {
    use AttrValue as A;
    let ints = |v: Vec<i64>| Attr::Ints(v);
    match v {
        A::I8(x) => ints(vec![x as i64]),
        A::I16(x) => ints(vec![x as i64]),
        A::I32(x) => ints(vec![x as i64]),
        A::I64(x) => ints(vec![x]),
        A::U8(x) => ints(vec![x as i64]),
        A::U16(x) => ints(vec![x as i64]),
        A::U32(x) => ints(vec![x as i64]),
        A::U64(x) => i64::try_from(x).map_or(Attr::Other, |x| ints(vec![x])),
        A::I8Array(v) => ints(v.into_iter().map(i64::from).collect()),
        A::I16Array(v) => ints(v.into_iter().map(i64::from).collect()),
        A::I32Array(v) => ints(v.into_iter().map(i64::from).collect()),
        A::I64Array(v) => ints(v),
        A::U8Array(v) => ints(v.into_iter().map(i64::from).collect()),
        A::U16Array(v) => ints(v.into_iter().map(i64::from).collect()),
        A::U32Array(v) => ints(v.into_iter().map(i64::from).collect()),
        A::U64Array(v) => v
            .into_iter()
            .map(|x| i64::try_from(x).ok())
            .collect::<Option<Vec<_>>>()
            .map_or(Attr::Other, ints),
        A::F32(x) => Attr::Floats(vec![x as f64]),
        A::F64(x) => Attr::Floats(vec![x]),
        A::F32Array(v) => Attr::Floats(v.into_iter().map(f64::from).collect()),
        A::F64Array(v) => Attr::Floats(v),
        A::String(s) | A::AsciiString(s) => Attr::Text(vec![s]),
        A::StringSized { value, .. } | A::AsciiStringSized { value, .. } => Attr::Text(vec![value]),
        A::StringArray(v) | A::AsciiStringArray(v) => Attr::Text(v),
        A::StringArraySized { values, .. } | A::AsciiStringArraySized { values, .. } => Attr::Text(values),
        _ => Attr::Other,
    }
}

/// Bytes of one element of a numeric type, `None` for the others.
fn numeric_size(t: &DType) -> Option<u64> {
    Some(match t {
        DType::I8 | DType::U8 => 1,
        DType::I16 | DType::U16 => 2,
        DType::I32 | DType::U32 | DType::F32 => 4,
        DType::I64 | DType::U64 | DType::F64 => 8,
        _ => return None,
    })
}

impl H5 {
    /// Opens `path` (metadata and data read on demand, so only what is asked is held).
    pub(crate) fn open(path: &Path) -> Result<H5, InputError> {
        let len = std::fs::metadata(path).map_err(|e| InputError::io(path, e))?.len();
        let mut head = [0u8; 8];
        {
            use std::io::Read;
            let mut f = std::fs::File::open(path).map_err(|e| InputError::io(path, e))?;
            let n = f.read(&mut head).map_err(|e| InputError::io(path, e))?;
            if !is_hdf5(&head[..n]) {
                return Err(InputError::malformed(
                    path,
                    Place::Offset(0),
                    "not an HDF5 file (it does not start with the HDF5 signature)",
                ));
            }
        }
        let file = File::open_streaming(path).map_err(|e| Self::error(path, "/", &e))?;
        Ok(H5 {
            file,
            path: path.to_path_buf(),
            len,
        })
    }

    /// An HDF5 file held in memory (`path` names it in messages); for tests and fuzzing.
    pub(crate) fn from_bytes(path: &Path, bytes: Vec<u8>) -> Result<H5, InputError> {
        if !is_hdf5(&bytes) {
            return Err(InputError::malformed(
                path,
                Place::Offset(0),
                "not an HDF5 file (it does not start with the HDF5 signature)",
            ));
        }
        let len = bytes.len() as u64;
        let file = File::from_bytes(bytes).map_err(|e| Self::error(path, "/", &e))?;
        Ok(H5 {
            file,
            path: path.to_path_buf(),
            len,
        })
    }

    /// The file's path (for messages).
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    fn error(path: &Path, object: &str, e: &hdf5_pure::Error) -> InputError {
        let text = e.to_string();
        if text.contains("version") {
            return InputError::Unsupported {
                path: path.to_path_buf(),
                place: Place::File,
                message: format!(
                    "HDF5 object '{object}' uses a format version this reader does not know ({text}); \
                     files of HDF5 2.0's newest format (libver 'latest') can be rewritten readable with \
                     `h5repack` or with h5py's libver=('earliest', 'v114')"
                ),
            };
        }
        InputError::malformed(
            path,
            Place::File,
            format!(
                "HDF5 object '{object}' cannot be read ({e}); the file is damaged or truncated \
                 (if h5dump reads it, it uses an HDF5 layout this reader lacks: rewrite it with h5repack)"
            ),
        )
    }

    /// A malformed-file error about `object`.
    pub(crate) fn bad(&self, object: &str, message: impl std::fmt::Display) -> InputError {
        InputError::malformed(&self.path, Place::File, format!("HDF5 object '{object}': {message}"))
    }

    fn err(&self, object: &str, e: &hdf5_pure::Error) -> InputError {
        Self::error(&self.path, object, e)
    }

    /// True when `object` is a group.
    pub(crate) fn is_group(&self, object: &str) -> bool {
        self.file.group(object).is_ok()
    }

    /// True when `object` is a dataset.
    pub(crate) fn is_dataset(&self, object: &str) -> bool {
        self.file.dataset(object).is_ok()
    }

    /// The groups and the datasets directly under the group `object`, each sorted by name.
    pub(crate) fn children(&self, object: &str) -> Result<(Vec<String>, Vec<String>), InputError> {
        let g = self.file.group(object).map_err(|e| self.err(object, &e))?;
        let mut groups = g.groups().map_err(|e| self.err(object, &e))?;
        let mut sets = g.datasets().map_err(|e| self.err(object, &e))?;
        groups.sort();
        sets.sort();
        Ok((groups, sets))
    }

    /// The attribute `name` of the group or dataset `object`, if it has one.
    pub(crate) fn attr(&self, object: &str, name: &str) -> Result<Option<Attr>, InputError> {
        let attrs = if let Ok(g) = self.file.group(object) {
            g.attrs()
        } else {
            let d = self.file.dataset(object).map_err(|e| self.err(object, &e))?;
            d.attrs()
        }
        .map_err(|e| self.err(object, &e))?;
        Ok(attrs.into_iter().find(|(k, _)| k == name).map(|(_, v)| attr_of(v)))
    }

    /// The integer attribute `name` of `object` (its first value), an error when absent.
    pub(crate) fn attr_int(&self, object: &str, name: &str) -> Result<i64, InputError> {
        match self.attr(object, name)? {
            Some(Attr::Ints(v)) if !v.is_empty() => Ok(v[0]),
            Some(_) => Err(self.bad(object, format!("attribute '{name}' is not an integer"))),
            None => Err(self.bad(object, format!("attribute '{name}' is missing"))),
        }
    }

    /// The shape of the dataset `object`.
    pub(crate) fn shape(&self, object: &str) -> Result<Vec<u64>, InputError> {
        let d = self.file.dataset(object).map_err(|e| self.err(object, &e))?;
        d.shape().map_err(|e| self.err(object, &e))
    }

    /// Checks a numeric dataset before it is read: at most `limit` elements, bytes that the file
    /// can hold, chunks of a sane size; charges `out_bytes` per element to `ledger`. Returns the
    /// dataset, its shape and its element count.
    fn check(
        &self,
        object: &str,
        limit: u64,
        out_bytes: u64,
        limits: &Limits,
        ledger: &Reservation,
    ) -> Result<(hdf5_pure::Dataset, Vec<u64>, usize), InputError> {
        let d = self.file.dataset(object).map_err(|e| self.err(object, &e))?;
        let shape = d.shape().map_err(|e| self.err(object, &e))?;
        let t = d.dtype().map_err(|e| self.err(object, &e))?;
        let size = numeric_size(&t).ok_or_else(|| self.bad(object, format!("holds {t}, not numbers")))?;
        let n = shape
            .iter()
            .try_fold(1u64, |a, &s| a.checked_mul(s))
            .unwrap_or(u64::MAX);
        let filtered = !d.filters().is_empty();
        let room = if filtered {
            self.len.saturating_mul(MAX_INFLATION)
        } else {
            self.len
        };
        if n > limit {
            return Err(InputError::Limit {
                path: self.path.clone(),
                place: Place::File,
                message: format!("HDF5 dataset '{object}' claims {n} values"),
                limit,
            });
        }
        if n.saturating_mul(size) > room {
            return Err(self.bad(
                object,
                format!(
                    "claims {n} values of {size} bytes but the file has {} bytes: it is truncated or its header is wrong",
                    self.len
                ),
            ));
        }
        if let Some(chunk) = d.chunk_shape().map_err(|e| self.err(object, &e))? {
            let c = chunk
                .iter()
                .try_fold(size, |a, &s| a.checked_mul(s))
                .unwrap_or(u64::MAX);
            if c > MAX_CHUNK_BYTES {
                return Err(self.bad(object, format!("declares chunks of {c} bytes")));
            }
        }
        let n = usize::try_from(n).map_err(|_| self.bad(object, "too many values"))?;
        limits.grow(
            ledger,
            &self.path,
            Place::File,
            (n as u64).saturating_mul(out_bytes.max(size)),
            &format!("HDF5 dataset '{object}' ({n} values)"),
        )?;
        Ok((d, shape, n))
    }

    /// Reads the numeric dataset `object` as `f64` (at most `limit` values), with its shape.
    pub(crate) fn read_f64(
        &self,
        object: &str,
        limit: u64,
        limits: &Limits,
        ledger: &Reservation,
    ) -> Result<(Vec<f64>, Vec<u64>), InputError> {
        let (d, shape, n) = self.check(object, limit, 8, limits, ledger)?;
        let v = d.read_f64().map_err(|e| self.err(object, &e))?;
        if v.len() != n {
            return Err(self.bad(object, format!("{} values read where its shape says {n}", v.len())));
        }
        Ok((v, shape))
    }

    /// Reads the integer dataset `object` as `i64` (at most `limit` values), with its shape.
    pub(crate) fn read_i64(
        &self,
        object: &str,
        limit: u64,
        limits: &Limits,
        ledger: &Reservation,
    ) -> Result<(Vec<i64>, Vec<u64>), InputError> {
        let (d, shape, n) = self.check(object, limit, 8, limits, ledger)?;
        let t = d.dtype().map_err(|e| self.err(object, &e))?;
        if matches!(t, DType::F32 | DType::F64) {
            return Err(self.bad(object, format!("holds {t}, not integers")));
        }
        let v = if matches!(t, DType::U64) {
            d.read_u64()
                .map_err(|e| self.err(object, &e))?
                .into_iter()
                .map(|x| i64::try_from(x).unwrap_or(i64::MAX))
                .collect()
        } else {
            d.read_i64().map_err(|e| self.err(object, &e))?
        };
        if v.len() != n {
            return Err(self.bad(object, format!("{} values read where its shape says {n}", v.len())));
        }
        Ok((v, shape))
    }

    /// Reads the small text dataset `object` (fixed or variable length strings, or bytes read
    /// as text), at most `max_bytes` of storage.
    pub(crate) fn read_text(&self, object: &str, max_bytes: u64) -> Result<Vec<String>, InputError> {
        let d = self.file.dataset(object).map_err(|e| self.err(object, &e))?;
        let shape = d.shape().map_err(|e| self.err(object, &e))?;
        let size = d.element_size().map_err(|e| self.err(object, &e))?;
        let n = shape
            .iter()
            .try_fold(1u64, |a, &s| a.checked_mul(s))
            .unwrap_or(u64::MAX);
        let bytes = n.saturating_mul(size.max(1));
        let room = if d.filters().is_empty() {
            self.len
        } else {
            self.len.saturating_mul(MAX_INFLATION)
        };
        if bytes > max_bytes || bytes > room {
            return Err(self.bad(
                object,
                format!("a text of {bytes} bytes is more than expected here ({max_bytes} at most)"),
            ));
        }
        let t = d.dtype().map_err(|e| self.err(object, &e))?;
        match t {
            DType::String | DType::VariableLengthString => d.read_string().map_err(|e| self.err(object, &e)),
            DType::I8 | DType::U8 => {
                // Bytes as text (CGNS `C1` data): NULs kept, for the callers that cut the
                // bytes into fixed-width names; they trim them.
                let raw = d.read_raw().map_err(|e| self.err(object, &e))?;
                Ok(vec![String::from_utf8_lossy(&raw).into_owned()])
            }
            other => Err(self.bad(object, format!("holds {other}, not text"))),
        }
    }
}
