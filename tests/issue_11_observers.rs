//! Issue 11: beams (FDS's PATH OBSCURATION), signs that face one way, maps of several signs,
//! times of loss and routes, against analytic answers in fields whose line integrals are known
//! in closed form (uniform K; K constant per z layer across two meshes; K growing in time).
mod common;
use common::MeshKind;
use sightline::render_case;
use sightline_field::{Domain, Location, MultiMesh, RectGrid, SmokeFrame, SmokeQuantity, Surface, SurfaceClass};
use sightline_job::{Job, Plan};
use std::path::Path;

fn plan(text: &str, dir: &Path) -> Plan {
    sightline::scene::plan_from_str(text, &dir.join("scene.toml")).unwrap()
}

/// The 20 × 4 × 3 m box of the map tests with its partition (x 10–10.5, y 0–1 m).
fn partition_box(alpha_at: impl Fn(usize) -> f32 + Send + Sync + 'static, times: Vec<f64>) -> sightline_input::Case {
    let partition = common::Solid {
        name: "partition",
        min: [10.0, 0.0, 0.0],
        max: [10.5, 1.0, 3.0],
    };
    let domain = common::box_domain(MeshKind::Rect, [0.0; 3], [20.0, 4.0, 3.0], [40, 8, 6], &[partition]);
    let cells = domain.cell_count();
    common::synthetic_case_in(
        domain,
        Location::Cell,
        SmokeQuantity::Extinction,
        times,
        vec![],
        move |i| SmokeFrame::Extinction(vec![alpha_at(i); cells]),
    )
}

const CAMERA: &str = "[camera]\neye = [1.0, 2.0, 1.5]\ndirection = [1.0, 0.0, 0.0]\nresolution = [8, 6]\n";

fn header(dir: &Path) -> String {
    format!(
        "[data]\npath = \"{d}/input/none.smv\"\n{CAMERA}[output]\ndir = \"{d}/out\"\nanimation = \"none\"\n",
        d = dir.display()
    )
}

#[test]
fn beams_in_uniform_smoke_end_on_walls_and_stop_at_a_partition() {
    let dir = tempfile::tempdir().unwrap();
    let alpha = 0.25f32;
    let text = format!(
        r#"{h}
[[beam]]
name = "open"
from = [1.0, 2.0, 1.5]
to = [19.0, 3.0, 2.5]
[[beam]]
name = "wall to wall"
from = [0.0, 2.5, 1.0]
to = [20.0, 2.5, 1.0]
[[beam]]
name = "through the partition"
from = [15.0, 0.5, 1.5]
to = [5.0, 0.5, 1.5]
[[beam]]
name = "onto the partition face"
from = [2.0, 0.5, 1.5]
to = [10.0, 0.5, 1.5]
"#,
        h = header(dir.path())
    );
    let p = plan(&text, dir.path());
    let job = Job::new(p.clone(), partition_box(move |_| alpha, vec![0.0]), None).unwrap();
    let f = job.frame(0).unwrap();
    let a = f64::from(alpha);
    let open_len = (18.0f64 * 18.0 + 1.0 + 1.0).sqrt();
    let want = [
        (open_len, a * open_len, false),
        (20.0, a * 20.0, false),
        // Descending x: stops at the partition's face x = 10.5, 4.5 m from `from`.
        (10.0, a * 4.5, true),
        // Ends on the partition's face: not blocked.
        (8.0, a * 8.0, false),
    ];
    for (b, (len, tau, blocked)) in f.beams.iter().zip(want) {
        assert!((b.length_m - len).abs() < 1e-9, "{b:?}");
        assert!((b.optical_depth - tau).abs() < 1e-5 * tau, "{b:?} vs τ {tau}");
        assert_eq!(b.blocked, blocked, "{b:?}");
        assert!((b.transmission - (-b.optical_depth).exp()).abs() < 1e-12);
        assert!((b.obscuration_percent - 100.0 * (1.0 - (-b.optical_depth).exp())).abs() < 1e-9);
    }

    // The folder's beams.csv has FDS's columns and the same numbers.
    render_case(&p, partition_box(move |_| alpha, vec![0.0]), true).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("out/beams.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "frame,time_s,name,length_m,optical_depth,transmission,obscuration_percent,blocked"
    );
    let third: Vec<&str> = lines.nth(2).unwrap().split(',').collect();
    assert_eq!(third[2], "through the partition");
    assert!((third[4].parse::<f64>().unwrap() - a * 4.5).abs() < 1e-5);
    assert_eq!(third[7], "true");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("out/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["beams"][2]["blocked"], true);
    assert_eq!(summary["optics"]["mass_extinction_used"], false);
}

/// Two meshes stacked in z (0–1.5 m, 1.5–3 m), K constant in each 0.5 m layer: a slanted beam's
/// τ is Σ K_layer × (its length inside the layer), in both directions.
#[test]
fn beams_through_layered_smoke_across_two_meshes_in_both_directions() {
    let low = RectGrid::uniform("low", [0.0, 0.0, 0.0], [6.0, 4.0, 1.5], [12, 8, 3]).unwrap();
    let high = RectGrid::uniform("high", [0.0, 0.0, 1.5], [6.0, 4.0, 3.0], [12, 8, 3]).unwrap();
    let layer_k = |z: f64| 0.1 + 0.2 * (z / 0.5).floor();
    let mut k = Vec::new();
    // Cells in x-fastest order (`RectGrid::cell_index`).
    for g in [&low, &high] {
        let [nx, ny, nz] = g.cells();
        let z = g.nodes(2);
        for kz in 0..nz {
            for _ in 0..nx * ny {
                k.push(layer_k(0.5 * (z[kz] + z[kz + 1])) as f32);
            }
        }
    }
    let mesh = MultiMesh::new(vec![low, high], vec![Surface::new("wall", SurfaceClass::Wall)], vec![]).unwrap();
    let make = move || {
        let k = k.clone();
        common::synthetic_case_in(
            Domain::Rectilinear(mesh.clone()),
            Location::Cell,
            SmokeQuantity::Extinction,
            vec![0.0],
            vec![],
            move |_| SmokeFrame::Extinction(k.clone()),
        )
    };
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        r#"[data]
path = "{d}/none.smv"
[camera]
eye = [0.5, 2.0, 1.0]
direction = [1.0, 0.0, 0.0]
resolution = [4, 4]
[output]
dir = "{d}/out"
[[beam]]
name = "up"
from = [0.3, 0.4, 0.2]
to = [5.7, 3.6, 2.9]
[[beam]]
name = "down"
from = [5.7, 3.6, 2.9]
to = [0.3, 0.4, 0.2]
"#,
        d = dir.path().display()
    );
    let job = Job::new(plan(&text, dir.path()), make(), None).unwrap();
    let f = job.frame(0).unwrap();
    let (z0, z1) = (0.2f64, 2.9f64);
    let len = (5.4f64 * 5.4 + 3.2 * 3.2 + 2.7 * 2.7).sqrt();
    let mut tau = 0.0;
    for layer in 0..6 {
        let (a, b) = (0.5 * layer as f64, 0.5 * (layer + 1) as f64);
        let overlap = (b.min(z1) - a.max(z0)).max(0.0);
        tau += layer_k(a + 0.25) * overlap / (z1 - z0) * len;
    }
    for b in &f.beams {
        assert!(!b.blocked);
        assert!((b.optical_depth - tau).abs() < 1e-5 * tau, "{b:?} vs {tau}");
    }
}

/// Uniform α: from a point at distance d and angle θ to the sign's normal, τ = α(d − 0.05) and
/// the point sees the sign iff τ ≤ C·cos θ and d ≤ max_distance_m·cos θ; never from behind.
#[test]
fn facing_signs_on_a_map_follow_c_cos_theta_and_the_distance_cap() {
    let dir = tempfile::tempdir().unwrap();
    let alpha = 0.3f64;
    let text = format!(
        r#"{h}
[[sign]]
name = "exit"
centre = [12.0, 2.0, 1.5]
width_m = 0.4
height_m = 0.2
width_direction = [0.0, 1.0, 0.0]
normal = [-1.0, 0.0, 0.0]
max_distance_m = 9.0
[[target]]
name = "panel, 9 m"
centre = [12.0, 2.0, 1.5]
width_m = 2.0
height_m = 1.5
width_direction = [0.0, 1.0, 0.0]
normal = [-1.0, 0.0, 0.0]
max_distance_m = 9.0
visibility_factor = 8.0
[[target]]
name = "panel, 20 m"
centre = [12.0, 2.0, 1.5]
width_m = 2.0
height_m = 1.5
width_direction = [0.0, 1.0, 0.0]
normal = [-1.0, 0.0, 0.0]
max_distance_m = 20.0
visibility_factor = 8.0
[[map]]
name = "exit"
target = "exit"
z_m = 1.5
spacing_m = 1.0
min_xy = [12.0, 0.0]
max_xy = [20.0, 4.0]
[[map]]
name = "west side"
target = "exit"
z_m = 1.5
spacing_m = 1.0
min_xy = [0.0, 1.0]
max_xy = [10.0, 4.0]
"#,
        h = header(dir.path()).replace("resolution = [8, 6]", "resolution = [80, 60]")
    );
    let job = Job::new(
        plan(&text, dir.path()),
        partition_box(move |_| alpha as f32, vec![0.0]),
        None,
    )
    .unwrap();
    let f = job.frame(0).unwrap();
    // East of the sign: behind it, never seen.
    assert!(f.maps[0].sees.iter().all(|s| !s), "seen from behind");
    let m = &f.maps[1];
    let grid = job.map_views()[1].grid;
    let (mut seen, mut not) = (0, 0);
    for r in 0..grid.ny {
        for c in 0..grid.nx {
            let p = grid.point(r, c, 1.5);
            let (dx, dy) = (p[0] - 12.0, p[1] - 2.0);
            let d = (dx * dx + dy * dy).sqrt();
            let cos = -dx / d;
            let tau = alpha * (d - 0.05);
            let want = tau <= 8.0 * cos && d <= 9.0 * cos;
            // Stay clear of the rounding edge.
            if (tau - 8.0 * cos).abs() < 1e-3 || (d - 9.0 * cos).abs() < 1e-6 {
                continue;
            }
            assert_eq!(
                m.sees[r * grid.nx + c],
                want,
                "point ({}, {}) d {d} cos {cos} τ {tau}",
                p[0],
                p[1]
            );
            if want {
                seen += 1;
            } else {
                not += 1;
            }
        }
    }
    assert!(seen > 3 && not > 3, "seen {seen}, not {not}");

    // The camera applies the same rule: the eye at (1, 2, 1.5) is 11 m away head-on, beyond
    // 9 m but within 20 m, and τ = 0.3 × 11 ≤ 8.
    assert!(f.targets[1].pixels > 0);
    assert_eq!(f.targets[1].visible, Some(false));
    assert_eq!(f.targets[2].visible, Some(true));
}

/// Two signs at the ends of the box; in smoke that grows with time each point loses a sign when
/// α_i·(d − 0.05) > 8 and the map when it has lost both: its time of loss is the first such
/// frame. Smoke that clears again brings the signs back (never lost: NaN).
#[test]
fn maps_of_two_signs_and_their_time_of_loss() {
    let dir = tempfile::tempdir().unwrap();
    let times: Vec<f64> = (0..8).map(|i| 10.0 * i as f64).collect();
    let alpha_at = |i: usize| 0.1 + 0.15 * i as f64;
    let text = format!(
        r#"{h}
[frames]
start_s = 0
end_s = 70
[[sign]]
name = "east"
centre = [19.9, 3.0, 1.5]
width_m = 0.4
height_m = 0.2
width_direction = [0.0, 1.0, 0.0]
[[sign]]
name = "west"
centre = [0.1, 3.0, 1.5]
width_m = 0.4
height_m = 0.2
width_direction = [0.0, 1.0, 0.0]
[[map]]
name = "both"
targets = ["east", "west"]
z_m = 1.5
spacing_m = 1.0
min_xy = [0.0, 2.0]
max_xy = [20.0, 4.0]
"#,
        h = header(dir.path())
    );
    let p = plan(&text, dir.path());
    render_case(&p, partition_box(move |i| alpha_at(i) as f32, times.clone()), true).unwrap();
    let out = dir.path().join("out");
    let loss = common::npy_f32(&out.join("map_both_time_of_loss.npy"));
    assert_eq!(loss.len(), 2 * 20);
    for r in 0..2 {
        for c in 0..20 {
            let (x, y) = (c as f64 + 0.5, 4.0 - (r as f64 + 0.5));
            let d_of = |sx: f64| ((sx - x).powi(2) + (3.0 - y).powi(2)).sqrt() - 0.05;
            let d = d_of(19.9).min(d_of(0.1));
            let lost = (0..8).find(|&i| alpha_at(i) * d > 8.0);
            let v = loss[r * 20 + c];
            match lost {
                None => assert!(v.is_nan(), "({x}, {y}) never lost, got {v}"),
                Some(i) => assert_eq!(v, times[i] as f32, "({x}, {y}) d {d}"),
            }
        }
    }
    assert!(loss.iter().any(|v| v.is_nan()) && loss.iter().any(|v| *v > 0.0));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let map = &summary["maps"][0];
    assert_eq!(map["shape"], serde_json::json!([20, 2]));
    assert_eq!(map["min_xy"], serde_json::json!([0.0, 2.0]));
    assert_eq!(map["spacing_m"], 1.0);
    assert_eq!(map["z_m"], 1.5);
    assert!(out.join("map_both_time_of_loss.png").is_file());

    // Smoke that rises and clears: every point sees a sign again at the end.
    let dir2 = tempfile::tempdir().unwrap();
    let text2 = text.replace(&dir.path().display().to_string(), &dir2.path().display().to_string());
    let p2 = plan(&text2, dir2.path());
    let wave = move |i: usize| if (2..6).contains(&i) { 5.0 } else { 0.01 };
    render_case(
        &p2,
        partition_box(wave, (0..8).map(|i| 10.0 * i as f64).collect()),
        true,
    )
    .unwrap();
    let loss2 = common::npy_f32(&dir2.path().join("out/map_both_time_of_loss.npy"));
    assert!(loss2.iter().all(|v| v.is_nan()), "{loss2:?}");
}

/// A route along y = 3 m from x = 2 to x = 18 m towards the east sign: at frame i the share of
/// its points with α_i·(d − 0.05) ≤ 8 sees it, and its time of loss is the first frame at which
/// its farthest point is lost.
#[test]
fn routes_report_the_share_that_sees_a_sign_and_their_time_of_loss() {
    let dir = tempfile::tempdir().unwrap();
    let times: Vec<f64> = (0..6).map(|i| 30.0 * i as f64).collect();
    let alpha_at = |i: usize| 0.2 + 0.2 * i as f64;
    let text = format!(
        r#"{h}
[[sign]]
name = "east"
centre = [19.9, 3.0, 1.5]
width_m = 0.4
height_m = 0.2
width_direction = [0.0, 1.0, 0.0]
[[route]]
name = "corridor"
waypoints = [[2.0, 3.0], [10.0, 3.0], [18.0, 3.0]]
targets = ["east"]
z_m = 1.5
spacing_m = 0.5
"#,
        h = header(dir.path())
    );
    let p = plan(&text, dir.path());
    render_case(&p, partition_box(move |i| alpha_at(i) as f32, times.clone()), true).unwrap();
    let out = dir.path().join("out");
    let csv = std::fs::read_to_string(out.join("routes.csv")).unwrap();
    let rows: Vec<Vec<String>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 6);
    let xs: Vec<f64> = (0..=32).map(|k| 2.0 + 0.5 * k as f64).collect();
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row[2], "corridor");
        assert_eq!(row[4], "33");
        let seen = xs.iter().filter(|&&x| alpha_at(i) * (19.9 - x - 0.05) <= 8.0).count();
        let want = seen as f64 / 33.0;
        assert!(
            (row[5].parse::<f64>().unwrap() - want).abs() < 1e-6,
            "frame {i}: {row:?} vs {want}"
        );
    }
    let first_lost = (0..6).find(|&i| alpha_at(i) * (19.9 - 2.0 - 0.05) > 8.0).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let route = &summary["routes"][0];
    assert_eq!(route["time_of_loss_s"], times[first_lost]);
    assert_eq!(route["points"], 33);
    assert!((route["length_m"].as_f64().unwrap() - 16.0).abs() < 1e-12);
}

#[test]
fn times_outside_the_data_nan_figure_times_and_optics_units_are_caught() {
    let dir = tempfile::tempdir().unwrap();
    let times: Vec<f64> = vec![0.0, 60.0, 120.0, 180.0];
    let base = header(dir.path());
    // A time after the last frame is an error naming the range.
    let p = plan(&format!("{base}[frames]\ntimes_s = [500]\n"), dir.path());
    let err = Job::new(p, partition_box(|_| 0.1, times.clone()), None)
        .unwrap_err()
        .to_string();
    assert!(err.contains("500") && err.contains("0 s to 180 s"), "{err}");
    // NaN in a figure time list.
    let text = format!("{base}[figures]\ngrid_times_s = [20.0, nan]\n");
    let e = sightline::scene::plan_from_str(&text, &dir.path().join("scene.toml")).unwrap_err();
    assert!(e.to_string().contains("figures.grid_times_s"), "{e}");
    // Figure times on one frame are named.
    let p = plan(&format!("{base}[figures]\ngrid_times_s = [50, 70, 120]\n"), dir.path());
    let job = Job::new(p, partition_box(|_| 0.1, times.clone()), None).unwrap();
    let w = job.warnings().join("\n");
    assert!(w.contains("50 s, 70 s all show the same frame (60 s)"), "{w}");
    // Contour times on one frame make one figure, and say so.
    let p = plan(&format!("{base}[figures]\ncontour_times_s = [170, 180]\n"), dir.path());
    let job = Job::new(p, partition_box(|_| 0.1, times.clone()), None).unwrap();
    let w = job.warnings().join("\n");
    assert!(
        w.contains("170 s, 180 s all show the same frame (180 s); one contour figure"),
        "{w}"
    );
    let contours = job.contours().unwrap();
    assert_eq!(contours.iter().map(|c| c.time_s).collect::<Vec<_>>(), [180.0]);
    assert!(w.contains("mass_extinction_m2_per_g is not used"), "{w}");
    // α_m in m²/kg typed into the m²/g key, on soot density data.
    let partition = common::Solid {
        name: "partition",
        min: [10.0, 0.0, 0.0],
        max: [10.5, 1.0, 3.0],
    };
    let domain = common::box_domain(MeshKind::Rect, [0.0; 3], [20.0, 4.0, 3.0], [40, 8, 6], &[partition]);
    let cells = domain.cell_count();
    let soot = common::synthetic_case_in(
        domain,
        Location::Cell,
        SmokeQuantity::SootDensity,
        vec![0.0],
        vec![],
        move |_| SmokeFrame::SootDensity(vec![1e-5; cells]),
    );
    let p = plan(
        &format!("{base}[optics]\nmass_extinction_m2_per_g = 8700\n"),
        dir.path(),
    );
    let w = Job::new(p, soot, None).unwrap().warnings().join("\n");
    assert!(
        w.contains("8700") && w.contains("m²/kg") && w.contains("8.7 m²/g"),
        "{w}"
    );
}

/// A scene of maps, routes and beams needs no camera: no camera outputs, no warning about
/// pixels, and the same map as with a camera.
#[test]
fn a_scene_without_a_camera_renders_its_maps_routes_and_beams() {
    let dir = tempfile::tempdir().unwrap();
    let body = r#"
[[sign]]
name = "exit"
centre = [19.9, 3.0, 1.5]
width_m = 0.4
height_m = 0.2
width_direction = [0.0, 1.0, 0.0]
[[map]]
name = "exit"
target = "exit"
z_m = 1.5
spacing_m = 1.0
[[route]]
name = "corridor"
waypoints = [[2.0, 3.0], [18.0, 3.0]]
targets = ["exit"]
z_m = 1.5
[[beam]]
name = "along"
from = [1.0, 2.0, 1.5]
to = [19.0, 2.0, 1.5]
"#;
    let d = dir.path().display();
    let no_camera =
        format!("[data]\npath = \"{d}/none.smv\"\n[output]\ndir = \"{d}/free\"\nanimation = \"none\"\n{body}");
    let with_camera = format!("{}{body}", header(dir.path()));
    let p = plan(&no_camera, dir.path());
    assert!(p.cameras.is_empty());
    let job = Job::new(p.clone(), partition_box(|_| 0.3, vec![0.0]), None).unwrap();
    assert!(!job.warnings().join("\n").contains("pixel"), "{:?}", job.warnings());
    render_case(&p, partition_box(|_| 0.3, vec![0.0]), true).unwrap();
    render_case(&plan(&with_camera, dir.path()), partition_box(|_| 0.3, vec![0.0]), true).unwrap();
    let (free, out) = (dir.path().join("free"), dir.path().join("out"));
    for f in [
        "map_exit.npy",
        "map_exit_time_of_loss.npy",
        "routes.csv",
        "beams.csv",
        "maps.csv",
    ] {
        assert_eq!(
            std::fs::read(free.join(f)).unwrap(),
            std::fs::read(out.join(f)).unwrap(),
            "{f} is the same with and without a camera"
        );
    }
    for f in ["optical_depth.npy", "clear.png", "frames.csv", "ray_table.bin"] {
        assert!(!free.join(f).exists(), "{f} written without a camera");
    }
    // Without anything to compute the scene is refused, naming what it needs.
    let e = sightline::scene::plan_from_str(
        &format!("[data]\npath = \"{d}/none.smv\"\n"),
        &dir.path().join("scene.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("[camera]") && e.contains("[[map]]"), "{e}");
}

/// fdsvismap's own case from its 2-D extinction planes alone (no SMOKE3D, no
/// missing_mesh_as_clear, no camera): a map of a facing sign at the plane's height renders;
/// with a camera the same scene is refused with the FDS lines that would give 3-D data.
#[test]
fn the_fdsvismap_case_maps_from_its_2d_planes_without_a_camera() {
    let Some(smv) = sightline_testkit::shared_data("fds_real/fdsvismap_room_fire/model.smv") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        r#"[data]
path = "{smv}"
source = "slice2d"
quantity = "SOOT EXTINCTION COEFFICIENT"
[frames]
times_s = [60, 120, 180]
[output]
dir = "{d}/out"
animation = "none"
[[sign]]
name = "exit"
centre = [9.8, 4.0, 2.05]
width_m = 0.1
height_m = 0.04
width_direction = [0.0, 1.0, 0.0]
normal = [-1.0, 0.0, 0.0]
max_distance_m = 30.0
visibility_factor = 3.0
[[map]]
name = "exit"
target = "exit"
z_m = 2.05
spacing_m = 0.1
"#,
        smv = smv.display(),
        d = dir.path().display()
    );
    let p = plan(&text, dir.path());
    let s = sightline::render(&p, true).unwrap();
    assert_eq!(s.frames, 3);
    let loss = common::npy_f32(&dir.path().join("out/map_exit_time_of_loss.npy"));
    assert_eq!(loss.len(), 200 * 100);
    let tau = common::npy_f32(&dir.path().join("out/map_exit.npy"));
    assert!(
        tau.iter().any(|v| v.is_finite() && *v > 0.0),
        "smoke along some lines of sight"
    );
    // The same scene with a camera: a camera view needs 3-D data.
    let with_camera = text.replace(
        "[frames]",
        "[camera]\neye = [1.0, 4.0, 2.05]\ndirection = [1.0, 0.0, 0.0]\nresolution = [8, 6]\n[frames]",
    );
    let e = match sightline::render(&plan(&with_camera, dir.path()), true) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("a camera view from a 2-D slice was rendered"),
    };
    assert!(e.contains("3-D") && e.contains("&SLCF"), "{e}");
}
