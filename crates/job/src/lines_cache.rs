//! The saved lines of sight of the floor maps and routes (`lines_cache.bin`), and the cells of
//! the contour plane's pixels, so that a rerun on the same geometry traces none of them again
//! (with the camera tables reused too, a rerun then needs no traversal set up at all unless it
//! has beams).
//!
//! Each set is one observer group (a map's grid or a route's points) looking at one target:
//! its [`RayTable`] of lines cut just before the target and each point's [`PointState`]. The
//! limits τ ≤ C·cos θ are not saved: they are recomputed from the points and the target. The
//! contour plane, when saved, is the last set: one row per pixel holding its cell with weight
//! 1 (none where there is no gas), its points open where a cell is.
//!
//! Layout, little-endian: the magic `SLLINES1`, the key (32 bytes, [`lines_key`]), the number
//! of sets (u64), then per set its table ([`RayTable::write_to`]) and one state byte per point
//! (0 no data, 1 blocked, 2 open), then the BLAKE3 hash of everything before it. The file is
//! used only when its key matches, every count is what the plan's observers expect, every
//! table is valid (ids in range, finite non-negative weights) and the checksum holds; anything
//! else is reported as damaged and the job traces the lines again and rewrites the file.
//! Reading allocates only what the file's length allows.
use crate::cache::{DomainDigest, HashingRead};
use sha2::{Digest, Sha256};
use sightline_analysis::maps::{PointState, TARGET_TOL};
use sightline_field::{Domain, Location};
use sightline_render::table::RayTable;
use sightline_render::traverse::Method;
use std::io::{Read, Write};

/// The lines cache's file name in a run folder.
pub const LINES_CACHE: &str = "lines_cache.bin";

const MAGIC: &[u8; 8] = b"SLLINES1";

/// What one set of lines is cast from and to: the observers' points (m) and the target's
/// centre (m).
#[derive(Debug, Clone, Copy)]
pub struct LineSet<'a> {
    /// The observer points.
    pub points: &'a [[f64; 3]],
    /// The point looked at.
    pub goal: [f64; 3],
}

/// SHA-256 of everything the lines depend on: the traversal revision, method and data
/// location, the domain's digest (as in the camera table's key), every set's points and goal, in
/// order, and the contour plane (axis, coordinate in m) when its pixels' cells are saved too.
pub fn lines_key(
    sets: &[LineSet],
    plane: Option<(usize, f64)>,
    method: Method,
    location: Location,
    domain: &Domain,
    digest: &DomainDigest,
) -> [u8; 32] {
    let mut h = Sha256::new();
    h.update(b"sightline lines of sight v2\n");
    h.update(format!("traversal revision {}\n", sightline_render::traverse::REVISION).as_bytes());
    h.update(format!("{method:?}{location:?} cut {TARGET_TOL}\n").as_bytes());
    h.update(digest.0);
    h.update((sets.len() as u64).to_le_bytes());
    for s in sets {
        h.update((s.points.len() as u64).to_le_bytes());
        for p in s.points {
            for c in p {
                h.update(c.to_le_bytes());
            }
        }
        for c in s.goal {
            h.update(c.to_le_bytes());
        }
    }
    if let Some((axis, coord)) = plane {
        let pixels = sightline_analysis::plane::plane_pixel_count(domain, axis);
        h.update(format!("contour plane cells v1: axis {axis} at {coord:?} m, {pixels} pixels\n").as_bytes());
    }
    h.finalize().into()
}

/// One set's saved lines: the table and each point's state.
pub type SavedSet = (RayTable, Vec<PointState>);

/// The lines of every set, ready to be saved under their key.
#[derive(Debug, Clone)]
pub struct SavedLines<'a> {
    /// The key of [`lines_key`].
    pub key: [u8; 32],
    /// Per set, in order: its table and point states.
    pub sets: Vec<(&'a RayTable, &'a [PointState])>,
}

/// What a saved lines file turned out to be.
#[derive(Debug)]
pub enum CachedLines {
    /// Valid for this key: every set's lines, in order.
    Valid(Vec<SavedSet>),
    /// Saved for other inputs (other maps, routes, targets, mesh or method).
    Stale,
    /// Damaged: the reason.
    Damaged(String),
}

fn state_code(s: PointState) -> u8 {
    match s {
        PointState::NoData => 0,
        PointState::Blocked => 1,
        PointState::Open => 2,
    }
}

impl SavedLines<'_> {
    /// Streams the sets into `w`, checksum last.
    pub fn write_to(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let mut hash = blake3::Hasher::new();
        let mut put = |w: &mut dyn Write, bytes: &[u8]| -> std::io::Result<()> {
            crate::cache::hash_update(&mut hash, bytes);
            w.write_all(bytes)
        };
        put(w, MAGIC)?;
        put(w, &self.key)?;
        put(w, &(self.sets.len() as u64).to_le_bytes())?;
        for (table, states) in &self.sets {
            let mut bytes = Vec::with_capacity(table.encoded_len() as usize);
            table.write_to(&mut bytes)?;
            put(w, &bytes)?;
            let codes: Vec<u8> = states.iter().map(|&s| state_code(s)).collect();
            put(w, &codes)?;
        }
        let sum = *hash.finalize().as_bytes();
        w.write_all(&sum)
    }
}

/// Reads a saved lines file of `len` bytes from `r`, checked against the `key` and the sets'
/// point counts `points` (in order) for data of `samples` values at `location`.
pub fn read_lines(
    r: &mut dyn Read,
    len: u64,
    key: &[u8; 32],
    points: &[usize],
    samples: usize,
    location: Location,
) -> CachedLines {
    let mut head = [0u8; 48];
    if len < 48 + 32 || r.read_exact(&mut head).is_err() || &head[..8] != MAGIC {
        return CachedLines::Damaged("not a sightline lines file of this version".into());
    }
    if head[8..40] != key[..] {
        return CachedLines::Stale;
    }
    let count = u64::from_le_bytes(head[40..48].try_into().unwrap_or([0; 8]));
    if count != points.len() as u64 {
        return CachedLines::Damaged(format!("it holds {count} sets of lines, the plan has {}", points.len()));
    }
    let mut h = HashingRead::after(r, &head);
    let mut sets = Vec::with_capacity(points.len());
    for (k, &n) in points.iter().enumerate() {
        let left = (len - 32).saturating_sub(h.read);
        let table = match RayTable::read_from(&mut h, left) {
            Ok(t) => t,
            Err(e) => return CachedLines::Damaged(format!("set {k}: {e}")),
        };
        if table.ray_count() != n || table.sample_count() != samples || table.location() != location {
            return CachedLines::Damaged(format!(
                "set {k} holds {} lines of {} {:?} samples, the plan needs {n} of {samples} {location:?}",
                table.ray_count(),
                table.sample_count(),
                table.location()
            ));
        }
        if (len - 32).saturating_sub(h.read) < n as u64 {
            return CachedLines::Damaged(format!("set {k}: point states cut short"));
        }
        let mut codes = vec![0u8; n];
        if h.read_exact(&mut codes).is_err() {
            return CachedLines::Damaged(format!("set {k}: point states cut short"));
        }
        let states: Option<Vec<PointState>> = codes
            .iter()
            .map(|&c| match c {
                0 => Some(PointState::NoData),
                1 => Some(PointState::Blocked),
                2 => Some(PointState::Open),
                _ => None,
            })
            .collect();
        let Some(states) = states else {
            return CachedLines::Damaged(format!("set {k}: a bad point state"));
        };
        sets.push((table, states));
    }
    if h.read != len - 32 {
        return CachedLines::Damaged("its length disagrees with its counts".into());
    }
    match h.check_trailer() {
        Ok(()) => CachedLines::Valid(sets),
        Err(why) => CachedLines::Damaged(why.into()),
    }
}
