//! NumPy `.npy` writers (format version 1.0) for images and other arrays.
//!
//! Invariant: the array is little-endian (`<f4` or `<f8`), C order (last index fastest),
//! `fortran_order: False`; the header dict is written in NumPy's own key order and padded with
//! spaces to a multiple of 64 bytes ending in `\n`, exactly as `numpy.save` does, so the bytes
//! depend only on shape and data (and equal what `numpy.save` writes for the same array). For images the shape is (H, W) with row 0 at the top of the
//! picture. Values are stored as given (no unit conversion).
//!
//! The header is written here rather than through `ndarray-npy`: the format is a fixed 10-byte
//! preamble plus one Python-literal line, and this crate takes plain slices, so pulling in
//! `ndarray` only to build a view would add a dependency without removing any code worth having.
//! The tests read the files back with `ndarray-npy` (and NumPy when present) as independent truth.

use std::path::Path;

use crate::atomic::atomic_write_as;
use crate::error::{ReportError, Result};

/// Element types that can be written to `.npy`.
trait NpyElem: Copy {
    const DESCR: &'static str;
    fn put(self, out: &mut Vec<u8>);
}
impl NpyElem for f32 {
    const DESCR: &'static str = "<f4";
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}
impl NpyElem for f64 {
    const DESCR: &'static str = "<f8";
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

/// The complete NPY v1.0 header (magic, version, length, dict, padding) for `descr` and `shape`.
/// Returns `None` if the dict would not fit the 16-bit header length of version 1.0.
fn header(descr: &str, shape: &[usize]) -> Option<Vec<u8>> {
    let dims = match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")
        ),
    };
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {dims}, }}");
    // NumPy (>= 1.23) leaves room for the first axis to grow to 21 digits in place; copy that so
    // the bytes equal `numpy.save`'s.
    if let Some(first) = shape.first() {
        let digits = first.to_string().len();
        dict.push_str(&" ".repeat(21usize.saturating_sub(digits)));
    }
    // 6 magic + 2 version + 2 length bytes, then dict, spaces and '\n' up to a multiple of 64.
    let unpadded = 10 + dict.len() + 1;
    let total = unpadded.div_ceil(64) * 64;
    dict.push_str(&" ".repeat(total - unpadded));
    dict.push('\n');
    let len = u16::try_from(dict.len()).ok()?;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&len.to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    Some(out)
}

fn write_npy<T: NpyElem>(path: &Path, shape: &[usize], data: &[T]) -> Result<()> {
    let count = shape.iter().try_fold(1usize, |acc, &d| acc.checked_mul(d));
    match count {
        Some(n) if n == data.len() => {}
        Some(n) => {
            return Err(ReportError::input(
                path,
                format!("NPY shape {shape:?} needs {n} values, but {} were given", data.len()),
            ))
        }
        None => return Err(ReportError::input(path, format!("NPY shape {shape:?} overflows usize"))),
    }
    let head = header(T::DESCR, shape)
        .ok_or_else(|| ReportError::input(path, format!("NPY shape {shape:?} is too long for a v1.0 header")))?;
    atomic_write_as(path, "writing NPY", |w| {
        w.write_all(&head)?;
        // Convert in chunks so memory stays bounded for large arrays.
        let mut buf = Vec::with_capacity(64 * 1024);
        for chunk in data.chunks(8192) {
            buf.clear();
            for &v in chunk {
                v.put(&mut buf);
            }
            w.write_all(&buf)?;
        }
        Ok(())
    })
}

/// Writes an H×W float32 image as `.npy`: shape `(height, width)`, C order, `data[row * width +
/// col]` with row 0 at the top. `numpy.load(path)` gives a `float32` array of that shape.
pub fn write_npy_f32(path: impl AsRef<Path>, height: usize, width: usize, data: &[f32]) -> Result<()> {
    write_npy(path.as_ref(), &[height, width], data)
}

/// Writes a float32 array of any shape (e.g. `[frames, height, width]`) as `.npy`, C order.
pub fn write_npy_f32_nd(path: impl AsRef<Path>, shape: &[usize], data: &[f32]) -> Result<()> {
    write_npy(path.as_ref(), shape, data)
}

/// Writes a float64 array of any shape (e.g. a time series `[n]`) as `.npy`, C order.
pub fn write_npy_f64_nd(path: impl AsRef<Path>, shape: &[usize], data: &[f64]) -> Result<()> {
    write_npy(path.as_ref(), shape, data)
}

/// How many bytes of a stack are written between two starts of its write-back.
const WRITEBACK_BYTES: u64 = 1 << 20;

/// A float32 array of shape `[frames, rows, cols]` written one frame at a time, in order (a
/// run's `optical_depth.npy`, T×H×W). The header is written first, so memory stays one frame;
/// [`NpyStack::finish`] checks that exactly `frames` frames came and commits the file. The bytes
/// are hashed (SHA-256) as they are written, so `run.json` need not read the file again.
pub struct NpyStack {
    file: crate::atomic::AtomicFile,
    frame_len: usize,
    left: usize,
    buf: Vec<u8>,
    hash: sha2::Sha256,
    bytes: u64,
    /// Bytes written since the last [`AtomicFile::start_writeback`](crate::atomic::AtomicFile::start_writeback).
    unflushed: u64,
}

impl std::fmt::Debug for NpyStack {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NpyStack")
            .field("path", &self.file.path())
            .field("left", &self.left)
            .finish()
    }
}

impl NpyStack {
    /// Starts `path` for `frames` frames of `rows` × `cols` values.
    pub fn create(path: impl AsRef<Path>, frames: usize, rows: usize, cols: usize) -> Result<NpyStack> {
        let path = path.as_ref();
        let shape = [frames, rows, cols];
        let frame_len = rows
            .checked_mul(cols)
            .filter(|n| n.checked_mul(frames).is_some())
            .ok_or_else(|| ReportError::input(path, format!("NPY shape {shape:?} overflows usize")))?;
        let head = header(f32::DESCR, &shape)
            .ok_or_else(|| ReportError::input(path, format!("NPY shape {shape:?} is too long for a v1.0 header")))?;
        let mut file = crate::atomic::AtomicFile::create(path)?;
        use std::io::Write;
        file.write_all(&head).map_err(|source| ReportError::Write {
            path: path.to_path_buf(),
            what: "writing NPY",
            source,
        })?;
        use sha2::Digest;
        Ok(NpyStack {
            file,
            frame_len,
            left: frames,
            buf: Vec::with_capacity(frame_len * 4),
            hash: sha2::Sha256::new_with_prefix(&head),
            bytes: head.len() as u64,
            unflushed: 0,
        })
    }

    /// Appends the next frame (`rows * cols` values, row-major).
    pub fn push(&mut self, frame: &[f32]) -> Result<()> {
        let path = self.file.path().to_path_buf();
        if frame.len() != self.frame_len || self.left == 0 {
            return Err(ReportError::input(
                &path,
                format!(
                    "NPY frame of {} values where {} were expected ({} frames left)",
                    frame.len(),
                    self.frame_len,
                    self.left
                ),
            ));
        }
        self.buf.clear();
        for &v in frame {
            v.put(&mut self.buf);
        }
        use std::io::Write;
        self.file.write_all(&self.buf).map_err(|source| ReportError::Write {
            path,
            what: "writing NPY",
            source,
        })?;
        sha2::Digest::update(&mut self.hash, &self.buf);
        self.bytes += self.buf.len() as u64;
        self.unflushed += self.buf.len() as u64;
        self.left -= 1;
        // A long stack goes to the disk as it grows, not all at the run's sync.
        if self.unflushed >= WRITEBACK_BYTES {
            self.unflushed = 0;
            self.file.start_writeback().map_err(|source| ReportError::Write {
                path: self.file.path().to_path_buf(),
                what: "writing NPY",
                source,
            })?;
        }
        Ok(())
    }

    /// Commits the file once every frame has come; returns its length and SHA-256 (hex).
    pub fn finish(self) -> Result<(u64, String)> {
        if self.left != 0 {
            return Err(ReportError::input(
                self.file.path(),
                format!("NPY stack closed with {} frames missing", self.left),
            ));
        }
        self.file.commit()?;
        let digest = sha2::Digest::finalize(self.hash);
        Ok((self.bytes, digest.iter().map(|b| format!("{b:02x}")).collect()))
    }
}

#[cfg(test)]
mod tests {
    use super::header;

    #[test]
    fn header_matches_numpy_save_bytes() {
        // numpy 1.26: np.save(f, np.zeros((2, 3), '<f4')) writes exactly this 128-byte header.
        let h = header("<f4", &[2, 3]).unwrap();
        assert_eq!(h.len(), 128);
        let text = std::str::from_utf8(&h[10..]).unwrap();
        assert!(text.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }"));
        assert!(text.ends_with(" \n"));
        assert_eq!(u16::from_le_bytes([h[8], h[9]]), 118);
    }

    #[test]
    fn one_dimensional_shape_has_trailing_comma() {
        let h = header("<f8", &[5]).unwrap();
        assert!(std::str::from_utf8(&h[10..]).unwrap().contains("'shape': (5,), }"));
        assert_eq!(h.len() % 64, 0);
    }
}
