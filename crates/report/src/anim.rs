//! Animations of rendered frames: APNG through the `png` crate, MP4 through ffmpeg if installed.
//!
//! Invariant: frames are 8-bit pixel bytes of one [`PixelFormat`] and one size, row 0 at the top;
//! all frames are full-size, shown for 1/fps s each, looping forever. The APNG's first frame is
//! also its default image, so viewers without APNG support show frame 0. Both outputs are written
//! atomically; APNG bytes are deterministic (ffmpeg is asked for bit-exact output, but its bytes
//! depend on the installed ffmpeg version).

use std::borrow::Cow;
use std::ffi::OsStr;
use std::io;
use std::path::Path;
use std::process::{Command, Stdio};

use crate::atomic::{atomic_write_as, AtomicFile};
use crate::error::{ReportError, Result};
use crate::image::{check_size, encode_png, Anim, PixelFormat};

/// Frame delay as the APNG fraction num/den s: (1, fps) for whole fps, else ms.
fn frame_delay(path: &Path, fps: f64) -> Result<(u16, u16)> {
    if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
        return Err(ReportError::input(
            path,
            format!("fps = {fps}, expected a number in (0, 1000]"),
        ));
    }
    if fps.fract() == 0.0 {
        return Ok((1, fps as u16));
    }
    let ms = (1000.0 / fps).round().clamp(1.0, 65535.0) as u16;
    Ok((ms, 1000))
}

/// Writes an animated PNG of `frames` (each `width * height * format.channels()` bytes) at `fps`
/// frames per second. The frame count must be known up front (the `acTL` chunk comes first),
/// hence `ExactSizeIterator`; a frame of the wrong size, or fewer frames than announced, fails
/// the whole write and leaves no file.
pub fn write_apng<I>(
    path: impl AsRef<Path>,
    width: u32,
    height: u32,
    format: PixelFormat,
    frames: I,
    fps: f64,
) -> Result<()>
where
    I: IntoIterator,
    I::IntoIter: ExactSizeIterator,
    I::Item: AsRef<[u8]>,
{
    let path = path.as_ref();
    let frames = frames.into_iter();
    let n = frames.len();
    if n == 0 {
        return Err(ReportError::input(path, "an animation needs at least one frame"));
    }
    let count = u32::try_from(n).map_err(|_| ReportError::input(path, format!("{n} frames is too many for APNG")))?;
    let frame_len = check_size(
        path,
        width,
        height,
        format.channels(),
        (width as usize) * (height as usize) * format.channels(),
    )?;
    let delay = frame_delay(path, fps)?;
    let srgb = format != PixelFormat::Gray8;
    let mut checked = frames.enumerate().map(|(k, f)| {
        let bytes = f.as_ref();
        if bytes.len() != frame_len {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "frame {k} has {} bytes, expected {frame_len} ({width}×{height}×{})",
                    bytes.len(),
                    format.channels()
                ),
            ));
        }
        Ok(Cow::Owned(bytes.to_vec()))
    });
    atomic_write_as(path, "APNG encoding", |w| {
        encode_png(
            w,
            width,
            height,
            format,
            srgb,
            Some(Anim { frames: count, delay }),
            &mut checked,
        )
    })
}

/// Encodes an MP4 (H.264 if the ffmpeg build has it, yuv420p, sides padded to even) from numbered
/// image files matching `input_pattern` (ffmpeg's syntax, e.g. `frames/frame_%05d.png`) at
/// `fps`, if `ffmpeg` is on PATH. Returns `Ok(false)` without writing anything when ffmpeg is not
/// found, `Ok(true)` when the MP4 was written.
pub fn write_mp4_if_ffmpeg(path: impl AsRef<Path>, input_pattern: impl AsRef<Path>, fps: f64) -> Result<bool> {
    write_mp4_with(OsStr::new("ffmpeg"), path, input_pattern, fps)
}

/// [`write_mp4_if_ffmpeg`] with an explicit ffmpeg program (name on PATH or path).
pub fn write_mp4_with(
    program: &OsStr,
    path: impl AsRef<Path>,
    input_pattern: impl AsRef<Path>,
    fps: f64,
) -> Result<bool> {
    let path = path.as_ref();
    frame_delay(path, fps)?;
    let file = AtomicFile::create(path)?;
    let output = Command::new(program)
        .args([
            "-nostdin",
            "-y",
            "-loglevel",
            "error",
            "-framerate",
            &format!("{fps}"),
            "-i",
        ])
        .arg(input_pattern.as_ref())
        .args([
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-pix_fmt",
            "yuv420p",
            "-map_metadata",
            "-1",
            "-fflags",
            "+bitexact",
            "-flags:v",
            "+bitexact",
            "-f",
            "mp4",
        ])
        .arg(file.temp_path())
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output();
    let output = match output {
        Ok(o) => o,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(false),
        Err(source) => {
            return Err(ReportError::Write {
                path: path.to_path_buf(),
                what: "starting ffmpeg",
                source,
            })
        }
    };
    if !output.status.success() {
        let err = String::from_utf8_lossy(&output.stderr);
        let tail: String = err
            .chars()
            .rev()
            .take(2000)
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect();
        return Err(ReportError::External {
            path: path.to_path_buf(),
            program: program.to_string_lossy().into_owned(),
            status: output.status.to_string(),
            stderr: tail.trim().to_string(),
        });
    }
    file.commit()?;
    Ok(true)
}
