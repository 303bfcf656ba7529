//! The observers of a geometry state: the floor maps' grids and the routes' points, each
//! looking at its targets, with their lines of sight traced now or taken from the lines cache
//! an earlier run saved ([`crate::lines_cache`]).
//!
//! Invariant: the views made from saved lines equal those traced now (the same tables and point
//! states; the limits are recomputed by the same code). Units: m.
use super::*;
use crate::lines_cache::{lines_key, read_lines, CachedLines, LineSet, SavedSet, LINES_CACHE};
use sightline_analysis::maps::{centre, route_points, Observers, TargetLines};
use sightline_analysis::plane::{plane_pixel_count, PlaneCells};

/// Where a group's points come from.
pub(super) enum Placed {
    /// A floor map's grid.
    Map(MapGrid),
    /// A route, of this length (m).
    Route(f64),
}

/// A map's grid or a route's points with the targets they look at, before any line is cast.
pub(super) struct ObserverGroup<'p> {
    pub(super) points: Vec<[f64; 3]>,
    pub(super) looked: Vec<Looked<'p>>,
    pub(super) placed: Placed,
}

/// Every map of the plan (their points summed and checked against [`MAX_MAP_POINTS`] before
/// any is made), then every route, placed in `domain`.
pub(super) fn observer_groups<'p>(plan: &'p Plan, domain: &Domain) -> Result<Vec<ObserverGroup<'p>>, JobError> {
    let (lo, hi) = domain.bounds();
    let mut grids = Vec::with_capacity(plan.maps.len());
    let mut points = 0usize;
    for (i, spec) in plan.maps.iter().enumerate() {
        let grid = MapGrid::place(spec, lo, hi).map_err(|e| plan.bad(plan.map_key(i), e.to_string()))?;
        points = points.saturating_add(grid.nx * grid.ny);
        grids.push(grid);
    }
    if points > MAX_MAP_POINTS {
        return Err(plan.bad(
            "map",
            format!("the maps hold {points} points in all, more than {MAX_MAP_POINTS}; use a larger spacing_m or smaller areas"),
        ));
    }
    let mut groups = Vec::with_capacity(plan.maps.len() + plan.routes.len());
    for (spec, grid) in plan.maps.iter().zip(grids) {
        groups.push(ObserverGroup {
            points: grid.points(spec.z_m),
            looked: looked(plan, &spec.targets),
            placed: Placed::Map(grid),
        });
    }
    for (i, spec) in plan.routes.iter().enumerate() {
        let (points, length) = route_points(spec).map_err(|e| plan.bad(plan.route_key(i), e.to_string()))?;
        groups.push(ObserverGroup {
            points,
            looked: looked(plan, &spec.targets),
            placed: Placed::Route(length),
        });
    }
    Ok(groups)
}

/// The sets of lines of `groups`: per group, one per target, in order.
pub(super) fn line_sets<'a>(groups: &'a [ObserverGroup]) -> Vec<LineSet<'a>> {
    groups
        .iter()
        .flat_map(|g| {
            g.looked.iter().map(|t| LineSet {
                points: &g.points,
                goal: centre(t.rect),
            })
        })
        .collect()
}

/// The lines saved in `cache` for `sets` (and the cells of `plane`'s pixels), if its file is
/// this run's; a damaged file is a warning pushed to `warnings` (the lines are then traced
/// again and the file rewritten).
pub(super) fn cached_lines(
    cache: &dyn TableCache,
    key: &[u8; 32],
    sets: &[LineSet],
    plane: Option<(usize, f64)>,
    domain: &Domain,
    location: Location,
    warnings: &mut Vec<String>,
) -> Option<(Vec<SavedSet>, Option<PlaneCells>)> {
    let (mut reader, len) = cache.lines()?;
    let mut points: Vec<usize> = sets.iter().map(|s| s.points.len()).collect();
    points.extend(plane.map(|(axis, _)| plane_pixel_count(domain, axis)));
    let samples = domain.sample_count(location).unwrap_or(0);
    let damaged = |warnings: &mut Vec<String>, why: String| {
        warnings.push(format!(
            "the saved lines of sight of the maps and routes ({LINES_CACHE}) are damaged ({why}); traced again and rewritten"
        ));
        None
    };
    match read_lines(&mut reader, len, key, &points, samples, location) {
        CachedLines::Valid(mut saved) => {
            let cells = match plane {
                Some((axis, coord)) => match saved.pop().map(|set| plane_of_set(domain, axis, coord, set)) {
                    Some(Ok(cells)) => Some(cells),
                    Some(Err(why)) => return damaged(warnings, format!("the contour plane's set: {why}")),
                    None => return damaged(warnings, "the contour plane's set is missing".into()),
                },
                None => None,
            };
            Some((saved, cells))
        }
        CachedLines::Stale => None,
        CachedLines::Damaged(why) => damaged(warnings, why),
    }
}

/// The key of the lines of `sets` (and of `plane`'s cells), when the plan keeps them for later
/// runs.
pub(super) fn key_of(
    plan: &Plan,
    sets: &[LineSet],
    plane: Option<(usize, f64)>,
    location: Location,
    domain: &Domain,
    digest: &crate::cache::DomainDigest,
) -> Option<[u8; 32]> {
    (plan.output.reuse_table && (!sets.is_empty() || plane.is_some()))
        .then(|| lines_key(sets, plane, plan.method, location, domain, digest))
}

/// The plane's cells as a set of the lines cache: one row per pixel with its cell at weight 1
/// (none where there is no gas), the pixel open where it has a cell.
pub(super) fn plane_set(cells: &PlaneCells, samples: usize) -> Result<SavedSet, JobError> {
    let rows: Vec<Vec<(u32, f32)>> = cells
        .cells
        .iter()
        .map(|&c| {
            if c == PlaneCells::NO_CELL {
                Vec::new()
            } else {
                vec![(c, 1.0)]
            }
        })
        .collect();
    let states = cells
        .cells
        .iter()
        .map(|&c| {
            if c == PlaneCells::NO_CELL {
                PointState::NoData
            } else {
                PointState::Open
            }
        })
        .collect();
    Ok((RayTable::from_rows(samples, &rows)?, states))
}

/// The plane's cells from its saved set ([`plane_set`]'s layout, checked: at most one cell per
/// pixel, at weight 1, and the pixel open exactly where it has one).
fn plane_of_set(domain: &Domain, axis: usize, coord: f64, (table, states): SavedSet) -> Result<PlaneCells, String> {
    let mut cells = Vec::with_capacity(table.ray_count());
    for (p, state) in states.iter().enumerate() {
        let cell = match (table.row(p), state) {
            ((&[], _), PointState::NoData) => PlaneCells::NO_CELL,
            ((&[c], &[1.0]), PointState::Open) => c,
            _ => return Err(format!("pixel {p} is not one cell at weight 1 or no data")),
        };
        cells.push(cell);
    }
    PlaneCells::with_cells(domain, axis, coord, cells)
}

/// Each group's lines to each of its targets, traced through `tracer`.
pub(super) fn cast_lines(
    tracer: &Tracer,
    location: Location,
    groups: &[ObserverGroup],
) -> Result<Vec<Vec<TargetLines>>, JobError> {
    groups
        .iter()
        .map(|g| {
            g.looked
                .iter()
                .map(|t| TargetLines::prepare(tracer, location, &g.points, t).map_err(JobError::from))
                .collect()
        })
        .collect()
}

/// Each group's lines from the sets saved for [`line_sets`] of `groups`.
pub(super) fn saved_lines(groups: &[ObserverGroup], saved: Vec<SavedSet>) -> Vec<Vec<TargetLines>> {
    let mut saved = saved.into_iter();
    groups
        .iter()
        .map(|g| {
            g.looked
                .iter()
                .zip(saved.by_ref())
                .map(|(t, (table, state))| TargetLines::from_saved(&g.points, t, table, state))
                .collect()
        })
        .collect()
}

/// The maps' and the routes' views from their groups and lines.
pub(super) fn views(groups: Vec<ObserverGroup>, lines: Vec<Vec<TargetLines>>) -> (Vec<MapView>, Vec<RouteView>) {
    let (mut maps, mut routes) = (Vec::new(), Vec::new());
    for (g, lines) in groups.into_iter().zip(lines) {
        let observers = Observers {
            lines,
            points: g.points.len(),
        };
        match g.placed {
            Placed::Map(grid) => maps.push(MapView { grid, observers }),
            Placed::Route(length_m) => routes.push(RouteView {
                points: g.points,
                length_m,
                observers,
            }),
        }
    }
    (maps, routes)
}

/// The first state's lines, maps then routes, each map's or route's targets in order, as
/// [`line_sets`] orders them.
pub(super) fn state_lines<'s>(maps: &'s [MapView], routes: &'s [RouteView]) -> Vec<(&'s RayTable, &'s [PointState])> {
    maps.iter()
        .map(|m| &m.observers)
        .chain(routes.iter().map(|r| &r.observers))
        .flat_map(|o| o.lines.iter().map(|l| (&l.table, &l.state[..])))
        .collect()
}

use sightline_analysis::maps::PointState;
