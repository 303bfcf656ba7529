//! `direct::camera_optical_depth` (one pass over a camera's pixels, the eye's cell found once)
//! against the reference path `table::optical_depth_direct` (each ray located and traced on its
//! own) and the table product, with one tester over every mesh kind and data location: for cell
//! data the same bits as the reference, for node data equal to 1e-12 relative; `trace_from`
//! gives each pixel the same segments and hit as `trace`; a camera whose eye is outside the
//! domain or inside a solid fails the same way on both paths.
use sightline_field::{Domain, Location, MultiMesh, RectGrid, Surface, SurfaceClass};
use sightline_render::camera::{Aim, Camera, Viewport};
use sightline_render::direct::camera_optical_depth;
use sightline_render::table::{optical_depth_direct, RayTable, TableError};
use sightline_render::traverse::{Method, Tracer};
use sightline_testkit::testmesh::{BoxSpec, CellShape};

const LO: [f64; 3] = [0.0, 0.0, 0.0];
const HI: [f64; 3] = [6.0, 4.0, 3.0];

fn rect() -> Domain {
    let mut g = RectGrid::uniform("room", LO, HI, [12, 8, 6]).unwrap();
    g.block_box([3.0, 1.0, 0.0], [3.5, 2.0, 2.0], 0);
    Domain::Rectilinear(
        MultiMesh::new(vec![g], vec![Surface::new("block", SurfaceClass::Obstruction)], vec![]).unwrap(),
    )
}

fn poly(shape: CellShape) -> Domain {
    Domain::Polyhedral(BoxSpec::uniform(LO, HI, [12, 8, 6], shape).build().unwrap())
}

fn camera(eye: [f64; 3]) -> Camera {
    Camera::new(
        eye,
        Aim::LookAt([5.5, 3.1, 2.2]),
        [0.0, 0.0, 1.0],
        Viewport::VerticalFov { degrees: 70.0 },
        [33, 21],
    )
    .unwrap()
}

/// A field with a different value in every sample.
fn field(n: usize) -> Vec<f32> {
    (0..n).map(|i| 0.05 + ((i * 7919) % 97) as f32 / 50.0).collect()
}

fn check(name: &str, domain: &Domain, location: Location) {
    let tracer = Tracer::new(domain, Method::Exact).unwrap();
    let alpha = field(domain.sample_count(location).unwrap());
    // Eyes inside a cell, on a cell face (x = 0.5 is a node plane) and on a cell corner.
    for eye in [[0.7, 0.9, 1.3], [0.5, 2.1, 1.1], [1.0, 2.0, 1.5]] {
        let cam = camera(eye);
        let fast = camera_optical_depth(&tracer, &cam, location, &alpha).unwrap();
        let reference = optical_depth_direct(&tracer, &cam, location, &alpha).unwrap();
        assert_eq!(fast.len(), cam.pixel_count());
        for (p, (a, b)) in fast.iter().zip(&reference).enumerate() {
            match location {
                Location::Cell => assert_eq!(a.to_bits(), b.to_bits(), "{name} eye {eye:?} pixel {p}: {a} vs {b}"),
                Location::Node => assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                    "{name} eye {eye:?} pixel {p}: {a} vs {b}"
                ),
            }
        }
        assert!(fast.iter().all(|&t| t > 0.0), "{name}: every ray crosses smoke");
        // The table's product: f32 weights, so equal to 1e-6.
        let (table, _) = RayTable::build(&tracer, &cam, location).unwrap();
        for (a, b) in fast.iter().zip(table.optical_depth(&alpha).unwrap()) {
            assert!((a - b).abs() <= 1e-6 * b.abs().max(1.0), "{name}: {a} vs table {b}");
        }
        // Per ray: the same segments and hit.
        let start = tracer.start(cam.eye());
        let (mut s1, mut s2) = (Vec::new(), Vec::new());
        for p in 0..cam.pixel_count() {
            let ray = cam.ray_of_pixel(p);
            let h1 = tracer.trace_from(&start, &ray, &mut s1).unwrap();
            let h2 = tracer.trace(&ray, &mut s2).unwrap();
            assert_eq!(s1, s2, "{name} pixel {p}");
            assert_eq!(h1, h2, "{name} pixel {p}");
        }
    }
    // An eye outside the domain (and, for the rectilinear room, inside the block) fails on both.
    let mut bad = vec![[-1.0, 2.0, 1.5]];
    if matches!(domain, Domain::Rectilinear(_)) {
        bad.push([3.2, 1.5, 1.0]);
    }
    for eye in bad {
        let cam = camera(eye);
        let a = camera_optical_depth(&tracer, &cam, location, &alpha).unwrap_err();
        let b = optical_depth_direct(&tracer, &cam, location, &alpha).unwrap_err();
        // Every pixel fails alike; which one is reported depends on the threads.
        match (a, b) {
            (TableError::Trace { source: sa, .. }, TableError::Trace { source: sb, .. }) => {
                assert_eq!(sa, sb, "{name} eye {eye:?}")
            }
            other => panic!("{name} eye {eye:?}: {other:?}"),
        }
    }
    // A frame of the wrong size.
    assert!(camera_optical_depth(&tracer, &camera([0.7, 0.9, 1.3]), location, &alpha[1..]).is_err());
}

#[test]
fn one_pass_equals_the_reference_on_every_mesh_kind() {
    check("rectilinear, cell data", &rect(), Location::Cell);
    check("rectilinear, node data", &rect(), Location::Node);
    for shape in [CellShape::Hex, CellShape::Prism, CellShape::Tet5] {
        check(&format!("polyhedral {shape:?}"), &poly(shape), Location::Cell);
    }
}
