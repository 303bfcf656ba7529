//! The saved ray table: a key that hashes everything the table depends on (camera, method,
//! data location, mesh geometry and solids), the layout of `ray_table.bin`, written and read
//! streaming, and the [`TableCache`] a front-end offers the job to load a table saved by an
//! earlier run (and the frames cache it saved, [`crate::frames_cache`]).
//!
//! Layout, little-endian: the magic `SLCACHE5`, the key (32 bytes), the table
//! ([`RayTable::write_to`]), per pixel its hit (`t` f64, surface u32, class u8, normal 3 × f64),
//! then the BLAKE3 hash of everything before it (BLAKE3 rather than SHA-256: it checks a
//! gigabyte table several times faster, so loading stays quicker than rebuilding). A cache is
//! used only when its key matches, its size is what its counts say, its contents are valid (ids in range, finite non-negative
//! weights, finite hits on known surfaces) and its checksum holds; anything else is reported as
//! damaged, and the job rebuilds and rewrites it. Reading allocates only the table itself, after
//! the counts were checked against the file's length.
use sha2::{Digest, Sha256};
use sightline_field::{Domain, Location, SurfaceClass};
use sightline_render::camera::Camera;
use sightline_render::table::RayTable;
use sightline_render::traverse::Method;
use sightline_render::Hit;
use std::io::{Read, Write};

/// SHA-256 of the table's inputs: the camera, method, data location and the domain's digest.
pub fn table_key(camera: &Camera, method: Method, location: Location, domain: &DomainDigest) -> [u8; 32] {
    let mut h = Sha256::new();
    h.update(b"sightline ray table v3\n");
    h.update(format!("traversal revision {}\n", sightline_render::traverse::REVISION).as_bytes());
    h.update(camera.fingerprint().as_bytes());
    h.update(format!("{method:?}{location:?}").as_bytes());
    h.update(domain.0);
    h.finalize().into()
}

/// A digest (BLAKE3) of everything a line of sight depends on in a domain: mesh geometry,
/// solids, openings and surfaces. A job makes it once; the cache keys take it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DomainDigest(pub [u8; 32]);

/// The [`DomainDigest`] of `domain`. The geometry goes through a small buffer (under glibc's
/// threshold for mapping an allocation: freeing a larger one raises that threshold, and the
/// ray table built next then grows the heap far past its own size).
pub fn domain_digest(domain: &Domain) -> DomainDigest {
    let mut w = DigestWriter {
        hash: blake3::Hasher::new(),
        buf: Vec::with_capacity(DIGEST_BUFFER),
    };
    match domain {
        Domain::Rectilinear(mm) => {
            w.put(b"rectilinear\n");
            for g in mm.meshes() {
                for a in 0..3 {
                    let nodes = g.nodes(a);
                    w.put(&(nodes.len() as u64).to_le_bytes());
                    for x in nodes {
                        w.put(&x.to_le_bytes());
                    }
                }
                let blockers = g.blockers();
                w.put(&(blockers.len() as u64).to_le_bytes());
                for b in blockers {
                    w.put(&b.to_le_bytes());
                }
            }
            for o in mm.openings() {
                w.put(format!("{o:?}\n").as_bytes());
            }
        }
        Domain::Polyhedral(p) => {
            w.put(b"polyhedral\n");
            w.put(&(p.points().len() as u64).to_le_bytes());
            for pt in p.points() {
                for c in pt {
                    w.put(&c.to_le_bytes());
                }
            }
            w.put(&(p.face_count() as u64).to_le_bytes());
            for f in 0..p.face_count() {
                let face = p.face(f);
                w.put(&(face.len() as u32).to_le_bytes());
                for v in face {
                    w.put(&v.to_le_bytes());
                }
                w.put(&p.owner()[f].to_le_bytes());
            }
            w.put(&(p.neighbour().len() as u64).to_le_bytes());
            for n in p.neighbour() {
                w.put(&n.to_le_bytes());
            }
        }
    }
    for s in domain.surfaces() {
        w.put(format!("{}:{:?};", s.name, s.class).as_bytes());
    }
    w.finish()
}

/// Bytes of [`DigestWriter`]'s buffer.
const DIGEST_BUFFER: usize = 64 << 10;

/// Bytes gathered for a BLAKE3 hash, a buffer at a time.
struct DigestWriter {
    hash: blake3::Hasher,
    buf: Vec<u8>,
}

impl DigestWriter {
    fn put(&mut self, bytes: &[u8]) {
        if self.buf.len() + bytes.len() > DIGEST_BUFFER {
            self.hash.update(&self.buf);
            self.buf.clear();
        }
        self.buf.extend_from_slice(bytes);
    }

    fn finish(mut self) -> DomainDigest {
        self.hash.update(&self.buf);
        DomainDigest(*self.hash.finalize().as_bytes())
    }
}

/// Where a job may find a ray table saved by an earlier run (the job itself reads and writes no
/// files; a folder of files is one such cache).
pub trait TableCache {
    /// A reader of the bytes an earlier run saved for camera `camera` of the plan
    /// ([`SavedTable::write_to`]'s layout) and their length, if there are any.
    fn open(&self, camera: usize) -> Option<(Box<dyn Read>, u64)>;
    /// The frames cache an earlier run saved ([`crate::frames_cache`]), if there is one.
    fn frames(&self) -> Option<Box<dyn crate::frames_cache::ReadAt>> {
        None
    }
    /// A reader of the lines of sight of the maps and routes an earlier run saved
    /// ([`crate::lines_cache`]) and their length, if there are any.
    fn lines(&self) -> Option<(Box<dyn Read>, u64)> {
        None
    }
}

const HIT_BYTES: usize = 8 + 4 + 1 + 24;

const MAGIC: &[u8; 8] = b"SLCACHE5";

/// What a saved table turned out to be.
#[derive(Debug)]
pub enum Cached {
    /// Valid, for this key.
    Valid(RayTable, Vec<Hit>),
    /// Saved for other inputs (another camera, mesh or method).
    Stale,
    /// Damaged: the reason.
    Damaged(String),
}

/// A table and its hits, ready to be saved under its key.
#[derive(Debug, Clone, Copy)]
pub struct SavedTable<'a> {
    /// The key of [`table_key`].
    pub key: [u8; 32],
    /// The table.
    pub table: &'a RayTable,
    /// One hit per ray.
    pub hits: &'a [Hit],
}

/// Adds `bytes` to a BLAKE3 hash: long runs on every core (the same hash either way).
pub(crate) fn hash_update(hash: &mut blake3::Hasher, bytes: &[u8]) {
    if bytes.len() >= 1 << 17 {
        hash.update_rayon(bytes);
    } else {
        hash.update(bytes);
    }
}

/// A writer that hashes what passes through it.
struct Hashing<'w> {
    inner: &'w mut dyn Write,
    hash: blake3::Hasher,
}

impl Write for Hashing<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        hash_update(&mut self.hash, &buf[..n]);
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// A reader that hashes what passes through it and counts it (the caches' checksummed bodies).
pub(crate) struct HashingRead<'r> {
    pub(crate) inner: &'r mut dyn Read,
    pub(crate) hash: blake3::Hasher,
    /// Bytes read so far.
    pub(crate) read: u64,
}

impl<'r> HashingRead<'r> {
    /// A reader of `inner` whose hash starts with `head` (already read, counted).
    pub(crate) fn after(inner: &'r mut dyn Read, head: &[u8]) -> HashingRead<'r> {
        let mut hash = blake3::Hasher::new();
        hash.update(head);
        HashingRead {
            inner,
            hash,
            read: head.len() as u64,
        }
    }

    /// Checks the BLAKE3 trailer that follows the body (and that nothing follows it).
    pub(crate) fn check_trailer(self) -> Result<(), &'static str> {
        let sum = *self.hash.finalize().as_bytes();
        let mut stored = [0u8; 32];
        if self.inner.read_exact(&mut stored).is_err() || stored != sum {
            return Err("its checksum does not match its contents");
        }
        if self.inner.read(&mut [0u8; 1]).map_or(true, |n| n != 0) {
            return Err("bytes after its checksum");
        }
        Ok(())
    }
}

impl Read for HashingRead<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        hash_update(&mut self.hash, &buf[..n]);
        self.read += n as u64;
        Ok(n)
    }
}

impl SavedTable<'_> {
    /// Bytes [`SavedTable::write_to`] writes.
    pub fn encoded_len(&self) -> u64 {
        8 + 32 + self.table.encoded_len() + (self.hits.len() * HIT_BYTES) as u64 + 32
    }

    /// Streams the table into `w` (no copy of it is made), checksum last.
    pub fn write_to(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let mut h = Hashing {
            inner: w,
            hash: blake3::Hasher::new(),
        };
        h.write_all(MAGIC)?;
        h.write_all(&self.key)?;
        self.table.write_to(&mut h)?;
        let mut buf = Vec::with_capacity(HIT_BYTES * 1024);
        for chunk in self.hits.chunks(1024) {
            buf.clear();
            for hit in chunk {
                buf.extend_from_slice(&hit.t.to_le_bytes());
                buf.extend_from_slice(&hit.surface.to_le_bytes());
                buf.push(hit.class.code());
                for c in hit.normal {
                    buf.extend_from_slice(&c.to_le_bytes());
                }
            }
            h.write_all(&buf)?;
        }
        let sum = *h.hash.finalize().as_bytes();
        w.write_all(&sum)
    }
}

/// What the job expects of a saved table.
#[derive(Debug, Clone, Copy)]
pub struct Expected {
    /// The key of [`table_key`].
    pub key: [u8; 32],
    /// Rays (pixels of the camera).
    pub rays: usize,
    /// Samples of the data.
    pub samples: usize,
    /// Where the data lives.
    pub location: Location,
    /// Surfaces of the domain.
    pub surfaces: usize,
}

/// Reads a saved table of `len` bytes from `r`, checked against what is `expected`.
pub fn read_table(r: &mut dyn Read, len: u64, expected: &Expected) -> Cached {
    let mut head = [0u8; 40];
    if len < 40 + 25 + 32 || r.read_exact(&mut head).is_err() || &head[..8] != MAGIC {
        return Cached::Damaged("not a sightline ray table of this version".into());
    }
    if head[8..40] != expected.key {
        return Cached::Stale;
    }
    let mut h = HashingRead::after(r, &head);
    let hit_bytes = (expected.rays as u64).saturating_mul(HIT_BYTES as u64);
    let Some(body) = len.checked_sub(40 + 32).and_then(|l| l.checked_sub(hit_bytes)) else {
        return Cached::Damaged("it is too short for this camera's hit records".into());
    };
    let table = match RayTable::read_from(&mut h, body) {
        Ok(t) => t,
        Err(e) => return Cached::Damaged(e.to_string()),
    };
    if table.ray_count() != expected.rays {
        return Cached::Damaged(format!(
            "it holds {} rays, the camera has {}",
            table.ray_count(),
            expected.rays
        ));
    }
    if table.sample_count() != expected.samples {
        return Cached::Damaged(format!(
            "it holds {} samples, the data has {}",
            table.sample_count(),
            expected.samples
        ));
    }
    if table.location() != expected.location {
        return Cached::Damaged(format!(
            "it holds {:?} data, the source has {:?} data",
            table.location(),
            expected.location
        ));
    }
    if table.encoded_len() != body {
        return Cached::Damaged("its length disagrees with its counts".into());
    }
    let hits = match read_hits(&mut h, expected) {
        Ok(hits) => hits,
        Err(why) => return Cached::Damaged(why),
    };
    match h.check_trailer() {
        Ok(()) => Cached::Valid(table, hits),
        Err(why) => Cached::Damaged(why.into()),
    }
}

fn read_hits(r: &mut dyn Read, expected: &Expected) -> Result<Vec<Hit>, String> {
    let mut hits = Vec::with_capacity(expected.rays);
    // The records are read (and hashed) 1024 at a time, not one by one; a buffer under glibc's
    // threshold for mapping allocations (see `RayTable::read_from`).
    let mut buf = vec![0u8; 1024 * HIT_BYTES];
    let mut left = expected.rays;
    while left > 0 {
        let n = left.min(1024);
        let chunk = &mut buf[..n * HIT_BYTES];
        r.read_exact(chunk).map_err(|_| "hit records cut short".to_string())?;
        left -= n;
        read_hit_records(chunk, expected, &mut hits)?;
    }
    Ok(hits)
}

/// Decodes and checks whole hit records into `hits`.
fn read_hit_records(chunk: &[u8], expected: &Expected, hits: &mut Vec<Hit>) -> Result<(), String> {
    let f64_at = |c: &[u8], o: usize| f64::from_le_bytes(c[o..o + 8].try_into().unwrap_or([0; 8]));
    for c in chunk.chunks_exact(HIT_BYTES) {
        let class = match c[12] {
            0 => SurfaceClass::Wall,
            1 => SurfaceClass::Obstruction,
            2 => SurfaceClass::Opening,
            _ => return Err("bad hit class".into()),
        };
        let hit = Hit {
            t: f64_at(c, 0),
            surface: u32::from_le_bytes(c[8..12].try_into().unwrap_or([0; 4])),
            class,
            normal: [f64_at(c, 13), f64_at(c, 21), f64_at(c, 29)],
        };
        if !(hit.t.is_finite() && hit.t >= 0.0 && hit.normal.iter().all(|v| v.is_finite())) {
            return Err("a hit that is not finite".into());
        }
        if hit.surface as usize >= expected.surfaces {
            return Err("a hit on an unknown surface".into());
        }
        hits.push(hit);
    }
    Ok(())
}
