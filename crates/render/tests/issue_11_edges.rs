//! Issue 11: edge lines only where the geometry has an edge.
//!
//! The paper's hall as FDS splits it: 30 × 30 × 10 m in two meshes stacked at z = 5 m (0.5 m
//! cells), a drop ceiling at x = 2–2.5 m, three windows (openings) on x = 30 m, each split at the
//! mesh boundary into two pieces, and the side walls covered by painted vent patches of the
//! walls' own colour. Truth: the geometry's edges as line segments (the hall's 12 edges, the
//! windows' rims, the drop ceiling's edges). Every edge pixel of the clear scene must see a point
//! within two pixel footprints of one of them; none may sit on a flat wall, window or seam.
//! Also: a ray ending exactly on a wall where it crosses a cell row or the mesh boundary reports
//! the wall's normal (the rows of dark dots came from these ties).
use sightline_field::{Domain, Location, MultiMesh, Opening, RectGrid, Surface, SurfaceClass, Vent};
use sightline_render::camera::{Aim, Camera, Viewport};
use sightline_render::compose::{clear_scene, Palette};
use sightline_render::table::RayTable;
use sightline_render::traverse::{Method, Tracer};
use sightline_render::Ray;

fn hall() -> Domain {
    let mut low = RectGrid::uniform("low", [0.0; 3], [30.0, 30.0, 5.0], [60, 60, 10]).unwrap();
    let mut high = RectGrid::uniform("high", [0.0, 0.0, 5.0], [30.0, 30.0, 10.0], [60, 60, 10]).unwrap();
    let _ = &mut low;
    high.block_box([2.0, 0.0, 7.0], [2.5, 30.0, 10.0], 0);
    let mut surfaces = vec![Surface::new("drop ceiling", SurfaceClass::Obstruction)];
    let mut openings = Vec::new();
    for yc in [7.5, 15.0, 22.5] {
        for (z0, z1) in [(4.0, 5.0), (5.0, 6.0)] {
            let s = surfaces.len() as u32;
            surfaces.push(Surface::new(format!("window {yc} {z0}"), SurfaceClass::Opening));
            openings.push(Opening {
                min: [30.0, yc - 1.0, z0],
                max: [30.0, yc + 1.0, z1],
                surface: s,
            });
        }
    }
    let mut mm = MultiMesh::new(vec![low, high], surfaces, openings).unwrap();
    // Wall patches of the wall's colour, split like FDS's exterior vents.
    let grey = Palette::default().wall;
    let mut vents = Vec::new();
    for y in [0.0, 30.0] {
        for (x0, x1) in [(0.0, 6.5), (6.5, 8.5), (8.5, 30.0)] {
            for (z0, z1) in [(0.0, 2.5), (2.5, 5.0), (5.0, 10.0)] {
                vents.push(Vent {
                    name: format!("patch {y} {x0} {z0}"),
                    min: [x0, y, z0],
                    max: [x1, y, z1],
                    colour: Some(grey),
                });
            }
        }
    }
    mm.set_vents(vents);
    Domain::Rectilinear(mm)
}

type Segment3 = ([f64; 3], [f64; 3]);

fn true_edges() -> Vec<Segment3> {
    let mut e = Vec::new();
    let (l, h) = ([0.0, 0.0, 0.0], [30.0, 30.0, 10.0]);
    // The hall's 12 edges.
    for a in 0..3 {
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        for vb in [l[b], h[b]] {
            for vc in [l[c], h[c]] {
                let mut p = [0.0; 3];
                let mut q = [0.0; 3];
                p[a] = l[a];
                q[a] = h[a];
                p[b] = vb;
                q[b] = vb;
                p[c] = vc;
                q[c] = vc;
                e.push((p, q));
            }
        }
    }
    // The windows' rims (whole windows: the seam at z = 5 m is not an edge).
    for yc in [7.5, 15.0, 22.5] {
        let (y0, y1, z0, z1) = (yc - 1.0, yc + 1.0, 4.0, 6.0);
        e.push(([30.0, y0, z0], [30.0, y1, z0]));
        e.push(([30.0, y0, z1], [30.0, y1, z1]));
        e.push(([30.0, y0, z0], [30.0, y0, z1]));
        e.push(([30.0, y1, z0], [30.0, y1, z1]));
    }
    // The drop ceiling: a box x 2–2.5, y 0–30, z 7–10.
    for x in [2.0, 2.5] {
        e.push(([x, 0.0, 7.0], [x, 30.0, 7.0]));
        e.push(([x, 0.0, 7.0], [x, 0.0, 10.0]));
        e.push(([x, 30.0, 7.0], [x, 30.0, 10.0]));
    }
    e.push(([2.0, 0.0, 7.0], [2.5, 0.0, 7.0]));
    e.push(([2.0, 30.0, 7.0], [2.5, 30.0, 7.0]));
    e
}

fn distance_to_segment(p: [f64; 3], s: &Segment3) -> f64 {
    let (a, b) = s;
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let ap = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let len2 = ab.iter().map(|x| x * x).sum::<f64>();
    let t = if len2 > 0.0 {
        ((ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let d = [ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

#[test]
fn edge_lines_only_on_geometric_edges() {
    let domain = hall();
    let (w, h) = (480, 320);
    // The paper's camera (examples/room_fire/scene.toml): eye at the centre door, 1 m viewport
    // 2.4 × 1.6 m.
    let cam = Camera::new(
        [0.5, 15.0, 2.0],
        Aim::LookAt([30.0, 15.0, 2.0]),
        [0.0, 0.0, 1.0],
        Viewport::Plane {
            distance_m: 1.0,
            width_m: 2.4,
            height_m: 1.6,
        },
        [w, h],
    )
    .unwrap();
    let tracer = Tracer::new(&domain, Method::Exact).unwrap();
    let (_, hits) = RayTable::build(&tracer, &cam, Location::Cell).unwrap();
    let palette = Palette::default();
    let edge = palette.edges.unwrap();
    let scene = clear_scene(&cam, &hits, domain.surfaces(), domain.vents(), &palette, &[]);
    let edges = true_edges();
    // One pixel spans 2.4 m / 480 at 1 m: 0.005 rad.
    let pixel = 2.4 / w as f64;
    let mut on_edges = 0;
    for (p, hit) in hits.iter().enumerate().take(cam.pixel_count()) {
        if scene.colour[p] != edge {
            continue;
        }
        let ray = cam.ray_of_pixel(p);
        let point = ray.at(hit.t);
        let near = edges
            .iter()
            .map(|s| distance_to_segment(point, s))
            .fold(f64::INFINITY, f64::min);
        assert!(
            near <= 2.5 * pixel * hit.t,
            "edge pixel ({}, {}) sees {point:?}, {near:.3} m from any edge of the geometry",
            p % w,
            p / w
        );
        on_edges += 1;
    }
    // The hall's far wall outline, the two floor and ceiling lines, windows, drop ceiling.
    assert!(on_edges > 1000, "only {on_edges} edge pixels");
    // The windows read as outside: the default opening colour is a pale sky, not magenta.
    let o = palette.opening;
    assert!(o[2] >= o[1] && o[1] >= o[0] && o[0] > 0.4, "{o:?}");
}

/// Rays that end exactly on the side wall y = 30 m where it meets a cell row (z = 3 m) or the
/// mesh boundary (z = 5 m): the hit's normal is the wall's (−y), not the row's.
#[test]
fn ties_at_a_wall_report_the_walls_normal() {
    let domain = hall();
    let tracer = Tracer::new(&domain, Method::Exact).unwrap();
    let eye = [0.5, 15.0, 2.0];
    for z in [3.0, 5.0, 6.5, 9.0] {
        for x in [4.25, 13.403_225_806_451_613, 20.0, 27.7] {
            for y in [0.0, 30.0] {
                let to = [x, y, z];
                let ray = Ray::new(eye, [to[0] - eye[0], to[1] - eye[1], to[2] - eye[2]]).unwrap();
                let mut segs = Vec::new();
                let hit = tracer.trace(&ray, &mut segs).unwrap();
                let want = if y == 0.0 { 1.0 } else { -1.0 };
                assert_eq!(
                    hit.normal,
                    [0.0, want, 0.0],
                    "towards {to:?}: hit at {:?}",
                    ray.at(hit.t)
                );
            }
        }
    }
}
