//! PNG writers for rendered images and opacity maps.
//!
//! Invariant: `data[row * width + col]`, row 0 at the top of the picture, one value (or one
//! `[f32; N]`) per pixel; 8 bits per channel; quantisation is `round(255 · clamp(v, 0, 1))`.
//! Colour channels given as *linear* light are encoded with the sRGB transfer function (IEC
//! 61966-2-1) and the file carries an `sRGB` chunk; alpha is linear and straight (not
//! premultiplied), as PNG requires. Grey images are data (opacity, transmittance) and are written
//! without a transfer function. Non-finite values are refused, since they mean a bug upstream.
//! Encoding settings are fixed (default deflate, adaptive filter, no time or text chunks), so the
//! same pixels always give the same bytes.

use std::io::{self, Write};
use std::path::Path;

use crate::atomic::atomic_write_as;
use crate::error::{ReportError, Result};

/// Layout of 8-bit pixel bytes handed to [`write_png_raw`] and the animation writers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PixelFormat {
    /// One grey byte per pixel.
    Gray8,
    /// Red, green, blue bytes (sRGB encoded).
    Rgb8,
    /// Red, green, blue (sRGB encoded), alpha (linear, straight) bytes.
    Rgba8,
}

impl PixelFormat {
    /// Bytes per pixel.
    pub fn channels(self) -> usize {
        match self {
            PixelFormat::Gray8 => 1,
            PixelFormat::Rgb8 => 3,
            PixelFormat::Rgba8 => 4,
        }
    }

    fn color_type(self) -> png::ColorType {
        match self {
            PixelFormat::Gray8 => png::ColorType::Grayscale,
            PixelFormat::Rgb8 => png::ColorType::Rgb,
            PixelFormat::Rgba8 => png::ColorType::Rgba,
        }
    }
}

/// Quantises a value in 0..1 to a byte: `round(255 · clamp(v, 0, 1))`. NaN gives 0.
pub fn quantize8(v: f32) -> u8 {
    // `as` saturates and maps NaN to 0; the clamp makes the intent explicit.
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Encodes linear light in 0..1 to an 8-bit sRGB value (IEC 61966-2-1 piecewise curve: 12.92·v
/// below 0.0031308, else 1.055·v^(1/2.4) − 0.055), then [`quantize8`].
pub fn srgb_encode8(linear: f32) -> u8 {
    let v = linear.clamp(0.0, 1.0);
    let e = if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    quantize8(e)
}

/// Checks `width × height × channels == len` and that both sizes are positive.
pub(crate) fn check_size(path: &Path, width: u32, height: u32, per_pixel: usize, len: usize) -> Result<usize> {
    if width == 0 || height == 0 {
        return Err(ReportError::input(
            path,
            format!("image size {width}×{height}: both sides must be at least 1"),
        ));
    }
    let n = (width as usize)
        .checked_mul(height as usize)
        .and_then(|n| n.checked_mul(per_pixel))
        .ok_or_else(|| ReportError::input(path, format!("image size {width}×{height} overflows")))?;
    if n != len {
        return Err(ReportError::input(
            path,
            format!("image {width}×{height} needs {n} values, but {len} were given"),
        ));
    }
    Ok(n)
}

/// Refuses the first non-finite value, naming its pixel.
fn check_finite(path: &Path, width: u32, values: impl Iterator<Item = f32>, per_pixel: usize) -> Result<()> {
    for (i, v) in values.enumerate() {
        if !v.is_finite() {
            let px = i / per_pixel;
            let (row, col) = (px / width as usize, px % width as usize);
            return Err(ReportError::input(
                path,
                format!("value {v} at pixel (row {row}, column {col}) is not finite; expected a number in 0..1"),
            ));
        }
    }
    Ok(())
}

/// Animation settings for [`encode_png`]: frame count and per-frame delay num/den seconds.
pub(crate) struct Anim {
    pub frames: u32,
    pub delay: (u16, u16),
}

/// Encodes one PNG, or an APNG when `anim` is given, from frames of raw bytes.
pub(crate) fn encode_png<'a>(
    w: &mut dyn Write,
    width: u32,
    height: u32,
    format: PixelFormat,
    srgb: bool,
    anim: Option<Anim>,
    frames: &mut dyn Iterator<Item = io::Result<std::borrow::Cow<'a, [u8]>>>,
) -> io::Result<()> {
    let mut enc = png::Encoder::new(w, width, height);
    enc.set_color(format.color_type());
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Balanced);
    if srgb {
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    }
    if let Some(a) = &anim {
        enc.set_animated(a.frames, 0).map_err(io::Error::other)?;
        enc.set_frame_delay(a.delay.0, a.delay.1).map_err(io::Error::other)?;
    }
    let mut writer = enc.write_header().map_err(io::Error::other)?;
    for frame in frames {
        let frame = frame?;
        writer.write_image_data(&frame).map_err(io::Error::other)?;
    }
    writer.finish().map_err(io::Error::other)
}

/// Writes 8-bit pixel bytes as a PNG (`data.len() == width · height · format.channels()`).
/// Colour formats are marked as sRGB.
pub fn write_png_raw(path: impl AsRef<Path>, width: u32, height: u32, format: PixelFormat, data: &[u8]) -> Result<()> {
    let path = path.as_ref();
    check_size(path, width, height, format.channels(), data.len())?;
    let srgb = format != PixelFormat::Gray8;
    atomic_write_as(path, "PNG encoding", |w| {
        encode_png(
            w,
            width,
            height,
            format,
            srgb,
            None,
            &mut std::iter::once(Ok(data.into())),
        )
    })
}

/// Writes values in 0..1 as 8-bit grey, value = `round(255 · v)`: 0 is black, 1 is white.
/// For opacity images in the paper's convention (opaque smoke dark) use [`write_opacity_png`].
pub fn write_png_gray8(path: impl AsRef<Path>, width: u32, height: u32, data: &[f32]) -> Result<()> {
    let path = path.as_ref();
    check_size(path, width, height, 1, data.len())?;
    check_finite(path, width, data.iter().copied(), 1)?;
    let bytes: Vec<u8> = data.iter().map(|&v| quantize8(v)).collect();
    write_png_raw(path, width, height, PixelFormat::Gray8, &bytes)
}

/// Writes an opacity image (0 = transparent, 1 = opaque) as 8-bit grey with **black = opaque
/// smoke** and white = clear, value = `round(255 · (1 − opacity))`, as in the paper's Fig. 4 where
/// "the darkness … is based on the opacity".
pub fn write_opacity_png(path: impl AsRef<Path>, width: u32, height: u32, opacity: &[f32]) -> Result<()> {
    let path = path.as_ref();
    check_size(path, width, height, 1, opacity.len())?;
    check_finite(path, width, opacity.iter().copied(), 1)?;
    let bytes: Vec<u8> = opacity.iter().map(|&v| quantize8(1.0 - v.clamp(0.0, 1.0))).collect();
    write_png_raw(path, width, height, PixelFormat::Gray8, &bytes)
}

/// Writes linear-light RGB in 0..1 as an 8-bit sRGB PNG (see [`srgb_encode8`]).
pub fn write_png_rgb8(path: impl AsRef<Path>, width: u32, height: u32, rgb: &[[f32; 3]]) -> Result<()> {
    let path = path.as_ref();
    check_size(path, width, height, 1, rgb.len())?;
    check_finite(path, width, rgb.iter().flatten().copied(), 3)?;
    let bytes: Vec<u8> = rgb.iter().flatten().map(|&v| srgb_encode8(v)).collect();
    write_png_raw(path, width, height, PixelFormat::Rgb8, &bytes)
}

/// Writes linear-light RGB + alpha in 0..1 as an 8-bit RGBA PNG: colour channels sRGB encoded
/// (see [`srgb_encode8`]), alpha quantised linearly, straight (not premultiplied) alpha.
pub fn write_png_rgba8(path: impl AsRef<Path>, width: u32, height: u32, rgba: &[[f32; 4]]) -> Result<()> {
    let path = path.as_ref();
    check_size(path, width, height, 1, rgba.len())?;
    check_finite(path, width, rgba.iter().flatten().copied(), 4)?;
    let bytes: Vec<u8> = rgba
        .iter()
        .flat_map(|p| {
            [
                srgb_encode8(p[0]),
                srgb_encode8(p[1]),
                srgb_encode8(p[2]),
                quantize8(p[3]),
            ]
        })
        .collect();
    write_png_raw(path, width, height, PixelFormat::Rgba8, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_known_values() {
        // Reference values from the IEC 61966-2-1 formula evaluated by hand:
        // 0.5 -> 0.735357 -> 187.5 -> 188; 0.18 -> 0.461356 -> 117.6 -> 118; 0.002 -> 0.02584 -> 7.
        assert_eq!(srgb_encode8(0.0), 0);
        assert_eq!(srgb_encode8(1.0), 255);
        assert_eq!(srgb_encode8(0.5), 188);
        assert_eq!(srgb_encode8(0.18), 118);
        assert_eq!(srgb_encode8(0.002), 7);
        assert_eq!(srgb_encode8(2.0), 255);
        assert_eq!(srgb_encode8(-1.0), 0);
    }

    #[test]
    fn quantize_rounds_half_up() {
        assert_eq!(quantize8(0.5), 128); // 127.5 rounds away from zero
        assert_eq!(quantize8(f32::NAN), 0);
        assert_eq!(quantize8(1.0 / 255.0), 1);
    }
}
