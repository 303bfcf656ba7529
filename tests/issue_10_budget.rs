//! Issue 10: budgets instead of aborts. A camera table over the memory budget is not kept:
//! every frame is traced instead, with a message giving the estimate, and τ equals the table's;
//! map points are summed over all maps before any is cast.
mod common;
use common::*;

#[test]
fn issue_10_a_table_over_the_budget_is_traced_per_frame_with_the_same_optical_depth() {
    let dir = tempfile::tempdir().unwrap();
    let scene = room_fire_scene(
        dir.path(),
        "with_table",
        "times_s = [120.0, 240.0]",
        "animation = \"none\"",
    );
    // 240 × 160 rays: a table of about 9 MB, over what a 4 MB budget leaves beside the mesh.
    let text = std::fs::read_to_string(&scene)
        .unwrap()
        .replace("resolution = [60, 40]", "resolution = [240, 160]");
    std::fs::write(&scene, text).unwrap();
    assert!(sightline(&["render", "-q", scene.to_str().unwrap()]).status.success());
    let lean = std::fs::read_to_string(&scene).unwrap().replace("with_table", "traced");
    std::fs::write(&scene, lean).unwrap();
    let o = sightline(&["render", "--memory-limit", "4M", scene.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("the ray table would need about") && err.contains("traced without a table"),
        "{err}"
    );
    let (a, b) = (dir.path().join("with_table"), dir.path().join("traced"));
    assert!(!b.join("ray_table.bin").exists() && !b.join("visibility_distance.npy").exists());
    for k in 0..2 {
        let (x, y) = (frame_f32(&a, "optical_depth", k), frame_f32(&b, "optical_depth", k));
        assert_eq!(x.len(), y.len());
        let worst = x
            .iter()
            .zip(&y)
            .map(|(p, q)| (f64::from(*p) - f64::from(*q)).abs() / f64::from(p.abs()).max(1e-3))
            .fold(0.0, f64::max);
        // The table stores f32 weights, the traced frames sum f64 ones: 1e-5 relative at most.
        assert!(worst < 1e-5, "frame {k}: worst relative difference {worst}");
    }
    assert_eq!(
        std::fs::read_to_string(a.join("frames.csv")).unwrap(),
        std::fs::read_to_string(b.join("frames.csv")).unwrap()
    );
    let o = sightline(&["render", "--memory-limit", "lots", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    // A budget the mesh itself does not fit is an error naming the budget, not an abort.
    let o = sightline(&["render", "--memory-limit", "256K", scene.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("memory budget") && err.contains("--memory-limit"), "{err}");
}

#[test]
fn issue_10_map_points_are_summed_over_all_maps() {
    let dir = tempfile::tempdir().unwrap();
    let scene = room_fire_scene(dir.path(), "out", "times_s = [60.0]", "animation = \"none\"");
    let mut text = std::fs::read_to_string(&scene).unwrap();
    text += "[[sign]]\nname = \"exit\"\ncentre = [15.0, 0.0, 2.5]\nwidth_m = 1.2\nheight_m = 0.4\nwidth_direction = [1.0, 0.0, 0.0]\n";
    for name in ["a", "b"] {
        text += &format!("[[map]]\nname = \"{name}\"\ntarget = \"exit\"\nz_m = 1.8\nspacing_m = 0.02\n");
    }
    std::fs::write(&scene, text).unwrap();
    let o = sightline(&["render", "-q", scene.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("points in all, more than 4000000"), "{err}");
    assert!(!dir.path().join("out").exists());
}
