//! The real data sets kept beside the repository, resolved from this crate's location.
//!
//! Layout: the workspace root is two levels above this crate's manifest (`crates/testkit`), and
//! the data live in `<workspace root>/../shared/data`. No absolute machine path is written
//! anywhere; a checkout anywhere finds the data that sit beside it.
use std::path::{Path, PathBuf};

/// The workspace root (the folder of the top-level `Cargo.toml`).
pub fn workspace_root() -> PathBuf {
    let kit = Path::new(env!("CARGO_MANIFEST_DIR"));
    kit.parent()
        .and_then(Path::parent)
        .expect("crates/testkit sits two levels below the workspace root")
        .to_path_buf()
}

/// Where the shared real data are expected: `<workspace root>/../shared/data` (it may be absent).
pub fn shared_data_root() -> PathBuf {
    let root = workspace_root();
    root.parent().unwrap_or(&root).join("shared").join("data")
}

/// The path `<workspace root>/../shared/data/<rel>`, if it exists.
///
/// When it is absent: under CI (environment variable `CI` equal to `true`, where the data are
/// always present) this panics with a message naming the path; elsewhere it prints
/// `skipped: <reason>` to stderr and returns `None`, and the caller returns early.
///
/// ```
/// if let Some(dir) = sightline_testkit::shared_data("room_fire/openfoam_1m") {
///     assert!(dir.is_dir());
/// }
/// ```
pub fn shared_data(rel: &str) -> Option<PathBuf> {
    let p = shared_data_root().join(rel);
    if p.exists() {
        return Some(p);
    }
    let ci = std::env::var("CI").is_ok_and(|v| v == "true");
    resolve_absent(&p, ci)
}

fn resolve_absent(p: &Path, ci: bool) -> Option<PathBuf> {
    if ci {
        panic!(
            "the shared real data {} is absent, but CI=true and CI always has the shared data \
             (expected beside the repository, in ../shared/data)",
            p.display()
        );
    }
    eprintln!(
        "skipped: {} is absent (the shared real data sit beside the repository, in ../shared/data)",
        p.display()
    );
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn issue_9_root_is_two_levels_up_and_data_beside_it() {
        let root = workspace_root();
        assert!(root.join("Cargo.toml").is_file(), "{}", root.display());
        assert!(root.join("crates/testkit/Cargo.toml").is_file());
        assert_eq!(shared_data_root(), root.parent().unwrap().join("shared/data"));
    }

    #[test]
    fn issue_9_absent_data_skips_outside_ci() {
        assert_eq!(resolve_absent(Path::new("/nonexistent/sightline"), false), None);
    }

    #[test]
    #[should_panic(expected = "CI=true")]
    fn issue_9_absent_data_panics_under_ci() {
        resolve_absent(Path::new("/nonexistent/sightline"), true);
    }
}
