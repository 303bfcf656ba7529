//! Cases: `sightline.open` (a case on disk, any format, through `sightline_job::open`) and
//! `sightline.Grid` (a rectilinear grid and numpy fields, through `sightline_job::memory`).
//!
//! A `Case` keeps the opened case once; each view gets a `sightline_input::Case` whose readers
//! are the shared ones (frames are read on demand, as the job always does), so opening is paid
//! once however many views are made. A view whose optics name other fields of an OpenFOAM or
//! VTK case reopens it with those names, as a scene file's `[optics]` would.
use crate::errors::{detached, py_err, setting, text};
use crate::settings::{Camera, FloorMap, Optics, Target};
use crate::view::{FloorMapView, View, ViewSettings};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArrayLike1, PyArrayLike3, PyArrayLikeDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sightline_field::{Domain, MultiMesh, SmokeFrame};
use sightline_input::{FrameReader, InputError, SolidEvent, SourceInfo};
use sightline_job::memory::{case_on, rectilinear_domain, MEMORY_CASE};
use sightline_job::{CaseReport, DataSpec, FieldNames, Format, JobError, SourceChoice};
use std::path::PathBuf;
use std::sync::Arc;

/// An opened case, shared by its views.
pub struct Shared {
    /// What was opened, with which options.
    pub data: DataSpec,
    domain: Domain,
    sources: Vec<Arc<dyn FrameReader>>,
    warnings: Vec<String>,
    format: String,
    solid_events: Vec<SolidEvent>,
    /// Opened from an OpenFOAM or VTK path: the field names decide what the readers find.
    reopenable: bool,
    /// What `inspect` says of it.
    report: CaseReport,
    /// Frame times of the source a view takes by default (s).
    times: Vec<f64>,
}

/// A reader of a shared case.
struct SharedReader(Arc<dyn FrameReader>);

impl FrameReader for SharedReader {
    fn info(&self) -> &SourceInfo {
        self.0.info()
    }
    fn read(&self, index: usize) -> Result<SmokeFrame, InputError> {
        self.0.read(index)
    }
}

impl Shared {
    /// Keeps `case`; its source must exist (the same check, and message, as a job's).
    fn new(data: DataSpec, case: sightline_input::Case, reopenable: bool) -> Result<Shared, JobError> {
        let times = sightline_job::select_source(&data, None, &case)?.info().times.clone();
        let report = CaseReport::of_case(&data.path, &case);
        Ok(Shared {
            times,
            report,
            data,
            domain: case.domain,
            sources: case.sources.into_iter().map(Arc::from).collect(),
            warnings: case.warnings,
            format: case.format,
            solid_events: case.solid_events,
            reopenable,
        })
    }

    /// Opens `data` (GIL released by the caller).
    fn open(data: DataSpec) -> Result<Shared, JobError> {
        let case = sightline_job::open(&data, None)?;
        let reopenable = Format::of(&data.path) != Format::Fds;
        Shared::new(data, case, reopenable)
    }

    /// A case for a job: the domain and the shared readers.
    pub fn case(&self) -> sightline_input::Case {
        sightline_input::Case {
            domain: self.domain.clone(),
            sources: self
                .sources
                .iter()
                .map(|s| Box::new(SharedReader(s.clone())) as Box<dyn FrameReader>)
                .collect(),
            warnings: self.warnings.clone(),
            format: self.format.clone(),
            solid_events: self.solid_events.clone(),
        }
    }

    /// This case, or the case reopened with other field names when they matter.
    pub fn with_field_names(self: &Arc<Self>, names: &FieldNames) -> Result<Arc<Shared>, JobError> {
        if !self.reopenable || *names == self.data.field_names {
            return Ok(self.clone());
        }
        let mut data = self.data.clone();
        data.field_names = names.clone();
        Shared::open(data).map(Arc::new)
    }
}

fn data_spec(path: PathBuf) -> DataSpec {
    DataSpec {
        path,
        quantity: None,
        source: None,
        missing_mesh_as_clear: false,
        patch_classes: Vec::new(),
        field_names: FieldNames::default(),
    }
}

fn json<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let s = serde_json::to_string(value).map_err(|e| py_err(&e))?;
    py.import("json")?.call_method1("loads", (s,))
}

/// Opens a case: an FDS ``.smv``, an OpenFOAM case folder (or ``.foam`` file), or a VTK file
/// or series (``.vtk``, ``.vtu``, ``.pvd``, ``.vtk.series``, …).
///
/// Keywords are the scene file's ``[data]`` keys: ``quantity`` (a source label or its suffix,
/// case-insensitive; default the best source), ``source`` (FDS: ``"slice3d"``, ``"slice2d"``,
/// ``"smoke3d-density"``, ``"smoke3d"``, ``"plot3d"``), ``patches`` (OpenFOAM/VTK: ``{"doors":
/// "opening"}``), ``missing_mesh_as_clear`` (FDS), and the field names of ``[optics]``
/// (``density``, ``soot_mass_fraction``, ``extinction``, ``soot_density``). The mesh is read
/// now (GIL released); frames are read when a view needs them.
///
/// Raises ``SightlineError`` with the message the ``sightline`` command prints.
#[pyfunction]
#[pyo3(signature = (path, *, quantity=None, source=None, patches=None, missing_mesh_as_clear=false,
    density=None, soot_mass_fraction=None, extinction=None, soot_density=None))]
#[allow(clippy::too_many_arguments)]
pub fn open(
    py: Python<'_>,
    path: PathBuf,
    quantity: Option<String>,
    source: Option<&str>,
    patches: Option<std::collections::BTreeMap<String, String>>,
    missing_mesh_as_clear: bool,
    density: Option<String>,
    soot_mass_fraction: Option<String>,
    extinction: Option<String>,
    soot_density: Option<String>,
) -> PyResult<Case> {
    // The same conversion, checks and key names as the scene file's `[data]`.
    let mut data = data_spec(path);
    data.quantity = quantity;
    data.missing_mesh_as_clear = missing_mesh_as_clear;
    data.source = match source {
        None => None,
        Some("slice3d") => Some(SourceChoice::Slice3d),
        Some("smoke3d-density") => Some(SourceChoice::Smoke3dDensity),
        Some("smoke3d") => Some(SourceChoice::Smoke3d),
        Some("plot3d") => Some(SourceChoice::Plot3d),
        Some("slice2d") => Some(SourceChoice::Slice2d { z_m: None }),
        Some(other) => {
            return Err(setting(
                "data.source",
                format!("unknown source '{other}'; use slice3d, slice2d, smoke3d-density, smoke3d or plot3d"),
            ))
        }
    };
    for (name, class) in patches.unwrap_or_default() {
        let c = match class.as_str() {
            "wall" => sightline_field::SurfaceClass::Wall,
            "opening" => sightline_field::SurfaceClass::Opening,
            "obstruction" => sightline_field::SurfaceClass::Obstruction,
            other => {
                return Err(setting(
                    &format!("data.patches.{name}"),
                    format!("unknown class '{other}'; use wall or opening"),
                ))
            }
        };
        data.patch_classes.push((name, c));
    }
    let defaults = FieldNames::default();
    data.field_names = FieldNames {
        density: density.unwrap_or(defaults.density),
        soot_mass_fraction: soot_mass_fraction.unwrap_or(defaults.soot_mass_fraction),
        extinction,
        soot_density,
    };
    let shared = detached(py, move || Shared::open(data).map_err(text))?;
    Ok(Case {
        shared: Arc::new(shared),
    })
}

/// Describes a case as ``sightline inspect --json`` does, as a dict. FDS cases are described
/// from the ``.smv`` alone, so a case with missing or damaged data files can still be inspected.
#[pyfunction]
pub fn inspect<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let report = detached(py, move || sightline_job::inspect(&path).map_err(text))?;
    json(py, &report)
}

/// A case: its domain (meshes, solids, openings) and smoke sources. Made by
/// :func:`sightline.open` or :meth:`Grid.case`; :meth:`view` casts rays through it.
#[pyclass(module = "sightline", frozen)]
pub struct Case {
    pub shared: Arc<Shared>,
}

#[pymethods]
impl Case {
    /// The path opened (``"in-memory grid"`` for a :class:`Grid`'s case).
    #[getter]
    fn path(&self) -> String {
        self.shared.data.path.display().to_string()
    }

    /// Format and version, e.g. ``"OpenFOAM"``, ``"FDS 6.7.9"``.
    #[getter]
    fn format(&self) -> String {
        self.shared.format.clone()
    }

    /// Frame times (s) of the smoke source a view uses by default, as a float64 array.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.shared.times.clone().into_pyarray(py)
    }

    /// The domain's lower and upper corners (m): ``((x0, y0, z0), (x1, y1, z1))``.
    #[getter]
    fn bounds(&self) -> ((f64, f64, f64), (f64, f64, f64)) {
        let (lo, hi) = self.shared.domain.bounds();
        ((lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2]))
    }

    /// Cells in all.
    #[getter]
    fn cells(&self) -> usize {
        self.shared.domain.cell_count()
    }

    /// The rectilinear meshes, as ``sightline inspect --json`` lists them: dicts with ``name``,
    /// ``cells`` ``[nx, ny, nz]``, ``min``, ``max`` (m) and ``stretched`` (empty for a polyhedral
    /// mesh; see :attr:`polyhedral`).
    #[getter]
    fn meshes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json(py, &self.shared.report.meshes)
    }

    /// The polyhedral mesh (cells, faces, points, patches with what rays do there), or ``None``.
    #[getter]
    fn polyhedral<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json(py, &self.shared.report.polyhedral)
    }

    /// The smoke sources, best first: dicts with ``label``, ``units``, ``quantity``,
    /// ``location`` (``cell`` or ``node``), ``kind`` and ``times_s``.
    #[getter]
    fn quantities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json(py, &self.shared.report.sources)
    }

    /// The surfaces rays can stop at: dicts with ``name`` and ``class`` (``wall``,
    /// ``obstruction``, ``opening``).
    #[getter]
    fn surfaces<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.shared
            .domain
            .surfaces()
            .iter()
            .map(|s| {
                let d = PyDict::new(py);
                d.set_item("name", &s.name)?;
                d.set_item("class", s.class.name())?;
                Ok(d)
            })
            .collect()
    }

    /// Things to know about the case (a mesh read as smoke-free, SMOKE3D quantisation, …).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.shared.warnings.clone()
    }

    /// The whole description, as ``sightline inspect --json`` gives it for an opened case.
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json(py, &self.shared.report)
    }

    /// A view of the case from ``camera``: builds the ray table once (GIL released) and gives
    /// each frame's optical depth, opacity, statistics, visibility distance, targets and maps.
    ///
    /// ``optics`` (default FDS's 8.7 m²/g), ``quantity`` (a source other than the case's),
    /// ``method`` (``"exact"`` or ``"fixed-step"``, the paper's, with ``step_m``),
    /// ``targets`` (:class:`Target`), ``maps`` (:class:`FloorMap`), ``obscured_threshold``
    /// (opacity at which a pixel counts as obscured), ``visibility_factor`` (C of the
    /// line-of-sight visibility distance), and the frames: ``start_s``, ``end_s``, ``stride``
    /// (default every frame), or ``times_s`` (the nearest frame to each, or with
    /// ``interpolate=True`` the linear blend of the two around it).
    ///
    /// Raises ``SightlineError`` for a camera the case cannot have (an eye outside the domain
    /// or inside a solid), naming the key as the command does.
    #[pyo3(signature = (camera, optics=None, *, quantity=None, method="exact", step_m=None, targets=Vec::new(),
        maps=Vec::new(), obscured_threshold=0.5, visibility_factor=3.0, start_s=None, end_s=None, stride=None,
        times_s=None, interpolate=false))]
    #[pyo3(
        text_signature = "($self, camera, optics=None, *, quantity=None, method='exact', step_m=None, targets=(), \
        maps=(), obscured_threshold=0.5, visibility_factor=3.0, start_s=None, end_s=None, stride=None, times_s=None, \
        interpolate=False)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn view(
        &self,
        py: Python<'_>,
        camera: Camera,
        optics: Option<Optics>,
        quantity: Option<String>,
        method: &str,
        step_m: Option<f64>,
        targets: Vec<Target>,
        maps: Vec<FloorMap>,
        obscured_threshold: f64,
        visibility_factor: f64,
        start_s: Option<f64>,
        end_s: Option<f64>,
        stride: Option<usize>,
        times_s: Option<Vec<f64>>,
        interpolate: bool,
    ) -> PyResult<View> {
        let settings = ViewSettings {
            camera: camera.camera,
            optics: optics.unwrap_or_else(Optics::default_optics),
            quantity,
            method: crate::settings::method(method, step_m)?,
            targets: targets.into_iter().map(|t| t.spec).collect(),
            maps: maps.into_iter().map(|m| m.spec).collect(),
            obscured_threshold,
            visibility_factor,
            frames: crate::settings::frames(start_s, end_s, stride, times_s, interpolate)?,
        };
        View::build(py, &self.shared, settings)
    }

    /// A floor map: observers on a horizontal grid at height ``z_m`` (m), ``spacing_m`` apart
    /// over ``min_xy``..``max_xy`` (default the domain), each looking at ``target``'s centre.
    /// The lines of sight are cast once (GIL released); the returned :class:`FloorMapView`
    /// gives τ per point and frame with the points' x/y coordinates.
    ///
    /// ``optics``, ``quantity``, ``method``, ``step_m`` and the frames are as for :meth:`view`.
    #[pyo3(signature = (target, *, z_m, spacing_m=0.5, min_xy=None, max_xy=None, optics=None, quantity=None,
        method="exact", step_m=None, start_s=None, end_s=None, stride=None, times_s=None, interpolate=false))]
    #[allow(clippy::too_many_arguments)]
    fn floor_map(
        &self,
        py: Python<'_>,
        target: Target,
        z_m: f64,
        spacing_m: f64,
        min_xy: Option<(f64, f64)>,
        max_xy: Option<(f64, f64)>,
        optics: Option<Optics>,
        quantity: Option<String>,
        method: &str,
        step_m: Option<f64>,
        start_s: Option<f64>,
        end_s: Option<f64>,
        stride: Option<usize>,
        times_s: Option<Vec<f64>>,
        interpolate: bool,
    ) -> PyResult<FloorMapView> {
        let spec = sightline_job::MapSpec {
            name: target.spec.rect.name.clone(),
            targets: vec![target.spec.rect.name.clone()],
            z_m,
            spacing_m,
            min_xy: min_xy.map(|p| [p.0, p.1]),
            max_xy: max_xy.map(|p| [p.0, p.1]),
        };
        let settings = ViewSettings {
            // Replaced by a one-pixel camera next to the target (a job needs one).
            camera: sightline_render::camera::Camera::new(
                [0.0; 3],
                sightline_render::camera::Aim::Direction([1.0, 0.0, 0.0]),
                [0.0, 0.0, 1.0],
                sightline_render::camera::Viewport::VerticalFov { degrees: 1.0 },
                [1, 1],
            )
            .map_err(|e| py_err(&e))?,
            optics: optics.unwrap_or_else(Optics::default_optics),
            quantity,
            method: crate::settings::method(method, step_m)?,
            targets: vec![target.spec],
            maps: vec![spec],
            obscured_threshold: 0.5,
            visibility_factor: 3.0,
            frames: crate::settings::frames(start_s, end_s, stride, times_s, interpolate)?,
        };
        FloorMapView::build(py, &self.shared, settings)
    }

    fn __repr__(&self) -> String {
        let labels: Vec<String> = self.shared.sources.iter().map(|s| s.info().label.clone()).collect();
        format!(
            "<sightline.Case {} ({}, {} cells, sources: {})>",
            self.path(),
            self.shared.format,
            self.shared.domain.cell_count(),
            labels.join(", ")
        )
    }
}

/// A rectilinear grid for fields held in numpy, ray-cast with no file.
///
/// ``x_edges``, ``y_edges``, ``z_edges``: node coordinates (m), strictly increasing (stretched
/// grids are fine). ``solid``: optional boolean array of shape ``(nx, ny, nz)``; ``True`` cells
/// stop rays (an obstruction). The domain's outer boundary is a wall. Arrays are indexed
/// ``[i, j, k]`` with i along x. :meth:`case` puts a field on the grid.
#[pyclass(module = "sightline", frozen)]
pub struct Grid {
    mesh: MultiMesh,
    edges: [Vec<f64>; 3],
}

impl Grid {
    fn cells(&self) -> [usize; 3] {
        [
            self.edges[0].len() - 1,
            self.edges[1].len() - 1,
            self.edges[2].len() - 1,
        ]
    }
}

/// The values of a 3-D array of shape `shape`, in sample order (i fastest).
fn fortran_order(a: &numpy::ndarray::ArrayViewD<'_, f32>) -> Vec<f32> {
    // `a` is [i, j, k]: its transpose iterates k slowest, i fastest in logical order.
    a.t().iter().copied().collect()
}

#[pymethods]
impl Grid {
    #[new]
    #[pyo3(signature = (x_edges, y_edges, z_edges, solid=None))]
    fn new(
        x_edges: PyArrayLike1<'_, f64, AllowTypeChange>,
        y_edges: PyArrayLike1<'_, f64, AllowTypeChange>,
        z_edges: PyArrayLike1<'_, f64, AllowTypeChange>,
        solid: Option<PyArrayLike3<'_, bool, AllowTypeChange>>,
    ) -> PyResult<Self> {
        let edges = [
            x_edges.as_array().to_vec(),
            y_edges.as_array().to_vec(),
            z_edges.as_array().to_vec(),
        ];
        let flags = match &solid {
            None => None,
            Some(s) => {
                let a = s.as_array();
                let want: Vec<usize> = edges.iter().map(|e| e.len().saturating_sub(1)).collect();
                if a.shape() != want.as_slice() {
                    return Err(py_err(&InputError::Request {
                        message: format!(
                            "{MEMORY_CASE}: solid has shape {:?}, the grid has {want:?} cells",
                            a.shape()
                        ),
                    }));
                }
                Some(a.t().iter().copied().collect::<Vec<bool>>())
            }
        };
        let mesh = rectilinear_domain(edges[0].clone(), edges[1].clone(), edges[2].clone(), flags.as_deref())
            .map_err(|e| py_err(&e))?;
        Ok(Grid { mesh, edges })
    }

    /// Cells per axis ``(nx, ny, nz)``: the shape of a cell field (a node field is one more
    /// per axis).
    #[getter]
    fn shape(&self) -> (usize, usize, usize) {
        let [nx, ny, nz] = self.cells();
        (nx, ny, nz)
    }

    /// Node coordinates along x (m).
    #[getter]
    fn x_edges<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.edges[0].clone())
    }

    /// Node coordinates along y (m).
    #[getter]
    fn y_edges<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.edges[1].clone())
    }

    /// Node coordinates along z (m).
    #[getter]
    fn z_edges<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.edges[2].clone())
    }

    /// The lower and upper corners (m).
    #[getter]
    fn bounds(&self) -> ((f64, f64, f64), (f64, f64, f64)) {
        let (lo, hi) = self.mesh.bounds();
        ((lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2]))
    }

    /// A case holding a smoke field on this grid: exactly one of ``extinction`` (α, 1/m),
    /// ``soot_density`` (kg/m³; α = α_m·m_s, Eq. 3) or ``density`` (kg/m³) with
    /// ``soot_mass_fraction`` (kg/kg; α = α_m·ρ·Y_s, Eq. 7).
    ///
    /// Each array has shape ``(nx, ny, nz)`` (cell data) or ``(nx+1, ny+1, nz+1)`` (node data,
    /// integrated as its trilinear interpolant), or one more leading axis of frames with
    /// ``times`` (s, increasing) giving their times; a single frame is at t = 0 s.
    #[pyo3(signature = (*, extinction=None, soot_density=None, density=None, soot_mass_fraction=None, times=None))]
    fn case(
        &self,
        py: Python<'_>,
        extinction: Option<PyArrayLikeDyn<'_, f32, AllowTypeChange>>,
        soot_density: Option<PyArrayLikeDyn<'_, f32, AllowTypeChange>>,
        density: Option<PyArrayLikeDyn<'_, f32, AllowTypeChange>>,
        soot_mass_fraction: Option<PyArrayLikeDyn<'_, f32, AllowTypeChange>>,
        times: Option<PyArrayLike1<'_, f64, AllowTypeChange>>,
    ) -> PyResult<Case> {
        let request = |m: String| {
            py_err(&InputError::Request {
                message: format!("{MEMORY_CASE}: {m}"),
            })
        };
        let [nx, ny, nz] = self.cells();
        let cell_shape = [nx, ny, nz];
        let node_shape = [nx + 1, ny + 1, nz + 1];
        // Split an array into its frames, each in sample order.
        let frames_of = |name: &str, a: &PyArrayLikeDyn<'_, f32, AllowTypeChange>| -> PyResult<Vec<Vec<f32>>> {
            let v = a.as_array();
            let shape = v.shape();
            let fits = |s: &[usize]| s == cell_shape || s == node_shape;
            match shape.len() {
                3 if fits(shape) => Ok(vec![fortran_order(&v)]),
                4 if fits(&shape[1..]) => Ok(v.outer_iter().map(|f| fortran_order(&f)).collect()),
                _ => Err(request(format!(
                    "{name} has shape {shape:?}; give (nx, ny, nz) = {cell_shape:?} for cell data or {node_shape:?} \
                     for node data, optionally with a leading axis of frames"
                ))),
            }
        };
        let frames: Vec<SmokeFrame> = match (&extinction, &soot_density, &density, &soot_mass_fraction) {
            (Some(a), None, None, None) => frames_of("extinction", a)?
                .into_iter()
                .map(SmokeFrame::Extinction)
                .collect(),
            (None, Some(a), None, None) => frames_of("soot_density", a)?
                .into_iter()
                .map(SmokeFrame::SootDensity)
                .collect(),
            (None, None, Some(r), Some(w)) => {
                if r.as_array().shape() != w.as_array().shape() {
                    return Err(request(format!(
                        "density has shape {:?}, soot_mass_fraction {:?}",
                        r.as_array().shape(),
                        w.as_array().shape()
                    )));
                }
                frames_of("density", r)?
                    .into_iter()
                    .zip(frames_of("soot_mass_fraction", w)?)
                    .map(|(density, mass_fraction)| SmokeFrame::DensityAndMassFraction { density, mass_fraction })
                    .collect()
            }
            _ => {
                return Err(request(
                    "give exactly one of extinction, soot_density, or density with soot_mass_fraction".into(),
                ))
            }
        };
        let multi = [&extinction, &soot_density, &density]
            .iter()
            .find_map(|a| a.as_ref())
            .is_some_and(|a| a.as_array().ndim() == 4);
        let times: Vec<f64> = match times {
            Some(t) => t.as_array().to_vec(),
            None if !multi => vec![0.0],
            None => return Err(request("a field with an axis of frames needs times".into())),
        };
        let mesh = self.mesh.clone();
        let data = data_spec(PathBuf::from(MEMORY_CASE));
        let shared = detached(py, move || {
            let case = case_on(mesh, times, frames).map_err(text)?;
            Shared::new(data, case, false).map_err(text)
        })?;
        Ok(Case {
            shared: Arc::new(shared),
        })
    }

    fn __repr__(&self) -> String {
        let ((x0, y0, z0), (x1, y1, z1)) = self.bounds();
        let [nx, ny, nz] = self.cells();
        format!("<sightline.Grid {nx}×{ny}×{nz} cells, ({x0:?}, {y0:?}, {z0:?}) .. ({x1:?}, {y1:?}, {z1:?}) m>")
    }
}
