//! sightline-report: the writers of every sightline output.
//!
//! Role: turn plain slices (images, per-frame numbers, mid-plane fields) into files: NumPy
//! `.npy` arrays, PNG images, CSV and JSON tables, line plots (PNG + SVG, the paper's Fig. 6a),
//! contour maps with a colour bar (Fig. 5), image grids (Fig. 4) and animations (APNG, MP4 via
//! ffmpeg). [`FolderSink`] is the job's sink that writes a whole run as a folder of these files
//! (`sightline-job` gives it the results; this crate computes none).
//!
//! Invariants, for every writer:
//! - **Atomic**: data goes to a temporary file in the output's directory, which is fsynced and
//!   renamed into place; on any error it is removed and the output path is untouched
//!   ([`AtomicFile`], [`atomic_write`]).
//! - **Deterministic**: equal input gives byte-identical files (no timestamps, no random names
//!   inside files, fixed encoder settings, an embedded font instead of system fonts).
//! - **No panics on input**: sizes are checked (with overflow checks) and bad input is a
//!   [`ReportError::Input`] naming the path and what was expected.
//!
//! Conventions: images are `data[row * width + col]` with row 0 at the top; linear-light colour is
//! sRGB encoded; opacity images are written with black = opaque smoke ([`write_opacity_png`]);
//! times in s, lengths in m.
//!
//! ```
//! use sightline_report::{write_frames_csv, write_npy_f32, FrameRow};
//! let dir = std::env::temp_dir().join(format!("sightline-report-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! write_npy_f32(dir.join("opacity.npy"), 2, 3, &[0.0, 0.1, 0.2, 0.3, 0.4, 0.5]).unwrap();
//! let row = FrameRow { frame: 0, time_s: 1.5, mean_opacity: 0.25, std_opacity: 0.1, obscured_fraction: 0.125 };
//! write_frames_csv(dir.join("frames.csv"), &[row]).unwrap();
//! let csv = std::fs::read_to_string(dir.join("frames.csv")).unwrap();
//! assert_eq!(csv.lines().nth(1), Some("0,1.500000,0.250000,0.100000,0.125000"));
//! # std::fs::remove_dir_all(&dir).unwrap();
//! ```
#![deny(missing_docs)]

mod anim;
mod atomic;
mod contour;
mod error;
mod folder;
mod font;
mod grid;
mod html;
mod image;
mod manifest;
mod mapfig;
mod npy;
mod plot;
mod publish;
mod read;
pub mod shard;
mod table;

pub use anim::{write_apng, write_mp4_if_ffmpeg, write_mp4_with};
pub use atomic::{atomic_write, defer_sync_under, stop_deferring, sync_tree, AtomicFile};
pub use contour::{write_contour_png, Colormap, ContourPlot, NO_DATA_COLOR};
pub use error::{ReportError, Result};
pub use folder::{frame_stem, normalize, FolderError, FolderSink};
pub use font::FONT_FAMILY;
pub use grid::{write_image_grid_png, Tile};
pub use html::{write_report_html, HtmlReport};
pub use image::{
    quantize8, srgb_encode8, write_opacity_png, write_png_gray8, write_png_raw, write_png_rgb8, write_png_rgba8,
    PixelFormat,
};
pub use manifest::{check_run_folder, list_files, FileEntry, Manifest, Settings};
pub use npy::{write_npy_f32, write_npy_f32_nd, write_npy_f64_nd, NpyStack};
pub use plot::{
    plot_lambda, plot_opacity_series, write_line_plot_png, write_line_plot_svg, LinePlot, Mark, Series,
    DEFAULT_PLOT_SIZE,
};
pub use publish::{abandon_all, Staging, STAGING_MARKER};
pub use read::read_png_rgb8;
pub use shard::{ShardError, ShardSet, ShardSink};
pub use table::{csv_field, write_csv, write_csv_columns, write_frames_csv, write_json, FrameRow, FRAMES_CSV_HEADER};
