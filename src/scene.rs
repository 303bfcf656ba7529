//! The scene file (TOML): the front-end that fills a [`Plan`] of `sightline-job`. Parsed with
//! serde (unknown keys and wrong types are errors naming the key and line), converted section by
//! section into the plan's typed SI values, then checked once by [`Plan::check`].
//!
//! Units are in the key names (`mass_extinction_m2_per_g`, `viewport_distance_m`); inside,
//! everything is SI (m²/kg). Relative paths are relative to the scene file.
use crate::error::SceneError;
use serde::Deserialize;
use sightline_field::SurfaceClass;
use sightline_job::{
    Animation, BeamSpec, CameraSpec, DataSpec, Facing, FieldNames, FiguresSpec, FrameSpec, JobError, Look, MapSpec,
    NamedCamera, OutputSpec, Plan, RouteSpec, SourceChoice, TargetSpec,
};
use sightline_render::compose::{Palette, Rgb};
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
    /// The observers: one `[camera]`, or several `[[camera]]` sections, each with a `name`.
    #[serde(default, deserialize_with = "one_or_many")]
    pub camera: Vec<CameraSpec>,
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
    /// Routes: waypoints walked at eye height, looking for signs.
    #[serde(default)]
    pub route: Vec<RouteSection>,
    /// Beams between two points, as FDS's beam detector (PATH OBSCURATION).
    #[serde(default)]
    pub beam: Vec<BeamSection>,
}

/// `[[route]]`: waypoints at eye height and the signs looked for along them.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RouteSection {
    /// Name.
    pub name: String,
    /// Waypoints `[[x, y], …]` (m).
    pub waypoints: Vec<[f64; 2]>,
    /// Names of `[[sign]]`s or `[[target]]`s.
    pub targets: Vec<String>,
    /// Eye height (m, absolute z).
    pub z_m: f64,
    /// Spacing of the points along the route (m, default 0.25).
    pub spacing_m: Option<f64>,
}

/// `[[beam]]`: a straight line between two points.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamSection {
    /// Name.
    pub name: String,
    /// One end (m).
    pub from: [f64; 3],
    /// The other end (m).
    pub to: [f64; 3],
}

/// `[[map]]`: a horizontal grid of observer points looking at one or more targets.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSection {
    /// Name (file names use it).
    pub name: String,
    /// Name of a `[[sign]]` or `[[target]]` (or give `targets`).
    pub target: Option<String>,
    /// Names of `[[sign]]`s or `[[target]]`s: a point sees the map if it sees any of them.
    pub targets: Option<Vec<String>>,
    /// Eye height of the observers (m, absolute z).
    pub z_m: f64,
    /// Point spacing (m).
    pub spacing_m: Option<f64>,
    /// Lower corner of the mapped area `[x, y]` (m); default the domain's.
    pub min_xy: Option<[f64; 2]>,
    /// Upper corner `[x, y]` (m); default the domain's.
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
    /// Force a source kind: `slice3d`, `slice2d`, `smoke3d-density`, `smoke3d`, `plot3d`.
    pub source: Option<String>,
    /// With `source = "slice2d"`: a height (m) inside the layer of the plane to use.
    pub slice_z_m: Option<f64>,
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
    /// Float arrays with a time axis: `optical_depth.npy`, `opacity.npy`,
    /// `visibility_distance.npy` (T×H×W) and `map_<name>.npy` (T×ny×nx).
    #[serde(default = "yes")]
    pub arrays: bool,
    /// Also one NPY file per frame (`optical_depth_NNNN.npy`, …), as sightline wrote before.
    #[serde(default)]
    pub per_frame_arrays: bool,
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
    /// Save the frames' decoded extinction (`frames_cache.bin`) and reuse it while inputs,
    /// frames and optics are unchanged.
    #[serde(default = "yes")]
    pub cache_frames: bool,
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
            per_frame_arrays: false,
            images: true,
            animation: default_animation(),
            fps: default_fps(),
            reuse_table: true,
            cache_frames: true,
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
    /// The direction the face looks: seen at angle θ to it while τ ≤ C·cos θ; default: every way.
    pub normal: Option<[f64; 3]>,
    /// The largest reading distance head-on (m), shortened by cos θ (fdsvismap uses 30).
    pub max_distance_m: Option<f64>,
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

/// Reads and validates a scene file.
pub fn plan_from_file(path: &Path) -> Result<Plan, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    plan_from_str(&text, path)
}

/// Validates scene text; `path` locates relative paths and names the file in errors.
pub fn plan_from_str(text: &str, path: &Path) -> Result<Plan, SceneError> {
    let file: SceneFile = toml::from_str(text).map_err(|e| SceneError::Parse {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let base = path.parent().unwrap_or(Path::new("."));
    let resolve = |p: &Path| if p.is_absolute() { p.to_path_buf() } else { base.join(p) };
    let bad = |key: &str, message: String| SceneError::Value {
        path: path.to_path_buf(),
        key: key.to_string(),
        message,
    };
    let cameras = cameras(&file.camera).map_err(|(k, m)| bad(&k, m))?;
    // A scene of maps, routes or beams alone needs no camera (`Plan::check` says what is needed).
    let mut plan = match cameras.first() {
        Some(first) => Plan::new(resolve(&file.data.path), first.camera),
        None => Plan::camera_free(resolve(&file.data.path)),
    };
    plan.cameras = cameras;
    plan.origin = Some(path.to_path_buf());
    plan.data = data(&file.data, &file.optics, plan.data.path.clone()).map_err(|(k, m)| bad(&k, m))?;
    plan.optics = optics(&file.optics).map_err(|(k, m)| bad(&k, m))?;
    plan.method = trace(&file.trace).map_err(|(k, m)| bad(&k, m))?;
    plan.frames = frames(&file.frames).map_err(|(k, m)| bad(&k, m))?;
    plan.output = output(&file.output, resolve(&file.output.dir)).map_err(|(k, m)| bad(&k, m))?;
    plan.look = look(&file.scene);
    plan.targets = targets(&file.sign, &file.target).map_err(|(k, m)| bad(&k, m))?;
    plan.maps = maps(&file.map).map_err(|(k, m)| bad(&k, m))?;
    plan.routes = routes(&file.route);
    plan.beams = beams(&file.beam);
    plan.figures = figures(&file.figures, resolve).map_err(|(k, m)| bad(&k, m))?;
    plan.check().map_err(|e| match e {
        JobError::Setting { key, message, .. } => bad(&key, message),
        other => bad("scene", other.to_string()),
    })?;
    Ok(plan)
}

/// A conversion failure: the key and what is wrong.
type KeyError = (String, String);

fn key_err(key: &str, message: impl Into<String>) -> KeyError {
    (key.to_string(), message.into())
}

/// `[data]` (and the field names of `[optics]`, which choose what the readers look for).
fn data(d: &DataSection, o: &OpticsSection, path: PathBuf) -> Result<DataSpec, KeyError> {
    let source = match d.source.as_deref() {
        None => None,
        Some("slice3d") => Some(SourceChoice::Slice3d),
        Some("slice2d") => Some(SourceChoice::Slice2d { z_m: d.slice_z_m }),
        Some("smoke3d-density") => Some(SourceChoice::Smoke3dDensity),
        Some("smoke3d") => Some(SourceChoice::Smoke3d),
        Some("plot3d") => Some(SourceChoice::Plot3d),
        Some(other) => {
            return Err(key_err(
                "data.source",
                format!("unknown source '{other}'; use slice3d, slice2d, smoke3d-density, smoke3d or plot3d"),
            ))
        }
    };
    if let Some(z) = d.slice_z_m {
        if !z.is_finite() {
            return Err(key_err(
                "data.slice_z_m",
                format!("must be a finite height in m, got {z}"),
            ));
        }
        if !matches!(source, Some(SourceChoice::Slice2d { .. })) {
            return Err(key_err(
                "data.slice_z_m",
                "chooses a 2-D slice's plane: it needs source = \"slice2d\"",
            ));
        }
    }
    let mut patch_classes = Vec::new();
    for (name, class) in &d.patches {
        let c = match class.as_str() {
            "wall" => SurfaceClass::Wall,
            "opening" => SurfaceClass::Opening,
            "obstruction" => SurfaceClass::Obstruction,
            other => {
                return Err(key_err(
                    &format!("data.patches.{name}"),
                    format!("unknown class '{other}'; use wall or opening"),
                ))
            }
        };
        patch_classes.push((name.clone(), c));
    }
    let defaults = FieldNames::default();
    Ok(DataSpec {
        path,
        quantity: d.quantity.clone(),
        source,
        missing_mesh_as_clear: d.missing_mesh_as_clear,
        patch_classes,
        field_names: FieldNames {
            density: o.density.clone().unwrap_or(defaults.density),
            soot_mass_fraction: o.soot_mass_fraction.clone().unwrap_or(defaults.soot_mass_fraction),
            extinction: o.extinction.clone(),
            soot_density: o.soot_density.clone(),
        },
    })
}

/// `[optics]`: a preset or α_m (m²/g), optionally Y_s and δ_m (paper Eqs. 2–7).
fn optics(o: &OpticsSection) -> Result<Optics, KeyError> {
    let mut optics = match o.preset.as_deref() {
        Some(name) => Preset::from_name(name)
            .ok_or_else(|| {
                key_err(
                    "optics.preset",
                    format!("unknown preset '{name}'; use one of {}", Preset::NAMES.join(", ")),
                )
            })?
            .optics(),
        None => Preset::FdsDefault.optics(),
    };
    if o.preset.is_some() && o.mass_extinction_m2_per_g.is_some() {
        return Err(key_err(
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
    optics.validated().map_err(|e| key_err("optics", e.to_string()))
}

/// `[camera]` or `[[camera]]`: per camera its name, the eye, where it looks, and the viewport
/// ([`CameraSpec::camera`]); the error names the camera as `camera[i]` when there are several.
fn cameras(specs: &[CameraSpec]) -> Result<Vec<NamedCamera>, KeyError> {
    let several = specs.len() > 1;
    specs
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let camera = c.camera().map_err(|(key, message)| {
                let key = if several {
                    key.replacen("camera", &format!("camera[{i}]"), 1)
                } else {
                    key.to_string()
                };
                key_err(&key, message)
            })?;
            Ok(NamedCamera {
                name: c.name.clone(),
                camera,
            })
        })
        .collect()
}

/// `camera` as one table (`[camera]`) or an array of tables (`[[camera]]`).
fn one_or_many<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<CameraSpec>, D::Error> {
    struct Visitor;
    impl<'de> serde::de::Visitor<'de> for Visitor {
        type Value = Vec<CameraSpec>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a [camera] table or [[camera]] tables")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
            CameraSpec::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(|c| vec![c])
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
            Vec::<CameraSpec>::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))
        }
    }
    d.deserialize_any(Visitor)
}

/// `[trace]`: `exact` or `fixed-step` (with an optional step in m).
fn trace(t: &TraceSection) -> Result<Method, KeyError> {
    match t.method.as_deref().unwrap_or("exact") {
        "exact" if t.step_m.is_some() => Err(key_err(
            "trace.step_m",
            "step_m applies only to method = \"fixed-step\"",
        )),
        "exact" => Ok(Method::Exact),
        "fixed-step" => Ok(Method::FixedStep { step_m: t.step_m }),
        other => Err(key_err(
            "trace.method",
            format!("unknown method '{other}'; use exact or fixed-step"),
        )),
    }
}

/// `[frames]`: a time range with a stride, or explicit times.
fn frames(f: &FramesSection) -> Result<FrameSpec, KeyError> {
    match &f.times_s {
        Some(_) if f.start_s.is_some() || f.end_s.is_some() || f.stride.is_some() => Err(key_err(
            "frames",
            "give times_s or a range (start_s, end_s, stride), not both",
        )),
        Some(times) => Ok(FrameSpec::Times {
            times_s: times.clone(),
            interpolate: f.interpolate,
        }),
        None if f.interpolate => Err(key_err("frames.interpolate", "applies only with times_s")),
        None => Ok(FrameSpec::Range {
            start_s: f.start_s.unwrap_or(f64::NEG_INFINITY),
            end_s: f.end_s.unwrap_or(f64::INFINITY),
            stride: f.stride.unwrap_or(1),
        }),
    }
}

/// `[output]`
fn output(o: &OutputSection, dir: PathBuf) -> Result<OutputSpec, KeyError> {
    let animation = match o.animation.as_str() {
        "apng" => Animation::Apng,
        "none" => Animation::None,
        other => {
            return Err(key_err(
                "output.animation",
                format!("unknown animation '{other}'; use apng or none"),
            ))
        }
    };
    Ok(OutputSpec {
        dir,
        obscured_threshold: o.obscured_threshold,
        visibility_factor: o.visibility_factor,
        arrays: o.arrays,
        per_frame_arrays: o.per_frame_arrays,
        images: o.images,
        animation,
        fps: o.fps,
        reuse_table: o.reuse_table,
        cache_frames: o.cache_frames,
    })
}

/// `[scene]`: colours by class, by surface name, and edges.
fn look(s: &LookSection) -> Look {
    let mut palette = Palette::default();
    for (slot, value) in [
        (&mut palette.wall, s.wall),
        (&mut palette.floor, s.floor),
        (&mut palette.ceiling, s.ceiling),
        (&mut palette.obstruction, s.obstruction),
        (&mut palette.opening, s.opening),
        (&mut palette.smoke, s.smoke),
    ] {
        if let Some(v) = value {
            *slot = v;
        }
    }
    if s.edges == Some(false) {
        palette.edges = None;
    }
    Look {
        palette,
        surface_colours: s.colours.iter().map(|(n, c)| (n.clone(), *c)).collect(),
    }
}

/// `[[sign]]` (drawn, C = 8 by default) then `[[target]]` (not drawn, C = 3).
fn targets(signs: &[SignSection], others: &[SignSection]) -> Result<Vec<TargetSpec>, KeyError> {
    let mut out = Vec::new();
    for (table, entries, drawn) in [("sign", signs, true), ("target", others, false)] {
        for (i, sg) in entries.iter().enumerate() {
            let key = format!("{table}[{i}] ({})", sg.name);
            let mut t = TargetSpec::upright(&sg.name, sg.centre, sg.width_m, sg.height_m, sg.width_direction, drawn)
                .map_err(|m| key_err(&key, m))?;
            if let Some(c) = sg.visibility_factor {
                t.visibility_factor = c;
            }
            if let Some(c) = sg.colour {
                t.rect.colour = c;
            }
            t.facing = Facing {
                normal: sg.normal,
                max_distance_m: sg.max_distance_m,
            };
            out.push(t);
        }
    }
    Ok(out)
}

/// `[[map]]` (spacing 0.5 m by default; `target` or `targets`).
fn maps(m: &[MapSection]) -> Result<Vec<MapSpec>, KeyError> {
    m.iter()
        .enumerate()
        .map(|(i, m)| {
            let targets = match (&m.target, &m.targets) {
                (Some(t), None) => vec![t.clone()],
                (None, Some(ts)) => ts.clone(),
                _ => {
                    return Err(key_err(
                        &format!("map[{i}] ({})", m.name),
                        "give target = \"…\" or targets = [\"…\", …], not both",
                    ))
                }
            };
            Ok(MapSpec {
                name: m.name.clone(),
                targets,
                z_m: m.z_m,
                spacing_m: m.spacing_m.unwrap_or(0.5),
                min_xy: m.min_xy,
                max_xy: m.max_xy,
            })
        })
        .collect()
}

/// `[[route]]` (points every 0.25 m by default).
fn routes(r: &[RouteSection]) -> Vec<RouteSpec> {
    r.iter()
        .map(|r| RouteSpec {
            name: r.name.clone(),
            waypoints: r.waypoints.clone(),
            targets: r.targets.clone(),
            z_m: r.z_m,
            spacing_m: r.spacing_m.unwrap_or(0.25),
        })
        .collect()
}

/// `[[beam]]`
fn beams(b: &[BeamSection]) -> Vec<BeamSpec> {
    b.iter()
        .map(|b| BeamSpec {
            name: b.name.clone(),
            from: b.from,
            to: b.to,
        })
        .collect()
}

/// `[figures]`
fn figures(f: &FiguresSection, resolve: impl Fn(&Path) -> PathBuf) -> Result<FiguresSpec, KeyError> {
    let contour_plane = match &f.contour_plane {
        None => None,
        Some((axis, coord)) => {
            let a = match axis.as_str() {
                "x" => 0,
                "y" => 1,
                "z" => 2,
                other => {
                    return Err(key_err(
                        "figures.contour_plane",
                        format!("axis must be x, y or z, got '{other}'"),
                    ))
                }
            };
            Some((a, *coord))
        }
    };
    Ok(FiguresSpec {
        grid_times_s: f.grid_times_s.clone().unwrap_or_default(),
        contour_times_s: f.contour_times_s.clone().unwrap_or_default(),
        contour_plane,
        gallery_dir: f.gallery_dir.as_deref().map(resolve),
    })
}
