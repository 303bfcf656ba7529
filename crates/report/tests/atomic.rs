//! Atomic writes: no temporary file is left behind, and a failed write leaves no (new) output.

mod common;

use std::io::{self, Write};

use common::{names, scratch};
use sightline_report::{atomic_write, AtomicFile, ReportError};

#[test]
fn success_leaves_only_the_output() {
    let dir = scratch();
    let path = dir.path().join("out.txt");
    atomic_write(&path, |w| w.write_all(b"abc")).unwrap();
    assert_eq!(names(dir.path()), vec!["out.txt"]);
    assert_eq!(std::fs::read(&path).unwrap(), b"abc");
    // Overwrite replaces the content completely.
    atomic_write(&path, |w| w.write_all(b"z")).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"z");
    assert_eq!(names(dir.path()), vec!["out.txt"]);
}

#[cfg(unix)]
#[test]
fn output_is_world_readable_not_private_tempfile_mode() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch();
    let path = dir.path().join("out.txt");
    atomic_write(&path, |w| w.write_all(b"abc")).unwrap();
    let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode & 0o644, 0o644 & !umask_guess(), "mode {mode:o}");
}

#[cfg(unix)]
fn umask_guess() -> u32 {
    // A file created by std gets 0o666 & !umask; compare against that.
    let dir = scratch();
    let p = dir.path().join("probe");
    std::fs::write(&p, b"").unwrap();
    use std::os::unix::fs::PermissionsExt;
    !std::fs::metadata(&p).unwrap().permissions().mode() & 0o666
}

#[test]
fn error_in_writer_leaves_nothing_and_keeps_old_output() {
    let dir = scratch();
    let path = dir.path().join("out.bin");
    let e = atomic_write(&path, |w| {
        w.write_all(b"partial")?;
        Err(io::Error::other("simulated failure"))
    })
    .unwrap_err();
    assert!(matches!(e, ReportError::Write { .. }), "{e}");
    assert!(
        e.to_string().contains("out.bin") && e.to_string().contains("simulated failure"),
        "{e}"
    );
    assert!(names(dir.path()).is_empty(), "left: {:?}", names(dir.path()));

    std::fs::write(&path, b"old").unwrap();
    let _ = atomic_write(&path, |w| {
        w.write_all(&[0u8; 100_000])?;
        Err(io::Error::other("boom"))
    });
    assert_eq!(std::fs::read(&path).unwrap(), b"old", "old output untouched");
    assert_eq!(names(dir.path()), vec!["out.bin"]);
}

#[test]
fn dropping_without_commit_discards() {
    let dir = scratch();
    let path = dir.path().join("x.dat");
    {
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"data").unwrap();
        assert!(
            f.temp_path().starts_with(dir.path()),
            "temporary file is in the output's directory"
        );
        assert_eq!(names(dir.path()).len(), 1);
    }
    assert!(names(dir.path()).is_empty());
    let mut f = AtomicFile::create(&path).unwrap();
    f.write_all(b"data").unwrap();
    f.commit().unwrap();
    assert_eq!(names(dir.path()), vec!["x.dat"]);
}

#[test]
fn missing_directory_is_a_create_temp_error_naming_the_path() {
    let dir = scratch();
    let path = dir.path().join("no/such/dir/out.png");
    let e = atomic_write(&path, |w| w.write_all(b"x")).unwrap_err();
    assert!(matches!(e, ReportError::CreateTemp { .. }), "{e}");
    assert!(e.to_string().contains("no/such/dir/out.png"), "{e}");
}

#[test]
fn rename_onto_a_directory_fails_cleanly() {
    let dir = scratch();
    let path = dir.path().join("taken");
    std::fs::create_dir(&path).unwrap();
    std::fs::write(path.join("keep"), b"k").unwrap();
    let e = atomic_write(&path, |w| w.write_all(b"x")).unwrap_err();
    assert!(matches!(e, ReportError::Persist { .. }), "{e}");
    assert_eq!(names(dir.path()), vec!["taken"], "temporary file removed");
}

#[test]
fn in_a_staging_folder_files_are_written_under_their_own_names() {
    let dir = scratch();
    sightline_report::defer_sync_under(dir.path());
    let path = dir.path().join("frame.png");
    {
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(&[7u8; 300_000]).unwrap();
        f.start_writeback().unwrap();
        assert_eq!(
            f.temp_path(),
            path.as_path(),
            "no temporary name inside a staging folder"
        );
        assert_eq!(names(dir.path()), vec!["frame.png"]);
    }
    assert!(names(dir.path()).is_empty(), "an uncommitted staged file is removed");
    let mut f = AtomicFile::create(&path).unwrap();
    f.write_all(b"data").unwrap();
    f.commit().unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"data");
    // A name written again is replaced as a rename would replace it: a file linked in from
    // outside the folder (a cache taken over from the previous run) keeps its bytes.
    let outside = scratch();
    let old = outside.path().join("ray_table.bin");
    std::fs::write(&old, b"previous run").unwrap();
    let linked = dir.path().join("ray_table.bin");
    std::fs::hard_link(&old, &linked).unwrap();
    atomic_write(&linked, |w| w.write_all(b"this run")).unwrap();
    assert_eq!(std::fs::read(&linked).unwrap(), b"this run");
    assert_eq!(std::fs::read(&old).unwrap(), b"previous run", "never written through");
    std::fs::remove_file(&linked).unwrap();
    atomic_write(&path, |w| w.write_all(b"again")).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"again");
    // A failed write leaves nothing.
    let other = dir.path().join("other.npy");
    let _ = atomic_write(&other, |w| {
        w.write_all(&[0u8; 100_000])?;
        Err(io::Error::other("boom"))
    });
    assert!(!other.exists());
    sightline_report::stop_deferring(dir.path());
    // Outside a staging folder the usual rename replaces the file.
    atomic_write(&path, |w| w.write_all(b"new")).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"new");
    assert_eq!(names(dir.path()), vec!["frame.png"]);
}
