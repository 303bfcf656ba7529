//! The clear scene: flat colour by surface class, floor and ceiling told apart by the way the
//! wall faces, vents painted over the surface they lie on, signs emissive, edges where the
//! geometry has one (not around a vent painted on a flat wall).
use sightline_field::{Domain, Location, MultiMesh, RectGrid, Surface, SurfaceClass, Vent};
use sightline_render::camera::{Aim, Camera, Viewport};
use sightline_render::compose::{clear_scene, Category, Palette, Sign};
use sightline_render::table::RayTable;
use sightline_render::traverse::{Method, Tracer};

#[test]
fn classes_vents_and_signs() {
    let mut grid = RectGrid::uniform("room", [0.0; 3], [10.0, 4.0, 3.0], [20, 8, 6]).unwrap();
    grid.block_box([6.0, 0.0, 0.0], [7.0, 1.0, 1.0], 0);
    let mut mm = MultiMesh::new(vec![grid], vec![Surface::new("box", SurfaceClass::Obstruction)], vec![]).unwrap();
    // A red vent on the far wall, 1 m square around (10, 3, 2).
    mm.set_vents(vec![Vent {
        name: "VENT 1.1 (GRILLE)".into(),
        min: [10.0, 2.5, 1.5],
        max: [10.0, 3.5, 2.5],
        colour: Some([1.0, 0.0, 0.0]),
    }]);
    let domain = Domain::Rectilinear(mm);
    let vp = Viewport::VerticalFov { degrees: 90.0 };
    let cam = Camera::new(
        [0.5, 2.0, 1.5],
        Aim::Direction([1.0, 0.0, 0.0]),
        [0.0, 0.0, 1.0],
        vp,
        [64, 48],
    )
    .unwrap();
    let tracer = Tracer::new(&domain, Method::Exact).unwrap();
    let (_, hits) = RayTable::build(&tracer, &cam, Location::Cell).unwrap();
    let sign = Sign {
        name: "exit".into(),
        corner: [10.0, 0.5, 2.3],
        edge_u: [0.0, 0.6, 0.0],
        edge_v: [0.0, 0.0, 0.3],
        colour: [0.0, 1.0, 0.0],
    };
    // Colours are checked without edge lines (a small sign is mostly outline at this size).
    let palette = Palette {
        edges: None,
        ..Palette::default()
    };
    let scene = clear_scene(
        &cam,
        &hits,
        domain.surfaces(),
        domain.vents(),
        &palette,
        std::slice::from_ref(&sign),
    );
    // Pixel looking at a point: the ray through direction d from the eye.
    let pixel_towards = |p: [f64; 3]| -> usize {
        (0..cam.pixel_count())
            .min_by(|&a, &b| {
                let err = |i: usize| {
                    let r = cam.ray_of_pixel(i);
                    let d = [p[0] - r.origin[0], p[1] - r.origin[1], p[2] - r.origin[2]];
                    let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                    let dot = (r.dir[0] * d[0] + r.dir[1] * d[1] + r.dir[2] * d[2]) / n;
                    1.0 - dot
                };
                err(a).total_cmp(&err(b))
            })
            .unwrap()
    };
    let vent_px = pixel_towards([10.0, 3.0, 2.0]);
    assert_eq!(scene.colour[vent_px], [1.0, 0.0, 0.0], "the vent is painted");
    let sign_px = pixel_towards([10.0, 0.8, 2.45]);
    assert_eq!(scene.category[sign_px], Category::Sign);
    assert_eq!(scene.colour[sign_px], [0.0, 1.0, 0.0]);
    assert!(scene.sign_pixels[0].contains(&sign_px));
    let floor_px = pixel_towards([3.0, 2.0, 0.0]);
    assert_eq!(scene.category[floor_px], Category::Floor);
    let ceiling_px = pixel_towards([3.0, 2.0, 3.0]);
    assert_eq!(scene.category[ceiling_px], Category::Ceiling);
    let box_px = pixel_towards([6.0, 0.5, 0.5]);
    assert_eq!(scene.category[box_px], Category::Obstruction);
    let wall_px = pixel_towards([10.0, 1.5, 1.0]);
    assert_eq!(scene.category[wall_px], Category::Wall);
    // A scene colour for the vent by name wins over the vent's own.
    let mut p2 = palette.clone();
    p2.per_vent = vec![Some([0.0, 0.0, 1.0])];
    let scene2 = clear_scene(&cam, &hits, domain.surfaces(), domain.vents(), &p2, &[]);
    assert_eq!(scene2.colour[vent_px], [0.0, 0.0, 1.0]);
    // Edges: where the geometry has one (room corners, the box), not around the painted vent.
    let edged = Palette::default();
    let edge = edged.edges.unwrap();
    let scene3 = clear_scene(&cam, &hits, domain.surfaces(), domain.vents(), &edged, &[]);
    assert!(scene.colour.iter().all(|&c| c != edge));
    assert!(scene3.colour.iter().filter(|&&c| c == edge).count() > 20);
    // Edge pixels whose point lies on the vent or within 0.1 m of its rim (the room's corners
    // are 0.5 m away).
    let around_vent = (0..cam.pixel_count()).filter(|&p| {
        scene3.colour[p] == edge && {
            let q = cam.ray_of_pixel(p).at(hits[p].t);
            q[0] > 9.99 && (2.4..=3.6).contains(&q[1]) && (1.4..=2.6).contains(&q[2])
        }
    });
    assert_eq!(around_vent.count(), 0, "a vent painted on a flat wall is not an edge");
    assert_eq!(scene3.colour[vent_px], [1.0, 0.0, 0.0], "the vent keeps its colour");
    let box_edges = (0..cam.pixel_count()).filter(|&p| {
        scene3.colour[p] == edge && {
            let r = cam.ray_of_pixel(p);
            let q = r.at(hits[p].t);
            (5.9..7.1).contains(&q[0]) && q[1] < 1.1 && q[2] < 1.1
        }
    });
    assert!(box_edges.count() > 3, "the box is outlined");
}
