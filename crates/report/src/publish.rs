//! Publishing a run folder whole: one run, one folder, never a mix.
//!
//! A run is written into a staging folder beside its final folder, created exclusively with a
//! unique name `.<name>.sightline-staging-<pid>-<random>` and marked inside by the file
//! `.sightline-staging`. When the run has succeeded the staging folder is synced once and then
//! swapped with the final folder in one `renameat2(RENAME_EXCHANGE)` (or renamed into place
//! when there is none), so the final folder holds exactly one run's files at every instant;
//! the old run is then removed (renamed `…sightline-trash-…` first, so a removal cut short is
//! still recognised). A staging folder is removed when its [`Staging`] is dropped
//! unpublished, by [`abandon_all`] (the command calls it on SIGINT and SIGTERM), or by a later
//! run once the process that made it is gone: its process id names no process, or the marker,
//! which the owner holds locked until it publishes, can be locked. Only folders of that name
//! are removed, and only marked ones or, once their process id names no process, ones that hold
//! exactly one sightline run by their own `run.json` (or nothing): publishing removes the
//! marker before its sync and the swap, so a run killed there leaves a whole run, unmarked.
use crate::atomic::{defer_sync_under, stop_deferring, sync_tree};
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// The marker file inside a staging folder.
pub const STAGING_MARKER: &str = ".sightline-staging";

/// Staging folders of this process that are not yet published.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Set once [`abandon_all`] ran: nothing is published after it.
static ABANDONED: AtomicBool = AtomicBool::new(false);

/// A staging folder for one run.
#[derive(Debug)]
pub struct Staging {
    dir: PathBuf,
    final_dir: PathBuf,
    published: bool,
    /// The marker, held locked while this process owns the folder: the system releases the
    /// lock when the process ends however it ends, so a later run can tell a live owner from a
    /// dead one even when the dead one's process id has been given to another process.
    _marker: Option<std::fs::File>,
}

fn staging_prefix(final_dir: &Path) -> String {
    let name = final_dir
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    format!(".{name}.sightline-staging-")
}

impl Staging {
    /// Creates the staging folder beside `final_dir` (creating its parent), after removing the
    /// marked staging folders of processes that no longer run.
    pub fn create(final_dir: &Path) -> io::Result<Staging> {
        let parent = match final_dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent)?;
        let prefix = staging_prefix(final_dir);
        remove_stale(&parent, &prefix);
        // Created and registered under the lock, so a signal either sees it or stops it.
        let mut live = LIVE.lock().map_err(|_| io::Error::other("staging registry poisoned"))?;
        if ABANDONED.load(Ordering::SeqCst) {
            return Err(io::Error::other("the run was stopped"));
        }
        let dir = tempfile::Builder::new()
            .prefix(&format!("{prefix}{}-", std::process::id()))
            .tempdir_in(&parent)?
            .keep();
        live.push(dir.clone());
        std::fs::write(
            dir.join(STAGING_MARKER),
            format!("sightline staging, pid {}\n", std::process::id()),
        )?;
        let marker = std::fs::File::open(dir.join(STAGING_MARKER))?;
        marker.lock()?;
        drop(live);
        defer_sync_under(&dir);
        Ok(Staging {
            dir,
            final_dir: final_dir.to_path_buf(),
            published: false,
            _marker: Some(marker),
        })
    }

    /// The staging folder.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Syncs the staged run and swaps it into the final folder; removes the previous run. The
    /// swap happens under the lock [`abandon_all`] takes, so a signal never removes a folder
    /// that is being published.
    pub fn publish(mut self) -> io::Result<()> {
        let mut live = LIVE.lock().map_err(|_| io::Error::other("staging registry poisoned"))?;
        if ABANDONED.load(Ordering::SeqCst) || !self.dir.exists() {
            return Err(io::Error::other("the run was stopped before it was published"));
        }
        std::fs::remove_file(self.dir.join(STAGING_MARKER))?;
        sync_tree(&self.dir).map_err(io::Error::other)?;
        let replaced = self.final_dir.exists();
        if replaced {
            exchange(&self.dir, &self.final_dir)?;
            // The staging path now holds the previous run: mark it for removal; it stays in
            // the registry until removed, so a signal removes it too.
            let _ = std::fs::write(self.dir.join(STAGING_MARKER), "previous run\n");
        } else {
            std::fs::rename(&self.dir, &self.final_dir)?;
            live.retain(|d| d != &self.dir);
        }
        self.published = true;
        drop(live);
        stop_deferring(&self.dir);
        if let Some(parent) = self.final_dir.parent() {
            if let Ok(d) = std::fs::File::open(if parent.as_os_str().is_empty() {
                Path::new(".")
            } else {
                parent
            }) {
                let _ = d.sync_all();
            }
        }
        if replaced {
            discard(&self.dir);
            forget(&self.dir);
        }
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.published {
            discard(&self.dir);
            forget(&self.dir);
        }
    }
}

/// The name a folder gets just before it is removed: `…sightline-trash-<pid>-…`, so one whose
/// removal a crash cut short (its marker perhaps already gone) is still known as sightline's.
fn trash_name(dir: &Path) -> PathBuf {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    dir.with_file_name(name.replacen("sightline-staging-", "sightline-trash-", 1))
}

/// Removes a staging folder: renamed to its trash name first, then deleted.
fn discard(dir: &Path) -> bool {
    let trash = trash_name(dir);
    let target = if std::fs::rename(dir, &trash).is_ok() {
        trash
    } else {
        dir.to_path_buf()
    };
    std::fs::remove_dir_all(&target).is_ok() || !target.exists()
}

fn forget(dir: &Path) {
    stop_deferring(dir);
    if let Ok(mut live) = LIVE.lock() {
        live.retain(|d| d != dir);
    }
}

/// Swaps two folders in one step.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> io::Result<()> {
    use rustix::fs::{renameat_with, RenameFlags, CWD};
    renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE).map_err(io::Error::from)
}

/// Swaps two folders: without an atomic exchange, the old one is moved aside first.
#[cfg(not(target_os = "linux"))]
fn exchange(a: &Path, b: &Path) -> io::Result<()> {
    let aside = a.with_extension("previous");
    std::fs::rename(b, &aside)?;
    std::fs::rename(a, b)?;
    std::fs::rename(&aside, a)
}

/// Removes, in `parent`, the trash folders and the marked staging folders named `prefix<pid>-…`
/// of processes that are gone, and the unmarked staging folders of dead process ids that hold
/// exactly one run by their `run.json` or nothing (a run killed while publishing: its marker
/// is removed before the sync and the swap, after which the staging name holds the previous run).
fn remove_stale(parent: &Path, prefix: &str) {
    let Ok(entries) = std::fs::read_dir(parent) else { return };
    let trash_prefix = prefix.replacen("sightline-staging-", "sightline-trash-", 1);
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        let (rest, marked) = if let Some(rest) = name.strip_prefix(prefix) {
            (rest, entry.path().join(STAGING_MARKER).is_file())
        } else if let Some(rest) = name.strip_prefix(&trash_prefix) {
            (rest, true)
        } else {
            continue;
        };
        let pid = rest.split('-').next().and_then(|p| p.parse::<u32>().ok());
        let gone = |p: u32| !process_alive(p) || marker_unlocked(&entry.path());
        let a_whole_run = || crate::manifest::check_run_folder(&entry.path()).is_ok();
        let stale = pid.is_some_and(|p| {
            p != std::process::id()
                && if marked {
                    gone(p)
                } else {
                    !process_alive(p) && a_whole_run()
                }
        });
        if stale {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

/// Whether the staging marker in `dir` can be locked, that is no live run holds it (a staging
/// folder's owner keeps it locked from creation to publishing; a process id alone can be
/// reused by another process, or name a thread).
fn marker_unlocked(dir: &Path) -> bool {
    match std::fs::File::open(dir.join(STAGING_MARKER)) {
        Ok(f) => f.try_lock().is_ok(),
        Err(_) => false,
    }
}

#[cfg(target_os = "linux")]
fn process_alive(pid: u32) -> bool {
    Path::new("/proc").join(pid.to_string()).exists()
}

#[cfg(not(target_os = "linux"))]
fn process_alive(_pid: u32) -> bool {
    true
}

/// Whether [`abandon_all`] ran: writers refuse new files from then on.
pub(crate) fn stopped() -> bool {
    ABANDONED.load(Ordering::SeqCst)
}

/// Removes every unpublished staging folder of this process and lets no run publish after it
/// (for a signal handler: the final folders keep their previous runs). Waits for a publish in
/// progress to finish its swap. Returns how many folders were removed.
pub fn abandon_all() -> usize {
    let Ok(mut live) = LIVE.lock() else { return 0 };
    ABANDONED.store(true, Ordering::SeqCst);
    for d in live.iter() {
        // Workers may still be finishing a file in it (new files are refused): try again.
        for _ in 0..100 {
            if discard(d) {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
    }
    let n = live.len();
    live.clear();
    n
}
