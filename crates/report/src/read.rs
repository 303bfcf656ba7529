//! Reading back the 8-bit PNGs this crate writes (for animations and figure grids built from a
//! run's frames, one frame in memory at a time).
use crate::error::{ReportError, Result};
use std::path::Path;

/// Decodes an 8-bit grey, RGB or RGBA PNG into `(width, height, sRGB RGB bytes)`.
pub fn read_png_rgb8(path: impl AsRef<Path>) -> Result<(u32, u32, Vec<u8>)> {
    let path = path.as_ref();
    let fail = |m: String| ReportError::input(path, m);
    let file = std::fs::File::open(path).map_err(|e| fail(format!("cannot open: {e}")))?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(|e| fail(format!("not a PNG: {e}")))?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| fail("image too large".into()))?;
    let mut buf = vec![0u8; size];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| fail(format!("cannot decode: {e}")))?;
    if info.bit_depth != png::BitDepth::Eight {
        return Err(fail("only 8-bit PNGs are read".into()));
    }
    let (w, h) = (info.width, info.height);
    let data = &buf[..info.buffer_size()];
    let rgb = match info.color_type {
        png::ColorType::Rgb => data.to_vec(),
        png::ColorType::Rgba => data.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect(),
        png::ColorType::Grayscale => data.iter().flat_map(|&g| [g, g, g]).collect(),
        png::ColorType::GrayscaleAlpha => data.chunks_exact(2).flat_map(|p| [p[0], p[0], p[0]]).collect(),
        other => return Err(fail(format!("unsupported colour type {other:?}"))),
    };
    Ok((w, h, rgb))
}
