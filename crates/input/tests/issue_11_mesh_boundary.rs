//! Issue 11: zero-width obstruction pieces that FDS writes on a face shared by two meshes are
//! not thickened on both sides. Truth: the wall's extent as the `.smv` gives it (or one cell of
//! the mesh above the face when that extent is zero), measured along a row of cells across the
//! boundary of a two-mesh case written by the testkit FDS writer.
mod fds_support;
use fds_support::*;
use sightline_field::{Domain, MultiMesh, GAS};
use sightline_input::fds::{self, FdsOptions};
use sightline_testkit::fds_writer::{MeshSpec, ObstSpec};

/// Mesh A: x 0–1 m in 10 cells; mesh B: x 1–2 m in 20 cells (0.05 m); y, z 0–1 m in 2 cells.
fn meshes() -> Vec<MeshSpec> {
    vec![
        MeshSpec::uniform("A", [0.0; 3], [1.0; 3], [10, 2, 2]),
        MeshSpec::uniform("B", [1.0, 0.0, 0.0], [2.0, 1.0, 1.0], [20, 2, 2]),
    ]
}

fn obst(ijk: [i64; 6]) -> ObstSpec {
    ObstSpec {
        ijk,
        surface: 0,
        id: None,
    }
}

/// Solid length (m) along x through the cells of row j = 0, k = 0 of both meshes, and the
/// x range it covers.
fn solid_along_x(mm: &MultiMesh) -> (f64, f64, f64) {
    let (mut len, mut lo, mut hi) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
    for g in mm.meshes() {
        let x = g.nodes(0);
        for i in 0..g.cells()[0] {
            if g.blockers()[g.cell_index(i, 0, 0)] != GAS {
                len += x[i + 1] - x[i];
                lo = lo.min(x[i]);
                hi = hi.max(x[i + 1]);
            }
        }
    }
    (len, lo, hi)
}

fn open(name: &str, a: Vec<ObstSpec>, b: Vec<ObstSpec>) -> (f64, f64, f64) {
    let dir = Tmp::new(name);
    let mut m = meshes();
    m[0].obsts = a;
    m[1].obsts = b;
    let smv = smv(&dir, m, |_| {});
    let case = fds::open(&smv, &FdsOptions::default()).unwrap();
    let Domain::Rectilinear(mm) = &case.domain else {
        panic!("rectilinear")
    };
    solid_along_x(mm)
}

fn close(a: (f64, f64, f64), b: (f64, f64, f64)) {
    let d = (a.0 - b.0).abs().max((a.1 - b.1).abs()).max((a.2 - b.2).abs());
    assert!(d < 1e-9, "{a:?} vs {b:?}");
}

/// A wall 0.9–1.0 m in A, which FDS also lists in B as a zero-width piece at x = 1 m: the wall
/// stays 0.1 m thick (it was 0.15 m: one B cell more).
#[test]
fn wall_ending_on_the_boundary_keeps_its_extent() {
    let got = open("below", vec![obst([9, 10, 0, 2, 0, 2])], vec![obst([0, 0, 0, 2, 0, 2])]);
    close(got, (0.1, 0.9, 1.0));
}

/// A wall 1.0–1.2 m in B, listed in A as a zero-width piece on A's upper face.
#[test]
fn wall_starting_on_the_boundary_keeps_its_extent() {
    let got = open(
        "above",
        vec![obst([10, 10, 0, 2, 0, 2])],
        vec![obst([0, 4, 0, 2, 0, 2])],
    );
    close(got, (0.2, 1.0, 1.2));
}

/// A zero-width wall exactly on the boundary, listed by both meshes: one cell, on the upper
/// side as inside a mesh (B's first cell, 0.05 m), never one cell on each side.
#[test]
fn zero_width_wall_on_the_boundary_is_one_cell() {
    let got = open("both", vec![obst([10, 10, 0, 2, 0, 2])], vec![obst([0, 0, 0, 2, 0, 2])]);
    close(got, (0.05, 1.0, 1.05));
}

/// Listed by one mesh only, the zero-width piece is still one cell thick on that mesh's side
/// (so rays cannot slip through); the same piece inside a mesh is one cell on its upper side.
#[test]
fn zero_width_wall_listed_once_is_one_cell() {
    close(open("onlya", vec![obst([10, 10, 0, 2, 0, 2])], vec![]), (0.1, 0.9, 1.0));
    close(open("onlyb", vec![], vec![obst([0, 0, 0, 2, 0, 2])]), (0.05, 1.0, 1.05));
    close(open("inner", vec![obst([4, 4, 0, 2, 0, 2])], vec![]), (0.1, 0.4, 0.5));
}

/// A wall in A that covers only part of the shared face (y 0–0.5 m) while B lists a zero-width
/// piece over the whole face: B's cells across A's wall stay gas; the rest (y 0.5–1 m, where
/// nothing is solid in A) becomes one B cell.
#[test]
fn partly_covered_face_is_thickened_only_where_the_neighbour_is_gas() {
    let dir = Tmp::new("partial");
    let mut m = meshes();
    m[0].obsts = vec![obst([9, 10, 0, 1, 0, 2])];
    m[1].obsts = vec![obst([0, 0, 0, 2, 0, 2])];
    let smv = smv(&dir, m, |_| {});
    let case = fds::open(&smv, &FdsOptions::default()).unwrap();
    let Domain::Rectilinear(mm) = &case.domain else {
        panic!("rectilinear")
    };
    let b = &mm.meshes()[1];
    for k in 0..2 {
        assert_eq!(b.blockers()[b.cell_index(0, 0, k)], GAS, "across A's wall, k = {k}");
        assert_ne!(b.blockers()[b.cell_index(0, 1, k)], GAS, "beside A's wall, k = {k}");
    }
    let a = &mm.meshes()[0];
    assert_ne!(a.blockers()[a.cell_index(9, 0, 0)], GAS);
    assert_eq!(a.blockers()[a.cell_index(9, 1, 0)], GAS);
}
