//! The command line end to end on the shipped room fire: outputs, determinism across thread
//! counts, table reuse, and bad scenes (exit code 2, a message naming the key, no output).
mod common;
use common::*;

#[test]
fn render_writes_every_output_and_frames_csv_matches_the_images() {
    let dir = tempfile::tempdir().unwrap();
    let scene = room_fire_scene(dir.path(), "out", "times_s = [120.0, 240.0]", "animation = \"none\"");
    let o = sightline(&["render", "-q", scene.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.path().join("out");
    for f in [
        "optical_depth.npy",
        "opacity.npy",
        "visibility_distance.npy",
        "opacity_0000.png",
        "smoke_0001.png",
        "view_0001.png",
        "frames.csv",
        "summary.json",
        "lambda.png",
        "lambda.svg",
        "clear.png",
        "ray_table.bin",
        "run.json",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    assert!(
        !out.join("optical_depth_0000.npy").exists(),
        "per-frame arrays only when asked for"
    );
    // No staging folder or temporary file is left behind, in the run folder or beside it.
    for d in [&out, &dir.path().to_path_buf()] {
        assert!(std::fs::read_dir(d)
            .unwrap()
            .all(|e| !e.unwrap().file_name().to_string_lossy().starts_with('.')));
    }
    let csv = std::fs::read_to_string(out.join("frames.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("frame,time_s,mean_opacity,std_opacity,obscured_fraction")
    );
    // Recompute the row of frame 1 from opacity.npy (float32, 2×40×60, row 0 at the top).
    let npy = std::fs::read(out.join("opacity.npy")).unwrap();
    let header_len = u16::from_le_bytes([npy[8], npy[9]]) as usize;
    let header = String::from_utf8_lossy(&npy[10..10 + header_len]);
    assert!(
        header.contains("'descr': '<f4'") && header.contains("(2, 40, 60)"),
        "{header}"
    );
    let vals: Vec<f64> = frame_f32(&out, "opacity", 1).iter().map(|&v| f64::from(v)).collect();
    assert_eq!(vals.len(), 2400);
    let mean = vals.iter().sum::<f64>() / 2400.0;
    let std = (vals.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / 2399.0).sqrt();
    let row: Vec<f64> = lines.nth(1).unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(row[1], 240.0);
    assert!(
        (row[2] - mean).abs() < 2e-6 && (row[3] - std).abs() < 2e-6,
        "{row:?} vs {mean} {std}"
    );
    assert!(mean > 0.05, "the room at 240 s is smoky");
}

#[test]
fn outputs_are_identical_with_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let scene = room_fire_scene(
        dir.path(),
        "out1",
        "times_s = [60.0, 180.0, 300.0]",
        "animation = \"apng\"",
    );
    // Every kind of output: a sign (targets.csv), a floor map, visibility distances.
    let mut text = std::fs::read_to_string(&scene).unwrap();
    text += "[[sign]]\nname = \"exit\"\ncentre = [15.0, 0.0, 2.5]\nwidth_m = 1.2\nheight_m = 0.4\nwidth_direction = [1.0, 0.0, 0.0]\n";
    text += "[[map]]\nname = \"exit\"\ntarget = \"exit\"\nz_m = 1.8\nspacing_m = 1.0\n";
    std::fs::write(&scene, text).unwrap();
    let o = sightline(&["render", "-q", "--threads", "1", scene.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let scene2 = std::fs::read_to_string(&scene).unwrap().replace("out1", "out2");
    std::fs::write(&scene, scene2).unwrap();
    let o = sightline(&["render", "-q", "--threads", "2", scene.to_str().unwrap()]);
    assert!(o.status.success());
    let (a, b) = (files(&dir.path().join("out1")), files(&dir.path().join("out2")));
    for f in [
        "targets.csv",
        "maps.csv",
        "visibility.csv",
        "map_exit.npy",
        "visibility_distance.npy",
        "run.json",
    ] {
        assert!(a.iter().any(|(n, _)| n == f), "missing {f}");
    }
    // run.json names the scene file, whose text differs (out1, out2); the files it lists do not.
    let listed = |d: &str| -> serde_json::Value {
        let t = std::fs::read_to_string(dir.path().join(d).join("run.json")).unwrap();
        serde_json::from_str::<serde_json::Value>(&t).unwrap()["files"].clone()
    };
    assert_eq!(listed("out1"), listed("out2"));
    assert_eq!(
        a.iter().map(|f| &f.0).collect::<Vec<_>>(),
        b.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        if name.ends_with(".mp4") || name == "run.json" {
            continue; // ffmpeg's own output, when it is installed
        }
        assert!(x == y, "{name} differs between 1 and 2 threads");
    }
}

#[test]
fn the_ray_table_is_reused_only_when_nothing_changed() {
    let dir = tempfile::tempdir().unwrap();
    let scene = room_fire_scene(dir.path(), "out", "times_s = [200.0]", "animation = \"none\"");
    let run = || {
        let o = sightline(&["render", scene.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).contains("ray table reused")
    };
    assert!(!run());
    let first = std::fs::read(dir.path().join("out/optical_depth.npy")).unwrap();
    assert!(run());
    assert_eq!(first, std::fs::read(dir.path().join("out/optical_depth.npy")).unwrap());
    let moved = std::fs::read_to_string(&scene)
        .unwrap()
        .replace("eye = [0.5, 15.0, 2.0]", "eye = [0.5, 14.0, 2.0]");
    std::fs::write(&scene, moved).unwrap();
    assert!(!run(), "a moved camera must rebuild the table");
}

fn expect_error(scene_text_edit: impl Fn(String) -> String, needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let scene = room_fire_scene(dir.path(), "out", "times_s = [60.0]", "");
    let text = scene_text_edit(std::fs::read_to_string(&scene).unwrap());
    std::fs::write(&scene, text).unwrap();
    let o = sightline(&["render", "-q", scene.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(needle), "expected '{needle}' in: {err}");
    assert!(!err.contains("panicked"), "{err}");
    let out = dir.path().join("out");
    assert!(
        !out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(),
        "partial output left in {}",
        out.display()
    );
}

#[test]
fn unknown_key_is_named() {
    expect_error(
        |s| {
            s.replace("[trace]", "")
                .replace("[output]", "[output]\ncolour_depth = 16")
        },
        "colour_depth",
    );
}

#[test]
fn wrong_type_is_named() {
    expect_error(
        |s| s.replace("resolution = [60, 40]", "resolution = \"big\""),
        "resolution",
    );
}

#[test]
fn zero_viewport_is_named() {
    expect_error(
        |s| s.replace("viewport_width_m = 2.4", "viewport_width_m = 0.0"),
        "viewport width must be positive",
    );
}

#[test]
fn resolution_over_the_limit() {
    expect_error(
        |s| s.replace("resolution = [60, 40]", "resolution = [100000, 100000]"),
        "resolution",
    );
}

#[test]
fn eye_outside_the_domain() {
    expect_error(
        |s| s.replace("eye = [0.5, 15.0, 2.0]", "eye = [-3.0, 15.0, 2.0]"),
        "camera.eye",
    );
}

#[test]
fn eye_inside_the_drop_ceiling() {
    // The drop ceiling (x 2–3 m, z 7–10 m on the 1 m mesh) is cut out of the mesh: a solid.
    expect_error(
        |s| s.replace("eye = [0.5, 15.0, 2.0]", "eye = [2.5, 15.0, 8.5]"),
        "camera.eye",
    );
}

#[test]
fn unknown_quantity_lists_what_exists() {
    // A field the case does not hold: the message names it and lists the fields that exist.
    expect_error(
        |s| s.replace("[optics]", "[optics]\nsoot_density = \"soot\""),
        "holds soot",
    );
    expect_error(
        |s| s.replace("[optics]", "[optics]\nsoot_density = \"soot\""),
        "holds: Ysoot, rho",
    );
    // A quantity no source holds: the key is named and the sources that exist are listed.
    expect_error(
        |s| {
            s.replace("[optics]", "[optics]\n")
                .replace("[data]\n", "[data]\nquantity = \"CO2\"\n")
        },
        "key `data.quantity`: no source holds 'CO2'; available: 'rho*Ysoot'",
    );
}

#[test]
fn unknown_preset_and_bad_method() {
    expect_error(
        |s| s.replace("preset = \"polystyrene\"", "preset = \"wood\""),
        "optics.preset",
    );
    expect_error(
        |s| s.replace("[frames]", "[trace]\nmethod = \"monte-carlo\"\n[frames]"),
        "trace.method",
    );
    expect_error(
        |s| s.replace("[frames]", "[trace]\nmethod = \"fixed-step\"\nstep_m = -1.0\n[frames]"),
        "trace.step_m",
    );
}

#[test]
fn missing_data_is_named() {
    expect_error(
        |s| s.replace("examples/room_fire/data", "examples/room_fire/no_such_case"),
        "no_such_case",
    );
}

/// SHA-like fingerprint (FNV-1a, 64 bit) of every file under `dir`, by relative path.
fn tree(dir: &std::path::Path) -> Vec<(String, u64)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let b = std::fs::read(&p).unwrap();
                let h = b.iter().fold(0xcbf29ce484222325u64, |h, &x| {
                    (h ^ u64::from(x)).wrapping_mul(0x100000001b3)
                });
                out.push((p.strip_prefix(dir).unwrap().display().to_string(), h));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn issue_10_output_inside_or_beside_the_case_works_and_inputs_stay_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("case");
    for f in tree(&room_fire_data()) {
        let from = room_fire_data().join(&f.0);
        let to = case.join(&f.0);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(from, to).unwrap();
    }
    let before = tree(&case);
    let scene = room_fire_scene(dir.path(), "case/out", "times_s = [60.0]", "animation = \"none\"");
    let text = std::fs::read_to_string(&scene)
        .unwrap()
        .replace(&room_fire_data().display().to_string(), &case.display().to_string());
    std::fs::write(&scene, text).unwrap();
    for _ in 0..2 {
        let o = sightline(&["render", "-q", scene.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert!(case.join("out/frames.csv").is_file());
    let after: Vec<(String, u64)> = tree(&case)
        .into_iter()
        .filter(|(n, _)| !n.starts_with("out/"))
        .collect();
    assert!(before == after, "the input files are untouched");
    // Beside the case works too; the case folder itself (or a folder holding it) is refused.
    let beside = std::fs::read_to_string(&scene).unwrap().replace("case/out", "beside");
    std::fs::write(&scene, beside).unwrap();
    assert!(sightline(&["render", "-q", scene.to_str().unwrap()]).status.success());
    for holder in ["case", "."] {
        let t = std::fs::read_to_string(&scene)
            .unwrap()
            .replace("dir = \"beside\"", &format!("dir = \"{holder}\""));
        std::fs::write(&scene, &t).unwrap();
        let o = sightline(&["render", "-q", "--force", scene.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2));
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("holds the input"),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        std::fs::write(&scene, t.replace(&format!("dir = \"{holder}\""), "dir = \"beside\"")).unwrap();
    }
    assert!(
        tree(&case)
            .into_iter()
            .filter(|(n, _)| !n.starts_with("out/"))
            .collect::<Vec<_>>()
            == before
    );
}

#[test]
fn inspect_describes_the_room_fire() {
    let data = room_fire_data();
    let o = sightline(&["inspect", data.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("8910 cells"), "{text}");
    assert!(
        text.contains("doors") && text.contains("windows") && text.contains("61 frames"),
        "{text}"
    );
    let o = sightline(&["inspect", "--json", data.to_str().unwrap()]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["cells"], 8910);
    assert_eq!(v["polyhedral"]["cells"], 8910);
}

#[test]
fn renders_the_committed_fds_fixture_from_smoke3d() {
    let dir = tempfile::tempdir().unwrap();
    let scene = fds_fixture_scene(dir.path(), [64, 36]);
    let o = sightline(&["render", scene.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("SOOT DENSITY") && err.contains("quantised"),
        "the source used and its quantisation are reported: {err}"
    );
    let csv = std::fs::read_to_string(dir.path().join("out/frames.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4, "three frames in the fixture: {csv}");
    let smv = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("testdata/fds/room_fire_2mesh/model.smv");
    let o = sightline(&["inspect", "--json", smv.to_str().unwrap()]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v.to_string().contains("mesh_01_01"));
}

/// A legacy VTK box of 4 × 1 × 1 hexahedra of 1 m with uniform ρ and Ysoot: the axis ray from
/// x = 0.5 m to the wall at 4 m has τ = α_m ρ Y × 3.5 m (Eq. 7).
#[test]
fn renders_a_legacy_vtk_unstructured_grid() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("input");
    std::fs::create_dir_all(&input).unwrap();
    let mut points = String::new();
    for z in 0..2 {
        for y in 0..2 {
            for x in 0..5 {
                points += &format!("{x} {y} {z}\n");
            }
        }
    }
    let id = |x: usize, y: usize, z: usize| x + 5 * (y + 2 * z);
    let mut cells = String::new();
    for i in 0..4 {
        cells += &format!(
            "8 {} {} {} {} {} {} {} {}\n",
            id(i, 0, 0),
            id(i + 1, 0, 0),
            id(i + 1, 1, 0),
            id(i, 1, 0),
            id(i, 0, 1),
            id(i + 1, 0, 1),
            id(i + 1, 1, 1),
            id(i, 1, 1)
        );
    }
    let vtk = format!(
        "# vtk DataFile Version 3.0\nbox\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 20 float\n{points}CELLS 4 36\n{cells}CELL_TYPES 4\n12\n12\n12\n12\nCELL_DATA 4\nSCALARS rho float 1\nLOOKUP_TABLE default\n1.2 1.2 1.2 1.2\nSCALARS Ysoot float 1\nLOOKUP_TABLE default\n1e-5 1e-5 1e-5 1e-5\n"
    );
    let path = input.join("box.vtk");
    std::fs::write(&path, vtk).unwrap();
    let scene = dir.path().join("scene.toml");
    std::fs::write(
        &scene,
        format!(
            "[data]\npath = \"{}\"\n[optics]\nmass_extinction_m2_per_g = 10.0\n[camera]\neye = [0.5, 0.5, 0.5]\ndirection = [1.0, 0.0, 0.0]\nvertical_fov_deg = 0.01\nresolution = [1, 1]\n[output]\ndir = \"out\"\nanimation = \"none\"\n",
            path.display()
        ),
    )
    .unwrap();
    let o = sightline(&["render", "-q", scene.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let tau = f64::from(frame_f32(&dir.path().join("out"), "optical_depth", 0)[0]);
    let want = 10_000.0 * 1.2 * 1e-5 * 3.5;
    assert!((tau - want).abs() < 1e-5 * want, "τ = {tau}, want {want}");
}

#[test]
fn patch_classes_can_be_overridden_in_the_scene() {
    let hits = |patches: &str| -> (Option<i32>, serde_json::Value) {
        let dir = tempfile::tempdir().unwrap();
        let scene = room_fire_scene(dir.path(), "out", "times_s = [60.0]", "animation = \"none\"");
        let text = std::fs::read_to_string(&scene)
            .unwrap()
            .replace("[optics]", &format!("{patches}\n[optics]"));
        std::fs::write(&scene, text).unwrap();
        let o = sightline(&["render", "-q", scene.to_str().unwrap()]);
        if !o.status.success() {
            return (
                o.status.code(),
                serde_json::Value::String(String::from_utf8_lossy(&o.stderr).to_string()),
            );
        }
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("out/summary.json")).unwrap()).unwrap();
        (Some(0), v["hits"].clone())
    };
    let (_, default) = hits("");
    assert!(
        default["opening"].as_u64().unwrap() > 0,
        "the windows are openings by default: {default}"
    );
    let (_, walled) = hits("[data.patches]\nwindows = \"wall\"");
    assert!(walled.get("opening").is_none(), "windows made walls: {walled}");
    assert_eq!(
        walled["wall"].as_u64().unwrap(),
        default["wall"].as_u64().unwrap() + default["opening"].as_u64().unwrap()
    );
    let (code, err) = hits("[data.patches]\nskylight = \"opening\"");
    assert_eq!(code, Some(2));
    assert!(err.as_str().unwrap().contains("skylight"), "{err}");
}
