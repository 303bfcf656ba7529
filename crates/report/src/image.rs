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
#[inline]
pub fn srgb_encode8(linear: f32) -> u8 {
    let v = linear.clamp(0.0, 1.0);
    // NaN fails every comparison and, like `quantize8`, ends at 0.
    if v.is_nan() {
        return 0;
    }
    // The curve is increasing, so the byte is the number of level thresholds at or below v
    // (which gives the same byte as the formula), counted from where v's bucket starts.
    srgb_levels().byte(v)
}

/// The byte of an increasing quantisation of 0..1 from its 255 level thresholds: the number of
/// thresholds at or below v. Positive f32 order like their bit patterns, so the thresholds below
/// each bucket of 2¹⁶ bit patterns are counted once, and a value needs one or two comparisons
/// past its bucket's count instead of a binary search (the same count, so the same byte).
struct Levels {
    thresholds: [f32; 255],
    /// Per bucket `b` (bits `b << 16 ..`), the thresholds below its first value.
    below: Vec<u8>,
}

impl Levels {
    fn new(thresholds: [f32; 255]) -> Levels {
        let buckets = (1.0f32.to_bits() >> 16) as usize + 1;
        let below = (0..buckets)
            .map(|b| {
                let first = f32::from_bits((b as u32) << 16);
                thresholds.partition_point(|&x| x < first) as u8
            })
            .collect();
        Levels { thresholds, below }
    }

    /// The byte of `v`, which is in 0..=1 (clamped, not NaN; −0 is searched).
    #[inline]
    fn byte(&self, v: f32) -> u8 {
        let Some(&below) = self.below.get((v.to_bits() >> 16) as usize) else {
            return self.thresholds.partition_point(|&x| x <= v) as u8;
        };
        let mut k = below as usize;
        while k < 255 && self.thresholds[k] <= v {
            k += 1;
        }
        k as u8
    }
}

#[inline]
fn srgb_levels() -> &'static Levels {
    static L: std::sync::OnceLock<Levels> = std::sync::OnceLock::new();
    L.get_or_init(|| Levels::new(*srgb_thresholds()))
}

/// Reference formula of [`srgb_encode8`], evaluated directly.
pub fn srgb_encode8_formula(linear: f32) -> u8 {
    let v = linear.clamp(0.0, 1.0);
    let e = if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    quantize8(e)
}

/// `t[k]` is the smallest f32 in 0..1 whose formula byte exceeds `k`, found by bisection on
/// the bits of the f32 (positive floats order like their bit patterns).
fn srgb_thresholds() -> &'static [f32; 255] {
    static T: std::sync::OnceLock<[f32; 255]> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        let mut t = [0.0f32; 255];
        for (k, slot) in t.iter_mut().enumerate() {
            let (mut lo, mut hi) = (0u32, 1.0f32.to_bits());
            // Invariant: formula(lo) ≤ k < formula(hi).
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if srgb_encode8_formula(f32::from_bits(mid)) as usize > k {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            *slot = f32::from_bits(hi);
        }
        t
    })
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
    // Fast (fdeflate) compression: several times quicker than Balanced on these flat images,
    // files about a third larger, output still deterministic.
    enc.set_compression(png::Compression::Fast);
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

#[cfg(test)]
mod srgb_tests {
    use super::*;

    #[test]
    fn table_search_equals_the_formula() {
        // Every 97th f32 bit pattern in 0..1, plus the edges and every threshold's neighbours.
        let mut bits = 0u32;
        while bits <= 1.0f32.to_bits() {
            let v = f32::from_bits(bits);
            assert_eq!(srgb_encode8(v), srgb_encode8_formula(v), "v = {v:e}");
            bits += 97;
        }
        for &t in srgb_thresholds() {
            for v in [f32::from_bits(t.to_bits() - 1), t, f32::from_bits(t.to_bits() + 1)] {
                assert_eq!(srgb_encode8(v), srgb_encode8_formula(v), "v = {v:e}");
            }
        }
        // Each bucket's first value and the one before it.
        for b in 1..=(1.0f32.to_bits() >> 16) {
            for bits in [(b << 16) - 1, b << 16] {
                let v = f32::from_bits(bits);
                assert_eq!(srgb_encode8(v), srgb_encode8_formula(v), "v = {v:e}");
            }
        }
        for v in [-1.0, -0.0, 0.0, 1.0, 2.0, f32::INFINITY, f32::NEG_INFINITY] {
            assert_eq!(srgb_encode8(v), srgb_encode8_formula(v));
        }
        assert_eq!(srgb_encode8(f32::NAN), 0);
    }

    /// Every f32 in 0..=1 (about 10⁹; run by hand: `cargo test --release -p sightline-report
    /// -- --ignored every_value`).
    #[test]
    #[ignore]
    fn every_value_in_0_1_equals_the_formula() {
        let bad = (0..=1.0f32.to_bits())
            .filter(|&b| srgb_encode8(f32::from_bits(b)) != srgb_encode8_formula(f32::from_bits(b)))
            .count();
        assert_eq!(bad, 0);
    }
}
