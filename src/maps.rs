//! Floor maps: can a sign (or any target) be seen from each point of a horizontal plane?
//!
//! For a map at height z (m), a grid of observer points spaced `spacing_m` apart looks at the
//! target's centre. Each line of sight is a ray cut at the target, stored once per geometry in
//! a ray table like the camera's; every frame then gives τ per point, and the point sees the
//! target while τ ≤ C (8 for light-emitting signs, 3 for reflecting targets). A line of sight
//! that reaches a wall or solid before the target is blocked; points outside the domain or
//! inside solids have no data.
//!
//! Frames: map row 0 is the largest y (north up), column 0 the smallest x. Units: m.
use crate::error::{RunError, SceneError};
use crate::scene::{MapSpec, Plan};
use sightline_field::{vec3, Domain, Location};
use sightline_render::compose::Sign;
use sightline_render::table::RayTable;
use sightline_render::traverse::Tracer;
use sightline_render::Ray;
use sightline_report as report;

/// How far before the target centre a line of sight is cut, and how much earlier a surface
/// must be hit to count as blocking it (m): a sign mounted on a wall must not block itself.
const TARGET_TOL: f64 = 0.05;

/// What a map point can say.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointState {
    /// No observer can stand here (outside the domain, in a solid).
    NoData,
    /// A surface lies between the point and the target.
    Blocked,
    /// The line of sight is open; its τ decides.
    Open,
}

/// One map prepared for one geometry: its points, their state and the table of their lines of
/// sight.
pub struct MapView {
    /// File-name stem, from the map's name.
    pub slug: String,
    /// The spec.
    pub spec: MapSpec,
    /// Columns (x) and rows (y).
    pub size: (usize, usize),
    /// State of each point, row-major, row 0 at the largest y.
    pub state: Vec<PointState>,
    /// The lines of sight.
    pub table: RayTable,
    /// The visibility constant C of the target.
    pub visibility_factor: f64,
}

/// A file-name-safe stem of a map name.
pub fn slug(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    s.trim_matches('_').to_string()
}

fn centre(sign: &Sign) -> [f64; 3] {
    vec3::add(sign.corner, vec3::scale(vec3::add(sign.edge_u, sign.edge_v), 0.5))
}

/// Prepares every map of the plan for `domain`.
pub fn prepare(plan: &Plan, domain: &Domain, location: Location) -> Result<Vec<MapView>, RunError> {
    if plan.maps.is_empty() {
        return Ok(Vec::new());
    }
    let tracer = Tracer::new(domain, plan.method).map_err(|e| RunError::Output {
        path: "map".into(),
        message: e.to_string(),
    })?;
    let (lo, hi) = domain.bounds();
    let mut out = Vec::new();
    for (i, spec) in plan.maps.iter().enumerate() {
        let key = format!("map[{i}] ({})", spec.name);
        let (target, c) = plan
            .targets
            .iter()
            .find(|(t, _)| t.name == spec.target)
            .ok_or_else(|| SceneError::Value {
                path: plan.scene_path.clone(),
                key: key.clone(),
                message: format!("target '{}' is not a [[sign]] or [[target]] of the scene", spec.target),
            })?;
        let min = spec.min_xy.unwrap_or([lo[0], lo[1]]);
        let max = spec.max_xy.unwrap_or([hi[0], hi[1]]);
        let nx = ((max[0] - min[0]) / spec.spacing_m).floor() as usize;
        let ny = ((max[1] - min[1]) / spec.spacing_m).floor() as usize;
        if nx == 0 || ny == 0 || nx.saturating_mul(ny) > 4_000_000 {
            return Err(SceneError::Value {
                path: plan.scene_path.clone(),
                key,
                message: format!("{nx} × {ny} points: the area must hold at least one point and at most 4 million"),
            }
            .into());
        }
        let goal = centre(target);
        let mut rays = Vec::with_capacity(nx * ny);
        let mut limits = Vec::with_capacity(nx * ny);
        let mut dist = Vec::with_capacity(nx * ny);
        for r in 0..ny {
            let y = max[1] - (r as f64 + 0.5) * spec.spacing_m;
            for col in 0..nx {
                let p = [min[0] + (col as f64 + 0.5) * spec.spacing_m, y, spec.z_m];
                let d = vec3::norm(vec3::sub(goal, p));
                // A point on the target itself looks nowhere: no data.
                let ray = Ray::new(p, vec3::sub(goal, p)).filter(|_| d > 2.0 * TARGET_TOL);
                rays.push(ray.unwrap_or(Ray {
                    origin: [f64::NAN; 3],
                    dir: [1.0, 0.0, 0.0],
                }));
                limits.push((d - TARGET_TOL).max(0.0));
                dist.push(d);
            }
        }
        let (table, hits) = RayTable::build_rays(&tracer, &rays, &limits, location)?;
        let state = hits
            .iter()
            .zip(&dist)
            .zip(&rays)
            .map(|((h, &d), ray)| match h {
                _ if ray.origin[0].is_nan() => PointState::NoData,
                None => PointState::NoData,
                Some(hit) if hit.t < d - TARGET_TOL => PointState::Blocked,
                Some(_) => PointState::Open,
            })
            .collect();
        out.push(MapView {
            slug: slug(&spec.name),
            spec: spec.clone(),
            size: (nx, ny),
            state,
            table,
            visibility_factor: *c,
        });
    }
    Ok(out)
}

/// Per map of one frame: τ per point, written as `map_<slug>_NNNN.npy` (NaN no data, +∞
/// blocked) and a colour PNG; returns (points with data, fraction of them that see the target,
/// fraction blocked) per map.
pub fn render(plan: &Plan, maps: &[MapView], alpha: &[f32], stem: &str) -> Result<Vec<(usize, f64, f64)>, RunError> {
    let mut stats = Vec::with_capacity(maps.len());
    for m in maps {
        let tau = m.table.optical_depth(alpha)?;
        let values: Vec<f32> = tau
            .iter()
            .zip(&m.state)
            .map(|(&t, s)| match s {
                PointState::NoData => f32::NAN,
                PointState::Blocked => f32::INFINITY,
                PointState::Open => t as f32,
            })
            .collect();
        let (nx, ny) = m.size;
        let with_data = m.state.iter().filter(|s| **s != PointState::NoData).count();
        let blocked = m.state.iter().filter(|s| **s == PointState::Blocked).count();
        let seen = values
            .iter()
            .zip(&m.state)
            .filter(|(v, s)| **s == PointState::Open && f64::from(**v) <= m.visibility_factor)
            .count();
        if plan.arrays {
            report::write_npy_f32(plan.out_dir.join(format!("map_{}_{stem}.npy", m.slug)), ny, nx, &values)?;
        }
        if plan.images {
            // Green: seen (lighter as τ approaches C); red: too much smoke; grey: blocked;
            // white: no data.
            let rgb: Vec<[f32; 3]> = values
                .iter()
                .zip(&m.state)
                .map(|(&v, s)| match s {
                    PointState::NoData => [1.0, 1.0, 1.0],
                    PointState::Blocked => [0.25, 0.25, 0.25],
                    PointState::Open if f64::from(v) <= m.visibility_factor => {
                        let f = (f64::from(v) / m.visibility_factor) as f32;
                        [0.05 + 0.5 * f, 0.55 + 0.3 * f, 0.05 + 0.3 * f]
                    }
                    PointState::Open => [0.75, 0.05, 0.05],
                })
                .collect();
            // Each point becomes a square of pixels, so that small maps are readable.
            let k = (480 / nx.max(ny)).clamp(1, 16);
            let mut big = Vec::with_capacity(rgb.len() * k * k);
            for r in 0..ny {
                let row = &rgb[r * nx..(r + 1) * nx];
                for _ in 0..k {
                    for c in row {
                        big.extend(std::iter::repeat_n(*c, k));
                    }
                }
            }
            report::write_png_rgb8(
                plan.out_dir.join(format!("map_{}_{stem}.png", m.slug)),
                (nx * k) as u32,
                (ny * k) as u32,
                &big,
            )?;
        }
        let frac = |k: usize| {
            if with_data > 0 {
                k as f64 / with_data as f64
            } else {
                0.0
            }
        };
        stats.push((with_data, frac(seen), frac(blocked)));
    }
    Ok(stats)
}
