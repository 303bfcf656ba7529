//! Plot3D static dumps (`.q`): five node quantities of one mesh at one time.
//!
//! Role: read the header of a `.q` file and one quantity by seeking; assemble the smoke-related
//! quantities (EXTINCTION COEFFICIENT, SOOT DENSITY) of every mesh into a node-located source
//! whose frames are the distinct PL3D times.
//!
//! Layout (fds.md §5): record (nx, ny, nz) int32 = nodes per axis; record of 4 float32 zeros;
//! one record of 5·nx·ny·nz float32, quantity 1 entirely, then 2…5, each I fastest.
//! Invariants: nx·ny·nz must equal the mesh's node count; values are checked finite. Units SI by
//! the label's units line (1/m, kg/m³).
use super::binary::{word_f32, word_i32, BinFile, Endian, NamedBy};
use super::slice::{si_factor, slice_role, SliceRole};
use super::smv::Smv;
use super::FdsOptions;
use crate::error::{InputError, Limits, Place};
use crate::{FrameReader, SourceInfo, SourceKind};
use sightline_field::{Location, MultiMesh, SmokeFrame, SmokeQuantity};
use std::path::{Path, PathBuf};

/// Offset of the first value.
const DATA_OFFSET: u64 = 20 + 24 + 4;

/// One `.q` file's header.
#[derive(Debug, Clone)]
pub struct Plot3dFile {
    /// The file.
    pub path: PathBuf,
    endian: Endian,
    /// Nodes per axis.
    pub nodes: [usize; 3],
    /// The limits (and memory budget) quantities are read under.
    limits: Limits,
}

impl Plot3dFile {
    /// Reads and checks the header (the data record must hold 5 quantities).
    pub fn open(path: &Path, named_by: Option<&NamedBy>, limits: &Limits) -> Result<Plot3dFile, InputError> {
        let mut f = BinFile::open(path, named_by)?;
        let endian = f.detect_endian(12, "a Plot3D file", "3 integers")?;
        let mut buf = Vec::new();
        let off = f.record(endian, 0, Some(12), "the grid size record", &mut buf)?;
        let mut nodes = [0usize; 3];
        let mut n: u64 = 1;
        for (a, slot) in nodes.iter_mut().enumerate() {
            let v = word_i32(endian, &buf, a);
            if v < 2 {
                return Err(InputError::malformed(
                    path,
                    Place::Offset(4 + 4 * a as u64),
                    format!("node count {v} on axis {a}; expected 2 or more"),
                ));
            }
            *slot = v as usize;
            n = n.saturating_mul(v as u64);
        }
        let total = n.saturating_mul(5);
        if total > limits.max_values {
            return Err(InputError::Limit {
                path: path.to_path_buf(),
                place: Place::Offset(4),
                message: format!(
                    "header claims {} x {} x {} nodes x 5 quantities",
                    nodes[0], nodes[1], nodes[2]
                ),
                limit: limits.max_values,
            });
        }
        let off = f.record(endian, off, Some(16), "the 4-float record", &mut buf)?;
        let m = f.marker(endian, off, None, "the data record")?;
        if m as u64 != 4 * total {
            return Err(InputError::malformed(
                path,
                Place::Offset(off),
                format!(
                    "record-length mismatch: the data record has {m} bytes, expected {} (5 x {n} float32)",
                    4 * total
                ),
            ));
        }
        let mut end = [0u8; 4];
        f.read_at(off + 4 + m as u64, &mut end, "the data record end marker")?;
        if endian.i32(end) != m as i32 {
            return Err(InputError::malformed(
                path,
                Place::Offset(off + 4 + m as u64),
                format!(
                    "record-length mismatch: the data record ends with marker {}, not {m}",
                    endian.i32(end)
                ),
            ));
        }
        Ok(Plot3dFile {
            path: path.to_path_buf(),
            endian,
            nodes,
            limits: limits.clone(),
        })
    }

    /// Node count.
    pub fn len(&self) -> usize {
        self.nodes.iter().product()
    }

    /// True when the grid is empty (never for an opened file).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Reads quantity `q` (0..5).
    pub fn read_quantity(&self, q: usize) -> Result<Vec<f32>, InputError> {
        let n = self.len();
        if q >= 5 {
            return Err(InputError::Request {
                message: format!("Plot3D quantity {q} requested; there are 5"),
            });
        }
        let off = DATA_OFFSET + (q * n * 4) as u64;
        let _charge = self.limits.reserve(
            &self.path,
            Place::Offset(off),
            8 * n as u64,
            &format!("quantity {} ({n} values of 4 bytes, read and decoded)", q + 1),
        )?;
        let mut f = BinFile::open(&self.path, None)?;
        let mut buf = vec![0u8; n * 4];
        f.read_at(off, &mut buf, "a Plot3D quantity")?;
        let mut out = Vec::with_capacity(n);
        for k in 0..n {
            let v = word_f32(self.endian, &buf, k);
            if !v.is_finite() {
                return Err(InputError::malformed(
                    &self.path,
                    Place::Offset(off + 4 * k as u64),
                    format!("quantity {} value {k}: {v} is not a finite number", q + 1),
                ));
            }
            out.push(v);
        }
        Ok(out)
    }
}

/// Plot3D entries holding quantity `label` (case-insensitive): (entries, quantity index).
pub fn groups_for(smv: &Smv, label: &str) -> Option<(Vec<usize>, usize)> {
    let want = label.trim().to_ascii_uppercase();
    let mut out: Option<(Vec<usize>, usize)> = None;
    for (i, e) in smv.plot3d.iter().enumerate() {
        if let Some(q) = e
            .quantities
            .iter()
            .position(|x| x.0.trim().to_ascii_uppercase() == want)
        {
            match &mut out {
                Some((v, q0)) if *q0 == q => v.push(i),
                Some(_) => {}
                None => out = Some((vec![i], q)),
            }
        }
    }
    out
}

/// Smoke-related Plot3D quantities: (label, entries, quantity index).
pub fn smoke_groups(smv: &Smv) -> Vec<(String, Vec<usize>, usize)> {
    let mut out: Vec<(String, Vec<usize>, usize)> = Vec::new();
    for (i, e) in smv.plot3d.iter().enumerate() {
        for (q, (label, _, _)) in e.quantities.iter().enumerate() {
            if !matches!(slice_role(label), Some(SliceRole::Extinction | SliceRole::SootDensity)) {
                continue;
            }
            let l = label.trim().to_ascii_uppercase();
            match out.iter_mut().find(|g| g.0 == l && g.2 == q) {
                Some(g) => g.1.push(i),
                None => out.push((l, vec![i], q)),
            }
        }
    }
    out
}

struct Dump {
    time: f64,
    /// (mesh, file) pairs.
    files: Vec<(usize, Plot3dFile)>,
}

/// A Plot3D smoke source: one frame per distinct PL3D time.
pub struct Plot3dReader {
    info: SourceInfo,
    dumps: Vec<Dump>,
    quantity_index: usize,
    scale: f32,
    total: usize,
    node_offsets: Vec<usize>,
}

/// Opens a Plot3D source from `smv.plot3d` entries `entries`, quantity `q` (as `as_quantity`
/// when given, else by its label).
#[allow(clippy::too_many_arguments)]
pub fn open_source(
    smv: &Smv,
    domain: &MultiMesh,
    label: &str,
    entries: &[usize],
    q: usize,
    as_quantity: Option<SmokeQuantity>,
    options: &FdsOptions,
    warnings: &mut Vec<String>,
) -> Result<Plot3dReader, InputError> {
    let mut dumps: Vec<Dump> = Vec::new();
    let mut units = String::new();
    for &ei in entries {
        let Some(e) = smv.plot3d.get(ei) else { continue };
        let path = smv.file_path(&e.file);
        let nb = NamedBy {
            file: smv.path.clone(),
            line: e.line,
        };
        let file = match Plot3dFile::open(&path, Some(&nb), &options.limits) {
            Ok(f) => f,
            Err(InputError::Missing { path, .. }) if options.missing_mesh_as_clear => {
                warnings.push(format!(
                    "{} is missing (named at line {}): mesh {} at t = {} s is treated as smoke-free",
                    path.display(),
                    e.line,
                    e.mesh,
                    e.time
                ));
                continue;
            }
            Err(err) => return Err(err),
        };
        let mesh = e.mesh - 1;
        let grid = domain.meshes().get(mesh).ok_or_else(|| InputError::Request {
            message: format!("mesh {} does not exist", e.mesh),
        })?;
        let c = grid.cells();
        if file.nodes != [c[0] + 1, c[1] + 1, c[2] + 1] {
            return Err(InputError::malformed(
                &path,
                Place::Offset(4),
                format!(
                    "grid {:?} nodes differs from mesh {}'s {:?} cells",
                    file.nodes, e.mesh, c
                ),
            ));
        }
        if units.is_empty() {
            units = e.quantities.get(q).map(|x| x.2.clone()).unwrap_or_default();
        }
        match dumps.iter_mut().find(|d| (d.time - e.time).abs() < 1e-6) {
            Some(d) => d.files.push((mesh, file)),
            None => dumps.push(Dump {
                time: e.time,
                files: vec![(mesh, file)],
            }),
        }
    }
    dumps.sort_by(|a, b| a.time.total_cmp(&b.time));
    if dumps.is_empty() {
        return Err(InputError::Request {
            message: format!("Plot3D '{label}': every file is missing"),
        });
    }
    let quantity = match (as_quantity, slice_role(label)) {
        (Some(q), _) => q,
        (None, Some(SliceRole::Extinction)) => SmokeQuantity::Extinction,
        _ => SmokeQuantity::SootDensity,
    };
    let scale = match as_quantity {
        // A user-named quantity is taken as given (already in SI units for `quantity`).
        Some(_) => Some(1.0),
        None => si_factor(quantity, &units, false),
    }
    .ok_or_else(|| InputError::Unsupported {
        path: smv.path.clone(),
        place: Place::File,
        message: format!("units '{units}' of Plot3D quantity '{label}' are not understood"),
    })?;
    let node_offsets = (0..domain.meshes().len())
        .map(|m| domain.node_offset(m) as usize)
        .collect();
    Ok(Plot3dReader {
        info: SourceInfo {
            label: label.to_string(),
            units,
            quantity,
            location: Location::Node,
            kind: SourceKind::FdsPlot3d,
            times: dumps.iter().map(|d| d.time).collect(),
            files: dumps
                .iter()
                .flat_map(|d| d.files.iter().map(|f| f.1.path.clone()))
                .collect(),
        },
        dumps,
        quantity_index: q,
        scale,
        total: domain.node_count(),
        node_offsets,
    })
}

impl FrameReader for Plot3dReader {
    fn info(&self) -> &SourceInfo {
        &self.info
    }

    fn read(&self, index: usize) -> Result<SmokeFrame, InputError> {
        let d = self
            .dumps
            .get(index)
            .ok_or_else(|| InputError::no_frame(&format!("Plot3D '{}'", self.info.label), index, self.dumps.len()))?;
        let _charge = match d.files.first() {
            Some((_, f)) => Some(f.limits.reserve(
                &f.path,
                Place::File,
                4 * self.total as u64,
                &format!(
                    "frame {index} of Plot3D '{}' ({} node values of 4 bytes)",
                    self.info.label, self.total
                ),
            )?),
            None => None,
        };
        let mut out = vec![0f32; self.total];
        for (mesh, file) in &d.files {
            let v = file.read_quantity(self.quantity_index)?;
            let o = self.node_offsets.get(*mesh).copied().unwrap_or(0);
            if let Some(dst) = out.get_mut(o..o + v.len()) {
                for (d, s) in dst.iter_mut().zip(v) {
                    *d = s * self.scale;
                }
            }
        }
        Ok(match self.info.quantity {
            SmokeQuantity::Extinction => SmokeFrame::Extinction(out),
            SmokeQuantity::FuelConcentration => SmokeFrame::FuelConcentration(out),
            _ => SmokeFrame::SootDensity(out),
        })
    }
}
