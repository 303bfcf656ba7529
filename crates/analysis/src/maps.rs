//! Floor maps and routes: can a person standing at each point see any of the map's signs?
//!
//! For a map at height z (m), a grid of observer points spaced `spacing_m` apart looks at the
//! centre of each of its targets; a route's points are spread along its waypoints. Each line of
//! sight is a ray cut just before the target, stored once per geometry in a ray table like the
//! camera's; every frame then gives τ per point and target, and a point sees a target while
//! τ ≤ its limit (C, or C·cos θ for a sign that faces one way: [`Facing::tau_limit`]; C is 8 for
//! light-emitting signs, 3 for reflecting targets; S = C/K integrated along the line of sight).
//! A point sees the map if it sees any of its targets. Because visibility is "bi-directional"
//! (the paper), the same map says from where a person could not see those targets. A line of
//! sight that reaches a wall or solid before the target is blocked; points outside the domain or
//! inside solids have no data. [`LossClock`] turns the frames into each point's time of loss.
//!
//! Frames: map row 0 is the largest y (north up), column 0 the smallest x; point (r, c) sits at
//! the centre of its square. Units: m, s.
use crate::targets::Facing;
use rayon::prelude::*;
use sightline_field::{vec3, Location};
use sightline_render::compose::Sign;
use sightline_render::table::{RayTable, TableError};
use sightline_render::traverse::Tracer;
use sightline_render::Ray;

/// How far before the target centre a line of sight is cut, and how much earlier a surface
/// must be hit to count as blocking it (m): a sign mounted on a wall must not block itself.
pub const TARGET_TOL: f64 = 0.05;

/// The most observer points one map may have.
pub const MAX_MAP_POINTS: usize = 4_000_000;

/// A floor map as asked for.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MapSpec {
    /// Name (file names use its [`slug`]).
    pub name: String,
    /// Names of the targets looked at; a point sees the map if it sees any of them.
    pub targets: Vec<String>,
    /// Eye height of the observers (m, absolute z).
    pub z_m: f64,
    /// Point spacing (m).
    pub spacing_m: f64,
    /// Lower corner `[x, y]` of the mapped area (m); `None`: the domain's.
    pub min_xy: Option<[f64; 2]>,
    /// Upper corner `[x, y]` (m); `None`: the domain's.
    pub max_xy: Option<[f64; 2]>,
}

/// A route as asked for: a person walking from waypoint to waypoint at eye height `z_m`.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteSpec {
    /// Name.
    pub name: String,
    /// Waypoints `[x, y]` (m), at least two.
    pub waypoints: Vec<[f64; 2]>,
    /// Names of the targets looked at; a route point sees the route's signs if it sees any.
    pub targets: Vec<String>,
    /// Eye height (m, absolute z).
    pub z_m: f64,
    /// Spacing of the points along the route (m).
    pub spacing_m: f64,
}

/// A target as the observers see it: its rectangle, C and which way it faces.
#[derive(Debug, Clone, Copy)]
pub struct Looked<'a> {
    /// The rectangle.
    pub rect: &'a Sign,
    /// Visibility constant C.
    pub visibility_factor: f64,
    /// Which way it faces.
    pub facing: Facing,
}

/// What a line of sight from an observer point can say.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointState {
    /// No observer can stand here (outside the domain, in a solid).
    NoData,
    /// A surface lies between the point and the target (for several targets: every one).
    Blocked,
    /// The line of sight is open; its τ decides.
    Open,
}

/// Why a map or route cannot be prepared.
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
    /// A route that is too short or too long.
    #[error("the route gives {0} points; it needs a positive length and at most 4 million points")]
    Route(usize),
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

/// The lines of sight from a set of observer points to one target, for one geometry.
#[derive(Debug, Clone)]
pub struct TargetLines {
    /// State of each point's line.
    pub state: Vec<PointState>,
    /// The largest τ at which each point sees the target (C·cos θ; −∞: never, from behind or
    /// too far).
    pub limit: Vec<f64>,
    /// The lines of sight.
    pub table: RayTable,
}

/// Observer points (a map's grid or a route's points) looking at one or more targets.
#[derive(Debug, Clone)]
pub struct Observers {
    /// Per target, in the order asked for.
    pub lines: Vec<TargetLines>,
    /// Number of points.
    pub points: usize,
}

/// One map prepared for one geometry: its grid and the lines of sight of its points.
#[derive(Debug, Clone)]
pub struct MapView {
    /// Where the points are.
    pub grid: MapGrid,
    /// The points (row-major, row 0 at the largest y) and their lines of sight.
    pub observers: Observers,
}

/// One route prepared for one geometry.
#[derive(Debug, Clone)]
pub struct RouteView {
    /// The points along the route (m), from the first waypoint to the last.
    pub points: Vec<[f64; 3]>,
    /// The route's length (m).
    pub length_m: f64,
    /// Their lines of sight.
    pub observers: Observers,
}

/// Observer points at one frame (a map's or a route's).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MapFrame {
    /// τ per point to the target it sees best (smallest τ/limit): NaN where no one can stand,
    /// +∞ where surfaces block every target.
    pub optical_depth: Vec<f32>,
    /// Whether each point sees at least one target.
    pub sees: Vec<bool>,
    /// Points with data.
    pub points: usize,
    /// Fraction of them that see a target.
    pub visible_fraction: f64,
    /// Fraction of them whose every line of sight a surface blocks.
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

    /// Every point, row-major, at height `z_m` (m).
    pub fn points(&self, z_m: f64) -> Vec<[f64; 3]> {
        (0..self.ny)
            .flat_map(|r| (0..self.nx).map(move |c| (r, c)))
            .map(|(r, c)| self.point(r, c, z_m))
            .collect()
    }
}

impl TargetLines {
    /// Casts the lines of sight from `points` to `target`'s centre through the tracer's domain.
    pub fn prepare(
        tracer: &Tracer,
        location: Location,
        points: &[[f64; 3]],
        target: &Looked,
    ) -> Result<TargetLines, TableError> {
        let goal = centre(target.rect);
        let n = points.len();
        let (mut rays, mut limits, mut dist) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
        for &p in points {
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
        Ok(TargetLines::from_saved(points, target, table, state))
    }

    /// The lines from `points` to `target` given their table and point states as
    /// [`TargetLines::prepare`] made them (saved by an earlier run): only the limits are
    /// computed. Only open lines keep their rows: a blocked or data-less point's τ is never
    /// looked at, so no product adds it up.
    pub fn from_saved(points: &[[f64; 3]], target: &Looked, table: RayTable, state: Vec<PointState>) -> TargetLines {
        let table = table.with_rows_emptied(|p| state.get(p) == Some(&PointState::Open));
        let goal = centre(target.rect);
        let limit = points
            .iter()
            .map(|&p| target.facing.tau_limit(target.visibility_factor, goal, p))
            .collect();
        TargetLines { state, limit, table }
    }
}

impl Observers {
    /// The lines of sight from `points` to each of `targets`.
    pub fn prepare(
        tracer: &Tracer,
        location: Location,
        points: &[[f64; 3]],
        targets: &[Looked],
    ) -> Result<Observers, TableError> {
        let lines = targets
            .iter()
            .map(|t| TargetLines::prepare(tracer, location, points, t))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Observers {
            lines,
            points: points.len(),
        })
    }

    /// The points at the frame whose extinction is `alpha` (1/m).
    pub fn frame(&self, alpha: &[f32]) -> Result<MapFrame, TableError> {
        let taus = self
            .lines
            .iter()
            .map(|l| l.table.optical_depth(alpha))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(self.at(&taus))
    }

    /// [`Observers::frame`] of each of `alphas` (one α per frame), each line table's products
    /// computed for all frames in one pass ([`sightline_render::table::RayTable::optical_depth_frames`]):
    /// the same results.
    pub fn frames(&self, alphas: &[&[f32]]) -> Result<Vec<MapFrame>, TableError> {
        // Per line: τ per frame.
        let per_line = self
            .lines
            .iter()
            .map(|l| l.table.optical_depth_frames(alphas))
            .collect::<Result<Vec<_>, _>>()?;
        Ok((0..alphas.len())
            .into_par_iter()
            .map(|f| {
                let taus: Vec<&[f64]> = per_line.iter().map(|t| t[f].as_slice()).collect();
                self.at(&taus)
            })
            .collect())
    }

    /// The points given each line's τ per point.
    fn at<T: AsRef<[f64]>>(&self, taus: &[T]) -> MapFrame {
        let n = self.points;
        let (mut optical_depth, mut sees) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let (mut with_data, mut blocked, mut seen) = (0usize, 0usize, 0usize);
        for p in 0..n {
            // The target seen best: the smallest τ/limit over the open lines (limits ≤ 0 last).
            let mut best: Option<(f64, f64)> = None; // (score, τ)
            let (mut any_data, mut any_open, mut sees_one) = (false, false, false);
            for (lines, tau) in self.lines.iter().zip(taus) {
                match lines.state[p] {
                    PointState::NoData => continue,
                    PointState::Blocked => any_data = true,
                    PointState::Open => {
                        any_data = true;
                        any_open = true;
                        let (t, lim) = (tau.as_ref()[p], lines.limit[p]);
                        sees_one |= t <= lim;
                        let score = if lim > 0.0 { t / lim } else { f64::INFINITY };
                        if best.is_none_or(|(s, bt)| score < s || (score == s && t < bt)) {
                            best = Some((score, t));
                        }
                    }
                }
            }
            let value = match (any_data, best) {
                (false, _) => f32::NAN,
                (true, Some((_, t))) => t as f32,
                (true, None) => f32::INFINITY,
            };
            with_data += usize::from(any_data);
            blocked += usize::from(any_data && !any_open);
            seen += usize::from(sees_one);
            optical_depth.push(value);
            sees.push(sees_one);
        }
        let frac = |k: usize| {
            if with_data > 0 {
                k as f64 / with_data as f64
            } else {
                0.0
            }
        };
        MapFrame {
            optical_depth,
            sees,
            points: with_data,
            visible_fraction: frac(seen),
            blocked_fraction: frac(blocked),
        }
    }

    /// Whether any line of point `p` has data.
    pub fn has_data(&self, p: usize) -> bool {
        self.lines.iter().any(|l| l.state[p] != PointState::NoData)
    }

    /// Whether every line of point `p` that has data is blocked (and one has data).
    pub fn all_blocked(&self, p: usize) -> bool {
        self.has_data(p) && self.lines.iter().all(|l| l.state[p] != PointState::Open)
    }
}

impl MapView {
    /// Casts the lines of sight of `spec` from its grid to each target through the tracer's
    /// domain, whose bounds are `lo`..`hi` (m).
    pub fn prepare(
        tracer: &Tracer,
        (lo, hi): ([f64; 3], [f64; 3]),
        location: Location,
        spec: &MapSpec,
        targets: &[Looked],
    ) -> Result<MapView, MapError> {
        let grid = MapGrid::place(spec, lo, hi)?;
        let observers = Observers::prepare(tracer, location, &grid.points(spec.z_m), targets)?;
        Ok(MapView { grid, observers })
    }

    /// τ per point for the extinction field `alpha` (1/m), and the fractions that see a
    /// target and are blocked.
    pub fn frame(&self, alpha: &[f32]) -> Result<MapFrame, TableError> {
        self.observers.frame(alpha)
    }

    /// [`MapView::frame`] of each of `alphas`, in one pass over each line table.
    pub fn frames(&self, alphas: &[&[f32]]) -> Result<Vec<MapFrame>, TableError> {
        self.observers.frames(alphas)
    }
}

/// The points of a route: from the first waypoint to the last, `spacing_m` apart along each
/// leg (each leg split into equal steps no longer than that), every waypoint included once.
pub fn route_points(spec: &RouteSpec) -> Result<(Vec<[f64; 3]>, f64), MapError> {
    let mut points = Vec::new();
    let mut length = 0.0;
    for (i, leg) in spec.waypoints.windows(2).enumerate() {
        let (a, b) = (leg[0], leg[1]);
        let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        length += d;
        let steps = (d / spec.spacing_m).ceil();
        if !steps.is_finite() || steps > MAX_MAP_POINTS as f64 {
            return Err(MapError::Route(usize::MAX));
        }
        let steps = (steps as usize).max(1);
        let first = if i == 0 { 0 } else { 1 };
        for k in first..=steps {
            let f = k as f64 / steps as f64;
            points.push([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), spec.z_m]);
            if points.len() > MAX_MAP_POINTS {
                return Err(MapError::Route(points.len()));
            }
        }
    }
    if points.len() < 2 || length.is_nan() || length <= 0.0 {
        return Err(MapError::Route(points.len()));
    }
    Ok((points, length))
}

impl RouteView {
    /// Casts the lines of sight of the route's points to each target.
    pub fn prepare(
        tracer: &Tracer,
        location: Location,
        spec: &RouteSpec,
        targets: &[Looked],
    ) -> Result<RouteView, MapError> {
        let (points, length_m) = route_points(spec)?;
        let observers = Observers::prepare(tracer, location, &points, targets)?;
        Ok(RouteView {
            points,
            length_m,
            observers,
        })
    }
}

/// What a time-of-loss array holds where no one can stand.
pub const LOSS_NO_DATA: f32 = -1.0;
/// What it holds where surfaces block every line of sight in every frame.
pub const LOSS_BLOCKED: f32 = -2.0;

/// Each point's time of loss over a run: the first frame time from which the point sees none
/// of its targets for the rest of the run (the time of the first frame after the last one in
/// which it sees one; the first frame's time if it never sees one); NaN if it still sees one
/// in the last frame. Frames may come in any order; only their times matter (s).
#[derive(Debug, Clone, Default)]
pub struct LossClock {
    times: Vec<f64>,
    last_seen_s: Vec<f64>,
    data: Vec<bool>,
    open: Vec<bool>,
}

impl LossClock {
    /// A clock for `points` points.
    pub fn new(points: usize) -> LossClock {
        LossClock {
            times: Vec::new(),
            last_seen_s: vec![f64::NEG_INFINITY; points],
            data: vec![false; points],
            open: vec![false; points],
        }
    }

    /// Records the frame at `time_s`: which points see a target, which have data and which have
    /// an open line (from [`Observers::has_data`] / [`Observers::all_blocked`]).
    pub fn record(&mut self, time_s: f64, frame: &MapFrame) {
        self.times.push(time_s);
        let n = self
            .last_seen_s
            .len()
            .min(frame.sees.len())
            .min(frame.optical_depth.len());
        let points = frame.sees[..n]
            .iter()
            .zip(&frame.optical_depth[..n])
            .zip(self.data[..n].iter_mut().zip(&mut self.open[..n]))
            .zip(&mut self.last_seen_s[..n]);
        for (((&sees, &v), (data, open)), last_seen) in points {
            *data |= !v.is_nan();
            *open |= v.is_finite();
            if sees && time_s > *last_seen {
                *last_seen = time_s;
            }
        }
    }

    /// The time of loss per point (s): NaN never lost, [`LOSS_NO_DATA`], [`LOSS_BLOCKED`].
    pub fn finish(&self) -> Vec<f32> {
        let mut times = self.times.clone();
        times.sort_by(f64::total_cmp);
        times.dedup();
        let last = times.last().copied().unwrap_or(f64::NAN);
        (0..self.last_seen_s.len())
            .map(|p| {
                if !self.data[p] {
                    return LOSS_NO_DATA;
                }
                if !self.open[p] {
                    return LOSS_BLOCKED;
                }
                let seen = self.last_seen_s[p];
                if seen >= last {
                    return f32::NAN;
                }
                // The first frame after the last one that saw a target.
                let next = times.partition_point(|&t| t <= seen);
                times.get(next).map_or(f32::NAN, |&t| t as f32)
            })
            .collect()
    }

    /// The earliest time of loss over points with data (s), NaN when none is lost: a route's
    /// time of loss, the first time from which some stretch of it sees no sign for the rest of
    /// the run.
    pub fn earliest(&self) -> f64 {
        self.finish()
            .iter()
            .filter(|t| t.is_finite() && **t >= 0.0 || **t == LOSS_BLOCKED)
            .map(|&t| {
                if t == LOSS_BLOCKED {
                    self.first_time()
                } else {
                    f64::from(t)
                }
            })
            .fold(f64::NAN, f64::min)
    }

    fn first_time(&self) -> f64 {
        self.times.iter().copied().fold(f64::NAN, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::targets::Facing;
    use sightline_field::{Domain, MultiMesh, RectGrid};
    use sightline_render::traverse::{Method, Tracer};

    /// The frames of a map computed together (one pass over each line table for all frames)
    /// equal each frame computed alone, to the bit.
    #[test]
    fn frames_together_equal_each_frame_alone() {
        // Coarse cells, dense points: the line tables are long against the field, so their
        // frames are interleaved.
        let grid = RectGrid::uniform("room", [0.0; 3], [6.0, 4.0, 3.0], [12, 8, 6]).unwrap();
        let domain = Domain::Rectilinear(MultiMesh::new(vec![grid], vec![], vec![]).unwrap());
        let tracer = Tracer::new(&domain, Method::Exact).unwrap();
        let sign = Sign {
            name: "exit".into(),
            corner: [5.99, 1.5, 2.0],
            edge_u: [0.0, 1.0, 0.0],
            edge_v: [0.0, 0.0, 0.4],
            colour: [0.0, 1.0, 0.0],
        };
        let looked = [Looked {
            rect: &sign,
            visibility_factor: 8.0,
            facing: Facing::default(),
        }];
        let spec = MapSpec {
            name: "floor".into(),
            targets: vec!["exit".into()],
            z_m: 1.8,
            spacing_m: 0.1,
            min_xy: None,
            max_xy: None,
        };
        let view = MapView::prepare(&tracer, domain.bounds(), Location::Cell, &spec, &looked).unwrap();
        let n = domain.cell_count();
        let table = &view.observers.lines[0].table;
        assert!(
            table.entry_count() >= 4 * n,
            "{} entries over {n} cells",
            table.entry_count()
        );
        // 11 frames (a full batch and a partial one), smoke thickening and moving.
        let frames: Vec<Vec<f32>> = (0..11)
            .map(|f| {
                (0..n)
                    .map(|i| 0.5 * f as f32 * ((i * 31 + f * 7) % 13) as f32 / 13.0)
                    .collect()
            })
            .collect();
        let views: Vec<&[f32]> = frames.iter().map(Vec::as_slice).collect();
        let together = view.frames(&views).unwrap();
        assert_eq!(together.len(), frames.len());
        let bits = |m: &MapFrame| m.optical_depth.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let mut seen = Vec::new();
        for (f, alpha) in frames.iter().enumerate() {
            let alone = view.frame(alpha).unwrap();
            assert_eq!(bits(&together[f]), bits(&alone), "frame {f}");
            assert_eq!(together[f].sees, alone.sees, "frame {f}");
            assert_eq!(together[f].visible_fraction, alone.visible_fraction);
            seen.push(alone.visible_fraction);
        }
        // Not a trivial map: clear at first, less visible as the smoke thickens.
        assert_eq!(seen[0], 1.0, "{seen:?}");
        assert!(seen[10] < seen[0], "{seen:?}");
    }
}
