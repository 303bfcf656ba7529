//! `run.json`: what a run was made of and what it wrote, so a folder can be trusted: the
//! version, the scene file (name and SHA-256), every input file (path relative to the scene
//! file's folder, size, SHA-256), the settings as applied (the run's report: α_m used, source
//! chosen, camera, table), every warning, and every file written (size, SHA-256; the ray table
//! and the frames cache by size only, they carry their own checksums), in the folder and its subfolders (`cameras/<name>/`),
//! by relative path with `/`. No timestamps, no absolute paths, so equal runs give equal bytes;
//! a run merged from shards differs from an unsplit one only in `merged_from`, which names the
//! shards. The same list tells a later run which files of the folder are sightline's.
use crate::folder::normalize;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use sightline_job::{Plan, RunReport};
use std::io::Read;
use std::path::{Component, Path, PathBuf};

/// The content of `run.json`.
#[derive(Debug, Serialize)]
pub struct Manifest<'a> {
    /// The version of sightline.
    pub sightline_version: &'static str,
    /// The scene file, when the plan came from one.
    pub scene: Option<FileEntry>,
    /// The input files read.
    pub inputs: Vec<FileEntry>,
    /// The settings as applied and what the run found (`summary.json`): the report of a single
    /// unnamed camera, else each camera's by name.
    pub settings: Settings<'a>,
    /// Everything the user was told.
    pub warnings: &'a [String],
    /// Every file of the run folder but `run.json`, by path relative to the folder.
    pub files: Vec<FileEntry>,
    /// The shard folders a merged run was made of; absent for an unsplit run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub merged_from: Option<Vec<String>>,
}

/// `settings` of `run.json`.
#[derive(Debug, Serialize)]
#[serde(untagged)]
pub enum Settings<'a> {
    /// The report of the plan's single unnamed camera.
    One(&'a RunReport),
    /// The report of each named camera (none for a plan without cameras).
    ByCamera(std::collections::BTreeMap<String, &'a RunReport>),
}

/// A file, its size and its SHA-256 (hex; `None` for the ray table).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FileEntry {
    /// Name in the run folder, or path relative to the scene file's folder.
    pub path: String,
    /// Size (bytes).
    pub bytes: u64,
    /// SHA-256, lower-case hex.
    pub sha256: Option<String>,
}

/// What a later run reads back of `run.json`.
#[derive(Debug, Deserialize)]
struct Written {
    files: Vec<FileEntry>,
}

/// Size and SHA-256 (lower-case hex) of a file, read in 64 KiB pieces.
pub(crate) fn sha256_file(path: &Path) -> std::io::Result<(u64, String)> {
    let mut f = std::fs::File::open(path)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut n = 0u64;
    loop {
        let k = f.read(&mut buf)?;
        if k == 0 {
            break;
        }
        h.update(&buf[..k]);
        n += k as u64;
    }
    let hex = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    Ok((n, hex))
}

/// `path` relative to `base` (both made absolute and normalised), with `..` where needed.
pub(crate) fn relative(path: &Path, base: &Path) -> String {
    let (p, b) = (normalize(path), normalize(base));
    let pc: Vec<Component> = p.components().collect();
    let bc: Vec<Component> = b.components().collect();
    let common = pc.iter().zip(&bc).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..bc.len() {
        out.push("..");
    }
    for c in &pc[common..] {
        out.push(c.as_os_str());
    }
    out.to_string_lossy().replace('\\', "/")
}

/// The input files of a run with their sizes and SHA-256, paths relative to the scene file's
/// folder (read once per run; `run.json` and `report.html` both list them).
pub fn input_entries(plan: &Plan, inputs: &[PathBuf]) -> std::io::Result<Vec<FileEntry>> {
    Ok(input_entries_cached(plan, inputs, &HashCache::default())?.0)
}

/// Name of the input-hash cache in a run folder: each input's SHA-256 with the size and
/// modification time it had, so a rerun on unchanged inputs reads none of them again.
pub const HASH_CACHE: &str = "input_hashes.json";

/// A file's modification time (s and ns since the Unix epoch) and size: what must be unchanged
/// for its saved hash to be used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
struct Stamp {
    bytes: u64,
    modified_s: u64,
    modified_ns: u32,
}

impl Stamp {
    fn of(meta: &std::fs::Metadata) -> Option<(Stamp, std::time::SystemTime)> {
        let modified = meta.modified().ok()?;
        let since = modified.duration_since(std::time::UNIX_EPOCH).ok()?;
        let stamp = Stamp {
            bytes: meta.len(),
            modified_s: since.as_secs(),
            modified_ns: since.subsec_nanos(),
        };
        Some((stamp, modified))
    }
}

/// One saved hash.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct CachedHash {
    path: String,
    #[serde(flatten)]
    stamp: Stamp,
    sha256: String,
}

/// The content of [`HASH_CACHE`]. Invariant: an entry is saved only for a file last modified
/// well before it was hashed ([`SETTLED`]), so a change within the file system's clock
/// resolution of the hashing cannot hide behind an equal stamp (as git treats "racily clean"
/// index entries).
#[derive(Debug, Default, Serialize, Deserialize)]
pub struct HashCache {
    entries: Vec<CachedHash>,
    /// Index of each path's entry.
    #[serde(skip)]
    by_path: std::collections::HashMap<String, usize>,
}

/// How long before its hashing a file must have been last modified for its hash to be saved.
const SETTLED: std::time::Duration = std::time::Duration::from_secs(2);

impl HashCache {
    /// The cache saved in run folder `dir`; empty when there is none or it cannot be read (it
    /// is only a shortcut: every input is then hashed).
    pub fn load(dir: &Path) -> HashCache {
        let mut cache: HashCache = std::fs::read(dir.join(HASH_CACHE))
            .ok()
            .and_then(|b| serde_json::from_slice(&b).ok())
            .unwrap_or_default();
        cache.by_path = cache
            .entries
            .iter()
            .enumerate()
            .map(|(i, e)| (e.path.clone(), i))
            .collect();
        cache
    }

    /// Writes the cache as [`HASH_CACHE`] in `dir`.
    pub fn save(&self, dir: &Path) -> std::io::Result<()> {
        let text = serde_json::to_vec_pretty(self).map_err(std::io::Error::other)?;
        std::fs::write(dir.join(HASH_CACHE), text)
    }

    fn get(&self, path: &str, stamp: Stamp) -> Option<&str> {
        let i = self.by_path.get(path)?;
        let e = &self.entries[*i];
        (e.stamp == stamp).then_some(e.sha256.as_str())
    }
}

/// [`input_entries`], taking the hash of each input whose path, size and modification time
/// `saved` holds from there; also returns the cache to save for the next run.
pub fn input_entries_cached(
    plan: &Plan,
    inputs: &[PathBuf],
    saved: &HashCache,
) -> std::io::Result<(Vec<FileEntry>, HashCache)> {
    let base = plan
        .origin
        .as_ref()
        .and_then(|p| p.parent().map(Path::to_path_buf))
        .unwrap_or_else(|| PathBuf::from("."));
    let hashed: Vec<(FileEntry, Option<CachedHash>)> = inputs
        .par_iter()
        .map(|p| {
            let path = relative(p, &base);
            let stamped = std::fs::metadata(p).ok().as_ref().and_then(Stamp::of);
            if let Some((stamp, sha)) = stamped.and_then(|(stamp, _)| Some((stamp, saved.get(&path, stamp)?))) {
                let entry = FileEntry {
                    path: path.clone(),
                    bytes: stamp.bytes,
                    sha256: Some(sha.to_string()),
                };
                let keep = CachedHash {
                    path,
                    stamp,
                    sha256: sha.to_string(),
                };
                return Ok((entry, Some(keep)));
            }
            let started = std::time::SystemTime::now();
            let (bytes, sha) = sha256_file(p)?;
            // Saved only if the file was unchanged through the hashing and had settled before it.
            let after = std::fs::metadata(p).ok().as_ref().and_then(Stamp::of);
            let keep = match (stamped, after) {
                (Some((a, modified)), Some((b, _)))
                    if a == b && a.bytes == bytes && started.duration_since(modified).is_ok_and(|d| d >= SETTLED) =>
                {
                    Some(CachedHash {
                        path: path.clone(),
                        stamp: a,
                        sha256: sha.clone(),
                    })
                }
                _ => None,
            };
            Ok((
                FileEntry {
                    path,
                    bytes,
                    sha256: Some(sha),
                },
                keep,
            ))
        })
        .collect::<std::io::Result<_>>()?;
    let (entries, kept): (Vec<FileEntry>, Vec<Option<CachedHash>>) = hashed.into_iter().unzip();
    let cache = HashCache {
        entries: kept.into_iter().flatten().collect(),
        by_path: Default::default(),
    };
    Ok((entries, cache))
}

/// Length and SHA-256 (hex) of files the writer hashed as it wrote them, by path relative to
/// the run folder.
pub type KnownHashes = std::collections::HashMap<String, (u64, String)>;

/// Entries (size, SHA-256; ray tables and the hash cache by size only) of the
/// files `names` under `dir`, hashed in parallel; a file in `known` whose length is still the
/// one recorded takes the hash recorded as it was written.
pub(crate) fn file_entries(dir: &Path, names: &[String], known: &KnownHashes) -> std::io::Result<Vec<FileEntry>> {
    names
        .par_iter()
        .map(|n| {
            let path = dir.join(n);
            if let Some((bytes, sha)) = known.get(n) {
                if std::fs::metadata(&path)?.len() == *bytes {
                    return Ok(FileEntry {
                        path: n.clone(),
                        bytes: *bytes,
                        sha256: Some(sha.clone()),
                    });
                }
            }
            // Caches: listed by size only (the ray table, the frames and lines caches carry their own
            // checksums; the hash cache holds the inputs' modification times).
            if n == "ray_table.bin"
                || n.ends_with("/ray_table.bin")
                || n == HASH_CACHE
                || n == sightline_job::frames_cache::FRAMES_CACHE
                || n == sightline_job::lines_cache::LINES_CACHE
            {
                let bytes = std::fs::metadata(&path)?.len();
                return Ok(FileEntry {
                    path: n.clone(),
                    bytes,
                    sha256: None,
                });
            }
            let (bytes, sha) = sha256_file(&path)?;
            Ok(FileEntry {
                path: n.clone(),
                bytes,
                sha256: Some(sha),
            })
        })
        .collect()
}

impl<'a> Manifest<'a> {
    /// The manifest of the run staged in `dir`, whose inputs are `inputs` (see `input_entries`) and
    /// cameras' reports `reports` (in plan order); `known` holds the hashes taken while writing.
    pub fn new(
        plan: &Plan,
        inputs: Vec<FileEntry>,
        reports: &'a [RunReport],
        warnings: &'a [String],
        dir: &Path,
        known: &KnownHashes,
    ) -> std::io::Result<Manifest<'a>> {
        let scene = scene_entry(plan)?;
        let files = file_entries(dir, &list_files(dir)?, known)?;
        let settings = match plan.cameras.as_slice() {
            [only] if only.name.is_none() && reports.len() == 1 => Settings::One(&reports[0]),
            cameras => Settings::ByCamera(
                cameras
                    .iter()
                    .zip(reports)
                    .map(|(c, r)| (c.name.clone().unwrap_or_default(), r))
                    .collect(),
            ),
        };
        Ok(Manifest {
            sightline_version: env!("CARGO_PKG_VERSION"),
            scene,
            inputs,
            settings,
            warnings,
            files,
            merged_from: None,
        })
    }
}

/// The scene file's entry (its name, size and SHA-256), when the plan came from one.
pub fn scene_entry(plan: &Plan) -> std::io::Result<Option<FileEntry>> {
    match &plan.origin {
        Some(p) if p.is_file() => {
            let (bytes, sha) = sha256_file(p)?;
            Ok(Some(FileEntry {
                path: p
                    .file_name()
                    .map(|n| n.to_string_lossy().to_string())
                    .unwrap_or_default(),
                bytes,
                sha256: Some(sha),
            }))
        }
        _ => Ok(None),
    }
}

/// Every file under `dir` but its `run.json` and staging marker, by path relative to `dir`
/// with `/`, sorted.
pub fn list_files(dir: &Path) -> std::io::Result<Vec<String>> {
    fn walk(dir: &Path, prefix: &str, out: &mut Vec<String>) -> std::io::Result<()> {
        for e in std::fs::read_dir(dir)? {
            let e = e?;
            let name = format!("{prefix}{}", e.file_name().to_string_lossy());
            if e.file_type()?.is_dir() {
                walk(&e.path(), &format!("{name}/"), out)?;
            } else {
                out.push(name);
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    walk(dir, "", &mut out)?;
    out.retain(|n| n != "run.json" && n != crate::publish::STAGING_MARKER);
    out.sort();
    Ok(out)
}

/// An output folder a run may replace: absent, empty, or holding only the files its `run.json`
/// lists (and `run.json`). The error says which files are foreign and what to do.
pub fn check_run_folder(dir: &Path) -> Result<(), String> {
    check_listed_folder(dir, "run.json")
}

/// [`check_run_folder`] for a folder whose list of files is `manifest` (`run.json`, or a shard
/// folder's `shard.json`).
pub(crate) fn check_listed_folder(dir: &Path, manifest: &str) -> Result<(), String> {
    let Ok(mut present) = list_files(dir) else {
        return Ok(());
    };
    present.retain(|n| n != manifest);
    if present.is_empty() && !dir.join(manifest).exists() {
        return Ok(());
    }
    let listed: Vec<String> = std::fs::read_to_string(dir.join(manifest))
        .ok()
        .and_then(|t| serde_json::from_str::<Written>(&t).ok())
        .map(|w| w.files.into_iter().map(|f| f.path).collect())
        .unwrap_or_default();
    let mut foreign: Vec<&String> = present.iter().filter(|n| !listed.contains(n)).collect();
    if foreign.is_empty() {
        return Ok(());
    }
    foreign.sort();
    let shown: Vec<&str> = foreign.iter().take(3).map(|s| s.as_str()).collect();
    Err(format!(
        "holds {} file(s) sightline did not write ({}{}); a run replaces the whole folder, so choose another output.dir or pass --force",
        foreign.len(),
        shown.join(", "),
        if foreign.len() > 3 { ", …" } else { "" }
    ))
}

#[cfg(test)]
mod tests {
    use super::relative;
    use std::path::Path;

    #[test]
    fn relative_paths_climb_where_needed() {
        assert_eq!(relative(Path::new("/a/b/c.smv"), Path::new("/a/b")), "c.smv");
        assert_eq!(
            relative(Path::new("/a/data/c.smv"), Path::new("/a/scenes")),
            "../data/c.smv"
        );
    }
}
