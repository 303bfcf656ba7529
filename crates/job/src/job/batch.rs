//! Frames computed a batch at a time.
//!
//! Role: a run's frames come in batches ([`Job::run_part`]); here each frame of a batch has its
//! α read (in parallel), then every table of its geometry state (cameras, maps, routes) takes
//! the products of all those frames in one pass over its entries
//! ([`RayTable::optical_depth_frames`]), then each frame's results are made (in parallel). A
//! table's bytes then cross the memory bus once per batch instead of once per frame.
//!
//! Invariant: the results are [`Job::compute_keeping`]'s for each unit, to the bit: the batched
//! product makes each frame's additions in the same order, and everything else is the same
//! code. Units: α in 1/m, τ dimensionless, distances in m.
use super::*;
use sightline_analysis::MapFrame;
use sightline_render::table::TauAndReach;

/// One unit of a batch: frame number and its range of the plan's cameras.
type Unit = (usize, std::ops::Range<usize>);

/// τ and, where known, the visibility distances of one camera for one frame.
type CameraTaus = (Vec<f64>, Option<Vec<Option<f64>>>);

/// What [`Job::compute_keeping`] gives for one unit: its results, and its frame's α if kept.
type UnitResult = (Vec<FrameResult>, Option<FrameAlpha>);

impl Job {
    /// [`Job::compute_keeping`] of each unit of `chunk`, as a run asks for them (`frame_level`
    /// for the units whose camera range starts at 0, their α kept when `save_frames`), in the
    /// order of `chunk`.
    pub(super) fn compute_batch(&self, chunk: &[Unit], save_frames: bool) -> Result<Vec<UnitResult>, JobError> {
        let ncam = self.plan.cameras.len();
        let mut alphas: Vec<Option<(Vec<f32>, usize)>> = chunk
            .par_iter()
            .map(|(k, _)| self.alpha(&self.picks[*k]).map(Some))
            .collect::<Result<_, _>>()?;
        let mut out: Vec<Option<UnitResult>> = (0..chunk.len()).map(|_| None).collect();
        let mut states: Vec<usize> = chunk.iter().map(|(k, _)| self.pick_state[*k]).collect();
        states.sort_unstable();
        states.dedup();
        for s in states {
            let state = &self.states[s];
            let members: Vec<usize> = (0..chunk.len()).filter(|&i| self.pick_state[chunk[i].0] == s).collect();
            let own: Vec<(Vec<f32>, usize)> = members.iter().filter_map(|&i| alphas[i].take()).collect();
            // Per member, per camera: the batched τ, or `None` (not its camera, or traced).
            let mut taus: Vec<Vec<Option<CameraTaus>>> = vec![(0..ncam).map(|_| None).collect(); members.len()];
            for (c, _) in self.plan.cameras.iter().enumerate() {
                let wanting: Vec<usize> = (0..members.len())
                    .filter(|&m| chunk[members[m]].1.contains(&c))
                    .collect();
                let views: Vec<&[f32]> = wanting.iter().map(|&m| own[m].0.as_slice()).collect();
                if let Some(per_frame) = self.camera_taus(state, c, &views)? {
                    for (m, t) in wanting.into_iter().zip(per_frame) {
                        taus[m][c] = Some(t);
                    }
                }
            }
            // Camera-free results for the members that carry them.
            let level: Vec<usize> = (0..members.len())
                .filter(|&m| ncam == 0 || chunk[members[m]].1.start == 0)
                .collect();
            let level_views: Vec<&[f32]> = level.iter().map(|&m| own[m].0.as_slice()).collect();
            let mut maps = transpose(
                state
                    .maps
                    .iter()
                    .map(|v| v.frames(&level_views))
                    .collect::<Result<Vec<_>, _>>()?,
                level.len(),
            );
            let mut routes = transpose(
                state
                    .routes
                    .iter()
                    .map(|r| r.observers.frames(&level_views))
                    .collect::<Result<Vec<_>, _>>()?,
                level.len(),
            );
            let mut level_of: Vec<Option<(Vec<MapFrame>, Vec<MapFrame>)>> = (0..members.len()).map(|_| None).collect();
            for (j, &m) in level.iter().enumerate() {
                level_of[m] = Some((std::mem::take(&mut maps[j]), std::mem::take(&mut routes[j])));
            }
            let made: Vec<(usize, UnitResult)> = members
                .par_iter()
                .zip(taus.into_par_iter())
                .zip(level_of.into_par_iter())
                .zip(own.into_par_iter())
                .map(|(((&i, cam_taus), level), (alpha, negative))| {
                    let (k, cams) = &chunk[i];
                    let pick = &self.picks[*k];
                    let mut results = Vec::with_capacity(cams.len().max(1));
                    if ncam == 0 {
                        results.push(FrameResult::empty(pick.ordinal, pick.time_s));
                    }
                    for (c, t) in cam_taus.into_iter().enumerate() {
                        if ncam == 0 || !cams.contains(&c) {
                            continue;
                        }
                        results.push(match t {
                            Some((tau, reach)) => self.finish_frame(pick, &state.cameras[c], c, tau, reach),
                            None => self.camera_frame(pick, state, c, &alpha)?,
                        });
                    }
                    let frame_level = level.is_some();
                    if let Some((maps, routes)) = level {
                        let first = &mut results[0];
                        first.maps = maps;
                        first.routes = routes;
                        first.beams = match &state.beams {
                            Some(beams) => beams.frame(&alpha)?,
                            None => Vec::new(),
                        };
                        first.negative_values = negative;
                    }
                    let kept = (save_frames && frame_level).then_some(FrameAlpha {
                        ordinal: pick.ordinal,
                        alpha,
                        negative,
                    });
                    Ok((i, (results, kept)))
                })
                .collect::<Result<_, JobError>>()?;
            for (i, r) in made {
                out[i] = Some(r);
            }
        }
        Ok(out.into_iter().flatten().collect())
    }

    /// τ (and distances where the table gives them) of camera `c` in `state` for each frame of
    /// `alphas`, as [`Job::camera_frame`] computes them, every product in one pass over the
    /// table; `None` when the camera has no table (traced frame by frame instead).
    fn camera_taus(
        &self,
        state: &GeometryState,
        c: usize,
        alphas: &[&[f32]],
    ) -> Result<Option<Vec<CameraTaus>>, JobError> {
        let view = &state.cameras[c];
        let Some(table) = &view.table else {
            return Ok(None);
        };
        if alphas.is_empty() {
            return Ok(Some(Vec::new()));
        }
        let vf = self.plan.output.visibility_factor;
        let domain = state.changed.as_ref().unwrap_or(&self.case.domain);
        let per_frame = match (&view.distance_table, domain) {
            (Some(cells), Domain::Rectilinear(mm)) => {
                let taus = table.optical_depth_frames(alphas)?;
                let means = alphas
                    .iter()
                    .map(|a| {
                        mm.node_to_cell_mean(a).ok_or(TableError::FrameSize {
                            found: a.len(),
                            expected: mm.node_count(),
                        })
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                let views: Vec<&[f32]> = means.iter().map(Vec::as_slice).collect();
                let reaches = cells.optical_depth_and_distance_frames(&views, vf)?;
                taus.into_iter()
                    .zip(reaches)
                    .map(|(tau, (_, reach))| (tau, Some(reach)))
                    .collect()
            }
            _ if table.is_ordered() => table
                .optical_depth_and_distance_frames(alphas, vf)?
                .into_iter()
                .map(|(tau, reach): TauAndReach| (tau, Some(reach)))
                .collect(),
            _ => table
                .optical_depth_frames(alphas)?
                .into_iter()
                .map(|tau| (tau, None))
                .collect(),
        };
        Ok(Some(per_frame))
    }
}

/// `[item][frame]` to `[frame][item]`, for `frames` frames.
fn transpose<T>(per_item: Vec<Vec<T>>, frames: usize) -> Vec<Vec<T>> {
    let mut out: Vec<Vec<T>> = (0..frames).map(|_| Vec::with_capacity(per_item.len())).collect();
    for item in per_item {
        for (f, x) in item.into_iter().enumerate() {
            out[f].push(x);
        }
    }
    out
}
