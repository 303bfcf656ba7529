//! Errors into Python: every failure of the job, the readers or a setting becomes
//! `sightline.SightlineError` (a `ValueError`) whose text is the error chain the command prints
//! (`sightline render` writes `error: ` + this text), and no panic crosses into Python: work
//! done without the GIL runs under `catch_unwind`.
use pyo3::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};

pyo3::create_exception!(
    sightline,
    SightlineError,
    pyo3::exceptions::PyValueError,
    "A sightline error: a setting that is impossible, data that cannot be read, a case that cannot \
     satisfy the plan. The message is the error chain that the `sightline` command prints after \
     `error: `."
);

/// The chain of `e` as the command prints it: the error, then `\n  caused by: …` per source.
pub fn chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        text.push_str("\n  caused by: ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}

/// A `SightlineError` carrying `e`'s chain.
pub fn py_err(e: &(dyn std::error::Error + 'static)) -> PyErr {
    SightlineError::new_err(chain(e))
}

/// A `SightlineError` for a setting made in Python, worded as the job words a setting error of
/// a plan built in code: ``key `camera.up`: …``.
pub fn setting(key: &str, message: impl Into<String>) -> PyErr {
    py_err(&sightline_job::JobError::setting(None, key, message))
}

/// Runs `f` with the GIL released, turning its error (already a chain) or a panic into a
/// `SightlineError`.
pub fn detached<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    F: FnOnce() -> Result<T, String> + Send,
    T: Send,
{
    match py.detach(move || catch_unwind(AssertUnwindSafe(f))) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(message)) => Err(SightlineError::new_err(message)),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(SightlineError::new_err(format!(
                "internal error (a bug in sightline; please report it): {what}"
            )))
        }
    }
}

/// `e`'s chain, for the closures given to [`detached`].
pub fn text<E: std::error::Error + 'static>(e: E) -> String {
    chain(&e)
}
