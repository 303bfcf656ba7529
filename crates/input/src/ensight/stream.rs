//! Reading the two encodings of EnSight Gold data files: ASCII (lines and whitespace-separated
//! numbers) and C Binary (80-byte strings, 4-byte integers and floats, either byte order), one
//! cursor over the bytes of one file or of one `BEGIN TIME STEP` block of it.
//!
//! Invariants: a cursor never reads past its slice; every count a file claims is checked with
//! [`InputError::check_claim`] against the bytes left and the limits before anything is
//! allocated, and what it asks for is charged to the caller's budget reservation. Errors name
//! the file and the place: the byte offset (binary) or the line (ASCII), counted from the
//! start of the file, not of the block. The byte order of a binary file is found from its
//! first integer (a part number or a count: the order that makes it small wins), as readers of
//! C Binary files do, since the format does not record it.
use crate::{InputError, Limits, Place, Reservation};
use std::path::Path;

/// Fewest bytes an ASCII number takes (a digit and a separator).
const ASCII_MIN_BYTES: u64 = 2;

/// A position in one EnSight data file.
pub struct Cursor<'a> {
    pub path: &'a Path,
    d: &'a [u8],
    /// Offset of `d` in the file (a time-step block of a single-file series).
    base: usize,
    pos: usize,
    binary: bool,
    /// Binary byte order: `None` until the first integer decides it.
    little: Option<bool>,
    /// ASCII: the cursor is at the start of a line.
    at_line_start: bool,
    /// ASCII: lines of the file before `d`.
    lines_before: usize,
    pub limits: &'a Limits,
    pub ledger: &'a Reservation,
}

/// Whether a file's bytes are C Binary (`C Binary` in the first 80 bytes); `Fortran Binary` is
/// refused.
pub fn is_binary(path: &Path, bytes: &[u8]) -> Result<bool, InputError> {
    let head = &bytes[..bytes.len().min(80)];
    let text = String::from_utf8_lossy(head).to_ascii_lowercase();
    if text.trim_start().starts_with("c binary") {
        Ok(true)
    } else if text.trim_start().starts_with("fortran binary") {
        Err(InputError::Unsupported {
            path: path.into(),
            place: Place::Offset(0),
            message: "Fortran Binary EnSight files are not read; export C Binary or ASCII".into(),
        })
    } else {
        Ok(false)
    }
}

impl<'a> Cursor<'a> {
    /// A cursor over `d`, which starts at byte `base` (after `lines_before` lines) of the file.
    pub fn new(
        path: &'a Path,
        d: &'a [u8],
        (base, lines_before): (usize, usize),
        binary: bool,
        limits: &'a Limits,
        ledger: &'a Reservation,
    ) -> Cursor<'a> {
        Cursor {
            path,
            d,
            base,
            pos: 0,
            binary,
            little: None,
            at_line_start: true,
            lines_before,
            limits,
            ledger,
        }
    }

    /// True for C Binary.
    pub fn binary(&self) -> bool {
        self.binary
    }

    /// The place of the cursor, for messages.
    pub fn place(&self) -> Place {
        self.place_at(self.pos)
    }

    fn place_at(&self, at: usize) -> Place {
        let abs = self.base + at.min(self.d.len());
        if self.binary {
            Place::Offset(abs as u64)
        } else {
            Place::Line(1 + self.lines_before + self.d[..at.min(self.d.len())].iter().filter(|&&c| c == b'\n').count())
        }
    }

    /// An error at the cursor.
    pub fn err(&self, m: impl Into<String>) -> InputError {
        InputError::malformed(self.path, self.place(), m)
    }

    /// An `Unsupported` error at the cursor.
    pub fn unsupported(&self, m: impl Into<String>) -> InputError {
        InputError::Unsupported {
            path: self.path.into(),
            place: self.place(),
            message: m.into(),
        }
    }

    /// Bytes left.
    pub fn left(&self) -> u64 {
        (self.d.len() - self.pos) as u64
    }

    /// True when only whitespace (ASCII) or nothing (binary) is left.
    pub fn at_end(&self) -> bool {
        if self.binary {
            self.pos >= self.d.len()
        } else {
            self.d[self.pos..].iter().all(|c| c.is_ascii_whitespace() || *c == 0)
        }
    }

    /// The next string: an 80-byte record (binary, cut at the first NUL) or the next line
    /// (ASCII; the rest of the current line is skipped first when numbers were read from it).
    /// Trimmed. `skip_blank`: blank lines before it are skipped (keywords), or kept
    /// (description lines, which may be empty).
    pub fn string(&mut self, skip_blank: bool) -> Result<String, InputError> {
        if self.binary {
            if self.left() < 80 {
                return Err(self.err(format!(
                    "an 80-byte string record was expected but only {} bytes are left: the file is truncated",
                    self.left()
                )));
            }
            let rec = &self.d[self.pos..self.pos + 80];
            self.pos += 80;
            let end = rec.iter().position(|&c| c == 0).unwrap_or(80);
            return Ok(String::from_utf8_lossy(&rec[..end]).trim().to_string());
        }
        if !self.at_line_start {
            self.skip_line();
        }
        loop {
            if self.pos >= self.d.len() {
                return Err(self.err("the file ends where a line was expected: the file is truncated"));
            }
            let line = self.read_line();
            let t = line.trim();
            if !skip_blank || !t.is_empty() {
                return Ok(t.to_string());
            }
        }
    }

    /// Reads the next string without moving (keywords only).
    pub fn peek_keyword(&mut self) -> Option<String> {
        let (pos, line_start, lines) = (self.pos, self.at_line_start, self.lines_before);
        let r = self.string(true).ok();
        self.pos = pos;
        self.at_line_start = line_start;
        self.lines_before = lines;
        r
    }

    fn skip_line(&mut self) {
        while self.pos < self.d.len() && self.d[self.pos] != b'\n' {
            self.pos += 1;
        }
        if self.pos < self.d.len() {
            self.pos += 1;
        }
        self.at_line_start = true;
    }

    fn read_line(&mut self) -> String {
        let s = self.pos;
        while self.pos < self.d.len() && self.d[self.pos] != b'\n' {
            self.pos += 1;
        }
        let line = String::from_utf8_lossy(&self.d[s..self.pos]).into_owned();
        if self.pos < self.d.len() {
            self.pos += 1;
        }
        self.at_line_start = true;
        line
    }

    fn token(&mut self) -> Option<&'a str> {
        while self.pos < self.d.len() && self.d[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let s = self.pos;
        while self.pos < self.d.len() && !self.d[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        self.at_line_start = false;
        if s == self.pos {
            None
        } else {
            std::str::from_utf8(&self.d[s..self.pos]).ok().or(Some("?"))
        }
    }

    fn raw4(&mut self, what: &str) -> Result<[u8; 4], InputError> {
        if self.left() < 4 {
            return Err(self.err(format!("{what}: the file ends here (truncated)")));
        }
        let b = [
            self.d[self.pos],
            self.d[self.pos + 1],
            self.d[self.pos + 2],
            self.d[self.pos + 3],
        ];
        self.pos += 4;
        Ok(b)
    }

    /// One integer (`what` names it in messages).
    pub fn int(&mut self, what: &str) -> Result<i64, InputError> {
        if self.binary {
            let b = self.raw4(what)?;
            let little = *self.little.get_or_insert_with(|| {
                let (l, m) = (i32::from_le_bytes(b), i32::from_be_bytes(b));
                !(m >= 0 && (l < 0 || m < l))
            });
            return Ok(if little {
                i32::from_le_bytes(b)
            } else {
                i32::from_be_bytes(b)
            } as i64);
        }
        let at = self.pos;
        let t = self
            .token()
            .ok_or_else(|| self.err(format!("{what}: the file ends here (truncated)")))?;
        t.parse::<i64>().map_err(|_| {
            let mut e = self.err(format!("{what}: expected an integer, found '{}'", clip(t)));
            if let InputError::Malformed { place, .. } = &mut e {
                *place = self.place_at(at + 1);
            }
            e
        })
    }

    /// One non-negative count, checked: at most `limit`, and `n` items of `bytes_each` bytes
    /// (binary) or 2 (ASCII) must fit in what is left.
    pub fn count(&mut self, what: &str, bytes_each: u64, limit: u64) -> Result<usize, InputError> {
        let place = self.place();
        let n = self.int(what)?;
        if n < 0 {
            return Err(InputError::malformed(
                self.path,
                place,
                format!("{what}: negative count {n}"),
            ));
        }
        let min = if self.binary {
            bytes_each
        } else {
            ASCII_MIN_BYTES.min(bytes_each.max(1))
        };
        InputError::check_claim(self.path, place, n as u64, min, self.left(), limit, what)
    }

    /// Charges `bytes` for `what` to the ledger.
    pub fn charge(&self, bytes: u64, what: &str) -> Result<(), InputError> {
        self.limits.grow(self.ledger, self.path, self.place(), bytes, what)
    }

    /// `n` integers (already checked by [`Cursor::count`] or a product of such counts, which is
    /// checked here against the bytes left).
    pub fn ints(&mut self, n: usize, what: &str) -> Result<Vec<i32>, InputError> {
        let min = if self.binary { 4 } else { ASCII_MIN_BYTES };
        InputError::check_claim(
            self.path,
            self.place(),
            n as u64,
            min,
            self.left(),
            self.limits
                .max_values
                .max(self.limits.max_mesh_items)
                .saturating_mul(32),
            what,
        )?;
        self.charge(4 * n as u64, what)?;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            let x = self.int(what)?;
            let x = i32::try_from(x).map_err(|_| self.err(format!("{what}: {x} does not fit in 32 bits")))?;
            v.push(x);
        }
        Ok(v)
    }

    /// One float.
    pub fn float(&mut self, what: &str) -> Result<f32, InputError> {
        if self.binary {
            let b = self.raw4(what)?;
            // Floats before the first integer (only `extents`) are read little-endian; they
            // are not used.
            return Ok(if self.little.unwrap_or(true) {
                f32::from_le_bytes(b)
            } else {
                f32::from_be_bytes(b)
            });
        }
        let at = self.pos;
        let t = self
            .token()
            .ok_or_else(|| self.err(format!("{what}: the file ends here (truncated)")))?;
        parse_float(t).ok_or_else(|| {
            let mut e = self.err(format!("{what}: expected a number, found '{}'", clip(t)));
            if let InputError::Malformed { place, .. } = &mut e {
                *place = self.place_at(at + 1);
            }
            e
        })
    }

    /// `n` floats, checked against the bytes left and charged.
    pub fn floats(&mut self, n: usize, what: &str) -> Result<Vec<f32>, InputError> {
        let min = if self.binary { 4 } else { ASCII_MIN_BYTES };
        InputError::check_claim(
            self.path,
            self.place(),
            n as u64,
            min,
            self.left(),
            self.limits.max_values.max(self.limits.max_mesh_items).saturating_mul(3),
            what,
        )?;
        self.charge(4 * n as u64, what)?;
        let mut v = Vec::with_capacity(n);
        if self.binary {
            let little = self.little.unwrap_or(true);
            let bytes = &self.d[self.pos..self.pos + 4 * n];
            for c in bytes.chunks_exact(4) {
                let b = [c[0], c[1], c[2], c[3]];
                v.push(if little {
                    f32::from_le_bytes(b)
                } else {
                    f32::from_be_bytes(b)
                });
            }
            self.pos += 4 * n;
            return Ok(v);
        }
        for _ in 0..n {
            v.push(self.float(what)?);
        }
        Ok(v)
    }

    /// Skips `n` 4-byte values (binary) or tokens (ASCII), e.g. ids that are not used.
    pub fn skip_values(&mut self, n: usize, what: &str) -> Result<(), InputError> {
        if self.binary {
            if (n as u64).saturating_mul(4) > self.left() {
                return Err(self.err(format!(
                    "{n} {what} claimed but only {} bytes are left: the file is truncated",
                    self.left()
                )));
            }
            self.pos += 4 * n;
            return Ok(());
        }
        for _ in 0..n {
            if self.token().is_none() {
                return Err(self.err(format!("{what}: the file ends here (truncated)")));
            }
        }
        Ok(())
    }
}

/// A float as ASCII EnSight files write them (`1.0e+00`, `1.0E+00`, Fortran `1.0D+00`).
fn parse_float(t: &str) -> Option<f32> {
    if let Ok(v) = t.parse::<f64>() {
        return Some(v as f32);
    }
    let t = t.replace(['d', 'D'], "e");
    if let Ok(v) = t.parse::<f64>() {
        return Some(v as f32);
    }
    // Fortran's E-format without the letter when the exponent has three digits: `3.3+000`.
    let i = t.rfind(['+', '-']).filter(|&i| i > 0 && !t.contains(['e', 'E']))?;
    format!("{}e{}", &t[..i], &t[i..]).parse::<f64>().ok().map(|v| v as f32)
}

fn clip(t: &str) -> String {
    t.chars().take(40).collect()
}

/// The `BEGIN TIME STEP` … `END TIME STEP` blocks of a single-file series: byte ranges of
/// their contents, and the number of lines before each (ASCII).
pub fn time_step_blocks(path: &Path, bytes: &[u8], binary: bool) -> Result<Vec<Block>, InputError> {
    const BEGIN: &[u8] = b"BEGIN TIME STEP";
    const END: &[u8] = b"END TIME STEP";
    let find = |from: usize, pat: &[u8]| -> Option<usize> {
        let mut i = from;
        while i + pat.len() <= bytes.len() {
            let j = bytes[i..].windows(pat.len()).position(|w| w == pat)? + i;
            // A marker is a whole record (binary: followed by NULs or spaces up to 80 bytes) or
            // a whole line (ASCII).
            let line_start = j == 0 || bytes[j - 1] == b'\n' || bytes[j - 1] == b'\r' || bytes[j - 1] == b' ';
            let rest_ok = if binary {
                bytes[j + pat.len()..(j + 80).min(bytes.len())]
                    .iter()
                    .all(|&c| c == 0 || c == b' ')
            } else {
                bytes[j + pat.len()..]
                    .iter()
                    .take_while(|&&c| c != b'\n')
                    .all(|c| c.is_ascii_whitespace())
            };
            if (binary || line_start) && rest_ok {
                return Some(j);
            }
            i = j + 1;
        }
        None
    };
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(b) = find(from, BEGIN) {
        let start = if binary {
            b + 80
        } else {
            b + bytes[b..]
                .iter()
                .position(|&c| c == b'\n')
                .map_or(bytes.len() - b, |p| p + 1)
        };
        let e = find(start.min(bytes.len()), END).ok_or_else(|| {
            InputError::malformed(
                path,
                if binary {
                    Place::Offset(b as u64)
                } else {
                    Place::Line(1 + count_lines(&bytes[..b]))
                },
                "a BEGIN TIME STEP block has no END TIME STEP: the file is truncated",
            )
        })?;
        let start = start.min(e);
        out.push(Block {
            start,
            end: e,
            lines_before: count_lines(&bytes[..start]),
        });
        from = e + END.len();
    }
    Ok(out)
}

fn count_lines(b: &[u8]) -> usize {
    b.iter().filter(|&&c| c == b'\n').count()
}

/// One time step's bytes inside a single-file series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Block {
    /// First byte of the contents.
    pub start: usize,
    /// One past the last.
    pub end: usize,
    /// ASCII: lines before `start`.
    pub lines_before: usize,
}
