//! FDS slice files (`.sf`) and 3-D slice smoke sources assembled over several meshes.
//!
//! Role: [`SliceFile`] reads one file's header and frame index (times) by seeking, and one
//! frame at a time on request; [`Slice3dReader`] turns the per-mesh pieces of one logical 3-D
//! slice into frames over the whole domain.
//!
//! Layout (fds.md §3.1): 3 × 30-char records (label, short label, units), one record of 6 int32
//! bounds `I1 I2 J1 J2 K1 K2`, then per frame a 4-byte time record and a record of
//! N = (I2−I1+1)(J2−J1+1)(K2−K1+1) float32, I fastest. Header 146 bytes, frame 4N+20 bytes,
//! frame count = ⌊(size−146)/(4N+20)⌋ (a partly written last frame is ignored).
//!
//! Invariants: node-centred pieces (SLCF) land on the domain's nodes
//! (`node_offset(m) + i + (nx+1)(j + (ny+1)k)`), cell-centred pieces (SLCC) on its cells
//! (`cell_offset(m) + i + nx(j + ny k)`) after dropping the leading layer FDS writes on every
//! spanned axis (fds.md §3.2: FDS lowers I1 by one, so file index 0 is outside the requested
//! region). Samples no piece covers (meshes without a piece, or parts of a mesh outside the
//! slice volume) are 0, i.e. smoke-free. Values are converted to SI by the units line (1/m,
//! kg/m³, kg/kg). Non-finite values are errors naming the file, frame and byte offset.
use super::binary::{word_f32, word_i32, BinFile, Endian, NamedBy};
use crate::error::{InputError, Limits, Place};
use crate::{FrameReader, SourceInfo, SourceKind};
use sightline_field::{Location, MultiMesh, SmokeFrame, SmokeQuantity};
use std::path::{Path, PathBuf};

/// Bytes before the first frame.
pub const HEADER_BYTES: u64 = 146;

/// One slice file: header and frame index.
#[derive(Debug, Clone)]
pub struct SliceFile {
    /// The file.
    pub path: PathBuf,
    endian: Endian,
    /// Quantity label from the file.
    pub label: String,
    /// Short label.
    pub short_label: String,
    /// Units.
    pub units: String,
    /// Index bounds `I1 I2 J1 J2 K1 K2` as stored.
    pub bounds: [i64; 6],
    /// Values per frame.
    pub values: usize,
    /// Bytes per frame.
    pub frame_bytes: u64,
    /// Frame times (s).
    pub times: Vec<f64>,
    /// Bytes after the last complete frame (a partly written frame), ignored.
    pub trailing_bytes: u64,
    /// The limits (and memory budget) frames are read under.
    limits: Limits,
}

fn text30(b: &[u8]) -> String {
    String::from_utf8_lossy(b).trim().to_string()
}

impl SliceFile {
    /// Reads the header and the time of every complete frame.
    pub fn open(path: &Path, named_by: Option<&NamedBy>, limits: &Limits) -> Result<SliceFile, InputError> {
        let mut f = BinFile::open(path, named_by)?;
        let endian = f.detect_endian(30, "an FDS slice file", "a 30-character label")?;
        let mut buf = Vec::new();
        let mut off = 0u64;
        let mut texts = Vec::new();
        for what in [
            "the quantity label record",
            "the short label record",
            "the units record",
        ] {
            off = f.record(endian, off, Some(30), what, &mut buf)?;
            texts.push(text30(&buf));
        }
        let boff = off;
        off = f.record(endian, off, Some(24), "the index bounds record", &mut buf)?;
        let mut bounds = [0i64; 6];
        for (k, b) in bounds.iter_mut().enumerate() {
            *b = word_i32(endian, &buf, k) as i64;
        }
        let mut n: u64 = 1;
        for a in 0..3 {
            let (lo, hi) = (bounds[2 * a], bounds[2 * a + 1]);
            if lo < 0 || hi < lo {
                return Err(InputError::malformed(
                    path,
                    Place::Offset(boff + 4),
                    format!("index bounds {bounds:?}: axis {a} range {lo}..{hi} is empty or negative"),
                ));
            }
            n = n.saturating_mul((hi - lo + 1) as u64);
        }
        if n > limits.max_values {
            return Err(InputError::Limit {
                path: path.to_path_buf(),
                place: Place::Offset(boff + 4),
                message: format!("index bounds {bounds:?} claim {n} values per frame"),
                limit: limits.max_values,
            });
        }
        if 4 * n > i32::MAX as u64 {
            return Err(InputError::Unsupported {
                path: path.to_path_buf(),
                place: Place::Offset(boff + 4),
                message: format!("{n} values per frame need a record over 2 GiB (Fortran sub-records)"),
            });
        }
        let frame_bytes = 4 * n + 20;
        let data = f.len.saturating_sub(off);
        let frames = data / frame_bytes;
        let trailing = data % frame_bytes;
        if frames == 0 && data > 0 {
            return Err(InputError::Limit {
                path: path.to_path_buf(),
                place: Place::Offset(off),
                message: format!(
                    "the header claims {n} values per frame ({frame_bytes} bytes with markers) but only {data} bytes follow it: truncated file or bad header"
                ),
                limit: data,
            });
        }
        if frames > limits.max_values {
            return Err(InputError::Limit {
                path: path.to_path_buf(),
                place: Place::File,
                message: format!("{frames} frames"),
                limit: limits.max_values,
            });
        }
        let mut times = Vec::with_capacity(frames as usize);
        let mut b = [0u8; 16];
        for fi in 0..frames {
            let o = off + fi * frame_bytes;
            f.read_at(o, &mut b, "a frame's time record")?;
            let m1 = word_i32(endian, &b, 0);
            let m2 = word_i32(endian, &b, 2);
            let m3 = word_i32(endian, &b, 3);
            if m1 != 4 || m2 != 4 {
                return Err(InputError::malformed(
                    path,
                    Place::Offset(if m1 != 4 { o } else { o + 8 }),
                    format!("record-length mismatch: frame {fi}'s time record has markers {m1}/{m2}, expected 4/4"),
                ));
            }
            if m3 as i64 != 4 * n as i64 {
                return Err(InputError::malformed(
                    path,
                    Place::Offset(o + 12),
                    format!(
                        "record-length mismatch: frame {fi}'s data record marker is {m3}, expected {} ({n} values)",
                        4 * n
                    ),
                ));
            }
            let t = word_f32(endian, &b, 1) as f64;
            if !t.is_finite() {
                return Err(InputError::malformed(
                    path,
                    Place::Offset(o + 4),
                    format!("frame {fi} has a non-finite time ({t})"),
                ));
            }
            if let Some(&prev) = times.last() {
                if t < prev {
                    return Err(InputError::malformed(
                        path,
                        Place::Offset(o + 4),
                        format!(
                            "frame {fi} time {t} s is before the previous frame's {prev} s; times must not decrease"
                        ),
                    ));
                }
            }
            times.push(t);
        }
        let [label, short_label, units]: [String; 3] = texts
            .try_into()
            .map_err(|_| InputError::malformed(path, Place::Offset(0), "header labels"))?;
        Ok(SliceFile {
            path: path.to_path_buf(),
            endian,
            label,
            short_label,
            units,
            bounds,
            values: n as usize,
            frame_bytes,
            times,
            trailing_bytes: trailing,
            limits: limits.clone(),
        })
    }

    /// The limits (and memory budget) frames are read under.
    pub(crate) fn limits(&self) -> &Limits {
        &self.limits
    }

    /// Byte offset of frame `f`.
    pub fn frame_offset(&self, f: usize) -> u64 {
        HEADER_BYTES + f as u64 * self.frame_bytes
    }

    /// Reads frame `f`'s values (as stored, Fortran order). Non-finite values are errors.
    pub fn read_frame(&self, f: usize) -> Result<Vec<f32>, InputError> {
        if f >= self.times.len() {
            return Err(InputError::Request {
                message: format!(
                    "{}: frame {f} requested but the file has {} frames",
                    self.path.display(),
                    self.times.len()
                ),
            });
        }
        let o = self.frame_offset(f) + 12;
        // The record buffer and the values: 8 bytes per value while decoding.
        let _charge = self.limits.reserve(
            &self.path,
            Place::Offset(o),
            8 * self.values as u64,
            &format!("frame {f} ({} values of 4 bytes, read and decoded)", self.values),
        )?;
        let mut file = BinFile::open(&self.path, None)?;
        let mut buf = Vec::new();
        file.record(
            self.endian,
            o,
            Some(4 * self.values as u32),
            &format!("frame {f}'s data record"),
            &mut buf,
        )?;
        let mut out = Vec::with_capacity(self.values);
        for k in 0..self.values {
            let v = word_f32(self.endian, &buf, k);
            if !v.is_finite() {
                return Err(InputError::malformed(
                    &self.path,
                    Place::Offset(o + 4 + 4 * k as u64),
                    format!(
                        "frame {f} (t = {} s), value {k}: {v} is not a finite number",
                        self.times.get(f).copied().unwrap_or(f64::NAN)
                    ),
                ));
            }
            out.push(v);
        }
        Ok(out)
    }

    /// Reads every frame and returns (min, max) of all values, or `None` without frames.
    pub fn value_range(&self) -> Result<Option<(f32, f32)>, InputError> {
        let mut r: Option<(f32, f32)> = None;
        for f in 0..self.times.len() {
            for v in self.read_frame(f)? {
                r = Some(match r {
                    None => (v, v),
                    Some((a, b)) => (a.min(v), b.max(v)),
                });
            }
        }
        Ok(r)
    }
}

/// SI factor for a units string of a smoke quantity; `None` when the units are not understood.
pub fn si_factor(quantity: SmokeQuantity, units: &str, is_mass_fraction: bool) -> Option<f32> {
    let u: String = units
        .to_ascii_lowercase()
        .chars()
        .filter(|c| !c.is_whitespace() && *c != '^')
        .collect();
    let u = u.replace('³', "3");
    if is_mass_fraction {
        return match u.as_str() {
            "kg/kg" | "" | "-" | "1" => Some(1.0),
            "g/kg" => Some(1e-3),
            "mg/kg" => Some(1e-6),
            _ => None,
        };
    }
    match quantity {
        SmokeQuantity::Extinction => match u.as_str() {
            "1/m" | "m-1" | "/m" => Some(1.0),
            "1/cm" => Some(100.0),
            "1/km" => Some(1e-3),
            _ => None,
        },
        _ => match u.as_str() {
            "kg/m3" => Some(1.0),
            "g/m3" => Some(1e-3),
            "mg/m3" => Some(1e-6),
            "ug/m3" | "µg/m3" => Some(1e-9),
            _ => None,
        },
    }
}

/// What a slice label means for smoke, by suffix, case-insensitive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SliceRole {
    /// `… EXTINCTION COEFFICIENT`.
    Extinction,
    /// `… SOOT DENSITY` (DENSITY with SPEC_ID soot).
    SootDensity,
    /// `DENSITY` (gas density).
    GasDensity,
    /// `SOOT MASS FRACTION`.
    SootMassFraction,
    /// `… OPTICAL DENSITY` (FDS: K/2.3, 1/m).
    OpticalDensity,
    /// `… VISIBILITY` (FDS: S = C/max(C/S_max, K), m).
    Visibility,
}

/// Classifies a quantity label.
pub fn slice_role(label: &str) -> Option<SliceRole> {
    let l = label.trim().to_ascii_uppercase();
    if l.ends_with("EXTINCTION COEFFICIENT") {
        Some(SliceRole::Extinction)
    } else if l.ends_with("OPTICAL DENSITY") {
        Some(SliceRole::OpticalDensity)
    } else if l.ends_with("VISIBILITY") {
        Some(SliceRole::Visibility)
    } else if l.ends_with("SOOT DENSITY") {
        Some(SliceRole::SootDensity)
    } else if l == "DENSITY" {
        Some(SliceRole::GasDensity)
    } else if l.ends_with("MASS FRACTION") && l.contains("SOOT") {
        Some(SliceRole::SootMassFraction)
    } else {
        None
    }
}

/// One mesh's piece of a 3-D slice, with where its values go.
#[derive(Debug, Clone)]
pub struct SlicePiece {
    /// 0-based mesh.
    pub mesh: usize,
    /// The file.
    pub file: SliceFile,
    /// Global id of the mesh's first sample.
    offset: usize,
    /// Samples per axis of the mesh (nodes or cells).
    dims: [usize; 3],
    /// File extent per axis.
    extent: [usize; 3],
    /// First file index kept per axis (1 for cell-centred, 0 for node-centred).
    skip: usize,
    /// Local sample index of the first kept file index per axis.
    start: [usize; 3],
}

impl SlicePiece {
    /// Places a slice file of mesh `mesh` into the domain. Checks the bounds fit the mesh.
    pub fn new(domain: &MultiMesh, mesh: usize, file: SliceFile, location: Location) -> Result<SlicePiece, InputError> {
        let grid = domain.meshes().get(mesh).ok_or_else(|| InputError::Request {
            message: format!("mesh {} does not exist", mesh + 1),
        })?;
        let cells = grid.cells();
        let b = file.bounds;
        let mut extent = [0usize; 3];
        let mut start = [0usize; 3];
        let mut dims = [0usize; 3];
        let skip = if location == Location::Cell { 1 } else { 0 };
        for a in 0..3 {
            let (lo, hi) = (b[2 * a] as usize, b[2 * a + 1] as usize);
            if hi > cells[a] || hi == lo {
                return Err(InputError::malformed(
                    &file.path,
                    Place::Offset(HEADER_BYTES - 28),
                    format!(
                        "index bounds {b:?} do not describe a 3-D block inside mesh {} ({} x {} x {} cells)",
                        mesh + 1,
                        cells[0],
                        cells[1],
                        cells[2]
                    ),
                ));
            }
            extent[a] = hi - lo + 1;
            // Node-centred: file index ii is node lo+ii. Cell-centred: file index ii is FDS cell
            // lo+ii (1-based), i.e. 0-based cell lo+ii-1; index 0 is the dropped layer.
            start[a] = lo;
            dims[a] = if location == Location::Cell {
                cells[a]
            } else {
                cells[a] + 1
            };
        }
        let offset = if location == Location::Cell {
            domain.cell_offset(mesh) as usize
        } else {
            domain.node_offset(mesh) as usize
        };
        Ok(SlicePiece {
            mesh,
            file,
            offset,
            dims,
            extent,
            skip,
            start,
        })
    }

    /// Reads frame `f` and scatters it into `out` (global samples), multiplied by `scale`.
    pub fn scatter(&self, f: usize, scale: f32, out: &mut [f32]) -> Result<(), InputError> {
        let v = self.file.read_frame(f)?;
        let [ex, ey, ez] = self.extent;
        let [dx, dy, _] = self.dims;
        for kk in self.skip..ez {
            let k = self.start[2] + kk - self.skip;
            for jj in self.skip..ey {
                let j = self.start[1] + jj - self.skip;
                for ii in self.skip..ex {
                    let i = self.start[0] + ii - self.skip;
                    let src = ii + ex * (jj + ey * kk);
                    let dst = self.offset + i + dx * (j + dy * k);
                    if let (Some(s), Some(d)) = (v.get(src), out.get_mut(dst)) {
                        *d = *s * scale;
                    }
                }
            }
        }
        Ok(())
    }
}

/// A smoke source read from 3-D slices (one piece per mesh; meshes without a piece are 0).
pub struct Slice3dReader {
    info: SourceInfo,
    total: usize,
    first: Vec<SlicePiece>,
    first_scale: f32,
    /// Mass-fraction pieces when the quantity is [`SmokeQuantity::DensityAndMassFraction`].
    second: Option<(Vec<SlicePiece>, f32)>,
    frames: usize,
}

impl Slice3dReader {
    /// Builds the source. `pieces` must be non-empty; `second` holds the mass-fraction pieces for
    /// density × mass fraction sources. Frame count is the smallest over all pieces.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        domain: &MultiMesh,
        label: String,
        units: String,
        quantity: SmokeQuantity,
        location: Location,
        first: Vec<SlicePiece>,
        first_scale: f32,
        second: Option<(Vec<SlicePiece>, f32)>,
        warnings: &mut Vec<String>,
    ) -> Result<Slice3dReader, InputError> {
        let all: Vec<&SlicePiece> = first.iter().chain(second.iter().flat_map(|(p, _)| p.iter())).collect();
        let head = all.first().ok_or_else(|| InputError::Request {
            message: format!("3-D slice '{label}': no piece could be read"),
        })?;
        let frames = all.iter().map(|p| p.file.times.len()).min().unwrap_or(0);
        let most = all.iter().map(|p| p.file.times.len()).max().unwrap_or(0);
        if frames == 0 {
            return Err(InputError::malformed(
                &head.file.path,
                Place::Offset(HEADER_BYTES),
                "the slice holds no complete frame yet",
            ));
        }
        if most != frames {
            warnings.push(format!(
                "3-D slice '{label}': pieces hold {frames} to {most} frames; only the first {frames} are used"
            ));
        }
        let times: Vec<f64> = head.file.times[..frames].to_vec();
        for p in &all {
            for (f, (&a, &b)) in p.file.times.iter().zip(times.iter()).enumerate() {
                if (a - b).abs() > 1e-3 + 1e-5 * b.abs() {
                    warnings.push(format!(
                        "3-D slice '{label}': {} frame {f} is at t = {a} s but {} has t = {b} s; using the latter",
                        p.file.path.display(),
                        head.file.path.display()
                    ));
                    break;
                }
            }
        }
        let total = match location {
            Location::Cell => domain.cell_count(),
            Location::Node => domain.node_count(),
        };
        let covered: std::collections::BTreeSet<usize> = first.iter().map(|p| p.mesh).collect();
        if covered.len() < domain.meshes().len() {
            warnings.push(format!(
                "3-D slice '{label}' covers {} of {} meshes; samples outside it are taken as smoke-free (0)",
                covered.len(),
                domain.meshes().len()
            ));
        }
        let files = all.iter().map(|p| p.file.path.clone()).collect();
        Ok(Slice3dReader {
            info: SourceInfo {
                label,
                units,
                quantity,
                location,
                kind: SourceKind::FdsSlice3d,
                times,
                files,
            },
            total,
            first,
            first_scale,
            second,
            frames,
        })
    }

    /// The pieces (first quantity).
    pub fn pieces(&self) -> &[SlicePiece] {
        &self.first
    }
}

impl FrameReader for Slice3dReader {
    fn info(&self) -> &SourceInfo {
        &self.info
    }

    fn read(&self, index: usize) -> Result<SmokeFrame, InputError> {
        if index >= self.frames {
            return Err(InputError::no_frame(
                &format!("3-D slice '{}'", self.info.label),
                index,
                self.frames,
            ));
        }
        let arrays = 1 + usize::from(self.second.is_some());
        let _charge = match self.first.first() {
            Some(p) => Some(p.file.limits.reserve(
                &p.file.path,
                Place::File,
                4 * (arrays * self.total) as u64,
                &format!(
                    "frame {index} of 3-D slice '{}' ({arrays} x {} samples of 4 bytes)",
                    self.info.label, self.total
                ),
            )?),
            None => None,
        };
        let mut a = vec![0f32; self.total];
        for p in &self.first {
            p.scatter(index, self.first_scale, &mut a)?;
        }
        Ok(match (&self.second, self.info.quantity) {
            (Some((pieces, scale)), _) => {
                let mut b = vec![0f32; self.total];
                for p in pieces {
                    p.scatter(index, *scale, &mut b)?;
                }
                SmokeFrame::DensityAndMassFraction {
                    density: a,
                    mass_fraction: b,
                }
            }
            (None, SmokeQuantity::Extinction) => SmokeFrame::Extinction(a),
            (None, SmokeQuantity::FuelConcentration) => SmokeFrame::FuelConcentration(a),
            (None, _) => SmokeFrame::SootDensity(a),
        })
    }
}
