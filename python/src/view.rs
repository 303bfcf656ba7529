//! Views: a `sightline_job::Job` held for Python. `View` is a camera on a case (ray tables
//! built once; each call computes one frame with `Job::frame`, or every frame with `Job::run`
//! into a sink that keeps the numbers); `FloorMapView` is a floor map of one target. Frames
//! are chosen by time (the nearest selected frame) or by number. Arrays are numpy: images
//! float32 (H, W), row 0 at the top; map arrays (ny, nx), row 0 at the largest y.
//!
//! Every computation runs with the GIL released; nothing here computes physics.
use crate::case::Shared;
use crate::errors::{detached, py_err, text, SightlineError};
use crate::settings::{Camera, Optics};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sightline_job::{
    Animation, FrameResult, FrameSpec, Job, JobError, MapSpec, Plan, RunEnd, RunStart, Sink, SinkError, TargetSpec,
};
use sightline_render::camera::{Aim, Camera as RCamera, Viewport};
use sightline_render::traverse::Method;
use std::sync::Arc;

/// What a view asks of the job.
pub struct ViewSettings {
    pub camera: RCamera,
    pub optics: Optics,
    pub quantity: Option<String>,
    pub method: Method,
    pub targets: Vec<TargetSpec>,
    pub maps: Vec<MapSpec>,
    pub obscured_threshold: f64,
    pub visibility_factor: f64,
    pub frames: FrameSpec,
}

/// The plan of `s` on `shared`: nothing written, no images, no table cache.
fn plan(shared: &Shared, s: &ViewSettings, camera: RCamera) -> Plan {
    let mut plan = Plan::new(shared.data.path.clone(), camera);
    plan.data = shared.data.clone();
    if let Some(q) = &s.quantity {
        plan.data.quantity = Some(q.clone());
    }
    plan.optics = s.optics.optics;
    plan.method = s.method;
    plan.frames = s.frames.clone();
    plan.targets = s.targets.clone();
    plan.maps = s.maps.clone();
    plan.output.obscured_threshold = s.obscured_threshold;
    plan.output.visibility_factor = s.visibility_factor;
    plan.output.arrays = false;
    plan.output.images = false;
    plan.output.animation = Animation::None;
    plan.output.reuse_table = false;
    plan
}

/// Builds the job of `s` with `camera` (GIL released by the caller).
fn job(shared: &Arc<Shared>, s: &ViewSettings, camera: RCamera) -> Result<Job, JobError> {
    let names = s.optics.field_names(&shared.data.field_names);
    let shared = shared.with_field_names(&names)?;
    Job::new(plan(&shared, s, camera), shared.case(), None)
}

fn times(job: &Job) -> Vec<f64> {
    job.frames().iter().map(|p| p.time_s).collect()
}

/// The frame number for `t` (nearest selected frame) or `frame`.
fn pick(job: &Job, t: Option<f64>, frame: Option<usize>) -> PyResult<usize> {
    let n = job.frames().len();
    match (t, frame) {
        (Some(_), Some(_)) => Err(SightlineError::new_err("give t or frame, not both")),
        (Some(t), None) if !t.is_finite() => Err(SightlineError::new_err(format!(
            "t must be a finite time in s, got {t}"
        ))),
        (Some(t), None) => Ok(sightline_job::frames::nearest(&times(job), t)),
        (None, Some(k)) if k < n => Ok(k),
        (None, Some(k)) => Err(SightlineError::new_err(format!(
            "frame {k} was not selected; the view has {n} frames"
        ))),
        (None, None) if n == 1 => Ok(0),
        (None, None) => Err(SightlineError::new_err(format!(
            "the view has {n} frames; give t (s) or frame"
        ))),
    }
}

fn compute(py: Python<'_>, job: &Job, k: usize) -> PyResult<FrameResult> {
    detached(py, || job.frame(k).map_err(text))
}

fn image<'py>(py: Python<'py>, values: Vec<f32>, rows: usize, cols: usize) -> PyResult<Bound<'py, PyArray2<f32>>> {
    Ok(Array2::from_shape_vec((rows, cols), values)
        .map_err(|e| py_err(&e))?
        .into_pyarray(py))
}

fn stats_dict<'py>(py: Python<'py>, r: &FrameResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("frame", r.ordinal)?;
    d.set_item("time_s", r.time_s)?;
    d.set_item("mean_opacity", r.stats.mean)?;
    d.set_item("std_opacity", r.stats.std_dev)?;
    d.set_item("obscured_fraction", r.stats.obscured_fraction)?;
    Ok(d)
}

/// Map `i` of `job` at frame result `r`, with its points' coordinates.
fn map_dict<'py>(py: Python<'py>, job: &Job, r: &FrameResult, i: usize) -> PyResult<Bound<'py, PyDict>> {
    let view = &job.map_views()[i];
    let m = &r.maps[i];
    let g = view.grid;
    let spec = &job.plan().maps[i];
    let x: Vec<f64> = (0..g.nx).map(|c| g.point(0, c, spec.z_m)[0]).collect();
    let y: Vec<f64> = (0..g.ny).map(|r| g.point(r, 0, spec.z_m)[1]).collect();
    let d = PyDict::new(py);
    d.set_item("name", &spec.name)?;
    d.set_item("target", spec.targets.join(" or "))?;
    d.set_item("targets", spec.targets.clone())?;
    d.set_item(
        "sees",
        image(py, m.sees.iter().map(|&b| f32::from(u8::from(b))).collect(), g.ny, g.nx)?,
    )?;
    d.set_item("frame", r.ordinal)?;
    d.set_item("time_s", r.time_s)?;
    d.set_item("x", x.into_pyarray(py))?;
    d.set_item("y", y.into_pyarray(py))?;
    d.set_item("z_m", spec.z_m)?;
    d.set_item("optical_depth", image(py, m.optical_depth.clone(), g.ny, g.nx)?)?;
    d.set_item("points", m.points)?;
    d.set_item("visible_fraction", m.visible_fraction)?;
    d.set_item("blocked_fraction", m.blocked_fraction)?;
    let c = spec
        .targets
        .iter()
        .filter_map(|n| job.plan().targets.iter().find(|t| &t.rect.name == n))
        .map(|t| t.visibility_factor)
        .fold(0.0, f64::max);
    d.set_item("visibility_factor", c)?;
    Ok(d)
}

fn frame_dict<'py>(py: Python<'py>, job: &Job, r: &FrameResult) -> PyResult<Bound<'py, PyDict>> {
    let d = stats_dict(py, r)?;
    d.set_item("optical_depth", image(py, r.optical_depth.clone(), r.height, r.width)?)?;
    d.set_item("opacity", image(py, r.opacity.clone(), r.height, r.width)?)?;
    match &r.visibility {
        Some(v) => {
            d.set_item(
                "visibility_distance_m",
                image(py, v.distance_m.clone(), r.height, r.width)?,
            )?;
            d.set_item("mean_visibility_m", v.mean_m)?;
            d.set_item("limited_fraction", v.limited_fraction)?;
        }
        None => {
            d.set_item("visibility_distance_m", py.None())?;
            d.set_item("mean_visibility_m", py.None())?;
            d.set_item("limited_fraction", py.None())?;
        }
    }
    let targets = PyDict::new(py);
    for (t, res) in job.plan().targets.iter().zip(&r.targets) {
        let e = PyDict::new(py);
        e.set_item("pixels", res.pixels)?;
        e.set_item("mean_optical_depth", res.mean_optical_depth)?;
        e.set_item("transmission", res.transmission)?;
        e.set_item("visible", res.visible)?;
        e.set_item("visibility_factor", t.visibility_factor)?;
        targets.set_item(&t.rect.name, e)?;
    }
    d.set_item("targets", targets)?;
    let maps = PyDict::new(py);
    for (i, m) in job.plan().maps.iter().enumerate() {
        maps.set_item(&m.name, map_dict(py, job, r, i)?)?;
    }
    d.set_item("maps", maps)?;
    Ok(d)
}

/// Keeps the numbers of every frame of a run (not its arrays).
#[derive(Default)]
struct SeriesSink {
    frame: Vec<usize>,
    time: Vec<f64>,
    mean: Vec<f64>,
    std: Vec<f64>,
    obscured: Vec<f64>,
    mean_visibility: Vec<f64>,
    /// Per target: mean τ, transmission, visible (NaN: no pixel sees it).
    targets: Vec<[Vec<f64>; 3]>,
    /// Per map: visible and blocked fractions.
    maps: Vec<[Vec<f64>; 2]>,
}

impl Sink for SeriesSink {
    fn begin(&mut self, start: &RunStart) -> Result<(), SinkError> {
        self.targets = vec![Default::default(); start.plan.targets.len()];
        self.maps = vec![Default::default(); start.plan.maps.len()];
        Ok(())
    }

    fn frames(&mut self, batch: &[FrameResult]) -> Result<(), SinkError> {
        // A view has one camera; any other's results are not its.
        for r in batch.iter().filter(|r| r.camera == 0) {
            self.frame.push(r.ordinal);
            self.time.push(r.time_s);
            self.mean.push(r.stats.mean);
            self.std.push(r.stats.std_dev);
            self.obscured.push(r.stats.obscured_fraction);
            self.mean_visibility
                .push(r.visibility.as_ref().map_or(f64::NAN, |v| v.mean_m));
            for (cols, t) in self.targets.iter_mut().zip(&r.targets) {
                cols[0].push(t.mean_optical_depth);
                cols[1].push(t.transmission);
                cols[2].push(t.visible.map_or(f64::NAN, |v| if v { 1.0 } else { 0.0 }));
            }
            for (cols, m) in self.maps.iter_mut().zip(&r.maps) {
                cols[0].push(m.visible_fraction);
                cols[1].push(m.blocked_fraction);
            }
        }
        Ok(())
    }

    fn finish(&mut self, _end: &RunEnd) -> Result<(), SinkError> {
        Ok(())
    }
}

/// Every frame of `job`, in parallel (GIL released).
fn run_series(py: Python<'_>, job: &Job) -> PyResult<(SeriesSink, sightline_job::RunReport)> {
    detached(py, || {
        let mut sink = SeriesSink::default();
        let mut reports = job.run(&mut sink, &|_| {}).map_err(text)?;
        if reports.is_empty() {
            return Err("the view has no camera".to_string());
        }
        Ok((sink, reports.swap_remove(0)))
    })
}

/// Every frame of `job` as a dict of arrays and the run's report.
fn series<'py>(py: Python<'py>, job: &Job) -> PyResult<Bound<'py, PyDict>> {
    let (sink, report) = run_series(py, job)?;
    let d = PyDict::new(py);
    d.set_item("frame", sink.frame.into_pyarray(py))?;
    d.set_item("time_s", sink.time.into_pyarray(py))?;
    d.set_item("mean_opacity", sink.mean.into_pyarray(py))?;
    d.set_item("std_opacity", sink.std.into_pyarray(py))?;
    d.set_item("obscured_fraction", sink.obscured.into_pyarray(py))?;
    d.set_item("mean_visibility_m", sink.mean_visibility.into_pyarray(py))?;
    let targets = PyDict::new(py);
    for (t, [tau, tr, vis]) in job.plan().targets.iter().zip(sink.targets) {
        let e = PyDict::new(py);
        e.set_item("mean_optical_depth", tau.into_pyarray(py))?;
        e.set_item("transmission", tr.into_pyarray(py))?;
        e.set_item("visible", vis.into_pyarray(py))?;
        targets.set_item(&t.rect.name, e)?;
    }
    d.set_item("targets", targets)?;
    let maps = PyDict::new(py);
    for (m, [seen, blocked]) in job.plan().maps.iter().zip(sink.maps) {
        let e = PyDict::new(py);
        e.set_item("visible_fraction", seen.into_pyarray(py))?;
        e.set_item("blocked_fraction", blocked.into_pyarray(py))?;
        maps.set_item(&m.name, e)?;
    }
    d.set_item("maps", maps)?;
    let s = serde_json::to_string(&report).map_err(|e| py_err(&e))?;
    d.set_item("summary", py.import("json")?.call_method1("loads", (s,))?)?;
    Ok(d)
}

fn source_dict<'py>(py: Python<'py>, job: &Job) -> PyResult<Bound<'py, PyDict>> {
    let i = job.source();
    let d = PyDict::new(py);
    d.set_item("label", &i.label)?;
    d.set_item("units", &i.units)?;
    d.set_item("quantity", i.quantity.name())?;
    d.set_item("location", i.location.name())?;
    d.set_item("kind", i.kind.describe())?;
    Ok(d)
}

/// A camera on a case, made by :meth:`Case.view`: the ray table is built once, and each call
/// computes one frame (GIL released). Frames are chosen by ``t`` (s; the nearest selected
/// frame) or ``frame`` (its number); with one frame neither is needed.
///
/// Images are float32 arrays of shape ``(height, width)``, row 0 at the top of the image,
/// column 0 at its left.
#[pyclass(module = "sightline")]
pub struct View {
    job: Job,
}

impl View {
    pub fn build(py: Python<'_>, shared: &Arc<Shared>, s: ViewSettings) -> PyResult<View> {
        let shared = shared.clone();
        let job = detached(py, move || job(&shared, &s, s.camera).map_err(text))?;
        Ok(View { job })
    }
}

#[pymethods]
impl View {
    /// Times (s) of the selected frames, float64.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        times(&self.job).into_pyarray(py)
    }

    /// ``(height, width)`` of the images.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        let c = &self.job.plan().cameras[0].camera;
        (c.height(), c.width())
    }

    /// The smoke source in use: ``label``, ``units``, ``quantity``, ``location``, ``kind``.
    #[getter]
    fn source<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        source_dict(py, &self.job)
    }

    /// Things to know (from the reader and from the job).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.job.warnings().to_vec()
    }

    /// The names of the targets, in order.
    #[getter]
    fn target_names(&self) -> Vec<String> {
        self.job.plan().targets.iter().map(|t| t.rect.name.clone()).collect()
    }

    /// The names of the floor maps, in order.
    #[getter]
    fn map_names(&self) -> Vec<String> {
        self.job.plan().maps.iter().map(|m| m.name.clone()).collect()
    }

    /// Entries (sample, weight) in the camera's ray table.
    #[getter]
    fn table_entries(&self) -> usize {
        self.job.camera_view().table.as_ref().map_or(0, |t| t.entry_count())
    }

    /// Where each line of sight ends (m), float32 ``(height, width)``.
    #[getter]
    fn hit_distance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let (h, w) = self.shape();
        let v = self.job.camera_view().hits.iter().map(|h| h.t as f32).collect();
        image(py, v, h, w)
    }

    /// What each line of sight ends at, uint8 ``(height, width)``: 0 wall, 1 obstruction,
    /// 2 opening.
    #[getter]
    fn hit_class<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<u8>>> {
        let (h, w) = self.shape();
        let v: Vec<u8> = self.job.camera_view().hits.iter().map(|h| h.class.code()).collect();
        Ok(Array2::from_shape_vec((h, w), v)
            .map_err(|e| py_err(&e))?
            .into_pyarray(py))
    }

    /// The clear scene (no smoke), linear RGB in 0..1, float32 ``(height, width, 3)``.
    #[getter]
    fn clear_scene<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let (h, w) = self.shape();
        let v: Vec<f32> = self.job.camera_view().clear.colour.iter().flatten().copied().collect();
        Ok(Array3::from_shape_vec((h, w, 3), v)
            .map_err(|e| py_err(&e))?
            .into_pyarray(py))
    }

    /// Optical depth τ per pixel (Eq. 8's exponent), float32 ``(height, width)``.
    #[pyo3(signature = (t=None, *, frame=None))]
    fn optical_depth<'py>(
        &self,
        py: Python<'py>,
        t: Option<f64>,
        frame: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let r = compute(py, &self.job, pick(&self.job, t, frame)?)?;
        image(py, r.optical_depth, r.height, r.width)
    }

    /// Opacity 1 − exp(−τ) per pixel (Eqs. 9–10), float32 ``(height, width)``.
    #[pyo3(signature = (t=None, *, frame=None))]
    fn opacity<'py>(
        &self,
        py: Python<'py>,
        t: Option<f64>,
        frame: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let r = compute(py, &self.job, pick(&self.job, t, frame)?)?;
        image(py, r.opacity, r.height, r.width)
    }

    /// The image statistics of a frame, as ``frames.csv`` has them: ``frame``, ``time_s``,
    /// ``mean_opacity``, ``std_opacity`` (the paper's λ) and ``obscured_fraction``.
    #[pyo3(signature = (t=None, *, frame=None))]
    fn stats<'py>(&self, py: Python<'py>, t: Option<f64>, frame: Option<usize>) -> PyResult<Bound<'py, PyDict>> {
        let r = compute(py, &self.job, pick(&self.job, t, frame)?)?;
        stats_dict(py, &r)
    }

    /// Everything of a frame: the statistics of :meth:`stats`, ``optical_depth``,
    /// ``opacity``, ``visibility_distance_m`` (float32 images; the distance along each line of
    /// sight at which τ reaches C, or the surface), ``mean_visibility_m``,
    /// ``limited_fraction``, ``targets`` (name → ``pixels``, ``mean_optical_depth``,
    /// ``transmission``, ``visible``) and ``maps`` (name → as :meth:`floor_map`).
    #[pyo3(signature = (t=None, *, frame=None))]
    fn frame<'py>(&self, py: Python<'py>, t: Option<f64>, frame: Option<usize>) -> PyResult<Bound<'py, PyDict>> {
        let r = compute(py, &self.job, pick(&self.job, t, frame)?)?;
        frame_dict(py, &self.job, &r)
    }

    /// A floor map of the view at a frame: ``x`` (nx,) and ``y`` (ny,) point coordinates (m;
    /// row 0 is the largest y), ``optical_depth`` float32 ``(ny, nx)`` (NaN where no one can
    /// stand, +inf where a surface blocks the line of sight), ``points``,
    /// ``visible_fraction``, ``blocked_fraction``. ``name`` may be left out when the view has
    /// one map.
    #[pyo3(signature = (name=None, t=None, *, frame=None))]
    fn floor_map<'py>(
        &self,
        py: Python<'py>,
        name: Option<&str>,
        t: Option<f64>,
        frame: Option<usize>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let maps = &self.job.plan().maps;
        let i = match name {
            Some(n) => maps.iter().position(|m| m.name == n),
            None if maps.len() == 1 => Some(0),
            None => None,
        }
        .ok_or_else(|| {
            let names: Vec<String> = maps.iter().map(|m| format!("'{}'", m.name)).collect();
            SightlineError::new_err(format!(
                "no floor map {}; the view has: {}",
                name.map(|n| format!("'{n}'")).unwrap_or_default(),
                if names.is_empty() {
                    "none".into()
                } else {
                    names.join(", ")
                }
            ))
        })?;
        let r = compute(py, &self.job, pick(&self.job, t, frame)?)?;
        map_dict(py, &self.job, &r, i)
    }

    /// Every selected frame, computed in parallel (GIL released): a dict of float64 arrays
    /// ``frame``, ``time_s``, ``mean_opacity``, ``std_opacity`` (λ), ``obscured_fraction``,
    /// ``mean_visibility_m``; ``targets`` (name → ``mean_optical_depth``, ``transmission``,
    /// ``visible`` as 1/0, NaN when no pixel sees it); ``maps`` (name → ``visible_fraction``,
    /// ``blocked_fraction``); and ``summary``, the run's ``summary.json`` as a dict.
    fn series<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        series(py, &self.job)
    }

    /// Moves the observer: rebuilds the camera's ray table only (GIL released). On error the
    /// view keeps its camera.
    fn set_camera(&mut self, py: Python<'_>, camera: Camera) -> PyResult<()> {
        let job = &mut self.job;
        detached(py, move || job.set_camera(camera.camera).map_err(text))
    }

    fn __repr__(&self) -> String {
        let c = &self.job.plan().cameras[0].camera;
        let e = c.eye();
        format!(
            "<sightline.View {}×{} from ({}, {}, {}), {} frames of '{}'>",
            c.width(),
            c.height(),
            e[0],
            e[1],
            e[2],
            self.job.frames().len(),
            self.job.source().label
        )
    }
}

/// A floor map of one target, made by :meth:`Case.floor_map`: the lines of sight from every
/// point of the map to the target are cast once; each call gives τ per point for one frame.
/// ``x`` and ``y`` are the points' coordinates (m); map arrays are ``(ny, nx)``, row 0 at
/// the largest y (north up), column 0 at the smallest x.
#[pyclass(module = "sightline", frozen)]
pub struct FloorMapView {
    job: Job,
}

impl FloorMapView {
    /// A job needs a camera: one pixel next to the target, looking away from it, on whichever
    /// side of it is gas.
    pub fn build(py: Python<'_>, shared: &Arc<Shared>, s: ViewSettings) -> PyResult<FloorMapView> {
        let shared = shared.clone();
        let job = detached(py, move || {
            let rect = &s.targets[0].rect;
            let centre = sightline_analysis::maps::centre(rect);
            let n = sightline_field::vec3::cross(rect.edge_u, rect.edge_v);
            let n = sightline_field::vec3::scale(n, 1.0 / sightline_field::vec3::norm(n));
            let mut first_error = None;
            for offset in [0.25, -0.25, 0.1, -0.1, 0.5, -0.5] {
                let d = sightline_field::vec3::scale(n, offset);
                let eye = sightline_field::vec3::add(centre, d);
                let Ok(camera) = RCamera::new(
                    eye,
                    Aim::Direction(d),
                    [0.0, 0.0, 1.0],
                    Viewport::VerticalFov { degrees: 1.0 },
                    [1, 1],
                ) else {
                    continue;
                };
                match job(&shared, &s, camera) {
                    Ok(j) => return Ok(j),
                    Err(JobError::Setting { key, message, .. }) if key == "camera.eye" => {
                        first_error.get_or_insert(message);
                    }
                    Err(e) => return Err(text(e)),
                }
            }
            Err(format!(
                "target '{}': no gas next to the target to anchor the floor map's job ({})",
                rect.name,
                first_error.unwrap_or_default()
            ))
        })?;
        Ok(FloorMapView { job })
    }
}

#[pymethods]
impl FloorMapView {
    /// Times (s) of the selected frames, float64.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        times(&self.job).into_pyarray(py)
    }

    /// x of the map's columns (m), float64 (nx,).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let g = self.job.map_views()[0].grid;
        (0..g.nx)
            .map(|c| g.point(0, c, 0.0)[0])
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// y of the map's rows (m), float64 (ny,), decreasing: row 0 is the largest y.
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let g = self.job.map_views()[0].grid;
        (0..g.ny)
            .map(|r| g.point(r, 0, 0.0)[1])
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// ``(ny, nx)``.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        let g = self.job.map_views()[0].grid;
        (g.ny, g.nx)
    }

    /// The smoke source in use.
    #[getter]
    fn source<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        source_dict(py, &self.job)
    }

    /// τ per point, float32 ``(ny, nx)``: NaN where no one can stand (outside the domain, in a
    /// solid), +inf where a wall or solid is in the way.
    #[pyo3(signature = (t=None, *, frame=None))]
    fn optical_depth<'py>(
        &self,
        py: Python<'py>,
        t: Option<f64>,
        frame: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let r = compute(py, &self.job, pick(&self.job, t, frame)?)?;
        let (ny, nx) = self.shape();
        image(py, r.maps[0].optical_depth.clone(), ny, nx)
    }

    /// The map at a frame: ``x``, ``y``, ``optical_depth``, ``points``, ``visible_fraction``
    /// (of the points with data, those that see the target, τ ≤ C), ``blocked_fraction``.
    #[pyo3(signature = (t=None, *, frame=None))]
    fn frame<'py>(&self, py: Python<'py>, t: Option<f64>, frame: Option<usize>) -> PyResult<Bound<'py, PyDict>> {
        let r = compute(py, &self.job, pick(&self.job, t, frame)?)?;
        map_dict(py, &self.job, &r, 0)
    }

    /// Every selected frame in parallel: ``time_s``, ``visible_fraction``,
    /// ``blocked_fraction`` (float64 arrays).
    fn series<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (mut sink, _) = run_series(py, &self.job)?;
        let [seen, blocked] = sink.maps.pop().unwrap_or_default();
        let d = PyDict::new(py);
        d.set_item("frame", sink.frame.into_pyarray(py))?;
        d.set_item("time_s", sink.time.into_pyarray(py))?;
        d.set_item("visible_fraction", seen.into_pyarray(py))?;
        d.set_item("blocked_fraction", blocked.into_pyarray(py))?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let (ny, nx) = self.shape();
        let spec = &self.job.plan().maps[0];
        format!(
            "<sightline.FloorMapView of '{}' at z = {} m, {nx}×{ny} points, {} frames>",
            spec.targets.join("' or '"),
            spec.z_m,
            self.job.frames().len()
        )
    }
}
