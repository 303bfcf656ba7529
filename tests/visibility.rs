//! Line-of-sight visibility distance against analytic answers: in uniform extinction α the
//! distance at which τ reaches C is C/α (when that is short of the wall), and in a two-layer
//! field it follows from the layer crossing.
mod common;
use sightline::render_case;
use sightline_field::{MultiMesh, RectGrid, SmokeFrame, SmokeQuantity};

fn run(frames: Vec<Vec<f32>>, grid: RectGrid, camera: &str) -> (tempfile::TempDir, String) {
    let mesh = MultiMesh::new(vec![grid], vec![], vec![]).unwrap();
    let times = (0..frames.len()).map(|i| i as f64).collect();
    let case = common::synthetic_case(mesh, SmokeQuantity::Extinction, times, vec![], move |i| {
        SmokeFrame::Extinction(frames[i].clone())
    });
    let dir = tempfile::tempdir().unwrap();
    let scene = format!(
        "[data]\npath = \"{d}/input/none.smv\"\n[camera]\n{camera}\n[output]\ndir = \"{d}/out\"\nanimation = \"none\"\nvisibility_factor = 3.0\n",
        d = dir.path().display()
    );
    let plan = sightline::scene::plan_from_str(&scene, &dir.path().join("scene.toml")).unwrap();
    render_case(&plan, case, true).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("out/visibility.csv")).unwrap();
    (dir, csv)
}

#[test]
fn uniform_smoke_gives_c_over_alpha() {
    let grid = RectGrid::uniform("room", [0.0; 3], [20.0, 4.0, 3.0], [40, 8, 6]).unwrap();
    let n = grid.cell_count();
    // α = 0 (see the wall at 20 m), 0.3 (S = 10 m), 1.0 (S = 3 m).
    let frames = vec![vec![0.0; n], vec![0.3; n], vec![1.0; n]];
    let (dir, csv) = run(
        frames,
        grid,
        "eye = [0.0, 2.0, 1.5]\ndirection = [1.0, 0.0, 0.0]\nvertical_fov_deg = 0.01\nresolution = [1, 1]",
    );
    let d: Vec<f32> = (0..3)
        .map(|f| common::npy_f32(&dir.path().join(format!("out/visibility_distance_{f:04}.npy")))[0])
        .collect();
    assert!((d[0] - 20.0).abs() < 1e-5, "clear: the wall at {}", d[0]);
    assert!((d[1] - 10.0).abs() < 1e-4, "α = 0.3: {}", d[1]);
    assert!((d[2] - 3.0).abs() < 1e-5, "α = 1: {}", d[2]);
    let limited: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    assert_eq!(limited, vec![0.0, 1.0, 1.0]);
}

#[test]
fn two_layers_along_a_tilted_ray() {
    // α = 0.1 below z = 1.5 m and 2.0 above; a ray from (0, 2, 0.5) rising at 1 in 10 crosses
    // z = 1.5 after L₁ = 10·√1.01 m with τ₁ = 0.1·L₁ ≈ 1.005, then needs (3 − τ₁)/2 more metres.
    let grid = RectGrid::uniform("room", [0.0; 3], [40.0, 4.0, 3.0], [80, 8, 12]).unwrap();
    let [nx, ny, nz] = grid.cells();
    let mut alpha = Vec::with_capacity(nx * ny * nz);
    for k in 0..nz {
        let zc = (k as f64 + 0.5) * 0.25;
        alpha.extend(std::iter::repeat_n(if zc < 1.5 { 0.1f32 } else { 2.0 }, nx * ny));
    }
    let (dir, _) = run(vec![alpha], grid, "eye = [0.0, 2.0, 0.5]\ndirection = [1.0, 0.0, 0.1]\nup = [0.0, 0.0, 1.0]\nvertical_fov_deg = 0.001\nresolution = [1, 1]");
    let l1 = 10.0 * 1.01f64.sqrt();
    let tau1 = f64::from(0.1f32) * l1;
    let want = l1 + (3.0 - tau1) / 2.0;
    let d = common::npy_f32(&dir.path().join("out/visibility_distance_0000.npy"))[0] as f64;
    assert!((d - want).abs() < 1e-4 * want, "{d} vs {want}");
}

/// Node data (FDS SLCF, SMOKE3D): distances come from a cell table of the same rays with each
/// cell's mean of its 8 nodes. Uniform α gives C/α exactly; a field rising linearly in x gives
/// the analytic distance to within one cell.
#[test]
fn node_data_visibility_distance() {
    let grid = RectGrid::uniform("room", [0.0; 3], [20.0, 4.0, 3.0], [40, 8, 6]).unwrap();
    let nodes = grid.node_count();
    let xs: Vec<f64> = (0..nodes).map(|n| grid.nodes(0)[n % 41]).collect();
    let mesh = MultiMesh::new(vec![grid], vec![], vec![]).unwrap();
    // Frame 0: α = 0.5 everywhere (S = 6 m); frame 1: α = 0.05·x, so τ(L) = 0.025 L² = 3 at
    // L = √120 ≈ 10.95 m.
    let case = common::synthetic_case_at(
        mesh,
        sightline_field::Location::Node,
        SmokeQuantity::Extinction,
        vec![0.0, 1.0],
        vec![],
        move |i| {
            SmokeFrame::Extinction(if i == 0 {
                vec![0.5; nodes]
            } else {
                xs.iter().map(|&x| (0.05 * x) as f32).collect()
            })
        },
    );
    let dir = tempfile::tempdir().unwrap();
    let scene = format!(
        "[data]\npath = \"{d}/input/none.smv\"\n[camera]\neye = [0.0, 2.0, 1.5]\ndirection = [1.0, 0.0, 0.0]\nvertical_fov_deg = 0.01\nresolution = [1, 1]\n[output]\ndir = \"{d}/out\"\nanimation = \"none\"\n",
        d = dir.path().display()
    );
    let plan = sightline::scene::plan_from_str(&scene, &dir.path().join("scene.toml")).unwrap();
    render_case(&plan, case, true).unwrap();
    let d0 = common::npy_f32(&dir.path().join("out/visibility_distance_0000.npy"))[0] as f64;
    let d1 = common::npy_f32(&dir.path().join("out/visibility_distance_0001.npy"))[0] as f64;
    assert!((d0 - 6.0).abs() < 1e-5, "{d0}");
    assert!((d1 - 120f64.sqrt()).abs() < 0.5, "{d1} vs {}", 120f64.sqrt());
    // τ itself is the exact trilinear integral: 0.025 · 20² = 10 over the whole 20 m.
    let tau1 = common::npy_f32(&dir.path().join("out/optical_depth_0001.npy"))[0] as f64;
    assert!((tau1 - 10.0).abs() < 1e-4, "{tau1}");
}
