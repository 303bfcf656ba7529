//! # sightline for Python — the `sightline._sightline` extension module
//!
//! A thin front-end over `sightline-job` (and the `sightline` crate's scene file and folder
//! run for `sightline.render`): it converts Python values into the job's typed settings,
//! runs the job with the GIL released, and hands results back as numpy arrays and dicts. It
//! computes no physics. The Python package `sightline` re-exports everything here.
//!
//! * [`settings`]: `Camera`, `Optics`, `Target`, `FloorMap` (the scene file's sections);
//! * [`case`]: `open`, `inspect`, `Case`, and `Grid` (numpy fields, no file);
//! * [`view`]: `View` (a camera on a case) and `FloorMapView`;
//! * [`errors`]: `SightlineError` with the command's messages, no panic into Python.
//!
//! Units: m, s, m²/g at the interface (as in scene files); arrays row 0 at the top.
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

pub mod case;
pub mod errors;
pub mod settings;
pub mod view;

use errors::{detached, text, SightlineError};

/// Runs a scene file as ``sightline render SCENE --quiet`` does: reads and checks it, renders
/// every selected frame into its output folder (GIL released), and returns the run summary as
/// a dict: ``out_dir``, ``frames``, ``source``, ``warnings``, ``table_reused``,
/// ``table_entries``, ``stages`` (stage → seconds since the start) and ``report`` (the
/// contents of ``summary.json``). ``threads`` limits the worker threads (results do not depend
/// on it).
///
/// Raises ``SightlineError`` with the message the command prints after ``error: ``.
#[pyfunction]
#[pyo3(signature = (scene, *, threads=None))]
fn render<'py>(py: Python<'py>, scene: PathBuf, threads: Option<usize>) -> PyResult<Bound<'py, PyDict>> {
    let summary = detached(py, move || {
        let run = || -> Result<sightline::RunSummary, String> {
            let plan = sightline::scene::plan_from_file(&scene).map_err(text)?;
            sightline::render(&plan, true).map_err(text)
        };
        match threads {
            Some(n) => rayon::ThreadPoolBuilder::new()
                .num_threads(n.max(1))
                .build()
                .map_err(text)?
                .install(run),
            None => run(),
        }
    })?;
    let d = PyDict::new(py);
    d.set_item("out_dir", summary.out_dir.display().to_string())?;
    d.set_item("frames", summary.frames)?;
    d.set_item("source", &summary.source)?;
    d.set_item("warnings", &summary.warnings)?;
    d.set_item("table_reused", summary.table_reused)?;
    d.set_item("table_entries", summary.table_entries)?;
    let stages = PyDict::new(py);
    for (name, t) in &summary.stages {
        stages.set_item(*name, *t)?;
    }
    d.set_item("stages", stages)?;
    let report = serde_json::to_string(&summary.reports.first()).map_err(|e| errors::py_err(&e))?;
    d.set_item("report", py.import("json")?.call_method1("loads", (report,))?)?;
    Ok(d)
}

/// The extension module; `sightline/__init__.py` re-exports it.
#[pymodule]
fn _sightline(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SightlineError", m.py().get_type::<SightlineError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<settings::Camera>()?;
    m.add_class::<settings::Optics>()?;
    m.add_class::<settings::Target>()?;
    m.add_class::<settings::FloorMap>()?;
    m.add_class::<case::Case>()?;
    m.add_class::<case::Grid>()?;
    m.add_class::<view::View>()?;
    m.add_class::<view::FloorMapView>()?;
    m.add_function(wrap_pyfunction!(case::open, m)?)?;
    m.add_function(wrap_pyfunction!(case::inspect, m)?)?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    Ok(())
}
