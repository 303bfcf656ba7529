//! # sightline-testkit — test support shared by the sightline crates
//!
//! Role: everything the tests, benches and fixture generators of the workspace need that is not
//! part of any library's API. It is `publish = false` and is used only as a dev-dependency, so
//! the library crates carry no test code.
//!
//! * [`testmesh`]: generated polyhedral box meshes (hexahedra, wedges, tetrahedra) in OpenFOAM's
//!   face-based form, plus analytic exits and chords, for the polyhedral traversals.
//! * [`fds_writer`]: writers of FDS-format files (`.smv`, `.sf`, `.s3d`, `.s3d.sz`, `.q`) laid
//!   out as FDS writes them, for synthetic cases, hostile-input cases and fuzz seeds.
//! * [`copy_bandwidth`]: the memory bandwidth the benches compare table products with.
//! * [`shared_data`]: the one place that resolves the real data sets kept beside the repository
//!   (`<workspace>/../shared/data`); tests skip with a reason when they are absent, except under
//!   CI (`CI=true`), where their absence is an error.
//!
//! It depends only on `sightline-field`, so any crate may dev-depend on it without a cycle.
//!
//! ```
//! use sightline_testkit::testmesh::{BoxSpec, CellShape};
//! let mesh = BoxSpec::uniform([0.0; 3], [2.0, 1.0, 1.0], [2, 1, 1], CellShape::Hex).build().unwrap();
//! assert_eq!(mesh.cell_count(), 2);
//! ```
#![deny(missing_docs)]

pub mod fds_writer;
mod shared;
pub mod testmesh;

pub use shared::{shared_data, shared_data_root, workspace_root};

/// Copy bandwidth of this machine (bytes read plus written per second) over 256 MiB, best of 5:
/// the bound the benches set a table product's time against.
pub fn copy_bandwidth() -> f64 {
    let n = 32 << 20;
    let src = vec![1.0f64; n];
    let mut dst = vec![0.0f64; n];
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = std::time::Instant::now();
        dst.copy_from_slice(&src);
        std::hint::black_box(&dst);
        best = best.min(t.elapsed().as_secs_f64());
    }
    2.0 * (n * 8) as f64 / best
}
