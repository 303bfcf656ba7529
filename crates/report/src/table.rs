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
    let header: Vec<&str> = FRAMES_CSV_HEADER.split(',').collect();
    let rows: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.frame.to_string(),
                format!("{:.6}", r.time_s),
                format!("{:.6}", r.mean_opacity),
                format!("{:.6}", r.std_opacity),
                format!("{:.6}", r.obscured_fraction),
            ]
        })
        .collect();
    write_csv(path, &header, &rows)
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
    let names: Vec<&str> = columns.iter().map(|c| c.0).collect();
    let rows: Vec<Vec<String>> = (0..rows)
        .map(|i| {
            columns
                .iter()
                .map(|(_, col)| format!("{:.decimals$}", col.get(i).copied().unwrap_or(f64::NAN)))
                .collect()
        })
        .collect();
    write_csv(path, &names, &rows)
}

/// A CSV field: quoted (RFC 4180) when it holds a comma, a quote or a line break.
pub fn csv_field(s: &str) -> std::borrow::Cow<'_, str> {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\"")).into()
    } else {
        s.into()
    }
}

/// Writes a CSV table: the header line, then one line per row. Fields are given as text (the
/// caller fixes the number format, e.g. `{:.6}`) and quoted where they need it ([`csv_field`]);
/// every row must have as many fields as the header.
pub fn write_csv(path: impl AsRef<Path>, header: &[&str], rows: &[Vec<String>]) -> Result<()> {
    let path = path.as_ref();
    if let Some((i, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != header.len()) {
        return Err(ReportError::input(
            path,
            format!(
                "CSV row {i} has {} fields, expected {} like the header",
                r.len(),
                header.len()
            ),
        ));
    }
    atomic_write_as(path, "writing CSV", |w| {
        let line =
            |fields: &mut dyn Iterator<Item = &str>| -> String { fields.map(csv_field).collect::<Vec<_>>().join(",") };
        writeln!(w, "{}", line(&mut header.iter().copied()))?;
        for r in rows {
            writeln!(w, "{}", line(&mut r.iter().map(String::as_str)))?;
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
