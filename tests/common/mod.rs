//! Helpers shared by the CLI tests: scene files around the shipped room-fire example.
#![allow(dead_code)]
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The shipped example's data folder.
pub fn room_fire_data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/room_fire/data")
}

/// A scene on the shipped room fire, with `extra` TOML appended inside the given sections.
pub fn room_fire_scene(dir: &Path, out: &str, frames: &str, extra_output: &str) -> PathBuf {
    let text = format!(
        r#"[data]
path = "{data}"

[optics]
preset = "polystyrene"

[camera]
eye = [0.5, 15.0, 2.0]
look_at = [30.0, 15.0, 2.0]
up = [0.0, 0.0, 1.0]
viewport_distance_m = 1.0
viewport_width_m = 2.4
viewport_height_m = 1.6
resolution = [60, 40]

[frames]
{frames}

[output]
dir = "{out}"
{extra_output}
"#,
        data = room_fire_data().display()
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs the binary.
pub fn sightline(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sightline"))
        .args(args)
        .output()
        .unwrap()
}

/// All files under `dir` (relative names, sorted), with their bytes.
pub fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.path().is_file())
        .map(|e| {
            (
                e.file_name().to_string_lossy().to_string(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

use sightline_field::{Domain, Location, MultiMesh, SmokeFrame, SmokeQuantity};
use sightline_input::{Case, FrameReader, InputError, SolidEvent, SourceInfo, SourceKind};

/// A smoke source whose frame `i` is `f(i)`.
pub struct FnReader<F> {
    info: SourceInfo,
    f: F,
}

impl<F: Fn(usize) -> SmokeFrame + Send + Sync> FrameReader for FnReader<F> {
    fn info(&self) -> &SourceInfo {
        &self.info
    }
    fn read(&self, index: usize) -> Result<SmokeFrame, InputError> {
        Ok((self.f)(index))
    }
}

/// An in-memory case on `mesh` with cell data of `quantity` at `times`, frame `i` being `f(i)`.
pub fn synthetic_case(
    mesh: MultiMesh,
    quantity: SmokeQuantity,
    times: Vec<f64>,
    solid_events: Vec<SolidEvent>,
    f: impl Fn(usize) -> SmokeFrame + Send + Sync + 'static,
) -> Case {
    synthetic_case_at(mesh, Location::Cell, quantity, times, solid_events, f)
}

/// [`synthetic_case`] with the data at `location` (cells or nodes).
pub fn synthetic_case_at(
    mesh: MultiMesh,
    location: Location,
    quantity: SmokeQuantity,
    times: Vec<f64>,
    solid_events: Vec<SolidEvent>,
    f: impl Fn(usize) -> SmokeFrame + Send + Sync + 'static,
) -> Case {
    let info = SourceInfo {
        label: quantity.name().to_uppercase(),
        units: String::new(),
        quantity,
        location,
        kind: SourceKind::FdsSlice3d,
        times,
        files: vec![],
    };
    Case {
        domain: Domain::Rectilinear(mesh),
        sources: vec![Box::new(FnReader { info, f })],
        warnings: vec![],
        format: "synthetic".into(),
        solid_events,
    }
}

/// Values of a float32 NPY file.
pub fn npy_f32(path: &Path) -> Vec<f32> {
    let b = std::fs::read(path).unwrap();
    let n = u16::from_le_bytes([b[8], b[9]]) as usize;
    b[10 + n..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}
