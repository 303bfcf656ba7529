//! SMOKE3D files: `.s3d` opacity bytes, `.s3dd` density bytes, the `.s3d.sz` frame summary.
//!
//! Role: index the frames of a SMOKE3D file by scanning its record markers, decode the
//! run-length-encoded bytes of one frame, and turn them into node values over the domain.
//!
//! Layout (fds.md §4.1): header record of 8 int32 `1, 0, 0, IBAR, 0, JBAR, 0, KBAR` (endian
//! flag, format 0 = RLE); per frame a time record (float32), a record `n_in n_out` (int32) and
//! a record of `n_out` RLE bytes (§4.2: 255 v n = n copies of v). n_in = (IBAR+1)(JBAR+1)(KBAR+1)
//! node values, I fastest. Empty frames (n_out = 0): old writers omit the byte record, new ones
//! write an empty one; both are accepted (a following record is consumed only if its marker is 0)
//! and such a frame reads as all zero.
//!
//! Values (§4.3): opacity byte b → extinction K = −ln(1 − b/254)/Δx (1/m) with Δx the width of
//! the mesh's first cell in x. b = 254 (saturated) only bounds K from below; it is read as the
//! half-step value ln(508)/Δx. Density byte (`.s3dd`) → ρ = b/254 · ρ_max (kg/m³), ρ_max being the
//! frame's maximum from the `.sz` 6th column. The `.s3dd` is not named by the `.smv`; its name is
//! the `.s3d` name with `d` appended (as Smokeview does).
//!
//! `.sz` policy: when present it is checked against the scanned frames (n_in, n_out, time);
//! any disagreement is an error naming the `.sz` line (delete the `.sz` to read the `.s3d` alone),
//! except that the two may differ by one trailing frame (a run still writing), where the common
//! frames are used.
use super::binary::{word_f32, word_i32, BinFile, Endian, NamedBy};
use super::smv::{Smoke3dEntry, Smoke3dKeyword, Smv};
use super::{FdsOptions, DEFAULT_MASS_EXTINCTION};
use crate::error::{InputError, Limits, Place};
use crate::{FrameReader, SourceInfo, SourceKind};
use sightline_field::{Location, MultiMesh, SmokeFrame, SmokeQuantity};
use std::path::{Path, PathBuf};

/// What the bytes of a SMOKE3D file mean.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Smoke3dMode {
    /// `.s3d`: opacity bytes, exponential in density.
    Opacity,
    /// `.s3dd`: density bytes, linear, scaled by the frame maximum.
    Density,
}

impl Smoke3dMode {
    /// `opacity` or `density`.
    pub fn name(self) -> &'static str {
        match self {
            Smoke3dMode::Opacity => "opacity bytes, .s3d",
            Smoke3dMode::Density => "density bytes, .s3dd",
        }
    }
}

/// Where one frame's bytes are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameEntry {
    /// Time (s).
    pub time: f64,
    /// Offset of the byte record's marker (0 when the frame has no byte record).
    pub data_offset: u64,
    /// RLE byte count.
    pub n_out: u32,
}

/// One SMOKE3D file: header and frame index.
#[derive(Debug, Clone)]
pub struct Smoke3dFile {
    /// The file.
    pub path: PathBuf,
    endian: Endian,
    /// Cells per axis from the header.
    pub cells: [usize; 3],
    /// Node values per frame.
    pub n_in: usize,
    /// The frames.
    pub frames: Vec<FrameEntry>,
    /// Bytes after the last complete frame, ignored.
    pub trailing_bytes: u64,
    /// The limits (and memory budget) frames are decoded under.
    limits: Limits,
}

impl Smoke3dFile {
    /// Reads the header and scans every frame's record markers.
    pub fn open(path: &Path, named_by: Option<&NamedBy>, limits: &Limits) -> Result<Smoke3dFile, InputError> {
        let mut f = BinFile::open(path, named_by)?;
        let (endian, cells, n_in, mut off) = read_header(&mut f, path, limits)?;
        let mut scan = FrameScanner {
            f: &mut f,
            path,
            endian,
            n_in,
            limits,
        };
        let mut frames = Vec::new();
        let trailing = loop {
            match scan.frame(off, &frames)? {
                Scanned::Frame(e, next) => {
                    frames.push(e);
                    off = next;
                }
                Scanned::End(trailing) => break trailing,
            }
        };
        Ok(Smoke3dFile {
            path: path.to_path_buf(),
            endian,
            cells,
            n_in: n_in as usize,
            frames,
            trailing_bytes: trailing,
            limits: limits.clone(),
        })
    }

    /// Decoded bytes of frame `f` (n_in bytes; all zero for an empty frame).
    pub fn frame_bytes(&self, f: usize) -> Result<Vec<u8>, InputError> {
        let e = self.frames.get(f).ok_or_else(|| InputError::Request {
            message: format!(
                "{}: frame {f} requested but the file has {}",
                self.path.display(),
                self.frames.len()
            ),
        })?;
        // The decoded bytes and the RLE record, charged before either is allocated.
        let _charge = self.limits.reserve(
            &self.path,
            Place::Offset(e.data_offset),
            self.n_in as u64 + e.n_out as u64,
            &format!(
                "frame {f} (t = {} s: {} node bytes from {} RLE bytes)",
                e.time, self.n_in, e.n_out
            ),
        )?;
        if e.n_out == 0 {
            return Ok(vec![0u8; self.n_in]);
        }
        let mut file = BinFile::open(&self.path, None)?;
        let mut buf = Vec::new();
        file.record(
            self.endian,
            e.data_offset,
            Some(e.n_out),
            &format!("frame {f}'s bytes"),
            &mut buf,
        )?;
        decode_rle(&buf, self.n_in).map_err(|msg| {
            InputError::malformed(
                &self.path,
                Place::Offset(e.data_offset + 4),
                format!("frame {f} (t = {} s): {msg}", e.time),
            )
        })
    }
}

/// The header record `1, 0, 0, IBAR, 0, JBAR, 0, KBAR`: the byte order, the cells per axis,
/// the node values per frame (checked against the limits) and the offset after the record.
fn read_header(f: &mut BinFile, path: &Path, limits: &Limits) -> Result<(Endian, [usize; 3], u64, u64), InputError> {
    let endian = f.detect_endian(32, "an FDS SMOKE3D file", "8 integers")?;
    let mut buf = Vec::new();
    let off = f.record(endian, 0, Some(32), "the SMOKE3D header record", &mut buf)?;
    let w: Vec<i32> = (0..8).map(|k| word_i32(endian, &buf, k)).collect();
    if w[0] != 1 {
        return Err(InputError::malformed(
            path,
            Place::Offset(4),
            format!("endian flag is {}, expected 1", w[0]),
        ));
    }
    if w[1] != 0 {
        return Err(InputError::Unsupported {
            path: path.to_path_buf(),
            place: Place::Offset(8),
            message: format!(
                "compression flag {} (only 0 = run-length encoding is read; 1 = zlib is written by smokezip)",
                w[1]
            ),
        });
    }
    let mut cells = [0usize; 3];
    let mut n_in: u64 = 1;
    for a in 0..3 {
        let (lo, hi) = (w[2 + 2 * a], w[3 + 2 * a]);
        if lo != 0 || hi < 1 {
            return Err(InputError::malformed(
                path,
                Place::Offset(12 + 8 * a as u64),
                format!("node range {lo}..{hi} on axis {a}; expected 0..IBAR with IBAR ≥ 1"),
            ));
        }
        cells[a] = hi as usize;
        n_in = n_in.saturating_mul(hi as u64 + 1);
    }
    if n_in > limits.max_values {
        return Err(InputError::Limit {
            path: path.to_path_buf(),
            place: Place::Offset(4),
            message: format!(
                "header claims {} x {} x {} cells ({n_in} values per frame)",
                cells[0], cells[1], cells[2]
            ),
            limit: limits.max_values,
        });
    }
    Ok((endian, cells, n_in, off))
}

/// What scanning at one offset found.
enum Scanned {
    /// A frame, and the offset after it.
    Frame(FrameEntry, u64),
    /// The end of the frames: the bytes of a frame cut short there (0 at a clean end).
    End(u64),
}

/// Scans the frame records of one SMOKE3D file after its header.
struct FrameScanner<'s> {
    f: &'s mut BinFile,
    path: &'s Path,
    endian: Endian,
    /// Node values per frame (from the header).
    n_in: u64,
    limits: &'s Limits,
}

impl FrameScanner<'_> {
    /// The frame at `off` (following `frames`): its time and size records, then its byte
    /// record (possibly empty or absent when n_out = 0).
    fn frame(&mut self, off: u64, frames: &[FrameEntry]) -> Result<Scanned, InputError> {
        let len = self.f.len;
        if off >= len {
            return Ok(Scanned::End(0));
        }
        let frame_start = off;
        // Time and count records: 28 bytes. A frame cut short at the end is ignored.
        if len - off < 28 {
            return Ok(Scanned::End(len - off));
        }
        let fi = frames.len();
        let (time, n_out) = self.time_and_size(off, fi, frames.last().map(|p| p.time))?;
        let mut off = off + 28;
        let mut data_offset = 0;
        if n_out > 0 {
            if len - off < 8 + n_out as u64 {
                return Ok(Scanned::End(len - frame_start));
            }
            self.byte_record(off, n_out, fi)?;
            data_offset = off;
            off += 8 + n_out as u64;
        } else if len - off >= 8 {
            let mut mb = [0u8; 8];
            self.f.read_at(off, &mut mb, "an empty byte record")?;
            if word_i32(self.endian, &mb, 0) == 0 && word_i32(self.endian, &mb, 1) == 0 {
                off += 8;
            }
        }
        Ok(Scanned::Frame(
            FrameEntry {
                time,
                data_offset,
                n_out,
            },
            off,
        ))
    }

    /// The 28 bytes of frame `fi`'s time record and `n_in n_out` record at `off`: markers,
    /// a finite time not before `prev`, n_in equal to the header's, n_out within the limits.
    fn time_and_size(&mut self, off: u64, fi: usize, prev: Option<f64>) -> Result<(f64, u32), InputError> {
        let (path, endian) = (self.path, self.endian);
        let mut hdr = [0u8; 28];
        self.f.read_at(off, &mut hdr, "a frame's time and size records")?;
        let (m1, m2) = (word_i32(endian, &hdr, 0), word_i32(endian, &hdr, 2));
        if m1 != 4 || m2 != 4 {
            return Err(InputError::malformed(
                path,
                Place::Offset(off),
                format!("record-length mismatch: frame {fi}'s time record has markers {m1}/{m2}, expected 4/4"),
            ));
        }
        let (m3, m4) = (word_i32(endian, &hdr, 3), word_i32(endian, &hdr, 6));
        if m3 != 8 || m4 != 8 {
            return Err(InputError::malformed(
                path,
                Place::Offset(off + 12),
                format!("record-length mismatch: frame {fi}'s size record has markers {m3}/{m4}, expected 8/8"),
            ));
        }
        let time = word_f32(endian, &hdr, 1) as f64;
        if !time.is_finite() {
            return Err(InputError::malformed(
                path,
                Place::Offset(off + 4),
                format!("frame {fi} has a non-finite time ({time})"),
            ));
        }
        let (fin, fout) = (word_i32(endian, &hdr, 4), word_i32(endian, &hdr, 5));
        let n_in = self.n_in;
        if fin as i64 != n_in as i64 {
            return Err(InputError::malformed(
                path,
                Place::Offset(off + 16),
                format!("frame {fi} claims n_in = {fin} values but the header's grid has {n_in} nodes"),
            ));
        }
        if fout < 0 || fout as u64 > self.limits.max_values {
            return Err(InputError::Limit {
                path: path.to_path_buf(),
                place: Place::Offset(off + 20),
                message: format!("frame {fi} claims n_out = {fout} bytes"),
                limit: self.limits.max_values,
            });
        }
        if let Some(prev) = prev {
            if time < prev {
                return Err(InputError::malformed(
                    path,
                    Place::Offset(off + 4),
                    format!("frame {fi} time {time} s is before the previous frame's {prev} s"),
                ));
            }
        }
        Ok((time, fout as u32))
    }

    /// Checks both markers of frame `fi`'s byte record of `n_out` bytes at `off`.
    fn byte_record(&mut self, off: u64, n_out: u32, fi: usize) -> Result<(), InputError> {
        let path = self.path;
        let mut mb = [0u8; 4];
        self.f.read_at(off, &mut mb, "a frame's byte record marker")?;
        let m = self.endian.i32(mb);
        if m < 0 {
            return Err(InputError::Unsupported {
                path: path.to_path_buf(),
                place: Place::Offset(off),
                message: format!("negative record marker {m} (Fortran sub-record or corrupt file)"),
            });
        }
        if m as u32 != n_out {
            return Err(InputError::malformed(
                path,
                Place::Offset(off),
                format!("record-length mismatch: frame {fi}'s byte record marker is {m}, but n_out = {n_out}"),
            ));
        }
        self.f
            .read_at(off + 4 + n_out as u64, &mut mb, "a frame's byte record end marker")?;
        let me = self.endian.i32(mb);
        if me != m {
            return Err(InputError::malformed(
                path,
                Place::Offset(off + 4 + n_out as u64),
                format!("record-length mismatch: frame {fi}'s byte record starts with marker {m} but ends with {me}"),
            ));
        }
        Ok(())
    }
}

/// Decodes FDS run-length encoding (§4.2): byte 255 is followed by a value and a count; any
/// other byte is a literal. The output must be exactly `expected` bytes.
///
/// A run of 3 bytes yields at most 255, so `n` input bytes decode to at most 85·n + 2; an input
/// too short for `expected` fails before anything is allocated.
pub fn decode_rle(input: &[u8], expected: usize) -> Result<Vec<u8>, String> {
    let most = input.len().saturating_mul(85).saturating_add(2);
    if most < expected {
        return Err(format!(
            "{} RLE bytes decode to at most {most} values, fewer than the {expected} of the grid",
            input.len()
        ));
    }
    let mut out = Vec::with_capacity(expected);
    let mut i = 0;
    while i < input.len() {
        let b = input[i];
        if b == 255 {
            let (Some(&v), Some(&n)) = (input.get(i + 1), input.get(i + 2)) else {
                return Err(format!(
                    "RLE marker 255 at byte {i} is not followed by a value and a count"
                ));
            };
            if out.len() + n as usize > expected {
                return Err(format!(
                    "RLE decodes to more than the {expected} values of the grid (run at byte {i})"
                ));
            }
            out.resize(out.len() + n as usize, v);
            i += 3;
        } else {
            if out.len() >= expected {
                return Err(format!(
                    "RLE decodes to more than the {expected} values of the grid (byte {i})"
                ));
            }
            out.push(b);
            i += 1;
        }
    }
    if out.len() != expected {
        return Err(format!(
            "RLE decodes to {} values, expected {expected} (one per grid node)",
            out.len()
        ));
    }
    Ok(out)
}

/// One line of a `.s3d.sz` file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SzLine {
    /// Time (s).
    pub time: f64,
    /// Values per frame.
    pub n_in: i64,
    /// RLE bytes of the `.s3d` frame.
    pub n_out: i64,
    /// Largest byte (soot) or largest value (HRRPUV) of the frame.
    pub max_value: f64,
    /// RLE bytes of the `.s3dd` frame, when present.
    pub n_out_density: Option<i64>,
    /// Frame maximum of the density (kg/m³), when present.
    pub density_max: Option<f64>,
    /// 1-based line.
    pub line: usize,
}

/// A parsed `.s3d.sz`.
#[derive(Debug, Clone, PartialEq)]
pub struct SzFile {
    /// The file.
    pub path: PathBuf,
    /// Frame lines.
    pub lines: Vec<SzLine>,
}

impl SzFile {
    /// Reads and parses a `.sz` file (text, whitespace separated; line 1 the version 0).
    pub fn open(path: &Path) -> Result<SzFile, InputError> {
        let meta = std::fs::metadata(path).map_err(|e| InputError::io(path, e))?;
        if meta.len() > super::MAX_SMV_BYTES {
            return Err(InputError::Limit {
                path: path.to_path_buf(),
                place: Place::File,
                message: format!("{} bytes", meta.len()),
                limit: super::MAX_SMV_BYTES,
            });
        }
        let bytes = std::fs::read(path).map_err(|e| InputError::io(path, e))?;
        let text = String::from_utf8_lossy(&bytes);
        let mut lines = Vec::new();
        let mut seen_version = false;
        for (k, l) in text.lines().enumerate() {
            let n = k + 1;
            let t: Vec<&str> = l.split_whitespace().collect();
            if t.is_empty() {
                continue;
            }
            if !seen_version {
                seen_version = true;
                if t.len() == 1 && t[0].parse::<i64>().is_ok() {
                    continue;
                }
                return Err(InputError::malformed(
                    path,
                    Place::Line(n),
                    format!("expected the version number 0, found '{}'", l.trim()),
                ));
            }
            let bad = || {
                InputError::malformed(
                    path,
                    Place::Line(n),
                    format!(
                        "expected 'time n_in n_out max [n_out_density density_max]', found '{}'",
                        l.trim()
                    ),
                )
            };
            if t.len() < 4 {
                return Err(bad());
            }
            let fl = |s: &str| s.parse::<f64>().ok().filter(|x| x.is_finite());
            let it = |s: &str| s.parse::<i64>().ok();
            lines.push(SzLine {
                time: fl(t[0]).ok_or_else(bad)?,
                n_in: it(t[1]).ok_or_else(bad)?,
                n_out: it(t[2]).ok_or_else(bad)?,
                max_value: fl(t[3]).ok_or_else(bad)?,
                n_out_density: match t.get(4) {
                    Some(s) => Some(it(s).ok_or_else(bad)?),
                    None => None,
                },
                density_max: match t.get(5) {
                    Some(s) => Some(fl(s).ok_or_else(bad)?),
                    None => None,
                },
                line: n,
            });
        }
        Ok(SzFile {
            path: path.to_path_buf(),
            lines,
        })
    }

    /// Checks the `.sz` against a scanned `.s3d`; returns the number of frames both hold.
    pub fn check(&self, s3d: &Smoke3dFile) -> Result<usize, InputError> {
        let (a, b) = (self.lines.len(), s3d.frames.len());
        if a.abs_diff(b) > 1 {
            return Err(InputError::malformed(
                &self.path,
                Place::Line(self.lines.last().map_or(1, |l| l.line)),
                format!(
                    "the .sz lists {a} frames but {} holds {b}; the two disagree (delete the .sz to read the .s3d alone)",
                    s3d.path.display()
                ),
            ));
        }
        for (f, (l, e)) in self.lines.iter().zip(s3d.frames.iter()).enumerate() {
            let t_ok = (l.time - e.time).abs() <= 1e-3 + 1e-4 * e.time.abs();
            if l.n_in != s3d.n_in as i64 || l.n_out != e.n_out as i64 || !t_ok {
                return Err(InputError::malformed(
                    &self.path,
                    Place::Line(l.line),
                    format!(
                        "frame {f}: the .sz says t = {} s, n_in = {}, n_out = {} but {} has t = {} s, n_in = {}, n_out = {}; the two disagree (delete the .sz to read the .s3d alone)",
                        l.time,
                        l.n_in,
                        l.n_out,
                        s3d.path.display(),
                        e.time,
                        s3d.n_in,
                        e.n_out
                    ),
                ));
            }
        }
        Ok(a.min(b))
    }
}

/// Byte statistics of one SMOKE3D frame, so a caller can warn about quantisation (§4.3).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Quantisation {
    /// Nodes counted.
    pub nodes: usize,
    /// Bytes equal to 0 (below half a step: read as smoke-free).
    pub zero: usize,
    /// Bytes equal to 1 (the lowest step; resolved to ±50 %).
    pub lowest_step: usize,
    /// Bytes equal to 254 (saturated: only a lower bound on K).
    pub saturated: usize,
    /// Largest K one step represents over the meshes (b = 1), 1/m (opacity mode).
    pub k_step: f64,
    /// Smallest K that saturates over the meshes (b = 254 read value), 1/m (opacity mode).
    pub k_saturation: f64,
}

impl Quantisation {
    /// Fraction of nodes saturated.
    pub fn saturated_fraction(&self) -> f64 {
        self.saturated as f64 / self.nodes.max(1) as f64
    }
}

struct Piece {
    mesh: usize,
    file: Smoke3dFile,
    /// Mesh first-cell width in x (m).
    dx: f64,
    node_offset: usize,
    /// Per-frame density maximum (density mode).
    density_max: Vec<f64>,
}

/// A SMOKE3D smoke source over the whole domain (node values; meshes without a file are 0).
pub struct Smoke3dReader {
    info: SourceInfo,
    mode: Smoke3dMode,
    pieces: Vec<Piece>,
    total: usize,
    frames: usize,
    mass_extinction: f64,
}

/// Opacity byte → extinction coefficient (1/m) for first-cell width `dx` (m). b = 254 reads
/// as the half-step value ln(508)/dx (a lower bound).
pub fn byte_to_extinction(b: u8, dx: f64) -> f64 {
    if b == 0 {
        return 0.0;
    }
    let b = (b.min(254) as f64).min(253.5);
    -(1.0 - b / 254.0).ln() / dx
}

impl Smoke3dReader {
    /// The mass extinction coefficient of the SMOKF3D line (or 8700 m²/kg where absent).
    pub fn mass_extinction(&self) -> f64 {
        self.mass_extinction
    }

    /// Opacity or density bytes.
    pub fn mode(&self) -> Smoke3dMode {
        self.mode
    }

    /// Byte statistics of frame `index` over all meshes.
    pub fn quantisation(&self, index: usize) -> Result<Quantisation, InputError> {
        let mut q = Quantisation {
            k_step: 0.0,
            k_saturation: f64::INFINITY,
            ..Quantisation::default()
        };
        for p in &self.pieces {
            let bytes = p.file.frame_bytes(index)?;
            q.nodes += bytes.len();
            for &b in &bytes {
                match b {
                    0 => q.zero += 1,
                    1 => q.lowest_step += 1,
                    254..=255 => q.saturated += 1,
                    _ => {}
                }
            }
            q.k_step = q.k_step.max(byte_to_extinction(1, p.dx));
            q.k_saturation = q.k_saturation.min(byte_to_extinction(254, p.dx));
        }
        Ok(q)
    }

    /// Meshes (0-based) that have a file.
    pub fn meshes(&self) -> Vec<usize> {
        self.pieces.iter().map(|p| p.mesh).collect()
    }
}

impl FrameReader for Smoke3dReader {
    fn info(&self) -> &SourceInfo {
        &self.info
    }

    fn read(&self, index: usize) -> Result<SmokeFrame, InputError> {
        if index >= self.frames {
            return Err(InputError::no_frame(
                &format!("SMOKE3D '{}'", self.info.label),
                index,
                self.frames,
            ));
        }
        let _charge = match self.pieces.first() {
            Some(p) => Some(p.file.limits.reserve(
                &p.file.path,
                Place::File,
                4 * self.total as u64,
                &format!(
                    "frame {index} of SMOKE3D '{}' ({} node values of 4 bytes)",
                    self.info.label, self.total
                ),
            )?),
            None => None,
        };
        let mut out = vec![0f32; self.total];
        for p in &self.pieces {
            let bytes = p.file.frame_bytes(index)?;
            let dst = out.get_mut(p.node_offset..p.node_offset + bytes.len()).ok_or_else(|| {
                InputError::malformed(
                    &p.file.path,
                    Place::Offset(0),
                    format!("the file's grid does not match mesh {}", p.mesh + 1),
                )
            })?;
            match self.mode {
                Smoke3dMode::Opacity => {
                    let lut: Vec<f32> = (0..=255u8).map(|b| byte_to_extinction(b, p.dx) as f32).collect();
                    for (d, &b) in dst.iter_mut().zip(bytes.iter()) {
                        *d = lut[b as usize];
                    }
                }
                Smoke3dMode::Density => {
                    let m = p.density_max.get(index).copied().unwrap_or(0.0);
                    for (d, &b) in dst.iter_mut().zip(bytes.iter()) {
                        *d = (b.min(254) as f64 / 254.0 * m) as f32;
                    }
                }
            }
        }
        Ok(match self.mode {
            Smoke3dMode::Opacity => SmokeFrame::Extinction(out),
            Smoke3dMode::Density => SmokeFrame::SootDensity(out),
        })
    }
}

/// True when a SMOKE3D entry holds soot (label ends in SOOT DENSITY, or a positive mass
/// extinction coefficient on its line).
pub fn is_soot_entry(label: &str, mass_extinction: Option<f64>) -> bool {
    label.trim().to_ascii_uppercase().ends_with("SOOT DENSITY") || mass_extinction.is_some_and(|k| k > 0.0)
}

/// Soot SMOKE3D entries grouped by label (one entry per mesh). For density mode only entries
/// whose `.s3dd` exists are listed.
pub fn soot_groups(smv: &Smv, mode: Smoke3dMode) -> Vec<(String, Vec<usize>)> {
    let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
    for (i, e) in smv.smoke3d.iter().enumerate() {
        if e.keyword == Smoke3dKeyword::Plain || !is_soot_entry(&e.label, e.mass_extinction) {
            continue;
        }
        if mode == Smoke3dMode::Density && !density_path(&smv.file_path(&e.file)).exists() {
            continue;
        }
        let label = e.label.trim().to_ascii_uppercase();
        match groups
            .iter_mut()
            .find(|g| g.0 == label && !g.1.iter().any(|&k| smv.smoke3d[k].mesh == e.mesh))
        {
            Some(g) => g.1.push(i),
            None => groups.push((label, vec![i])),
        }
    }
    groups
}

/// `.s3dd` path of an `.s3d` path.
pub fn density_path(s3d: &Path) -> PathBuf {
    let mut s = s3d.as_os_str().to_owned();
    s.push("d");
    PathBuf::from(s)
}

/// `.sz` path of an `.s3d` path.
pub fn sz_path(s3d: &Path) -> PathBuf {
    let mut s = s3d.as_os_str().to_owned();
    s.push(".sz");
    PathBuf::from(s)
}

/// Opens a SMOKE3D source from the entries `entries` of `smv.smoke3d`.
pub fn open_source(
    smv: &Smv,
    domain: &MultiMesh,
    label: &str,
    entries: &[usize],
    mode: Smoke3dMode,
    options: &FdsOptions,
    warnings: &mut Vec<String>,
) -> Result<Smoke3dReader, InputError> {
    let mut pieces = Vec::new();
    let mut units = String::new();
    let mut mass_extinction = None;
    for &ei in entries {
        let Some(e) = smv.smoke3d.get(ei) else { continue };
        let Some(piece) = open_piece(smv, domain, label, e, mode, options, warnings)? else {
            continue;
        };
        if units.is_empty() {
            units = e.units.clone();
        }
        if mass_extinction.is_none() {
            mass_extinction = e.mass_extinction.filter(|k| *k > 0.0);
        }
        pieces.push(piece);
    }
    let Some(head) = pieces.first() else {
        return Err(InputError::Request {
            message: format!("SMOKE3D '{label}': every mesh file is missing"),
        });
    };
    let frames = pieces.iter().map(|p| p.file.frames.len()).min().unwrap_or(0);
    if frames == 0 {
        return Err(InputError::malformed(
            &head.file.path,
            Place::Offset(40),
            "the SMOKE3D file holds no complete frame",
        ));
    }
    let times: Vec<f64> = head.file.frames[..frames].iter().map(|f| f.time).collect();
    if pieces.len() < domain.meshes().len() {
        warnings.push(format!(
            "SMOKE3D '{label}' covers {} of {} meshes; the others are taken as smoke-free (0)",
            pieces.len(),
            domain.meshes().len()
        ));
    }
    let (quantity, units_out) = match mode {
        Smoke3dMode::Opacity => (SmokeQuantity::Extinction, "1/m (from opacity bytes)".to_string()),
        Smoke3dMode::Density => (SmokeQuantity::SootDensity, units),
    };
    let reader = Smoke3dReader {
        info: SourceInfo {
            label: label.to_string(),
            units: units_out,
            quantity,
            location: Location::Node,
            kind: match mode {
                Smoke3dMode::Opacity => SourceKind::FdsSmoke3d,
                Smoke3dMode::Density => SourceKind::FdsSmoke3dDensity,
            },
            times,
            files: pieces.iter().map(|p| p.file.path.clone()).collect(),
        },
        mode,
        total: domain.node_count(),
        frames,
        mass_extinction: mass_extinction.unwrap_or(DEFAULT_MASS_EXTINCTION),
        pieces,
    };
    if mode == Smoke3dMode::Opacity {
        let q = reader.quantisation(frames - 1)?;
        warnings.push(format!(
            "SMOKE3D '{label}' is quantised: one byte step is up to K = {:.3} 1/m, bytes of 254 (K ≥ {:.1} 1/m) only bound K; last frame: {} of {} nodes saturated, {} at the lowest step",
            q.k_step, q.k_saturation, q.saturated, q.nodes, q.lowest_step
        ));
    }
    Ok(reader)
}

/// The piece of one SMOKE3D entry: its file (checked against its mesh), frames limited by the
/// `.sz`, and the density maxima in density mode. `None` when the file is missing and
/// `missing_mesh_as_clear` is set (a warning says so).
fn open_piece(
    smv: &Smv,
    domain: &MultiMesh,
    label: &str,
    e: &Smoke3dEntry,
    mode: Smoke3dMode,
    options: &FdsOptions,
    warnings: &mut Vec<String>,
) -> Result<Option<Piece>, InputError> {
    let s3d_path = smv.file_path(&e.file);
    let path = match mode {
        Smoke3dMode::Opacity => s3d_path.clone(),
        Smoke3dMode::Density => density_path(&s3d_path),
    };
    let nb = NamedBy {
        file: smv.path.clone(),
        line: e.line,
    };
    let mut file = match Smoke3dFile::open(&path, Some(&nb), &options.limits) {
        Ok(f) => f,
        Err(InputError::Missing { path, .. }) if options.missing_mesh_as_clear => {
            warnings.push(format!(
                "{} is missing (named at {} line {}): mesh {} is treated as smoke-free for SMOKE3D '{label}'",
                path.display(),
                smv.path.display(),
                e.line,
                e.mesh
            ));
            return Ok(None);
        }
        Err(err) => return Err(err),
    };
    let mesh = e.mesh - 1;
    let grid = domain.meshes().get(mesh).ok_or_else(|| InputError::Request {
        message: format!("mesh {} does not exist", e.mesh),
    })?;
    if grid.cells() != file.cells {
        return Err(InputError::malformed(
            &path,
            Place::Offset(4),
            format!(
                "the header's grid {:?} differs from mesh {}'s {:?} in the .smv",
                file.cells,
                e.mesh,
                grid.cells()
            ),
        ));
    }
    if file.trailing_bytes > 0 {
        warnings.push(format!(
            "{}: {} bytes after the last complete frame are ignored",
            path.display(),
            file.trailing_bytes
        ));
    }
    let (frames, density_max) = sz_frames(sz_path(&s3d_path), &path, &file, mode)?;
    file.frames.truncate(frames);
    let dx = grid.nodes(0)[1] - grid.nodes(0)[0];
    Ok(Some(Piece {
        mesh,
        file,
        dx,
        node_offset: domain.node_offset(mesh) as usize,
        density_max,
    }))
}

/// The frames of `file` (at `path`) to use and, in density mode, each frame's density maximum,
/// from the `.sz` at `szp` (which opacity mode checks against the file and density mode needs).
fn sz_frames(
    szp: PathBuf,
    path: &Path,
    file: &Smoke3dFile,
    mode: Smoke3dMode,
) -> Result<(usize, Vec<f64>), InputError> {
    let mut frames = file.frames.len();
    let mut density_max = Vec::new();
    if szp.exists() {
        let sz = SzFile::open(&szp)?;
        if mode == Smoke3dMode::Opacity {
            frames = sz.check(file)?;
        } else {
            frames = frames.min(sz.lines.len());
            for l in &sz.lines {
                match l.density_max {
                    Some(m) => density_max.push(m),
                    None => {
                        return Err(InputError::malformed(
                            &szp,
                            Place::Line(l.line),
                            "the .sz line has no density maximum (6th column), needed to read the .s3dd",
                        ))
                    }
                }
            }
        }
    } else if mode == Smoke3dMode::Density {
        return Err(InputError::Missing {
            path: szp,
            named_by: path.to_path_buf(),
            place: Place::File,
            hint: "the .s3dd density bytes need the frame maxima of the .s3d.sz".into(),
        });
    }
    Ok((frames, density_max))
}
