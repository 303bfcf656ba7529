//! The plan: everything a job needs, as typed values in SI units, one type per section of a
//! scene file (data, optics, camera, trace, frames, targets, maps, output, look, figures).
//!
//! A plan is built in code ([`Plan::new`] and public fields) or by a front-end such as the
//! scene file reader; either way [`Plan::check`] validates it once, naming the offending key as
//! a scene file spells it, and nothing downstream re-checks. Units: m, s, m²/kg inside; colours
//! are linear RGB in 0..1.
use crate::error::JobError;
use sightline_analysis::maps::{slug, MapSpec, RouteSpec};
use sightline_analysis::{BeamSpec, Facing};
use sightline_field::SurfaceClass;
use sightline_render::camera::Camera;
use sightline_render::compose::{Palette, Rgb, Sign};
use sightline_render::optics::{Optics, Preset};
use sightline_render::traverse::Method;
use std::path::{Path, PathBuf};

/// A validated set of settings for one job.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Where the settings came from (the scene file), for messages; `None` when built in code.
    pub origin: Option<PathBuf>,
    /// What to read.
    pub data: DataSpec,
    /// How smoke dims light (paper Eqs. 2–7).
    pub optics: Optics,
    /// The observers, in output order: one unnamed camera (the scene's single `[camera]`, whose
    /// outputs lie at the top of a run folder), or named ones (`[[camera]]`, outputs in
    /// `cameras/<name>/`). May be empty when the plan has camera-free outputs (maps, routes,
    /// beams).
    pub cameras: Vec<NamedCamera>,
    /// How rays are cast.
    pub method: Method,
    /// Which frames.
    pub frames: FrameSpec,
    /// Exit signs (drawn) and other targets (not drawn), in the order their results come.
    pub targets: Vec<TargetSpec>,
    /// Floor maps.
    pub maps: Vec<MapSpec>,
    /// Routes: waypoints walked at eye height, looking for their signs.
    pub routes: Vec<RouteSpec>,
    /// Beams between two points (FDS's PATH OBSCURATION).
    pub beams: Vec<BeamSpec>,
    /// Thresholds and what a folder of files holds.
    pub output: OutputSpec,
    /// The clear scene's colours.
    pub look: Look,
    /// Figures for reports.
    pub figures: FiguresSpec,
    /// The memory budget of the run (bytes); `None`: half the physical memory.
    pub memory_limit_bytes: Option<u64>,
}

/// `[data]`: the case and which smoke source of it.
#[derive(Debug, Clone, PartialEq)]
pub struct DataSpec {
    /// A `.smv` file, an OpenFOAM case folder, or a VTK file or series.
    pub path: PathBuf,
    /// Smoke quantity (source label or its suffix, case-insensitive); `None`: the best source.
    pub quantity: Option<String>,
    /// Force an FDS source kind.
    pub source: Option<SourceChoice>,
    /// FDS: treat meshes whose data files are missing as smoke-free (with a warning).
    pub missing_mesh_as_clear: bool,
    /// OpenFOAM/VTK: what a ray does at each named patch.
    pub patch_classes: Vec<(String, SurfaceClass)>,
    /// OpenFOAM/VTK: the names of the fields the optics use.
    pub field_names: FieldNames,
}

/// An FDS source kind a plan may force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SourceChoice {
    /// FDS 3-D slice.
    Slice3d,
    /// FDS horizontal 2-D slice (`&SLCF PBZ=…`): maps, targets and beams inside its cell layer
    /// only, no camera view. `z_m` (`[data] slice_z_m`, m): a height inside the layer of the
    /// plane to use, needed when the planes lie at several heights.
    Slice2d {
        /// A height inside the wanted plane's layer (m).
        z_m: Option<f64>,
    },
    /// FDS `.s3dd`.
    Smoke3dDensity,
    /// FDS `.s3d`.
    Smoke3d,
    /// FDS Plot3D.
    Plot3d,
}

/// Field names used by unstructured readers.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldNames {
    /// Density field (`rho`).
    pub density: String,
    /// Soot mass fraction field (`Ysoot`).
    pub soot_mass_fraction: String,
    /// Extinction coefficient field (1/m), if used directly.
    pub extinction: Option<String>,
    /// Soot density field (kg/m³), if used directly.
    pub soot_density: Option<String>,
}

impl Default for FieldNames {
    fn default() -> Self {
        FieldNames {
            density: "rho".into(),
            soot_mass_fraction: "Ysoot".into(),
            extinction: None,
            soot_density: None,
        }
    }
}

/// `[camera]` as a user gives it: the eye, one of `look_at` and `direction`, an up vector, and
/// a viewport (a plane at a distance with its size, or a vertical field of view; default the
/// paper's 1 m, 2.4 × 1.6 m). Every front-end (scene file, Python) turns it into a [`Camera`]
/// through [`CameraSpec::camera`], so the checks and the key names are the same everywhere.
#[derive(Debug, Clone, Default, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// The camera's name, which places its outputs in `cameras/<name>/`; needed when a scene has
    /// several cameras (`[[camera]]`), optional for a single `[camera]`.
    #[serde(default)]
    pub name: Option<String>,
    /// Eye position (m).
    pub eye: [f64; 3],
    /// Point looked at (m).
    pub look_at: Option<[f64; 3]>,
    /// View direction.
    pub direction: Option<[f64; 3]>,
    /// Image up (default +z).
    pub up: Option<[f64; 3]>,
    /// Eye-to-viewport distance (m).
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

impl CameraSpec {
    /// The camera, or the key that is wrong (`camera.eye`, `camera.up`, …) and why.
    pub fn camera(&self) -> Result<Camera, (&'static str, String)> {
        use sightline_render::camera::{Aim, CameraError, Viewport};
        let aim = match (self.look_at, self.direction) {
            (Some(p), None) => Aim::LookAt(p),
            (None, Some(d)) => Aim::Direction(d),
            _ => return Err(("camera", "give exactly one of look_at and direction".into())),
        };
        let plane = (self.viewport_distance_m, self.viewport_width_m, self.viewport_height_m);
        let viewport = match (plane, self.vertical_fov_deg) {
            ((Some(distance_m), Some(width_m), Some(height_m)), None) => Viewport::Plane {
                distance_m,
                width_m,
                height_m,
            },
            ((None, None, None), Some(degrees)) => Viewport::VerticalFov { degrees },
            ((None, None, None), None) => Viewport::Plane {
                distance_m: 1.0,
                width_m: 2.4,
                height_m: 1.6,
            },
            _ => return Err((
                "camera",
                "give viewport_distance_m, viewport_width_m and viewport_height_m together, or vertical_fov_deg alone"
                    .into(),
            )),
        };
        let up = self.up.unwrap_or([0.0, 0.0, 1.0]);
        Camera::new(self.eye, aim, up, viewport, self.resolution).map_err(|e| {
            let key = match &e {
                CameraError::NotFinite("eye") => "camera.eye",
                CameraError::NotFinite("look_at") | CameraError::NoDirection => "camera.look_at",
                CameraError::NotFinite("direction") => "camera.direction",
                CameraError::NotFinite("up") | CameraError::BadUp => "camera.up",
                CameraError::BadResolution { .. } => "camera.resolution",
                CameraError::NotFinite(_) | CameraError::BadViewport(_) => "camera viewport",
            };
            (key, e.to_string())
        })
    }
}

/// One camera of a plan and its name.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedCamera {
    /// `None`: the plan's only camera, written at the top of a run folder; otherwise a name of
    /// letters, digits, `-` and `_`, and the camera's outputs go to `cameras/<name>/`.
    pub name: Option<String>,
    /// The camera.
    pub camera: Camera,
}

impl NamedCamera {
    /// The folder of this camera's outputs inside a run folder, with a trailing `/`, or `""`.
    pub fn prefix(&self) -> String {
        match &self.name {
            Some(n) => format!("cameras/{n}/"),
            None => String::new(),
        }
    }
}

/// `[frames]`: which frames, before the source's times are known.
#[derive(Debug, Clone, PartialEq)]
pub enum FrameSpec {
    /// The frames whose times fall in a range, every `stride`-th.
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
        /// Interpolate linearly between the two frames around each time instead of taking the
        /// nearest.
        interpolate: bool,
    },
}

impl FrameSpec {
    /// Every frame of the source.
    pub fn all() -> FrameSpec {
        FrameSpec::Range {
            start_s: f64::NEG_INFINITY,
            end_s: f64::INFINITY,
            stride: 1,
        }
    }
}

/// `[[sign]]` and `[[target]]`: a rectangle whose visibility is tracked.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetSpec {
    /// The rectangle (its name, corner and edges in m, colour when drawn).
    pub rect: Sign,
    /// Visibility constant C of S = C/K: visible while the mean τ ≤ C (8 for light-emitting
    /// signs, 3 for light-reflecting surfaces).
    pub visibility_factor: f64,
    /// Drawn in the clear scene (an emissive sign) or only tracked (a door, a window).
    pub drawn: bool,
    /// Which way it faces and how far it can be read (default: every way, any distance).
    pub facing: Facing,
}

/// Exit-sign green.
pub const SIGN_GREEN: Rgb = [0.0, 0.8, 0.2];

impl TargetSpec {
    /// An upright rectangle centred at `centre` (m), `width_m` wide along the horizontal
    /// `width_direction`, `height_m` high along z. A sign is drawn, exit-sign green, C = 8; a
    /// target is not drawn, C = 3.
    pub fn upright(
        name: &str,
        centre: [f64; 3],
        width_m: f64,
        height_m: f64,
        width_direction: [f64; 3],
        drawn: bool,
    ) -> Result<TargetSpec, String> {
        let d = width_direction;
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if !(n.is_finite() && n > 0.0) || d[2].abs() > 1e-9 * n {
            return Err("width_direction must be a non-zero horizontal vector".into());
        }
        if !(width_m > 0.0 && height_m > 0.0 && width_m.is_finite() && height_m.is_finite()) {
            return Err("width_m and height_m must be positive".into());
        }
        if centre.iter().any(|v| !v.is_finite()) {
            return Err("centre must be finite".into());
        }
        let u = [d[0] / n * width_m, d[1] / n * width_m, 0.0];
        let v = [0.0, 0.0, height_m];
        Ok(TargetSpec {
            rect: Sign {
                name: name.to_string(),
                corner: [centre[0] - 0.5 * u[0], centre[1] - 0.5 * u[1], centre[2] - 0.5 * v[2]],
                edge_u: u,
                edge_v: v,
                colour: SIGN_GREEN,
            },
            visibility_factor: if drawn { 8.0 } else { 3.0 },
            drawn,
            facing: Facing::default(),
        })
    }
}

/// `[output]`: thresholds of the numbers, and what a folder of files holds.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSpec {
    /// Output folder.
    pub dir: PathBuf,
    /// Opacity at or above which a pixel counts as obscured, in (0, 1].
    pub obscured_threshold: f64,
    /// C of the line-of-sight visibility distance (τ reaches C).
    pub visibility_factor: f64,
    /// Float arrays: one file per quantity with a time axis (`optical_depth.npy`, T×H×W).
    pub arrays: bool,
    /// Also one NPY file per frame and quantity (`optical_depth_NNNN.npy`), as before stacks.
    pub per_frame_arrays: bool,
    /// Per-frame images.
    pub images: bool,
    /// Animation of the composited views.
    pub animation: Animation,
    /// Frames per second of the animation.
    pub fps: u32,
    /// Save the ray table and reuse it when camera, mesh and method are unchanged.
    pub reuse_table: bool,
    /// Save the frames' decoded α (`frames_cache.bin`) and reuse it while the inputs, frames
    /// and optics are unchanged (text or compressed sources only; see
    /// [`crate::frames_cache`]).
    pub cache_frames: bool,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            dir: PathBuf::from("out"),
            obscured_threshold: 0.5,
            visibility_factor: 3.0,
            arrays: true,
            per_frame_arrays: false,
            images: true,
            animation: Animation::Apng,
            fps: 4,
            reuse_table: true,
            cache_frames: true,
        }
    }
}

/// Animation format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Animation {
    /// Animated PNG (plays in browsers; lossless).
    Apng,
    /// None.
    None,
}

/// `[scene]`: the clear scene's colours.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Look {
    /// Colours by class, smoke colour, edges.
    pub palette: Palette,
    /// Colours by surface name (patch, obstruction or vent), resolved against the case.
    pub surface_colours: Vec<(String, Rgb)>,
}

/// `[figures]`
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FiguresSpec {
    /// Times (s) of the frames in the grid figure (nearest rendered frame each).
    pub grid_times_s: Vec<f64>,
    /// Times (s) of plane contours of the smoke field.
    pub contour_times_s: Vec<f64>,
    /// The contour plane: axis (0 x, 1 y, 2 z) and coordinate (m); `None`: the y mid-plane.
    pub contour_plane: Option<(usize, f64)>,
    /// A folder that also receives copies of the figures (e.g. the README's gallery).
    pub gallery_dir: Option<PathBuf>,
}

impl Plan {
    /// A plan for the case at `data_path` seen by `camera`, everything else at its default:
    /// FDS's default optics (α_m = 8.7 m²/g), exact traversal, every frame, no targets or maps.
    pub fn new(data_path: impl Into<PathBuf>, camera: Camera) -> Plan {
        let mut plan = Plan::camera_free(data_path);
        plan.cameras.push(NamedCamera { name: None, camera });
        plan
    }

    /// [`Plan::new`] without a camera: for maps, routes and beams alone.
    pub fn camera_free(data_path: impl Into<PathBuf>) -> Plan {
        Plan {
            origin: None,
            data: DataSpec {
                path: data_path.into(),
                quantity: None,
                source: None,
                missing_mesh_as_clear: false,
                patch_classes: Vec::new(),
                field_names: FieldNames::default(),
            },
            optics: Preset::FdsDefault.optics(),
            cameras: Vec::new(),
            method: Method::Exact,
            frames: FrameSpec::all(),
            targets: Vec::new(),
            maps: Vec::new(),
            routes: Vec::new(),
            beams: Vec::new(),
            output: OutputSpec::default(),
            look: Look::default(),
            figures: FiguresSpec::default(),
            memory_limit_bytes: None,
        }
    }

    /// A setting error naming `key`.
    pub fn bad(&self, key: impl Into<String>, message: impl Into<String>) -> JobError {
        JobError::setting(self.origin.as_deref(), key, message)
    }

    /// Checks every value a type cannot rule out; the error names the key as a scene file
    /// spells it. (The camera and the optics are checked when they are made.)
    pub fn check(&self) -> Result<(), JobError> {
        self.check_cameras()?;
        self.check_trace()?;
        self.check_frames()?;
        self.check_output()?;
        self.check_look()?;
        self.check_targets()?;
        self.check_maps()?;
        self.check_routes()?;
        self.check_beams()?;
        self.check_figures()
    }

    /// The key of camera `i`: `camera` for an unnamed one, else `camera[i] (name)`.
    pub fn camera_key(&self, i: usize) -> String {
        match &self.cameras[i].name {
            None => "camera".into(),
            Some(n) => format!("camera[{i}] ({n})"),
        }
    }

    /// The first camera (the only one of a single-camera plan), if any.
    pub fn camera(&self) -> Option<&Camera> {
        self.cameras.first().map(|c| &c.camera)
    }

    fn check_cameras(&self) -> Result<(), JobError> {
        if self.cameras.is_empty() && self.maps.is_empty() && self.routes.is_empty() && self.beams.is_empty() {
            return Err(self.bad(
                "camera",
                "the scene needs a [camera] (or [[camera]] sections), or a [[map]], [[route]] or [[beam]]",
            ));
        }
        for (i, c) in self.cameras.iter().enumerate() {
            match &c.name {
                None if self.cameras.len() > 1 => {
                    return Err(self.bad(
                        format!("camera[{i}]"),
                        "several cameras need a name each (`name = \"door\"`)",
                    ))
                }
                None => {}
                Some(n) => {
                    let ok = !n.is_empty()
                        && n.len() <= 64
                        && n.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '-' || ch == '_');
                    if !ok {
                        return Err(self.bad(
                            format!("{}.name", self.camera_key(i)),
                            "must be 1 to 64 letters, digits, '-' or '_' (it names the folder cameras/<name>/)",
                        ));
                    }
                    if self.cameras[..i].iter().any(|o| o.name.as_deref() == Some(n)) {
                        return Err(self.bad(self.camera_key(i), "two cameras with the same name"));
                    }
                }
            }
        }
        Ok(())
    }

    fn check_trace(&self) -> Result<(), JobError> {
        if let Method::FixedStep { step_m: Some(s) } = self.method {
            if !(s.is_finite() && s > 0.0) {
                return Err(self.bad("trace.step_m", format!("must be a positive length in m, got {s}")));
            }
        }
        Ok(())
    }

    fn check_frames(&self) -> Result<(), JobError> {
        match &self.frames {
            FrameSpec::Times { times_s, .. } => {
                if times_s.is_empty() || times_s.iter().any(|t| !t.is_finite()) {
                    return Err(self.bad("frames.times_s", "needs at least one finite time"));
                }
            }
            FrameSpec::Range { start_s, end_s, stride } => {
                if start_s.is_nan() || end_s.is_nan() || start_s > end_s {
                    return Err(self.bad("frames", format!("start_s ({start_s}) must not exceed end_s ({end_s})")));
                }
                if *stride == 0 {
                    return Err(self.bad("frames.stride", "must be at least 1"));
                }
            }
        }
        Ok(())
    }

    fn check_output(&self) -> Result<(), JobError> {
        let o = &self.output;
        if !(o.obscured_threshold.is_finite() && o.obscured_threshold > 0.0 && o.obscured_threshold <= 1.0) {
            return Err(self.bad(
                "output.obscured_threshold",
                format!("must be in (0, 1], got {}", o.obscured_threshold),
            ));
        }
        if !(o.visibility_factor.is_finite() && o.visibility_factor > 0.0) {
            return Err(self.bad(
                "output.visibility_factor",
                format!("must be positive, got {}", o.visibility_factor),
            ));
        }
        if o.fps == 0 || o.fps > 120 {
            return Err(self.bad("output.fps", "must be 1..120"));
        }
        Ok(())
    }

    fn check_colour(&self, key: &str, c: Rgb) -> Result<(), JobError> {
        if c.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)) {
            Ok(())
        } else {
            Err(self.bad(key, format!("colour components must be in 0..1, got {c:?}")))
        }
    }

    fn check_look(&self) -> Result<(), JobError> {
        let p = &self.look.palette;
        for (key, c) in [
            ("scene.wall", p.wall),
            ("scene.floor", p.floor),
            ("scene.ceiling", p.ceiling),
            ("scene.obstruction", p.obstruction),
            ("scene.opening", p.opening),
            ("scene.smoke", p.smoke),
        ] {
            self.check_colour(key, c)?;
        }
        for (name, c) in &self.look.surface_colours {
            self.check_colour(&format!("scene.colours.{name}"), *c)?;
        }
        Ok(())
    }

    /// The key of target `i`: `sign[k] (name)` or `target[k] (name)`, counted per kind.
    pub fn target_key(&self, i: usize) -> String {
        let t = &self.targets[i];
        let k = self.targets[..i].iter().filter(|o| o.drawn == t.drawn).count();
        format!("{}[{k}] ({})", if t.drawn { "sign" } else { "target" }, t.rect.name)
    }

    fn check_targets(&self) -> Result<(), JobError> {
        for (i, t) in self.targets.iter().enumerate() {
            let r = &t.rect;
            let finite = [r.corner, r.edge_u, r.edge_v].iter().flatten().all(|v| v.is_finite());
            let area = sightline_field::vec3::norm(sightline_field::vec3::cross(r.edge_u, r.edge_v));
            if !finite || area.is_nan() || area <= 0.0 {
                return Err(self.bad(self.target_key(i), "the rectangle must be finite with a positive area"));
            }
            if !(t.visibility_factor.is_finite() && t.visibility_factor > 0.0) {
                return Err(self.bad(self.target_key(i), "visibility_factor must be positive"));
            }
            self.check_colour(&self.target_key(i), r.colour)?;
            if let Some(n) = t.facing.normal {
                let len = sightline_field::vec3::norm(n);
                if !(len.is_finite() && len > 0.0) {
                    return Err(self.bad(
                        format!("{}.normal", self.target_key(i)),
                        "must be a finite, non-zero direction",
                    ));
                }
            }
            if let Some(m) = t.facing.max_distance_m {
                if !(m.is_finite() && m > 0.0) {
                    return Err(self.bad(
                        format!("{}.max_distance_m", self.target_key(i)),
                        format!("must be a positive distance in m, got {m}"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Checks that every name in `names` (the targets of `key`) is a target of the plan.
    fn check_target_names(&self, key: &str, names: &[String]) -> Result<(), JobError> {
        if names.is_empty() {
            return Err(self.bad(key, "needs at least one target (targets = [\"…\"])"));
        }
        for name in names {
            if !self.targets.iter().any(|t| &t.rect.name == name) {
                let known: Vec<&str> = self.targets.iter().map(|t| t.rect.name.as_str()).collect();
                return Err(self.bad(
                    key,
                    format!(
                        "target '{name}' is not a [[sign]] or [[target]] of the scene; known: {}",
                        if known.is_empty() {
                            "none".to_string()
                        } else {
                            known.join(", ")
                        }
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The key of route `i`: `route[i] (name)`.
    pub fn route_key(&self, i: usize) -> String {
        format!("route[{i}] ({})", self.routes[i].name)
    }

    fn check_routes(&self) -> Result<(), JobError> {
        for (i, r) in self.routes.iter().enumerate() {
            let key = self.route_key(i);
            if r.waypoints.len() < 2 || r.waypoints.iter().flatten().any(|v| !v.is_finite()) {
                return Err(self.bad(format!("{key}.waypoints"), "needs at least two finite [x, y] points"));
            }
            if !(r.spacing_m.is_finite() && r.spacing_m > 0.0 && r.z_m.is_finite()) {
                return Err(self.bad(&key, "spacing_m must be positive and z_m finite"));
            }
            self.check_target_names(&key, &r.targets)?;
            if self.routes[..i].iter().any(|o| o.name == r.name) {
                return Err(self.bad(&key, "two routes with the same name"));
            }
        }
        Ok(())
    }

    /// The key of beam `i`: `beam[i] (name)`.
    pub fn beam_key(&self, i: usize) -> String {
        format!("beam[{i}] ({})", self.beams[i].name)
    }

    fn check_beams(&self) -> Result<(), JobError> {
        for (i, b) in self.beams.iter().enumerate() {
            let key = self.beam_key(i);
            if b.from.iter().chain(&b.to).any(|v| !v.is_finite()) || b.from == b.to {
                return Err(self.bad(&key, "from and to must be two different, finite points"));
            }
            if self.beams[..i].iter().any(|o| o.name == b.name) {
                return Err(self.bad(&key, "two beams with the same name"));
            }
        }
        Ok(())
    }

    /// The key of map `i`: `map[i] (name)`.
    pub fn map_key(&self, i: usize) -> String {
        format!("map[{i}] ({})", self.maps[i].name)
    }

    fn check_maps(&self) -> Result<(), JobError> {
        for (i, m) in self.maps.iter().enumerate() {
            if !(m.spacing_m.is_finite() && m.spacing_m > 0.0 && m.z_m.is_finite()) {
                return Err(self.bad(self.map_key(i), "spacing_m must be positive and z_m finite"));
            }
            if let (Some(a), Some(b)) = (m.min_xy, m.max_xy) {
                if !(a[0] < b[0] && a[1] < b[1]) {
                    return Err(self.bad(self.map_key(i), "min_xy must be below max_xy in x and y"));
                }
            }
            self.check_target_names(&self.map_key(i), &m.targets)?;
            if self.maps[..i].iter().any(|o| slug(&o.name) == slug(&m.name)) {
                return Err(self.bad(self.map_key(i), "two maps with the same name"));
            }
        }
        Ok(())
    }

    fn check_figures(&self) -> Result<(), JobError> {
        for (key, times) in [
            ("figures.grid_times_s", &self.figures.grid_times_s),
            ("figures.contour_times_s", &self.figures.contour_times_s),
        ] {
            if let Some(t) = times.iter().find(|t| !t.is_finite()) {
                return Err(self.bad(key, format!("every time must be a finite number of seconds, got {t}")));
            }
        }
        if let Some((axis, coord)) = self.figures.contour_plane {
            if axis > 2 || !coord.is_finite() {
                return Err(self.bad(
                    "figures.contour_plane",
                    "axis must be x, y or z and the coordinate finite",
                ));
            }
        }
        Ok(())
    }

    /// Whether frames carry images: asked for, or needed by the animation or the grid figure.
    pub fn wants_images(&self) -> bool {
        self.output.images || self.output.animation != Animation::None || !self.figures.grid_times_s.is_empty()
    }

    /// The folder the case's input files are in: the OpenFOAM case, or the folder of the `.smv`
    /// or VTK file.
    pub fn input_root(&self) -> PathBuf {
        let p = &self.data.path;
        if p.is_dir() {
            p.clone()
        } else {
            p.parent().map(Path::to_path_buf).unwrap_or_default()
        }
    }
}
