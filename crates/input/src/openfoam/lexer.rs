//! Tokeniser for OpenFOAM files (FoamFile header, dictionaries, ASCII and binary lists).
//!
//! Invariant: the lexer never reads past the end of its buffer and never allocates what a
//! list header claims before checking the count against the bytes left and the [`Limits`], and
//! charging its bytes to the run's memory budget (through the caller's [`Reservation`]). A file
//! is charged before it is read; a gzipped one is inflated in steps, each charged before the
//! buffer grows, so a small file that inflates beyond the budget stops there.
//! Errors name the file and the place: a line for text, a byte offset (in the decompressed
//! contents for `.gz` files) inside a binary body. No units here.
use crate::{InputError, Limits, Place, Reservation};
use std::io::Read;
use std::path::{Path, PathBuf};

/// One token of an OpenFOAM file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Tok<'a> {
    /// A word (`FoamFile`, `List<scalar>`, `nonuniform`).
    Word(&'a str),
    /// A number, as written.
    Num(&'a str),
    /// A quoted string, without the quotes.
    Str(&'a str),
    /// One of `(){}[];`.
    Punct(u8),
    /// End of the file.
    Eof,
}

impl Tok<'_> {
    pub(crate) fn describe(&self) -> String {
        match self {
            Tok::Word(w) => format!("word '{w}'"),
            Tok::Num(n) => format!("number {n}"),
            Tok::Str(s) => format!("string \"{s}\""),
            Tok::Punct(p) => format!("'{}'", *p as char),
            Tok::Eof => "end of file".into(),
        }
    }
}

/// Binary layout from the header's `arch` entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Arch {
    pub label_bytes: usize,
    pub scalar_bytes: usize,
    pub big_endian: bool,
}

impl Default for Arch {
    fn default() -> Self {
        Arch {
            label_bytes: 4,
            scalar_bytes: 8,
            big_endian: false,
        }
    }
}

/// What the `FoamFile` header said.
#[derive(Debug, Clone, Default)]
pub(crate) struct Header {
    pub binary: bool,
    pub class: String,
    pub arch: Arch,
}

/// A file's contents (decompressed) and where they came from.
pub(crate) struct Source {
    pub path: PathBuf,
    pub data: Vec<u8>,
    pub compressed: bool,
    /// The budget charge for `data` (returned when the source is dropped).
    pub _charge: Reservation,
}

impl Source {
    /// Bytes already in memory (tests, fuzzing): not charged.
    pub fn in_memory(path: &Path, data: Vec<u8>, limits: &Limits) -> Source {
        Source {
            path: path.to_path_buf(),
            data,
            compressed: false,
            _charge: limits.budget.reservation(),
        }
    }
}

/// Inflation step: bytes read from the decoder at a time.
const INFLATE_CHUNK: usize = 1 << 16;

/// Largest decompressed size accepted for one file under `limits`.
fn max_file_bytes(limits: &Limits) -> u64 {
    limits
        .max_values
        .max(limits.max_mesh_items)
        .saturating_mul(64)
        .saturating_add(1 << 20)
}

/// Reads a file, gunzipping it when its name ends in `.gz` or it starts with the gzip magic.
pub(crate) fn load(path: &Path, limits: &Limits) -> Result<Source, InputError> {
    load_capped(path, limits, None)
}

/// [`load`], with a tighter bound on the decompressed size when the caller knows one: `(bytes,
/// what the file is)`, e.g. what a field of the mesh's cells and faces can take.
pub(crate) fn load_capped(path: &Path, limits: &Limits, known: Option<(u64, String)>) -> Result<Source, InputError> {
    let len = std::fs::metadata(path).map_err(|e| InputError::io(path, e))?.len();
    if let Some((cap, what)) = &known {
        if len > *cap {
            return Err(InputError::Limit {
                path: path.to_path_buf(),
                place: Place::File,
                message: format!("the file has {len} bytes, more than {what} can take"),
                limit: *cap,
            });
        }
    }
    let charge = limits.reserve(path, Place::File, len, &format!("reading the file ({len} bytes)"))?;
    let raw = std::fs::read(path).map_err(|e| InputError::io(path, e))?;
    let gz_name = path.extension().is_some_and(|e| e == "gz");
    if !(gz_name || raw.starts_with(&[0x1f, 0x8b])) {
        return Ok(Source {
            path: path.to_path_buf(),
            data: raw,
            compressed: false,
            _charge: charge,
        });
    }
    let global = max_file_bytes(limits);
    let (cap, too_big) = match known {
        Some((b, what)) if b < global => (
            b,
            format!("the decompressed file is larger than {what} can be (a gzip bomb, or the file of another mesh)"),
        ),
        _ => (
            global,
            "the decompressed file is larger than the limits allow".to_string(),
        ),
    };
    let mut out: Vec<u8> = Vec::new();
    let mut chunk = vec![0u8; INFLATE_CHUNK];
    let mut dec = flate2::read::MultiGzDecoder::new(&raw[..]);
    loop {
        let n = match dec.read(&mut chunk) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => {
                return Err(InputError::malformed(
                    path,
                    Place::Offset(out.len() as u64),
                    format!(
                        "gzip data is corrupt or truncated after {} decompressed bytes ({e}); re-extract or \
                         recompress the file",
                        out.len()
                    ),
                ))
            }
        };
        if (out.len() + n) as u64 > cap {
            return Err(InputError::Limit {
                path: path.to_path_buf(),
                place: Place::File,
                message: too_big,
                limit: cap,
            });
        }
        if out.len() + n > out.capacity() {
            // Grow by doubling (at least 1 MiB, at most to the cap), charged first.
            let want = (out.capacity() * 2).max(out.len() + n).max(1 << 20).min(cap as usize);
            let more = want - out.capacity();
            limits.grow(
                &charge,
                path,
                Place::File,
                more as u64,
                &format!(
                    "decompressing the gzip file ({len} compressed bytes, {} inflated so far)",
                    out.len()
                ),
            )?;
            out.reserve_exact(want - out.len());
        }
        out.extend_from_slice(&chunk[..n]);
    }
    drop(raw);
    charge.shrink(len);
    Ok(Source {
        path: path.to_path_buf(),
        data: out,
        compressed: true,
        _charge: charge,
    })
}

/// A cursor over one file's bytes.
pub(crate) struct Lexer<'a> {
    pub path: &'a Path,
    pub data: &'a [u8],
    pub pos: usize,
    pub header: Header,
    pub limits: &'a Limits,
    /// Where the lists read are charged (the caller decides how long they stay charged).
    ledger: &'a Reservation,
    compressed: bool,
    body_start: usize,
}

fn is_punct(c: u8) -> bool {
    matches!(c, b'(' | b')' | b'{' | b'}' | b'[' | b']' | b';')
}

impl<'a> Lexer<'a> {
    /// A lexer over `src`, with the header read (a file without `FoamFile` header is ASCII);
    /// the lists it reads are charged to `ledger`.
    pub fn new(src: &'a Source, limits: &'a Limits, ledger: &'a Reservation) -> Result<Self, InputError> {
        let mut lx = Lexer {
            path: &src.path,
            data: &src.data,
            pos: 0,
            header: Header::default(),
            limits,
            ledger,
            compressed: src.compressed,
            body_start: usize::MAX,
        };
        lx.read_header()?;
        lx.body_start = lx.pos;
        Ok(lx)
    }

    /// The place of byte `at`: a byte offset inside a binary body, else a line.
    pub fn place(&self, at: usize) -> Place {
        if self.header.binary && at >= self.body_start {
            Place::Offset(at as u64)
        } else {
            let end = at.min(self.data.len());
            Place::Line(1 + self.data[..end].iter().filter(|&&c| c == b'\n').count())
        }
    }

    /// A [`InputError::Malformed`] at byte `at`.
    pub fn err_at(&self, at: usize, msg: impl Into<String>) -> InputError {
        let mut m = msg.into();
        if self.compressed && matches!(self.place(at), Place::Offset(_)) {
            m.push_str(" (offset in the decompressed contents)");
        }
        InputError::malformed(self.path, self.place(at), m)
    }

    /// A [`InputError::Malformed`] at the cursor.
    pub fn err(&self, msg: impl Into<String>) -> InputError {
        self.err_at(self.pos, msg)
    }

    fn skip_space(&mut self) -> Result<(), InputError> {
        loop {
            while self.pos < self.data.len() && self.data[self.pos].is_ascii_whitespace() {
                self.pos += 1;
            }
            let rest = &self.data[self.pos.min(self.data.len())..];
            if rest.starts_with(b"//") {
                while self.pos < self.data.len() && self.data[self.pos] != b'\n' {
                    self.pos += 1;
                }
            } else if rest.starts_with(b"/*") {
                let start = self.pos;
                match rest[2..].windows(2).position(|w| w == b"*/") {
                    Some(i) => self.pos += i + 4,
                    None => return Err(self.err_at(start, "a /* comment is never closed")),
                }
            } else {
                return Ok(());
            }
        }
    }

    /// The next token.
    pub fn next(&mut self) -> Result<Tok<'a>, InputError> {
        self.skip_space()?;
        let data = self.data;
        let Some(&c) = data.get(self.pos) else {
            return Ok(Tok::Eof);
        };
        let start = self.pos;
        if is_punct(c) {
            self.pos += 1;
            return Ok(Tok::Punct(c));
        }
        if c == b'"' {
            let body = &data[start + 1..];
            let Some(end) = body.iter().position(|&b| b == b'"') else {
                return Err(self.err_at(start, "a quoted string is never closed"));
            };
            self.pos = start + 1 + end + 1;
            return std::str::from_utf8(&body[..end])
                .map(Tok::Str)
                .map_err(|_| self.err_at(start, "a quoted string is not valid UTF-8"));
        }
        let numeric_start = c.is_ascii_digit()
            || ((c == b'-' || c == b'+' || c == b'.')
                && data.get(start + 1).is_some_and(|d| d.is_ascii_digit() || *d == b'.'));
        if numeric_start {
            let mut end = start + 1;
            while end < data.len() && matches!(data[end], b'0'..=b'9' | b'.' | b'e' | b'E' | b'+' | b'-') {
                end += 1;
            }
            self.pos = end;
            // A number never has non-ASCII bytes, so this cannot fail.
            let s = std::str::from_utf8(&data[start..end]).unwrap_or("");
            return Ok(Tok::Num(s));
        }
        let mut end = start;
        while end < data.len() && !data[end].is_ascii_whitespace() && !is_punct(data[end]) && data[end] != b'"' {
            end += 1;
        }
        self.pos = end;
        std::str::from_utf8(&data[start..end])
            .map(Tok::Word)
            .map_err(|_| self.err_at(start, "expected a word but found bytes that are not text"))
    }

    /// The next token, without consuming it.
    pub fn peek(&mut self) -> Result<Tok<'a>, InputError> {
        let save = self.pos;
        let t = self.next();
        self.pos = save;
        t
    }

    /// Consumes the punctuation `p` or fails saying what `what` needed.
    pub fn expect_punct(&mut self, p: u8, what: &str) -> Result<(), InputError> {
        let at = self.skip_and_pos()?;
        match self.next()? {
            Tok::Punct(q) if q == p => Ok(()),
            t => Err(self.err_at(at, format!("expected '{}' {what}, found {}", p as char, t.describe()))),
        }
    }

    fn skip_and_pos(&mut self) -> Result<usize, InputError> {
        self.skip_space()?;
        Ok(self.pos)
    }

    /// The next token as an unsigned count (a list size, a label).
    pub fn count(&mut self, what: &str) -> Result<u64, InputError> {
        let at = self.skip_and_pos()?;
        match self.next()? {
            Tok::Num(n) => n
                .parse::<u64>()
                .map_err(|_| self.err_at(at, format!("expected a non-negative integer {what}, found {n}"))),
            t => Err(self.err_at(at, format!("expected an integer {what}, found {}", t.describe()))),
        }
    }

    /// The next token as a floating-point number.
    pub fn scalar(&mut self, what: &str) -> Result<f64, InputError> {
        let at = self.skip_and_pos()?;
        match self.next()? {
            Tok::Num(n) => n
                .parse::<f64>()
                .map_err(|_| self.err_at(at, format!("expected a number {what}, found '{n}'"))),
            t => Err(self.err_at(at, format!("expected a number {what}, found {}", t.describe()))),
        }
    }

    /// Checks a claimed item count against `limit` and against the bytes left (each item
    /// needs at least `min_bytes`), before anything is allocated.
    pub fn check_count(&self, n: u64, min_bytes: u64, limit: u64, what: &str) -> Result<usize, InputError> {
        let left = (self.data.len() - self.pos.min(self.data.len())) as u64;
        InputError::check_claim(self.path, self.place(self.pos), n, min_bytes, left, limit, what)
    }

    /// Charges `bytes` for `what` to the ledger, before they are allocated.
    pub fn reserve(&self, bytes: u64, what: &str) -> Result<(), InputError> {
        self.limits
            .grow(self.ledger, self.path, self.place(self.pos), bytes, what)
    }

    /// Takes `len` raw bytes (a binary block).
    pub fn raw(&mut self, len: usize, what: &str) -> Result<&'a [u8], InputError> {
        let end = self.pos.checked_add(len).filter(|&e| e <= self.data.len());
        match end {
            Some(end) => {
                let s = &self.data[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            None => Err(self.err(format!(
                "the binary block of {what} needs {len} bytes but only {} are left: the file is truncated",
                self.data.len() - self.pos.min(self.data.len())
            ))),
        }
    }

    /// Decodes one binary label.
    pub fn label_at(&self, b: &[u8]) -> u64 {
        decode_int(b, self.header.arch.big_endian)
    }

    /// Decodes one binary scalar.
    pub fn scalar_at(&self, b: &[u8]) -> f64 {
        decode_float(b, self.header.arch.big_endian)
    }

    fn read_header(&mut self) -> Result<(), InputError> {
        let save = self.pos;
        match self.next()? {
            Tok::Word("FoamFile") => {}
            _ => {
                self.pos = save;
                return Ok(());
            }
        }
        self.expect_punct(b'{', "after FoamFile")?;
        loop {
            let at = self.skip_and_pos()?;
            let key = match self.next()? {
                Tok::Punct(b'}') => break,
                Tok::Word(w) => w,
                t => return Err(self.err_at(at, format!("expected a header keyword or '}}', found {}", t.describe()))),
            };
            let vat = self.skip_and_pos()?;
            let value = match self.next()? {
                Tok::Word(w) | Tok::Num(w) | Tok::Str(w) => w,
                t => return Err(self.err_at(vat, format!("expected a value for '{key}', found {}", t.describe()))),
            };
            // Some writers put several words in one entry (a note); skip to the ';'.
            loop {
                match self.next()? {
                    Tok::Punct(b';') => break,
                    Tok::Eof => return Err(self.err("the FoamFile header is never closed")),
                    _ => {}
                }
            }
            match key {
                "format" => {
                    self.header.binary = match value {
                        "binary" => true,
                        "ascii" => false,
                        other => {
                            return Err(self.err_at(vat, format!("format must be ascii or binary, found '{other}'")))
                        }
                    }
                }
                "class" => self.header.class = value.to_string(),
                "arch" => self.header.arch = self.parse_arch(value, vat)?,
                _ => {}
            }
        }
        Ok(())
    }

    fn parse_arch(&self, s: &str, at: usize) -> Result<Arch, InputError> {
        let mut arch = Arch::default();
        for part in s.split(';').map(str::trim).filter(|p| !p.is_empty()) {
            match part {
                "LSB" => arch.big_endian = false,
                "MSB" => arch.big_endian = true,
                _ => {
                    let (k, v) = part.split_once('=').unwrap_or((part, ""));
                    let bytes = match v {
                        "32" => 4,
                        "64" => 8,
                        _ => {
                            return Err(InputError::Unsupported {
                                path: self.path.to_path_buf(),
                                place: self.place(at),
                                message: format!("arch entry '{part}': only 32 and 64 bit labels and scalars are read"),
                            })
                        }
                    };
                    match k {
                        "label" => arch.label_bytes = bytes,
                        "scalar" => arch.scalar_bytes = bytes,
                        _ => {}
                    }
                }
            }
        }
        Ok(arch)
    }
}

/// Little- or big-endian unsigned integer of 4 or 8 bytes (negative labels come out huge,
/// which the callers reject as out of range).
pub(crate) fn decode_int(b: &[u8], big: bool) -> u64 {
    match b.len() {
        4 => {
            let a = [b[0], b[1], b[2], b[3]];
            let v = if big {
                i32::from_be_bytes(a)
            } else {
                i32::from_le_bytes(a)
            };
            v as i64 as u64
        }
        8 => {
            let a = [b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]];
            if big {
                u64::from_be_bytes(a)
            } else {
                u64::from_le_bytes(a)
            }
        }
        _ => u64::MAX,
    }
}

/// Little- or big-endian float of 4 or 8 bytes.
pub(crate) fn decode_float(b: &[u8], big: bool) -> f64 {
    match b.len() {
        4 => {
            let a = [b[0], b[1], b[2], b[3]];
            (if big {
                f32::from_be_bytes(a)
            } else {
                f32::from_le_bytes(a)
            }) as f64
        }
        8 => {
            let a = [b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]];
            if big {
                f64::from_be_bytes(a)
            } else {
                f64::from_le_bytes(a)
            }
        }
        _ => f64::NAN,
    }
}
