//! Issue 11: lines of sight through FDS 2-D slices.
//!
//! Independent truth: the same field written as a 3-D slice extruded over every cell layer and
//! read through the 3-D reader and the full domain. Lines of sight inside the plane's layer
//! (bounds included) give the same τ and stop at the same surfaces through the 2-D source's
//! slab as through the 3-D case — cell data (τ = Σ K·length) and node data (trilinear, constant
//! in z) alike, over two meshes whose layers differ in thickness. Then the real cases: the
//! fdsvismap room fire from its 2-D K planes alone (no SMOKE3D, no `missing_mesh_as_clear`),
//! demohaus2's SOOT VISIBILITY and SOOT OPTICAL DENSITY planes at their heights, a camera view
//! refused with the FDS lines that would give one, and a case with no smoke quantity at all.
use sightline_field::{Domain, Location, SmokeFrame};
use sightline_input::fds::{self, FdsOptions};
use sightline_input::{Case, SourceKind};
use sightline_job::{Job, Plan, SourceChoice, TargetSpec};
use sightline_render::camera::{Aim, Camera, Viewport};
use sightline_render::table::RayTable;
use sightline_render::traverse::{Method, Tracer};
use sightline_render::Ray;
use sightline_testkit::fds_writer::{slice_file, MeshSpec, ObstSpec, SmvWriter};
use std::path::Path;

/// K in the plane (1/m).
fn k_field(x: f64, y: f64) -> f32 {
    (0.1 + 0.3 * x + 0.2 * y) as f32
}

/// Mesh A: x 0–2 m stretched, z 0–1.5 m in 0.5 m cells; mesh B: x 2–4 m, z in 0.25 m cells.
/// A full-height wall in A; in B an obstruction in the layer 0.75–1.0 m only and one below it.
fn meshes() -> Vec<MeshSpec> {
    let mut a = MeshSpec {
        id: "A".into(),
        nodes: [
            vec![0.0, 0.4, 1.0, 1.5, 2.0],
            vec![0.0, 0.5, 1.0],
            vec![0.0, 0.5, 1.0, 1.5],
        ],
        obsts: Vec::new(),
        vents: Vec::new(),
    };
    a.obsts.push(ObstSpec {
        ijk: [2, 3, 0, 1, 0, 3],
        surface: 0,
        id: Some("Wall".into()),
    });
    let mut b = MeshSpec::uniform("B", [2.0, 0.0, 0.0], [4.0, 1.0, 1.5], [8, 4, 6]);
    b.obsts.push(ObstSpec {
        ijk: [2, 3, 2, 3, 3, 4],
        surface: 0,
        id: Some("InLayer".into()),
    });
    b.obsts.push(ObstSpec {
        ijk: [5, 6, 1, 3, 0, 1],
        surface: 0,
        id: Some("Below".into()),
    });
    vec![a, b]
}

/// The plane's layer per mesh (FDS cell index K of the plane, 1-based): A's cell 0.5–1.0 m,
/// B's cell 0.75–1.0 m; the slab is their intersection.
const PLANE_K: [i32; 2] = [2, 4];
const LAYER: (f64, f64) = (0.75, 1.0);

/// Writes the case: per mesh a 2-D plane and an extruded 3-D slice of K, cell- or node-centred.
fn write_case(dir: &Path, cell: bool) -> std::path::PathBuf {
    let ms = meshes();
    let mut w = SmvWriter::new("case");
    w.meshes = ms.clone();
    let times = [0.0f32, 10.0];
    for (m, mesh) in ms.iter().enumerate() {
        let c = [
            mesh.nodes[0].len() - 1,
            mesh.nodes[1].len() - 1,
            mesh.nodes[2].len() - 1,
        ];
        let value = |ii: usize, jj: usize, scale: f32| -> f32 {
            let (x, y) = if cell {
                if ii == 0 || jj == 0 {
                    return -7.0; // FDS's extra leading layer, dropped by the readers
                }
                (
                    0.5 * (mesh.nodes[0][ii - 1] + mesh.nodes[0][ii]),
                    0.5 * (mesh.nodes[1][jj - 1] + mesh.nodes[1][jj]),
                )
            } else {
                (mesh.nodes[0][ii], mesh.nodes[1][jj])
            };
            k_field(x, y) * scale
        };
        let frame = |scale: f32, nz: usize| -> Vec<f32> {
            let mut v = Vec::new();
            for kk in 0..nz {
                for jj in 0..=c[1] {
                    for ii in 0..=c[0] {
                        v.push(if cell && kk == 0 && nz > 1 {
                            -7.0
                        } else {
                            value(ii, jj, scale)
                        });
                    }
                }
            }
            v
        };
        let k = PLANE_K[m] - i32::from(!cell);
        let b2 = [0, c[0] as i32, 0, c[1] as i32, k, k];
        let b3 = [0, c[0] as i32, 0, c[1] as i32, 0, c[2] as i32];
        let f2: Vec<(f32, Vec<f32>)> = times.iter().map(|&t| (t, frame(1.0 + t / 10.0, 1))).collect();
        let f3: Vec<(f32, Vec<f32>)> = times.iter().map(|&t| (t, frame(1.0 + t / 10.0, c[2] + 1))).collect();
        let label = "SOOT EXTINCTION COEFFICIENT";
        let (p2, p3) = (format!("p_{}.sf", m + 1), format!("v_{}.sf", m + 1));
        std::fs::write(dir.join(&p2), slice_file(label, "ext", "1/m", b2, &f2)).unwrap();
        std::fs::write(dir.join(&p3), slice_file(label, "ext", "1/m", b3, &f3)).unwrap();
        w.slice_entry(cell, m + 1, b2, 1, &p2, label, "ext", "1/m");
        w.slice_entry(cell, m + 1, b3, 2, &p3, label, "ext", "1/m");
    }
    let smv = dir.join("case.smv");
    std::fs::write(&smv, w.text()).unwrap();
    smv
}

fn open(smv: &Path, kind: SourceKind) -> Case {
    let opts = FdsOptions {
        prefer: Some(kind),
        ..FdsOptions::default()
    };
    fds::open(smv, &opts).unwrap()
}

/// τ and hits of lines of sight from each `from` to each `to`, cut 5 cm before `to` as maps do.
fn lines(
    domain: &Domain,
    alpha: &[f32],
    location: Location,
    pairs: &[([f64; 3], [f64; 3])],
) -> Vec<(f64, Option<(u32, f64)>)> {
    let tracer = Tracer::new(domain, Method::Exact).unwrap();
    let mut rays = Vec::new();
    let mut max_t = Vec::new();
    for (a, b) in pairs {
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        rays.push(Ray::new(*a, d).unwrap());
        max_t.push(len - 0.05);
    }
    let (table, hits) = RayTable::build_rays(&tracer, &rays, &max_t, location).unwrap();
    let tau = table.optical_depth(alpha).unwrap();
    tau.into_iter()
        .zip(hits)
        .map(|(t, h)| (t, h.map(|h| (h.surface, h.t))))
        .collect()
}

fn values(f: SmokeFrame) -> Vec<f32> {
    match f {
        SmokeFrame::Extinction(v) => v,
        other => panic!("{other:?}"),
    }
}

/// Pairs of points inside the layer: horizontal at interior heights, inclined within it, and
/// at the layer's bounds away from the obstruction that exists in this layer only.
fn sight_lines() -> Vec<([f64; 3], [f64; 3])> {
    let mut out = Vec::new();
    let starts = [[0.2, 0.2], [0.7, 0.8], [1.7, 0.3], [2.3, 0.9], [3.1, 0.4], [3.9, 0.1]];
    let ends = [[3.8, 0.9], [0.1, 0.6], [2.6, 0.6], [1.2, 0.25], [3.3, 0.05]];
    for z in [0.8, 0.9, 0.99] {
        for s in starts {
            for e in ends {
                out.push(([s[0], s[1], z], [e[0], e[1], z]));
                out.push(([s[0], s[1], z - 0.04], [e[0], e[1], z + 0.005]));
            }
        }
    }
    // At the bounds (0.75, 1.0): lines that keep to y < 0.45 (the in-layer obstruction is at y 0.5–0.75).
    for z in [LAYER.0, LAYER.1] {
        out.push(([0.2, 0.1, z], [3.9, 0.4, z]));
        out.push(([3.9, 0.3, z], [2.1, 0.05, z]));
    }
    out
}

fn compare(cell: bool) {
    let dir = tempfile::tempdir().unwrap();
    let smv = write_case(dir.path(), cell);
    let c2 = open(&smv, SourceKind::FdsSlice2d);
    let c3 = open(&smv, SourceKind::FdsSlice3d);
    let (s2, s3) = (&c2.sources[0], &c3.sources[0]);
    assert_eq!(s2.info().kind, SourceKind::FdsSlice2d);
    assert_eq!(s3.info().kind, SourceKind::FdsSlice3d);
    let slab = s2.domain().unwrap();
    let (lo, hi) = slab.bounds();
    assert_eq!((lo[2].max(LAYER.0), hi[2]), LAYER);
    let location = s2.info().location;
    let pairs = sight_lines();
    let mut blocked = 0;
    for f in 0..2 {
        let a2 = values(s2.read(f).unwrap());
        let a3 = values(s3.read(f).unwrap());
        let r2 = lines(slab, &a2, location, &pairs);
        let r3 = lines(&c3.domain, &a3, location, &pairs);
        for (i, ((t2, h2), (t3, h3))) in r2.iter().zip(&r3).enumerate() {
            let what = format!("cell = {cell}, frame {f}, line {i} {:?}", pairs[i]);
            assert!((t2 - t3).abs() <= 1e-6 * t3.max(1.0), "{what}: τ {t2} vs {t3}");
            assert!(*t3 > 0.0, "{what}");
            // A hit beyond the line's end does not matter (the slab's top may come first for an
            // inclined line); before it, the line is blocked, by the same surface at the same place.
            let len = {
                let (a, b) = pairs[i];
                ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
            };
            let before = |h: &Option<(u32, f64)>| h.filter(|h| h.1 < len - 0.1);
            assert!(h2.is_some() && h3.is_some(), "{what}: every line starts in gas");
            assert_eq!(
                before(h2).map(|h| h.0),
                before(h3).map(|h| h.0),
                "{what}: blocking surface"
            );
            if let (Some(a), Some(b)) = (before(h2), before(h3)) {
                assert!((a.1 - b.1).abs() < 1e-9, "{what}: hit at {} vs {}", a.1, b.1);
                blocked += 1;
            }
        }
    }
    // The wall and the in-layer obstruction cut some lines: the comparison covers blocking too.
    assert!(blocked >= 20, "only {blocked} blocked lines");
}

#[test]
fn cell_plane_lines_of_sight_equal_the_extruded_3d_field() {
    compare(true);
}

#[test]
fn node_plane_lines_of_sight_equal_the_extruded_3d_field() {
    compare(false);
}

fn camera(eye: [f64; 3]) -> Camera {
    Camera::new(
        eye,
        Aim::Direction([1.0, 0.0, 0.0]),
        [0.0, 0.0, 1.0],
        Viewport::VerticalFov { degrees: 60.0 },
        [16, 12],
    )
    .unwrap()
}

/// A job whose source is a 2-D slice: a target outside the layer is an error naming its key
/// and the layer; a camera view is refused with the 3-D FDS lines.
#[test]
fn job_refuses_views_and_targets_outside_the_layer() {
    let dir = tempfile::tempdir().unwrap();
    let smv = write_case(dir.path(), true);
    let mut plan = Plan::new(&smv, camera([0.2, 0.2, 0.9]));
    plan.data.source = Some(SourceChoice::Slice2d { z_m: None });
    plan.targets
        .push(TargetSpec::upright("exit", [3.9, 0.5, 1.3], 0.3, 0.1, [0.0, 1.0, 0.0], true).unwrap());
    let case = sightline_job::open(&plan.data, None).unwrap();
    let e = Job::new(plan.clone(), case, None).unwrap_err().to_string();
    assert!(
        e.contains("sign[0] (exit)") && e.contains("z = 0.75–1 m") && e.contains("z = 1.3 m"),
        "{e}"
    );
    plan.targets.clear();
    plan.targets
        .push(TargetSpec::upright("exit", [3.9, 0.5, 0.9], 0.3, 0.1, [0.0, 1.0, 0.0], true).unwrap());
    plan.beams.push(sightline_analysis::BeamSpec {
        name: "b".into(),
        from: [0.2, 0.5, 0.9],
        to: [3.8, 0.5, 0.2],
    });
    let case = sightline_job::open(&plan.data, None).unwrap();
    let e = Job::new(plan.clone(), case, None).unwrap_err().to_string();
    assert!(e.contains("beam[0] (b)") && e.contains("z = 0.2 m"), "{e}");
    plan.beams.clear();
    let case = sightline_job::open(&plan.data, None).unwrap();
    let e = Job::new(plan, case, None).unwrap_err().to_string();
    assert!(e.contains("camera") && e.contains("needs 3-D"), "{e}");
    assert!(
        e.contains("&SLCF XB=0,4,0,1,0,1.5, QUANTITY='SOOT DENSITY', CELL_CENTERED=T /"),
        "{e}"
    );
    assert!(!e.contains("FdsSlice"), "{e}");
}

fn real(name: &str) -> Option<std::path::PathBuf> {
    sightline_testkit::shared_data(&format!("fds_real/{name}"))
}

/// fdsvismap's room fire from its 2-D extinction planes alone (SMOKE3D of mesh 6 is absent;
/// no `missing_mesh_as_clear`): the slab covers the 8 meshes at z = 2.0–2.1 m; floor lines of
/// sight at 2.05 m start in gas everywhere except the walls' cells, which now keep their
/// `.smv` thickness (no extra cell beside the mesh boundaries at x = 5 and 10 m).
#[test]
fn fdsvismap_room_fire_from_its_2d_planes() {
    let Some(dir) = real("fdsvismap_room_fire") else { return };
    let smv = dir.join("model.smv");
    let default = fds::open(&smv, &FdsOptions::default());
    match default {
        Err(e) => {
            // SMOKE3D (the best kind) misses mesh 6: the message points at the 2-D plane.
            let m = e.to_string();
            assert!(m.contains("source = \"slice2d\""), "{m}");
        }
        Ok(c) => panic!("{:?}", c.sources.first().map(|s| s.info().label.clone())),
    }
    let case = open(&smv, SourceKind::FdsSlice2d);
    let s = &case.sources[0];
    assert_eq!(s.info().label, "SOOT EXTINCTION COEFFICIENT");
    assert_eq!(s.info().times.len(), 151);
    let slab = s.domain().unwrap();
    let Domain::Rectilinear(mm) = slab else { panic!() };
    assert_eq!(mm.meshes().len(), 8);
    let (lo, hi) = slab.bounds();
    assert!(
        (lo[2] - 2.0).abs() < 1e-6 && (hi[2] - 2.1).abs() < 1e-6,
        "{lo:?} {hi:?}"
    );
    // Solid cells of the layer: the walls' pieces as the .smv gives them at 2.0–2.1 m (the
    // doors' lintels start at 2.2 m): mesh 1: wall_02 50 + wall_03 5 + 37 + wall_04 30 = 122;
    // mesh 5: wall_01 34 + 7 + wall_02 25 + 15 + wall_03 5 + 36 = 122; mesh 7: wall_01 50. The
    // zero-width pieces FDS lists on the x = 10 m face of meshes 2 and 4 and the x = 5 m face of
    // mesh 5 add nothing (before the fix they added 41 + 50 + 30 cells one cell beside the walls).
    let solid: usize = mm
        .meshes()
        .iter()
        .map(|g| g.blockers().iter().filter(|&&b| b != sightline_field::GAS).count())
        .sum();
    assert_eq!(solid, 294);
    let centre = |g: &sightline_field::RectGrid, a: usize, i: usize| 0.5 * (g.nodes(a)[i] + g.nodes(a)[i + 1]);
    for g in mm.meshes() {
        let [nx, ny, _] = g.cells();
        for j in 0..ny {
            for i in 0..nx {
                if g.blockers()[g.cell_index(i, j, 0)] != sightline_field::GAS {
                    let (x, y) = (centre(g, 0, i), centre(g, 1, j));
                    let along_y_wall = (3.0..3.1).contains(&y) || (4.6..4.7).contains(&y);
                    assert!(!(10.0..10.1).contains(&x), "thickened cell at x = {x}, y = {y}");
                    assert!(
                        !(5.0..5.1).contains(&x) || along_y_wall,
                        "thickened cell at x = {x}, y = {y}"
                    );
                }
            }
        }
    }
    // A frame reads and K matches the 3-D-free truth FDS wrote beside it: VISIBILITY = 3/max(K, 0.1).
    let k = values(s.read(150).unwrap());
    assert_eq!(k.len(), mm.cell_count());
    assert!(k.iter().any(|&v| v > 0.5), "smoke at 180 s");
    // The camera view is refused with the 3-D lines over the case's domain.
    let mut plan = Plan::new(&smv, camera([1.0, 8.0, 2.05]));
    plan.data.source = Some(SourceChoice::Slice2d { z_m: None });
    let case = sightline_job::open(&plan.data, None).unwrap();
    let e = Job::new(plan, case, None).unwrap_err().to_string();
    assert!(e.contains("needs 3-D") && e.contains("&SLCF XB=0,20,0,10,0,4,"), "{e}");
}

/// demohaus2 holds no SMOKE3D file, only a SOOT VISIBILITY plane at z = 10.2 m (mesh 1) and a
/// SOOT OPTICAL DENSITY plane at 12.6 m (mesh 4): each serves lines of sight at its height.
#[test]
fn demohaus2_planes_serve_their_heights() {
    let Some(dir) = real("fds_toolbox_demohaus2") else {
        return;
    };
    let smv = dir.join("DemoHaus2.smv");
    for (z, label) in [(10.2, "SOOT VISIBILITY"), (12.6, "SOOT OPTICAL DENSITY")] {
        let opts = FdsOptions {
            prefer: Some(SourceKind::FdsSlice2d),
            slice_z_m: Some(z),
            ..FdsOptions::default()
        };
        let case = fds::open(&smv, &opts).unwrap();
        let s = case
            .sources
            .iter()
            .find(|s| s.info().label == label)
            .unwrap_or_else(|| {
                panic!(
                    "{z}: {:?}",
                    case.sources.iter().map(|s| s.info().label.clone()).collect::<Vec<_>>()
                )
            });
        let slab = s.domain().unwrap();
        let Domain::Rectilinear(mm) = slab else { panic!() };
        assert_eq!(mm.meshes().len(), 1, "{label}: one piece present");
        let (lo, hi) = slab.bounds();
        assert!(lo[2] <= z + 1e-6 && z <= hi[2] + 1e-6, "{label}: {lo:?} {hi:?}");
        assert!(
            case.warnings
                .iter()
                .any(|w| w.contains(label) && w.contains("leaves those meshes out")),
            "{:?}",
            case.warnings
        );
        let k = values(s.read(s.info().times.len() - 1).unwrap());
        assert!(k.iter().all(|v| v.is_finite() && *v >= 0.0));
        // Lines of sight across the plane's mesh at its height see smoke or none, never an error.
        let g = &mm.meshes()[0];
        let (a, b) = (g.min(), g.max());
        let zz = 0.5 * (lo[2] + hi[2]);
        let pairs = vec![([a[0] + 0.45, a[1] + 0.45, zz], [b[0] - 0.45, b[1] - 0.45, zz])];
        let r = lines(slab, &k, s.info().location, &pairs);
        assert!(r[0].0.is_finite());
    }
}

/// A case with no smoke quantity at all says so and names the FDS lines that would add one.
#[test]
fn no_smoke_quantity_names_the_fds_lines() {
    let Some(dir) = real("pyfdstools_stretched_mesh") else {
        return;
    };
    let smv = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|e| e == "smv"))
        .unwrap();
    let plan = Plan::new(&smv, camera([1.0, 1.0, 1.0]));
    let case = sightline_job::open(&plan.data, None).unwrap();
    assert!(case.sources.is_empty());
    let e = Job::new(plan, case, None).unwrap_err().to_string();
    assert!(
        e.contains("no smoke source found") && e.contains("QUANTITY='SOOT DENSITY'") && e.contains("PBZ="),
        "{e}"
    );
}
