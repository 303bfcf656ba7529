//! EnSight Gold variable files (scalars, vectors, tensors), per node and per element: a description line, then per
//! part its values (`coordinates` or `block` per node; one list per element type, or `block`,
//! per element), as the geometry's parts and blocks say how many.
//!
//! Invariants: the number of values of each list is the geometry's (nodes of the part, or
//! elements of its n-th block of that type), never the file's; a part the geometry lacks is an
//! error; `undef` lists keep their marker value so the caller can refuse undefined values;
//! `partial` lists are refused. Values as stored (f32, the variable's own unit).
use super::geo::{elem_type, Body, Geometry};
use super::stream::Cursor;
use crate::InputError;

/// The counts a variable file must follow: per part, its nodes and its element blocks.
#[derive(Debug, Clone, PartialEq)]
pub struct PartShape {
    /// Part number.
    pub number: i64,
    /// Nodes.
    pub nodes: usize,
    /// (type keyword with `g_` for ghosts, elements) per block; structured parts: one `block`.
    pub blocks: Vec<(String, usize)>,
    /// Structured part.
    pub structured: bool,
}

/// The shapes of a geometry's parts.
pub fn shapes(g: &Geometry) -> Vec<PartShape> {
    g.parts
        .iter()
        .map(|p| PartShape {
            number: p.number,
            nodes: p.node_count(),
            blocks: p.element_counts(),
            structured: matches!(p.body, Body::Block(_)),
        })
        .collect()
}

/// One list of values.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// `coordinates`, `block` or an element type keyword.
    pub key: String,
    /// Which block of that type in the part (0 for the first).
    pub occurrence: usize,
    /// The values.
    pub values: Vec<f32>,
    /// The marker of undefined values (`… undef`).
    pub undef: Option<f32>,
}

/// The values of one part.
#[derive(Debug, Clone, PartialEq)]
pub struct VarPart {
    /// Part number.
    pub number: i64,
    /// Its lists.
    pub pieces: Vec<Piece>,
}

/// Parses a variable file of `comps` components (1 for a scalar; per node when `per_node`):
/// each list holds all values of the first component, then of the second, and so on.
pub fn parse(
    cur: &mut Cursor<'_>,
    shapes: &[PartShape],
    per_node: bool,
    comps: usize,
) -> Result<Vec<VarPart>, InputError> {
    cur.string(false)?;
    let mut out: Vec<VarPart> = Vec::new();
    while !cur.at_end() {
        let kw = cur.string(true)?;
        if !kw.eq_ignore_ascii_case("part") {
            return Err(cur.err(format!("expected 'part', found '{}'", clip(&kw))));
        }
        let number = cur.int("part number")?;
        let shape = shapes.iter().find(|s| s.number == number).ok_or_else(|| {
            cur.err(format!(
                "part {number} is not in the geometry (its parts: {})",
                list(shapes)
            ))
        })?;
        if out.iter().any(|p| p.number == number) {
            return Err(cur.err(format!("part {number} appears twice")));
        }
        let mut pieces: Vec<Piece> = Vec::new();
        while let Some(k) = cur.peek_keyword() {
            if k.eq_ignore_ascii_case("part") {
                break;
            }
            let line = cur.string(true)?.to_ascii_lowercase();
            let mut words = line.split_whitespace();
            let key = words.next().unwrap_or("").to_string();
            let modifier = words.next();
            let (n, occurrence) = if per_node {
                if key != "coordinates" && key != "block" {
                    return Err(cur.err(format!(
                        "part {number}: expected 'coordinates' or 'block' (a per-node variable), found '{}'",
                        clip(&line)
                    )));
                }
                if pieces.iter().any(|p| p.key == key) {
                    return Err(cur.err(format!("part {number}: '{key}' appears twice")));
                }
                (shape.nodes, 0)
            } else {
                if key != "block" && elem_type(&key).is_none() {
                    return Err(cur.err(format!(
                        "part {number}: expected an element type or 'block' (a per-element variable), found '{}'",
                        clip(&line)
                    )));
                }
                let occurrence = pieces.iter().filter(|p| p.key == key).count();
                let n = shape
                    .blocks
                    .iter()
                    .filter(|b| b.0 == key)
                    .nth(occurrence)
                    .map(|b| b.1)
                    .ok_or_else(|| {
                        cur.err(format!(
                            "part {number} has no{} '{key}' block in the geometry (its blocks: {})",
                            if occurrence > 0 { " further" } else { "" },
                            shape
                                .blocks
                                .iter()
                                .map(|b| format!("{} {}", b.0, b.1))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ))
                    })?;
                (n, occurrence)
            };
            let undef = match modifier {
                None => None,
                Some("undef") => Some(cur.float("undefined value marker")?),
                Some("partial") => {
                    return Err(cur.unsupported(format!(
                    "part {number}: '{key} partial' (values on some elements only); export the variable on whole parts"
                )))
                }
                Some(other) => {
                    return Err(cur.err(format!(
                        "part {number}: unknown modifier '{}' after '{key}'",
                        clip(other)
                    )))
                }
            };
            let values = cur.floats(n.saturating_mul(comps), &format!("part {number} {key} values"))?;
            pieces.push(Piece {
                key,
                occurrence,
                values,
                undef,
            });
        }
        out.push(VarPart { number, pieces });
    }
    Ok(out)
}

fn list(shapes: &[PartShape]) -> String {
    shapes
        .iter()
        .map(|s| s.number.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

fn clip(t: &str) -> String {
    t.chars().take(60).collect()
}
