//! Floor maps: can a sign (or any target) be seen from each point of a horizontal plane?
//!
//! For a map at height z (m), a grid of observer points spaced `spacing_m` apart looks at the
//! target's centre. Each line of sight is a ray cut just before the target, stored once per
//! geometry in a ray table like the camera's; every frame then gives τ per point, and the point
//! sees the target while τ ≤ C (8 for light-emitting signs, 3 for reflecting targets; S = C/K
//! integrated along the line of sight). Because visibility is "bi-directional" (the paper), the
//! same map says from where a person could not see that target. A line of sight that reaches a
//! wall or solid before the target is blocked; points outside the domain or inside solids have
//! no data.
//!
//! Frames: map row 0 is the largest y (north up), column 0 the smallest x; point (r, c) sits at
//! the centre of its square. Units: m.
use sightline_field::{vec3, Location};
use sightline_render::compose::Sign;
use sightline_render::table::{RayTable, TableError};
use sightline_render::traverse::Tracer;
use sightline_render::Ray;

/// How far before the target centre a line of sight is cut, and how much earlier a surface
/// must be hit to count as blocking it (m): a sign mounted on a wall must not block itself.
const TARGET_TOL: f64 = 0.05;

/// The most observer points one map may have.
pub const MAX_MAP_POINTS: usize = 4_000_000;

/// A floor map as asked for.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MapSpec {
    /// Name (file names use its [`slug`]).
    pub name: String,
    /// Name of the target looked at.
    pub target: String,
    /// Eye height of the observers (m, absolute z).
    pub z_m: f64,
    /// Point spacing (m).
    pub spacing_m: f64,
    /// Lower corner `[x, y]` of the mapped area (m); `None`: the domain's.
    pub min_xy: Option<[f64; 2]>,
    /// Upper corner `[x, y]` (m); `None`: the domain's.
    pub max_xy: Option<[f64; 2]>,
}

/// What a map point can say.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointState {
    /// No observer can stand here (outside the domain, in a solid).
    NoData,
    /// A surface lies between the point and the target.
    Blocked,
    /// The line of sight is open; its τ decides.
    Open,
}

/// Why a map cannot be prepared.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// The area holds no point, or too many.
    #[error("{nx} × {ny} points: the area must hold at least one point and at most 4 million")]
    Size {
        /// Columns.
        nx: usize,
        /// Rows.
        ny: usize,
    },
    /// Building the lines of sight.
    #[error(transparent)]
    Table(#[from] TableError),
}

/// The placed grid of a map: where its points are.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MapGrid {
    /// Columns (x).
    pub nx: usize,
    /// Rows (y).
    pub ny: usize,
    /// Lower corner `[x, y]` of the area (m); point (r, c) is at
    /// `(min_x + (c + ½)·spacing, max_y − (r + ½)·spacing)`.
    pub min_xy: [f64; 2],
    /// Upper corner `[x, y]` (m).
    pub max_xy: [f64; 2],
    /// Point spacing (m).
    pub spacing_m: f64,
}

/// One map prepared for one geometry: its points, their state and the table of their lines of
/// sight.
#[derive(Debug, Clone)]
pub struct MapView {
    /// Where the points are.
    pub grid: MapGrid,
    /// State of each point, row-major, row 0 at the largest y.
    pub state: Vec<PointState>,
    /// The lines of sight.
    pub table: RayTable,
    /// The visibility constant C of the target.
    pub visibility_factor: f64,
}

/// A map at one frame.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MapFrame {
    /// τ per point, row-major (ny × nx): NaN where no one can stand, +∞ where a surface blocks.
    pub optical_depth: Vec<f32>,
    /// Points with data.
    pub points: usize,
    /// Fraction of them that see the target (τ ≤ C).
    pub visible_fraction: f64,
    /// Fraction of them whose line of sight a surface blocks.
    pub blocked_fraction: f64,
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

/// The centre of a target rectangle (m).
pub fn centre(target: &Sign) -> [f64; 3] {
    vec3::add(target.corner, vec3::scale(vec3::add(target.edge_u, target.edge_v), 0.5))
}

impl MapGrid {
    /// The grid of `spec` over a domain whose horizontal bounds are `lo`..`hi` (m).
    pub fn place(spec: &MapSpec, lo: [f64; 3], hi: [f64; 3]) -> Result<MapGrid, MapError> {
        let min_xy = spec.min_xy.unwrap_or([lo[0], lo[1]]);
        let max_xy = spec.max_xy.unwrap_or([hi[0], hi[1]]);
        let nx = ((max_xy[0] - min_xy[0]) / spec.spacing_m).floor().max(0.0) as usize;
        let ny = ((max_xy[1] - min_xy[1]) / spec.spacing_m).floor().max(0.0) as usize;
        if nx == 0 || ny == 0 || nx.saturating_mul(ny) > MAX_MAP_POINTS {
            return Err(MapError::Size { nx, ny });
        }
        Ok(MapGrid {
            nx,
            ny,
            min_xy,
            max_xy,
            spacing_m: spec.spacing_m,
        })
    }

    /// The observer point of row `r`, column `c` at height `z_m` (m).
    pub fn point(&self, r: usize, c: usize, z_m: f64) -> [f64; 3] {
        [
            self.min_xy[0] + (c as f64 + 0.5) * self.spacing_m,
            self.max_xy[1] - (r as f64 + 0.5) * self.spacing_m,
            z_m,
        ]
    }
}

impl MapView {
    /// Casts the lines of sight of `spec` from its grid to `target`'s centre through the
    /// tracer's domain, whose bounds are `lo`..`hi` (m).
    pub fn prepare(
        tracer: &Tracer,
        (lo, hi): ([f64; 3], [f64; 3]),
        location: Location,
        spec: &MapSpec,
        target: &Sign,
        visibility_factor: f64,
    ) -> Result<MapView, MapError> {
        let grid = MapGrid::place(spec, lo, hi)?;
        let goal = centre(target);
        let n = grid.nx * grid.ny;
        let (mut rays, mut limits, mut dist) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
        for r in 0..grid.ny {
            for c in 0..grid.nx {
                let p = grid.point(r, c, spec.z_m);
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
        let (table, hits) = RayTable::build_rays(tracer, &rays, &limits, location)?;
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
        Ok(MapView {
            grid,
            state,
            table,
            visibility_factor,
        })
    }

    /// τ per point for the extinction field `alpha` (1/m), and the fractions that see the
    /// target and are blocked.
    pub fn frame(&self, alpha: &[f32]) -> Result<MapFrame, TableError> {
        let tau = self.table.optical_depth(alpha)?;
        let optical_depth: Vec<f32> = tau
            .iter()
            .zip(&self.state)
            .map(|(&t, s)| match s {
                PointState::NoData => f32::NAN,
                PointState::Blocked => f32::INFINITY,
                PointState::Open => t as f32,
            })
            .collect();
        let points = self.state.iter().filter(|s| **s != PointState::NoData).count();
        let blocked = self.state.iter().filter(|s| **s == PointState::Blocked).count();
        let seen = optical_depth
            .iter()
            .zip(&self.state)
            .filter(|(v, s)| **s == PointState::Open && f64::from(**v) <= self.visibility_factor)
            .count();
        let frac = |k: usize| if points > 0 { k as f64 / points as f64 } else { 0.0 };
        Ok(MapFrame {
            optical_depth,
            points,
            visible_fraction: frac(seen),
            blocked_fraction: frac(blocked),
        })
    }
}
