//! XML VTK files (`.vti` ImageData, `.vtr` RectilinearGrid, `.vts` StructuredGrid, `.vtu`
//! UnstructuredGrid, one piece) and `.pvd` collections. DataArrays in `ascii`, inline `binary`
//! (base64) or `appended` (raw or base64), uncompressed or `vtkZLibDataCompressor`; either
//! byte order, `header_type` UInt32 or UInt64.
//!
//! Invariant: a small tag scanner (no general XML parser: the appended section is raw bytes)
//! reads elements up to `<AppendedData`; every size a header gives is checked against the bytes
//! present and the limits, and what it asks for (inflated bytes included, before inflating)
//! charged to the caller's budget reservation, before allocation. Errors name the file and the
//! byte offset.
//! Values converted to f64 as stored.
use super::data::{Array, DataSet, Geometry};
use crate::{InputError, Limits, Place, Reservation};
use std::io::Read;
use std::path::Path;

#[derive(Debug)]
struct Elem<'a> {
    name: &'a str,
    attrs: Vec<(&'a str, &'a str)>,
    /// Byte range of the element's content.
    body: (usize, usize),
    parent: Option<usize>,
    at: usize,
}

struct Doc<'a> {
    path: &'a Path,
    d: &'a [u8],
    elems: Vec<Elem<'a>>,
    /// Start of the appended data (just after the `_`) and its encoding.
    appended: Option<(usize, bool)>,
}

fn err(path: &Path, at: usize, m: impl Into<String>) -> InputError {
    InputError::malformed(path, Place::Offset(at as u64), m)
}

fn find(d: &[u8], from: usize, pat: &[u8]) -> Option<usize> {
    d.get(from..)?
        .windows(pat.len())
        .position(|w| w == pat)
        .map(|i| i + from)
}

fn scan<'a>(path: &'a Path, d: &'a [u8]) -> Result<Doc<'a>, InputError> {
    let mut doc = Doc {
        path,
        d,
        elems: Vec::new(),
        appended: None,
    };
    let mut stack: Vec<usize> = Vec::new();
    let mut pos = 0;
    let text = |a: usize, b: usize| std::str::from_utf8(&d[a..b]).map_err(|_| err(path, a, "a tag is not valid UTF-8"));
    while let Some(lt) = find(d, pos, b"<") {
        let rest = &d[lt..];
        if rest.starts_with(b"<?") {
            pos = find(d, lt, b"?>").ok_or_else(|| err(path, lt, "an <? declaration is never closed"))? + 2;
            continue;
        }
        if rest.starts_with(b"<!--") {
            pos = find(d, lt, b"-->").ok_or_else(|| err(path, lt, "a comment is never closed"))? + 3;
            continue;
        }
        if rest.starts_with(b"</") {
            let gt = find(d, lt, b">").ok_or_else(|| err(path, lt, "a closing tag is never closed"))?;
            let name = text(lt + 2, gt)?.trim();
            let top = stack
                .pop()
                .ok_or_else(|| err(path, lt, format!("</{name}> closes nothing")))?;
            if doc.elems[top].name != name {
                return Err(err(path, lt, format!("</{name}> closes <{}>", doc.elems[top].name)));
            }
            doc.elems[top].body.1 = lt;
            pos = gt + 1;
            continue;
        }
        // Opening tag: name, attributes, '>' (quotes may hold '>').
        let mut i = lt + 1;
        while i < d.len() && !d[i].is_ascii_whitespace() && d[i] != b'>' && d[i] != b'/' {
            i += 1;
        }
        let name = text(lt + 1, i)?;
        let mut attrs = Vec::new();
        let self_closing;
        loop {
            while i < d.len() && d[i].is_ascii_whitespace() {
                i += 1;
            }
            match d.get(i) {
                None => return Err(err(path, lt, format!("<{name} is never closed"))),
                Some(b'>') => {
                    self_closing = false;
                    i += 1;
                    break;
                }
                Some(b'/') if d.get(i + 1) == Some(&b'>') => {
                    self_closing = true;
                    i += 2;
                    break;
                }
                _ => {}
            }
            let ks = i;
            while i < d.len() && d[i] != b'=' && !d[i].is_ascii_whitespace() && d[i] != b'>' {
                i += 1;
            }
            let key = text(ks, i)?;
            while i < d.len() && d[i].is_ascii_whitespace() {
                i += 1;
            }
            if d.get(i) != Some(&b'=') {
                return Err(err(path, ks, format!("attribute '{key}' of <{name}> has no value")));
            }
            i += 1;
            while i < d.len() && d[i].is_ascii_whitespace() {
                i += 1;
            }
            let q = *d.get(i).ok_or_else(|| err(path, ks, "end of file in a tag"))?;
            if q != b'"' && q != b'\'' {
                return Err(err(path, i, format!("attribute '{key}' must be quoted")));
            }
            let ve = d[i + 1..]
                .iter()
                .position(|&c| c == q)
                .ok_or_else(|| err(path, i, "an attribute value is never closed"))?
                + i
                + 1;
            attrs.push((key, text(i + 1, ve)?));
            i = ve + 1;
        }
        let idx = doc.elems.len();
        if idx > 1_000_000 {
            return Err(err(path, lt, "more than a million XML elements"));
        }
        doc.elems.push(Elem {
            name,
            attrs,
            body: (i, i),
            parent: stack.last().copied(),
            at: lt,
        });
        if name == "AppendedData" {
            let enc = doc.elems[idx].attr("encoding").unwrap_or("raw");
            let us = find(d, i, b"_").ok_or_else(|| err(path, i, "<AppendedData> has no '_' before its data"))?;
            doc.appended = Some((us + 1, enc == "base64"));
            return Ok(doc);
        }
        if !self_closing {
            stack.push(idx);
        }
        pos = i;
    }
    if let Some(&top) = stack.last() {
        return Err(err(
            path,
            doc.elems[top].at,
            format!("<{}> is never closed: the file is truncated", doc.elems[top].name),
        ));
    }
    Ok(doc)
}

impl Elem<'_> {
    fn attr(&self, k: &str) -> Option<&str> {
        self.attrs.iter().find(|(a, _)| *a == k).map(|(_, v)| *v)
    }
}

fn b64val(c: u8) -> Option<u32> {
    Some(match c {
        b'A'..=b'Z' => (c - b'A') as u32,
        b'a'..=b'z' => (c - b'a' + 26) as u32,
        b'0'..=b'9' => (c - b'0' + 52) as u32,
        b'+' => 62,
        b'/' => 63,
        _ => return None,
    })
}

/// Decodes base64 group by group (so header and data encoded separately, each padded, decode as
/// one stream), skipping whitespace, until `want` bytes or the end.
fn b64(path: &Path, d: &[u8], from: usize, want: Option<usize>) -> Result<Vec<u8>, InputError> {
    let mut out = Vec::new();
    let mut g = [0u8; 4];
    let mut n = 0;
    let mut i = from;
    while i < d.len() {
        if want.is_some_and(|w| out.len() >= w) {
            break;
        }
        let c = d[i];
        i += 1;
        if c.is_ascii_whitespace() {
            continue;
        }
        if c == b'<' {
            break;
        }
        g[n] = c;
        n += 1;
        if n == 4 {
            let pad = g.iter().filter(|&&c| c == b'=').count();
            let mut v = 0u32;
            for (k, &c) in g.iter().enumerate() {
                let x = if c == b'=' && k >= 4 - pad {
                    0
                } else {
                    b64val(c).ok_or_else(|| err(path, i - 1, format!("'{}' is not a base64 character", c as char)))?
                };
                v = (v << 6) | x;
            }
            let bytes = [(v >> 16) as u8, (v >> 8) as u8, v as u8];
            out.extend_from_slice(&bytes[..3 - pad.min(2)]);
            n = 0;
        }
    }
    if n != 0 {
        return Err(err(path, i, "base64 data ends in the middle of a group: truncated"));
    }
    Ok(out)
}

fn width(t: &str) -> Option<usize> {
    Some(match t {
        "Int8" | "UInt8" => 1,
        "Int16" | "UInt16" => 2,
        "Int32" | "UInt32" | "Float32" => 4,
        "Int64" | "UInt64" | "Float64" => 8,
        _ => return None,
    })
}

fn decode(t: &str, b: &[u8], big: bool) -> f64 {
    macro_rules! get {
        ($ty:ty, $n:expr) => {{
            let mut a = [0u8; $n];
            a.copy_from_slice(&b[..$n]);
            if big {
                <$ty>::from_be_bytes(a) as f64
            } else {
                <$ty>::from_le_bytes(a) as f64
            }
        }};
    }
    match t {
        "Int8" => b[0] as i8 as f64,
        "UInt8" => b[0] as f64,
        "Int16" => get!(i16, 2),
        "UInt16" => get!(u16, 2),
        "Int32" => get!(i32, 4),
        "UInt32" => get!(u32, 4),
        "Float32" => get!(f32, 4),
        "Int64" => get!(i64, 8),
        "UInt64" => get!(u64, 8),
        _ => get!(f64, 8),
    }
}

struct Ctx<'a> {
    doc: Doc<'a>,
    big: bool,
    hw: usize,
    zlib: bool,
    limits: &'a Limits,
    ledger: &'a Reservation,
}

/// Values of an ASCII array charged at a time.
const ASCII_STEP: usize = 4096;

impl Ctx<'_> {
    /// Charges `bytes` for `what` (at byte `at`) to the budget, before they are allocated.
    fn reserve(&self, at: usize, bytes: u64, what: &str) -> Result<(), InputError> {
        self.limits
            .grow(self.ledger, self.doc.path, Place::Offset(at as u64), bytes, what)
    }

    /// [`ids`], charged.
    fn ids(&self, at: usize, a: &Array, what: &str) -> Result<Vec<u64>, InputError> {
        self.reserve(at, 8 * a.values.len() as u64, &format!("{} {what}", a.values.len()))?;
        ids(self.doc.path, at, a, what)
    }

    fn uint(&self, b: &[u8]) -> u64 {
        if self.hw == 4 {
            decode("UInt32", b, self.big) as u64
        } else {
            let mut a = [0u8; 8];
            a.copy_from_slice(&b[..8]);
            if self.big {
                u64::from_be_bytes(a)
            } else {
                u64::from_le_bytes(a)
            }
        }
    }

    /// Raw bytes of a binary array, from a byte source that yields `n` bytes from an offset.
    fn unpack(
        &self,
        at: usize,
        take: &mut dyn FnMut(usize, usize) -> Result<Vec<u8>, InputError>,
    ) -> Result<Vec<u8>, InputError> {
        let path = self.doc.path;
        let cap = self.limits.max_values.saturating_mul(8);
        let hw = self.hw;
        if !self.zlib {
            let h = take(0, hw)?;
            let n = self.uint(&h);
            if n > cap {
                return Err(InputError::Limit {
                    path: path.into(),
                    place: Place::Offset(at as u64),
                    message: format!("a data array claims {n} bytes"),
                    limit: cap,
                });
            }
            self.reserve(at, n, &format!("a data array of {n} bytes"))?;
            return take(hw, n as usize);
        }
        let h = take(0, 3 * hw)?;
        let nb = self.uint(&h[..hw]);
        let bs = self.uint(&h[hw..2 * hw]);
        let last = self.uint(&h[2 * hw..]);
        if nb > 1 << 24 {
            return Err(InputError::Limit {
                path: path.into(),
                place: Place::Offset(at as u64),
                message: format!("{nb} compressed blocks"),
                limit: 1 << 24,
            });
        }
        let total = if nb == 0 {
            0
        } else {
            (nb - 1)
                .saturating_mul(bs)
                .saturating_add(if last == 0 { bs } else { last })
        };
        if total > cap {
            return Err(InputError::Limit {
                path: path.into(),
                place: Place::Offset(at as u64),
                message: format!("a compressed array claims {total} bytes"),
                limit: cap,
            });
        }
        // Everything the blocks will take, inflated, before any is read or inflated.
        self.reserve(
            at,
            total.saturating_add(16 * nb),
            &format!("a compressed array of {nb} blocks inflating to {total} bytes"),
        )?;
        let sizes_b = take(3 * hw, nb as usize * hw)?;
        let sizes: Vec<u64> = sizes_b.chunks_exact(hw).map(|c| self.uint(c)).collect();
        let ctotal = sizes
            .iter()
            .try_fold(0u64, |a, &b| a.checked_add(b))
            .unwrap_or(u64::MAX);
        if ctotal > cap {
            return Err(err(
                path,
                at,
                format!("compressed block sizes add up to {ctotal} bytes"),
            ));
        }
        self.reserve(at, ctotal, &format!("{ctotal} compressed bytes"))?;
        let comp = take(3 * hw + nb as usize * hw, ctotal as usize)?;
        // Grow as the blocks inflate: the header's total is not trusted with an up-front allocation.
        let mut out = Vec::with_capacity((total as usize).min(ctotal.saturating_mul(4) as usize));
        let mut o = 0usize;
        for (k, &s) in sizes.iter().enumerate() {
            let want = if k + 1 == nb as usize && last != 0 { last } else { bs };
            let chunk = &comp[o..o + s as usize];
            o += s as usize;
            let before = out.len();
            flate2::read::ZlibDecoder::new(chunk)
                .take(want + 1)
                .read_to_end(&mut out)
                .map_err(|e| err(path, at, format!("compressed block {k} is corrupt ({e})")))?;
            if (out.len() - before) as u64 != want {
                return Err(err(
                    path,
                    at,
                    format!(
                        "compressed block {k} inflates to {} bytes, the header says {want}",
                        out.len() - before
                    ),
                ));
            }
        }
        Ok(out)
    }

    /// Values of a DataArray element.
    fn array(&self, e: usize) -> Result<Array, InputError> {
        let el = &self.doc.elems[e];
        let path = self.doc.path;
        let t = el.attr("type").unwrap_or("Float32");
        let w = width(t).ok_or_else(|| InputError::Unsupported {
            path: path.into(),
            place: Place::Offset(el.at as u64),
            message: format!("DataArray type '{t}'"),
        })?;
        let comps: usize = el
            .attr("NumberOfComponents")
            .unwrap_or("1")
            .trim()
            .parse()
            .ok()
            .filter(|&c| (1..=1024).contains(&c))
            .ok_or_else(|| err(path, el.at, "NumberOfComponents must be 1..1024"))?;
        let name = el.attr("Name").unwrap_or("").to_string();
        let fmt = el.attr("format").unwrap_or("ascii");
        let values = match fmt {
            "ascii" => self.ascii_values(el, &name)?,
            "binary" | "appended" => {
                let bytes = if fmt == "binary" {
                    self.inline_bytes(el, &name)?
                } else {
                    self.appended_bytes(el, &name)?
                };
                self.reserve(
                    el.at,
                    8 * (bytes.len() / w) as u64,
                    &format!("array '{name}' ({} values)", bytes.len() / w),
                )?;
                if bytes.len() % w != 0 {
                    return Err(err(
                        path,
                        el.at,
                        format!(
                            "array '{name}': {} bytes is not a whole number of {t} values",
                            bytes.len()
                        ),
                    ));
                }
                bytes.chunks_exact(w).map(|b| decode(t, b, self.big)).collect()
            }
            other => {
                return Err(InputError::Unsupported {
                    path: path.into(),
                    place: Place::Offset(el.at as u64),
                    message: format!("DataArray format '{other}'"),
                })
            }
        };
        if values.len() % comps != 0 {
            return Err(err(
                path,
                el.at,
                format!(
                    "array '{name}' has {} values, not a multiple of its {comps} components",
                    values.len()
                ),
            ));
        }
        Ok(Array { name, comps, values })
    }

    /// The numbers of an `ascii` DataArray, at most `max_values` of them.
    fn ascii_values(&self, el: &Elem<'_>, name: &str) -> Result<Vec<f64>, InputError> {
        let path = self.doc.path;
        let d = self.doc.d;
        let body = &d[el.body.0..el.body.1.max(el.body.0)];
        let s = std::str::from_utf8(body).map_err(|_| err(path, el.body.0, "ascii data are not text"))?;
        let mut v = Vec::new();
        for tok in s.split_ascii_whitespace() {
            if v.len() as u64 >= self.limits.max_values {
                return Err(InputError::Limit {
                    path: path.into(),
                    place: Place::Offset(el.at as u64),
                    message: format!("array '{name}' is too long"),
                    limit: self.limits.max_values,
                });
            }
            if v.len() % ASCII_STEP == 0 {
                self.reserve(el.at, 8 * ASCII_STEP as u64, &format!("array '{name}' (ascii)"))?;
            }
            v.push(
                tok.parse::<f64>()
                    .map_err(|_| err(path, el.body.0, format!("array '{name}': '{tok}' is not a number")))?,
            );
        }
        Ok(v)
    }

    /// The raw bytes of a `binary` (inline base64) DataArray.
    fn inline_bytes(&self, el: &Elem<'_>, name: &str) -> Result<Vec<u8>, InputError> {
        let path = self.doc.path;
        let body = el.body.1.saturating_sub(el.body.0) as u64;
        self.reserve(
            el.body.0,
            body / 4 * 3 + 3,
            &format!("array '{name}' (base64, {body} bytes)"),
        )?;
        let all = b64(path, self.doc.d, el.body.0, None)?;
        let mut take = |off: usize, n: usize| -> Result<Vec<u8>, InputError> {
            off.checked_add(n)
                .and_then(|e| all.get(off..e))
                .map(|s| s.to_vec())
                .ok_or_else(|| {
                    err(
                        path,
                        el.body.0,
                        format!("array '{name}': the binary data are shorter than their header says"),
                    )
                })
        };
        self.unpack(el.body.0, &mut take)
    }

    /// The raw bytes of an `appended` DataArray (raw or base64 `<AppendedData>`).
    fn appended_bytes(&self, el: &Elem<'_>, name: &str) -> Result<Vec<u8>, InputError> {
        let path = self.doc.path;
        let d = self.doc.d;
        let (start, is_b64) = self.doc.appended.ok_or_else(|| {
            err(
                path,
                el.at,
                format!("array '{name}' is appended but the file has no <AppendedData>"),
            )
        })?;
        let off: usize = el
            .attr("offset")
            .unwrap_or("0")
            .trim()
            .parse()
            .map_err(|_| err(path, el.at, "bad offset"))?;
        let base = start.checked_add(off).filter(|&b| b <= d.len()).ok_or_else(|| {
            err(
                path,
                el.at,
                format!("array '{name}': offset {off} is past the end of the file"),
            )
        })?;
        if is_b64 {
            // Decode as much as needed, group by group.
            let mut cache: Vec<u8> = Vec::new();
            let mut charged = 0usize;
            let mut take = |o: usize, n: usize| -> Result<Vec<u8>, InputError> {
                let end = o.checked_add(n).ok_or_else(|| err(path, base, "size overflow"))?;
                if cache.len() < end {
                    // Base64 yields at most 3 bytes per 4 left in the file.
                    let most = (d.len() - base) / 4 * 3 + 3;
                    let end_ = end.min(most);
                    if end_ > charged {
                        self.reserve(
                            base,
                            (end_ - charged) as u64,
                            &format!("array '{name}' (appended base64)"),
                        )?;
                        charged = end_;
                    }
                    cache = b64(path, d, base, Some(end))?;
                }
                cache.get(o..end).map(|s| s.to_vec()).ok_or_else(|| {
                    err(
                        path,
                        base,
                        format!("array '{name}': appended data end before the size their header gives"),
                    )
                })
            };
            self.unpack(base, &mut take)
        } else {
            let mut take = |o: usize, n: usize| -> Result<Vec<u8>, InputError> {
                base.checked_add(o)
                    .and_then(|s| Some((s, s.checked_add(n)?)))
                    .and_then(|(s, e)| d.get(s..e))
                    .map(|s| s.to_vec())
                    .ok_or_else(|| err(path, base + o.min(d.len()), format!("array '{name}': the appended block is shorter than its header says (the file is truncated)")))
            };
            self.unpack(base, &mut take)
        }
    }

    fn children(&self, parent: usize, name: &str) -> Vec<usize> {
        (0..self.doc.elems.len())
            .filter(|&i| self.doc.elems[i].parent == Some(parent) && self.doc.elems[i].name == name)
            .collect()
    }
    fn child(&self, parent: usize, name: &str) -> Option<usize> {
        self.children(parent, name).into_iter().next()
    }
    fn arrays(&self, parent: Option<usize>) -> Result<Vec<Array>, InputError> {
        match parent {
            Some(p) => self
                .children(p, "DataArray")
                .into_iter()
                .map(|e| self.array(e))
                .collect(),
            None => Ok(Vec::new()),
        }
    }
}

fn nums(path: &Path, at: usize, s: &str, n: usize, what: &str) -> Result<Vec<f64>, InputError> {
    let v: Vec<f64> = s
        .split_ascii_whitespace()
        .map(|t| t.parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| err(path, at, format!("{what} must be {n} numbers")))?;
    if v.len() != n {
        return Err(err(path, at, format!("{what} must be {n} numbers, found {}", v.len())));
    }
    Ok(v)
}

fn ids(path: &Path, at: usize, a: &Array, what: &str) -> Result<Vec<u64>, InputError> {
    a.values
        .iter()
        .map(|&x| {
            if x >= 0.0 && x.fract() == 0.0 && x < 9e15 {
                Ok(x as u64)
            } else {
                Err(err(path, at, format!("{what}: {x} is not a valid index")))
            }
        })
        .collect()
}

/// Parses an XML VTK data file.
pub fn parse(path: &Path, d: &[u8], limits: &Limits, ledger: &Reservation) -> Result<DataSet, InputError> {
    let doc = scan(path, d)?;
    let root = doc
        .elems
        .iter()
        .position(|e| e.name == "VTKFile")
        .ok_or_else(|| err(path, 0, "no <VTKFile> element"))?;
    let (kind, ctx) = context(doc, root, limits, ledger)?;
    let ds = ctx
        .child(root, &kind)
        .ok_or_else(|| err(path, 0, format!("no <{kind}> element inside <VTKFile>")))?;
    let piece = ctx.single_piece(ds)?;
    let time = ctx.field_time(ds)?;
    let geometry = match kind.as_str() {
        "ImageData" => ctx.image_data(ds)?,
        "RectilinearGrid" => ctx.rectilinear(piece)?,
        "StructuredGrid" => ctx.structured(piece)?,
        "UnstructuredGrid" => ctx.unstructured(piece)?,
        "PolyData" => ctx.poly_data(piece)?,
        other => {
            return Err(InputError::Unsupported {
                path: path.into(),
                place: Place::Offset(r_at(&ctx, root)),
                message: format!("VTKFile type '{other}'"),
            })
        }
    };
    let cell_data = ctx.arrays(ctx.child(piece, "CellData"))?;
    let point_data = ctx.arrays(ctx.child(piece, "PointData"))?;
    Ok(DataSet {
        geometry,
        cell_data,
        point_data,
        time,
    })
}

/// The `<VTKFile>` attributes: data set type, byte order, header type and compressor.
fn context<'a>(
    doc: Doc<'a>,
    root: usize,
    limits: &'a Limits,
    ledger: &'a Reservation,
) -> Result<(String, Ctx<'a>), InputError> {
    let path = doc.path;
    let r = &doc.elems[root];
    let kind = r.attr("type").unwrap_or("").to_string();
    let big = r.attr("byte_order") == Some("BigEndian");
    let hw = if r.attr("header_type") == Some("UInt64") { 8 } else { 4 };
    let zlib = match r.attr("compressor") {
        None | Some("") => false,
        Some("vtkZLibDataCompressor") => true,
        Some(other) => {
            return Err(InputError::Unsupported {
                path: path.into(),
                place: Place::Offset(r.at as u64),
                message: format!("compressor {other} (zlib only)"),
            })
        }
    };
    let ctx = Ctx {
        doc,
        big,
        hw,
        zlib,
        limits,
        ledger,
    };
    Ok((kind, ctx))
}

/// The array named `n` among `arrays`.
fn named<'x>(arrays: &'x [Array], n: &str) -> Option<&'x Array> {
    arrays.iter().find(|a| a.name == n)
}

/// `offsets` (the end of each cell in `conn`) as cell starts and ends, checked to increase and
/// stay within the `n_conn` connectivity entries.
fn cell_offsets(path: &Path, at: usize, offs: &[u64], n_conn: usize) -> Result<Vec<usize>, InputError> {
    let mut offsets = Vec::with_capacity(offs.len() + 1);
    offsets.push(0usize);
    for &o in offs {
        if o < *offsets.last().unwrap_or(&0) as u64 || o > n_conn as u64 {
            return Err(err(
                path,
                at,
                format!("cell offset {o} is out of order or past the {n_conn} connectivity entries"),
            ));
        }
        offsets.push(o as usize);
    }
    Ok(offsets)
}

/// The face stream of each polyhedron (type 42) from the `faces` and `faceoffsets` arrays;
/// empty for other cells.
fn polyhedron_faces(path: &Path, at: usize, arrays: &[Array], types: &[u8]) -> Result<Vec<Vec<u64>>, InputError> {
    let fs = ids(
        path,
        at,
        named(arrays, "faces").ok_or_else(|| err(path, at, "polyhedra need a faces array"))?,
        "faces",
    )?;
    // faceoffsets: the end of each polyhedron's stream in `faces`, -1 for other cells.
    let fo_a = named(arrays, "faceoffsets").ok_or_else(|| err(path, at, "polyhedra need a faceoffsets array"))?;
    let fo: Vec<i64> = fo_a
        .values
        .iter()
        .map(|&x| {
            if x >= -1.0 && x.fract() == 0.0 && x < 9e15 {
                Ok(x as i64)
            } else {
                Err(err(path, at, format!("faceoffsets: {x} is not a valid offset")))
            }
        })
        .collect::<Result<_, _>>()?;
    if fo.len() != types.len() {
        return Err(err(path, at, "faceoffsets must have one entry per cell"));
    }
    let mut faces = Vec::new();
    let mut start = 0usize;
    for (i, &o) in fo.iter().enumerate() {
        if types[i] != 42 {
            faces.push(Vec::new());
            continue;
        }
        let end = usize::try_from(o).map_err(|_| err(path, at, format!("polyhedron cell {i} has faceoffset {o}")))?;
        let s = fs
            .get(start..end)
            .ok_or_else(|| err(path, at, format!("faceoffsets of cell {i} are out of range")))?;
        faces.push(s.to_vec());
        start = end;
    }
    Ok(faces)
}

impl Ctx<'_> {
    /// The one `<Piece>` of the data set element `ds`.
    fn single_piece(&self, ds: usize) -> Result<usize, InputError> {
        let pieces = self.children(ds, "Piece");
        if pieces.len() != 1 {
            return Err(InputError::Unsupported {
                path: self.doc.path.into(),
                place: Place::Offset(self.doc.elems[ds].at as u64),
                message: format!("{} pieces (one piece per file is read)", pieces.len()),
            });
        }
        Ok(pieces[0])
    }

    /// The TimeValue of the data set's `<FieldData>`, if any.
    fn field_time(&self, ds: usize) -> Result<Option<f64>, InputError> {
        let mut time = None;
        if let Some(fd) = self.child(ds, "FieldData") {
            for a in self.arrays(Some(fd))? {
                if a.name == "TimeValue" {
                    time = a.values.first().copied();
                }
            }
        }
        Ok(time)
    }

    /// The piece's `<Points><DataArray>` (3 components).
    fn points(&self, piece: usize) -> Result<Vec<[f64; 3]>, InputError> {
        let path = self.doc.path;
        let pat = self.doc.elems[piece].at;
        let p = self
            .child(piece, "Points")
            .and_then(|p| self.child(p, "DataArray"))
            .ok_or_else(|| err(path, pat, "the piece has no <Points><DataArray>"))?;
        let a = self.array(p)?;
        if a.comps != 3 {
            return Err(err(path, self.doc.elems[p].at, "points need 3 components"));
        }
        self.reserve(self.doc.elems[p].at, 8 * a.values.len() as u64, "the points")?;
        Ok(a.values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
    }

    /// Node counts per axis of the extent attribute `key` of element `e`, checked against the
    /// limits.
    fn extent(&self, e: usize, key: &str) -> Result<[usize; 3], InputError> {
        let path = self.doc.path;
        let el = &self.doc.elems[e];
        let s = el
            .attr(key)
            .ok_or_else(|| err(path, el.at, format!("no {key} attribute")))?;
        let v = nums(path, el.at, s, 6, key)?;
        let mut dims = [0usize; 3];
        for a in 0..3 {
            let n = v[2 * a + 1] - v[2 * a] + 1.0;
            if !(1.0..1e9).contains(&n) {
                return Err(err(path, el.at, format!("{key} is not a valid extent")));
            }
            dims[a] = n as usize;
        }
        if dims
            .iter()
            .try_fold(1u64, |a, &b| a.checked_mul(b as u64))
            .is_none_or(|n| n > self.limits.max_mesh_items)
        {
            return Err(InputError::Limit {
                path: path.into(),
                place: Place::Offset(el.at as u64),
                message: format!("{key} {s}"),
                limit: self.limits.max_mesh_items,
            });
        }
        Ok(dims)
    }

    /// A count attribute of element `e` (`NumberOfPoints`, `NumberOfCells`), checked against
    /// the limits before any array is read; `None` when absent.
    fn count_attr(&self, e: usize, key: &str) -> Result<Option<u64>, InputError> {
        let el = &self.doc.elems[e];
        let Some(v) = el.attr(key) else { return Ok(None) };
        let n: u64 = v
            .trim()
            .parse()
            .map_err(|_| err(self.doc.path, el.at, format!("{key} '{v}' is not a count")))?;
        if n > self.limits.max_mesh_items {
            return Err(InputError::Limit {
                path: self.doc.path.into(),
                place: Place::Offset(el.at as u64),
                message: format!("{key}=\"{n}\""),
                limit: self.limits.max_mesh_items,
            });
        }
        Ok(Some(n))
    }

    /// ImageData: WholeExtent, Origin and Spacing of the data set element `ds`.
    fn image_data(&self, ds: usize) -> Result<Geometry, InputError> {
        let path = self.doc.path;
        let el = &self.doc.elems[ds];
        let dims = self.extent(ds, "WholeExtent")?;
        let ext = nums(path, el.at, el.attr("WholeExtent").unwrap_or(""), 6, "WholeExtent")?;
        let o = nums(path, el.at, el.attr("Origin").unwrap_or("0 0 0"), 3, "Origin")?;
        let s = nums(path, el.at, el.attr("Spacing").unwrap_or("1 1 1"), 3, "Spacing")?;
        Ok(Geometry::Image {
            dims,
            origin: [o[0] + ext[0] * s[0], o[1] + ext[2] * s[1], o[2] + ext[4] * s[2]],
            spacing: [s[0], s[1], s[2]],
        })
    }

    /// RectilinearGrid: the three DataArrays of `<Coordinates>`.
    fn rectilinear(&self, piece: usize) -> Result<Geometry, InputError> {
        let path = self.doc.path;
        let pat = self.doc.elems[piece].at;
        let c = self
            .child(piece, "Coordinates")
            .ok_or_else(|| err(path, pat, "the piece has no <Coordinates>"))?;
        let a = self.arrays(Some(c))?;
        if a.len() != 3 {
            return Err(err(
                path,
                self.doc.elems[c].at,
                format!("<Coordinates> needs 3 DataArrays, found {}", a.len()),
            ));
        }
        let mut it = a.into_iter().map(|a| a.values);
        let (x, y, z) = (
            it.next().unwrap_or_default(),
            it.next().unwrap_or_default(),
            it.next().unwrap_or_default(),
        );
        Ok(Geometry::Rectilinear { coords: [x, y, z] })
    }

    /// StructuredGrid: the piece's Extent and one point per node.
    fn structured(&self, piece: usize) -> Result<Geometry, InputError> {
        let pat = self.doc.elems[piece].at;
        let dims = self.extent(piece, "Extent")?;
        let points = self.points(piece)?;
        if points.len() != dims.iter().product::<usize>() {
            return Err(err(
                self.doc.path,
                pat,
                format!(
                    "Extent gives {} points but <Points> has {}",
                    dims.iter().product::<usize>(),
                    points.len()
                ),
            ));
        }
        Ok(Geometry::Structured { dims, points })
    }

    /// UnstructuredGrid: points, `<Cells>` connectivity, offsets and types, and the face
    /// streams of polyhedra.
    fn unstructured(&self, piece: usize) -> Result<Geometry, InputError> {
        let path = self.doc.path;
        let pat = self.doc.elems[piece].at;
        let n_points = self.count_attr(piece, "NumberOfPoints")?;
        let n_cells = self.count_attr(piece, "NumberOfCells")?;
        let points = self.points(piece)?;
        if n_points.is_some_and(|n| n != points.len() as u64) {
            return Err(err(
                path,
                pat,
                format!(
                    "NumberOfPoints is {} but <Points> holds {} points",
                    n_points.unwrap_or(0),
                    points.len()
                ),
            ));
        }
        let c = self
            .child(piece, "Cells")
            .ok_or_else(|| err(path, pat, "the piece has no <Cells>"))?;
        let cat = self.doc.elems[c].at;
        let arrays = self.arrays(Some(c))?;
        let get = |n: &str| named(&arrays, n);
        let conn = self.ids(
            cat,
            get("connectivity").ok_or_else(|| err(path, cat, "no connectivity array"))?,
            "connectivity",
        )?;
        let offs = self.ids(
            cat,
            get("offsets").ok_or_else(|| err(path, cat, "no offsets array"))?,
            "offsets",
        )?;
        let types: Vec<u8> = self
            .ids(
                cat,
                get("types").ok_or_else(|| err(path, cat, "no types array"))?,
                "types",
            )?
            .into_iter()
            .map(|t| t.min(255) as u8)
            .collect();
        if offs.len() != types.len() {
            return Err(err(
                path,
                cat,
                format!("{} offsets for {} cell types", offs.len(), types.len()),
            ));
        }
        self.reserve(
            cat,
            8 * (offs.len() as u64 + 1) + types.len() as u64,
            "the cell offsets and types",
        )?;
        if n_cells.is_some_and(|n| n != types.len() as u64) {
            return Err(err(
                path,
                pat,
                format!(
                    "NumberOfCells is {} but <Cells> holds {} cell types",
                    n_cells.unwrap_or(0),
                    types.len()
                ),
            ));
        }
        let offsets = cell_offsets(path, cat, &offs, conn.len())?;
        let mut faces = Vec::new();
        if types.contains(&42) {
            let n_faces = named(&arrays, "faces").map_or(0, |a| a.values.len() as u64);
            self.reserve(
                cat,
                32 * (types.len() as u64) + 24 * n_faces,
                &format!("the face streams of {} cells", types.len()),
            )?;
            faces = polyhedron_faces(path, cat, &arrays, &types)?;
        }
        Ok(Geometry::Unstructured {
            points,
            types,
            offsets,
            conn,
            faces,
        })
    }

    /// PolyData: points and the `<Polys>` connectivity and offsets.
    fn poly_data(&self, piece: usize) -> Result<Geometry, InputError> {
        let path = self.doc.path;
        let points = self.points(piece)?;
        let mut polys = Vec::new();
        if let Some(pe) = self.child(piece, "Polys") {
            let at = self.doc.elems[pe].at;
            let arrays = self.arrays(Some(pe))?;
            let get = |n: &str| named(&arrays, n);
            let conn = self.ids(
                at,
                get("connectivity").ok_or_else(|| err(path, at, "no connectivity array"))?,
                "connectivity",
            )?;
            let offs = self.ids(
                at,
                get("offsets").ok_or_else(|| err(path, at, "no offsets array"))?,
                "offsets",
            )?;
            self.reserve(
                at,
                24 * offs.len() as u64 + 8 * conn.len() as u64,
                &format!("{} polygons", offs.len()),
            )?;
            let mut start = 0usize;
            for &o in &offs {
                let end = usize::try_from(o).map_err(|_| err(path, at, "polygon offset too large"))?;
                let s = conn.get(start..end).ok_or_else(|| {
                    err(
                        path,
                        at,
                        format!("polygon offset {o} is out of order or past the connectivity"),
                    )
                })?;
                polys.push(s.to_vec());
                start = end;
            }
        }
        Ok(Geometry::Poly { points, polys })
    }
}

fn r_at(ctx: &Ctx<'_>, e: usize) -> u64 {
    ctx.doc.elems[e].at as u64
}

/// The `<DataSet timestep= file=>` entries of a `.pvd` collection.
pub fn pvd(path: &Path, d: &[u8]) -> Result<Vec<(Option<f64>, String, Place)>, InputError> {
    let doc = scan(path, d)?;
    let mut out = Vec::new();
    for e in doc.elems.iter().filter(|e| e.name == "DataSet") {
        let file = e
            .attr("file")
            .ok_or_else(|| err(path, e.at, "<DataSet> without a file attribute"))?;
        if e.attr("part").is_some_and(|p| p.trim() != "0") {
            continue;
        }
        let t = match e.attr("timestep") {
            Some(s) => Some(
                s.trim()
                    .parse::<f64>()
                    .map_err(|_| err(path, e.at, format!("timestep '{s}' is not a number")))?,
            ),
            None => None,
        };
        out.push((t, file.to_string(), Place::Offset(e.at as u64)));
    }
    Ok(out)
}

/// One data set of a `.vtm` multiblock file: its block path (`boundary/walls`), its name and
/// file (relative to the `.vtm`).
#[derive(Debug, Clone, PartialEq)]
pub struct BlockEntry {
    /// Names of the enclosing blocks, outermost first.
    pub blocks: Vec<String>,
    /// The data set's own name (`internal`, `walls`, …), or its index.
    pub name: String,
    /// File, relative to the `.vtm`.
    pub file: String,
}

/// True when `d` is an XML VTK file of type `vtkMultiBlockDataSet`.
pub fn is_multiblock(d: &[u8]) -> bool {
    let head = &d[..d.len().min(512)];
    head.windows(27)
        .any(|w| w == b"type=\"vtkMultiBlockDataSet\"" || w == b"type='vtkMultiBlockDataSet'")
}

/// The data sets of a `.vtm` multiblock file, and the TimeValue its FieldData states.
pub fn multiblock(path: &Path, d: &[u8], limits: &Limits) -> Result<(Vec<BlockEntry>, Option<f64>), InputError> {
    let doc = scan(path, d)?;
    let mut out = Vec::new();
    let mut time = None;
    for (i, e) in doc.elems.iter().enumerate() {
        if e.name == "DataSet" {
            let Some(file) = e.attr("file") else { continue };
            let mut blocks = Vec::new();
            let mut p = e.parent;
            while let Some(q) = p {
                if doc.elems[q].name == "Block" {
                    blocks.push(
                        doc.elems[q]
                            .attr("name")
                            .or(doc.elems[q].attr("index"))
                            .unwrap_or("")
                            .to_string(),
                    );
                }
                p = doc.elems[q].parent;
            }
            blocks.reverse();
            let name = e.attr("name").or(e.attr("index")).unwrap_or("").to_string();
            out.push(BlockEntry {
                blocks,
                name,
                file: file.to_string(),
            });
        }
        if e.name == "DataArray" && e.attr("Name") == Some("TimeValue") {
            let ledger = limits.budget.reservation();
            let ctx = Ctx {
                doc: scan(path, d)?,
                big: false,
                hw: 4,
                zlib: false,
                limits,
                ledger: &ledger,
            };
            if e.attr("format").unwrap_or("ascii") == "ascii" {
                time = ctx.array(i)?.values.first().copied();
            }
        }
    }
    Ok((out, time))
}
