//! The saved ray table: a key that hashes everything the table depends on (camera, method,
//! data location, mesh geometry and solids), the byte layout of `ray_table.bin`, and the
//! [`TableCache`] a front-end offers the job to load a table saved by an earlier run.
//!
//! Layout, little-endian: the magic `SLCACHE3`, the key (32 bytes), the SHA-256 of key and body
//! (32 bytes), then the body: `u64` length of the table bytes, the table
//! ([`RayTable::to_bytes`]), then per pixel its hit: `t` f64, surface u32, class u8, normal
//! 3 × f64. A cache is used only when its key matches, its checksum holds and its contents are
//! valid (ids in range, finite non-negative weights, finite hits on known surfaces); anything
//! else is reported as damaged, and the job rebuilds and rewrites it.
use sha2::{Digest, Sha256};
use sightline_field::{Domain, Location, SurfaceClass};
use sightline_render::camera::Camera;
use sightline_render::table::RayTable;
use sightline_render::traverse::Method;
use sightline_render::Hit;

/// SHA-256 of the table's inputs.
pub fn table_key(camera: &Camera, method: Method, location: Location, domain: &Domain) -> [u8; 32] {
    let mut h = Sha256::new();
    h.update(b"sightline ray table v2\n");
    h.update(camera.fingerprint().as_bytes());
    h.update(format!("{method:?}{location:?}").as_bytes());
    match domain {
        Domain::Rectilinear(mm) => {
            for g in mm.meshes() {
                for a in 0..3 {
                    for x in g.nodes(a) {
                        h.update(x.to_le_bytes());
                    }
                }
                for b in g.blockers() {
                    h.update(b.to_le_bytes());
                }
            }
            for o in mm.openings() {
                h.update(format!("{o:?}").as_bytes());
            }
        }
        Domain::Polyhedral(p) => {
            for pt in p.points() {
                for c in pt {
                    h.update(c.to_le_bytes());
                }
            }
            for f in 0..p.face_count() {
                for v in p.face(f) {
                    h.update(v.to_le_bytes());
                }
                h.update(p.owner()[f].to_le_bytes());
            }
            for n in p.neighbour() {
                h.update(n.to_le_bytes());
            }
        }
    }
    for s in domain.surfaces() {
        h.update(format!("{}:{:?};", s.name, s.class).as_bytes());
    }
    h.finalize().into()
}

/// Where a job may find a ray table saved by an earlier run (the job itself reads and writes no
/// files; a folder of files is one such cache).
pub trait TableCache {
    /// The bytes saved by an earlier run, if any ([`encode_table`]'s layout); the job checks
    /// the key inside them.
    fn load(&self) -> Option<Vec<u8>>;
}

const HIT_BYTES: usize = 8 + 4 + 1 + 24;

const MAGIC: &[u8; 8] = b"SLCACHE3";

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

fn checksum(key: &[u8; 32], body: &[u8]) -> [u8; 32] {
    let mut h = Sha256::new();
    h.update(key);
    h.update(body);
    h.finalize().into()
}

/// Serialises a table and its hits.
pub fn encode_table(table: &RayTable, hits: &[Hit], key: &[u8; 32]) -> Vec<u8> {
    let t = table.to_bytes(key);
    let mut body = Vec::with_capacity(8 + t.len() + hits.len() * HIT_BYTES);
    body.extend_from_slice(&(t.len() as u64).to_le_bytes());
    body.extend_from_slice(&t);
    for hit in hits {
        body.extend_from_slice(&hit.t.to_le_bytes());
        body.extend_from_slice(&hit.surface.to_le_bytes());
        body.push(hit.class.code());
        for c in hit.normal {
            body.extend_from_slice(&c.to_le_bytes());
        }
    }
    let mut b = Vec::with_capacity(72 + body.len());
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(key);
    b.extend_from_slice(&checksum(key, &body));
    b.extend_from_slice(&body);
    b
}

/// Reads what [`encode_table`] wrote, for a domain of `surfaces` surfaces and `samples` samples
/// of data at `location`.
pub fn decode_table(bytes: &[u8], key: &[u8; 32], surfaces: usize, samples: usize, location: Location) -> Cached {
    if bytes.len() < 72 || &bytes[..8] != MAGIC {
        return Cached::Damaged("not a sightline ray table of this version".into());
    }
    if &bytes[8..40] != key {
        return Cached::Stale;
    }
    let body = &bytes[72..];
    if bytes[40..72] != checksum(key, body) {
        return Cached::Damaged("its checksum does not match its contents".into());
    }
    match decode_body(body, key, surfaces) {
        Ok((table, _)) if table.sample_count() != samples => Cached::Damaged(format!(
            "it holds {} samples, the data has {samples}",
            table.sample_count()
        )),
        Ok((table, _)) if table.location() != location => Cached::Damaged(format!(
            "it holds {:?} data, the source has {location:?} data",
            table.location()
        )),
        Ok((table, hits)) => Cached::Valid(table, hits),
        Err(why) => Cached::Damaged(why),
    }
}

fn decode_body(bytes: &[u8], key: &[u8; 32], surfaces: usize) -> Result<(RayTable, Vec<Hit>), String> {
    let len = bytes.get(..8).ok_or("short file")?;
    let len = u64::from_le_bytes(len.try_into().map_err(|_| "short file")?) as usize;
    let body = bytes
        .get(8..8usize.checked_add(len).ok_or("bad length")?)
        .ok_or("short file")?;
    let table = RayTable::from_bytes(body, key)
        .map_err(|e| e.to_string())?
        .ok_or("the table inside has another key")?;
    if (0..table.ray_count()).any(|r| table.row(r).1.iter().any(|w| *w < 0.0)) {
        return Err("a negative weight".into());
    }
    let rest = &bytes[8 + len..];
    if rest.len() != table.ray_count() * HIT_BYTES {
        return Err("hit records disagree with the ray count".into());
    }
    let f64_at = |c: &[u8], o: usize| f64::from_le_bytes(c[o..o + 8].try_into().unwrap_or([0; 8]));
    let mut hits = Vec::with_capacity(table.ray_count());
    for c in rest.chunks_exact(HIT_BYTES) {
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
        if hit.surface as usize >= surfaces {
            return Err("a hit on an unknown surface".into());
        }
        hits.push(hit);
    }
    Ok((table, hits))
}
