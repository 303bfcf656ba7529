//! Exact polyhedral walker against analytic truth on generated box meshes (hexahedra, wedges,
//! 5- and 6-tetrahedra splits, jittered meshes with warped faces).
//!
//! Truth: the box chord from the ray-box slab formula, per-layer chord lengths for fields layered
//! in z, the box side a ray leaves by. Tolerance: 1e-9 relative (plus 1e-12 m absolute).
use proptest::prelude::*;
use sightline_field::{Domain, PolyMesh, SurfaceClass};
use sightline_render::traverse::cell_walk::CellWalker;
use sightline_render::traverse::{Method, TraceError, Tracer};
use sightline_render::{Hit, Ray, Segment};
use sightline_testkit::testmesh::{box_exit, slab_length, BoxSpec, CellShape};
use std::sync::OnceLock;

const LO: [f64; 3] = [0.0, 0.0, 0.0];
const HI: [f64; 3] = [3.0, 2.5, 2.0];
const N: [usize; 3] = [6, 5, 4];
const SHAPES: [CellShape; 4] = [CellShape::Hex, CellShape::Prism, CellShape::Tet5, CellShape::Tet6];

struct Case {
    name: &'static str,
    mesh: PolyMesh,
    walker: CellWalker,
}

fn spec(shape: CellShape, jitter: f64) -> BoxSpec {
    let mut s = BoxSpec::uniform(LO, HI, N, shape);
    s.jitter = jitter;
    s.seed = 7;
    s
}

fn cases() -> &'static [Case] {
    static CASES: OnceLock<Vec<Case>> = OnceLock::new();
    CASES.get_or_init(|| {
        let mut v = Vec::new();
        let mut add = |name, s: BoxSpec| {
            let mesh = s.build().expect("mesh builds");
            let walker = CellWalker::new(&mesh);
            v.push(Case { name, mesh, walker });
        };
        add("hex", spec(CellShape::Hex, 0.0));
        add("prism", spec(CellShape::Prism, 0.0));
        add("tet5", spec(CellShape::Tet5, 0.0));
        add("tet6", spec(CellShape::Tet6, 0.0));
        add("hex-jittered", spec(CellShape::Hex, 0.2));
        add("tet6-jittered", spec(CellShape::Tet6, 0.15));
        v
    })
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) + 1e-12
}

/// Checks the segment invariants and returns the summed length.
fn check_segments(name: &str, ray: &Ray, segs: &[Segment], hit: &Hit) -> Result<f64, String> {
    let mut t = 0.0;
    let mut sum = 0.0;
    for (i, s) in segs.iter().enumerate() {
        if s.t0 != t {
            return Err(format!("{name} {ray:?}: segment {i} starts at {} after {t}", s.t0));
        }
        if s.t1.partial_cmp(&s.t0) != Some(std::cmp::Ordering::Greater) {
            return Err(format!("{name} {ray:?}: segment {i} is empty or reversed {s:?}"));
        }
        sum += s.length();
        t = s.t1;
    }
    if (segs.is_empty() && hit.t != 0.0) || (!segs.is_empty() && t != hit.t) {
        return Err(format!("{name} {ray:?}: segments end at {t}, hit at {}", hit.t));
    }
    Ok(sum)
}

/// Midpoint of every segment lies in its cell (face half-spaces, 1e-9 m), for convex meshes.
fn check_midpoints(mesh: &PolyMesh, ray: &Ray, segs: &[Segment]) -> Result<(), String> {
    for s in segs {
        let p = ray.at(0.5 * (s.t0 + s.t1));
        for &f in mesh.cell_faces(s.cell as usize) {
            let (c, a) = mesh.face_centre_and_area(f as usize);
            let sign = if mesh.owner()[f as usize] == s.cell { 1.0 } else { -1.0 };
            let m = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            let dist = sign * ((p[0] - c[0]) * a[0] + (p[1] - c[1]) * a[1] + (p[2] - c[2]) * a[2]) / m;
            if dist > 1e-9 {
                return Err(format!(
                    "{ray:?}: midpoint {p:?} of {s:?} is {dist:e} m outside its cell"
                ));
            }
        }
    }
    Ok(())
}

/// Walks `ray` in every case and checks chord, segments, hit side and normal against the box.
fn check_ray(o: [f64; 3], d: [f64; 3]) -> Result<(), String> {
    let Some(ray) = Ray::new(o, d) else { return Ok(()) };
    let (chord, sides) = box_exit(LO, HI, ray.origin, ray.dir).expect("nonzero direction");
    let mut segs = Vec::new();
    for case in cases() {
        segs.clear();
        let hit = case
            .walker
            .trace(&case.mesh, &ray, &mut segs)
            .map_err(|e| format!("{} {ray:?}: {e}", case.name))?;
        let sum = check_segments(case.name, &ray, &segs, &hit)?;
        if !close(sum, chord, 1e-9) || !close(hit.t, chord, 1e-9) {
            return Err(format!(
                "{} {ray:?}: lengths {sum} / hit {} vs chord {chord}",
                case.name, hit.t
            ));
        }
        if !sides.contains(&(hit.surface as usize)) {
            return Err(format!(
                "{} {ray:?}: hit side {} but the ray leaves by {sides:?}",
                case.name, hit.surface
            ));
        }
        let s = hit.surface as usize;
        let mut want = [0.0; 3];
        want[s / 2] = if s.is_multiple_of(2) { 1.0 } else { -1.0 };
        if (0..3).any(|a| (hit.normal[a] - want[a]).abs() > 1e-9) {
            return Err(format!(
                "{} {ray:?}: normal {:?}, expected {want:?}",
                case.name, hit.normal
            ));
        }
        if hit.class != SurfaceClass::Wall {
            return Err(format!("{}: class {:?}", case.name, hit.class));
        }
        if !case.name.contains("jittered") {
            check_midpoints(&case.mesh, &ray, &segs).map_err(|e| format!("{}: {e}", case.name))?;
        }
    }
    Ok(())
}

#[test]
fn meshes_have_expected_cells_and_warped_faces_where_jittered() {
    let counts: Vec<(&str, usize, usize)> = cases()
        .iter()
        .map(|c| (c.name, c.mesh.cell_count(), c.walker.convex_cell_count()))
        .collect();
    let lattice = N[0] * N[1] * N[2];
    assert_eq!(counts[0].1, lattice);
    assert_eq!(counts[1].1, 2 * lattice);
    assert_eq!(counts[2].1, 5 * lattice);
    assert_eq!(counts[3].1, 6 * lattice);
    for c in &counts[..4] {
        assert_eq!(c.1, c.2, "{}: every cell is convex with planar faces", c.0);
    }
    // Jittered hexes have warped faces: those cells take the triangle path.
    assert!(counts[4].2 < counts[4].1 / 2, "{counts:?}");
    // Volumes add up to the box.
    for c in cases() {
        let v: f64 = c.mesh.cell_volumes().iter().sum();
        assert!(close(v, 15.0, 1e-12), "{}: volume {v}", c.name);
    }
}

#[test]
fn uniform_field_gives_alpha_times_chord() {
    let alpha = 0.37;
    let rays = [
        ([0.3, 0.4, 0.5], [1.0, 0.2, 0.1]),
        ([2.9, 2.4, 1.9], [-1.0, -0.7, -0.3]),
        ([1.5, 1.25, 1.0], [0.0, 0.0, 1.0]),
        ([1.5, 1.25, 1.0], [0.3, -0.8, 0.52]),
    ];
    for (o, d) in rays {
        let ray = Ray::new(o, d).unwrap();
        let (chord, _) = box_exit(LO, HI, ray.origin, ray.dir).unwrap();
        for case in cases() {
            let mut segs = Vec::new();
            case.walker.trace(&case.mesh, &ray, &mut segs).unwrap();
            let tau: f64 = segs.iter().map(|s| alpha * s.length()).sum();
            assert!(
                close(tau, alpha * chord, 1e-9),
                "{}: τ {tau} vs {}",
                case.name,
                alpha * chord
            );
        }
    }
}

#[test]
fn layered_field_matches_per_layer_chords() {
    // Non-uniform layers in z; α per layer; cells take their layer from their centre.
    let zs = [0.0, 0.3, 0.45, 1.1, 1.6, 2.0];
    let alpha = [0.1, 2.0, 0.5, 1.3, 0.05];
    let mut base = BoxSpec::uniform(LO, HI, N, CellShape::Hex);
    base.zs = zs.to_vec();
    let rays = [
        ([0.2, 0.3, 0.1], [1.0, 0.8, 0.6]),
        ([2.8, 2.2, 1.95], [-0.5, -0.4, -1.0]),
        ([1.0, 1.0, 0.3], [0.3, 0.2, 1.0]),
        ([1.7, 0.2, 1.6], [0.1, 1.0, -0.25]),
        ([0.5, 2.4, 0.46], [1.0, -0.3, 0.0]),
    ];
    for shape in SHAPES {
        let mut s = base.clone();
        s.shape = shape;
        let mesh = s.build().unwrap();
        let walker = CellWalker::new(&mesh);
        let layer = |c: u32| {
            let z = mesh.cell_centres()[c as usize][2];
            zs.windows(2).position(|w| z > w[0] && z < w[1]).unwrap()
        };
        for (o, d) in rays {
            let ray = Ray::new(o, d).unwrap();
            let (chord, _) = box_exit(LO, HI, ray.origin, ray.dir).unwrap();
            let truth: f64 = (0..alpha.len())
                .map(|k| alpha[k] * slab_length(ray.origin, ray.dir, chord, zs[k], zs[k + 1]))
                .sum();
            let mut segs = Vec::new();
            walker.trace(&mesh, &ray, &mut segs).unwrap();
            let tau: f64 = segs.iter().map(|s| alpha[layer(s.cell)] * s.length()).sum();
            assert!(close(tau, truth, 1e-9), "{shape:?} {ray:?}: τ {tau} vs {truth}");
        }
        // Along the interface z = 0.45 between layers 1 and 2 the ray belongs to either one.
        let ray = Ray::new([0.5, 2.4, 0.45], [1.0, -0.3, 0.0]).unwrap();
        let (chord, _) = box_exit(LO, HI, ray.origin, ray.dir).unwrap();
        let mut segs = Vec::new();
        walker.trace(&mesh, &ray, &mut segs).unwrap();
        let sum: f64 = segs.iter().map(|s| s.length()).sum();
        let tau: f64 = segs.iter().map(|s| alpha[layer(s.cell)] * s.length()).sum();
        assert!(close(sum, chord, 1e-9), "{shape:?}: {sum} vs {chord}");
        assert!(
            tau >= alpha[2] * chord * (1.0 - 1e-9) && tau <= alpha[1] * chord * (1.0 + 1e-9),
            "{shape:?}: τ {tau} not between the two layers' {} and {}",
            alpha[2] * chord,
            alpha[1] * chord
        );
    }
}

#[test]
fn special_rays_through_edges_vertices_and_along_faces() {
    let (dx, dy, dz) = (0.5, 0.5, 0.5);
    let mut rays: Vec<([f64; 3], [f64; 3])> = Vec::new();
    // Axis-aligned, from lattice points, lattice edges and face centres, both ways.
    for o in [
        [1.0, 1.0, 1.0],
        [1.0, 1.25, 1.0],
        [1.25, 1.0, 0.75],
        [0.0, 0.0, 0.0],
        [1.5, 0.0, 2.0],
    ] {
        for a in 0..3 {
            for s in [-1.0, 1.0] {
                let mut d = [0.0; 3];
                d[a] = s;
                rays.push((o, d));
            }
        }
    }
    // Lattice diagonals through vertices and edges, from a vertex, and along faces.
    for o in [[0.0, 0.0, 0.0], [1.0, 0.5, 0.5], [0.5, 0.5, 0.0], [3.0, 2.5, 2.0]] {
        for d in [
            [dx, dy, dz],
            [dx, dy, 0.0],
            [dx, 0.0, dz],
            [0.0, dy, dz],
            [-dx, dy, dz],
            [dx, -dy, 0.0],
            [-dx, -dy, -dz],
            [2.0 * dx, dy, 0.0],
            [2.0 * dx, dy, dz],
        ] {
            rays.push((o, d));
        }
    }
    // Along the floor and the walls (rays lying in boundary faces).
    rays.push(([0.1, 0.7, 0.0], [1.0, 0.3, 0.0]));
    rays.push(([0.0, 0.7, 0.3], [0.0, 1.0, 0.4]));
    rays.push(([0.0, 0.0, 0.3], [0.0, 0.0, 1.0]));
    for (o, d) in rays {
        check_ray(o, d).unwrap();
    }
}

#[test]
fn ray_through_a_vertex_shared_by_many_tets_neither_leaks_nor_stalls() {
    // Interior lattice vertex (1.5, 1.0, 1.0): 24 tets of the Kuhn split and 8..12 of the
    // 5-split meet there; aim rays at it from many origins.
    let v = [1.5, 1.0, 1.0];
    let mut n = 0;
    for i in 0..7 {
        for j in 0..6 {
            for k in 0..5 {
                let o = [0.05 + 0.48 * i as f64, 0.05 + 0.48 * j as f64, 0.05 + 0.48 * k as f64];
                let d = [v[0] - o[0], v[1] - o[1], v[2] - o[2]];
                if d.iter().all(|c| c.abs() < 1e-9) {
                    continue;
                }
                check_ray(o, d).unwrap();
                // And rays starting exactly at the vertex.
                check_ray(v, d).unwrap();
                n += 1;
            }
        }
    }
    assert!(n > 200);
}

#[test]
fn eye_outside_is_outside_domain_and_openings_let_the_ray_out() {
    let case = &cases()[3];
    let ray = Ray::new([-0.1, 1.0, 1.0], [1.0, 0.0, 0.0]).unwrap();
    let mut segs = Vec::new();
    let e = case.walker.trace(&case.mesh, &ray, &mut segs).unwrap_err();
    assert!(matches!(e, TraceError::OutsideDomain(_)), "{e}");
    let ray = Ray::new([1.0, 1.0, 2.0001], [0.0, 0.0, -1.0]).unwrap();
    assert!(matches!(
        case.walker.trace(&case.mesh, &ray, &mut segs),
        Err(TraceError::OutsideDomain(_))
    ));

    let mut s = spec(CellShape::Tet5, 0.0);
    s.classes[1] = SurfaceClass::Opening;
    let mesh = s.build().unwrap();
    let walker = CellWalker::new(&mesh);
    let ray = Ray::new([0.2, 1.1, 0.7], [1.0, 0.1, 0.05]).unwrap();
    let hit = walker.trace(&mesh, &ray, &mut segs).unwrap();
    assert_eq!(hit.class, SurfaceClass::Opening);
    assert_eq!(hit.surface, 1);
    assert_eq!(mesh.surfaces()[1].name, "xmax");
    assert!(close(hit.t, box_exit(LO, HI, ray.origin, ray.dir).unwrap().0, 1e-9));
    // Eye on a wall looking out: stops at once.
    let ray = Ray::new([0.0, 1.1, 0.7], [-1.0, 0.0, 0.0]).unwrap();
    segs.clear();
    let hit = walker.trace(&mesh, &ray, &mut segs).unwrap();
    assert_eq!((hit.t, hit.surface, segs.len()), (0.0, 0, 0));
}

#[test]
fn tracer_exact_on_a_polyhedral_domain_uses_the_walker() {
    let mesh = spec(CellShape::Prism, 0.0).build().unwrap();
    let domain = Domain::Polyhedral(mesh);
    let tracer = Tracer::new(&domain, Method::Exact).unwrap();
    let ray = Ray::new([0.3, 0.3, 0.3], [1.0, 1.0, 1.0]).unwrap();
    let mut segs = vec![Segment {
        cell: 99,
        t0: 0.0,
        t1: 1.0,
    }];
    let hit = tracer.trace(&ray, &mut segs).unwrap();
    assert!(close(hit.t, 1.7_f64 * 3f64.sqrt(), 1e-12), "{}", hit.t);
    let sum: f64 = segs.iter().map(|s| s.length()).sum();
    assert!(close(sum, hit.t, 1e-12));
    assert_eq!(tracer.step(), None);
}

fn coord(lo: f64, hi: f64, step: f64) -> impl Strategy<Value = f64> {
    let n = ((hi - lo) / step).round() as i32;
    prop_oneof![
        3 => lo..=hi,
        1 => (0..=n).prop_map(move |i| lo + step * i as f64),
        1 => (0..n).prop_map(move |i| lo + step * (i as f64 + 0.5)),
    ]
}

fn direction() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        3 => [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64],
        1 => [-1i32..=1, -1i32..=1, -1i32..=1].prop_map(|v| [v[0] as f64, v[1] as f64, v[2] as f64]),
        1 => [-2i32..=2, -2i32..=2, -2i32..=2].prop_map(|v| [v[0] as f64, v[1] as f64, v[2] as f64]),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]
    #[test]
    fn lengths_sum_to_the_chord_for_any_ray_from_inside(
        o in (coord(LO[0], HI[0], 0.5), coord(LO[1], HI[1], 0.5), coord(LO[2], HI[2], 0.5)),
        d in direction(),
    ) {
        let r = check_ray([o.0, o.1, o.2], d);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn rays_aimed_at_lattice_vertices_and_edges(
        o in (LO[0]..=HI[0], LO[1]..=HI[1], LO[2]..=HI[2]),
        v in (0i32..=6, 0i32..=5, 0i32..=4, 0i32..=1),
    ) {
        // Target: a lattice vertex, or the midpoint of a lattice edge along x.
        let target = [0.5 * v.0 as f64 + 0.25 * v.3 as f64, 0.5 * v.1 as f64, 0.5 * v.2 as f64];
        let d = [target[0] - o.0, target[1] - o.1, target[2] - o.2];
        let r = check_ray([o.0, o.1, o.2], d);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }
}

/// Walks one ray in one case; checks segments and the chord.
fn check_ray_in(case: &Case, o: [f64; 3], d: [f64; 3]) -> Result<(), String> {
    let Some(ray) = Ray::new(o, d) else { return Ok(()) };
    let (chord, _) = box_exit(LO, HI, ray.origin, ray.dir).expect("nonzero direction");
    let mut segs = Vec::new();
    let hit = case
        .walker
        .trace(&case.mesh, &ray, &mut segs)
        .map_err(|e| format!("{} {ray:?}: {e}", case.name))?;
    let sum = check_segments(case.name, &ray, &segs, &hit)?;
    if !close(sum, chord, 1e-9) || !close(hit.t, chord, 1e-9) {
        return Err(format!(
            "{} {ray:?}: lengths {sum} / hit {} vs chord {chord}",
            case.name, hit.t
        ));
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]
    /// From one mesh point towards another (through two vertices, often along edges), on every
    /// mesh including the jittered ones whose vertices are off the lattice.
    #[test]
    fn rays_from_vertex_to_vertex(a in 0usize..210, b in 0usize..210, mid in proptest::bool::ANY) {
        for case in cases() {
            let p = case.mesh.points();
            let (pa, pb) = (p[a % p.len()], p[b % p.len()]);
            let d = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
            // Either start at vertex a, or start between a and b so the ray crosses b.
            let o = if mid { [pa[0] + 0.5 * d[0], pa[1] + 0.5 * d[1], pa[2] + 0.5 * d[2]] } else { pa };
            let r = check_ray_in(case, o, d);
            prop_assert!(r.is_ok(), "{}", r.unwrap_err());
        }
    }
}

#[test]
fn nearly_planar_faces_take_the_fast_path_and_still_sum_to_the_chord() {
    // Interior nodes moved by 1e-8 of a cell, like a mesh written with 8 significant digits.
    for shape in [CellShape::Hex, CellShape::Prism] {
        let mesh = spec(shape, 1e-8).build().unwrap();
        let walker = CellWalker::new(&mesh);
        assert_eq!(walker.convex_cell_count(), mesh.cell_count(), "{shape:?}");
        for (o, d) in [
            ([0.3, 0.4, 0.5], [1.0, 0.7, 0.3]),
            ([1.0, 1.0, 1.0], [-1.0, -1.0, -1.0]),
        ] {
            let ray = Ray::new(o, d).unwrap();
            let mut segs = Vec::new();
            let hit = walker.trace(&mesh, &ray, &mut segs).unwrap();
            let (chord, _) = box_exit(LO, HI, ray.origin, ray.dir).unwrap();
            let sum: f64 = segs.iter().map(|s| s.length()).sum();
            assert!(
                close(sum, chord, 1e-9) && close(hit.t, chord, 1e-9),
                "{shape:?}: {sum} vs {chord}"
            );
        }
    }
}

#[test]
fn walker_and_marcher_can_be_shared_across_threads() {
    fn shared<T: Send + Sync>() {}
    shared::<CellWalker>();
    shared::<sightline_render::traverse::poly_march::PolyMarcher>();
}
