//! CSV and JSON writers for per-frame numbers and run summaries.
//!
//! Invariant: fixed formatting, so equal input gives equal bytes: `\n` line ends, floats with a
//! fixed number of decimals (Rust's `{:.N}`: non-finite values print as `NaN`, `inf`, `-inf`,
//! which NumPy and pandas read back), JSON pretty-printed with two-space indent, keys in the
//! order of the `serde_json::Map` (sorted unless a crate in the build enables serde_json's
//! `preserve_order`, in which case insertion order, still deterministic), ending with `\n`.
//! Times are in s; opacity and fractions are dimensionless in 0..1.

use std::path::Path;

use crate::atomic::atomic_write_as;
use crate::error::{ReportError, Result};

/// One row of `frames.csv`: statistics of one rendered frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameRow {
    /// Frame index (0-based, in output order).
    pub frame: usize,
    /// Simulation time of the frame, s.
    pub time_s: f64,
    /// Mean pixel opacity Ī over the view port, 0..1.
    pub mean_opacity: f64,
    /// Image standard deviation λ of pixel opacity (the paper's λ, N − 1 denominator), 0..1.
    pub std_opacity: f64,
    /// Fraction of pixels counted as obscured, 0..1.
    pub obscured_fraction: f64,
}

/// Header line of `frames.csv` (without the line end).
pub const FRAMES_CSV_HEADER: &str = "frame,time_s,mean_opacity,std_opacity,obscured_fraction";

/// Writes per-frame statistics: header [`FRAMES_CSV_HEADER`], then one line per row, every float
/// with 6 decimals (`{:.6}`), e.g. `3,1.500000,0.250000,0.100000,0.125000`.
pub fn write_frames_csv(path: impl AsRef<Path>, rows: &[FrameRow]) -> Result<()> {
    atomic_write_as(path.as_ref(), "writing CSV", |w| {
        writeln!(w, "{FRAMES_CSV_HEADER}")?;
        for r in rows {
            writeln!(
                w,
                "{},{:.6},{:.6},{:.6},{:.6}",
                r.frame, r.time_s, r.mean_opacity, r.std_opacity, r.obscured_fraction
            )?;
        }
        Ok(())
    })
}

/// Writes a table of equally long numeric columns: a header of the names, then one line per row,
/// each value with `decimals` decimals. Names must not contain `,`, `"` or line breaks.
pub fn write_csv_columns(path: impl AsRef<Path>, columns: &[(&str, &[f64])], decimals: usize) -> Result<()> {
    let path = path.as_ref();
    let rows = columns.first().map_or(0, |c| c.1.len());
    for (name, col) in columns {
        if name.contains([',', '"', '\n', '\r']) {
            return Err(ReportError::input(
                path,
                format!("CSV column name {name:?} contains , \" or a line break"),
            ));
        }
        if col.len() != rows {
            return Err(ReportError::input(
                path,
                format!(
                    "CSV column {name:?} has {} values, expected {rows} like the first column",
                    col.len()
                ),
            ));
        }
    }
    atomic_write_as(path, "writing CSV", |w| {
        let names: Vec<&str> = columns.iter().map(|c| c.0).collect();
        writeln!(w, "{}", names.join(","))?;
        let mut line = String::new();
        for i in 0..rows {
            line.clear();
            for (k, (_, col)) in columns.iter().enumerate() {
                if k > 0 {
                    line.push(',');
                }
                let v = col.get(i).copied().unwrap_or(f64::NAN);
                line.push_str(&format!("{v:.decimals$}"));
            }
            writeln!(w, "{line}")?;
        }
        Ok(())
    })
}

/// Writes a JSON value pretty-printed (two-space indent) with a final newline.
pub fn write_json(path: impl AsRef<Path>, value: &serde_json::Value) -> Result<()> {
    atomic_write_as(path.as_ref(), "writing JSON", |w| {
        serde_json::to_writer_pretty(&mut *w, value).map_err(std::io::Error::other)?;
        w.write_all(b"\n")
    })
}
