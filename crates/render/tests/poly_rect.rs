//! A rectilinear box written as a polyhedral mesh of hexahedra gives the same optical depth
//! through the face walker as through the rectilinear exact traversal (voxel stepping).
//!
//! Truth: the rectilinear DDA, an independent algorithm. The generator numbers hex cells
//! `i + nx·(j + ny·k)` like `RectGrid`, so the same field array serves both. Tolerance 1e-9
//! relative on τ and on the hit distance; away from edges and vertices the cell sequences match.
use proptest::prelude::*;
use sightline_field::{Domain, MultiMesh, RectGrid};
use sightline_render::traverse::{Method, Tracer};
use sightline_render::{Ray, Segment};
use sightline_testkit::testmesh::{BoxSpec, CellShape};
use std::sync::OnceLock;

/// Stretched axes (non-uniform spacing).
fn axes() -> [Vec<f64>; 3] {
    [
        vec![0.0, 0.4, 0.7, 1.5, 1.6, 2.3, 3.0],
        vec![-1.0, -0.2, 0.5, 0.55, 1.5],
        vec![0.0, 0.25, 0.9, 1.0, 1.7, 2.0],
    ]
}

struct Pair {
    rect: Domain,
    poly: Domain,
    alpha: Vec<f64>,
}

fn pair() -> &'static Pair {
    static P: OnceLock<Pair> = OnceLock::new();
    P.get_or_init(|| {
        let [x, y, z] = axes();
        let grid = RectGrid::new("box", x.clone(), y.clone(), z.clone()).unwrap();
        let rect = Domain::Rectilinear(MultiMesh::new(vec![grid], vec![], vec![]).unwrap());
        let mut s = BoxSpec::uniform([0.0; 3], [1.0; 3], [1, 1, 1], CellShape::Hex);
        (s.xs, s.ys, s.zs) = (x, y, z);
        let poly = Domain::Polyhedral(s.build().unwrap());
        let n = rect.cell_count();
        assert_eq!(n, poly.cell_count());
        // A field with a different value in every cell.
        let alpha = (0..n).map(|c| 0.1 + ((c * 7919) % 101) as f64 / 37.0).collect();
        Pair { rect, poly, alpha }
    })
}

fn tau(segs: &[Segment], alpha: &[f64]) -> f64 {
    segs.iter().map(|s| alpha[s.cell as usize] * s.length()).sum()
}

/// `same_cells`: compare the cell sequences too. `in_plane`: the ray lies in a lattice plane,
/// where it belongs to the cells on either side, so only the lengths (uniform field) compare.
fn compare(o: [f64; 3], d: [f64; 3], same_cells: bool) -> Result<(), String> {
    compare_with(o, d, same_cells, false)
}

fn compare_with(o: [f64; 3], d: [f64; 3], same_cells: bool, in_plane: bool) -> Result<(), String> {
    let Some(ray) = Ray::new(o, d) else { return Ok(()) };
    let p = pair();
    let (rt, pt) = (
        Tracer::new(&p.rect, Method::Exact).unwrap(),
        Tracer::new(&p.poly, Method::Exact).unwrap(),
    );
    let (mut rs, mut ps) = (Vec::new(), Vec::new());
    let rh = rt.trace(&ray, &mut rs).map_err(|e| format!("rect {ray:?}: {e}"))?;
    let ph = pt.trace(&ray, &mut ps).map_err(|e| format!("poly {ray:?}: {e}"))?;
    let ones = vec![1.0; p.alpha.len()];
    let alpha = if in_plane { &ones } else { &p.alpha };
    let (tr, tp) = (tau(&rs, alpha), tau(&ps, alpha));
    let ok = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) + 1e-12;
    if !ok(tr, tp) || !ok(rh.t, ph.t) {
        return Err(format!(
            "{ray:?}: τ rect {tr} poly {tp}; hit rect {} poly {}",
            rh.t, ph.t
        ));
    }
    if rh.class != ph.class {
        return Err(format!("{ray:?}: class {:?} vs {:?}", rh.class, ph.class));
    }
    if same_cells {
        let (a, b): (Vec<u32>, Vec<u32>) = (rs.iter().map(|s| s.cell).collect(), ps.iter().map(|s| s.cell).collect());
        if a != b {
            return Err(format!("{ray:?}: cells {a:?} vs {b:?}"));
        }
    }
    Ok(())
}

#[test]
fn known_rays_match_the_rectilinear_walk() {
    compare([0.1, -0.9, 0.05], [1.0, 0.9, 0.8], true).unwrap();
    compare([2.9, 1.4, 1.9], [-1.0, -0.8, -0.6], true).unwrap();
    compare([1.2, 0.3, 0.95], [0.0, 0.0, 1.0], true).unwrap();
    compare([1.2, 0.3, 0.95], [1.0, 0.0, 0.0], true).unwrap();
    // Along a lattice edge: either of the four cells is right; the lengths still agree.
    compare_with([0.7, -0.2, 0.0], [0.0, 0.0, 1.0], false, true).unwrap();
    // Through node lines and nodes of the lattice (cell sequences may differ at touch points).
    compare([0.4, -0.2, 0.25], [0.3, 0.7, 0.65], false).unwrap();
    compare([0.0, -1.0, 0.0], [3.0, 2.5, 2.0], false).unwrap();
    compare([0.7, 0.5, 0.9], [1.0, 0.0, 0.0], false).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]
    #[test]
    fn random_rays_match_the_rectilinear_walk(
        o in (0.0..3.0f64, -1.0..1.5f64, 0.0..2.0f64),
        d in [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64],
    ) {
        let r = compare([o.0, o.1, o.2], d, true);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn rays_from_lattice_nodes_match(
        i in (0usize..7, 0usize..5, 0usize..6),
        d in [-2i32..=2, -2i32..=2, -2i32..=2],
    ) {
        let [x, y, z] = axes();
        // A zero direction component keeps the ray in a lattice plane through the node.
        let in_plane = d.contains(&0);
        let r = compare_with([x[i.0], y[i.1], z[i.2]], [d[0] as f64, d[1] as f64, d[2] as f64], false, in_plane);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }
}

#[test]
fn largest_difference_over_many_rays_is_below_1e_minus_9() {
    let p = pair();
    let (rt, pt) = (
        Tracer::new(&p.rect, Method::Exact).unwrap(),
        Tracer::new(&p.poly, Method::Exact).unwrap(),
    );
    let mut state = 12345u64;
    let mut u = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut worst, mut segs) = (0.0f64, 0usize);
    let (mut rs, mut ps) = (Vec::new(), Vec::new());
    for _ in 0..4000 {
        let o = [3.0 * u(), -1.0 + 2.5 * u(), 2.0 * u()];
        let ray = Ray::new(o, [u() - 0.5, u() - 0.5, u() - 0.5]).unwrap();
        rt.trace(&ray, &mut rs).unwrap();
        pt.trace(&ray, &mut ps).unwrap();
        let (a, b) = (tau(&rs, &p.alpha), tau(&ps, &p.alpha));
        worst = worst.max((a - b).abs() / a.abs().max(b.abs()).max(1e-300));
        segs += ps.len();
    }
    println!("4000 rays, {segs} segments: largest relative τ difference walker vs DDA {worst:e}");
    assert!(worst <= 1e-9, "{worst:e}");
}
