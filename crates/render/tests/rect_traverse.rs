//! Known-answer and property tests of traversal on rectilinear grids, run over both methods
//! (exact voxel stepping and the paper's fixed step) by one shared tester.
use proptest::prelude::*;
use sightline_field::{Domain, Location, MultiMesh, Opening, RectGrid, Surface, SurfaceClass};
use sightline_render::optics::{opacity, transmission};
use sightline_render::table::{optical_depth_direct, RayTable};
use sightline_render::traverse::{Method, Tracer};
use sightline_render::{camera, Ray, Segment};

fn boxed(cells: [usize; 3], max: [f64; 3]) -> Domain {
    let g = RectGrid::uniform("m", [0.0; 3], max, cells).unwrap();
    Domain::Rectilinear(MultiMesh::new(vec![g], vec![], vec![]).unwrap())
}

fn centre_of(domain: &Domain, cell: u32) -> [f64; 3] {
    let Domain::Rectilinear(mm) = domain else {
        unreachable!()
    };
    let (m, local) = mm.mesh_of_cell(cell);
    let g = &mm.meshes()[m];
    let [nx, ny, _] = g.cells();
    let idx = [local % nx, (local / nx) % ny, local / (nx * ny)];
    [0, 1, 2].map(|a| 0.5 * (g.nodes(a)[idx[a]] + g.nodes(a)[idx[a] + 1]))
}

/// τ of one ray for a cell field given as a function of the cell centre.
fn tau(tracer: &Tracer, ray: &Ray, alpha: impl Fn([f64; 3]) -> f64) -> (f64, f64, Vec<Segment>) {
    let mut segs = Vec::new();
    let hit = tracer.trace(ray, &mut segs).unwrap();
    let t = segs
        .iter()
        .map(|s| s.length() * alpha(centre_of(tracer.domain(), s.cell)))
        .sum();
    (t, hit.t, segs)
}

/// The shared expectations every segment list must meet.
fn check_segments(segs: &[Segment], hit_t: f64, exact: bool) {
    let mut prev = 0.0;
    for s in segs {
        assert!(s.t1 >= s.t0, "segment decreasing: {s:?}");
        if exact {
            assert!(
                (s.t0 - prev).abs() <= 1e-9 * (1.0 + prev),
                "gap or overlap at {prev}: {s:?}"
            );
        } else {
            assert!(s.t0 >= prev - 1e-12, "overlap at {prev}: {s:?}");
        }
        prev = s.t1;
    }
    assert!(prev <= hit_t + 1e-9);
    let sum: f64 = segs.iter().map(Segment::length).sum();
    assert!(
        (sum - hit_t).abs() <= 1e-9 * (1.0 + hit_t),
        "lengths {sum} vs chord {hit_t}"
    );
}

fn methods() -> [Method; 2] {
    [Method::Exact, Method::FixedStep { step_m: None }]
}

#[test]
fn empty_domain_transmits_everything() {
    let d = boxed([10, 4, 3], [10.0, 4.0, 3.0]);
    for m in methods() {
        let tr = Tracer::new(&d, m).unwrap();
        let (t, _, _) = tau(&tr, &Ray::new([1.0, 2.0, 1.5], [1.0, 0.2, 0.1]).unwrap(), |_| 0.0);
        assert_eq!(t, 0.0);
        assert_eq!(opacity(t), 0.0);
    }
}

#[test]
fn uniform_box_is_the_fds_beam_detector() {
    // FDS User Guide: 71.9 mg/m³ of soot, K_m = 8700 m²/kg, 10 m path: K = 0.626 1/m, 99.81 %.
    let k = 8700.0 * 71.9e-6;
    let d = boxed([40, 4, 4], [12.0, 2.0, 2.0]);
    for m in methods() {
        let tr = Tracer::new(&d, m).unwrap();
        let (t, hit, segs) = tau(&tr, &Ray::new([2.0, 1.0, 1.0], [1.0, 0.0, 0.0]).unwrap(), |_| k);
        assert!((hit - 10.0).abs() < 1e-12);
        assert!((t - k * 10.0).abs() <= 1e-9 * k * 10.0, "{m:?}: {t}");
        assert_eq!(format!("{:.2}", 100.0 * opacity(t)), "99.81");
        check_segments(&segs, hit, m == Method::Exact);
    }
}

/// Two layers split at z = 1.5 m, seen along a tilted ray: τ = α₁L₁ + α₂L₂ from the slab chords.
#[test]
fn two_layers_along_a_tilted_ray() {
    let (a1, a2) = (0.05, 0.8);
    let d = boxed([20, 8, 6], [10.0, 4.0, 3.0]);
    let o = [0.3, 2.1, 0.4];
    let ray = Ray::new(o, [1.0, 0.1, 0.2]).unwrap();
    let dir = ray.dir;
    let t_exit = [(10.0 - o[0]) / dir[0], (4.0 - o[1]) / dir[1], (3.0 - o[2]) / dir[2]]
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    let t_layer = (1.5 - o[2]) / dir[2];
    let truth = a1 * t_layer + a2 * (t_exit - t_layer);
    let field = |c: [f64; 3]| if c[2] < 1.5 { a1 } else { a2 };
    let exact = Tracer::new(&d, Method::Exact).unwrap();
    let (t, hit, segs) = tau(&exact, &ray, field);
    assert!((hit - t_exit).abs() < 1e-12);
    assert!((t - truth).abs() <= 1e-9 * truth, "{t} vs {truth}");
    check_segments(&segs, hit, true);
    // Fixed step converges to the exact answer as the step shrinks.
    let mut last = f64::INFINITY;
    for step in [0.25, 0.05, 0.01, 0.002] {
        let tr = Tracer::new(&d, Method::FixedStep { step_m: Some(step) }).unwrap();
        let (t, hit, segs) = tau(&tr, &ray, field);
        check_segments(&segs, hit, false);
        let err = (t - truth).abs();
        assert!(err <= last + 1e-12, "step {step}: error {err} grew from {last}");
        last = err;
    }
    assert!(last < 1e-3 * truth, "fixed step did not converge: {last}");
}

#[test]
fn stretched_grid_gives_exact_lengths() {
    // z nodes stretched geometrically; α depends on the cell, so every length matters.
    let z: Vec<f64> = (0..=12)
        .map(|k| 3.0 * ((1.25f64).powi(k) - 1.0) / ((1.25f64).powi(12) - 1.0))
        .collect();
    let x: Vec<f64> = (0..=10).map(|i| i as f64).collect();
    let y: Vec<f64> = (0..=4).map(|j| j as f64).collect();
    let g = RectGrid::new("s", x, y, z.clone()).unwrap();
    assert!(g.is_stretched());
    let d = Domain::Rectilinear(MultiMesh::new(vec![g], vec![], vec![]).unwrap());
    let ray = Ray::new([0.5, 2.0, 0.01], [1.0, 0.0, 0.3]).unwrap();
    // Analytic: α = z_centre of the cell; integrate exactly per z cell from the node list.
    let tr = Tracer::new(&d, Method::Exact).unwrap();
    let (t, hit, segs) = tau(&tr, &ray, |c| 1.0 + c[2]);
    let dz = ray.dir[2];
    let t_top = (3.0 - 0.01) / dz;
    let t_side = (10.0 - 0.5) / ray.dir[0];
    let t_end = t_top.min(t_side);
    let mut truth = 0.0;
    for k in 0..12 {
        let (ta, tb) = (((z[k] - 0.01) / dz).max(0.0), ((z[k + 1] - 0.01) / dz).min(t_end));
        if tb > ta {
            truth += (tb - ta) * (1.0 + 0.5 * (z[k] + z[k + 1]));
        }
    }
    assert!((hit - t_end).abs() < 1e-12);
    assert!((t - truth).abs() <= 1e-9 * truth, "{t} vs {truth}");
    check_segments(&segs, hit, true);
}

/// A mesh split into two meshes of different resolution gives the same τ for a field that is
/// constant on the coarse cells, and the ray is continuous across the interface.
#[test]
fn two_meshes_of_different_resolution() {
    let field = |c: [f64; 3]| 0.1 + 0.05 * (c[0] / 2.0).floor() + 0.02 * (c[2] / 1.0).floor();
    let one = boxed([10, 4, 3], [20.0, 4.0, 3.0]);
    let left = RectGrid::uniform("left", [0.0; 3], [10.0, 4.0, 3.0], [5, 4, 3]).unwrap();
    let right = RectGrid::uniform("right", [10.0, 0.0, 0.0], [20.0, 4.0, 3.0], [20, 16, 12]).unwrap();
    let two = Domain::Rectilinear(MultiMesh::new(vec![left, right], vec![], vec![]).unwrap());
    for ray in [
        Ray::new([0.3, 1.1, 0.2], [1.0, 0.05, 0.1]).unwrap(),
        Ray::new([19.0, 3.3, 2.9], [-1.0, -0.1, -0.12]).unwrap(),
        Ray::new([10.0, 2.0, 1.5], [1.0, 0.0, 0.0]).unwrap(),
        Ray::new([10.0, 2.0, 1.5], [-1.0, 0.3, 0.0]).unwrap(),
    ] {
        let (t1, h1, _) = tau(&Tracer::new(&one, Method::Exact).unwrap(), &ray, field);
        let (t2, h2, segs) = tau(&Tracer::new(&two, Method::Exact).unwrap(), &ray, field);
        assert!((h1 - h2).abs() < 1e-12);
        assert!((t1 - t2).abs() <= 1e-9 * t1, "{t1} vs {t2}");
        check_segments(&segs, h2, true);
    }
}

#[test]
fn obstruction_stops_the_ray_and_openings_let_it_out() {
    let mut g = RectGrid::uniform("m", [0.0; 3], [10.0, 4.0, 3.0], [20, 8, 6]).unwrap();
    let surfaces = vec![
        Surface::new("block", SurfaceClass::Obstruction),
        Surface::new("door", SurfaceClass::Opening),
    ];
    assert_eq!(g.block_box([6.0, 1.0, 0.0], [7.0, 3.0, 2.0], 0), 2 * 4 * 4);
    let door = Opening {
        min: [10.0, 1.0, 0.0],
        max: [10.0, 3.0, 2.5],
        surface: 1,
    };
    let d = Domain::Rectilinear(MultiMesh::new(vec![g], surfaces, vec![door]).unwrap());
    for m in methods() {
        let tr = Tracer::new(&d, m).unwrap();
        let mut segs = Vec::new();
        let hit = tr
            .trace(&Ray::new([1.0, 2.0, 1.0], [1.0, 0.0, 0.0]).unwrap(), &mut segs)
            .unwrap();
        assert_eq!(hit.class, SurfaceClass::Obstruction);
        assert!((hit.t - 5.0).abs() < 1e-12);
        assert_eq!(hit.normal, [-1.0, 0.0, 0.0]);
        check_segments(&segs, hit.t, m == Method::Exact);
        let hit = tr
            .trace(&Ray::new([1.0, 2.0, 2.25], [1.0, 0.0, 0.0]).unwrap(), &mut segs)
            .unwrap();
        assert_eq!((hit.class, hit.surface), (SurfaceClass::Opening, 1));
        assert!((hit.t - 9.0).abs() < 1e-12);
        let hit = tr
            .trace(&Ray::new([1.0, 2.0, 2.75], [1.0, 0.0, 0.0]).unwrap(), &mut segs)
            .unwrap();
        assert_eq!(hit.class, SurfaceClass::Wall);
        assert!(tr
            .trace(&Ray::new([6.5, 2.0, 1.0], [1.0, 0.0, 0.0]).unwrap(), &mut segs)
            .is_err());
        assert!(tr
            .trace(&Ray::new([-1.0, 2.0, 1.0], [1.0, 0.0, 0.0]).unwrap(), &mut segs)
            .is_err());
    }
}

/// Node data: the table integrates the trilinear interpolant exactly, so a field linear in x, y
/// and z (which trilinear interpolation reproduces) gives the analytic line integral.
#[test]
fn node_data_integrates_linear_fields_exactly() {
    let z: Vec<f64> = vec![0.0, 0.4, 1.0, 1.9, 3.0];
    let g = RectGrid::new(
        "n",
        (0..=8).map(|i| i as f64 * 1.25).collect(),
        (0..=4).map(|j| j as f64).collect(),
        z,
    )
    .unwrap();
    let lin = |p: [f64; 3]| 0.2 + 0.03 * p[0] + 0.05 * p[1] + 0.11 * p[2];
    let mut alpha = vec![0f32; g.node_count()];
    for k in 0..g.nodes(2).len() {
        for j in 0..g.nodes(1).len() {
            for i in 0..g.nodes(0).len() {
                alpha[g.node_index(i, j, k)] = lin([g.nodes(0)[i], g.nodes(1)[j], g.nodes(2)[k]]) as f32;
            }
        }
    }
    let d = Domain::Rectilinear(MultiMesh::new(vec![g], vec![], vec![]).unwrap());
    let vp = camera::Viewport::Plane {
        distance_m: 1.0,
        width_m: 1.0,
        height_m: 0.8,
    };
    let cam = camera::Camera::new(
        [0.5, 2.0, 1.5],
        camera::Aim::LookAt([10.0, 2.2, 1.0]),
        [0.0, 0.0, 1.0],
        vp,
        [9, 7],
    )
    .unwrap();
    let tr = Tracer::new(&d, Method::Exact).unwrap();
    let (table, hits) = RayTable::build(&tr, &cam, Location::Node).unwrap();
    let direct = optical_depth_direct(&tr, &cam, Location::Node, &alpha).unwrap();
    let tabled = table.optical_depth(&alpha).unwrap();
    for p in 0..cam.pixel_count() {
        let ray = cam.ray_of_pixel(p);
        let l = hits[p].t;
        // ∫₀ᴸ lin(o + t d) dt = L·lin(o) + (L²/2)·(∇lin · d); α was stored as f32.
        let grad = 0.03 * ray.dir[0] + 0.05 * ray.dir[1] + 0.11 * ray.dir[2];
        let truth = l * lin(ray.origin) + 0.5 * l * l * grad;
        assert!(
            (direct[p] - truth).abs() <= 1e-6 * truth,
            "pixel {p}: {} vs {truth}",
            direct[p]
        );
        assert!((tabled[p] - direct[p]).abs() <= 1e-6 * direct[p]);
    }
}

#[test]
fn table_round_trips_and_rejects_stale_keys() {
    let d = boxed([10, 4, 3], [10.0, 4.0, 3.0]);
    let vp = camera::Viewport::VerticalFov { degrees: 50.0 };
    let cam = camera::Camera::new(
        [0.5, 2.0, 1.5],
        camera::Aim::Direction([1.0, 0.0, 0.0]),
        [0.0, 0.0, 1.0],
        vp,
        [16, 12],
    )
    .unwrap();
    let tr = Tracer::new(&d, Method::Exact).unwrap();
    let (table, _) = RayTable::build(&tr, &cam, Location::Cell).unwrap();
    let mut bytes = Vec::new();
    table.write_to(&mut bytes).unwrap();
    assert_eq!(bytes.len() as u64, table.encoded_len());
    let n = bytes.len() as u64;
    assert_eq!(RayTable::read_from(&mut bytes.as_slice(), n).unwrap(), table);
    assert!(
        RayTable::read_from(&mut &bytes[..bytes.len() - 3], n).is_err(),
        "cut short"
    );
    assert!(
        RayTable::read_from(&mut bytes.as_slice(), n - 1).is_err(),
        "longer than allowed"
    );
    let mut negative = bytes.clone();
    let last = negative.len() - 4;
    negative[last..].copy_from_slice(&(-1.0f32).to_le_bytes());
    assert!(
        RayTable::read_from(&mut negative.as_slice(), n).is_err(),
        "a negative weight"
    );
}

fn grid_strategy() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    let axis = || {
        prop::collection::vec(0.05f64..2.0, 1..8).prop_map(|w| {
            let mut n = vec![0.0];
            for x in w {
                n.push(n.last().unwrap() + x);
            }
            n
        })
    };
    (axis(), axis(), axis())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    /// Segments are contiguous, increasing, sum to the chord through the box, and in a uniform
    /// medium the transmission from the segments is Bouguer's exp(−α·chord) of the analytic chord.
    #[test]
    fn segments_tile_the_chord((x, y, z) in grid_strategy(), o in prop::array::uniform3(0.0f64..1.0),
                               d in prop::array::uniform3(-1.0f64..1.0), snap in 0usize..4) {
        let g = RectGrid::new("p", x.clone(), y.clone(), z.clone()).unwrap();
        let (lo, hi) = (g.min(), g.max());
        let mut origin = [0, 1, 2].map(|a| lo[a] + o[a] * (hi[a] - lo[a]));
        // Sometimes start exactly on a node plane, to exercise ties.
        if snap < 3 { origin[snap] = [&x, &y, &z][snap][[&x, &y, &z][snap].len() / 2]; }
        let mut dir = d;
        if snap == 1 { dir[2] = 0.0; }
        prop_assume!(dir.iter().map(|c| c * c).sum::<f64>() > 1e-6);
        let ray = Ray::new(origin, dir).unwrap();
        let dom = Domain::Rectilinear(MultiMesh::new(vec![g], vec![], vec![]).unwrap());
        let tr = Tracer::new(&dom, Method::Exact).unwrap();
        let mut segs = Vec::new();
        let hit = tr.trace(&ray, &mut segs).unwrap();
        let chord = [0, 1, 2].iter().filter(|&&a| ray.dir[a] != 0.0).map(|&a| {
            let bound = if ray.dir[a] > 0.0 { hi[a] } else { lo[a] };
            (bound - origin[a]) / ray.dir[a]
        }).fold(f64::INFINITY, f64::min);
        prop_assert!((hit.t - chord).abs() <= 1e-9 * (1.0 + chord));
        check_segments(&segs, hit.t, true);
        let alpha = 0.3;
        let tau = segs.iter().map(|s| s.length() * alpha).sum::<f64>();
        let want = (-alpha * chord).exp();
        prop_assert!(
            (transmission(tau) - want).abs() <= 1e-9 * want,
            "T = {} from the segments, exp(-α·chord) = {want}", transmission(tau)
        );
    }

    /// Issue 9: the transmission of a ray split at an interior point is the product of the
    /// transmissions of its two parts, the second traced afresh from the split point, in a
    /// medium whose α differs from cell to cell (a restart sees the same cells with the same
    /// lengths as the continuing ray). Also τ₂ and the hit distance of the second part add up.
    #[test]
    fn issue_9_split_ray_transmission_is_the_product_of_its_parts(
        (x, y, z) in grid_strategy(), o in prop::array::uniform3(0.0f64..1.0),
        d in prop::array::uniform3(-1.0f64..1.0), frac in 0.05f64..0.95) {
        prop_assume!(d.iter().map(|c| c * c).sum::<f64>() > 1e-6);
        let g = RectGrid::new("p", x, y, z).unwrap();
        let (lo, hi) = (g.min(), g.max());
        let origin = [0, 1, 2].map(|a| lo[a] + o[a] * (hi[a] - lo[a]));
        let dom = Domain::Rectilinear(MultiMesh::new(vec![g], vec![], vec![]).unwrap());
        let tr = Tracer::new(&dom, Method::Exact).unwrap();
        // α from 0.05 to 1.25 1/m, scrambled over the cell ids.
        let alpha = |cell: u32| 0.05 + 0.1 * ((cell as u64 * 7919 + 3) % 13) as f64;
        let ray = Ray::new(origin, d).unwrap();
        let (mut full, mut rest) = (Vec::new(), Vec::new());
        let hit = tr.trace(&ray, &mut full).unwrap();
        // An origin on the boundary, leaving at once, has no interior point to split at.
        prop_assume!(hit.t > 1e-6);
        let s = frac * hit.t;
        let tau_full: f64 = full.iter().map(|g| g.length() * alpha(g.cell)).sum();
        // First part: the full ray's segments cut at s.
        let tau_a: f64 = full
            .iter()
            .map(|g| (g.t1.min(s) - g.t0).max(0.0) * alpha(g.cell))
            .sum();
        // Second part: a new ray from the split point, same direction.
        let second = Ray::new(ray.at(s), ray.dir).unwrap();
        let hit_b = tr.trace(&second, &mut rest).unwrap();
        check_segments(&rest, hit_b.t, true);
        prop_assert!((s + hit_b.t - hit.t).abs() <= 1e-9 * (1.0 + hit.t), "{s} + {} vs {}", hit_b.t, hit.t);
        let tau_b: f64 = rest.iter().map(|g| g.length() * alpha(g.cell)).sum();
        prop_assert!(tau_b > 0.0 && tau_a > 0.0);
        let (t_full, t_parts) = (transmission(tau_full), transmission(tau_a) * transmission(tau_b));
        prop_assert!(
            (t_full - t_parts).abs() <= 1e-9 * t_full,
            "T = {t_full} whole, {t_parts} = {} · {} in parts (split at {s} of {})",
            transmission(tau_a), transmission(tau_b), hit.t
        );
    }
}
