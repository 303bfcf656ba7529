//! Frames while the camera moves or time is scrubbed: τ (and opacity) only, for any camera, as
//! fast as the traversal allows, and exactly the job's numbers.
//!
//! Role: the job ([`sightline_job::Job::set_camera`]) builds a full camera view for every new
//! camera (the ray table, the clear scene, target pixels, a table-size estimate) and each
//! frame reads the case from disk and computes maps and targets too. A moving camera needs none
//! of that: here a new camera's rays are traced and summed against the frame's α in one pass
//! ([`sightline_render::direct::camera_optical_depth`], no table stored); when the same camera
//! asks again (time scrubbed with a still camera) its ray table is built once and kept, and
//! every further frame is one sparse product. Each frame's α is kept in memory (a few frames'
//! worth, bounded in bytes), so scrubbing reads nothing from disk twice.
//!
//! Invariants: τ equals the job's for the same camera and time: the table product is the same
//! product the command runs (the same table, summed in the same order), and the one-pass trace
//! differs only by the table's `f32` weights (relative 1e-7). Geometry states (FDS
//! `HIDE_OBST`/`SHOW_OBST`) are the job's: one domain per set of removed solids, a frame traced
//! in the state of its time. Units: m, s, α in 1/m.
use super::pool::CameraKey;
use sightline_field::{Domain, Location};
use sightline_job::{Job, JobError};
use sightline_render::camera::Camera;
use sightline_render::direct::camera_optical_depth;
use sightline_render::table::{RayTable, TableError};
use sightline_render::traverse::TraceError;
use std::collections::VecDeque;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

/// Largest image whose ray table is kept for scrubbing (pixels); larger ones are always traced.
const MAX_TABLE_PIXELS: usize = 1 << 18;
/// Tables kept (camera × geometry state).
const TABLES: usize = 2;

/// How a frame was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Path {
    /// Traced and summed in one pass.
    Direct,
    /// The kept table's product.
    Table,
    /// The camera's table built now, then its product.
    NewTable,
}

impl Path {
    /// For the page and the tests.
    pub fn name(self) -> &'static str {
        match self {
            Path::Direct => "direct",
            Path::Table => "table",
            Path::NewTable => "new table",
        }
    }
}

/// τ of one frame for one camera, and where its time went (ms).
pub struct FastFrame {
    /// Frame number of the job's frames.
    pub index: usize,
    /// Output ordinal.
    pub ordinal: usize,
    /// Frame time (s).
    pub time_s: f64,
    /// τ per pixel, row 0 at the top.
    pub tau: Vec<f64>,
    /// How it was computed.
    pub path: Path,
    /// Reading the frame's α (0 when it was in memory).
    pub alpha_ms: f64,
    /// Tracing (one pass) or building the table.
    pub trace_ms: f64,
    /// The table's product.
    pub product_ms: f64,
}

struct Kept {
    key: CameraKey,
    state: usize,
    table: Arc<RayTable>,
}

#[derive(Default)]
struct Memory {
    /// α per frame index, most recent last.
    alpha: VecDeque<(usize, Arc<Vec<f32>>)>,
    alpha_bytes: usize,
    tables: VecDeque<Kept>,
    /// The camera of the last request traced in one pass.
    last_direct: Option<CameraKey>,
    /// Cameras whose table was over the memory allowance.
    too_big: Vec<CameraKey>,
}

/// The moving-camera renderer: the case and frames of a job of the plan, geometry states, and
/// what is kept between requests.
pub struct Fast {
    job: Job,
    location: Location,
    /// Bytes of α kept.
    alpha_allowance: usize,
    /// Bytes one kept table may take.
    table_allowance: usize,
    memory: Mutex<Memory>,
}

impl Fast {
    /// Takes over `job`: its case, frames, source, and the traversal of every geometry state
    /// of its frames.
    pub fn new(job: Job) -> Result<Fast, JobError> {
        let budget = sightline_job::job::memory_budget(job.plan());
        let location = job.source().location;
        Ok(Fast {
            alpha_allowance: (budget / 8).min(1 << 30) as usize,
            table_allowance: (budget / 8).min(1 << 30) as usize,
            job,
            location,
            memory: Mutex::new(Memory::default()),
        })
    }

    /// Number of geometry states.
    pub fn state_count(&self) -> usize {
        self.job.geometry_state_count()
    }

    /// Surfaces of the solids removed in state `s`.
    pub fn removed(&self, s: usize) -> &[u32] {
        self.job.removed_solids(s)
    }

    /// Geometry state of each frame.
    pub fn frame_states(&self) -> &[usize] {
        self.job.frame_states()
    }

    /// The domain of state `s`.
    pub fn domain(&self, s: usize) -> &Domain {
        self.job.state_domain(s)
    }

    fn memory(&self) -> MutexGuard<'_, Memory> {
        // Entries move whole; a panicked request leaves the memory consistent.
        self.memory.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// α (1/m) of frame `k` of the job's frames, from memory or read now.
    fn alpha(&self, k: usize) -> Result<(Arc<Vec<f32>>, bool), JobError> {
        {
            let mut m = self.memory();
            if let Some(i) = m.alpha.iter().position(|(f, _)| *f == k) {
                let entry = m.alpha.remove(i).expect("the position is in range");
                let a = entry.1.clone();
                m.alpha.push_back(entry);
                return Ok((a, true));
            }
        }
        let alpha = Arc::new(self.job.frame_alpha(k)?);
        let bytes = 4 * alpha.len();
        let mut m = self.memory();
        if bytes <= self.alpha_allowance && !m.alpha.iter().any(|(f, _)| *f == k) {
            while m.alpha_bytes + bytes > self.alpha_allowance {
                match m.alpha.pop_front() {
                    Some((_, old)) => m.alpha_bytes -= 4 * old.len(),
                    None => break,
                }
            }
            m.alpha_bytes += bytes;
            m.alpha.push_back((k, alpha.clone()));
        }
        Ok((alpha, false))
    }

    /// Reads every frame's α into memory while it fits the allowance (in the background, at
    /// start), so that the first scrub through time reads nothing from disk. Errors are left
    /// for the request that needs the frame to report.
    pub fn warm(&self) {
        for k in 0..self.job.frames().len() {
            let full = {
                let m = self.memory();
                m.alpha_bytes + m.alpha.front().map_or(0, |(_, a)| 4 * a.len()) > self.alpha_allowance
            };
            if full {
                break;
            }
            let _ = self.alpha(k);
        }
    }

    /// The index of the job's frame nearest `t` (s).
    pub fn frame_near(&self, t: f64) -> usize {
        let times: Vec<f64> = self.job.frames().iter().map(|p| p.time_s).collect();
        sightline_job::frames::nearest(&times, t)
    }

    /// τ of frame `k` for `camera` (whose key is `key`). The eye is checked first: a camera
    /// whose centre ray cannot start (outside the domain, inside a solid) is a setting error of
    /// `camera.eye`, as the job reports it.
    pub fn frame(&self, camera: &Camera, key: &CameraKey, k: usize) -> Result<FastFrame, JobError> {
        let s = self.job.frame_states()[k];
        let tracer = self.job.state_tracer(s)?;
        let plan = self.job.plan();
        let centre = camera.ray(camera.width() / 2, camera.height() / 2);
        tracer
            .trace(&centre, &mut Vec::new())
            .map_err(|e| JobError::setting(plan.origin.as_deref(), "camera.eye", e.to_string()))?;
        let clock = Instant::now();
        let (alpha, kept) = self.alpha(k)?;
        let alpha_ms = if kept { 0.0 } else { ms(clock) };
        let pick = &self.job.frames()[k];
        let mut out = FastFrame {
            index: k,
            ordinal: pick.ordinal,
            time_s: pick.time_s,
            tau: Vec::new(),
            path: Path::Direct,
            alpha_ms,
            trace_ms: 0.0,
            product_ms: 0.0,
        };
        // A kept table of this camera and state, or a reason to build one now: the camera asked
        // before (time scrubbed with the camera still).
        let (table, build) = {
            let mut m = self.memory();
            let table = m
                .tables
                .iter()
                .find(|t| &t.key == key && t.state == s)
                .map(|t| t.table.clone());
            let build = table.is_none()
                && m.last_direct.as_ref() == Some(key)
                && camera.pixel_count() <= MAX_TABLE_PIXELS
                && !m.too_big.contains(key);
            if table.is_none() && !build {
                m.last_direct = Some(*key);
            }
            (table, build)
        };
        let table = match table {
            Some(t) => {
                out.path = Path::Table;
                Some(t)
            }
            None if build => {
                let clock = Instant::now();
                let (table, _) = RayTable::build(&tracer, camera, self.location).map_err(|e| trace_error(plan, e))?;
                out.trace_ms = ms(clock);
                out.path = Path::NewTable;
                let table = Arc::new(table);
                let mut m = self.memory();
                if table.size_bytes() <= self.table_allowance {
                    if m.tables.len() >= TABLES {
                        m.tables.pop_front();
                    }
                    m.tables.push_back(Kept {
                        key: *key,
                        state: s,
                        table: table.clone(),
                    });
                } else {
                    if m.too_big.len() >= 64 {
                        m.too_big.clear();
                    }
                    m.too_big.push(*key);
                }
                Some(table)
            }
            None => None,
        };
        match table {
            Some(t) => {
                let clock = Instant::now();
                out.tau = t.optical_depth(&alpha)?;
                out.product_ms = ms(clock);
            }
            None => {
                let clock = Instant::now();
                out.tau =
                    camera_optical_depth(&tracer, camera, self.location, &alpha).map_err(|e| trace_error(plan, e))?;
                out.trace_ms = ms(clock);
            }
        }
        Ok(out)
    }
}

/// A pixel whose ray cannot start is the camera's fault (its eye); other errors are the data's.
fn trace_error(plan: &sightline_job::Plan, e: TableError) -> JobError {
    match e {
        TableError::Trace { source, .. }
            if matches!(source, TraceError::OutsideDomain(_) | TraceError::InsideSolid { .. }) =>
        {
            JobError::setting(plan.origin.as_deref(), "camera.eye", source.to_string())
        }
        other => other.into(),
    }
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}
