//! The saved decoded frames: `frames_cache.bin`, each selected frame's extinction coefficient α
//! (1/m, one f32 per sample, after the optics and any blend) and the count of negative values
//! its reading clamped to 0, so a rerun on unchanged inputs neither inflates nor parses the
//! source again and says the same warnings.
//!
//! Layout, little-endian: the magic `SLFRAME1`, the key (32 bytes, [`frames_key`]), the frame
//! count and the sample count (u64 each), the BLAKE3 hash of those 56 bytes; then one record per
//! frame in output order: the negative count (u64), α (samples × f32), and the BLAKE3 hash of
//! the key, the frame's number (u64) and the record. Binding each record's hash to the key and
//! its number catches a record moved, or grafted from another run's file. Records have one
//! size, so frame `k` is read at a known offset and frames are read independently, in
//! parallel. Every record is verified before the run uses any (so a damaged cache is said
//! once, before the first result); the verified frames are kept in memory when the cache takes
//! at most half of what the memory budget leaves after the tables, else each is read from the
//! file again and verified again as it is used.
//!
//! Trust: the key hashes the input files' paths, sizes and modification times (the trust of
//! `input_hashes.json`), the frames picked (source frame, blend, time), the optics as applied,
//! the source (format, quantity, location, label) and the sample count. A file is used only
//! when its header is this version's, its key and counts are this run's, its length is what
//! its counts say, and every record's checksum holds and its values are finite and
//! non-negative; anything else is reported as damaged (another key: stale, silently) and the
//! run reads the source and writes the file again. Nothing is allocated from what the file
//! claims: the counts must equal the run's before the length is even checked.
//!
//! Which sources: those whose frames cost more to decode than to read back, text or compressed
//! (OpenFOAM's ASCII or gzip fields, VTK, EnSight, Fluent CFF and CGNS through HDF5). FDS
//! slices, SMOKE3D and Plot3D are raw binary already: reading them is a copy, and a cache would
//! only double the disk they take.
use sha2::{Digest, Sha256};
use sightline_input::{SourceInfo, SourceKind};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Name of the cache in a run folder.
pub const FRAMES_CACHE: &str = "frames_cache.bin";

const MAGIC: &[u8; 8] = b"SLFRAME1";
/// Bytes before the first record.
pub const HEADER_BYTES: u64 = 8 + 32 + 8 + 8 + 32;
/// Revision of what α is computed from (readers, clamping, optics). Bump it when a change
/// gives other α from the same inputs, so older caches are not used.
pub const REVISION: u32 = 1;
/// How long before the run its inputs must have been last modified for their stamps to be
/// trusted as a key (as `input_hashes.json` saves only settled files; see git's "racily
/// clean" entries).
pub const SETTLED: std::time::Duration = std::time::Duration::from_secs(2);

/// Positional reads of a saved cache, so frames are read independently and in parallel.
pub trait ReadAt: Send + Sync {
    /// Length of the file (bytes).
    fn len(&self) -> u64;
    /// Whether it is empty.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Fills `buf` from byte `offset` on.
    fn read_exact_at(&self, buf: &mut [u8], offset: u64) -> std::io::Result<()>;
}

/// An open file and the length it had when opened.
#[derive(Debug)]
pub struct FileAt {
    file: std::fs::File,
    len: u64,
}

impl FileAt {
    /// Opens `path` for positional reads.
    pub fn open(path: &Path) -> std::io::Result<FileAt> {
        let file = std::fs::File::open(path)?;
        let len = file.metadata()?.len();
        Ok(FileAt { file, len })
    }
}

impl ReadAt for FileAt {
    fn len(&self) -> u64 {
        self.len
    }

    #[cfg(unix)]
    fn read_exact_at(&self, buf: &mut [u8], offset: u64) -> std::io::Result<()> {
        std::os::unix::fs::FileExt::read_exact_at(&self.file, buf, offset)
    }

    #[cfg(windows)]
    fn read_exact_at(&self, mut buf: &mut [u8], mut offset: u64) -> std::io::Result<()> {
        use std::os::windows::fs::FileExt;
        while !buf.is_empty() {
            match self.file.seek_read(buf, offset)? {
                0 => return Err(std::io::ErrorKind::UnexpectedEof.into()),
                n => {
                    buf = &mut buf[n..];
                    offset += n as u64;
                }
            }
        }
        Ok(())
    }
}

/// Whether frames of this kind of source are worth caching (see the module's notes).
pub fn worth_caching(kind: SourceKind) -> bool {
    match kind {
        SourceKind::OpenFoam | SourceKind::Vtk | SourceKind::EnSight | SourceKind::FluentCff | SourceKind::Cgns => true,
        SourceKind::FdsSlice3d
        | SourceKind::FdsSlice2d
        | SourceKind::FdsSmoke3dDensity
        | SourceKind::FdsSmoke3d
        | SourceKind::FdsPlot3d => false,
    }
}

/// What a run's frames cache must be: its key and counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FramesHeader {
    /// The key of [`frames_key`].
    pub key: [u8; 32],
    /// Frames (records), in output order.
    pub frames: usize,
    /// Samples per frame.
    pub samples: usize,
}

impl FramesHeader {
    /// Bytes of one record.
    pub fn record_bytes(&self) -> u64 {
        8 + 4 * self.samples as u64 + 32
    }

    /// Bytes of the whole file.
    pub fn file_bytes(&self) -> u64 {
        HEADER_BYTES.saturating_add((self.frames as u64).saturating_mul(self.record_bytes()))
    }

    fn header(&self) -> [u8; HEADER_BYTES as usize] {
        let mut b = [0u8; HEADER_BYTES as usize];
        b[..8].copy_from_slice(MAGIC);
        b[8..40].copy_from_slice(&self.key);
        b[40..48].copy_from_slice(&(self.frames as u64).to_le_bytes());
        b[48..56].copy_from_slice(&(self.samples as u64).to_le_bytes());
        let sum = blake3::hash(&b[..56]);
        b[56..].copy_from_slice(sum.as_bytes());
        b
    }

    fn record_hash(&self, k: usize, record: &[u8]) -> [u8; 32] {
        let mut h = blake3::Hasher::new();
        h.update(&self.key);
        h.update(&(k as u64).to_le_bytes());
        h.update(record);
        *h.finalize().as_bytes()
    }
}

/// The key of a run's frames: SHA-256 of what α depends on (see the module's notes). `None`
/// when an input file cannot be looked at, or one was modified less than [`SETTLED`] before
/// `now` (its stamp could hide a change; the run then neither reads nor writes the cache).
pub fn frames_key(
    inputs: &[PathBuf],
    source: &SourceInfo,
    picks: &[crate::FramePick],
    optics: &sightline_render::optics::Optics,
    samples: usize,
    now: std::time::SystemTime,
) -> Option<[u8; 32]> {
    let mut h = Sha256::new();
    h.update(format!("sightline frames cache v1 revision {REVISION}\n").as_bytes());
    h.update(format!("{}\n", env!("CARGO_PKG_VERSION")).as_bytes());
    for p in inputs {
        let meta = std::fs::metadata(p).ok()?;
        let modified = meta.modified().ok()?;
        if now.duration_since(modified).map_or(true, |d| d < SETTLED) {
            return None;
        }
        let since = modified.duration_since(std::time::UNIX_EPOCH).ok()?;
        let path = p.to_string_lossy();
        h.update((path.len() as u64).to_le_bytes());
        h.update(path.as_bytes());
        h.update(meta.len().to_le_bytes());
        h.update(since.as_secs().to_le_bytes());
        h.update(since.subsec_nanos().to_le_bytes());
    }
    h.update(
        format!(
            "{:?} {:?} {:?} {:?} {:?}\n",
            source.kind, source.quantity, source.location, source.label, source.units
        )
        .as_bytes(),
    );
    h.update(format!("{:?}\n", source.times).as_bytes());
    for p in picks {
        h.update((p.index as u64).to_le_bytes());
        h.update(p.time_s.to_le_bytes());
        match p.blend {
            Some((i, w)) => {
                h.update([1]);
                h.update((i as u64).to_le_bytes());
                h.update(w.to_le_bytes());
            }
            None => h.update([0]),
        }
    }
    h.update(format!("{optics:?}\n").as_bytes());
    h.update((samples as u64).to_le_bytes());
    Some(h.finalize().into())
}

/// What a saved cache turned out to be.
pub enum Opened {
    /// Every record verified, for this key.
    Valid(SavedFrames),
    /// Saved for other inputs, frames or optics.
    Stale,
    /// Damaged: the reason.
    Damaged(String),
}

impl std::fmt::Debug for Opened {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Opened::Valid(_) => f.write_str("Valid"),
            Opened::Stale => f.write_str("Stale"),
            Opened::Damaged(why) => write!(f, "Damaged({why})"),
        }
    }
}

/// A verified cache, read frame by frame: from memory when its frames were kept as they were
/// verified, else from the file again (each record checked again as it is read).
pub struct SavedFrames {
    file: Box<dyn ReadAt>,
    header: FramesHeader,
    /// Per frame, as verified.
    kept: Option<Vec<Frame>>,
}

/// A frame's α (1/m per sample) and its count of negative values clamped.
type Frame = (Vec<f32>, usize);

impl std::fmt::Debug for SavedFrames {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SavedFrames").field("header", &self.header).finish()
    }
}

/// Checks a saved cache against what the run expects: header, length, then every record
/// (checksum, finite non-negative α, a plausible negative count), in parallel. The verified
/// frames are kept in memory when the whole cache takes at most `keep_bytes`.
pub fn open_saved(file: Box<dyn ReadAt>, expected: &FramesHeader, keep_bytes: u64) -> Opened {
    let mut head = [0u8; HEADER_BYTES as usize];
    if file.len() < HEADER_BYTES || file.read_exact_at(&mut head, 0).is_err() || &head[..8] != MAGIC {
        return Opened::Damaged("not a sightline frames cache of this version".into());
    }
    if head[8..40] != expected.key {
        return Opened::Stale;
    }
    if head != expected.header() {
        return Opened::Damaged("its header does not match this run's frames and samples".into());
    }
    if file.len() != expected.file_bytes() {
        return Opened::Damaged(format!(
            "it holds {} bytes, {} frames of {} samples take {}",
            file.len(),
            expected.frames,
            expected.samples,
            expected.file_bytes()
        ));
    }
    let mut saved = SavedFrames {
        file,
        header: *expected,
        kept: None,
    };
    use rayon::prelude::*;
    let keep = expected.file_bytes() <= keep_bytes;
    let read: Vec<Result<Option<Frame>, String>> = (0..expected.frames)
        .into_par_iter()
        .map(|k| {
            saved
                .read(k)
                .map(|frame| keep.then_some(frame))
                .map_err(|why| format!("frame {k}: {why}"))
        })
        .collect();
    match read.into_iter().collect::<Result<Vec<_>, String>>() {
        Err(why) => Opened::Damaged(why),
        Ok(frames) => {
            saved.kept = frames.into_iter().collect();
            Opened::Valid(saved)
        }
    }
}

impl SavedFrames {
    /// Frame `k`'s α and count of negative values clamped: as kept, or read from the file and
    /// verified again (checksum and values).
    pub fn read(&self, k: usize) -> Result<(Vec<f32>, usize), String> {
        if k >= self.header.frames {
            return Err(format!("no frame {k}"));
        }
        if let Some(kept) = &self.kept {
            return Ok(kept[k].clone());
        }
        let n = self.header.record_bytes();
        let mut buf = vec![0u8; n as usize];
        self.file
            .read_exact_at(&mut buf, HEADER_BYTES + k as u64 * n)
            .map_err(|e| format!("reading it: {e}"))?;
        let (record, sum) = buf.split_at(buf.len() - 32);
        if self.header.record_hash(k, record) != sum {
            return Err("its checksum does not match its contents".into());
        }
        let negative = u64::from_le_bytes(record[..8].try_into().unwrap_or([0xff; 8]));
        // A blend reads two frames, each of up to two fields.
        if negative > 4 * self.header.samples as u64 {
            return Err(format!("{negative} negative values, more than it has values"));
        }
        let alpha: Vec<f32> = record[8..]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        if let Some(i) = alpha.iter().position(|a| !(a.is_finite() && *a >= 0.0)) {
            return Err(format!("α at sample {i} is {}, not finite and non-negative", alpha[i]));
        }
        Ok((alpha, negative as usize))
    }

    /// The header it was verified against.
    pub fn header(&self) -> &FramesHeader {
        &self.header
    }
}

/// Writes a cache frame by frame, in output order.
#[derive(Debug)]
pub struct FramesWriter<W: Write> {
    out: W,
    header: FramesHeader,
    written: usize,
    record: Vec<u8>,
}

impl<W: Write> FramesWriter<W> {
    /// Starts a cache with `header` in `out`.
    pub fn new(mut out: W, header: FramesHeader) -> std::io::Result<FramesWriter<W>> {
        out.write_all(&header.header())?;
        Ok(FramesWriter {
            out,
            header,
            written: 0,
            record: Vec::new(),
        })
    }

    /// Appends frame `k`'s record: α and the count of negative values clamped. Frames must come
    /// in order, each of the header's sample count, finite and non-negative.
    pub fn push(&mut self, k: usize, alpha: &[f32], negative: usize) -> std::io::Result<()> {
        let bad = |m: String| std::io::Error::new(std::io::ErrorKind::InvalidInput, m);
        if k != self.written || k >= self.header.frames {
            return Err(bad(format!("frame {k} given where frame {} was due", self.written)));
        }
        if alpha.len() != self.header.samples {
            return Err(bad(format!(
                "{} values, the cache holds {} per frame",
                alpha.len(),
                self.header.samples
            )));
        }
        if alpha.iter().any(|a| !(a.is_finite() && *a >= 0.0)) {
            return Err(bad("α not finite and non-negative".into()));
        }
        self.record.clear();
        self.record.extend_from_slice(&(negative as u64).to_le_bytes());
        for a in alpha {
            self.record.extend_from_slice(&a.to_le_bytes());
        }
        let sum = self.header.record_hash(k, &self.record);
        self.out.write_all(&self.record)?;
        self.out.write_all(&sum)?;
        self.written += 1;
        Ok(())
    }

    /// Whether every frame of the header was written.
    pub fn is_complete(&self) -> bool {
        self.written == self.header.frames
    }

    /// Flushes and returns the writer.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

impl ReadAt for Vec<u8> {
    fn len(&self) -> u64 {
        self.as_slice().len() as u64
    }

    fn read_exact_at(&self, buf: &mut [u8], offset: u64) -> std::io::Result<()> {
        let start = usize::try_from(offset).map_err(|_| std::io::ErrorKind::UnexpectedEof)?;
        let end = start.checked_add(buf.len()).ok_or(std::io::ErrorKind::UnexpectedEof)?;
        let src = self.get(start..end).ok_or(std::io::ErrorKind::UnexpectedEof)?;
        buf.copy_from_slice(src);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> FramesHeader {
        FramesHeader {
            key: [7; 32],
            frames: 3,
            samples: 5,
        }
    }

    fn written() -> Vec<u8> {
        let h = header();
        let mut w = FramesWriter::new(Vec::new(), h).unwrap();
        for k in 0..3 {
            let a: Vec<f32> = (0..5).map(|i| (k * 10 + i) as f32 * 0.25).collect();
            w.push(k, &a, k * 2).unwrap();
        }
        assert!(w.is_complete());
        w.finish().unwrap()
    }

    #[test]
    fn written_frames_read_back_exactly() {
        let bytes = written();
        assert_eq!(bytes.len() as u64, header().file_bytes());
        // Kept in memory, and read from the file again.
        for keep in [u64::MAX, 0] {
            let Opened::Valid(saved) = open_saved(Box::new(bytes.clone()), &header(), keep) else {
                panic!("valid")
            };
            assert_eq!(saved.kept.is_some(), keep > 0);
            for k in 0..3 {
                let (a, n) = saved.read(k).unwrap();
                assert_eq!(n, k * 2);
                assert_eq!(a, (0..5).map(|i| (k * 10 + i) as f32 * 0.25).collect::<Vec<_>>());
            }
            assert!(saved.read(3).is_err());
        }
    }

    #[test]
    fn another_key_is_stale_and_damage_is_named() {
        let bytes = written();
        let other = FramesHeader {
            key: [8; 32],
            ..header()
        };
        assert!(matches!(open_saved(Box::new(bytes.clone()), &other, 0), Opened::Stale));
        let more = FramesHeader { frames: 4, ..header() };
        assert!(matches!(
            open_saved(Box::new(bytes.clone()), &more, 0),
            Opened::Damaged(_)
        ));
        let mut flipped = bytes.clone();
        let at = HEADER_BYTES as usize + header().record_bytes() as usize + 12;
        flipped[at] ^= 1;
        match open_saved(Box::new(flipped), &header(), 0) {
            Opened::Damaged(why) => assert!(why.starts_with("frame 1:"), "{why}"),
            o => panic!("{o:?}"),
        }
        // Two records swapped: each checksum binds its frame number.
        let r = header().record_bytes() as usize;
        let h = HEADER_BYTES as usize;
        let mut swapped = bytes[..h].to_vec();
        swapped.extend_from_slice(&bytes[h + r..h + 2 * r]);
        swapped.extend_from_slice(&bytes[h..h + r]);
        swapped.extend_from_slice(&bytes[h + 2 * r..]);
        assert!(matches!(
            open_saved(Box::new(swapped), &header(), 0),
            Opened::Damaged(_)
        ));
    }

    #[test]
    fn the_writer_refuses_what_it_could_not_read_back() {
        let mut w = FramesWriter::new(Vec::new(), header()).unwrap();
        assert!(w.push(1, &[0.0; 5], 0).is_err(), "out of order");
        assert!(w.push(0, &[0.0; 4], 0).is_err(), "wrong size");
        assert!(w.push(0, &[0.0, 0.0, f32::NAN, 0.0, 0.0], 0).is_err(), "NaN");
        assert!(w.push(0, &[0.0, -1.0, 0.0, 0.0, 0.0], 0).is_err(), "negative");
        w.push(0, &[0.0; 5], 0).unwrap();
        assert!(!w.is_complete());
    }
}
