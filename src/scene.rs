//! The scene file (TOML): what to read, how smoke dims light, where the observer stands, how
//! rays are cast, which frames to render and what to write. Parsed with serde and checked once
//! into a [`Plan`]; nothing downstream re-checks.
//!
//! Units are in the key names (`mass_extinction_m2_per_g`, `viewport_distance_m`); inside,
//! everything is SI (m²/kg). Relative paths are relative to the scene file.
use crate::error::SceneError;
use serde::Deserialize;
use sightline_field::SurfaceClass;
use sightline_render::camera::{Aim, Camera, Viewport};
use sightline_render::compose::{Palette, Rgb, Sign};
use sightline_render::optics::{Optics, Preset};
use sightline_render::traverse::Method;
use std::path::{Path, PathBuf};

/// The scene file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// What to read.
    pub data: DataSection,
    /// Smoke optics.
    #[serde(default)]
    pub optics: OpticsSection,
    /// The observer.
    pub camera: CameraSection,
    /// Ray casting.
    #[serde(default)]
    pub trace: TraceSection,
    /// Which frames.
    #[serde(default)]
    pub frames: FramesSection,
    /// What to write.
    #[serde(default)]
    pub output: OutputSection,
    /// The clear scene's look.
    #[serde(default)]
    pub scene: LookSection,
    /// Exit signs: emissive rectangles, drawn in the clear scene and tracked as targets.
    #[serde(default)]
    pub sign: Vec<SignSection>,
    /// Other targets whose visibility is tracked (doors, windows): not drawn.
    #[serde(default)]
    pub target: Vec<SignSection>,
    /// Figures for reports.
    #[serde(default)]
    pub figures: FiguresSection,
    /// Floor maps: from where can a target be seen?
    #[serde(default)]
    pub map: Vec<MapSection>,
}

/// `[[map]]`: a horizontal grid of observer points looking at one target.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSection {
    /// Name (file names use it).
    pub name: String,
    /// Name of a `[[sign]]` or `[[target]]`.
    pub target: String,
    /// Eye height of the observers (m, absolute z).
    pub z_m: f64,
    /// Point spacing (m).
    pub spacing_m: Option<f64>,
    /// Lower corner of the mapped area `[x, y]` (m); default the domain's.
    pub min_xy: Option<[f64; 2]>,
    /// Upper corner `[x, y]` (m); default the domain's.
    pub max_xy: Option<[f64; 2]>,
}

/// A validated map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapSpec {
    /// Name.
    pub name: String,
    /// Target name.
    pub target: String,
    /// Eye height (m).
    pub z_m: f64,
    /// Spacing (m).
    pub spacing_m: f64,
    /// Lower corner (m).
    pub min_xy: Option<[f64; 2]>,
    /// Upper corner (m).
    pub max_xy: Option<[f64; 2]>,
}

/// `[data]`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataSection {
    /// A `.smv` file, an OpenFOAM case folder, or a VTK file or series.
    pub path: PathBuf,
    /// Smoke quantity to use (label or its suffix, case-insensitive), when several exist.
    pub quantity: Option<String>,
    /// Force a source kind: `slice3d`, `smoke3d-density`, `smoke3d`, `plot3d`.
    pub source: Option<String>,
    /// Treat meshes whose data files are missing as smoke-free (with a warning).
    #[serde(default)]
    pub missing_mesh_as_clear: bool,
    /// Per-patch overrides of what a ray does: `{ doors = "opening", walls = "wall" }`.
    #[serde(default)]
    pub patches: std::collections::BTreeMap<String, String>,
}

/// `[optics]`
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpticsSection {
    /// `polystyrene`, `fds-default` or `universal`.
    pub preset: Option<String>,
    /// α_m, m²/g.
    pub mass_extinction_m2_per_g: Option<f64>,
    /// Y_s, g/g.
    pub soot_yield: Option<f64>,
    /// δ_m, m²/g.
    pub mass_optical_density_m2_per_g: Option<f64>,
    /// OpenFOAM/VTK: the density field's name (default `rho`).
    pub density: Option<String>,
    /// OpenFOAM/VTK: the soot mass fraction field's name (default `Ysoot`).
    pub soot_mass_fraction: Option<String>,
    /// OpenFOAM/VTK: an extinction coefficient field (1/m) to use directly.
    pub extinction: Option<String>,
    /// OpenFOAM/VTK: a soot density field (kg/m³).
    pub soot_density: Option<String>,
}

/// `[camera]`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSection {
    /// Eye position (m).
    pub eye: [f64; 3],
    /// Point looked at (m); or give `direction`.
    pub look_at: Option<[f64; 3]>,
    /// View direction; or give `look_at`.
    pub direction: Option<[f64; 3]>,
    /// Image up (default +z).
    pub up: Option<[f64; 3]>,
    /// Eye-to-viewport distance (m), with width and height.
    pub viewport_distance_m: Option<f64>,
    /// Viewport width (m).
    pub viewport_width_m: Option<f64>,
    /// Viewport height (m).
    pub viewport_height_m: Option<f64>,
    /// Vertical field of view (degrees), instead of a viewport.
    pub vertical_fov_deg: Option<f64>,
    /// `[width, height]` in pixels.
    pub resolution: [usize; 2],
}

/// `[trace]`
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TraceSection {
    /// `exact` (default) or `fixed-step`.
    pub method: Option<String>,
    /// Step for `fixed-step` (m); default half the smallest cell.
    pub step_m: Option<f64>,
}

/// `[frames]`
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FramesSection {
    /// First time (s).
    pub start_s: Option<f64>,
    /// Last time (s).
    pub end_s: Option<f64>,
    /// Take every n-th frame of the range.
    pub stride: Option<usize>,
    /// Explicit times (s); the nearest frame is taken (or interpolated).
    pub times_s: Option<Vec<f64>>,
    /// Interpolate linearly in time between the two frames around each requested time.
    #[serde(default)]
    pub interpolate: bool,
}

/// `[output]`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Output folder (default `out`).
    #[serde(default = "default_out")]
    pub dir: PathBuf,
    /// Opacity at or above which a pixel counts as obscured.
    #[serde(default = "default_threshold")]
    pub obscured_threshold: f64,
    /// Per-frame `optical_depth_NNNN.npy` and `opacity_NNNN.npy`.
    #[serde(default = "yes")]
    pub arrays: bool,
    /// Per-frame `opacity_NNNN.png`, `smoke_NNNN.png` (mask) and `view_NNNN.png` (composited).
    #[serde(default = "yes")]
    pub images: bool,
    /// Animation: `apng` (default) or `none`. MP4 is added when ffmpeg is on PATH.
    #[serde(default = "default_animation")]
    pub animation: String,
    /// Frames per second of the animation.
    #[serde(default = "default_fps")]
    pub fps: u32,
    /// Save the ray table and reuse it when camera, mesh and method are unchanged.
    #[serde(default = "yes")]
    pub reuse_table: bool,
    /// C of the line-of-sight visibility: `visibility_distance_NNNN.npy` gives, per pixel, the
    /// distance at which τ reaches C (3 for light-reflecting, 8 for light-emitting objects).
    #[serde(default = "default_visibility_factor")]
    pub visibility_factor: f64,
}

fn default_visibility_factor() -> f64 {
    3.0
}

fn default_out() -> PathBuf {
    PathBuf::from("out")
}
fn default_threshold() -> f64 {
    0.5
}
fn yes() -> bool {
    true
}
fn default_animation() -> String {
    "apng".into()
}
fn default_fps() -> u32 {
    4
}

impl Default for OutputSection {
    fn default() -> Self {
        OutputSection {
            dir: default_out(),
            obscured_threshold: default_threshold(),
            arrays: true,
            images: true,
            animation: default_animation(),
            fps: default_fps(),
            reuse_table: true,
            visibility_factor: default_visibility_factor(),
        }
    }
}

/// `[scene]`: the clear scene's colours (linear RGB 0..1).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LookSection {
    /// Draw edge lines (default true).
    pub edges: Option<bool>,
    /// Wall colour.
    pub wall: Option<Rgb>,
    /// Floor colour.
    pub floor: Option<Rgb>,
    /// Ceiling colour.
    pub ceiling: Option<Rgb>,
    /// Obstruction colour.
    pub obstruction: Option<Rgb>,
    /// Opening colour.
    pub opening: Option<Rgb>,
    /// Smoke colour.
    pub smoke: Option<Rgb>,
    /// Per surface (patch, obstruction or vent name) colours.
    #[serde(default)]
    pub colours: std::collections::BTreeMap<String, Rgb>,
}

/// `[[sign]]`: an emissive rectangle, e.g. an exit sign.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SignSection {
    /// Name.
    pub name: String,
    /// Centre (m).
    pub centre: [f64; 3],
    /// Width (m), along `width_direction`.
    pub width_m: f64,
    /// Height (m), along z.
    pub height_m: f64,
    /// Horizontal direction of the sign's width.
    pub width_direction: [f64; 3],
    /// Colour (default exit-sign green); signs only.
    pub colour: Option<Rgb>,
    /// Visibility constant C of S = C/K: a target counts as visible while its mean optical
    /// depth τ ≤ C. Default 8 for signs (light-emitting), 3 for targets (light-reflecting).
    pub visibility_factor: Option<f64>,
}

/// `[figures]`
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FiguresSection {
    /// Times (s) of the frames in the grid figure (nearest frame each).
    pub grid_times_s: Option<Vec<f64>>,
    /// Times (s) of mid-plane contour figures of the smoke field.
    pub contour_times_s: Option<Vec<f64>>,
    /// The contour plane: `[axis, coordinate_m]` with axis "x", "y" or "z"; default the y mid-plane.
    pub contour_plane: Option<(String, f64)>,
    /// A folder (relative to the scene file) that also receives copies of the figures
    /// (clear scene, grid, λ plot, opacity plot, contours), e.g. the README's gallery.
    pub gallery_dir: Option<PathBuf>,
}

/// Which frames to render, before the source's times are known.
#[derive(Debug, Clone, PartialEq)]
pub enum FrameSpec {
    /// A time range with a stride.
    Range {
        /// First time (s).
        start_s: f64,
        /// Last time (s).
        end_s: f64,
        /// Every n-th frame.
        stride: usize,
    },
    /// Explicit times.
    Times {
        /// Times (s).
        times_s: Vec<f64>,
        /// Interpolate between frames instead of taking the nearest.
        interpolate: bool,
    },
}

/// Which data source a run forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SourceChoice {
    /// FDS 3-D slice.
    Slice3d,
    /// FDS `.s3dd`.
    Smoke3dDensity,
    /// FDS `.s3d`.
    Smoke3d,
    /// FDS Plot3D.
    Plot3d,
}

/// Animation format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Animation {
    /// Animated PNG (plays in browsers; lossless).
    Apng,
    /// None.
    None,
}

/// A validated scene: everything a run needs, in SI units.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The scene file.
    pub scene_path: PathBuf,
    /// Resolved data path.
    pub data_path: PathBuf,
    /// Quantity asked for.
    pub quantity: Option<String>,
    /// Source kind forced.
    pub source: Option<SourceChoice>,
    /// Missing meshes are smoke-free.
    pub missing_mesh_as_clear: bool,
    /// Patch overrides.
    pub patch_classes: Vec<(String, SurfaceClass)>,
    /// Field names for unstructured inputs: density, soot mass fraction, extinction, soot density.
    pub field_names: FieldNames,
    /// Optics.
    pub optics: Optics,
    /// Camera.
    pub camera: Camera,
    /// Method.
    pub method: Method,
    /// Frames.
    pub frames: FrameSpec,
    /// Output folder.
    pub out_dir: PathBuf,
    /// Obscuration threshold.
    pub obscured_threshold: f64,
    /// Write arrays.
    pub arrays: bool,
    /// Write images.
    pub images: bool,
    /// Animation.
    pub animation: Animation,
    /// Animation frame rate.
    pub fps: u32,
    /// Reuse a saved ray table.
    pub reuse_table: bool,
    /// C of the line-of-sight visibility distance.
    pub visibility_factor: f64,
    /// Clear-scene colours.
    pub palette: Palette,
    /// Per-surface colour names, resolved against the domain later.
    pub surface_colours: Vec<(String, Rgb)>,
    /// Signs (drawn).
    pub signs: Vec<Sign>,
    /// Every tracked target: the signs first, then the `[[target]]` entries, with their C.
    pub targets: Vec<(Sign, f64)>,
    /// Grid figure times.
    pub grid_times_s: Vec<f64>,
    /// Contour figure times.
    pub contour_times_s: Vec<f64>,
    /// Contour plane (axis 0..3, coordinate m); `None` = y mid-plane.
    pub contour_plane: Option<(usize, f64)>,
    /// Folder receiving copies of the figures.
    pub gallery_dir: Option<PathBuf>,
    /// Floor maps.
    pub maps: Vec<MapSpec>,
}

/// Field names used by unstructured readers.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldNames {
    /// Density field (`rho`).
    pub density: String,
    /// Soot mass fraction field (`Ysoot`).
    pub soot_mass_fraction: String,
    /// Extinction field, if used directly.
    pub extinction: Option<String>,
    /// Soot density field, if used directly.
    pub soot_density: Option<String>,
}

fn bad(path: &Path, key: &str, message: impl Into<String>) -> SceneError {
    SceneError::Value {
        path: path.to_path_buf(),
        key: key.to_string(),
        message: message.into(),
    }
}

fn colour(path: &Path, key: &str, c: Rgb) -> Result<Rgb, SceneError> {
    if c.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)) {
        Ok(c)
    } else {
        Err(bad(path, key, format!("colour components must be in 0..1, got {c:?}")))
    }
}

impl Plan {
    /// Reads and validates a scene file.
    pub fn from_file(path: &Path) -> Result<Plan, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Plan::from_str(&text, path)
    }

    /// Validates scene text; `path` locates relative paths and names the file in errors.
    pub fn from_str(text: &str, path: &Path) -> Result<Plan, SceneError> {
        let file: SceneFile = toml::from_str(text).map_err(|e| SceneError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        let resolve = |p: &Path| if p.is_absolute() { p.to_path_buf() } else { base.join(p) };

        // [data]
        let source = match file.data.source.as_deref() {
            None => None,
            Some("slice3d") => Some(SourceChoice::Slice3d),
            Some("smoke3d-density") => Some(SourceChoice::Smoke3dDensity),
            Some("smoke3d") => Some(SourceChoice::Smoke3d),
            Some("plot3d") => Some(SourceChoice::Plot3d),
            Some(other) => {
                return Err(bad(
                    path,
                    "data.source",
                    format!("unknown source '{other}'; use slice3d, smoke3d-density, smoke3d or plot3d"),
                ))
            }
        };
        let mut patch_classes = Vec::new();
        for (name, class) in &file.data.patches {
            let c = match class.as_str() {
                "wall" => SurfaceClass::Wall,
                "opening" => SurfaceClass::Opening,
                "obstruction" => SurfaceClass::Obstruction,
                other => {
                    return Err(bad(
                        path,
                        &format!("data.patches.{name}"),
                        format!("unknown class '{other}'; use wall or opening"),
                    ))
                }
            };
            patch_classes.push((name.clone(), c));
        }

        // [optics]
        let o = &file.optics;
        let mut optics = match o.preset.as_deref() {
            Some(name) => Preset::from_name(name)
                .ok_or_else(|| {
                    bad(
                        path,
                        "optics.preset",
                        format!("unknown preset '{name}'; use one of {}", Preset::NAMES.join(", ")),
                    )
                })?
                .optics(),
            None => Preset::FdsDefault.optics(),
        };
        if o.preset.is_some() && o.mass_extinction_m2_per_g.is_some() {
            return Err(bad(
                path,
                "optics",
                "give either preset or mass_extinction_m2_per_g, not both",
            ));
        }
        if let Some(am) = o.mass_extinction_m2_per_g {
            optics.mass_extinction_m2_per_kg = am * 1000.0;
        }
        if let Some(y) = o.soot_yield {
            optics.soot_yield = Some(y);
        }
        if let Some(d) = o.mass_optical_density_m2_per_g {
            optics.mass_optical_density_m2_per_kg = Some(d * 1000.0);
        }
        let optics = optics.validated().map_err(|e| bad(path, "optics", e.to_string()))?;
        let field_names = FieldNames {
            density: o.density.clone().unwrap_or_else(|| "rho".into()),
            soot_mass_fraction: o.soot_mass_fraction.clone().unwrap_or_else(|| "Ysoot".into()),
            extinction: o.extinction.clone(),
            soot_density: o.soot_density.clone(),
        };

        // [camera]
        let c = &file.camera;
        let aim = match (c.look_at, c.direction) {
            (Some(p), None) => Aim::LookAt(p),
            (None, Some(d)) => Aim::Direction(d),
            _ => return Err(bad(path, "camera", "give exactly one of look_at and direction")),
        };
        let viewport = match (
            c.viewport_distance_m,
            c.viewport_width_m,
            c.viewport_height_m,
            c.vertical_fov_deg,
        ) {
            (Some(distance_m), Some(width_m), Some(height_m), None) => Viewport::Plane {
                distance_m,
                width_m,
                height_m,
            },
            (None, None, None, Some(degrees)) => Viewport::VerticalFov { degrees },
            (None, None, None, None) => Viewport::Plane {
                distance_m: 1.0,
                width_m: 2.4,
                height_m: 1.6,
            },
            _ => return Err(bad(
                path,
                "camera",
                "give viewport_distance_m, viewport_width_m and viewport_height_m together, or vertical_fov_deg alone",
            )),
        };
        let camera = Camera::new(c.eye, aim, c.up.unwrap_or([0.0, 0.0, 1.0]), viewport, c.resolution).map_err(|e| {
            use sightline_render::camera::CameraError as E;
            let key = match &e {
                E::NotFinite("eye") => "camera.eye".to_string(),
                E::NotFinite("look_at") => "camera.look_at".to_string(),
                E::NotFinite("direction") => "camera.direction".to_string(),
                E::NotFinite("up") | E::BadUp => "camera.up".to_string(),
                E::NoDirection => "camera.look_at".to_string(),
                E::BadResolution { .. } => "camera.resolution".to_string(),
                E::NotFinite(_) | E::BadViewport(_) => "camera viewport".to_string(),
            };
            bad(path, &key, e.to_string())
        })?;

        // [trace]
        let method = match file.trace.method.as_deref().unwrap_or("exact") {
            "exact" => {
                if file.trace.step_m.is_some() {
                    return Err(bad(
                        path,
                        "trace.step_m",
                        "step_m applies only to method = \"fixed-step\"",
                    ));
                }
                Method::Exact
            }
            "fixed-step" => {
                if let Some(s) = file.trace.step_m {
                    if !(s.is_finite() && s > 0.0) {
                        return Err(bad(
                            path,
                            "trace.step_m",
                            format!("must be a positive length in m, got {s}"),
                        ));
                    }
                }
                Method::FixedStep {
                    step_m: file.trace.step_m,
                }
            }
            other => {
                return Err(bad(
                    path,
                    "trace.method",
                    format!("unknown method '{other}'; use exact or fixed-step"),
                ))
            }
        };

        // [frames]
        let f = &file.frames;
        let frames = match &f.times_s {
            Some(times) => {
                if f.start_s.is_some() || f.end_s.is_some() || f.stride.is_some() {
                    return Err(bad(
                        path,
                        "frames",
                        "give times_s or a range (start_s, end_s, stride), not both",
                    ));
                }
                if times.is_empty() || times.iter().any(|t| !t.is_finite()) {
                    return Err(bad(path, "frames.times_s", "needs at least one finite time"));
                }
                FrameSpec::Times {
                    times_s: times.clone(),
                    interpolate: f.interpolate,
                }
            }
            None => {
                let start_s = f.start_s.unwrap_or(f64::NEG_INFINITY);
                let end_s = f.end_s.unwrap_or(f64::INFINITY);
                if start_s.is_nan() || end_s.is_nan() || start_s > end_s {
                    return Err(bad(
                        path,
                        "frames",
                        format!("start_s ({start_s}) must not exceed end_s ({end_s})"),
                    ));
                }
                let stride = f.stride.unwrap_or(1);
                if stride == 0 {
                    return Err(bad(path, "frames.stride", "must be at least 1"));
                }
                if f.interpolate {
                    return Err(bad(path, "frames.interpolate", "applies only with times_s"));
                }
                FrameSpec::Range { start_s, end_s, stride }
            }
        };

        // [output]
        let out = &file.output;
        if !(out.obscured_threshold.is_finite() && out.obscured_threshold > 0.0 && out.obscured_threshold <= 1.0) {
            return Err(bad(
                path,
                "output.obscured_threshold",
                format!("must be in (0, 1], got {}", out.obscured_threshold),
            ));
        }
        let animation = match out.animation.as_str() {
            "apng" => Animation::Apng,
            "none" => Animation::None,
            other => {
                return Err(bad(
                    path,
                    "output.animation",
                    format!("unknown animation '{other}'; use apng or none"),
                ))
            }
        };
        if !(out.visibility_factor.is_finite() && out.visibility_factor > 0.0) {
            return Err(bad(
                path,
                "output.visibility_factor",
                format!("must be positive, got {}", out.visibility_factor),
            ));
        }
        if out.fps == 0 || out.fps > 120 {
            return Err(bad(path, "output.fps", "must be 1..120"));
        }

        // [scene]
        let s = &file.scene;
        let mut palette = Palette::default();
        for (key, slot, value) in [
            ("scene.wall", &mut palette.wall, s.wall),
            ("scene.floor", &mut palette.floor, s.floor),
            ("scene.ceiling", &mut palette.ceiling, s.ceiling),
            ("scene.obstruction", &mut palette.obstruction, s.obstruction),
            ("scene.opening", &mut palette.opening, s.opening),
            ("scene.smoke", &mut palette.smoke, s.smoke),
        ] {
            if let Some(v) = value {
                *slot = colour(path, key, v)?;
            }
        }
        if s.edges == Some(false) {
            palette.edges = None;
        }
        let mut surface_colours = Vec::new();
        for (name, c) in &s.colours {
            surface_colours.push((name.clone(), colour(path, &format!("scene.colours.{name}"), *c)?));
        }

        // [[sign]] and [[target]]
        let mut signs = Vec::new();
        let mut targets = Vec::new();
        for (table, entries, default_c) in [("sign", &file.sign, 8.0), ("target", &file.target, 3.0)] {
            for (i, sg) in entries.iter().enumerate() {
                let key = format!("{table}[{i}] ({})", sg.name);
                let d = sg.width_direction;
                let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                if !(n.is_finite() && n > 0.0) || d[2].abs() > 1e-9 * n {
                    return Err(bad(path, &key, "width_direction must be a non-zero horizontal vector"));
                }
                if !(sg.width_m > 0.0 && sg.height_m > 0.0 && sg.width_m.is_finite() && sg.height_m.is_finite()) {
                    return Err(bad(path, &key, "width_m and height_m must be positive"));
                }
                if sg.centre.iter().any(|v| !v.is_finite()) {
                    return Err(bad(path, &key, "centre must be finite"));
                }
                let c = sg.visibility_factor.unwrap_or(default_c);
                if !(c.is_finite() && c > 0.0) {
                    return Err(bad(path, &key, "visibility_factor must be positive"));
                }
                let u = [d[0] / n * sg.width_m, d[1] / n * sg.width_m, 0.0];
                let v = [0.0, 0.0, sg.height_m];
                let corner = [
                    sg.centre[0] - 0.5 * u[0],
                    sg.centre[1] - 0.5 * u[1],
                    sg.centre[2] - 0.5 * v[2],
                ];
                let col = colour(path, &key, sg.colour.unwrap_or([0.0, 0.8, 0.2]))?;
                let rect = Sign {
                    name: sg.name.clone(),
                    corner,
                    edge_u: u,
                    edge_v: v,
                    colour: col,
                };
                if table == "sign" {
                    signs.push(rect.clone());
                }
                targets.push((rect, c));
            }
        }

        // [figures]
        let fig = &file.figures;
        let contour_plane = match &fig.contour_plane {
            None => None,
            Some((axis, coord)) => {
                let a = match axis.as_str() {
                    "x" => 0,
                    "y" => 1,
                    "z" => 2,
                    other => {
                        return Err(bad(
                            path,
                            "figures.contour_plane",
                            format!("axis must be x, y or z, got '{other}'"),
                        ))
                    }
                };
                if !coord.is_finite() {
                    return Err(bad(path, "figures.contour_plane", "coordinate must be finite"));
                }
                Some((a, *coord))
            }
        };
        // [[map]]
        let mut maps = Vec::new();
        for (i, m) in file.map.iter().enumerate() {
            let key = format!("map[{i}] ({})", m.name);
            let spacing_m = m.spacing_m.unwrap_or(0.5);
            if !(spacing_m.is_finite() && spacing_m > 0.0 && m.z_m.is_finite()) {
                return Err(bad(path, &key, "spacing_m must be positive and z_m finite"));
            }
            if let (Some(a), Some(b)) = (m.min_xy, m.max_xy) {
                if !(a[0] < b[0] && a[1] < b[1]) {
                    return Err(bad(path, &key, "min_xy must be below max_xy in x and y"));
                }
            }
            if !targets.iter().any(|(t, _): &(Sign, f64)| t.name == m.target) {
                return Err(bad(
                    path,
                    &key,
                    format!("target '{}' is not a [[sign]] or [[target]] of the scene", m.target),
                ));
            }
            if maps
                .iter()
                .any(|o: &MapSpec| crate::maps::slug(&o.name) == crate::maps::slug(&m.name))
            {
                return Err(bad(path, &key, "two maps with the same name"));
            }
            maps.push(MapSpec {
                name: m.name.clone(),
                target: m.target.clone(),
                z_m: m.z_m,
                spacing_m,
                min_xy: m.min_xy,
                max_xy: m.max_xy,
            });
        }
        Ok(Plan {
            maps,
            scene_path: path.to_path_buf(),
            data_path: resolve(&file.data.path),
            quantity: file.data.quantity.clone(),
            source,
            missing_mesh_as_clear: file.data.missing_mesh_as_clear,
            patch_classes,
            field_names,
            optics,
            camera,
            method,
            frames,
            out_dir: resolve(&out.dir),
            obscured_threshold: out.obscured_threshold,
            arrays: out.arrays,
            images: out.images,
            animation,
            fps: out.fps,
            reuse_table: out.reuse_table,
            visibility_factor: out.visibility_factor,
            palette,
            surface_colours,
            signs,
            targets,
            grid_times_s: fig.grid_times_s.clone().unwrap_or_default(),
            contour_times_s: fig.contour_times_s.clone().unwrap_or_default(),
            contour_plane,
            gallery_dir: fig.gallery_dir.as_deref().map(resolve),
        })
    }
}
