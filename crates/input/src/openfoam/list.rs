//! OpenFOAM lists: `N ( … )` in ASCII or binary, `N{value}` (uniform), `( … )` without a count,
//! of scalars, vectors (`(x y z)`) and labels.
//!
//! Invariant: the count is checked against the limits and the bytes left, and its memory (8
//! bytes per scalar, 4 per label) charged to the lexer's ledger, before the list is allocated;
//! lists without a count are charged as they grow. A binary block is exactly
//! `N × components × width` bytes between `(` and `)`.
//! Values are returned as written (no unit conversion); vectors flattened `x y z x y z …`.
use super::lexer::{Lexer, Tok};
use crate::InputError;

/// Values a list without a count is charged for at a time.
const UNCOUNTED_STEP: usize = 4096;

/// Label lists shorter than this (a face's points) are not charged one by one: their bytes
/// fit in the file's own and the face list charges their copy.
const SMALL_LIST: usize = 256;

/// Reads a list of `comps`-component scalars (1 = scalar, 3 = vector), flattened.
pub(crate) fn scalars(lx: &mut Lexer<'_>, comps: usize, what: &str, limit: u64) -> Result<Vec<f64>, InputError> {
    let at = lx.pos;
    match lx.peek()? {
        Tok::Num(_) => {}
        Tok::Punct(b'(') if !lx.header.binary => return scalars_uncounted(lx, comps, what, limit),
        t => {
            return Err(lx.err_at(
                at,
                format!("expected the size of the list of {what}, found {}", t.describe()),
            ));
        }
    }
    let n = lx.count(&format!("(size of the list of {what})"))?;
    let cap = limit / comps as u64;
    if let Tok::Punct(b'{') = lx.peek()? {
        lx.next()?;
        let n = lx.check_count(n, 0, cap, what)?;
        lx.reserve(8 * (n * comps) as u64, &format!("the uniform list of {n} {what}"))?;
        let v = element(lx, comps, what)?;
        lx.expect_punct(b'}', &format!("closing the uniform list of {what}"))?;
        let mut out = Vec::with_capacity(n * comps);
        for _ in 0..n {
            out.extend_from_slice(&v);
        }
        return Ok(out);
    }
    lx.expect_punct(b'(', &format!("opening the list of {n} {what}"))?;
    if lx.header.binary {
        let w = lx.header.arch.scalar_bytes;
        let n = lx.check_count(n, (w * comps) as u64, cap, what)?;
        lx.reserve(8 * (n * comps) as u64, &format!("the list of {n} {what}"))?;
        let bytes = lx.raw(n * w * comps, what)?;
        let out: Vec<f64> = bytes.chunks_exact(w).map(|b| lx.scalar_at(b)).collect();
        lx.expect_punct(b')', &format!("after the binary block of {n} {what}"))?;
        return Ok(out);
    }
    let min = if comps == 1 { 2 } else { 2 + 2 * comps as u64 };
    let n = lx.check_count(n, min, cap, what)?;
    lx.reserve(8 * (n * comps) as u64, &format!("the list of {n} {what}"))?;
    let mut out = Vec::with_capacity(n * comps);
    for i in 0..n {
        if comps == 1 {
            out.push(lx.scalar(&format!("({what} {i} of {n})"))?);
        } else {
            out.extend_from_slice(&element(lx, comps, what)?);
        }
    }
    lx.expect_punct(b')', &format!("closing the list of {n} {what} (is the count right?)"))?;
    Ok(out)
}

fn scalars_uncounted(lx: &mut Lexer<'_>, comps: usize, what: &str, limit: u64) -> Result<Vec<f64>, InputError> {
    lx.expect_punct(b'(', "")?;
    let mut out = Vec::new();
    loop {
        if let Tok::Punct(b')') = lx.peek()? {
            lx.next()?;
            return Ok(out);
        }
        if out.len() as u64 >= limit {
            return Err(InputError::Limit {
                path: lx.path.to_path_buf(),
                place: lx.place(lx.pos),
                message: format!("the list of {what} is longer than the limits allow"),
                limit,
            });
        }
        if out.len() % UNCOUNTED_STEP == 0 {
            lx.reserve(8 * UNCOUNTED_STEP as u64, &format!("the list of {what} (no count)"))?;
        }
        out.extend_from_slice(&element(lx, comps, what)?);
    }
}

/// One element: a number, or `(a b c)` for `comps` > 1.
fn element(lx: &mut Lexer<'_>, comps: usize, what: &str) -> Result<Vec<f64>, InputError> {
    if comps == 1 {
        return Ok(vec![lx.scalar(&format!("(one of the {what})"))?]);
    }
    lx.expect_punct(b'(', &format!("opening one of the {what}"))?;
    let mut v = Vec::with_capacity(comps);
    for _ in 0..comps {
        v.push(lx.scalar(&format!("(a component of one of the {what})"))?);
    }
    lx.expect_punct(b')', &format!("after the {comps} components of one of the {what}"))?;
    Ok(v)
}

/// Converts a label to `u32`, rejecting values that do not fit.
pub(crate) fn to_u32(lx: &Lexer<'_>, at: usize, v: u64, what: &str) -> Result<u32, InputError> {
    u32::try_from(v)
        .ok()
        .filter(|&x| x < u32::MAX)
        .ok_or_else(|| lx.err_at(at, format!("{what} {v} is negative or too large")))
}

/// Reads a list of labels.
pub(crate) fn labels(lx: &mut Lexer<'_>, what: &str, limit: u64) -> Result<Vec<u32>, InputError> {
    let at = lx.pos;
    let n = match lx.peek()? {
        Tok::Num(_) => Some(lx.count(&format!("(size of the list of {what})"))?),
        Tok::Punct(b'(') if !lx.header.binary => None,
        t => {
            return Err(lx.err_at(
                at,
                format!("expected the size of the list of {what}, found {}", t.describe()),
            ));
        }
    };
    if let Some(n) = n {
        if let Tok::Punct(b'{') = lx.peek()? {
            lx.next()?;
            let n = lx.check_count(n, 0, limit, what)?;
            lx.reserve(4 * n as u64, &format!("the uniform list of {n} {what}"))?;
            let at = lx.pos;
            let v = lx.count(what)?;
            let v = to_u32(lx, at, v, what)?;
            lx.expect_punct(b'}', &format!("closing the uniform list of {what}"))?;
            return Ok(vec![v; n]);
        }
    }
    lx.expect_punct(b'(', &format!("opening the list of {what}"))?;
    let Some(n) = n else {
        let mut out = Vec::new();
        loop {
            if let Tok::Punct(b')') = lx.peek()? {
                lx.next()?;
                return Ok(out);
            }
            lx.check_count(out.len() as u64 + 1, 0, limit, what)?;
            if out.len() % UNCOUNTED_STEP == 0 {
                lx.reserve(4 * UNCOUNTED_STEP as u64, &format!("the list of {what} (no count)"))?;
            }
            let at = lx.pos;
            let v = lx.count(what)?;
            out.push(to_u32(lx, at, v, what)?);
        }
    };
    if lx.header.binary {
        let w = lx.header.arch.label_bytes;
        let n = lx.check_count(n, w as u64, limit, what)?;
        if n >= SMALL_LIST {
            lx.reserve(4 * n as u64, &format!("the list of {n} {what}"))?;
        }
        let start = lx.pos;
        let bytes = lx.raw(n * w, what)?;
        let mut out = Vec::with_capacity(n);
        for (i, b) in bytes.chunks_exact(w).enumerate() {
            out.push(to_u32(lx, start + i * w, lx.label_at(b), what)?);
        }
        lx.expect_punct(b')', &format!("after the binary block of {n} {what}"))?;
        return Ok(out);
    }
    let n = lx.check_count(n, 2, limit, what)?;
    if n >= SMALL_LIST {
        lx.reserve(4 * n as u64, &format!("the list of {n} {what}"))?;
    }
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let at = lx.pos;
        let v = lx.count(what)?;
        out.push(to_u32(lx, at, v, what)?);
    }
    lx.expect_punct(b')', &format!("closing the list of {n} {what} (is the count right?)"))?;
    Ok(out)
}
