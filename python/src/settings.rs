//! The settings a user builds in Python: `Camera`, `Optics`, `Target`, `FloorMap`. Each is the
//! scene file's section of the same name with the same keys and units (m, m²/g, degrees), and
//! is checked when made, with the error naming the key as a scene file spells it. They hold the
//! typed values of `sightline-render` / `sightline-job`; nothing here computes.
use crate::errors::setting;
use pyo3::prelude::*;
use sightline_job::{CameraSpec, FieldNames, FrameSpec, TargetSpec};
use sightline_render::camera::{Aim, Camera as RCamera};
use sightline_render::compose::Rgb;
use sightline_render::optics::{Optics as ROptics, Preset};
use sightline_render::traverse::Method;

type V3 = (f64, f64, f64);

fn arr(v: V3) -> [f64; 3] {
    [v.0, v.1, v.2]
}

fn tup(v: [f64; 3]) -> V3 {
    (v[0], v[1], v[2])
}

/// A pinhole observer, the scene file's ``[camera]``.
///
/// Give ``look_at`` (a point, m) or ``direction`` (a vector), and either the viewport plane
/// (``viewport_distance_m``, ``viewport_width_m``, ``viewport_height_m``, all three; default
/// the paper's 1 m, 2.4 × 1.6 m) or ``vertical_fov_deg``. ``resolution`` is ``(width,
/// height)`` in pixels; arrays of a view are ``(height, width)``, row 0 at the top of the image.
///
/// Raises ``SightlineError`` naming the key (``camera.up``, ``camera.resolution``, …) when
/// the camera is impossible.
#[pyclass(module = "sightline", frozen, from_py_object)]
#[derive(Clone)]
pub struct Camera {
    pub camera: RCamera,
    text: String,
}

#[pymethods]
impl Camera {
    #[new]
    #[pyo3(signature = (eye, look_at=None, *, direction=None, up=(0.0, 0.0, 1.0), viewport_distance_m=None,
        viewport_width_m=None, viewport_height_m=None, vertical_fov_deg=None, resolution=(240, 160)))]
    #[pyo3(
        text_signature = "(eye, look_at=None, *, direction=None, up=(0.0, 0.0, 1.0), viewport_distance_m=None, \
        viewport_width_m=None, viewport_height_m=None, vertical_fov_deg=None, resolution=(240, 160))"
    )]
    #[allow(clippy::too_many_arguments)]
    fn new(
        eye: V3,
        look_at: Option<V3>,
        direction: Option<V3>,
        up: V3,
        viewport_distance_m: Option<f64>,
        viewport_width_m: Option<f64>,
        viewport_height_m: Option<f64>,
        vertical_fov_deg: Option<f64>,
        resolution: (usize, usize),
    ) -> PyResult<Self> {
        // The same conversion, checks and key names as the scene file's `[camera]`.
        let spec = CameraSpec {
            name: None,
            eye: arr(eye),
            look_at: look_at.map(arr),
            direction: direction.map(arr),
            up: Some(arr(up)),
            viewport_distance_m,
            viewport_width_m,
            viewport_height_m,
            vertical_fov_deg,
            resolution: [resolution.0, resolution.1],
        };
        let camera = spec.camera().map_err(|(key, message)| setting(key, message))?;
        let aim = match (spec.look_at, spec.direction) {
            (Some(p), _) => Aim::LookAt(p),
            (_, Some(d)) => Aim::Direction(d),
            _ => unreachable!("CameraSpec::camera checked that one is given"),
        };
        let aim_text = match aim {
            Aim::LookAt(p) => format!("look_at={:?}", tup(p)),
            Aim::Direction(d) => format!("direction={:?}", tup(d)),
        };
        let view_text = match spec.vertical_fov_deg {
            Some(degrees) => format!("vertical_fov_deg={degrees:?}"),
            None => format!(
                "viewport_distance_m={:?}, viewport_width_m={:?}, viewport_height_m={:?}",
                spec.viewport_distance_m.unwrap_or(1.0),
                spec.viewport_width_m.unwrap_or(2.4),
                spec.viewport_height_m.unwrap_or(1.6)
            ),
        };
        let text = format!(
            "Camera(eye={:?}, {aim_text}, up={:?}, {view_text}, resolution={:?})",
            eye, up, resolution
        );
        Ok(Camera { camera, text })
    }

    /// The eye (m).
    #[getter]
    fn eye(&self) -> V3 {
        tup(self.camera.eye())
    }

    /// The unit view direction.
    #[getter]
    fn forward(&self) -> V3 {
        tup(self.camera.forward())
    }

    /// ``(width, height)`` in pixels.
    #[getter]
    fn resolution(&self) -> (usize, usize) {
        (self.camera.width(), self.camera.height())
    }

    /// ``(height, width)``: the shape of a view's arrays.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        (self.camera.height(), self.camera.width())
    }

    /// Horizontal and vertical full field of view (degrees).
    #[getter]
    fn field_of_view_deg(&self) -> (f64, f64) {
        self.camera.field_of_view_deg()
    }

    fn __repr__(&self) -> String {
        self.text.clone()
    }
}

/// How smoke dims light, the scene file's ``[optics]`` (paper Eqs. 2–7).
///
/// ``mass_extinction_m2_per_g`` (α_m, m²/g) or ``preset`` (``"polystyrene"``,
/// ``"fds-default"``, ``"universal"``); default FDS's 8.7 m²/g. ``soot_yield`` (g/g) and
/// ``mass_optical_density_m2_per_g`` (δ_m) serve fuel-concentration data (Eq. 6). For
/// OpenFOAM and VTK cases, ``density``, ``soot_mass_fraction``, ``extinction`` and
/// ``soot_density`` name the fields to read (default ``rho`` × ``Ysoot``, Eq. 7).
#[pyclass(module = "sightline", frozen, from_py_object)]
#[derive(Clone)]
pub struct Optics {
    pub optics: ROptics,
    /// Field names given here (`None`: whatever the case was opened with).
    pub density: Option<String>,
    pub soot_mass_fraction: Option<String>,
    pub extinction: Option<String>,
    pub soot_density: Option<String>,
}

impl Optics {
    /// FDS's default optics, no field names.
    pub fn default_optics() -> Optics {
        Optics {
            optics: Preset::FdsDefault.optics(),
            density: None,
            soot_mass_fraction: None,
            extinction: None,
            soot_density: None,
        }
    }

    /// `base` with the field names this optics gives.
    pub fn field_names(&self, base: &FieldNames) -> FieldNames {
        FieldNames {
            density: self.density.clone().unwrap_or_else(|| base.density.clone()),
            soot_mass_fraction: self
                .soot_mass_fraction
                .clone()
                .unwrap_or_else(|| base.soot_mass_fraction.clone()),
            extinction: self.extinction.clone().or_else(|| base.extinction.clone()),
            soot_density: self.soot_density.clone().or_else(|| base.soot_density.clone()),
        }
    }
}

#[pymethods]
impl Optics {
    #[new]
    #[pyo3(signature = (mass_extinction_m2_per_g=None, *, preset=None, soot_yield=None,
        mass_optical_density_m2_per_g=None, density=None, soot_mass_fraction=None, extinction=None, soot_density=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        mass_extinction_m2_per_g: Option<f64>,
        preset: Option<&str>,
        soot_yield: Option<f64>,
        mass_optical_density_m2_per_g: Option<f64>,
        density: Option<String>,
        soot_mass_fraction: Option<String>,
        extinction: Option<String>,
        soot_density: Option<String>,
    ) -> PyResult<Self> {
        // The same conversion, checks and key names as the scene file's `[optics]`.
        let mut optics = match preset {
            Some(name) => Preset::from_name(name)
                .ok_or_else(|| {
                    setting(
                        "optics.preset",
                        format!("unknown preset '{name}'; use one of {}", Preset::NAMES.join(", ")),
                    )
                })?
                .optics(),
            None => Preset::FdsDefault.optics(),
        };
        if preset.is_some() && mass_extinction_m2_per_g.is_some() {
            return Err(setting(
                "optics",
                "give either preset or mass_extinction_m2_per_g, not both",
            ));
        }
        if let Some(am) = mass_extinction_m2_per_g {
            optics.mass_extinction_m2_per_kg = am * 1000.0;
        }
        if let Some(y) = soot_yield {
            optics.soot_yield = Some(y);
        }
        if let Some(d) = mass_optical_density_m2_per_g {
            optics.mass_optical_density_m2_per_kg = Some(d * 1000.0);
        }
        let optics = optics.validated().map_err(|e| setting("optics", e.to_string()))?;
        Ok(Optics {
            optics,
            density,
            soot_mass_fraction,
            extinction,
            soot_density,
        })
    }

    /// α_m (m²/g).
    #[getter]
    fn mass_extinction_m2_per_g(&self) -> f64 {
        self.optics.mass_extinction_m2_per_kg / 1000.0
    }

    /// Y_s (g/g), if known.
    #[getter]
    fn soot_yield(&self) -> Option<f64> {
        self.optics.soot_yield
    }

    /// δ_m (m²/g): given, or derived from α_m and Y_s (Eq. 6); ``None`` when neither.
    #[getter]
    fn mass_optical_density_m2_per_g(&self) -> Option<f64> {
        self.optics.mass_optical_density().map(|d| d / 1000.0)
    }

    fn __repr__(&self) -> String {
        let mut s = format!("Optics(mass_extinction_m2_per_g={:?}", self.mass_extinction_m2_per_g());
        if let Some(y) = self.optics.soot_yield {
            s += &format!(", soot_yield={y:?}");
        }
        if let Some(d) = self.optics.mass_optical_density_m2_per_kg {
            s += &format!(", mass_optical_density_m2_per_g={:?}", d / 1000.0);
        }
        for (k, v) in [
            ("density", &self.density),
            ("soot_mass_fraction", &self.soot_mass_fraction),
            ("extinction", &self.extinction),
            ("soot_density", &self.soot_density),
        ] {
            if let Some(v) = v {
                s += &format!(", {k}={v:?}");
            }
        }
        s + ")"
    }
}

/// A rectangle whose visibility is tracked: the scene file's ``[[sign]]`` (``sign=True``:
/// drawn, light-emitting, C = 8) or ``[[target]]`` (a door or window, C = 3).
///
/// Upright, centred at ``centre`` (m), ``width_m`` wide along the horizontal
/// ``width_direction``, ``height_m`` high along z. A target counts as visible while the mean
/// optical depth τ over the pixels that see it is ≤ C (``visibility_factor`` overrides C).
/// ``colour`` (linear RGB 0..1) is a sign's colour in the clear scene. ``normal`` makes it face
/// one way (seen at angle θ to it while τ ≤ C·cos θ) and ``max_distance_m`` caps the reading
/// distance (shortened by cos θ), as the scene file's keys of the same names.
#[pyclass(module = "sightline", frozen, from_py_object)]
#[derive(Clone)]
pub struct Target {
    pub spec: TargetSpec,
}

#[pymethods]
impl Target {
    #[new]
    #[pyo3(signature = (name, centre, width_m, height_m, width_direction, *, sign=false, visibility_factor=None, colour=None,
        normal=None, max_distance_m=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        name: &str,
        centre: V3,
        width_m: f64,
        height_m: f64,
        width_direction: V3,
        sign: bool,
        visibility_factor: Option<f64>,
        colour: Option<(f32, f32, f32)>,
        normal: Option<V3>,
        max_distance_m: Option<f64>,
    ) -> PyResult<Self> {
        let key = format!("{} ({name})", if sign { "sign" } else { "target" });
        let mut spec = TargetSpec::upright(name, arr(centre), width_m, height_m, arr(width_direction), sign)
            .map_err(|m| setting(&key, m))?;
        if let Some(c) = visibility_factor {
            spec.visibility_factor = c;
        }
        if let Some(c) = colour {
            let rgb: Rgb = [c.0, c.1, c.2];
            spec.rect.colour = rgb;
        }
        spec.facing = sightline_job::Facing {
            normal: normal.map(arr),
            max_distance_m,
        };
        Ok(Target { spec })
    }

    /// The name.
    #[getter]
    fn name(&self) -> String {
        self.spec.rect.name.clone()
    }

    /// The visibility constant C of S = C/K.
    #[getter]
    fn visibility_factor(&self) -> f64 {
        self.spec.visibility_factor
    }

    /// Whether it is a drawn sign.
    #[getter]
    fn sign(&self) -> bool {
        self.spec.drawn
    }

    /// The centre (m).
    #[getter]
    fn centre(&self) -> V3 {
        tup(sightline_analysis::maps::centre(&self.spec.rect))
    }

    fn __repr__(&self) -> String {
        format!(
            "Target({:?}, centre={:?}, sign={}, visibility_factor={:?})",
            self.spec.rect.name,
            self.centre(),
            if self.spec.drawn { "True" } else { "False" },
            self.spec.visibility_factor
        )
    }
}

/// A floor map, the scene file's ``[[map]]``: observers on a horizontal grid at height ``z_m``
/// (m), ``spacing_m`` apart, over ``min_xy``..``max_xy`` (default the domain), each looking at
/// the centre of the target named ``target``.
#[pyclass(module = "sightline", frozen, from_py_object)]
#[derive(Clone)]
pub struct FloorMap {
    pub spec: sightline_job::MapSpec,
}

#[pymethods]
impl FloorMap {
    #[new]
    #[pyo3(signature = (name, target, z_m, spacing_m=0.5, min_xy=None, max_xy=None))]
    fn new(
        name: String,
        target: String,
        z_m: f64,
        spacing_m: f64,
        min_xy: Option<(f64, f64)>,
        max_xy: Option<(f64, f64)>,
    ) -> Self {
        // Checked with the plan (`map[i] (name)`), as the scene file's maps are.
        FloorMap {
            spec: sightline_job::MapSpec {
                name,
                targets: vec![target],
                z_m,
                spacing_m,
                min_xy: min_xy.map(|p| [p.0, p.1]),
                max_xy: max_xy.map(|p| [p.0, p.1]),
            },
        }
    }

    /// The name.
    #[getter]
    fn name(&self) -> String {
        self.spec.name.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "FloorMap({:?}, target={:?}, z_m={:?}, spacing_m={:?})",
            self.spec.name,
            self.spec.targets.join(" or "),
            self.spec.z_m,
            self.spec.spacing_m
        )
    }
}

/// `[trace]`: `exact` or `fixed-step` (with an optional step in m), as the scene file says it.
pub fn method(name: &str, step_m: Option<f64>) -> PyResult<Method> {
    match name {
        "exact" if step_m.is_some() => Err(setting(
            "trace.step_m",
            "step_m applies only to method = \"fixed-step\"",
        )),
        "exact" => Ok(Method::Exact),
        "fixed-step" => Ok(Method::FixedStep { step_m }),
        other => Err(setting(
            "trace.method",
            format!("unknown method '{other}'; use exact or fixed-step"),
        )),
    }
}

/// `[frames]`: a time range with a stride, or explicit times (nearest or interpolated), as the
/// scene file says it.
pub fn frames(
    start_s: Option<f64>,
    end_s: Option<f64>,
    stride: Option<usize>,
    times_s: Option<Vec<f64>>,
    interpolate: bool,
) -> PyResult<FrameSpec> {
    match times_s {
        Some(_) if start_s.is_some() || end_s.is_some() || stride.is_some() => Err(setting(
            "frames",
            "give times_s or a range (start_s, end_s, stride), not both",
        )),
        Some(times_s) => Ok(FrameSpec::Times { times_s, interpolate }),
        None if interpolate => Err(setting("frames.interpolate", "applies only with times_s")),
        None => Ok(FrameSpec::Range {
            start_s: start_s.unwrap_or(f64::NEG_INFINITY),
            end_s: end_s.unwrap_or(f64::INFINITY),
            stride: stride.unwrap_or(1),
        }),
    }
}
