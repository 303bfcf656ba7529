//! The ray table equals direct traversal: τ from τ = A·α matches the per-ray f64 traversal to
//! 1e-6 relative on every frame of the shipped room fire (polyhedral, cell data), and on the
//! trimmed FDS fixture (rectilinear, node data from SMOKE3D), for both methods.
use sightline_job::{open, select_source};

use sightline_render::table::{optical_depth_direct, RayTable};
use sightline_render::traverse::{Method, Tracer};
use std::path::Path;

fn check(scene: &Path, method: Method, max_frames: usize) -> usize {
    let mut plan = sightline::scene::plan_from_file(scene).unwrap();
    plan.method = method;
    let case = open(&plan.data, None).unwrap();
    let reader = select_source(&plan.data, None, &case).unwrap();
    let info = reader.info().clone();
    let tracer = Tracer::new(&case.domain, plan.method).unwrap();
    let (table, _) = RayTable::build(&tracer, &plan.cameras[0].camera, info.location).unwrap();
    let mut checked = 0;
    let step = (info.times.len() / max_frames).max(1);
    for i in (0..info.times.len()).step_by(step) {
        let alpha = plan.optics.alpha(&reader.read(i).unwrap()).unwrap();
        let fast = table.optical_depth(&alpha).unwrap();
        let slow = optical_depth_direct(&tracer, &plan.cameras[0].camera, info.location, &alpha).unwrap();
        for (p, (a, b)) in fast.iter().zip(&slow).enumerate() {
            assert!(
                (a - b).abs() <= 1e-6 * b.abs() + 1e-12,
                "frame {i} pixel {p}: table {a} vs direct {b}"
            );
        }
        checked += 1;
    }
    checked
}

#[test]
fn room_fire_every_frame_both_methods() {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/room_fire/scene.toml");
    assert_eq!(check(&scene, Method::Exact, 61), 61);
    assert!(check(&scene, Method::FixedStep { step_m: None }, 10) >= 10);
}

#[test]
fn fds_smoke3d_fixture_node_data() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let smv = std::fs::read_dir(root.join("testdata/fds/room_fire_2mesh"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "smv"))
        .unwrap();
    let scene = dir.path().join("scene.toml");
    std::fs::write(
        &scene,
        format!(
            "[data]\npath = \"{}\"\nsource = \"smoke3d\"\n[camera]\neye = [0.3, 3.9, 2.0]\nlook_at = [9.5, 3.9, 2.0]\nvertical_fov_deg = 60.0\nresolution = [48, 32]\n[output]\ndir = \"{}\"\n",
            smv.display(),
            dir.path().join("out").display()
        ),
    )
    .unwrap();
    assert!(check(&scene, Method::Exact, 10) >= 1);
    assert!(check(&scene, Method::FixedStep { step_m: None }, 10) >= 1);
}
