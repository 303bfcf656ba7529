//! # sightline-input — readers of fire-CFD output
//!
//! Turns what a CFD run left on disk into the field model of `sightline-field`: a [`Case`] holds
//! the [`Domain`] (meshes, solids, openings) and every smoke source found, each a
//! [`FrameReader`] that reads one time step at a time.
//!
//! Invariants: nothing here writes to disk; no reader allocates what a header claims before
//! checking it against the file's size and [`Limits`]; every error names the file and the place
//! (byte offset or line) and says what was expected. Values come out in SI units (kg/m³, 1/m),
//! in the domain's global sample order, time in s.
//!
//! Memory: every reader charges the run's [`Budget`] (in [`Limits`]) before it allocates what a
//! file asks for (meshes summed over all meshes, decompressed bytes, arrays, frame buffers), so
//! a case too large for the machine ends in [`InputError::Budget`] instead of an abort. The
//! domain stays charged for the run; a frame is charged while [`FrameReader::read`] decodes it
//! and released when it returns (a caller that keeps frames, or builds a ray table, charges
//! them itself on the same budget: `limits.budget.try_reserve(bytes)`). Frames are returned as
//! read; [`clamp_negative`] clamps the negative values a CFD solver leaves in densities and
//! mass fractions and counts them, for the caller's warning.
//!
//! Formats: FDS (`.smv` with 3-D slices, SMOKE3D, Plot3D) in [`fds`], OpenFOAM cases in
//! [`openfoam`], legacy and XML VTK in [`vtk`], EnSight Gold (`.case`/`.encas`) in [`ensight`].
//!
//! ```
//! use sightline_input::{openfoam, FieldOptions};
//! use std::path::Path;
//! // The shipped room fire: the paper's case study on a 1 m OpenFOAM mesh.
//! let case_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/room_fire/data");
//! let case = openfoam::open(&case_dir, &FieldOptions::default()).unwrap();
//! assert_eq!(case.domain.cell_count(), 8910);
//! let smoke = &case.sources[0];
//! assert_eq!(smoke.info().times.len(), 61);
//! let frame = smoke.read(36).unwrap(); // t = 180 s: ρ and Ysoot in every cell
//! assert_eq!(frame.len(), 8910);
//! ```
#![deny(missing_docs)]

pub mod budget;
pub mod cff;
pub mod cgns;
pub mod ensight;
mod error;
pub mod fds;
mod hdf5;
pub mod listing;
pub mod openfoam;
pub mod vtk;

pub use budget::{Budget, BudgetExceeded, Reservation};
pub use error::{InputError, Limits, Place};
use sightline_field::{Domain, Location, SmokeFrame, SmokeQuantity};
use std::path::PathBuf;

/// Which fields to read from a cell-data case (OpenFOAM, VTK) and what its patches do.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldOptions {
    /// Gas density field (kg/m³), default `rho`.
    pub density: String,
    /// Soot mass fraction field (kg/kg), default `Ysoot`.
    pub soot_mass_fraction: String,
    /// A field holding the extinction coefficient (1/m), if the user has one.
    pub extinction: Option<String>,
    /// A field holding the soot mass concentration (kg/m³), if the user has one.
    pub soot_density: Option<String>,
    /// Scene overrides of the patch classes, by patch name.
    pub patch_classes: Vec<(String, sightline_field::SurfaceClass)>,
    /// Limits on what headers may claim.
    pub limits: Limits,
}

/// One smoke source a cell-data reader should look for.
#[derive(Debug, Clone, PartialEq)]
pub struct WantedSource {
    /// What it holds.
    pub quantity: SmokeQuantity,
    /// The field names it needs, in the order of [`SmokeFrame`]'s arrays.
    pub fields: Vec<String>,
    /// True when the user asked for it: missing fields are then an error, not a skip.
    pub required: bool,
}

impl WantedSource {
    /// Label of the source: the field name, or `density*mass_fraction`.
    pub fn label(&self) -> String {
        self.fields.join("*")
    }

    /// Units of its arrays, SI.
    pub fn units(&self) -> &'static str {
        match self.quantity {
            SmokeQuantity::Extinction => "1/m",
            SmokeQuantity::DensityAndMassFraction => "kg/m3, kg/kg",
            SmokeQuantity::SootDensity | SmokeQuantity::FuelConcentration => "kg/m3",
        }
    }
}

impl FieldOptions {
    /// The sources to look for, best first: an extinction field, a soot density field (each
    /// only if named), then density × soot mass fraction (Eq. 7), required when its names were
    /// changed from the defaults or nothing else was asked for.
    pub fn wanted(&self) -> Vec<WantedSource> {
        let defaults = FieldOptions::default();
        let mut wanted = Vec::new();
        if let Some(e) = &self.extinction {
            wanted.push(WantedSource {
                quantity: SmokeQuantity::Extinction,
                fields: vec![e.clone()],
                required: true,
            });
        }
        if let Some(s) = &self.soot_density {
            wanted.push(WantedSource {
                quantity: SmokeQuantity::SootDensity,
                fields: vec![s.clone()],
                required: true,
            });
        }
        let named = self.density != defaults.density || self.soot_mass_fraction != defaults.soot_mass_fraction;
        let required = named || wanted.is_empty();
        wanted.push(WantedSource {
            quantity: SmokeQuantity::DensityAndMassFraction,
            fields: vec![self.density.clone(), self.soot_mass_fraction.clone()],
            required,
        });
        wanted
    }
}

/// A frame of a cell-data quantity from its arrays read in the order of
/// [`WantedSource::fields`]; `None` for a quantity these readers do not produce.
pub fn frame_from_arrays(quantity: SmokeQuantity, mut arrays: Vec<Vec<f32>>) -> Option<SmokeFrame> {
    let first = if arrays.is_empty() {
        return None;
    } else {
        arrays.remove(0)
    };
    match quantity {
        SmokeQuantity::Extinction => Some(SmokeFrame::Extinction(first)),
        SmokeQuantity::SootDensity => Some(SmokeFrame::SootDensity(first)),
        SmokeQuantity::DensityAndMassFraction => {
            let mass_fraction = if arrays.is_empty() {
                return None;
            } else {
                arrays.remove(0)
            };
            Some(SmokeFrame::DensityAndMassFraction {
                density: first,
                mass_fraction,
            })
        }
        SmokeQuantity::FuelConcentration => None,
    }
}

impl Default for FieldOptions {
    fn default() -> Self {
        FieldOptions {
            density: "rho".into(),
            soot_mass_fraction: "Ysoot".into(),
            extinction: None,
            soot_density: None,
            patch_classes: Vec::new(),
            limits: Limits::default(),
        }
    }
}

/// Sets every negative value of `frame` to 0 and returns how many there were.
///
/// CFD solvers leave small negative densities, mass fractions and soot concentrations
/// (undershoots of their advection schemes), and a negative extinction coefficient would make
/// a transmittance above 1. They are clamped, not rejected; the caller reports the count (per
/// frame, or summed over the run). Both arrays of a density × mass-fraction frame are clamped.
/// `-0.0` and NaN are left alone (readers reject non-finite values).
///
/// ```
/// use sightline_field::SmokeFrame;
/// let mut f = SmokeFrame::SootDensity(vec![1e-3, -2e-6, 0.0, -1e-9]);
/// assert_eq!(sightline_input::clamp_negative(&mut f), 2);
/// assert_eq!(f, SmokeFrame::SootDensity(vec![1e-3, 0.0, 0.0, 0.0]));
/// ```
pub fn clamp_negative(frame: &mut SmokeFrame) -> usize {
    fn clamp(v: &mut [f32]) -> usize {
        let mut n = 0;
        for x in v.iter_mut() {
            if *x < 0.0 {
                *x = 0.0;
                n += 1;
            }
        }
        n
    }
    match frame {
        SmokeFrame::SootDensity(v) | SmokeFrame::FuelConcentration(v) | SmokeFrame::Extinction(v) => clamp(v),
        SmokeFrame::DensityAndMassFraction { density, mass_fraction } => clamp(density) + clamp(mass_fraction),
    }
}

/// What kind of data a smoke source is read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum SourceKind {
    /// FDS 3-D slice file (`.sf`, SLCF/SLCC with a volume).
    FdsSlice3d,
    /// FDS horizontal 2-D slice files (`.sf`, SLCF/SLCC `PBZ`): lines of sight in its layer only.
    FdsSlice2d,
    /// FDS SMOKE3D density bytes (`.s3dd`), linear in density.
    FdsSmoke3dDensity,
    /// FDS SMOKE3D opacity bytes (`.s3d`), quantised.
    FdsSmoke3d,
    /// FDS Plot3D (`.q`), static node data.
    FdsPlot3d,
    /// OpenFOAM time directories.
    OpenFoam,
    /// VTK files (one or a series).
    Vtk,
    /// Fluent Common Fluid Format data (`.dat.h5`).
    FluentCff,
    /// CGNS/HDF5 flow solutions.
    Cgns,
    /// EnSight Gold variable files.
    EnSight,
}

impl SourceKind {
    /// A short description for messages, e.g. `FDS 3-D slice (.sf)`.
    pub fn describe(self) -> &'static str {
        match self {
            SourceKind::FdsSlice3d => "FDS 3-D slice (.sf)",
            SourceKind::FdsSlice2d => "FDS horizontal 2-D slice (.sf)",
            SourceKind::FdsSmoke3dDensity => "FDS SMOKE3D density (.s3dd)",
            SourceKind::FdsSmoke3d => "FDS SMOKE3D opacity bytes (.s3d)",
            SourceKind::FdsPlot3d => "FDS Plot3D (.q)",
            SourceKind::OpenFoam => "OpenFOAM fields",
            SourceKind::Vtk => "VTK arrays",
            SourceKind::EnSight => "EnSight Gold variables",
            SourceKind::FluentCff => "Fluent CFF cell data (.dat.h5)",
            SourceKind::Cgns => "CGNS flow solution",
        }
    }
}

impl SourceKind {
    /// The value of the scene file's `[data] source` key that forces this kind (`slice3d`,
    /// `slice2d`, `smoke3d-density`, `smoke3d`, `plot3d`); `None` for kinds the key cannot
    /// name. Messages use these words, never the enum's names.
    pub fn scene_name(self) -> Option<&'static str> {
        match self {
            SourceKind::FdsSlice3d => Some("slice3d"),
            SourceKind::FdsSlice2d => Some("slice2d"),
            SourceKind::FdsSmoke3dDensity => Some("smoke3d-density"),
            SourceKind::FdsSmoke3d => Some("smoke3d"),
            SourceKind::FdsPlot3d => Some("plot3d"),
            _ => None,
        }
    }
}

/// Description of one smoke source: what it holds and when.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SourceInfo {
    /// Human label, e.g. `SOOT DENSITY` or `rho*Ysoot`.
    pub label: String,
    /// Units as the input states them (before conversion to SI).
    pub units: String,
    /// The physical quantity the frames hold.
    pub quantity: SmokeQuantity,
    /// Cells or nodes.
    pub location: Location,
    /// Where it comes from.
    pub kind: SourceKind,
    /// Frame times (s), increasing.
    pub times: Vec<f64>,
    /// Files it reads (for messages and summaries).
    pub files: Vec<PathBuf>,
}

/// Reads the frames of one smoke source, one at a time and in any order.
///
/// Implementations hold no frame data between calls, so memory stays bounded by the frames in
/// flight. They are `Sync` so that several frames can be read in parallel.
pub trait FrameReader: Send + Sync {
    /// What this source holds.
    fn info(&self) -> &SourceInfo;
    /// Reads frame `index` (`0..info().times.len()`), in SI units, in global sample order.
    fn read(&self, index: usize) -> Result<SmokeFrame, InputError>;
    /// The source's own domain when it is not the case's: an FDS 2-D slice is a slab one cell
    /// thick (the slice's cell layer, with the case's solids in it), and its frames are in that
    /// slab's sample order. Lines of sight are traced in it. `None`: the case's domain.
    fn domain(&self) -> Option<&Domain> {
        None
    }
    /// Why this source cannot give a camera view, with what to add to the FDS input instead;
    /// `None` when it can.
    fn no_camera_view(&self) -> Option<&str> {
        None
    }
}

/// An obstruction that appears or disappears during the run (FDS `SHOW_OBST` / `HIDE_OBST`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidEvent {
    /// From this time on (s)…
    pub time_s: f64,
    /// …the solid with this surface index…
    pub surface: u32,
    /// …is present (`true`) or removed (`false`).
    pub present: bool,
}

/// Everything a reader found in a case.
pub struct Case {
    /// The meshes, solids and openings.
    pub domain: Domain,
    /// Smoke sources, best first (the order sightline picks from when the user names none).
    pub sources: Vec<Box<dyn FrameReader>>,
    /// Things the user should know (a mesh treated as smoke-free, a source skipped, …).
    pub warnings: Vec<String>,
    /// Format and version, e.g. `FDS 6.7.9` or `OpenFOAM`.
    pub format: String,
    /// Solids that appear or disappear during the run, in time order (empty for most cases).
    pub solid_events: Vec<SolidEvent>,
}

impl Case {
    /// The surfaces of solids removed at time `t` (s): every event up to `t` applied in order,
    /// starting from all solids present. Sorted, for use as a key.
    pub fn removed_solids_at(&self, t: f64) -> Vec<u32> {
        let mut removed = std::collections::BTreeSet::new();
        for e in self.solid_events.iter().filter(|e| e.time_s <= t) {
            if e.present {
                removed.remove(&e.surface);
            } else {
                removed.insert(e.surface);
            }
        }
        removed.into_iter().collect()
    }
}

impl std::fmt::Debug for Case {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Case")
            .field("format", &self.format)
            .field("cells", &self.domain.cell_count())
            .field(
                "sources",
                &self.sources.iter().map(|s| s.info().label.clone()).collect::<Vec<_>>(),
            )
            .field("warnings", &self.warnings)
            .finish()
    }
}
