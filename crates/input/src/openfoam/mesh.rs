//! `constant/polyMesh`: points (m), faces (faceList or faceCompactList), owner, neighbour and
//! the boundary patch list, each plain or gzipped, ASCII or binary.
//!
//! Invariant: everything returned has been checked for counts and index ranges that would
//! make [`sightline_field::PolyMesh::new`] fail obscurely; the final consistency check is
//! `PolyMesh::new` itself. Coordinates in m, OpenFOAM's frame.
use super::lexer::{Lexer, Source, Tok};
use super::list;
use crate::{InputError, Limits, Reservation};

/// One entry of the `boundary` file.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryEntry {
    /// Patch name.
    pub name: String,
    /// Patch type (`wall`, `patch`, `empty`, …).
    pub kind: String,
    /// Number of faces.
    pub n_faces: u32,
    /// First face.
    pub start_face: u32,
}

/// Reads a `points` file (vectorField).
pub(crate) fn parse_points(src: &Source, limits: &Limits, ledger: &Reservation) -> Result<Vec<[f64; 3]>, InputError> {
    let mut lx = Lexer::new(src, limits, ledger)?;
    let flat = list::scalars(&mut lx, 3, "points", limits.max_mesh_items.saturating_mul(3))?;
    let pts: Vec<[f64; 3]> = flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    if let Some(i) = pts.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
        return Err(lx.err_at(0, format!("point {i} has a coordinate that is not a finite number")));
    }
    Ok(pts)
}

/// Reads a `faces` file (faceList or faceCompactList) into offsets and point ids.
pub(crate) fn parse_faces(
    src: &Source,
    limits: &Limits,
    ledger: &Reservation,
) -> Result<(Vec<u32>, Vec<u32>), InputError> {
    let mut lx = Lexer::new(src, limits, ledger)?;
    let lim = limits.max_mesh_items;
    if lx.header.class == "faceCompactList" {
        let offsets = list::labels(&mut lx, "face offsets", lim.saturating_add(1))?;
        let at = lx.pos;
        let points = list::labels(&mut lx, "face point ids", lim.saturating_mul(16))?;
        if offsets.is_empty() {
            return Err(lx.err_at(at, "a faceCompactList needs at least one offset (0)"));
        }
        if offsets[0] != 0 || offsets.windows(2).any(|w| w[1] < w[0]) {
            return Err(lx.err_at(at, "face offsets must start at 0 and never decrease"));
        }
        if offsets.last().copied().unwrap_or(0) as usize != points.len() {
            return Err(lx.err_at(
                at,
                format!(
                    "the last face offset is {} but {} face point ids follow",
                    offsets.last().copied().unwrap_or(0),
                    points.len()
                ),
            ));
        }
        return Ok((offsets, points));
    }
    // faceList: N ( k(a b c …) … ); in binary each face is k(<k labels>).
    let n = lx.count("(number of faces)")?;
    let min = if lx.header.binary {
        3 + 3 * lx.header.arch.label_bytes as u64
    } else {
        8
    };
    let n = lx.check_count(n, min, lim, "faces")?;
    lx.expect_punct(b'(', "opening the face list")?;
    // Offsets, and 4 point ids per face (quadrilaterals); more is charged after the loop.
    lx.reserve(4 * (n as u64 + 1) + 16 * n as u64, &format!("the list of {n} faces"))?;
    let mut offsets = Vec::with_capacity(n + 1);
    offsets.push(0u32);
    let mut pts = Vec::with_capacity(n * 4);
    for i in 0..n {
        let sub = list::labels(&mut lx, &format!("point ids of face {i}"), lim)?;
        pts.extend_from_slice(&sub);
        let end = u32::try_from(pts.len()).map_err(|_| lx.err("too many face points"))?;
        offsets.push(end);
    }
    if pts.capacity() > 4 * n {
        lx.reserve(
            4 * (pts.capacity() - 4 * n) as u64,
            &format!("the point ids of {n} faces"),
        )?;
    }
    lx.expect_punct(b')', &format!("closing the list of {n} faces"))?;
    Ok((offsets, pts))
}

/// Reads an `owner` or `neighbour` file; `most` entries at most (the face count, when known).
/// A count above `most` is refused before the list is allocated, after the usual checks
/// against the limits and the bytes left (so a truncated file is still reported as such).
pub(crate) fn parse_labels(
    src: &Source,
    what: &str,
    most: Option<u64>,
    limits: &Limits,
    ledger: &Reservation,
) -> Result<Vec<u32>, InputError> {
    let mut lx = Lexer::new(src, limits, ledger)?;
    if let Some(most) = most {
        let save = lx.pos;
        if let Tok::Num(_) = lx.peek()? {
            let at = lx.pos;
            let n = lx.count(&format!("(size of the list of {what})"))?;
            let min = match lx.peek()? {
                Tok::Punct(b'{') => 0,
                _ if lx.header.binary => lx.header.arch.label_bytes as u64,
                _ => 2,
            };
            lx.check_count(n, min, limits.max_mesh_items, what)?;
            if n > most {
                return Err(InputError::Limit {
                    path: src.path.clone(),
                    place: lx.place(at),
                    message: format!("the file claims {n} {what} but the faces file holds {most} faces"),
                    limit: most,
                });
            }
        }
        lx.pos = save;
    }
    list::labels(&mut lx, what, limits.max_mesh_items)
}

/// Reads the `boundary` file.
pub(crate) fn parse_boundary(
    src: &Source,
    limits: &Limits,
    ledger: &Reservation,
) -> Result<Vec<BoundaryEntry>, InputError> {
    let mut lx = Lexer::new(src, limits, ledger)?;
    let n = lx.count("(number of patches)")?;
    let n = lx.check_count(n, 8, 1 << 20, "patches")?;
    lx.expect_punct(b'(', "opening the patch list")?;
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let at = lx.pos;
        let name = match lx.next()? {
            Tok::Word(w) | Tok::Str(w) => w.to_string(),
            t => return Err(lx.err_at(at, format!("expected a patch name, found {}", t.describe()))),
        };
        let start = lx.pos;
        lx.expect_punct(b'{', &format!("after patch name '{name}'"))?;
        let (mut kind, mut n_faces, mut start_face) = (None, None, None);
        loop {
            let at = lx.pos;
            let key = match lx.next()? {
                Tok::Punct(b'}') => break,
                Tok::Word(w) => w,
                t => {
                    return Err(lx.err_at(
                        at,
                        format!("expected a keyword in patch '{name}', found {}", t.describe()),
                    ))
                }
            };
            let vat = lx.pos;
            let first = skip_entry(&mut lx)?;
            match key {
                "type" => kind = first.map(str::to_string),
                "nFaces" | "startFace" => {
                    let v = first
                        .and_then(|s| s.parse::<u32>().ok())
                        .ok_or_else(|| lx.err_at(vat, format!("'{key}' of patch '{name}' must be an integer")))?;
                    if key == "nFaces" {
                        n_faces = Some(v)
                    } else {
                        start_face = Some(v)
                    }
                }
                _ => {}
            }
        }
        let missing = |k: &str| lx.err_at(start, format!("patch '{name}' has no '{k}' entry"));
        out.push(BoundaryEntry {
            kind: kind.ok_or_else(|| missing("type"))?,
            n_faces: n_faces.ok_or_else(|| missing("nFaces"))?,
            start_face: start_face.ok_or_else(|| missing("startFace"))?,
            name,
        });
    }
    lx.expect_punct(b')', &format!("closing the list of {n} patches"))?;
    Ok(out)
}

/// Skips one dictionary entry's value up to its `;` (or a `{…}` sub-dictionary), returning the
/// first word or number of the value. Binary `List<T> N (…)` blocks are jumped over.
pub(crate) fn skip_entry<'a>(lx: &mut Lexer<'a>) -> Result<Option<&'a str>, InputError> {
    let mut first = None;
    let mut depth = 0usize;
    loop {
        let at = lx.pos;
        let t = lx.next()?;
        match t {
            Tok::Eof => return Err(lx.err_at(at, "end of file inside an entry (a ';' or '}' is missing)")),
            Tok::Punct(b';') if depth == 0 => return Ok(first),
            Tok::Punct(b'(' | b'[' | b'{') => {
                if depth == 0 && first.is_none() && t == Tok::Punct(b'{') {
                    // A sub-dictionary: skip to its matching brace.
                    depth = 1;
                    while depth > 0 {
                        let at = lx.pos;
                        match lx.next()? {
                            Tok::Punct(b'{') => depth += 1,
                            Tok::Punct(b'}') => depth -= 1,
                            Tok::Eof => return Err(lx.err_at(at, "end of file inside a sub-dictionary")),
                            Tok::Word(w) if w.starts_with("List<") => skip_binary_list(lx, w)?,
                            _ => {}
                        }
                    }
                    return Ok(None);
                }
                depth += 1;
            }
            Tok::Punct(b')' | b']' | b'}') => {
                depth = depth
                    .checked_sub(1)
                    .ok_or_else(|| lx.err_at(at, format!("unbalanced {} in an entry", t.describe())))?;
            }
            Tok::Word(w) => {
                if w.starts_with("List<") {
                    skip_binary_list(lx, w)?;
                }
                first = first.or(Some(w));
            }
            Tok::Num(w) | Tok::Str(w) => first = first.or(Some(w)),
            Tok::Punct(_) => {}
        }
    }
}

/// After a `List<T>` word in a binary file, jumps over `N (<bytes>)`.
fn skip_binary_list(lx: &mut Lexer<'_>, word: &str) -> Result<(), InputError> {
    if !lx.header.binary {
        return Ok(());
    }
    let comps = match word {
        "List<scalar>" | "List<sphericalTensor>" => 1,
        "List<vector>" => 3,
        "List<symmTensor>" => 6,
        "List<tensor>" => 9,
        _ => return Ok(()),
    };
    let Tok::Num(_) = lx.peek()? else { return Ok(()) };
    let n = lx.count("(list size)")?;
    if let Tok::Punct(b'{') = lx.peek()? {
        return Ok(()); // uniform N{v}: text, the caller's loop skips it
    }
    lx.expect_punct(b'(', "opening a binary list")?;
    let w = (lx.header.arch.scalar_bytes * comps) as u64;
    let n = lx.check_count(n, w, lx.limits.max_values, "list values")?;
    lx.raw(n * w as usize, "a skipped list")?;
    lx.expect_punct(b')', "closing a binary list")
}
