//! Requests: the embedded assets, and the API under `/api/` (every API request carries the
//! run's token, else 401).
//!
//! | path | answer |
//! |---|---|
//! | `/api/scene` | JSON: bounds, scene camera, frame times, targets, maps, materials, warnings |
//! | `/api/geometry?state` | the clear scene's triangles in geometry state `state` (default 0; FDS `HIDE_OBST`/`SHOW_OBST` give more than one, `/api/scene` says which frames are in which), little-endian, see `geometry::Geometry::to_bytes` |
//! | `/api/optical_depth?t&eye&look_at&width&height` | τ, float32 H×W, as a NumPy `.npy` body |
//! | `/api/frame?t&eye&look_at&width&height&quality` | one frame for the page: u32 header length, JSON header, then τ, opacity and visibility distance as f32 H×W; `quality=moving`: τ only (the page takes opacity = 1 − e^−τ itself: half the bytes), for a moving camera or time scrubbed (see `fast`) |
//! | `/api/targets?eye&look_at` | JSON: every target's visibility per frame and its time of loss, at the scene's resolution |
//!
//! `eye` and `look_at` are `x,y,z` in m (default: the scene's camera), `t` in s (the nearest
//! frame of the scene's frames; it must lie within their range), `width`/`height` in pixels
//! (default: the scene's resolution). Up is +z; the field of view is the scene's. A bad or
//! unknown parameter is a 400 naming it.
use super::fast::{Fast, FastFrame};
use super::geometry;
use super::pool::{Busy, CameraKey, Pool};
use serde_json::{json, Value};
use sightline_job::{FrameResult, Job, JobError, Plan};
use sightline_render::camera::{Aim, Camera, Viewport};
use std::collections::HashMap;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Largest image side the API renders (pixels).
const MAX_SIDE: usize = 2048;
/// Largest image the API renders (pixels).
const MAX_PIXELS: usize = 1 << 20;
/// How long a render request waits for a job before 503.
const WAIT: Duration = Duration::from_secs(20);

/// An answer other than 200.
#[derive(Debug)]
pub struct ApiError {
    status: u16,
    message: String,
}

fn bad(message: impl Into<String>) -> ApiError {
    ApiError {
        status: 400,
        message: message.into(),
    }
}

impl From<Busy> for ApiError {
    fn from(_: Busy) -> ApiError {
        ApiError {
            status: 503,
            message: "busy: too many renders in flight; try again".into(),
        }
    }
}

/// A job's error: the caller's fault (a camera the case cannot take) is 400, the rest 500.
fn job_error(e: JobError) -> ApiError {
    match e {
        JobError::Setting { key, message, .. } => bad(format!("{key}: {message}")),
        other => ApiError {
            status: 500,
            message: other.to_string(),
        },
    }
}

/// Everything the request threads share.
pub struct State {
    plan: Plan,
    token: String,
    port: u16,
    pool: Pool<Job>,
    /// Moving cameras and scrubbed time: τ only.
    fast: Fast,
    /// Bounds the renders of `fast` as `pool` bounds the jobs'.
    fast_slots: Pool<()>,
    viewport: Viewport,
    look_at: [f64; 3],
    times: Vec<f64>,
    scene: Vec<u8>,
    /// Per geometry state.
    geometry: Vec<Vec<u8>>,
    targets: Mutex<HashMap<CameraKey, Vec<u8>>>,
}

fn key_of(eye: [f64; 3], look: [f64; 3], w: usize, h: usize) -> CameraKey {
    [
        eye[0].to_bits(),
        eye[1].to_bits(),
        eye[2].to_bits(),
        look[0].to_bits(),
        look[1].to_bits(),
        look[2].to_bits(),
        w as u64,
        h as u64,
    ]
}

/// The scene file's `[camera]` viewport, as the page's "copy camera" writes it.
fn viewport_toml(plan: &Plan, viewport: &Viewport) -> String {
    let section = plan
        .origin
        .as_ref()
        .and_then(|p| std::fs::read_to_string(p).ok())
        .and_then(|t| toml::from_str::<crate::scene::SceneFile>(&t).ok())
        .and_then(|s| s.camera.into_iter().next());
    match section {
        Some(c) if c.vertical_fov_deg.is_some() => format!("vertical_fov_deg = {}", c.vertical_fov_deg.unwrap_or(60.0)),
        Some(c) if c.viewport_distance_m.is_some() => format!(
            "viewport_distance_m = {}\nviewport_width_m = {}\nviewport_height_m = {}",
            c.viewport_distance_m.unwrap_or(1.0),
            c.viewport_width_m.unwrap_or(2.4),
            c.viewport_height_m.unwrap_or(1.6)
        ),
        _ => match viewport {
            Viewport::Plane {
                distance_m,
                width_m,
                height_m,
            } => format!(
                "viewport_distance_m = {distance_m}\nviewport_width_m = {width_m}\nviewport_height_m = {height_m}"
            ),
            Viewport::VerticalFov { degrees } => format!("vertical_fov_deg = {degrees}"),
        },
    }
}

impl State {
    /// Opens the case once per job of the pool and prepares what the page asks for first.
    pub fn new(mut plan: Plan, token: String) -> Result<State, super::ViewError> {
        // The viewer writes nothing and shows images it composites itself.
        plan.output.images = false;
        plan.output.reuse_table = false;
        let (hfov, vfov) = plan.cameras[0].camera.field_of_view_deg();
        // The scene's field of view as a plane 1 m ahead: the same rays at any resolution.
        let viewport = Viewport::Plane {
            distance_m: 1.0,
            width_m: 2.0 * (0.5 * hfov).to_radians().tan(),
            height_m: 2.0 * (0.5 * vfov).to_radians().tan(),
        };
        let (w, h) = (plan.cameras[0].camera.width(), plan.cameras[0].camera.height());
        let eye = plan.cameras[0].camera.eye();
        let mut jobs = Vec::with_capacity(super::JOBS);
        for _ in 0..super::JOBS {
            let case = sightline_job::open(&plan.data, plan.origin.as_deref())?;
            jobs.push(Job::new(plan.clone(), case, None)?);
        }
        let first = &jobs[0];
        // The point looked at: the scene file's, else where the centre ray stops.
        let forward = plan.cameras[0].camera.forward();
        let look_at = plan
            .origin
            .as_ref()
            .and_then(|p| std::fs::read_to_string(p).ok())
            .and_then(|t| toml::from_str::<crate::scene::SceneFile>(&t).ok())
            .and_then(|s| s.camera.first().and_then(|c| c.look_at))
            .unwrap_or_else(|| {
                let hits = &first.camera_view().hits;
                let d = hits.get((h / 2) * w + w / 2).map(|h| h.t).unwrap_or(5.0).max(1.0);
                [
                    eye[0] + d * forward[0],
                    eye[1] + d * forward[1],
                    eye[2] + d * forward[2],
                ]
            });
        let case = sightline_job::open(&plan.data, plan.origin.as_deref())?;
        let fast = Fast::new(Job::new(plan.clone(), case, None)?)?;
        let domains: Vec<&sightline_field::Domain> = (0..fast.state_count()).map(|s| fast.domain(s)).collect();
        let geometry = geometry::build_states(&plan, &domains);
        let times: Vec<f64> = first.frames().iter().map(|p| p.time_s).collect();
        let scene = scene_json(&plan, first, &fast, &geometry, &viewport, look_at, &times);
        let keys: Vec<CameraKey> = (0..jobs.len()).map(|_| key_of_plan(&plan)).collect();
        let pool = Pool::new(jobs.into_iter().zip(keys).collect(), super::MAX_WAITING, WAIT);
        let fast_slots = Pool::new(
            (0..super::JOBS).map(|_| ((), [0; 8])).collect(),
            super::MAX_WAITING,
            WAIT,
        );
        Ok(State {
            plan,
            token,
            port: 0,
            pool,
            fast,
            fast_slots,
            viewport,
            look_at,
            times,
            scene: serde_json::to_vec(&scene).unwrap_or_default(),
            geometry: geometry.iter().map(|g| g.to_bytes()).collect(),
            targets: Mutex::new(HashMap::new()),
        })
    }

    /// Reads the frames' α into memory (see [`Fast::warm`]).
    pub fn warm(&self) {
        self.fast.warm();
    }

    /// The port, for checking `Host` headers.
    pub fn with_port(mut self, port: u16) -> State {
        self.port = port;
        self
    }
}

/// A key no request matches: the jobs start with the scene's camera, whose look-at point is
/// not known exactly, so the first request of any camera sets its own.
fn key_of_plan(plan: &Plan) -> CameraKey {
    let mut k = key_of(
        plan.cameras[0].camera.eye(),
        plan.cameras[0].camera.forward(),
        plan.cameras[0].camera.width(),
        plan.cameras[0].camera.height(),
    );
    k[7] = u64::MAX;
    k
}

fn scene_json(
    plan: &Plan,
    job: &Job,
    fast: &Fast,
    states: &[geometry::Geometry],
    viewport: &Viewport,
    look_at: [f64; 3],
    times: &[f64],
) -> Value {
    let (lo, hi) = job.case().domain.bounds();
    let cam = &plan.cameras[0].camera;
    let (hfov, vfov) = cam.field_of_view_deg();
    let (hw, hh) = match viewport {
        Viewport::Plane {
            distance_m,
            width_m,
            height_m,
        } => (0.5 * width_m / distance_m, 0.5 * height_m / distance_m),
        Viewport::VerticalFov { .. } => (1.0, 1.0),
    };
    let targets: Vec<Value> = plan
        .targets
        .iter()
        .map(|t| {
            let r = &t.rect;
            json!({
                "name": r.name,
                "drawn": t.drawn,
                "visibility_factor": t.visibility_factor,
                "corner": r.corner,
                "edge_u": r.edge_u,
                "edge_v": r.edge_v,
                "centre": sightline_analysis::maps::centre(r),
            })
        })
        .collect();
    let maps: Vec<Value> = plan
        .maps
        .iter()
        .zip(job.map_views())
        .map(|(spec, view)| {
            json!({
                "name": spec.name,
                "slug": sightline_analysis::maps::slug(&spec.name),
                "target": spec.targets.join(" or "),
                "targets": spec.targets,
                "z_m": spec.z_m,
                "nx": view.grid.nx,
                "ny": view.grid.ny,
                "min_xy": view.grid.min_xy,
                "max_xy": view.grid.max_xy,
                "spacing_m": view.grid.spacing_m,
                "visibility_factor": spec
                    .targets
                    .iter()
                    .filter_map(|n| plan.targets.iter().find(|t| &t.rect.name == n))
                    .map(|t| t.visibility_factor)
                    .fold(0.0, f64::max),
            })
        })
        .collect();
    let palette = &plan.look.palette;
    let source = job.source();
    json!({
        "sightline_version": env!("CARGO_PKG_VERSION"),
        "scene": plan.origin.as_ref().and_then(|p| p.file_name()).map(|n| n.to_string_lossy().to_string()),
        "format": job.case().format,
        "source": format!("{} ({})", source.label, source.kind.describe()),
        "bounds": [lo, hi],
        "camera": {
            "eye": cam.eye(),
            "look_at": look_at,
            "forward": cam.forward(),
            "resolution": [cam.width(), cam.height()],
            "field_of_view_deg": [hfov, vfov],
            "half_extent": [hw, hh],
            "viewport_toml": viewport_toml(plan, viewport),
        },
        "times": times,
        "frames": job.frames().iter().map(|p| p.ordinal).collect::<Vec<_>>(),
        "optics": {
            "mass_extinction_m2_per_g": plan.optics.mass_extinction_m2_per_kg / 1000.0,
        },
        "visibility_factor": plan.output.visibility_factor,
        "obscured_threshold": plan.output.obscured_threshold,
        "smoke": palette.smoke,
        "edges": palette.edges,
        // One palette for every geometry state (each state's materials are a prefix of it).
        "materials": states.last().map(|g| g.palette.iter().map(|m| json!({"label": m.label, "kind": m.kind, "colour": m.colour, "edge_class": m.edge_class})).collect::<Vec<_>>()).unwrap_or_default(),
        "geometry_states": (0..fast.state_count()).map(|s| json!({
            "removed": fast.removed(s).iter().map(|&i| job.case().domain.surfaces().get(i as usize).map(|x| x.name.clone()).unwrap_or_default()).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "frame_states": fast.frame_states(),
        "targets": targets,
        "maps": maps,
        "warnings": job.warnings(),
    })
}

/// The query of a request, percent-decoded.
struct Query(Vec<(String, String)>);

fn decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'+' => out.push(b' '),
            b'%' if i + 2 < bytes.len() => {
                let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok();
                match hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                    Some(b) => {
                        out.push(b);
                        i += 2;
                    }
                    None => out.push(b'%'),
                }
            }
            b => out.push(b),
        }
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

impl Query {
    fn parse(q: &str) -> Query {
        Query(
            q.split('&')
                .filter(|p| !p.is_empty())
                .map(|p| match p.split_once('=') {
                    Some((k, v)) => (decode(k), decode(v)),
                    None => (decode(p), String::new()),
                })
                .collect(),
        )
    }

    fn get(&self, key: &str) -> Option<&str> {
        self.0.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// Every key must be one of `known` and appear once.
    fn only(&self, known: &[&str]) -> Result<(), ApiError> {
        for (i, (k, _)) in self.0.iter().enumerate() {
            if !known.contains(&k.as_str()) {
                return Err(bad(format!("unknown parameter `{k}`; known: {}", known.join(", "))));
            }
            if self.0[..i].iter().any(|(o, _)| o == k) {
                return Err(bad(format!("parameter `{k}` given twice")));
            }
        }
        Ok(())
    }

    fn point(&self, key: &str, default: [f64; 3]) -> Result<[f64; 3], ApiError> {
        let Some(v) = self.get(key) else {
            return Ok(default);
        };
        let parts: Vec<&str> = v.split(',').collect();
        let values: Option<Vec<f64>> = parts
            .iter()
            .map(|p| p.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
            .collect();
        match values {
            Some(x) if x.len() == 3 => Ok([x[0], x[1], x[2]]),
            _ => Err(bad(format!(
                "`{key}` must be three finite numbers x,y,z in m, got `{v}`"
            ))),
        }
    }

    fn size(&self, key: &str, default: usize) -> Result<usize, ApiError> {
        let Some(v) = self.get(key) else {
            return Ok(default);
        };
        match v.parse::<usize>() {
            Ok(n) if (1..=MAX_SIDE).contains(&n) => Ok(n),
            _ => Err(bad(format!(
                "`{key}` must be a whole number of pixels in 1..={MAX_SIDE}, got `{v}`"
            ))),
        }
    }
}

/// A parsed camera request.
struct View {
    eye: [f64; 3],
    look_at: [f64; 3],
    width: usize,
    height: usize,
}

impl State {
    fn view(&self, q: &Query, default_size: bool) -> Result<View, ApiError> {
        let cam = &self.plan.cameras[0].camera;
        if q.get("eye").is_some() != q.get("look_at").is_some() {
            return Err(bad("give `eye` and `look_at` together"));
        }
        let eye = q.point("eye", cam.eye())?;
        let look_at = q.point("look_at", self.look_at)?;
        let (width, height) = if default_size {
            (cam.width(), cam.height())
        } else {
            (q.size("width", cam.width())?, q.size("height", cam.height())?)
        };
        if width * height > MAX_PIXELS {
            return Err(bad(format!(
                "{width}×{height} is over the limit of {MAX_PIXELS} pixels"
            )));
        }
        Ok(View {
            eye,
            look_at,
            width,
            height,
        })
    }

    fn camera(&self, v: &View) -> Result<Camera, ApiError> {
        Camera::new(
            v.eye,
            Aim::LookAt(v.look_at),
            [0.0, 0.0, 1.0],
            self.viewport,
            [v.width, v.height],
        )
        .map_err(|e| bad(format!("camera: {e}")))
    }

    fn time(&self, q: &Query) -> Result<f64, ApiError> {
        let Some(v) = q.get("t") else {
            return Err(bad("`t` (s) is required"));
        };
        let t = v
            .parse::<f64>()
            .ok()
            .filter(|t| t.is_finite())
            .ok_or_else(|| bad(format!("`t` must be a finite time in s, got `{v}`")))?;
        let (first, last) = (self.times[0], self.times[self.times.len() - 1]);
        let spacing = if self.times.len() > 1 {
            (last - first) / (self.times.len() - 1) as f64
        } else {
            0.0
        };
        let tol = (0.5 * spacing).max(1e-6);
        if t < first - tol || t > last + tol {
            return Err(bad(format!("`t` = {t} s is outside the frames, {first}..{last} s")));
        }
        Ok(t)
    }

    /// One frame for a camera: the job whose table is for it, or the least recently used one,
    /// moved there.
    fn frame(&self, v: &View, t: f64) -> Result<(FrameResult, Timing), ApiError> {
        let received_epoch_ms = epoch_ms();
        let camera = self.camera(v)?;
        let key = key_of(v.eye, v.look_at, v.width, v.height);
        let clock = Instant::now();
        let mut lease = self.pool.take(&key)?;
        let slot = lease.slot();
        let mut timing = Timing {
            received_epoch_ms,
            wait_ms: ms(clock),
            ..Timing::default()
        };
        if slot.key != key {
            let clock = Instant::now();
            slot.job.set_camera(camera).map_err(job_error)?;
            slot.key = key;
            timing.camera_ms = ms(clock);
        }
        let clock = Instant::now();
        let f = slot.job.frame_near(t).map_err(job_error)?;
        timing.frame_ms = ms(clock);
        Ok((f, timing))
    }

    /// τ of one frame for a camera by the moving-camera path ([`Fast`]): traced in one pass,
    /// or the product of the camera's kept table.
    fn fast_frame(&self, v: &View, t: f64) -> Result<(FastFrame, Timing), ApiError> {
        let received_epoch_ms = epoch_ms();
        let camera = self.camera(v)?;
        let key = key_of(v.eye, v.look_at, v.width, v.height);
        let clock = Instant::now();
        let _slot = self.fast_slots.take(&[0; 8])?;
        let wait_ms = ms(clock);
        let k = self.fast.frame_near(t);
        let f = self.fast.frame(&camera, &key, k).map_err(job_error)?;
        let timing = Timing {
            received_epoch_ms,
            wait_ms,
            camera_ms: if f.path == super::fast::Path::NewTable {
                f.trace_ms
            } else {
                0.0
            },
            frame_ms: if f.path == super::fast::Path::NewTable {
                f.product_ms
            } else {
                f.trace_ms + f.product_ms
            },
            alpha_ms: f.alpha_ms,
        };
        Ok((f, timing))
    }

    /// Every frame's target results at the scene's resolution, and each target's time of loss.
    fn targets(&self, v: &View) -> Result<Vec<u8>, ApiError> {
        let key = key_of(v.eye, v.look_at, v.width, v.height);
        if let Some(hit) = self.targets.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
            return Ok(hit.clone());
        }
        let camera = self.camera(v)?;
        let mut lease = self.pool.take(&key)?;
        let slot = lease.slot();
        if slot.key != key {
            slot.job.set_camera(camera).map_err(job_error)?;
            slot.key = key;
        }
        let job = &slot.job;
        use rayon::prelude::*;
        let frames = (0..job.frames().len())
            .into_par_iter()
            .map(|k| job.frame(k).map(|f| f.targets))
            .collect::<Result<Vec<_>, _>>()
            .map_err(job_error)?;
        drop(lease);
        let targets: Vec<Value> = self
            .plan
            .targets
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let visible: Vec<Option<bool>> = frames.iter().map(|f| f[i].visible).collect();
                let lost = visible.iter().position(|v| *v == Some(false)).map(|k| self.times[k]);
                json!({
                    "name": t.rect.name,
                    "drawn": t.drawn,
                    "visibility_factor": t.visibility_factor,
                    "pixels": frames.first().map(|f| f[i].pixels).unwrap_or(0),
                    "visible": visible,
                    "mean_optical_depth": frames.iter().map(|f| f[i].mean_optical_depth).collect::<Vec<_>>(),
                    "lost_at_s": lost,
                })
            })
            .collect();
        let body = serde_json::to_vec(&json!({
            "eye": v.eye,
            "look_at": v.look_at,
            "width": v.width,
            "height": v.height,
            "times": self.times,
            "targets": targets,
        }))
        .unwrap_or_default();
        let mut cache = self.targets.lock().unwrap_or_else(|e| e.into_inner());
        if cache.len() >= 16 {
            cache.clear();
        }
        cache.insert(key, body.clone());
        Ok(body)
    }
}

/// Where a request's time went (ms): waiting for a job, a new camera table, the frame.
#[derive(Debug, Default, Clone, Copy)]
struct Timing {
    /// Wall clock (ms since 1970) when the server began on the request.
    received_epoch_ms: f64,
    wait_ms: f64,
    camera_ms: f64,
    frame_ms: f64,
    /// Moving frames: reading α (0 when it was in memory).
    alpha_ms: f64,
}

impl Timing {
    /// A `Server-Timing` header value.
    fn header(&self) -> String {
        format!(
            "wait;dur={:.1}, camera;dur={:.1}, frame;dur={:.1}, alpha;dur={:.1}",
            self.wait_ms, self.camera_ms, self.frame_ms, self.alpha_ms
        )
    }
}

fn epoch_ms() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64() * 1e3)
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

/// A NumPy `.npy` (v1.0, little-endian float32, C order) of `rows × cols` values.
pub fn npy_f32(rows: usize, cols: usize, data: &[f32]) -> Vec<u8> {
    let dict = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({rows}, {cols}), }}");
    // Magic (6) + version (2) + length (2) + dict + padding + newline: a multiple of 64.
    let unpadded = 10 + dict.len() + 1;
    let pad = (64 - unpadded % 64) % 64;
    let header_len = dict.len() + pad + 1;
    let mut out = Vec::with_capacity(10 + header_len + 4 * data.len());
    out.extend(b"\x93NUMPY\x01\x00");
    out.extend((header_len as u16).to_le_bytes());
    out.extend(dict.as_bytes());
    out.extend(std::iter::repeat_n(b' ', pad));
    out.push(b'\n');
    for v in data {
        out.extend(v.to_le_bytes());
    }
    out
}

/// Map points as the folder's map pictures class them: 0 no data, 1 blocked, 2 seen, 3 lost.
fn map_states(m: &sightline_analysis::MapFrame) -> Vec<u8> {
    m.optical_depth
        .iter()
        .zip(&m.sees)
        .map(|(&v, &sees)| match v {
            v if v.is_nan() => 0,
            v if v.is_infinite() => 1,
            _ if sees => 2,
            _ => 3,
        })
        .collect()
}

/// The page's frame: header length (u32), JSON header, padding to 4 bytes, then f32 arrays.
fn frame_bundle(state: &State, v: &View, f: &FrameResult, timing: &Timing) -> Vec<u8> {
    let targets: Vec<Value> = state
        .plan
        .targets
        .iter()
        .zip(&f.targets)
        .map(|(t, r)| {
            json!({
                "name": t.rect.name,
                "pixels": r.pixels,
                "mean_optical_depth": r.mean_optical_depth,
                "transmission": r.transmission,
                "visible": r.visible,
            })
        })
        .collect();
    let maps: Vec<Value> = state
        .plan
        .maps
        .iter()
        .zip(&f.maps)
        .map(|(spec, m)| {
            json!({
                "name": spec.name,
                "points": m.points,
                "visible_fraction": m.visible_fraction,
                "blocked_fraction": m.blocked_fraction,
                "states": map_states(m),
            })
        })
        .collect();
    let mut arrays = vec!["optical_depth", "opacity"];
    if f.visibility.is_some() {
        arrays.push("visibility_distance_m");
    }
    let header = json!({
        "time_s": f.time_s,
        "frame": f.ordinal,
        "width": f.width,
        "height": f.height,
        "eye": v.eye,
        "look_at": v.look_at,
        "stats": {
            "mean_opacity": f.stats.mean,
            "lambda": f.stats.std_dev,
            "obscured_fraction": f.stats.obscured_fraction,
        },
        "visibility": f.visibility.as_ref().map(|l| json!({"mean_m": l.mean_m, "limited_fraction": l.limited_fraction})),
        "targets": targets,
        "maps": maps,
        "arrays": arrays,
        "quality": "still",
        "geometry_state": state.fast.frame_states()[state.fast.frame_near(f.time_s)],
        "server_ms": {"wait": timing.wait_ms, "camera": timing.camera_ms, "frame": timing.frame_ms},
        "received_epoch_ms": timing.received_epoch_ms,
        "sent_epoch_ms": epoch_ms(),
    });
    let head = serde_json::to_vec(&header).unwrap_or_default();
    let mut out = Vec::with_capacity(8 + head.len() + 12 * f.optical_depth.len());
    out.extend((head.len() as u32).to_le_bytes());
    out.extend(&head);
    while out.len() % 4 != 0 {
        out.push(b' ');
    }
    let mut push = |data: &[f32]| {
        for x in data {
            out.extend(x.to_le_bytes());
        }
    };
    push(&f.optical_depth);
    push(&f.opacity);
    if let Some(l) = &f.visibility {
        push(&l.distance_m);
    }
    out
}

/// A moving frame for the page, laid out as [`frame_bundle`]: τ (the page computes the opacity,
/// 1 − e^−τ, itself: half the bytes to send), the image statistics; no targets, maps or
/// visibility distances (the still frame brings those).
fn moving_bundle(state: &State, v: &View, f: &FastFrame, timing: &Timing) -> Vec<u8> {
    let op: Vec<f64> = f.tau.iter().map(|&t| sightline_render::optics::opacity(t)).collect();
    let stats = sightline_analysis::ImageStats::of(&op, state.plan.output.obscured_threshold);
    let header = json!({
        "time_s": f.time_s,
        "frame": f.ordinal,
        "width": v.width,
        "height": v.height,
        "eye": v.eye,
        "look_at": v.look_at,
        "quality": "moving",
        "path": f.path.name(),
        "geometry_state": state.fast.frame_states()[f.index],
        "stats": {
            "mean_opacity": stats.mean,
            "lambda": stats.std_dev,
            "obscured_fraction": stats.obscured_fraction,
        },
        "visibility": null,
        "arrays": ["optical_depth"],
        "server_ms": {"wait": timing.wait_ms, "camera": timing.camera_ms, "frame": timing.frame_ms, "alpha": timing.alpha_ms},
        // Wall clock (ms since 1970) when the request reached the server and as the answer
        // leaves: with the page's clock on the same machine, they split the wait for an answer
        // into the request's way there, the server's time and the answer's way back.
        "received_epoch_ms": timing.received_epoch_ms,
        "sent_epoch_ms": epoch_ms(),
    });
    let head = serde_json::to_vec(&header).unwrap_or_default();
    let mut out = Vec::with_capacity(8 + head.len() + 4 * f.tau.len());
    out.extend((head.len() as u32).to_le_bytes());
    out.extend(&head);
    while out.len() % 4 != 0 {
        out.push(b' ');
    }
    for &t in &f.tau {
        out.extend((t as f32).to_le_bytes());
    }
    out
}

/// Compares two strings in time independent of where they differ.
fn same_token(a: &str, b: &str) -> bool {
    a.len() == b.len() && a.bytes().zip(b.bytes()).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// A response body with its status and content type.
struct Answer {
    status: u16,
    mime: &'static str,
    body: Vec<u8>,
    timing: Option<Timing>,
}

fn error_answer(e: ApiError) -> Answer {
    Answer {
        status: e.status,
        mime: "application/json",
        body: serde_json::to_vec(&json!({"error": e.message})).unwrap_or_default(),
        timing: None,
    }
}

/// Answers one request.
pub fn handle(state: &State, request: tiny_http::Request) {
    let answer = route(state, &request).unwrap_or_else(error_answer);
    let header = |k: &str, v: &str| tiny_http::Header::from_bytes(k.as_bytes(), v.as_bytes()).ok();
    // With its length, not chunked: tiny_http's chunked writer sends a large body as many
    // small segments, which TCP then holds back (Nagle's rule against the page's delayed
    // acknowledgements): tens of ms per frame.
    let mut response = tiny_http::Response::from_data(answer.body)
        .with_status_code(answer.status)
        .with_chunked_threshold(usize::MAX);
    for h in [
        answer.timing.and_then(|t| header("Server-Timing", &t.header())),
        header("Content-Type", answer.mime),
        header("Cache-Control", "no-store"),
        header("X-Content-Type-Options", "nosniff"),
        header("Referrer-Policy", "no-referrer"),
        header(
            "Content-Security-Policy",
            "default-src 'self'; img-src 'self' blob: data:; connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'",
        ),
    ]
    .into_iter()
    .flatten()
    {
        response.add_header(h);
    }
    // The client may have gone; nothing to do then.
    let _ = request.respond(response);
}

fn route(state: &State, request: &tiny_http::Request) -> Result<Answer, ApiError> {
    if *request.method() != tiny_http::Method::Get {
        return Err(ApiError {
            status: 405,
            message: "only GET is served".into(),
        });
    }
    // A page of another site that resolves its own name to 127.0.0.1 sends its name as Host.
    let host_ok = request
        .headers()
        .iter()
        .find(|h| h.field.equiv("Host"))
        .map(|h| {
            let v = h.value.as_str();
            v == format!("127.0.0.1:{}", state.port) || v == format!("localhost:{}", state.port)
        })
        .unwrap_or(true);
    if !host_ok {
        return Err(ApiError {
            status: 403,
            message: "wrong Host: open the address sightline view printed".into(),
        });
    }
    let url = request.url();
    let (path, query) = url.split_once('?').unwrap_or((url, ""));
    let q = Query::parse(query);
    if !path.starts_with("/api/") {
        return match super::assets::find(path) {
            Some(a) => Ok(Answer {
                status: 200,
                mime: a.mime,
                body: a.body.to_vec(),
                timing: None,
            }),
            None => Err(ApiError {
                status: 404,
                message: format!("no such page: {path}"),
            }),
        };
    }
    match q.get("token") {
        Some(t) if same_token(t, &state.token) => {}
        _ => {
            return Err(ApiError {
                status: 401,
                message: "missing or wrong token: use the address sightline view printed".into(),
            })
        }
    }
    let json = |body: Vec<u8>| Answer {
        status: 200,
        mime: "application/json",
        body,
        timing: None,
    };
    match path {
        "/api/scene" => {
            q.only(&["token"])?;
            Ok(json(state.scene.clone()))
        }
        "/api/geometry" => {
            q.only(&["token", "state"])?;
            let n = state.geometry.len();
            let s = match q.get("state") {
                None => 0,
                Some(v) => v
                    .parse::<usize>()
                    .ok()
                    .filter(|&s| s < n)
                    .ok_or_else(|| bad(format!("`state` must be a geometry state in 0..{n}, got `{v}`")))?,
            };
            Ok(Answer {
                status: 200,
                mime: "application/octet-stream",
                body: state.geometry[s].clone(),
                timing: None,
            })
        }
        "/api/optical_depth" => {
            q.only(&["token", "t", "eye", "look_at", "width", "height"])?;
            let v = state.view(&q, false)?;
            let t = state.time(&q)?;
            let (f, timing) = state.fast_frame(&v, t)?;
            let tau: Vec<f32> = f.tau.iter().map(|&x| x as f32).collect();
            Ok(Answer {
                status: 200,
                mime: "application/octet-stream",
                body: npy_f32(v.height, v.width, &tau),
                timing: Some(timing),
            })
        }
        "/api/frame" => {
            q.only(&["token", "t", "eye", "look_at", "width", "height", "quality"])?;
            let v = state.view(&q, false)?;
            let t = state.time(&q)?;
            match q.get("quality") {
                None | Some("still") => {}
                Some("moving") => {
                    let (f, timing) = state.fast_frame(&v, t)?;
                    return Ok(Answer {
                        status: 200,
                        mime: "application/octet-stream",
                        body: moving_bundle(state, &v, &f, &timing),
                        timing: Some(timing),
                    });
                }
                Some(other) => return Err(bad(format!("`quality` must be `still` or `moving`, got `{other}`"))),
            }
            let (f, timing) = state.frame(&v, t)?;
            Ok(Answer {
                status: 200,
                mime: "application/octet-stream",
                body: frame_bundle(state, &v, &f, &timing),
                timing: Some(timing),
            })
        }
        "/api/targets" => {
            q.only(&["token", "eye", "look_at"])?;
            let v = state.view(&q, true)?;
            Ok(json(state.targets(&v)?))
        }
        _ => Err(ApiError {
            status: 404,
            message: format!("no such API: {path}"),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn queries_are_decoded() {
        let q = Query::parse("eye=1%2C2,3&t=5&x");
        assert_eq!(q.get("eye"), Some("1,2,3"));
        assert_eq!(q.get("t"), Some("5"));
        assert_eq!(q.get("x"), Some(""));
        assert_eq!(decode("%zz%4"), "%zz%4");
    }

    #[test]
    fn npy_header_is_aligned() {
        let b = npy_f32(2, 3, &[0.0; 6]);
        let header_len = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + header_len) % 64, 0);
        assert_eq!(b.len(), 10 + header_len + 24);
        assert_eq!(b[10 + header_len - 1], b'\n');
    }

    #[test]
    fn tokens_compare_whole() {
        assert!(same_token("abc", "abc"));
        assert!(!same_token("abc", "abd"));
        assert!(!same_token("abc", "ab"));
    }
}
