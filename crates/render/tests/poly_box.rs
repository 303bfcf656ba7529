//! The face walker's box-cell rule against its slow reference: every box cell walked by general
//! convex clipping ([`CellWalker::without_box_cells`]).
//!
//! Truth: the reference, which evaluates every side of every cell. The box rule evaluates only
//! the sides a ray can leave by and must give the same walk to the bit: the same segments (cell,
//! `t0`, `t1`), the same hit (distance, surface, class, normal) or the same error. Meshes:
//! Cartesian hexahedra (untilted boxes), stretched hexahedra, hexahedra whose nodes moved by
//! 1e-8 of a cell (tilted boxes, still convex and planar), the shipped 1 m room-fire OpenFOAM
//! mesh (every cell a box, normals with rounding noise), boxes beside merged non-convex cells,
//! and prisms (no boxes). Rays: random, through lattice vertices and edges (zero-length visits),
//! parallel to faces, and within a few times 1e-12 of parallel.
use proptest::prelude::*;
use sightline_field::PolyMesh;
use sightline_input::{openfoam, Limits};
use sightline_render::traverse::cell_walk::CellWalker;
use sightline_render::Ray;
use sightline_testkit::testmesh::{merge_cells, BoxSpec, CellShape};
use std::path::Path;
use std::sync::OnceLock;

struct Case {
    name: &'static str,
    mesh: PolyMesh,
    fast: CellWalker,
    reference: CellWalker,
    /// Lattice points (for rays through vertices and edges).
    lattice: Vec<[f64; 3]>,
}

const LO: [f64; 3] = [0.0, 0.0, 0.0];
const HI: [f64; 3] = [3.0, 2.5, 2.0];
const N: [usize; 3] = [6, 5, 4];

fn lattice(xs: &[f64], ys: &[f64], zs: &[f64]) -> Vec<[f64; 3]> {
    let mut v = Vec::new();
    for &z in zs {
        for &y in ys {
            for &x in xs {
                v.push([x, y, z]);
            }
        }
    }
    v
}

fn cases() -> &'static [Case] {
    static CASES: OnceLock<Vec<Case>> = OnceLock::new();
    CASES.get_or_init(|| {
        let mut v = Vec::new();
        let mut add = |name, mesh: PolyMesh, lattice: Vec<[f64; 3]>| {
            let fast = CellWalker::new(&mesh);
            let reference = CellWalker::new(&mesh).without_box_cells();
            v.push(Case {
                name,
                mesh,
                fast,
                reference,
                lattice,
            });
        };
        let hex = BoxSpec::uniform(LO, HI, N, CellShape::Hex);
        let grid = lattice(&hex.xs, &hex.ys, &hex.zs);
        add("hex", hex.build().unwrap(), grid.clone());
        let mut stretched = BoxSpec::uniform(LO, HI, N, CellShape::Hex);
        stretched.xs = vec![0.0, 0.4, 0.7, 1.5, 1.6, 2.3, 3.0];
        stretched.ys = vec![0.0, 0.2, 0.5, 0.55, 1.5, 2.5];
        stretched.zs = vec![0.0, 0.25, 0.9, 1.0, 2.0];
        let stretched_grid = lattice(&stretched.xs, &stretched.ys, &stretched.zs);
        add("stretched hex", stretched.build().unwrap(), stretched_grid);
        let mut tilted = BoxSpec::uniform(LO, HI, N, CellShape::Hex);
        tilted.jitter = 1e-8;
        tilted.seed = 3;
        add("hex tilted by 1e-8", tilted.build().unwrap(), grid.clone());
        // Pairs of hexes along x merged into one cell with two coplanar faces per side: not
        // convex-distinct, so not boxes; the other cells stay boxes.
        let hex_mesh = BoxSpec::uniform(LO, HI, N, CellShape::Hex).build().unwrap();
        let group: Vec<u32> = (0..hex_mesh.cell_count() as u32)
            .scan(0u32, |next, c| {
                let (i, j) = (c % 6, (c / 6) % 5);
                let id = if i == 1 && j == 2 { *next - 1 } else { *next };
                if !(i == 1 && j == 2) {
                    *next += 1;
                }
                Some(id)
            })
            .collect();
        add(
            "hex with merged cells",
            merge_cells(&hex_mesh, &group).unwrap(),
            grid.clone(),
        );
        add(
            "prism",
            BoxSpec::uniform(LO, HI, N, CellShape::Prism).build().unwrap(),
            grid,
        );
        let room = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/room_fire/data");
        let (mesh, _) = openfoam::read_mesh(&room, &[], &Limits::default()).expect("the shipped room-fire mesh reads");
        let (lo, hi) = mesh.bounds();
        let axis = |a: usize, step: f64| -> Vec<f64> {
            let n = ((hi[a] - lo[a]) / step).round() as usize;
            (0..=n).map(|i| lo[a] + step * i as f64).collect()
        };
        let room_grid = lattice(&axis(0, 1.0), &axis(1, 1.0), &axis(2, 1.0));
        add("room fire 1 m", mesh, room_grid);
        v
    })
}

fn case(name: &str) -> &'static Case {
    cases().iter().find(|c| c.name == name).expect("case exists")
}

/// The fast and the reference walk of one ray agree to the bit.
fn same_walk(case: &Case, o: [f64; 3], d: [f64; 3]) -> Result<(), String> {
    let Some(ray) = Ray::new(o, d) else { return Ok(()) };
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let fa = case.fast.trace(&case.mesh, &ray, &mut a);
    let fb = case.reference.trace(&case.mesh, &ray, &mut b);
    let bits = |segs: &[sightline_render::Segment]| -> Vec<(u32, u64, u64)> {
        segs.iter().map(|s| (s.cell, s.t0.to_bits(), s.t1.to_bits())).collect()
    };
    let same = match (&fa, &fb) {
        (Ok(x), Ok(y)) => {
            x.t.to_bits() == y.t.to_bits()
                && x.surface == y.surface
                && x.class == y.class
                && x.normal.map(f64::to_bits) == y.normal.map(f64::to_bits)
                && bits(&a) == bits(&b)
        }
        (Err(x), Err(y)) => x.to_string() == y.to_string(),
        _ => false,
    };
    if same {
        Ok(())
    } else {
        Err(format!(
            "{}: ray {o:?} → {d:?}: box rule {fa:?} with {} segments, reference {fb:?} with {}",
            case.name,
            a.len(),
            b.len()
        ))
    }
}

#[test]
fn box_cells_are_found_where_expected() {
    let count = |name: &str| {
        let c = case(name);
        (
            c.fast.box_cell_count(),
            c.mesh.cell_count(),
            c.reference.box_cell_count(),
        )
    };
    for name in ["hex", "stretched hex", "hex tilted by 1e-8", "room fire 1 m"] {
        let (boxes, cells, reference) = count(name);
        assert_eq!(boxes, cells, "{name}: every cell is a box");
        assert_eq!(reference, 0, "{name}: the reference has none");
    }
    let (boxes, cells, _) = count("hex with merged cells");
    assert!(boxes > 0 && boxes < cells, "merged: {boxes} boxes of {cells} cells");
    assert_eq!(count("prism").0, 0, "prisms are not boxes");
}

#[test]
fn rays_along_axes_faces_and_near_parallel_agree() {
    let tiny = [0.0, 1e-13, -1e-13, 2e-12, -2e-12, 3e-12, 1e-9, -1e-9];
    for case in cases() {
        let (lo, hi) = case.mesh.bounds();
        let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])];
        for &dir in &[
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, -1.0],
            [1.0, 1.0, 0.0],
            [1.0, -1.0, 1.0],
        ] {
            for &e in &tiny {
                for a in 0..3 {
                    let mut d = dir;
                    d[a] += e;
                    same_walk(case, centre, d).unwrap();
                    // From a lattice point (on vertices, edges and faces of cells).
                    for p in case.lattice.iter().step_by(7) {
                        let inside = (0..3).all(|k| p[k] > lo[k] && p[k] < hi[k]);
                        if inside {
                            same_walk(case, *p, d).unwrap();
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn rays_from_vertex_to_vertex_agree() {
    for case in cases() {
        let pts = &case.lattice;
        let (lo, hi) = case.mesh.bounds();
        for (i, a) in pts.iter().enumerate().step_by(3) {
            if !(0..3).all(|k| a[k] > lo[k] && a[k] < hi[k]) {
                continue;
            }
            for b in pts.iter().skip(i % 5).step_by(11) {
                let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                same_walk(case, *a, d).unwrap();
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn random_rays_agree(
        c in 0usize..6,
        u in prop::array::uniform3(0.001f64..0.999),
        d in prop::array::uniform3(-1.0f64..1.0),
    ) {
        let case = &cases()[c];
        let (lo, hi) = case.mesh.bounds();
        let o = [0, 1, 2].map(|a| lo[a] + u[a] * (hi[a] - lo[a]));
        prop_assert!(same_walk(case, o, d).is_ok(), "{}", same_walk(case, o, d).unwrap_err());
    }
}
