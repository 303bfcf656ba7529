//! The ray table: every ray's list of (sample id, weight), built once per camera and geometry,
//! so that each time step is one sparse product τ = A·α (the paper's "index table").
//!
//! Invariants: rows are rays in pixel order. For cell data a row lists the ray's segments in
//! the order the ray crosses them, each weight the segment's length (m), so the running sum of
//! weights is the distance along the ray; for node data ids are strictly increasing (the
//! weights of one node summed), each weight the exact integral over the ray of the node's
//! trilinear basis function (so τ = Σ w·α integrates the trilinear interpolant exactly). Storage is CSR with `u32`
//! ids and `f32` weights; products accumulate in f64.
use crate::camera::Camera;
use crate::ray::{Hit, Ray, Segment};
use crate::traverse::{TraceError, Tracer};
use rayon::prelude::*;
use sightline_field::{Domain, Location, MultiMesh};
use thiserror::Error;

/// Rays per parallel work item: large enough to amortise scheduling, small enough to balance.
const RAYS_PER_CHUNK: usize = 256;
/// τ per ray and, per ray, the distance at which τ reaches a limit (see
/// [`RayTable::optical_depth_and_distance`]).
pub type TauAndReach = (Vec<f64>, Vec<Option<f64>>);

/// A distance walk of the batched product: the limit τ, per lane whether every row is walked
/// (not only those whose sum reaches the limit), and the lanes in use.
type LaneWalk<'a, const B: usize> = (f64, &'a [bool; B], usize);

/// Frames whose products [`RayTable::optical_depth_frames`] computes in one pass over a table.
pub const FRAME_BATCH: usize = 8;

/// Why a table cannot be built or read.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum TableError {
    /// A ray could not be traced.
    #[error("pixel (column {col}, row {row}): {source}")]
    Trace {
        /// Column.
        col: usize,
        /// Row.
        row: usize,
        /// Why.
        #[source]
        source: TraceError,
    },
    /// Node data on a mesh kind that has no nodes.
    #[error("node-located data needs a rectilinear domain")]
    NodesOnPolyhedral,
    /// A frame with the wrong number of samples.
    #[error("the frame has {found} samples but the table expects {expected}")]
    FrameSize {
        /// Found.
        found: usize,
        /// Expected.
        expected: usize,
    },
    /// Bytes that are not a saved table.
    #[error("not a sightline ray table: {0}")]
    Corrupt(String),
}

/// A compressed sparse row matrix of ray weights.
#[derive(Debug, Clone, PartialEq)]
pub struct RayTable {
    offsets: Vec<u64>,
    ids: Vec<u32>,
    weights: Vec<f32>,
    location: Location,
    samples: usize,
}

/// Adds to `out` the (sample, weight) pairs of one segment of `ray`.
///
/// Cell data: the segment's length. Node data: two-point Gauss–Legendre over the segment of each
/// trilinear basis function of the segment's cell; the basis restricted to a line is a cubic in
/// t, which two-point Gauss integrates exactly.
pub fn segment_weights(
    domain: &Domain,
    location: Location,
    ray: &Ray,
    seg: &Segment,
    out: &mut Vec<(u32, f64)>,
) -> Result<(), TableError> {
    match location {
        Location::Cell => {
            out.push((seg.cell, seg.length()));
            Ok(())
        }
        Location::Node => match domain {
            Domain::Rectilinear(mm) => {
                node_weights(mm, ray, seg, out);
                Ok(())
            }
            Domain::Polyhedral(_) => Err(TableError::NodesOnPolyhedral),
        },
    }
}

/// The eight trilinear basis functions of rectilinear cell `cell` at point `p` (m): global node
/// id and weight per corner (x fastest). The weights sum to 1; `p` is expected inside the cell.
pub fn trilinear_basis(mm: &MultiMesh, cell: u32, p: [f64; 3]) -> [(u32, f64); 8] {
    let (m, local) = mm.mesh_of_cell(cell);
    let grid = &mm.meshes()[m];
    let [nx, ny, _] = grid.cells();
    let idx = [local % nx, (local / nx) % ny, local / (nx * ny)];
    let mut f = [0.0f64; 3];
    for a in 0..3 {
        let n = grid.nodes(a);
        f[a] = (p[a] - n[idx[a]]) / (n[idx[a] + 1] - n[idx[a]]);
    }
    let base = mm.node_offset(m);
    std::array::from_fn(|c| {
        let fu = if c & 1 == 1 { f[0] } else { 1.0 - f[0] };
        let fv = if c & 2 == 2 { f[1] } else { 1.0 - f[1] };
        let fs = if c & 4 == 4 { f[2] } else { 1.0 - f[2] };
        let node = grid.node_index(idx[0] + (c & 1), idx[1] + ((c >> 1) & 1), idx[2] + ((c >> 2) & 1));
        (base + node as u32, fu * fv * fs)
    })
}

fn node_weights(mm: &MultiMesh, ray: &Ray, seg: &Segment, out: &mut Vec<(u32, f64)>) {
    let h = seg.length();
    let mid = 0.5 * (seg.t0 + seg.t1);
    let off = 0.5 * h / 3f64.sqrt();
    let mut w = [(0u32, 0.0f64); 8];
    for t in [mid - off, mid + off] {
        for (acc, (node, b)) in w.iter_mut().zip(trilinear_basis(mm, seg.cell, ray.at(t))) {
            *acc = (node, acc.1 + 0.5 * h * b);
        }
    }
    out.extend_from_slice(&w);
}

/// Reads `count` items of `size` bytes through `buf`, handing each chunk of whole items to
/// `take`.
fn read_chunks(
    r: &mut dyn std::io::Read,
    buf: &mut [u8],
    count: usize,
    size: usize,
    mut take: impl FnMut(&[u8]) -> Result<(), TableError>,
) -> Result<(), TableError> {
    let per = buf.len() / size;
    let mut left = count;
    while left > 0 {
        let n = left.min(per);
        let chunk = &mut buf[..n * size];
        r.read_exact(chunk)
            .map_err(|e| TableError::Corrupt(format!("cannot be read: {e}")))?;
        take(chunk)?;
        left -= n;
    }
    Ok(())
}

/// Sorts `pairs` by id and sums the weights of equal ids, in place.
fn merge_ids(pairs: &mut Vec<(u32, f64)>) {
    pairs.sort_unstable_by_key(|p| p.0);
    let mut w = 0;
    for r in 0..pairs.len() {
        if w > 0 && pairs[w - 1].0 == pairs[r].0 {
            pairs[w - 1].1 += pairs[r].1;
        } else {
            pairs[w] = pairs[r];
            w += 1;
        }
    }
    pairs.truncate(w);
}

/// The rows of one chunk of rays: row lengths, ids, weights, hits.
type ChunkRows = (Vec<u32>, Vec<u32>, Vec<f32>, Vec<Option<Hit>>);

/// One traced ray: where it stopped and its weights.
fn trace_pixel(
    tracer: &Tracer,
    camera: &Camera,
    location: Location,
    p: usize,
    segs: &mut Vec<Segment>,
    pairs: &mut Vec<(u32, f64)>,
) -> Result<Hit, TableError> {
    let ray = camera.ray_of_pixel(p);
    let hit = tracer.trace(&ray, segs).map_err(|source| TableError::Trace {
        col: p % camera.width(),
        row: p / camera.width(),
        source,
    })?;
    pairs.clear();
    for s in segs.iter() {
        segment_weights(tracer.domain(), location, &ray, s, pairs)?;
    }
    // Cell rows keep traversal order (for distances along the ray); node rows are merged.
    if location == Location::Node {
        merge_ids(pairs);
    }
    Ok(hit)
}

impl RayTable {
    /// Traces every pixel of `camera` and stores its weights for data at `location`. Returns the
    /// table and each pixel's hit. Deterministic whatever the thread count.
    pub fn build(tracer: &Tracer, camera: &Camera, location: Location) -> Result<(RayTable, Vec<Hit>), TableError> {
        let (table, hits) = Self::build_with(tracer, location, camera.pixel_count(), |p, segs, pairs| {
            trace_pixel(tracer, camera, location, p, segs, pairs).map(Some)
        })?;
        Ok((table, hits.into_iter().flatten().collect()))
    }

    /// A table of arbitrary rays, each cut at its own distance `max_t[i]` (m): for lines of
    /// sight between two points (maps of whether a sign can be seen from each point of a floor).
    /// A ray that cannot start (its origin is outside the domain or inside a solid) gets an
    /// empty row and `None` for its hit; otherwise its hit is the surface it stops at, which may
    /// lie beyond `max_t`.
    pub fn build_rays(
        tracer: &Tracer,
        rays: &[Ray],
        max_t: &[f64],
        location: Location,
    ) -> Result<(RayTable, Vec<Option<Hit>>), TableError> {
        Self::build_with(tracer, location, rays.len().min(max_t.len()), |i, segs, pairs| {
            let ray = &rays[i];
            let hit = match tracer.trace(ray, segs) {
                Ok(hit) => hit,
                Err(TraceError::OutsideDomain(_) | TraceError::InsideSolid { .. }) => {
                    pairs.clear();
                    return Ok(None);
                }
                Err(source) => return Err(TableError::Trace { col: i, row: 0, source }),
            };
            let limit = max_t[i];
            segs.retain_mut(|s| {
                s.t1 = s.t1.min(limit);
                s.t0 < limit
            });
            pairs.clear();
            for s in segs.iter() {
                segment_weights(tracer.domain(), location, ray, s, pairs)?;
            }
            if location == Location::Node {
                merge_ids(pairs);
            }
            Ok(Some(hit))
        })
    }

    /// Builds rows `0..n` in parallel chunks, row `i` from `row(i, segments, pairs)`, which
    /// leaves the row's (id, weight) pairs in `pairs`. Deterministic whatever the thread count.
    fn build_with<F>(
        tracer: &Tracer,
        location: Location,
        n: usize,
        row: F,
    ) -> Result<(RayTable, Vec<Option<Hit>>), TableError>
    where
        F: Fn(usize, &mut Vec<Segment>, &mut Vec<(u32, f64)>) -> Result<Option<Hit>, TableError> + Sync,
    {
        let samples = tracer
            .domain()
            .sample_count(location)
            .ok_or(TableError::NodesOnPolyhedral)?;
        let chunks: Vec<Result<ChunkRows, TableError>> = (0..n.div_ceil(RAYS_PER_CHUNK))
            .into_par_iter()
            .map(|c| {
                let (mut segs, mut pairs) = (Vec::new(), Vec::new());
                let (mut lens, mut ids, mut ws, mut hits) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
                for p in c * RAYS_PER_CHUNK..((c + 1) * RAYS_PER_CHUNK).min(n) {
                    hits.push(row(p, &mut segs, &mut pairs)?);
                    lens.push(pairs.len() as u32);
                    ids.extend(pairs.iter().map(|q| q.0));
                    ws.extend(pairs.iter().map(|q| q.1 as f32));
                }
                Ok((lens, ids, ws, hits))
            })
            .collect();
        // The whole table is reserved once: growing it chunk by chunk would hold an old and a
        // new copy at each doubling (peak memory up to twice the table).
        let entries: usize = chunks.iter().map(|c| c.as_ref().map_or(0, |c| c.1.len())).sum();
        let mut table = RayTable {
            offsets: Vec::with_capacity(n + 1),
            ids: Vec::with_capacity(entries),
            weights: Vec::with_capacity(entries),
            location,
            samples,
        };
        let mut all_hits = Vec::with_capacity(n);
        table.offsets.push(0);
        for chunk in chunks {
            let (lens, ids, ws, hits) = chunk?;
            for l in lens {
                let last = *table.offsets.last().unwrap_or(&0);
                table.offsets.push(last + l as u64);
            }
            table.ids.extend(ids);
            table.weights.extend(ws);
            all_hits.extend(hits);
        }
        Ok((table, all_hits))
    }

    /// Number of rays.
    pub fn ray_count(&self) -> usize {
        self.offsets.len() - 1
    }
    /// Number of stored (id, weight) entries.
    pub fn entry_count(&self) -> usize {
        self.ids.len()
    }
    /// Where the data this table expects sits.
    pub fn location(&self) -> Location {
        self.location
    }
    /// Number of samples a frame must have.
    pub fn sample_count(&self) -> usize {
        self.samples
    }
    /// Bytes held by the table.
    pub fn size_bytes(&self) -> usize {
        self.offsets.len() * 8 + self.ids.len() * 4 + self.weights.len() * 4
    }
    /// The table with the rows for which `keep` is false emptied (their τ then 0), the others
    /// as they were; `self` itself when no row is to be emptied. For lines whose τ is never
    /// looked at (a floor point whose line a surface blocks), so that no product adds them up.
    pub fn with_rows_emptied(self, keep: impl Fn(usize) -> bool) -> RayTable {
        let rows = self.ray_count();
        let empties = |r: usize| !keep(r) && self.offsets[r + 1] > self.offsets[r];
        if !(0..rows).any(empties) {
            return self;
        }
        let kept: usize = (0..rows)
            .filter(|&r| keep(r))
            .map(|r| (self.offsets[r + 1] - self.offsets[r]) as usize)
            .sum();
        let mut offsets = Vec::with_capacity(rows + 1);
        let (mut ids, mut weights) = (Vec::with_capacity(kept), Vec::with_capacity(kept));
        offsets.push(0u64);
        for r in 0..rows {
            if keep(r) {
                let (i, w) = self.row(r);
                ids.extend_from_slice(i);
                weights.extend_from_slice(w);
            }
            offsets.push(ids.len() as u64);
        }
        RayTable {
            offsets,
            ids,
            weights,
            location: self.location,
            samples: self.samples,
        }
    }

    /// The (ids, weights) of ray `r`.
    pub fn row(&self, r: usize) -> (&[u32], &[f32]) {
        let (a, b) = (self.offsets[r] as usize, self.offsets[r + 1] as usize);
        (&self.ids[a..b], &self.weights[a..b])
    }

    /// Optical depth τ of every ray for extinction coefficients `alpha` (1/m, one per sample):
    /// τ_r = Σ w·α (paper Eq. 9). Parallel over rays; each ray sums in a fixed order.
    pub fn optical_depth(&self, alpha: &[f32]) -> Result<Vec<f64>, TableError> {
        if alpha.len() != self.samples {
            return Err(TableError::FrameSize {
                found: alpha.len(),
                expected: self.samples,
            });
        }
        let mut tau = vec![0.0f64; self.ray_count()];
        tau.par_chunks_mut(RAYS_PER_CHUNK * 4)
            .enumerate()
            .for_each(|(c, chunk)| {
                let first = c * RAYS_PER_CHUNK * 4;
                for (k, out) in chunk.iter_mut().enumerate() {
                    let (ids, ws) = self.row(first + k);
                    let mut sum = 0.0f64;
                    for (&id, &w) in ids.iter().zip(ws) {
                        // Ids were checked against `samples` when the table was built or read.
                        sum += f64::from(w) * f64::from(alpha[id as usize]);
                    }
                    *out = sum;
                }
            });
        Ok(tau)
    }

    /// [`RayTable::optical_depth`] of each frame of `alphas` (α per sample, 1/m, one slice per
    /// frame): the same additions in the same order per frame and ray, so the same bits, but
    /// each table entry read once for up to [`FRAME_BATCH`] frames, whose α are interleaved
    /// per sample first (one gather then brings every frame's value). The table's bytes cross
    /// the memory bus once per batch of frames instead of once per frame. Tables with fewer
    /// than 4 entries per sample take the frames one at a time.
    pub fn optical_depth_frames(&self, alphas: &[&[f32]]) -> Result<Vec<Vec<f64>>, TableError> {
        Ok(self
            .frames_product(alphas, None, false)?
            .into_iter()
            .map(|(tau, _)| tau)
            .collect())
    }

    /// [`RayTable::optical_depth_frames`] with the frames always interleaved, whatever the
    /// table's length (the tests run it against [`RayTable::optical_depth`] on small tables).
    pub fn optical_depth_interleaved(&self, alphas: &[&[f32]]) -> Result<Vec<Vec<f64>>, TableError> {
        Ok(self
            .frames_product(alphas, None, true)?
            .into_iter()
            .map(|(tau, _)| tau)
            .collect())
    }

    /// [`RayTable::optical_depth_and_distance`] of each frame of `alphas`: the same numbers,
    /// the products by [`RayTable::optical_depth_frames`], and each row that reaches the limit
    /// in some frame walked again for all frames right after its sum, while it is in cache.
    pub fn optical_depth_and_distance_frames(
        &self,
        alphas: &[&[f32]],
        tau_limit: f64,
    ) -> Result<Vec<TauAndReach>, TableError> {
        self.frames_product(alphas, Some(tau_limit), false)
    }

    /// [`RayTable::optical_depth_and_distance_frames`] with the frames always interleaved.
    pub fn optical_depth_and_distance_interleaved(
        &self,
        alphas: &[&[f32]],
        tau_limit: f64,
    ) -> Result<Vec<TauAndReach>, TableError> {
        self.frames_product(alphas, Some(tau_limit), true)
    }

    /// τ (and, with `limit`, the distances) of each frame of `alphas`, interleaved in batches
    /// when `always` or when the table is long against the field.
    fn frames_product(
        &self,
        alphas: &[&[f32]],
        limit: Option<f64>,
        always: bool,
    ) -> Result<Vec<TauAndReach>, TableError> {
        if let Some(bad) = alphas.iter().find(|a| a.len() != self.samples) {
            return Err(TableError::FrameSize {
                found: bad.len(),
                expected: self.samples,
            });
        }
        let single = |a: &[f32]| -> Result<TauAndReach, TableError> {
            match limit {
                Some(l) => self.optical_depth_and_distance(a, l),
                None => Ok((self.optical_depth(a)?, Vec::new())),
            }
        };
        // Interleaving costs a pass over every frame's α: worth it when the table is long
        // against the field (measured: 2.6× faster per frame at 13 entries per sample, 1.1× at 2).
        if !always && self.entry_count() < 4 * self.samples {
            return alphas.iter().map(|a| single(a)).collect();
        }
        let mut out = Vec::with_capacity(alphas.len());
        for batch in alphas.chunks(FRAME_BATCH) {
            // Lanes: the batch's size rounded up to 2, 4 or 8 (the rest zeros).
            match batch.len() {
                1 => out.push(single(batch[0])?),
                2 => out.extend(self.interleaved::<2>(batch, limit)),
                3..=4 => out.extend(self.interleaved::<4>(batch, limit)),
                _ => out.extend(self.interleaved::<FRAME_BATCH>(batch, limit)),
            }
        }
        Ok(out)
    }

    /// τ of each frame of `batch` (at most `B`, each of `samples` values) with `B` lanes, and
    /// with `limit` the distances (empty without): the additions of [`RayTable::optical_depth`]
    /// and [`RayTable::reach`] per lane, in the same order.
    fn interleaved<const B: usize>(&self, batch: &[&[f32]], limit: Option<f64>) -> Vec<TauAndReach> {
        const SAMPLES_PER_CHUNK: usize = 4096;
        // Sample-major: α of sample i for frame f at i·B + f (missing frames 0).
        let mut inter = vec![[0.0f32; B]; self.samples];
        inter
            .par_chunks_mut(SAMPLES_PER_CHUNK)
            .enumerate()
            .for_each(|(c, chunk)| {
                let (from, n) = (c * SAMPLES_PER_CHUNK, chunk.len());
                for (f, a) in batch.iter().enumerate() {
                    for (lanes, &v) in chunk.iter_mut().zip(&a[from..from + n]) {
                        lanes[f] = v;
                    }
                }
            });
        // Distances: per lane, whether every row must be walked (α may be negative or the limit
        // ≤ 0, see `distances_given`) or only those whose τ reaches the limit.
        let walk = limit.filter(|_| self.is_ordered()).map(|l| {
            let mut always = [false; B];
            for (f, a) in batch.iter().enumerate() {
                always[f] = !(l > 0.0 && a.iter().all(|&x| x >= 0.0));
            }
            (l, always)
        });
        let lanes = batch.len();
        let rows = self.ray_count();
        let mut flat = vec![0.0f64; rows * B];
        let mut reach: Vec<Option<f64>> = vec![None; if walk.is_some() { rows * B } else { 0 }];
        let chunk_rows = |c: usize, len: usize| c * RAYS_PER_CHUNK..c * RAYS_PER_CHUNK + len / B;
        if walk.is_some() {
            flat.par_chunks_mut(RAYS_PER_CHUNK * B)
                .zip(reach.par_chunks_mut(RAYS_PER_CHUNK * B))
                .enumerate()
                .for_each(|(c, (chunk, reached))| {
                    let lane_walk = walk.as_ref().map(|(l, always)| (*l, always, lanes));
                    self.lane_chunk::<B>(chunk_rows(c, chunk.len()), &inter, lane_walk, chunk, reached);
                });
        } else {
            flat.par_chunks_mut(RAYS_PER_CHUNK * B)
                .enumerate()
                .for_each(|(c, chunk)| self.lane_chunk::<B>(chunk_rows(c, chunk.len()), &inter, None, chunk, &mut []));
        }
        // The frames' interleaved copy is not needed any more: freed before the results are
        // made, which lowers the run's peak.
        drop(inter);
        // Lane-major again, in one pass over the rows.
        let mut taus: Vec<Vec<f64>> = (0..lanes).map(|_| Vec::with_capacity(rows)).collect();
        for sums in flat.chunks_exact(B) {
            for (tau, &x) in taus.iter_mut().zip(sums) {
                tau.push(x);
            }
        }
        let mut gots: Vec<Vec<Option<f64>>> = match walk {
            Some(_) => {
                let mut gots: Vec<Vec<Option<f64>>> = (0..lanes).map(|_| Vec::with_capacity(rows)).collect();
                for got in reach.chunks_exact(B) {
                    for (g, &x) in gots.iter_mut().zip(got) {
                        g.push(x);
                    }
                }
                gots
            }
            None if limit.is_some() => vec![vec![None; rows]; lanes],
            None => vec![Vec::new(); lanes],
        };
        taus.into_iter().zip(gots.drain(..)).collect()
    }

    /// One chunk of rows of the batched product: the sums of rows `rows` for `B` interleaved
    /// frames (`inter`: α of sample i, one lane per frame) into `sums` (B per row), then with
    /// `walk` the distances into `reached` ([`RayTable::lane_walks_plain`]). Built with AVX2
    /// where the processor has it, else plainly: AVX2 only widens the vectors (no fused
    /// multiply-add is enabled), so both give the same bits.
    fn lane_chunk<const B: usize>(
        &self,
        rows: std::ops::Range<usize>,
        inter: &[[f32; B]],
        walk: Option<LaneWalk<'_, B>>,
        sums: &mut [f64],
        reached: &mut [Option<f64>],
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2, checked just above.
            return unsafe { self.lane_chunk_avx2::<B>(rows, inter, walk, sums, reached) };
        }
        self.lane_chunk_plain::<B>(rows, inter, walk, sums, reached)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn lane_chunk_avx2<const B: usize>(
        &self,
        rows: std::ops::Range<usize>,
        inter: &[[f32; B]],
        walk: Option<LaneWalk<'_, B>>,
        sums: &mut [f64],
        reached: &mut [Option<f64>],
    ) {
        self.lane_chunk_plain::<B>(rows, inter, walk, sums, reached)
    }

    #[inline(always)]
    fn lane_chunk_plain<const B: usize>(
        &self,
        rows: std::ops::Range<usize>,
        inter: &[[f32; B]],
        walk: Option<LaneWalk<'_, B>>,
        sums: &mut [f64],
        reached: &mut [Option<f64>],
    ) {
        self.lane_sums_plain::<B>(rows.clone(), inter, sums);
        if let Some(walk) = walk {
            self.lane_walks_plain::<B>(rows, inter, walk, sums, reached);
        }
    }

    /// The distances of rows `rows` at which each lane's τ reaches the walk's limit `l` (into
    /// `reached`, B per row), walked again only for the lanes in use whose sum (`sums`) reaches
    /// it or that are walked `always`. Per row, every lane's τ is stepped entry by entry
    /// together (the additions of [`RayTable::reach`]); only an entry at which an open lane
    /// reaches `l` is looked at lane by lane. A lane's τ before its crossing, and so its
    /// distance, is the one-lane walk's.
    #[inline(always)]
    fn lane_walks_plain<const B: usize>(
        &self,
        rows: std::ops::Range<usize>,
        inter: &[[f32; B]],
        (l, always, lanes): LaneWalk<'_, B>,
        sums: &[f64],
        reached: &mut [Option<f64>],
    ) {
        for ((r, sums), reached) in rows.zip(sums.chunks_exact(B)).zip(reached.chunks_exact_mut(B)) {
            let mut open = [false; B];
            for f in 0..lanes {
                open[f] = always[f] || sums[f] >= l;
            }
            let mut left = open.iter().filter(|&&o| o).count();
            if left == 0 {
                continue;
            }
            let (ids, ws) = self.row(r);
            let (mut tau, mut dist) = ([0.0f64; B], 0.0f64);
            for (&id, &w) in ids.iter().zip(ws) {
                let w = f64::from(w);
                // Ids were checked against `samples` when the table was built or read.
                let a = &inter[id as usize];
                let mut next = [0.0f64; B];
                let mut crossed = false;
                for f in 0..B {
                    next[f] = tau[f] + w * f64::from(a[f]);
                    crossed |= open[f] & (next[f] >= l);
                }
                if crossed {
                    for f in 0..lanes {
                        let af = f64::from(a[f]);
                        if open[f] && next[f] >= l && af > 0.0 {
                            reached[f] = Some(dist + (l - tau[f]) / af);
                            open[f] = false;
                            left -= 1;
                        }
                    }
                    if left == 0 {
                        break;
                    }
                }
                tau = next;
                dist += w;
            }
        }
    }

    /// The sums of rows `rows` into `out`, B per row: each row's additions in entry order, as
    /// [`RayTable::optical_depth`] makes them. Rows go four (then two, then one) at a time,
    /// stepped together while all have entries, so that several chains of dependent additions
    /// overlap; each row keeps its own order, hence the same bits as one row at a time.
    #[inline(always)]
    fn lane_sums_plain<const B: usize>(&self, rows: std::ops::Range<usize>, inter: &[[f32; B]], out: &mut [f64]) {
        let mut r = rows.start;
        let mut out = out;
        while r < rows.end {
            let take = match rows.end - r {
                1 => 1,
                2 | 3 => 2,
                _ => 4,
            };
            let (here, rest) = out.split_at_mut(take * B);
            match take {
                1 => self.row_group::<B, 1>(r, inter, here),
                2 => self.row_group::<B, 2>(r, inter, here),
                _ => self.row_group::<B, 4>(r, inter, here),
            }
            out = rest;
            r += take;
        }
    }

    /// The sums of the `G` rows from `first` into `out` (B per row), stepped together.
    #[inline(always)]
    fn row_group<const B: usize, const G: usize>(&self, first: usize, inter: &[[f32; B]], out: &mut [f64]) {
        #[inline(always)]
        fn add<const B: usize>(acc: &mut [f64; B], inter: &[[f32; B]], id: u32, w: f32) {
            let w = f64::from(w);
            // Ids were checked against `samples` when the table was built or read.
            let a = &inter[id as usize];
            for f in 0..B {
                acc[f] += w * f64::from(a[f]);
            }
        }
        let rows: [(&[u32], &[f32]); G] = std::array::from_fn(|g| self.row(first + g));
        let n = rows.iter().map(|(ids, _)| ids.len()).min().unwrap_or(0);
        let ids: [&[u32]; G] = std::array::from_fn(|g| &rows[g].0[..n]);
        let ws: [&[f32]; G] = std::array::from_fn(|g| &rows[g].1[..n]);
        let mut acc = [[0.0f64; B]; G];
        for k in 0..n {
            for g in 0..G {
                add(&mut acc[g], inter, ids[g][k], ws[g][k]);
            }
        }
        for (g, (ids, ws)) in rows.iter().enumerate() {
            for (&id, &w) in ids[n..].iter().zip(&ws[n..]) {
                add(&mut acc[g], inter, id, w);
            }
        }
        for (o, a) in out.chunks_exact_mut(B).zip(&acc) {
            o.copy_from_slice(a);
        }
    }

    /// Whether each row lists segments in traversal order (cell data), so that distances along
    /// the ray can be read from it.
    pub fn is_ordered(&self) -> bool {
        self.location == Location::Cell
    }

    /// For every ray, the distance (m) along it at which the optical depth reaches `tau_limit`,
    /// τ being linear within each cell; `None` for rays that stop at a surface first. For cell
    /// data only (see [`RayTable::is_ordered`]); `None` everywhere otherwise.
    ///
    /// With `tau_limit` = C this is the line-of-sight form of FDS's visibility S = C/K: how far
    /// along this line of sight a sign (C = 8, light-emitting) or a surface (C = 3, reflecting)
    /// would still be seen, with the actual K along the path instead of one local value.
    pub fn distance_to_optical_depth(&self, alpha: &[f32], tau_limit: f64) -> Result<Vec<Option<f64>>, TableError> {
        Ok(self.optical_depth_and_distance(alpha, tau_limit)?.1)
    }

    /// [`RayTable::optical_depth`] and [`RayTable::distance_to_optical_depth`]: τ first, then
    /// the distances, walking only the rows whose τ reaches the limit (when it can only grow)
    /// and each only up to where it does. Tracking the distance in the same pass as τ measured
    /// 1.5–2.8× slower on the paper's table when few rays reach C, and no faster when most do.
    pub fn optical_depth_and_distance(
        &self,
        alpha: &[f32],
        tau_limit: f64,
    ) -> Result<(Vec<f64>, Vec<Option<f64>>), TableError> {
        let tau = self.optical_depth(alpha)?;
        let reach = self.distances_given(&tau, alpha, tau_limit);
        Ok((tau, reach))
    }

    /// The distances of [`RayTable::optical_depth_and_distance`] from the rays' τ for `alpha`.
    fn distances_given(&self, tau: &[f64], alpha: &[f32], tau_limit: f64) -> Vec<Option<f64>> {
        if !self.is_ordered() {
            return vec![None; tau.len()];
        }
        // With α ≥ 0 and C > 0 the running sum only grows, so it reaches C somewhere iff the
        // whole row's τ does: only those rows are walked, and only up to where they do.
        let monotone = tau_limit > 0.0 && alpha.iter().all(|&a| a >= 0.0);
        (0..self.ray_count())
            .into_par_iter()
            .with_min_len(RAYS_PER_CHUNK)
            .map(|r| {
                if monotone && tau[r] < tau_limit {
                    None
                } else {
                    self.reach(r, alpha, tau_limit)
                }
            })
            .collect()
    }

    /// Where along ray `r` (m) τ first reaches `tau_limit`: at dist + (limit − τ)/α of the
    /// segment where the running sum (the same additions as [`RayTable::optical_depth`]) does;
    /// `None` if it never does.
    fn reach(&self, r: usize, alpha: &[f32], tau_limit: f64) -> Option<f64> {
        let (ids, ws) = self.row(r);
        let (mut tau, mut dist) = (0.0f64, 0.0f64);
        for (&id, &w) in ids.iter().zip(ws) {
            let (a, w) = (f64::from(alpha[id as usize]), f64::from(w));
            let next = tau + w * a;
            if next >= tau_limit && a > 0.0 {
                return Some(dist + (tau_limit - tau) / a);
            }
            tau = next;
            dist += w;
        }
        None
    }

    /// Bytes [`RayTable::write_to`] writes.
    pub fn encoded_len(&self) -> u64 {
        25 + 8 * self.offsets.len() as u64 + 8 * self.ids.len() as u64
    }

    /// Writes the table, little-endian: location u8 (0 cell, 1 node), samples, rays and entries
    /// as u64, the row offsets (rays + 1 × u64), the ids (u32) and the weights (f32). Streams in
    /// chunks: no second copy of the table is made.
    pub fn write_to(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        w.write_all(&[match self.location {
            Location::Cell => 0,
            Location::Node => 1,
        }])?;
        for n in [self.samples, self.ray_count(), self.ids.len()] {
            w.write_all(&(n as u64).to_le_bytes())?;
        }
        let mut buf = Vec::with_capacity(1 << 16);
        for chunk in self.offsets.chunks(8192) {
            buf.clear();
            chunk.iter().for_each(|o| buf.extend_from_slice(&o.to_le_bytes()));
            w.write_all(&buf)?;
        }
        for chunk in self.ids.chunks(16384) {
            buf.clear();
            chunk.iter().for_each(|i| buf.extend_from_slice(&i.to_le_bytes()));
            w.write_all(&buf)?;
        }
        for chunk in self.weights.chunks(16384) {
            buf.clear();
            chunk.iter().for_each(|x| buf.extend_from_slice(&x.to_le_bytes()));
            w.write_all(&buf)?;
        }
        Ok(())
    }

    /// A table of cell data over `samples` samples from its rows of (sample id, weight m), in
    /// order, checked as a saved table is (ids below `samples`, weights finite and
    /// non-negative).
    pub fn from_rows(samples: usize, rows: &[Vec<(u32, f32)>]) -> Result<RayTable, TableError> {
        let corrupt = |m: &str| TableError::Corrupt(m.to_string());
        let entries: usize = rows.iter().map(Vec::len).sum();
        let mut offsets = Vec::with_capacity(rows.len() + 1);
        let (mut ids, mut weights) = (Vec::with_capacity(entries), Vec::with_capacity(entries));
        offsets.push(0u64);
        for row in rows {
            for &(id, w) in row {
                if id as usize >= samples {
                    return Err(corrupt("sample id out of range"));
                }
                if !(w.is_finite() && w >= 0.0) {
                    return Err(corrupt("a weight that is negative or not finite"));
                }
                ids.push(id);
                weights.push(w);
            }
            offsets.push(ids.len() as u64);
        }
        Ok(RayTable {
            offsets,
            ids,
            weights,
            location: Location::Cell,
            samples,
        })
    }

    /// Reads what [`RayTable::write_to`] wrote, which may be at most `max_bytes` long: the sizes
    /// are checked against that before anything is allocated, and the contents are validated
    /// while they are read (row offsets from 0, increasing, ending at the entry count; ids below
    /// the sample count; weights finite and non-negative).
    pub fn read_from(r: &mut dyn std::io::Read, max_bytes: u64) -> Result<RayTable, TableError> {
        let corrupt = |m: &str| TableError::Corrupt(m.to_string());
        let io = |e: std::io::Error| TableError::Corrupt(format!("cannot be read: {e}"));
        let mut head = [0u8; 25];
        r.read_exact(&mut head).map_err(io)?;
        let location = match head[0] {
            0 => Location::Cell,
            1 => Location::Node,
            _ => return Err(corrupt("bad location")),
        };
        let u64_at = |o: usize| u64::from_le_bytes(head[o..o + 8].try_into().unwrap_or([0; 8]));
        let (samples, rays, entries) = (u64_at(1), u64_at(9), u64_at(17));
        let need = rays
            .checked_add(1)
            .and_then(|r| r.checked_mul(8))
            .and_then(|o| o.checked_add(entries.checked_mul(8)?))
            .and_then(|n| n.checked_add(25))
            .ok_or_else(|| corrupt("size overflow"))?;
        if need > max_bytes || samples > u64::from(u32::MAX) + 1 {
            return Err(corrupt("sizes disagree with the file length"));
        }
        // Chunks of 64 KiB: a larger buffer, freed, would raise glibc's threshold for mapping
        // allocations, and a camera table built later in the run (maps' lines read from a
        // cache, the camera moved) would then grow the heap far past its own size.
        let mut buf = vec![0u8; 1 << 16];
        let mut offsets = Vec::with_capacity(rays as usize + 1);
        // Each chunk is decoded whole, then checked whole (loops the compiler can vectorise).
        read_chunks(r, &mut buf, rays as usize + 1, 8, |c| {
            let from = offsets.len();
            offsets.extend(
                c.chunks_exact(8)
                    .map(|b| u64::from_le_bytes(b.try_into().unwrap_or([0; 8]))),
            );
            let first_ok = from > 0 || offsets[0] == 0;
            let prev = if from > 0 { offsets[from - 1] } else { 0 };
            let new = &offsets[from..];
            let ordered = new.first().is_none_or(|&o| o >= prev) && new.windows(2).all(|p| p[0] <= p[1]);
            if !first_ok || !ordered || new.iter().any(|&o| o > entries) {
                return Err(corrupt("row offsets are not monotone"));
            }
            Ok(())
        })?;
        if offsets.last() != Some(&entries) {
            return Err(corrupt("row offsets are not monotone"));
        }
        let mut ids: Vec<u32> = Vec::with_capacity(entries as usize);
        read_chunks(r, &mut buf, entries as usize, 4, |c| {
            let from = ids.len();
            ids.extend(
                c.chunks_exact(4)
                    .map(|b| u32::from_le_bytes(b.try_into().unwrap_or([0; 4]))),
            );
            if ids[from..]
                .iter()
                .fold(false, |bad, &id| bad | (u64::from(id) >= samples))
            {
                return Err(corrupt("sample id out of range"));
            }
            Ok(())
        })?;
        let mut weights: Vec<f32> = Vec::with_capacity(entries as usize);
        read_chunks(r, &mut buf, entries as usize, 4, |c| {
            let from = weights.len();
            weights.extend(
                c.chunks_exact(4)
                    .map(|b| f32::from_le_bytes(b.try_into().unwrap_or([0; 4]))),
            );
            if weights[from..]
                .iter()
                .fold(false, |bad, &w| bad | !(w.is_finite() && w >= 0.0))
            {
                return Err(corrupt("a weight that is negative or not finite"));
            }
            Ok(())
        })?;
        Ok(RayTable {
            offsets,
            ids,
            weights,
            location,
            samples: samples as usize,
        })
    }
}

/// `alpha` has one value per sample at `location` of the tracer's domain.
pub(crate) fn check_frame_for(tracer: &Tracer, location: Location, alpha: &[f32]) -> Result<(), TableError> {
    let samples = tracer
        .domain()
        .sample_count(location)
        .ok_or(TableError::NodesOnPolyhedral)?;
    if alpha.len() != samples {
        return Err(TableError::FrameSize {
            found: alpha.len(),
            expected: samples,
        });
    }
    Ok(())
}

/// The reference beside the table: τ of every pixel computed straight from traversal in f64,
/// without storing weights.
pub fn optical_depth_direct(
    tracer: &Tracer,
    camera: &Camera,
    location: Location,
    alpha: &[f32],
) -> Result<Vec<f64>, TableError> {
    check_frame_for(tracer, location, alpha)?;
    (0..camera.pixel_count())
        .into_par_iter()
        .map_init(
            || (Vec::new(), Vec::new()),
            |(segs, pairs), p| {
                trace_pixel(tracer, camera, location, p, segs, pairs)?;
                Ok(pairs.iter().map(|&(id, w)| w * f64::from(alpha[id as usize])).sum())
            },
        )
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn from_rows_checks_as_a_saved_table_and_round_trips() {
        assert!(RayTable::from_rows(2, &[vec![(2, 1.0)]]).is_err(), "id out of range");
        assert!(RayTable::from_rows(2, &[vec![(0, -1.0)]]).is_err(), "negative weight");
        assert!(RayTable::from_rows(2, &[vec![(0, f32::NAN)]]).is_err(), "NaN weight");
        let t = RayTable::from_rows(3, &[vec![(0, 1.0), (2, 0.5)], vec![], vec![(1, 2.0)]]).unwrap();
        assert_eq!((t.ray_count(), t.entry_count(), t.sample_count()), (3, 3, 3));
        assert_eq!(t.row(0), (&[0u32, 2][..], &[1.0f32, 0.5][..]));
        let mut bytes = Vec::new();
        t.write_to(&mut bytes).unwrap();
        let back = RayTable::read_from(&mut bytes.as_slice(), bytes.len() as u64).unwrap();
        assert_eq!(back.offsets, t.offsets);
        assert_eq!((back.ids, back.weights), (t.ids.clone(), t.weights.clone()));
    }

    #[test]
    fn emptied_rows_sum_to_zero_and_the_others_are_kept() {
        let rows = vec![
            vec![(0, 1.0), (2, 0.5)],
            vec![(1, 2.0)],
            vec![],
            vec![(3, 0.25), (0, 1.0)],
        ];
        let t = RayTable::from_rows(4, &rows).unwrap();
        let alpha = [1.0f32, 2.0, 3.0, 4.0];
        let before = t.optical_depth(&alpha).unwrap();
        let kept = t.clone().with_rows_emptied(|r| r != 1);
        assert_eq!(kept.ray_count(), 4);
        assert_eq!(kept.entry_count(), 4);
        assert_eq!(kept.row(1), (&[][..], &[][..]));
        assert_eq!(kept.row(3), t.row(3));
        let after = kept.optical_depth(&alpha).unwrap();
        assert_eq!(after, vec![before[0], 0.0, before[2], before[3]]);
        // Nothing to empty: the same table.
        let same = t.clone().with_rows_emptied(|r| r != 2);
        assert_eq!((same.offsets, same.ids), (t.offsets.clone(), t.ids.clone()));
    }

    proptest! {
        /// Both builds of the lane sums (the plain one, and the one this processor runs) give
        /// each row's per-frame product to the bit, for any row lengths, odd row counts and
        /// any sub-range of rows.
        #[test]
        fn lane_sums_both_builds_equal_the_per_frame_product(
            (samples, rows, alphas) in (1usize..30).prop_flat_map(|samples| (
                Just(samples),
                prop::collection::vec(prop::collection::vec((0..samples as u32, 0.0f32..2.0), 0..30), 0..17),
                prop::collection::vec(prop::collection::vec(-0.5f32..1.5, samples), 8),
            )),
            from in 0usize..4,
        ) {
            let t = RayTable::from_rows(samples, &rows).unwrap();
            let mut inter = vec![[0.0f32; 8]; samples];
            for (i, lanes) in inter.iter_mut().enumerate() {
                for (f, lane) in lanes.iter_mut().enumerate() {
                    *lane = alphas[f][i];
                }
            }
            let per_frame: Vec<Vec<f64>> = alphas.iter().map(|a| t.optical_depth(a).unwrap()).collect();
            let range = from.min(rows.len())..rows.len();
            let mut plain = vec![0.0f64; range.len() * 8];
            let mut chosen = vec![0.0f64; range.len() * 8];
            t.lane_sums_plain::<8>(range.clone(), &inter, &mut plain);
            t.lane_chunk::<8>(range.clone(), &inter, None, &mut chosen, &mut []);
            for (k, r) in range.enumerate() {
                for f in 0..8 {
                    prop_assert_eq!(plain[k * 8 + f].to_bits(), per_frame[f][r].to_bits());
                    prop_assert_eq!(chosen[k * 8 + f].to_bits(), per_frame[f][r].to_bits());
                }
            }
        }
    }
}
