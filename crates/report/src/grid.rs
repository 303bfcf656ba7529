//! A grid of rendered frames with a label under each (the paper's Fig. 4).
//!
//! Invariant: tiles are 8-bit sRGB RGB bytes, row 0 at the top (as written by
//! [`crate::write_png_raw`]); they are placed row by row, `columns` per row, each centred in a cell
//! as large as the largest tile (or widest label), with a label strip below it; background white, label text black
//! in the embedded font. Output is an 8-bit RGB PNG, deterministic.

use std::path::Path;

use plotters::prelude::*;

use crate::error::{ReportError, Result};
use crate::font::{ensure_font, FONT_FAMILY};
use crate::image::{check_size, write_png_raw, PixelFormat};
use crate::plot::guarded;

/// One picture of an image grid.
#[derive(Debug, Clone, Copy)]
pub struct Tile<'a> {
    /// Text under the picture, e.g. "(c) t = 120 s".
    pub label: &'a str,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 3` bytes of sRGB RGB, row 0 at the top.
    pub rgb: &'a [u8],
}

/// Gap around tiles, pixels.
const PAD: u32 = 10;
/// Label font size, pixels.
const LABEL_PX: f64 = 17.0;
/// Height of the label strip under each tile, pixels.
const LABEL_H: u32 = 26;

/// Writes `tiles` as one PNG grid with `columns` tiles per row and a label under each tile.
pub fn write_image_grid_png(path: impl AsRef<Path>, tiles: &[Tile], columns: usize) -> Result<()> {
    let path = path.as_ref();
    if tiles.is_empty() || columns == 0 {
        return Err(ReportError::input(
            path,
            format!(
                "image grid needs at least one tile and one column, got {} tiles, {columns} columns",
                tiles.len()
            ),
        ));
    }
    for (k, t) in tiles.iter().enumerate() {
        check_size(path, t.width, t.height, 3, t.rgb.len())
            .map_err(|e| ReportError::input(path, format!("tile {k} ({:?}): {e}", t.label)))?;
    }
    if !ensure_font() {
        return Err(ReportError::Plot {
            path: path.to_path_buf(),
            message: "the embedded font was refused".into(),
        });
    }
    let cols = columns.min(tiles.len());
    let rows = tiles.len().div_ceil(cols);
    let font = plotters::style::FontDesc::new(FontFamily::Name(FONT_FAMILY), LABEL_PX, FontStyle::Normal);
    // Cells are as wide as the widest tile or label (so labels never overlap).
    let label_w = tiles
        .iter()
        .map(|t| font.box_size(t.label).map_or(0, |b| b.0.saturating_add(8)))
        .max()
        .unwrap_or(0);
    let cell_w = tiles.iter().map(|t| t.width).max().unwrap_or(1).max(label_w);
    let cell_h = tiles.iter().map(|t| t.height).max().unwrap_or(1);
    let size = |n: usize, cell: u32, extra: u32| -> Option<u32> {
        u32::try_from(n)
            .ok()?
            .checked_mul(cell.checked_add(extra)?.checked_add(PAD)?)?
            .checked_add(PAD)
    };
    let (Some(w), Some(h)) = (size(cols, cell_w, 0), size(rows, cell_h, LABEL_H)) else {
        return Err(ReportError::input(path, "image grid size overflows"));
    };
    if w as u64 * h as u64 > 1 << 26 {
        return Err(ReportError::input(
            path,
            format!("image grid {w}×{h} is larger than 2^26 pixels"),
        ));
    }
    let (wu, hu) = (w as usize, h as usize);
    let mut buf = vec![255u8; wu * hu * 3];
    let origin = |k: usize| -> (usize, usize) {
        let (r, c) = (k / cols, k % cols);
        let x = PAD as usize + c * (cell_w + PAD) as usize;
        let y = PAD as usize + r * (cell_h + LABEL_H + PAD) as usize;
        (x, y)
    };
    // Blit tiles (sizes checked above, so every row slice is in bounds).
    for (k, t) in tiles.iter().enumerate() {
        let (ox, oy) = origin(k);
        let ox = ox + (cell_w - t.width) as usize / 2;
        let oy = oy + (cell_h - t.height) as usize / 2;
        let tw = t.width as usize * 3;
        for (r, src) in t.rgb.chunks_exact(tw).enumerate() {
            let start = ((oy + r) * wu + ox) * 3;
            if let Some(dst) = buf.get_mut(start..start + tw) {
                dst.copy_from_slice(src);
            }
        }
    }
    // Labels.
    guarded(path, || {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let style = TextStyle::from(font.clone())
            .color(&BLACK)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            ));
        for (k, t) in tiles.iter().enumerate() {
            let (ox, oy) = origin(k);
            let cx = (ox + cell_w as usize / 2) as i32;
            let cy = (oy + cell_h as usize + LABEL_H as usize / 2) as i32;
            root.draw_text(t.label, &style, (cx, cy))?;
        }
        root.present()
    })?;
    write_png_raw(path, w, h, PixelFormat::Rgb8, &buf)
}
