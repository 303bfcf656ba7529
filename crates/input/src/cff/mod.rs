//! Fluent Common Fluid Format reader: the mesh of a case file (`X.cas.h5`, HDF5) into a
//! [`PolyMesh`](sightline_field::PolyMesh), the cell data of its data file (`X.dat.h5` beside
//! it, `/results/1/phase-1/cells/SV_*`) into one frame.
//!
//! Invariants: cell `i` is Fluent cell `i + 1`, and frame value `i` belongs to it; face zones
//! other than `interior` become patches named after the zone (`wall` zones stop rays, every
//! other boundary is an opening unless the scene says otherwise; see [`default_zone_class`]). Only 3-D
//! cases open for rendering ([`open`]); a 2-D case opens for inspection ([`inspect`]), extruded
//! by 1 m, and [`open`] says a camera view needs a 3-D case. A field name `n` of
//! [`FieldOptions`] is looked up as `n`, then `SV_` + `n` in capitals; the default density
//! name `rho` also finds Fluent's `SV_DENSITY`. The frame's time is the data file's
//! `flow-time` (0 for a steady case). Units: SI, as Fluent writes them (m, kg/m³, kg/kg,
//! 1/m), time in s.
//!
//! Memory: the mesh arrays and the `PolyMesh` are charged to the run's budget before they
//! are allocated and stay charged for the run; a frame's arrays while it is read. Datasets are
//! checked against the file's size and [`Limits`] before they are read (the crate's HDF5 module).
use crate::hdf5::H5;
use crate::listing::{FieldEntry, Listing};
use crate::{Case, FieldOptions, FrameReader, InputError, Limits, Place, Reservation, SourceInfo, SourceKind};
use sightline_field::{Domain, Location, SmokeFrame};
use std::path::{Path, PathBuf};

mod mesh;

pub use mesh::{cell_zone_type, default_zone_class, face_zone_type, DEPTH_2D_M};

const CELLS: &str = "/results/1/phase-1/cells";

/// The case file and the data file of `path` (either of the two): `X.cas.h5` and `X.dat.h5`,
/// the data file only when it exists.
pub fn files_of(path: &Path) -> (PathBuf, Option<PathBuf>) {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let dir = path.parent().unwrap_or(Path::new(""));
    let lower = name.to_ascii_lowercase();
    if let Some(stem) = lower.strip_suffix(".dat.h5").map(|s| &name[..s.len()]) {
        return (dir.join(format!("{stem}.cas.h5")), Some(path.to_path_buf()));
    }
    let stem = lower
        .strip_suffix(".cas.h5")
        .map_or(name.as_str(), |s| &name[..s.len()]);
    let dat = dir.join(format!("{stem}.dat.h5"));
    let dat = dat.is_file().then_some(dat);
    (path.to_path_buf(), dat)
}

/// The dataset name a requested field name finds among the file's fields (see the module notes).
pub fn resolve(want: &str, available: &[String]) -> Option<String> {
    let sv = format!("SV_{}", want.to_ascii_uppercase());
    let alias = (want == "rho").then_some("SV_DENSITY");
    let found = [Some(want), Some(sv.as_str()), alias]
        .into_iter()
        .flatten()
        .find_map(|w| available.iter().find(|a| a.as_str() == w))
        .cloned();
    found
}

/// The cell fields of a data file (the groups under `/results/1/phase-1/cells`).
fn cell_fields(h: &H5) -> Result<Vec<String>, InputError> {
    if !h.is_group(CELLS) {
        return Err(h.bad(
            CELLS,
            "missing: a Fluent CFF data file (.dat.h5) holds its cell data there; is this a case file?",
        ));
    }
    Ok(h.children(CELLS)?.0)
}

/// One cell field, all its sections assembled in cell order: values (cells × components) and
/// the component count.
fn read_field(
    h: &H5,
    name: &str,
    n_cells: u64,
    limits: &Limits,
    ledger: &Reservation,
) -> Result<(Vec<f64>, usize), InputError> {
    let group = format!("{CELLS}/{name}");
    let (_, sets) = h.children(&group)?;
    let mut secs: Vec<(u64, String)> = sets
        .into_iter()
        .filter_map(|s| s.parse::<u64>().ok().map(|i| (i, s)))
        .collect();
    secs.sort();
    if secs.is_empty() {
        return Err(h.bad(&group, "holds no sections (1, 2, …)"));
    }
    let mut out: Vec<f64> = Vec::new();
    let mut comps = 0usize;
    let mut covered = 0u64;
    let mut filled: Vec<bool> = Vec::new();
    for (_, s) in secs {
        let obj = format!("{group}/{s}");
        let shape = h.shape(&obj)?;
        let k = match shape.as_slice() {
            [_] => 1,
            [_, k] if (1..=9).contains(k) => *k as usize,
            _ => {
                return Err(h.bad(
                    &obj,
                    format!("shape {shape:?}; (cells) or (cells, components) expected"),
                ))
            }
        };
        let (lo, hi) = mesh::id_range(h, &obj, n_cells, Some(shape[0]))?;
        if comps == 0 {
            comps = k;
            limits.grow(
                ledger,
                h.path(),
                Place::File,
                n_cells.saturating_mul(9 * k as u64),
                &format!("field {name} of {n_cells} cells"),
            )?;
            out = vec![0.0; n_cells as usize * k];
            filled = vec![false; n_cells as usize];
        } else if k != comps {
            return Err(h.bad(&obj, format!("{k} components where an earlier section has {comps}")));
        }
        let scratch = limits.budget.reservation();
        let (v, _) = h.read_f64(&obj, n_cells.saturating_mul(k as u64), limits, &scratch)?;
        let at = (lo - 1) as usize;
        if filled[at..hi as usize].iter().any(|&f| f) {
            return Err(h.bad(&obj, format!("cells {lo}..{hi} overlap an earlier section")));
        }
        filled[at..hi as usize].iter_mut().for_each(|f| *f = true);
        out[at * k..at * k + v.len()].copy_from_slice(&v);
        covered += hi - lo + 1;
    }
    if covered != n_cells {
        let first = filled.iter().position(|&f| !f).map_or(0, |i| i + 1);
        return Err(h.bad(
            &group,
            format!("covers {covered} of the case's {n_cells} cells (cell {first} has no value); fields of only some cell zones cannot be read as smoke"),
        ));
    }
    Ok((out, comps))
}

/// The flow time (s) a data file states in `/settings/Data Variables`, 0 when it says none.
fn flow_time(h: &H5) -> f64 {
    let Ok(text) = h.read_text("/settings/Data Variables", 64 << 20) else {
        return 0.0;
    };
    let text = text.join("");
    let Some(i) = text.find("(flow-time") else {
        return 0.0;
    };
    let rest = &text[i + "(flow-time".len()..];
    let end = rest.find(')').unwrap_or(rest.len());
    rest[..end]
        .split_whitespace()
        .filter(|w| *w != ".")
        .find_map(|w| w.parse::<f64>().ok())
        .filter(|t| t.is_finite())
        .unwrap_or(0.0)
}

struct CffSource {
    info: SourceInfo,
    data: PathBuf,
    fields: Vec<String>,
    n_cells: u64,
    limits: Limits,
}

impl FrameReader for CffSource {
    fn info(&self) -> &SourceInfo {
        &self.info
    }

    fn read(&self, index: usize) -> Result<SmokeFrame, InputError> {
        if index != 0 {
            return Err(InputError::no_frame(&self.info.label, index, 1));
        }
        let h = H5::open(&self.data)?;
        let ledger = self.limits.budget.reservation();
        let mut arrays = Vec::with_capacity(self.fields.len());
        for name in &self.fields {
            let (v, comps) = read_field(&h, name, self.n_cells, &self.limits, &ledger)?;
            arrays.push(to_f32(&h, name, &v, comps)?);
        }
        crate::frame_from_arrays(self.info.quantity, arrays).ok_or_else(|| InputError::Request {
            message: format!("{}: too few fields for {}", self.info.label, self.info.quantity.name()),
        })
    }
}

fn to_f32(h: &H5, name: &str, v: &[f64], comps: usize) -> Result<Vec<f32>, InputError> {
    let obj = format!("{CELLS}/{name}");
    if comps != 1 {
        return Err(h.bad(&obj, format!("has {comps} components; a scalar field is needed")));
    }
    let mut out = Vec::with_capacity(v.len());
    for (i, &x) in v.iter().enumerate() {
        let y = x as f32;
        if !y.is_finite() {
            return Err(h.bad(
                &obj,
                format!(
                    "cell {} has value {x}, which is not a finite single-precision number",
                    i + 1
                ),
            ));
        }
        out.push(y);
    }
    Ok(out)
}

/// What [`read`] makes of a case: the case, its listing and the file's dimension.
struct Opened {
    case: Case,
    listing: Listing,
}

fn read(path: &Path, options: &FieldOptions, inspecting: bool) -> Result<Opened, InputError> {
    let (cas, dat) = files_of(path);
    if !cas.is_file() {
        return Err(InputError::Missing {
            path: cas.clone(),
            named_by: path.to_path_buf(),
            place: Place::File,
            hint: "a Fluent data file (.dat.h5) is read with the case file (.cas.h5) of the same name beside it".into(),
        });
    }
    let limits = &options.limits;
    let h = H5::open(&cas)?;
    let ledger = limits.budget.reservation();
    let m = mesh::read(&h, limits, &ledger)?;
    let dimension = m.dimension;
    if dimension == 2 && !inspecting {
        return Err(InputError::Unsupported {
            path: cas,
            place: Place::File,
            message: "this is a 2-D Fluent case (/meshes/1 has dimension 2): a camera view needs a 3-D case; \
                      `sightline inspect` describes it"
                .into(),
        });
    }
    let zones = m.zone_entries();
    let n_cells = m.cells;
    let (poly, mut warnings) = mesh::build(m, &cas, &options.patch_classes, limits)?;
    drop(ledger);
    if dimension == 2 {
        warnings.push(format!(
            "2-D case: shown extruded {} m along z (patches 2d-front, 2d-back); it cannot be rendered",
            mesh::DEPTH_2D_M
        ));
    }
    let mut fields = Vec::new();
    let mut times = Vec::new();
    let mut sources: Vec<Box<dyn FrameReader>> = Vec::new();
    let (available, time) = match &dat {
        Some(d) => {
            let hd = H5::open(d)?;
            let names = cell_fields(&hd)?;
            if inspecting {
                for n in &names {
                    let l = limits.budget.reservation();
                    let (v, comps) = read_field(&hd, n, n_cells, limits, &l)?;
                    fields.push(FieldEntry::of(n, "cell", comps, &v));
                }
            }
            let t = flow_time(&hd);
            times.push(t);
            (names, t)
        }
        None => {
            warnings.push(format!(
                "{}: no data file beside it ({} expected); the case has no fields",
                cas.display(),
                files_of(&cas).0.with_extension("").with_extension("dat.h5").display()
            ));
            (Vec::new(), 0.0)
        }
    };
    for want in options.wanted() {
        let found: Option<Vec<String>> = want.fields.iter().map(|f| resolve(f, &available)).collect();
        let Some(found) = found else {
            let msg = format!(
                "{} holds no cell field {} (fields: {})",
                dat.as_deref().unwrap_or(&cas).display(),
                want.fields.join(" and "),
                if available.is_empty() {
                    "none".into()
                } else {
                    available.join(", ")
                }
            );
            if want.required && !inspecting {
                return Err(InputError::Request {
                    message: format!("{msg}; name the fields in the scene's [data] section"),
                });
            }
            warnings.push(format!("{msg}; that source is left out"));
            continue;
        };
        let Some(data) = dat.clone() else { continue };
        sources.push(Box::new(CffSource {
            info: SourceInfo {
                label: found.join("*"),
                units: want.units().into(),
                quantity: want.quantity,
                location: Location::Cell,
                kind: SourceKind::FluentCff,
                times: vec![time],
                files: vec![data.clone()],
            },
            data,
            fields: found,
            n_cells,
            limits: limits.clone(),
        }));
    }
    fields.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(Opened {
        case: Case {
            domain: Domain::Polyhedral(poly),
            sources,
            warnings,
            format: format!("Fluent CFF ({dimension}-D)"),
            solid_events: Vec::new(),
        },
        listing: Listing {
            dimension,
            zones,
            fields,
            times_s: times,
        },
    })
}

/// Opens a 3-D Fluent CFF case (`X.cas.h5`, or `X.dat.h5` with its case file beside it) for
/// rendering. A 2-D case is an [`InputError::Unsupported`] saying a camera view needs 3-D.
pub fn open(path: &Path, options: &FieldOptions) -> Result<Case, InputError> {
    read(path, options, false).map(|o| o.case)
}

/// Opens a Fluent CFF case, 2-D or 3-D, for inspection: the case (a 2-D one extruded by 1 m,
/// smoke sources that are missing left out with a warning) and the listing of its zones and of
/// every cell field with its range.
pub fn inspect(path: &Path, options: &FieldOptions) -> Result<(Case, Listing), InputError> {
    read(path, options, true).map(|o| (o.case, o.listing))
}

/// Reads a case file from bytes (`path` names it in messages) and builds its mesh; returns the
/// cell and face counts of the built mesh. Entry point for tests and fuzzing.
pub fn parse_case_bytes(path: &Path, bytes: Vec<u8>, limits: &Limits) -> Result<(usize, usize), InputError> {
    let h = H5::from_bytes(path, bytes)?;
    let ledger = limits.budget.reservation();
    let m = mesh::read(&h, limits, &ledger)?;
    let (poly, _) = mesh::build(m, path, &[], limits)?;
    Ok((poly.cell_count(), poly.face_count()))
}

/// Reads every cell field of a data file from bytes for a case of `n_cells` cells; returns the
/// fields' listing entries. Entry point for tests and fuzzing.
pub fn parse_data_bytes(
    path: &Path,
    bytes: Vec<u8>,
    n_cells: u64,
    limits: &Limits,
) -> Result<Vec<FieldEntry>, InputError> {
    let h = H5::from_bytes(path, bytes)?;
    let mut out = Vec::new();
    for n in cell_fields(&h)? {
        let l = limits.budget.reservation();
        let (v, comps) = read_field(&h, &n, n_cells, limits, &l)?;
        if comps == 1 {
            to_f32(&h, &n, &v, comps)?;
        }
        out.push(FieldEntry::of(&n, "cell", comps, &v));
    }
    let _ = flow_time(&h);
    Ok(out)
}
