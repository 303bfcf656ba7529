//! Opening a case: one dispatcher over FDS (`.smv`), OpenFOAM (a case folder or `.foam` file),
//! VTK (a file or series), Fluent CFF (`.cas.h5`/`.dat.h5`), CGNS/HDF5 (`.cgns`) and EnSight
//! Gold (`.case`/`.encas`), for rendering and for inspection alike, and the choice of the smoke
//! source a plan names.
//!
//! [`CaseReport`] is the one description of a case for every format: the common facts (format,
//! bounds, meshes, patches, smoke sources with their frames, warnings) plus, for FDS, the
//! detailed inspection of the `.smv` (every obstruction, vent, slice, SMOKE3D and Plot3D entry
//! with ranges). Units: m, s.
use crate::error::JobError;
use crate::plan::{DataSpec, SourceChoice};
use serde::Serialize;
use sightline_field::Domain;
use sightline_input::{fds, Case, FieldOptions, FrameReader, InputError, Limits, SourceKind};
use std::fmt;
use std::path::{Path, PathBuf};

/// The input format of a path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// An FDS `.smv`.
    Fds,
    /// An OpenFOAM case folder or `.foam` file.
    OpenFoam,
    /// A VTK file or series.
    Vtk,
    /// A Fluent CFF case (`.cas.h5`) or data file (`.dat.h5`).
    Cff,
    /// A CGNS/HDF5 file (`.cgns`).
    Cgns,
    /// An EnSight Gold case file (`.case`, Fluent's `.encas`).
    EnSight,
}

impl Format {
    /// The format of `path`, from its extension or from being a folder.
    pub fn of(path: &Path) -> Format {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        if ext == "smv" {
            Format::Fds
        } else if (ext == "case" || ext == "encas") && !path.is_dir() {
            Format::EnSight
        } else if name.ends_with(".cas.h5") || name.ends_with(".dat.h5") {
            Format::Cff
        } else if ext == "cgns" {
            Format::Cgns
        } else if path.is_dir() || ext == "foam" {
            Format::OpenFoam
        } else {
            Format::Vtk
        }
    }
}

/// Opens the case `data` names, whatever its format, under the default memory budget (half the
/// memory this process may use). `origin` names the settings' file in messages.
pub fn open(data: &DataSpec, origin: Option<&Path>) -> Result<Case, JobError> {
    open_with(data, origin, Limits::default())
}

/// Opens the case of `plan` under the plan's memory budget ([`crate::job::memory_budget`]).
pub fn open_for(plan: &crate::plan::Plan) -> Result<Case, JobError> {
    let limits = Limits::default().with_memory_limit(crate::job::memory_budget(plan));
    open_with(&plan.data, plan.origin.as_deref(), limits)
}

/// [`open`] with the readers' limits and budget given.
pub fn open_with(data: &DataSpec, origin: Option<&Path>, limits: Limits) -> Result<Case, JobError> {
    let path = &data.path;
    if Format::of(path) == Format::Fds {
        let prefer = data.source.map(|s| match s {
            SourceChoice::Slice3d => SourceKind::FdsSlice3d,
            SourceChoice::Slice2d { .. } => SourceKind::FdsSlice2d,
            SourceChoice::Smoke3dDensity => SourceKind::FdsSmoke3dDensity,
            SourceChoice::Smoke3d => SourceKind::FdsSmoke3d,
            SourceChoice::Plot3d => SourceKind::FdsPlot3d,
        });
        let options = fds::FdsOptions {
            missing_mesh_as_clear: data.missing_mesh_as_clear,
            limits,
            prefer,
            slice_z_m: match data.source {
                Some(SourceChoice::Slice2d { z_m }) => z_m,
                _ => None,
            },
        };
        return Ok(fds::open(path, &options)?);
    }
    if data.source.is_some() {
        return Err(JobError::setting(
            origin,
            "data.source",
            "source kinds apply to FDS cases (.smv) only",
        ));
    }
    let names = &data.field_names;
    let options = FieldOptions {
        density: names.density.clone(),
        soot_mass_fraction: names.soot_mass_fraction.clone(),
        extinction: names.extinction.clone(),
        soot_density: names.soot_density.clone(),
        patch_classes: data.patch_classes.clone(),
        limits,
    };
    Ok(match Format::of(path) {
        Format::OpenFoam => sightline_input::openfoam::open(path, &options)?,
        Format::Cff => sightline_input::cff::open(path, &options)?,
        Format::Cgns => sightline_input::cgns::open(path, &options)?,
        Format::EnSight => sightline_input::ensight::open(path, &options)?,
        _ => sightline_input::vtk::open(path, &options)?,
    })
}

/// The domain the plan's lines of sight are traced in when the source brings its own (an FDS
/// 2-D slice: the one-cell slab of its layer), after checking the plan fits it: no camera view
/// (the source's message says which FDS lines would give one), and every map's and route's eye
/// height, every beam's ends and every target's centre inside the slab's height (bounds
/// included, 1 µm), named by its key.
/// `None`: the case's domain serves.
pub fn own_domain(plan: &crate::plan::Plan, reader: &dyn FrameReader) -> Result<Option<Domain>, JobError> {
    let Some(own) = reader.domain() else {
        return Ok(None);
    };
    // The height every line of sight must keep: the intersection of the slab's meshes' layers.
    let (lo, hi) = match own {
        Domain::Rectilinear(mm) => mm
            .meshes()
            .iter()
            .fold(([0.0, 0.0, f64::NEG_INFINITY], [0.0, 0.0, f64::INFINITY]), |r, g| {
                ([0.0, 0.0, r.0[2].max(g.min()[2])], [0.0, 0.0, r.1[2].min(g.max()[2])])
            }),
        other => other.bounds(),
    };
    let m = |x: f64| {
        let s = format!("{x:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    let layer = format!(
        "the 2-D slice '{}' holds the layer z = {}–{} m only",
        reader.info().label,
        m(lo[2]),
        m(hi[2])
    );
    let inside = |z: f64| z >= lo[2] - 1e-6 && z <= hi[2] + 1e-6;
    for (i, spec) in plan.maps.iter().enumerate() {
        if !inside(spec.z_m) {
            return Err(plan.bad(
                format!("{}.z_m", plan.map_key(i)),
                format!(
                    "eye height {} m: {layer}; its lines of sight would leave it",
                    m(spec.z_m)
                ),
            ));
        }
    }
    for (i, r) in plan.routes.iter().enumerate() {
        if !inside(r.z_m) {
            return Err(plan.bad(
                format!("{}.z_m", plan.route_key(i)),
                format!("eye height {} m: {layer}; its lines of sight would leave it", m(r.z_m)),
            ));
        }
    }
    for (i, b) in plan.beams.iter().enumerate() {
        if let Some(z) = [b.from[2], b.to[2]].into_iter().find(|&z| !inside(z)) {
            return Err(plan.bad(
                plan.beam_key(i),
                format!("an end at z = {} m: {layer}; the beam would leave it", m(z)),
            ));
        }
    }
    for (i, t) in plan.targets.iter().enumerate() {
        let c = sightline_analysis::maps::centre(&t.rect);
        if !inside(c[2]) {
            return Err(plan.bad(
                plan.target_key(i),
                format!(
                    "its centre is at z = {} m: {layer}, so lines of sight to it would leave it (place it inside the layer, or use 3-D data)",
                    m(c[2])
                ),
            ));
        }
    }
    match reader.no_camera_view() {
        Some(why) if !plan.cameras.is_empty() => return Err(plan.bad("camera", why)),
        _ => {}
    }
    Ok(Some(own.clone()))
}

/// The smoke source `data.quantity` names (its label or the label's suffix, case-insensitive),
/// else the first, best one. The error lists what exists.
pub fn select_source<'c>(
    data: &DataSpec,
    origin: Option<&Path>,
    case: &'c Case,
) -> Result<&'c dyn FrameReader, JobError> {
    if case.sources.is_empty() {
        // The reader's own account (FDS: which input lines would add smoke) when it gave one.
        let said = case.warnings.iter().find(|w| w.contains("no smoke source found"));
        return Err(InputError::Request {
            message: match said {
                Some(w) => w.clone(),
                None => format!(
                    "{}: no smoke data found (no soot density, extinction or density × mass fraction)",
                    data.path.display()
                ),
            },
        }
        .into());
    }
    let Some(q) = &data.quantity else {
        return Ok(case.sources[0].as_ref());
    };
    let want = q.to_ascii_uppercase();
    case.sources
        .iter()
        .find(|s| {
            let label = s.info().label.to_ascii_uppercase();
            label == want || label.ends_with(&want)
        })
        .map(|s| s.as_ref())
        .ok_or_else(|| {
            let available: Vec<String> = case.sources.iter().map(|s| format!("'{}'", s.info().label)).collect();
            JobError::setting(
                origin,
                "data.quantity",
                format!("no source holds '{q}'; available: {}", available.join(", ")),
            )
        })
}

/// What a case holds, for every format.
#[derive(Debug, Clone, Serialize)]
pub struct CaseReport {
    /// The path inspected.
    pub path: PathBuf,
    /// Format and version, e.g. `FDS 6.7.9`, `OpenFOAM`.
    pub format: String,
    /// Domain bounds, lower and upper corner (m).
    pub bounds_m: [[f64; 3]; 2],
    /// Cells in all.
    pub cells: usize,
    /// Rectilinear meshes (FDS, VTK image and rectilinear data).
    pub meshes: Vec<MeshReport>,
    /// The polyhedral mesh (OpenFOAM, unstructured VTK).
    pub polyhedral: Option<PolyReport>,
    /// Smoke sources, best first.
    pub sources: Vec<SourceReport>,
    /// Things to know.
    pub warnings: Vec<String>,
    /// FDS only: the detailed inspection of the `.smv`.
    pub fds: Option<fds::Inspection>,
    /// Fluent CFF and CGNS: zones and every field with its range.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub listing: Option<sightline_input::listing::Listing>,
}

/// One rectilinear mesh.
#[derive(Debug, Clone, Serialize)]
pub struct MeshReport {
    /// Name.
    pub name: String,
    /// Cells per axis.
    pub cells: [usize; 3],
    /// Lower corner (m).
    pub min: [f64; 3],
    /// Upper corner (m).
    pub max: [f64; 3],
    /// Unequal cell widths on some axis.
    pub stretched: bool,
}

/// A polyhedral mesh.
#[derive(Debug, Clone, Serialize)]
pub struct PolyReport {
    /// Cells.
    pub cells: usize,
    /// Faces.
    pub faces: usize,
    /// Points.
    pub points: usize,
    /// Boundary patches.
    pub patches: Vec<PatchReport>,
}

/// A boundary patch and what rays do there.
#[derive(Debug, Clone, Serialize)]
pub struct PatchReport {
    /// Name.
    pub name: String,
    /// Type as the input names it.
    #[serde(rename = "type")]
    pub kind: String,
    /// Faces.
    pub faces: u32,
    /// `wall`, `obstruction` or `opening`.
    pub class: &'static str,
}

/// A smoke source.
#[derive(Debug, Clone, Serialize)]
pub struct SourceReport {
    /// Label, e.g. `SOOT DENSITY`, `rho*Ysoot`.
    pub label: String,
    /// Units as the input states them.
    pub units: Option<String>,
    /// The quantity.
    pub quantity: Option<&'static str>,
    /// `cell` or `node`.
    pub location: Option<&'static str>,
    /// Where it comes from.
    pub kind: Option<&'static str>,
    /// Frame times (s).
    pub times_s: Vec<f64>,
}

/// Describes the case at `path`. FDS cases are inspected without reading every data file, so
/// a case with missing or damaged files can still be described.
pub fn inspect(path: &Path) -> Result<CaseReport, JobError> {
    if Format::of(path) == Format::Fds {
        let ins = fds::inspect(path, &fds::InspectOptions::default())?;
        return Ok(CaseReport {
            path: path.to_path_buf(),
            format: ins.format.clone(),
            bounds_m: [ins.domain_min, ins.domain_max],
            cells: ins.cells,
            meshes: ins
                .meshes
                .iter()
                .map(|m| MeshReport {
                    name: m.id.clone(),
                    cells: m.cells,
                    min: m.min,
                    max: m.max,
                    stretched: m.stretched,
                })
                .collect(),
            polyhedral: None,
            sources: ins
                .smoke_sources
                .iter()
                .map(|label| SourceReport {
                    label: label.clone(),
                    units: None,
                    quantity: None,
                    location: None,
                    kind: None,
                    times_s: Vec::new(),
                })
                .collect(),
            warnings: ins.messages.clone(),
            fds: Some(ins),
            listing: None,
        });
    }
    if Format::of(path) == Format::EnSight {
        let (case, listing) = sightline_input::ensight::inspect_case(path, &FieldOptions::default())?;
        return Ok(CaseReport {
            listing: Some(listing),
            ..CaseReport::of_case(path, &case)
        });
    }
    if matches!(Format::of(path), Format::Cff | Format::Cgns) {
        let (case, listing) = if Format::of(path) == Format::Cff {
            sightline_input::cff::inspect(path, &FieldOptions::default())?
        } else {
            sightline_input::cgns::inspect(path, &FieldOptions::default())?
        };
        return Ok(CaseReport {
            listing: Some(listing),
            ..CaseReport::of_case(path, &case)
        });
    }
    let data = DataSpec {
        path: path.to_path_buf(),
        quantity: None,
        source: None,
        missing_mesh_as_clear: false,
        patch_classes: Vec::new(),
        field_names: Default::default(),
    };
    let case = open(&data, None)?;
    Ok(CaseReport::of_case(path, &case))
}

impl CaseReport {
    /// The report of an opened case.
    pub fn of_case(path: &Path, case: &Case) -> CaseReport {
        let (lo, hi) = case.domain.bounds();
        let (meshes, polyhedral) = match &case.domain {
            Domain::Rectilinear(mm) => (
                mm.meshes()
                    .iter()
                    .map(|g| MeshReport {
                        name: g.name.clone(),
                        cells: g.cells(),
                        min: g.min(),
                        max: g.max(),
                        stretched: g.is_stretched(),
                    })
                    .collect(),
                None,
            ),
            Domain::Polyhedral(p) => (
                Vec::new(),
                Some(PolyReport {
                    cells: p.cell_count(),
                    faces: p.face_count(),
                    points: p.points().len(),
                    patches: p
                        .patches()
                        .iter()
                        .map(|pa| PatchReport {
                            name: pa.name.clone(),
                            kind: pa.kind.clone(),
                            faces: pa.count,
                            class: p.surfaces()[pa.surface as usize].class.name(),
                        })
                        .collect(),
                }),
            ),
        };
        CaseReport {
            path: path.to_path_buf(),
            format: case.format.clone(),
            bounds_m: [lo, hi],
            cells: case.domain.cell_count(),
            meshes,
            polyhedral,
            sources: case
                .sources
                .iter()
                .map(|s| {
                    let i = s.info();
                    SourceReport {
                        label: i.label.clone(),
                        units: Some(i.units.clone()),
                        quantity: Some(i.quantity.name()),
                        location: Some(i.location.name()),
                        kind: Some(i.kind.describe()),
                        times_s: i.times.clone(),
                    }
                })
                .collect(),
            warnings: case.warnings.clone(),
            fds: None,
            listing: None,
        }
    }

    /// Pretty-printed JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}

impl fmt::Display for CaseReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(ins) = &self.fds {
            return write!(f, "{ins}");
        }
        let [lo, hi] = self.bounds_m;
        writeln!(f, "{} case: {}", self.format, self.path.display())?;
        writeln!(
            f,
            "bounds: ({:.3}, {:.3}, {:.3}) .. ({:.3}, {:.3}, {:.3}) m",
            lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]
        )?;
        for g in &self.meshes {
            let c = g.cells;
            let stretched = if g.stretched { ", stretched" } else { "" };
            writeln!(f, "mesh '{}': {}x{}x{} cells{stretched}", g.name, c[0], c[1], c[2])?;
        }
        if let Some(p) = &self.polyhedral {
            writeln!(
                f,
                "polyhedral mesh: {} cells, {} faces, {} points",
                p.cells, p.faces, p.points
            )?;
            for pa in &p.patches {
                writeln!(
                    f,
                    "  patch '{}' ({}): {} faces, rays: {}",
                    pa.name, pa.kind, pa.faces, pa.class
                )?;
            }
        }
        for s in &self.sources {
            let span = match (s.times_s.first(), s.times_s.last()) {
                (Some(a), Some(b)) => format!("{} frames, {a} .. {b} s", s.times_s.len()),
                _ => "no frames".into(),
            };
            writeln!(
                f,
                "source '{}' [{}] ({}, {} data): {span}",
                s.label,
                s.units.as_deref().unwrap_or("?"),
                s.quantity.unwrap_or("?"),
                s.location.unwrap_or("?")
            )?;
        }
        if let Some(l) = &self.listing {
            write!(f, "{l}")?;
        }
        for w in &self.warnings {
            writeln!(f, "warning: {w}")?;
        }
        Ok(())
    }
}
