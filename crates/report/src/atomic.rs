//! Atomic file output: every sightline output is written through here.
//!
//! Invariant: the output path only ever holds a complete file. Data goes to a temporary file in
//! the same directory (so the final rename stays on one file system), which is flushed, fsynced
//! and then renamed over the output. On any error, or if an [`AtomicFile`] is dropped without
//! [`AtomicFile::commit`], the temporary file is removed and the output path is untouched. The
//! temporary file's random name never appears inside any output, so outputs stay deterministic.
//!
//! Inside a staging folder registered with [`defer_sync_under`] the folder itself is the atomic
//! unit: it is published whole by a rename after one [`sync_tree`] of everything in it. There a
//! file is written under its own name (made new: a name already there is unlinked first, so a
//! file linked in from elsewhere is never written through; removed when not committed), with
//! no temporary name, rename or fsync of its own; committing it only starts its write-back, so
//! the folder's one sync finds little left to write.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{ReportError, Result};

/// A file being written atomically. Write into it (it implements [`Write`], buffered), then call
/// [`AtomicFile::commit`]. Dropping it without committing discards everything.
pub struct AtomicFile {
    path: PathBuf,
    /// `None` once committed.
    writer: Option<BufWriter<Target>>,
}

/// Where an [`AtomicFile`]'s bytes go.
enum Target {
    /// A temporary file, renamed over the output by the commit.
    Temp(tempfile::NamedTempFile),
    /// The output itself, inside a staging folder that is published whole.
    Staged(File),
}

impl Target {
    fn file(&self) -> &File {
        match self {
            Target::Temp(t) => t.as_file(),
            Target::Staged(f) => f,
        }
    }
}

impl Write for Target {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            Target::Temp(t) => t.write(buf),
            Target::Staged(f) => f.write(buf),
        }
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match self {
            Target::Temp(t) => t.write_all(buf),
            Target::Staged(f) => f.write_all(buf),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match self {
            Target::Temp(t) => t.flush(),
            Target::Staged(f) => f.flush(),
        }
    }
}

impl std::fmt::Debug for AtomicFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AtomicFile")
            .field("path", &self.path)
            .field("temp", &self.temp_path())
            .finish()
    }
}

impl AtomicFile {
    /// Starts writing `path`: creates `.<name>.<random>.tmp` in the same directory (in a staging
    /// folder, `path` itself, made new). The directory must exist. The file gets
    /// mode 0644 (less the umask) on Unix, like `File::create`.
    pub fn create(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = match path.file_name() {
            Some(n) => n.to_string_lossy().into_owned(),
            None => return Err(ReportError::input(path, "the output path has no file name")),
        };
        if crate::publish::stopped() {
            return Err(ReportError::input(path, "the run was stopped"));
        }
        let create_err = |source| ReportError::CreateTemp {
            path: path.to_path_buf(),
            dir: dir.clone(),
            source,
        };
        let target = if is_deferred(path) {
            let mut options = std::fs::OpenOptions::new();
            options.write(true).create_new(true);
            #[cfg(unix)]
            {
                use std::os::unix::fs::OpenOptionsExt;
                options.mode(0o644);
            }
            // A name written before in this run is replaced, as a rename would: unlinked, then
            // made new, so that a file linked in from the previous run (a reused cache) is
            // never written through.
            let file = match options.open(path) {
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                    std::fs::remove_file(path).map_err(create_err)?;
                    options.open(path)
                }
                opened => opened,
            };
            Target::Staged(file.map_err(create_err)?)
        } else {
            let prefix = format!(".{name}.");
            let mut builder = tempfile::Builder::new();
            builder.prefix(&prefix).suffix(".tmp");
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                builder.permissions(std::fs::Permissions::from_mode(0o644));
            }
            Target::Temp(builder.tempfile_in(&dir).map_err(create_err)?)
        };
        Ok(AtomicFile {
            path: path.to_path_buf(),
            writer: Some(BufWriter::with_capacity(1 << 16, target)),
        })
    }

    /// The final output path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The path the bytes are written to until the commit: the temporary file's (removed or
    /// renamed when this value is committed or dropped), or in a staging folder the output's.
    pub fn temp_path(&self) -> &Path {
        match self.writer.as_ref().map(BufWriter::get_ref) {
            Some(Target::Temp(t)) => t.path(),
            _ => &self.path,
        }
    }

    /// Hands what was written so far to the system and starts writing it to the disk, without
    /// waiting (Linux; elsewhere only the hand-over). For a long file in a staging folder, so
    /// that its sync at the end has little left to do.
    pub fn start_writeback(&mut self) -> io::Result<()> {
        if let Some(w) = &mut self.writer {
            w.flush()?;
            start_writeback(w.get_ref().file());
        }
        Ok(())
    }

    /// Flushes, fsyncs and renames the temporary file onto the output path, then fsyncs the
    /// directory (best effort: some file systems refuse to sync a directory, which is ignored).
    /// In a staging folder: flushes and starts the file's write-back.
    pub fn commit(mut self) -> Result<()> {
        let path = std::mem::take(&mut self.path);
        let Some(writer) = self.writer.take() else {
            return Ok(());
        };
        let target = writer.into_inner().map_err(|e| ReportError::Write {
            path: path.clone(),
            what: "flushing",
            source: e.into_error(),
        })?;
        match target {
            Target::Staged(file) => {
                start_writeback(&file);
                Ok(())
            }
            Target::Temp(tmp) => {
                tmp.as_file().sync_all().map_err(|source| ReportError::Write {
                    path: path.clone(),
                    what: "fsync",
                    source,
                })?;
                tmp.persist(&path).map_err(|e| ReportError::Persist {
                    path: path.clone(),
                    source: e.error,
                })?;
                sync_parent(&path);
                Ok(())
            }
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        // A temporary file removes itself; a staged output not committed is removed here.
        if let Some(w) = self.writer.take() {
            if matches!(w.get_ref(), Target::Staged(_)) {
                drop(w);
                let _ = std::fs::remove_file(&self.path);
            }
        }
    }
}

/// Starts writing the file's dirty pages to the disk and returns at once (Linux
/// `sync_file_range(SYNC_FILE_RANGE_WRITE)`; best effort, nothing elsewhere). Durability still
/// comes from [`sync_tree`].
fn start_writeback(file: &File) {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        // SAFETY: `file` is an open descriptor for the duration of the call; the call only
        // queues write-back of its pages and touches no memory of this process.
        unsafe {
            libc::sync_file_range(file.as_raw_fd(), 0, 0, libc::SYNC_FILE_RANGE_WRITE);
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = file;
}

impl AtomicFile {
    fn writer(&mut self) -> io::Result<&mut BufWriter<Target>> {
        self.writer
            .as_mut()
            .ok_or_else(|| io::Error::other("the file was already committed"))
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer()?.write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer()?.write_all(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.writer()?.flush()
    }
}

/// Folders whose files are synced once, as a whole, before they are published.
static DEFERRED: std::sync::RwLock<Vec<PathBuf>> = std::sync::RwLock::new(Vec::new());

fn is_deferred(path: &Path) -> bool {
    DEFERRED
        .read()
        .map(|dirs| dirs.iter().any(|d| path.starts_with(d)))
        .unwrap_or(false)
}

/// Files written under `dir` skip their own fsyncs until [`stop_deferring`]; the owner syncs
/// the folder once with [`sync_tree`] before publishing it.
pub fn defer_sync_under(dir: &Path) {
    if let Ok(mut dirs) = DEFERRED.write() {
        dirs.push(dir.to_path_buf());
    }
}

/// Ends [`defer_sync_under`] for `dir`.
pub fn stop_deferring(dir: &Path) {
    if let Ok(mut dirs) = DEFERRED.write() {
        dirs.retain(|d| d != dir);
    }
}

/// Makes everything under `dir` durable: one `syncfs` of its file system on Linux (else an fsync
/// of every file and folder in it), then an fsync of the folder itself.
pub fn sync_tree(dir: &Path) -> Result<()> {
    let err = |source| ReportError::Write {
        path: dir.to_path_buf(),
        what: "syncing the staged folder",
        source,
    };
    let d = std::fs::File::open(dir).map_err(err)?;
    #[cfg(target_os = "linux")]
    rustix::fs::syncfs(&d).map_err(|e| err(e.into()))?;
    #[cfg(not(target_os = "linux"))]
    for entry in std::fs::read_dir(dir).map_err(err)? {
        let entry = entry.map_err(err)?;
        std::fs::File::open(entry.path())
            .and_then(|f| f.sync_all())
            .map_err(err)?;
    }
    let _ = d.sync_all();
    Ok(())
}

/// Best-effort fsync of the directory holding `path`, so the rename itself is durable.
fn sync_parent(path: &Path) {
    #[cfg(unix)]
    {
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
    }
    #[cfg(not(unix))]
    let _ = path;
}

/// Writes `path` atomically with the bytes that `f` writes. If `f` fails, nothing is written and
/// the error is returned as [`ReportError::Write`].
///
/// ```
/// use std::io::Write;
/// let path = std::env::temp_dir().join("sightline-report-doc-atomic.txt");
/// sightline_report::atomic_write(&path, |w| w.write_all(b"hello\n")).unwrap();
/// assert_eq!(std::fs::read(&path).unwrap(), b"hello\n");
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn atomic_write(path: impl AsRef<Path>, f: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<()> {
    atomic_write_as(path.as_ref(), "writing", f)
}

/// [`atomic_write`] with the name of the step for error messages ("PNG encoding", …).
pub(crate) fn atomic_write_as(
    path: &Path,
    what: &'static str,
    f: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<()> {
    let mut file = AtomicFile::create(path)?;
    f(&mut file).map_err(|source| ReportError::Write {
        path: path.to_path_buf(),
        what,
        source,
    })?;
    file.commit()
}
