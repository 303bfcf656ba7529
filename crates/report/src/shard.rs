//! Shard folders: what one part of a split run ([`sightline_job::Shard`]) keeps until the merge,
//! and the merge that feeds the parts back into a [`crate::FolderSink`], so a merged run folder
//! is written by the same code as an unsplit one and equals it byte for byte (but for
//! `run.json`'s `merged_from`).
//!
//! A shard folder (`<run dir>.shard-I-of-N`, published whole like a run folder) holds
//! `shard.json` (version, shard, units, the scene and input files with their SHA-256, the data
//! files with theirs), `start.bin` (what the job knew before the frames), `frames.bin` (every
//! frame result of the part, in order, each as a length-prefixed postcard record: lossless,
//! NaN and infinities included), `end.bin` (the reports, contours, warnings and the count of
//! negative values of the part) and, in shard 0 only, each camera's `ray_table.bin`.
//! Statistics that span frames (λ's marks, times of loss) are not stored: the merge's sink
//! computes them over all frames. Invariants: a merge takes exactly the shards `0..N` of one
//! split of one scene and input, checks every data file's hash, and reads no record longer than
//! what is left of its file.
use crate::manifest::{check_listed_folder, file_entries, input_entries, list_files, relative, scene_entry, FileEntry};
use crate::publish::Staging;
use crate::{atomic, table};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use sightline_input::SourceInfo;
use sightline_job::{
    CameraStart, Contour, FramePick, FrameResult, LossClocks, MapLayout, Plan, RunEnd, RunReport, RunStart, Shard,
    Sink, SinkError,
};
use sightline_render::compose::Rgb;
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// The format of a shard folder; a merge takes only shards of this format.
pub const SHARD_FORMAT: u32 = 1;

/// Frame results handed to the merge's sink at a time.
const MERGE_BATCH: usize = 8;

/// A problem with shard folders, naming the folder or file and saying what to do.
#[derive(Debug, thiserror::Error)]
pub enum ShardError {
    /// A shard folder or one of its files cannot be read or is not a shard.
    #[error("{path}: {message}")]
    Unreadable {
        /// The folder or file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The shards do not make one whole split run.
    #[error("{0}")]
    Mismatch(String),
    /// Writing the merged run failed.
    #[error("writing the merged run: {0}")]
    Sink(SinkError),
}

fn unreadable(path: &Path, message: impl ToString) -> ShardError {
    ShardError::Unreadable {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

fn sink_err(path: &Path, e: impl ToString) -> SinkError {
    Box::new(crate::folder::FolderError {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// `shard.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ShardManifest {
    /// [`SHARD_FORMAT`].
    pub format: u32,
    /// The version of sightline that wrote it.
    pub sightline_version: String,
    /// Which part.
    pub shard: Shard,
    /// The units of work this part did, `[start, end)`.
    pub units: [usize; 2],
    /// The units of the whole run.
    pub total_units: usize,
    /// The scene file (name, size, SHA-256).
    pub scene: Option<FileEntry>,
    /// The scene file's path relative to this folder, for the merge to read it again.
    pub scene_from_shard: Option<String>,
    /// The input files (relative to the scene's folder), with their SHA-256.
    pub inputs: Vec<FileEntry>,
    /// The data files of this folder, with their SHA-256 (ray tables by size).
    pub files: Vec<FileEntry>,
}

/// What a camera was before the frames, as `start.bin` keeps it.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct CameraRecord {
    clear: Vec<Rgb>,
    hit_distance_m: Vec<f32>,
    hit_class: Vec<u8>,
}

/// `start.bin`.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct StartRecord {
    source: SourceInfo,
    frames: Vec<FramePick>,
    inputs: Vec<PathBuf>,
    cameras: Vec<CameraRecord>,
    maps: Vec<MapLayout>,
}

/// `end.bin`.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct EndRecord {
    reports: Vec<RunReport>,
    contours: Vec<Contour>,
    setup_warnings: Vec<String>,
    negative_values: usize,
}

/// The sink of one shard: writes the shard folder beside the run folder, nothing else (no
/// gallery).
#[derive(Debug)]
pub struct ShardSink {
    plan: Plan,
    shard: Shard,
    units: [usize; 2],
    total_units: usize,
    final_dir: PathBuf,
    force: bool,
    staging: Option<Staging>,
    frames: Option<BufWriter<std::fs::File>>,
    inputs: Vec<PathBuf>,
}

impl ShardSink {
    /// The sink of `shard` of a run of `plan` over `total_units` units (the shard's part of
    /// them is `shard.units(total_units)`), writing `<plan.output.dir>.shard-I-of-N`.
    pub fn new(plan: &Plan, shard: Shard, total_units: usize) -> ShardSink {
        let r = shard.units(total_units);
        ShardSink {
            plan: plan.clone(),
            shard,
            units: [r.start, r.end],
            total_units,
            final_dir: shard.dir_beside(&plan.output.dir),
            force: false,
            staging: None,
            frames: None,
            inputs: Vec::new(),
        }
    }

    /// Replace a shard folder even when it holds files sightline did not write.
    pub fn force(mut self, force: bool) -> ShardSink {
        self.force = force;
        self
    }

    /// The shard folder.
    pub fn dir(&self) -> &Path {
        &self.final_dir
    }

    fn out(&self, name: &str) -> Result<PathBuf, SinkError> {
        match &self.staging {
            Some(s) => Ok(s.path().join(name)),
            None => Err(sink_err(&self.final_dir, "the shard was not begun")),
        }
    }

    fn write_record<T: Serialize>(&self, name: &str, value: &T) -> Result<(), SinkError> {
        let path = self.out(name)?;
        let bytes = postcard::to_stdvec(value).map_err(|e| sink_err(&path, e))?;
        atomic::atomic_write(&path, |w| w.write_all(&bytes))?;
        Ok(())
    }
}

impl Sink for ShardSink {
    fn begin(&mut self, start: &RunStart) -> Result<(), SinkError> {
        if !self.force {
            check_listed_folder(&self.final_dir, "shard.json").map_err(|m| sink_err(&self.final_dir, m))?;
        }
        self.staging = Some(Staging::create(&self.final_dir).map_err(|e| sink_err(&self.final_dir, e))?);
        self.inputs = start.inputs.clone();
        // The ray tables go with shard 0 only: the merge takes them over from there.
        if self.shard.index == 0 {
            for (named, cs) in self.plan.cameras.iter().zip(&start.cameras) {
                if let Some(saved) = &cs.table_to_save {
                    let p = named.prefix();
                    if !p.is_empty() {
                        let dir = self.out(&p)?;
                        std::fs::create_dir_all(&dir).map_err(|e| sink_err(&dir, e))?;
                    }
                    atomic::atomic_write(self.out(&format!("{p}ray_table.bin"))?, |f| saved.write_to(f))?;
                }
            }
        }
        let record = StartRecord {
            source: start.source.clone(),
            frames: start.frames.to_vec(),
            inputs: start.inputs.clone(),
            cameras: start
                .cameras
                .iter()
                .map(|c| CameraRecord {
                    clear: c.clear.to_vec(),
                    hit_distance_m: c.hit_distance_m.clone(),
                    hit_class: c.hit_class.clone(),
                })
                .collect(),
            maps: start.maps.clone(),
        };
        self.write_record("start.bin", &record)?;
        let path = self.out("frames.bin")?;
        let file = std::fs::File::create(&path).map_err(|e| sink_err(&path, e))?;
        self.frames = Some(BufWriter::with_capacity(1 << 20, file));
        Ok(())
    }

    fn frames(&mut self, batch: &[FrameResult]) -> Result<(), SinkError> {
        let path = self.out("frames.bin")?;
        let w = self
            .frames
            .as_mut()
            .ok_or_else(|| sink_err(&path, "the shard was not begun"))?;
        for f in batch {
            let bytes = postcard::to_stdvec(f).map_err(|e| sink_err(&path, e))?;
            w.write_all(&(bytes.len() as u64).to_le_bytes())
                .and_then(|_| w.write_all(&bytes))
                .map_err(|e| sink_err(&path, e))?;
        }
        Ok(())
    }

    fn finish(&mut self, end: &RunEnd) -> Result<(), SinkError> {
        let path = self.out("frames.bin")?;
        if let Some(w) = self.frames.take() {
            let file = w.into_inner().map_err(|e| sink_err(&path, e.error()))?;
            file.sync_all().map_err(|e| sink_err(&path, e))?;
        }
        let record = EndRecord {
            reports: end.reports.to_vec(),
            contours: end.contours.to_vec(),
            setup_warnings: end.setup_warnings.to_vec(),
            negative_values: end.negative_values,
        };
        self.write_record("end.bin", &record)?;
        let staging = self
            .staging
            .take()
            .ok_or_else(|| sink_err(&self.final_dir, "the shard was not begun"))?;
        let (scene, inputs) = scene_and_inputs(&self.plan, &self.inputs).map_err(|e| sink_err(&self.final_dir, e))?;
        let files = list_files(staging.path())
            .and_then(|names| file_entries(staging.path(), &names, &Default::default()))
            .map_err(|e| sink_err(staging.path(), e))?;
        let manifest = ShardManifest {
            format: SHARD_FORMAT,
            sightline_version: env!("CARGO_PKG_VERSION").into(),
            shard: self.shard,
            units: self.units,
            total_units: self.total_units,
            scene,
            scene_from_shard: self.plan.origin.as_ref().map(|p| relative(p, &self.final_dir)),
            inputs,
            files,
        };
        let json = serde_json::to_value(&manifest).map_err(|e| sink_err(&staging.path().join("shard.json"), e))?;
        table::write_json(staging.path().join("shard.json"), &json)?;
        staging
            .publish()
            .map_err(|e| sink_err(&self.final_dir, format!("publishing the shard: {e}")))
    }
}

/// The scene file's entry and the input files' entries, as `run.json` names them.
fn scene_and_inputs(plan: &Plan, inputs: &[PathBuf]) -> std::io::Result<(Option<FileEntry>, Vec<FileEntry>)> {
    Ok((scene_entry(plan)?, input_entries(plan, inputs)?))
}

/// One shard folder, its manifest read.
#[derive(Debug)]
struct ShardDir {
    dir: PathBuf,
    manifest: ShardManifest,
}

impl ShardDir {
    fn open(dir: &Path) -> Result<ShardDir, ShardError> {
        let path = dir.join("shard.json");
        let text = std::fs::read_to_string(&path).map_err(|e| {
            unreadable(
                &path,
                format!("{e}; is this a folder written by `sightline render --shard`, and did that shard finish?"),
            )
        })?;
        let manifest: ShardManifest = serde_json::from_str(&text)
            .map_err(|e| unreadable(&path, format!("not a shard manifest ({e}); render the shard again")))?;
        if manifest.format != SHARD_FORMAT {
            return Err(unreadable(
                &path,
                format!(
                    "shard format {} (this sightline reads {SHARD_FORMAT}); render the shards with this version",
                    manifest.format
                ),
            ));
        }
        Ok(ShardDir {
            dir: dir.to_path_buf(),
            manifest,
        })
    }

    fn entry(&self, name: &str) -> Result<&FileEntry, ShardError> {
        self.manifest.files.iter().find(|f| f.path == name).ok_or_else(|| {
            unreadable(
                &self.dir,
                format!("shard.json does not list {name}; render the shard again"),
            )
        })
    }

    /// A record file, its size and hash checked against `shard.json` before it is decoded.
    fn read_record<T: for<'de> Deserialize<'de>>(&self, name: &str) -> Result<T, ShardError> {
        let entry = self.entry(name)?;
        let path = self.dir.join(name);
        let bytes = std::fs::read(&path).map_err(|e| unreadable(&path, e))?;
        let sha = hex(&Sha256::digest(&bytes));
        if bytes.len() as u64 != entry.bytes || entry.sha256.as_deref() != Some(sha.as_str()) {
            return Err(unreadable(
                &path,
                "does not match the size and SHA-256 in shard.json (changed or damaged); render the shard again",
            ));
        }
        postcard::from_bytes(&bytes)
            .map_err(|e| unreadable(&path, format!("cannot be decoded ({e}); render the shard again")))
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Shard folders that make one whole split run, checked: same format, version, scene and input
/// (by SHA-256), same split, every shard `0..N` exactly once.
#[derive(Debug)]
pub struct ShardSet {
    /// In shard order.
    shards: Vec<ShardDir>,
}

impl ShardSet {
    /// Reads and checks the shard folders `dirs` (in any order).
    pub fn open(dirs: &[PathBuf]) -> Result<ShardSet, ShardError> {
        if dirs.is_empty() {
            return Err(ShardError::Mismatch("no shard folders given".into()));
        }
        let mut shards = dirs.iter().map(|d| ShardDir::open(d)).collect::<Result<Vec<_>, _>>()?;
        Self::check_alike(&shards)?;
        shards.sort_by_key(|s| s.manifest.shard.index);
        Self::check_split(&shards)?;
        Ok(ShardSet { shards })
    }

    /// Checks that `shards` are of one format, version, scene, input and split.
    fn check_alike(shards: &[ShardDir]) -> Result<(), ShardError> {
        let first = &shards[0];
        let m0 = &first.manifest;
        for s in &shards[1..] {
            let m = &s.manifest;
            let differs = |what: &str| {
                ShardError::Mismatch(format!(
                    "{} and {} are not shards of one run: their {what} differ; merge shards of one `sightline render --shard` split only",
                    first.dir.display(),
                    s.dir.display()
                ))
            };
            if m.sightline_version != m0.sightline_version {
                return Err(differs("sightline versions"));
            }
            if !same_file(&m.scene, &m0.scene) {
                return Err(differs("scene files (SHA-256)"));
            }
            if m.inputs.len() != m0.inputs.len()
                || m.inputs
                    .iter()
                    .zip(&m0.inputs)
                    .any(|(a, b)| !same_file(&Some(a.clone()), &Some(b.clone())))
            {
                return Err(differs("input files (SHA-256)"));
            }
            if m.shard.count != m0.shard.count {
                return Err(differs(&format!(
                    "numbers of shards ({} and {})",
                    m0.shard.count, m.shard.count
                )));
            }
            if m.total_units != m0.total_units {
                return Err(differs("units of work"));
            }
        }
        Ok(())
    }

    /// Checks the split (each shard once, none missing, the parts in order) of `shards`, sorted.
    fn check_split(shards: &[ShardDir]) -> Result<(), ShardError> {
        let m0 = &shards[0].manifest;
        for w in shards.windows(2) {
            if w[0].manifest.shard.index == w[1].manifest.shard.index {
                return Err(ShardError::Mismatch(format!(
                    "shard {} is given twice ({} and {}); give each shard once",
                    w[0].manifest.shard,
                    w[0].dir.display(),
                    w[1].dir.display()
                )));
            }
        }
        let count = m0.shard.count;
        let missing: Vec<String> = (0..count)
            .filter(|i| !shards.iter().any(|s| s.manifest.shard.index == *i))
            .map(|i| format!("{i}/{count}"))
            .collect();
        if !missing.is_empty() {
            return Err(ShardError::Mismatch(format!(
                "shard(s) {} missing: a merge needs all {count} shards; render them with `sightline render SCENE --shard I/{count}`",
                missing.join(", ")
            )));
        }
        let mut next = 0;
        for s in shards {
            let m = &s.manifest;
            let expected = m.shard.units(m.total_units);
            if m.units != [expected.start, expected.end] || m.units[0] != next {
                return Err(unreadable(
                    &s.dir.join("shard.json"),
                    format!(
                        "units {:?} are not shard {}'s part; render the shard again",
                        m.units, m.shard
                    ),
                ));
            }
            next = m.units[1];
        }
        Ok(())
    }

    /// The scene file the shards were rendered from, as found from the first shard's folder.
    pub fn scene_path(&self) -> Option<PathBuf> {
        let s = &self.shards[0];
        s.manifest.scene_from_shard.as_ref().map(|r| s.dir.join(r))
    }

    /// The shard folders' names, in shard order (for `run.json`'s `merged_from`).
    pub fn names(&self) -> Vec<String> {
        self.shards
            .iter()
            .map(|s| {
                s.dir
                    .file_name()
                    .map(|n| n.to_string_lossy().to_string())
                    .unwrap_or_default()
            })
            .collect()
    }

    /// Checks that `plan` (read again from the scene file) and the files it reads now are the
    /// ones the shards were rendered from.
    pub fn check_plan(&self, plan: &Plan) -> Result<(), ShardError> {
        let start: StartRecord = self.shards[0].read_record("start.bin")?;
        let (scene, inputs) = scene_and_inputs(plan, &start.inputs)
            .map_err(|e| ShardError::Mismatch(format!("reading the scene and input files again: {e}")))?;
        let m = &self.shards[0].manifest;
        if !same_file(&scene, &m.scene) {
            return Err(ShardError::Mismatch(format!(
                "the scene file {} changed since the shards were rendered; render them again",
                plan.origin.as_deref().unwrap_or(Path::new("?")).display()
            )));
        }
        if inputs.len() != m.inputs.len()
            || inputs
                .iter()
                .zip(&m.inputs)
                .any(|(a, b)| !same_file(&Some(a.clone()), &Some(b.clone())))
        {
            return Err(ShardError::Mismatch(
                "the input files changed since the shards were rendered (SHA-256 differ); render them again".into(),
            ));
        }
        if start.cameras.len() != plan.cameras.len() || start.maps.len() != plan.maps.len() {
            return Err(ShardError::Mismatch(
                "the shards' cameras or maps are not the scene's; render them again".into(),
            ));
        }
        Ok(())
    }

    /// Feeds the shards' results, in order, into `sink` as one run of `plan`: the start of
    /// shard 0 (its ray tables taken over), every frame result, and an end whose reports'
    /// frame statistics (λ's marks) are computed over all frames. The sink computes whatever
    /// else spans frames.
    pub fn replay(&self, plan: &Plan, sink: &mut dyn Sink) -> Result<(), ShardError> {
        let s0 = &self.shards[0];
        let start: StartRecord = s0.read_record("start.bin")?;
        let mut end0: Option<EndRecord> = None;
        let mut negative = 0;
        let mut contours = Vec::new();
        let mut rows = vec![Vec::new(); plan.cameras.len()];
        let mut clocks = LossClocks::default();
        let cameras = plan
            .cameras
            .iter()
            .zip(&start.cameras)
            .map(|(named, c)| {
                let table = s0.dir.join(format!("{}ray_table.bin", named.prefix()));
                CameraStart {
                    clear: &c.clear,
                    hit_distance_m: c.hit_distance_m.clone(),
                    hit_class: c.hit_class.clone(),
                    table_to_save: None,
                    table_reused: false,
                    table_file: table.is_file().then_some(table),
                }
            })
            .collect();
        sink.begin(&RunStart {
            plan,
            source: &start.source,
            frames: &start.frames,
            inputs: start.inputs.clone(),
            cameras,
            maps: start.maps.clone(),
            frames_cache: Default::default(),
            lines_cache: Default::default(),
        })
        .map_err(ShardError::Sink)?;
        let per = plan.cameras.len().max(1);
        for s in &self.shards {
            let end: EndRecord = s.read_record("end.bin")?;
            let expected = s.manifest.units[1] - s.manifest.units[0];
            let mut seen = 0;
            let mut batch = Vec::with_capacity(MERGE_BATCH);
            let mut push = |batch: &mut Vec<FrameResult>| -> Result<(), ShardError> {
                sink.frames(batch).map_err(ShardError::Sink)?;
                batch.clear();
                Ok(())
            };
            for f in FrameStream::open(s)? {
                let f = f?;
                let unit = s.manifest.units[0] + seen;
                let (k, c) = (unit / per, unit % per);
                if start.frames.get(k).map(|p| p.ordinal) != Some(f.ordinal) || f.camera != c {
                    return Err(unreadable(
                        &s.dir.join("frames.bin"),
                        format!("result {seen} is not unit {unit} (frame {k}, camera {c}); render the shard again"),
                    ));
                }
                if let Some(r) = rows.get_mut(f.camera) {
                    r.push((f.time_s, f.stats));
                }
                clocks.record(&f);
                seen += 1;
                batch.push(f);
                if batch.len() == MERGE_BATCH {
                    push(&mut batch)?;
                }
            }
            if !batch.is_empty() {
                push(&mut batch)?;
            }
            if seen != expected {
                return Err(unreadable(
                    &s.dir.join("frames.bin"),
                    format!("holds {seen} results, shard.json says {expected}; render the shard again"),
                ));
            }
            negative += end.negative_values;
            if s.manifest.units[0] == 0 && s.manifest.units[1] > 0 {
                contours = end.contours.clone();
            }
            end0.get_or_insert(end);
        }
        let end0 = end0.ok_or_else(|| ShardError::Mismatch("no shard folders given".into()))?;
        let mut reports = end0.reports;
        if reports.len() != plan.cameras.len() {
            return Err(unreadable(
                &s0.dir.join("end.bin"),
                "holds reports of other cameras; render the shards again",
            ));
        }
        // What spans frames, over all of them.
        for (c, (r, rows)) in reports.iter_mut().zip(&rows).enumerate() {
            r.set_frames(rows);
            r.set_losses(&clocks.finish(c));
        }
        let losses = clocks.finish(0);
        sink.finish(&RunEnd {
            reports: &reports,
            contours: &contours,
            setup_warnings: &end0.setup_warnings,
            negative_values: negative,
            losses: &losses,
        })
        .map_err(ShardError::Sink)
    }
}

fn same_file(a: &Option<FileEntry>, b: &Option<FileEntry>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => a.path == b.path && a.bytes == b.bytes && a.sha256 == b.sha256,
        _ => false,
    }
}

/// The frame results of `frames.bin`, read one at a time while its hash is computed; the last
/// item checks the hash and size against `shard.json`.
struct FrameStream {
    path: PathBuf,
    reader: BufReader<std::fs::File>,
    left: u64,
    hasher: Sha256,
    expected_sha: Option<String>,
    done: bool,
}

impl FrameStream {
    fn open(s: &ShardDir) -> Result<FrameStream, ShardError> {
        let entry = s.entry("frames.bin")?;
        let path = s.dir.join("frames.bin");
        let file = std::fs::File::open(&path).map_err(|e| unreadable(&path, e))?;
        let len = file.metadata().map_err(|e| unreadable(&path, e))?.len();
        if len != entry.bytes {
            return Err(unreadable(
                &path,
                format!(
                    "is {len} bytes, shard.json says {}; render the shard again",
                    entry.bytes
                ),
            ));
        }
        Ok(FrameStream {
            path,
            reader: BufReader::with_capacity(1 << 20, file),
            left: len,
            hasher: Sha256::new(),
            expected_sha: entry.sha256.clone(),
            done: false,
        })
    }

    fn read_exact(&mut self, buf: &mut [u8]) -> Result<(), ShardError> {
        self.reader.read_exact(buf).map_err(|e| unreadable(&self.path, e))?;
        self.hasher.update(&*buf);
        self.left -= buf.len() as u64;
        Ok(())
    }

    fn next_frame(&mut self) -> Result<Option<FrameResult>, ShardError> {
        if self.left == 0 {
            let sha = hex(&std::mem::take(&mut self.hasher).finalize());
            if self.expected_sha.as_deref() != Some(sha.as_str()) {
                return Err(unreadable(
                    &self.path,
                    "does not match its SHA-256 in shard.json (changed or damaged); render the shard again",
                ));
            }
            return Ok(None);
        }
        if self.left < 8 {
            return Err(unreadable(&self.path, "ends inside a record; render the shard again"));
        }
        let mut len = [0u8; 8];
        self.read_exact(&mut len)?;
        let len = u64::from_le_bytes(len);
        if len > self.left {
            return Err(unreadable(
                &self.path,
                format!(
                    "a record of {len} bytes, with {} bytes left; render the shard again",
                    self.left
                ),
            ));
        }
        let mut bytes = vec![0u8; len as usize];
        self.read_exact(&mut bytes)?;
        postcard::from_bytes(&bytes).map(Some).map_err(|e| {
            unreadable(
                &self.path,
                format!("a record cannot be decoded ({e}); render the shard again"),
            )
        })
    }
}

impl Iterator for FrameStream {
    type Item = Result<FrameResult, ShardError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        match self.next_frame() {
            Ok(Some(f)) => Some(Ok(f)),
            Ok(None) => {
                self.done = true;
                None
            }
            Err(e) => {
                self.done = true;
                Some(Err(e))
            }
        }
    }
}
