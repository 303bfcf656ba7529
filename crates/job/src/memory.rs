//! In-memory cases: a rectilinear grid and its smoke frames given as arrays, no file.
//!
//! For front-ends that hold a field themselves (the Python package's `sightline.Grid`, tests,
//! a solver coupled in memory): [`rectilinear_domain`] builds one rectilinear grid from its node
//! coordinates, optionally with solid cells, and [`case_on`] makes it a [`Case`] with one smoke
//! source whose frames are read from memory ([`MemoryReader`]). The result goes to
//! [`crate::Job::new`] like any opened case.
//!
//! Units: m, s, SI smoke quantities (kg/m³, kg/kg, 1/m). Sample order is the domain's global
//! order: cell (i, j, k) at `i + nx (j + ny k)`, node (i, j, k) at
//! `i + (nx+1) (j + (ny+1) k)`, i fastest. A frame with one value per cell is cell data, one
//! value per node is node data (integrated as the exact integral of its trilinear interpolant).
//! Solid cells stop rays as the obstruction surface `solid`; the domain's outer boundary is a
//! wall.
//!
//! ```
//! use sightline_job::memory::{case_on, rectilinear_domain};
//! use sightline_job::{Job, Plan};
//! use sightline_field::SmokeFrame;
//! use sightline_render::camera::{Aim, Camera, Viewport};
//! // A 10 × 2 × 2 m box of 10 × 1 × 1 cells holding α = 0.3 1/m everywhere.
//! let x: Vec<f64> = (0..=10).map(f64::from).collect();
//! let mesh = rectilinear_domain(x, vec![0.0, 2.0], vec![0.0, 2.0], None).unwrap();
//! let case = case_on(mesh, vec![0.0], vec![SmokeFrame::Extinction(vec![0.3; 10])]).unwrap();
//! // One ray from x = 1 m along +x to the wall at x = 10 m: τ = α·L = 0.3 × 9 = 2.7.
//! let camera = Camera::new(
//!     [1.0, 1.0, 1.0],
//!     Aim::Direction([1.0, 0.0, 0.0]),
//!     [0.0, 0.0, 1.0],
//!     Viewport::VerticalFov { degrees: 1e-3 },
//!     [1, 1],
//! )
//! .unwrap();
//! let job = Job::new(Plan::new("in memory", camera), case, None).unwrap();
//! let tau = job.frame(0).unwrap().optical_depth[0];
//! assert!((f64::from(tau) - 2.7).abs() < 1e-5);
//! ```
use crate::error::JobError;
use sightline_field::{Domain, Location, MultiMesh, RectGrid, SmokeFrame, Surface, SurfaceClass};
use sightline_input::{Case, FrameReader, InputError, SourceInfo, SourceKind};
use std::path::PathBuf;

/// How an in-memory case names itself in messages and reports.
pub const MEMORY_CASE: &str = "in-memory grid";

fn request(message: impl Into<String>) -> JobError {
    InputError::Request {
        message: format!("{MEMORY_CASE}: {}", message.into()),
    }
    .into()
}

/// One rectilinear grid with node coordinates `x_m`, `y_m`, `z_m` (m, strictly increasing, at
/// least two per axis). `solid`, one flag per cell in sample order, marks the cells that stop
/// rays (the obstruction surface `solid`).
pub fn rectilinear_domain(
    x_m: Vec<f64>,
    y_m: Vec<f64>,
    z_m: Vec<f64>,
    solid: Option<&[bool]>,
) -> Result<MultiMesh, JobError> {
    let mesh_error = |source| InputError::Mesh {
        path: PathBuf::from(MEMORY_CASE),
        source,
    };
    let mut grid = RectGrid::new("grid", x_m, y_m, z_m).map_err(mesh_error)?;
    let mut surfaces = Vec::new();
    if let Some(flags) = solid {
        if flags.len() != grid.cell_count() {
            let [nx, ny, nz] = grid.cells();
            return Err(request(format!(
                "solid has {} flags, the grid has {nx} × {ny} × {nz} = {} cells",
                flags.len(),
                grid.cell_count()
            )));
        }
        if flags.iter().any(|&f| f) {
            surfaces.push(Surface::new("solid", SurfaceClass::Obstruction));
            for (cell, _) in flags.iter().enumerate().filter(|(_, &f)| f) {
                grid.set_blocker(cell, 0);
            }
        }
    }
    Ok(MultiMesh::new(vec![grid], surfaces, Vec::new()).map_err(mesh_error)?)
}

/// A smoke source read from memory: frame `i` is the `i`-th array given.
#[derive(Debug)]
pub struct MemoryReader {
    info: SourceInfo,
    frames: Vec<SmokeFrame>,
}

impl FrameReader for MemoryReader {
    fn info(&self) -> &SourceInfo {
        &self.info
    }

    fn read(&self, index: usize) -> Result<SmokeFrame, InputError> {
        self.frames
            .get(index)
            .cloned()
            .ok_or_else(|| InputError::no_frame(&self.info.label, index, self.frames.len()))
    }
}

/// The case of `mesh` holding `frames` at `times_s` (s, finite, increasing), all of one
/// quantity and one value per cell (cell data) or per node (node data) each.
pub fn case_on(mesh: MultiMesh, times_s: Vec<f64>, frames: Vec<SmokeFrame>) -> Result<Case, JobError> {
    let Some(first) = frames.first() else {
        return Err(request("no frames given"));
    };
    if times_s.len() != frames.len() {
        return Err(request(format!("{} times for {} frames", times_s.len(), frames.len())));
    }
    if let Some(i) = times_s.iter().position(|t| !t.is_finite()) {
        return Err(request(format!("time {i} is {}; times must be finite", times_s[i])));
    }
    if let Some(i) = times_s.windows(2).position(|w| w[1] <= w[0]) {
        return Err(request(format!(
            "times must increase: time {} ({} s) follows {} s",
            i + 1,
            times_s[i + 1],
            times_s[i]
        )));
    }
    let quantity = first.quantity();
    let (cells, nodes) = (mesh.cell_count(), mesh.node_count());
    let location = match first.len() {
        n if n == cells => Location::Cell,
        n if n == nodes => Location::Node,
        n => {
            return Err(request(format!(
                "a frame has {n} values; the grid has {cells} cells and {nodes} nodes"
            )))
        }
    };
    let samples = if location == Location::Cell { cells } else { nodes };
    for (i, f) in frames.iter().enumerate() {
        if f.quantity() != quantity {
            return Err(request(format!(
                "frame {i} holds {}, frame 0 {}; one source holds one quantity",
                f.quantity().name(),
                quantity.name()
            )));
        }
        let lengths: Vec<usize> = match f {
            SmokeFrame::DensityAndMassFraction { density, mass_fraction } => vec![density.len(), mass_fraction.len()],
            other => vec![other.len()],
        };
        if let Some(&n) = lengths.iter().find(|&&n| n != samples) {
            return Err(request(format!(
                "frame {i} has {n} values, frame 0 has {samples} ({} data)",
                location.name()
            )));
        }
    }
    let units = match quantity {
        sightline_field::SmokeQuantity::Extinction => "1/m",
        sightline_field::SmokeQuantity::DensityAndMassFraction => "kg/m3, kg/kg",
        _ => "kg/m3",
    };
    let info = SourceInfo {
        label: quantity.name().to_uppercase(),
        units: units.into(),
        quantity,
        location,
        kind: SourceKind::Vtk,
        times: times_s,
        files: Vec::new(),
    };
    Ok(Case {
        domain: Domain::Rectilinear(mesh),
        sources: vec![Box::new(MemoryReader { info, frames })],
        warnings: Vec::new(),
        format: MEMORY_CASE.into(),
        solid_events: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(n: usize) -> Vec<f64> {
        (0..=n).map(|i| i as f64).collect()
    }

    #[test]
    fn solid_flags_become_blockers() {
        let flags = [false, true, false, false];
        let mesh = rectilinear_domain(axis(4), axis(1), axis(1), Some(&flags)).unwrap();
        let g = &mesh.meshes()[0];
        assert_eq!(g.blockers()[1], 0);
        assert_eq!(g.blockers()[0], sightline_field::GAS);
        assert_eq!(mesh.surfaces()[0].class, SurfaceClass::Obstruction);
    }

    #[test]
    fn bad_inputs_are_errors_that_say_what_is_wrong() {
        let err = rectilinear_domain(vec![0.0, 0.0], axis(1), axis(1), None).unwrap_err();
        assert!(err.to_string().starts_with(MEMORY_CASE), "{err}");
        let err = rectilinear_domain(axis(4), axis(1), axis(1), Some(&[true])).unwrap_err();
        assert!(err.to_string().contains("solid has 1 flags"), "{err}");
        let mesh = || rectilinear_domain(axis(2), axis(1), axis(1), None).unwrap();
        let e = |v: Vec<f32>| SmokeFrame::Extinction(v);
        let err = case_on(mesh(), vec![0.0], vec![e(vec![0.0; 3])]).unwrap_err();
        assert!(err.to_string().contains("2 cells and 12 nodes"), "{err}");
        let err = case_on(mesh(), vec![1.0, 1.0], vec![e(vec![0.0; 2]), e(vec![0.0; 2])]).unwrap_err();
        assert!(err.to_string().contains("times must increase"), "{err}");
        let err = case_on(mesh(), vec![0.0, 1.0], vec![e(vec![0.0; 2]), e(vec![0.0; 12])]).unwrap_err();
        assert!(err.to_string().contains("frame 1 has 12 values"), "{err}");
        assert!(case_on(mesh(), vec![], vec![]).is_err());
    }

    #[test]
    fn node_data_is_recognised_by_its_length() {
        let mesh = rectilinear_domain(axis(2), axis(1), axis(1), None).unwrap();
        let case = case_on(mesh, vec![0.0], vec![SmokeFrame::SootDensity(vec![1e-4; 12])]).unwrap();
        assert_eq!(case.sources[0].info().location, Location::Node);
        assert!(case.sources[0].read(1).is_err());
    }
}
