//! Floor maps against analytic answers: in uniform extinction α, a point at distance d from a
//! sign sees it while α·(d − 0.05 m) ≤ 8 (the line of sight is cut 5 cm before the sign); a
//! partition blocks the points behind it.
mod common;
use sightline::render_case;
use sightline_field::{MultiMesh, RectGrid, SmokeFrame, SmokeQuantity, Surface, SurfaceClass};

#[test]
fn sign_visibility_over_a_floor() {
    let mut grid = RectGrid::uniform("room", [0.0; 3], [20.0, 4.0, 3.0], [40, 8, 6]).unwrap();
    // A partition across y 0–1 m at x = 10–10.5 m, full height.
    grid.block_box([10.0, 0.0, 0.0], [10.5, 1.0, 3.0], 0);
    let cells = grid.cell_count();
    let mesh = MultiMesh::new(
        vec![grid],
        vec![Surface::new("partition", SurfaceClass::Obstruction)],
        vec![],
    )
    .unwrap();
    let alpha = 0.5f32;
    let case = common::synthetic_case(mesh, SmokeQuantity::Extinction, vec![0.0], vec![], move |_| {
        SmokeFrame::Extinction(vec![alpha; cells])
    });
    let dir = tempfile::tempdir().unwrap();
    let scene = format!(
        r#"[data]
path = "{d}/input/none.smv"
[camera]
eye = [1.0, 2.0, 1.5]
direction = [1.0, 0.0, 0.0]
resolution = [8, 6]
[output]
dir = "{d}/out"
animation = "none"
[[sign]]
name = "exit"
centre = [20.0, 3.5, 1.5]
width_m = 0.4
height_m = 0.2
width_direction = [0.0, 1.0, 0.0]
[[map]]
name = "Exit sign, 1.5 m"
target = "exit"
z_m = 1.5
spacing_m = 1.0
"#,
        d = dir.path().display()
    );
    let plan = sightline::scene::plan_from_str(&scene, &dir.path().join("scene.toml")).unwrap();
    render_case(&plan, case, true).unwrap();
    let tau = common::npy_f32(&dir.path().join("out/map_exit_sign__1_5_m_0000.npy"));
    assert_eq!(tau.len(), 20 * 4);
    let (mut seen, mut blocked) = (0, 0);
    for r in 0..4 {
        let y = 4.0 - (r as f64 + 0.5);
        for c in 0..20 {
            let x = c as f64 + 0.5;
            let (dx, dy) = (20.0 - x, 3.5 - y);
            let d = (dx * dx + dy * dy).sqrt();
            // Behind the partition: the segment to the sign crosses x = 10..10.5 at y < 1.
            let y_at = |xq: f64| y + (xq - x) / dx * dy;
            let crosses = x < 10.5 && (y_at(10.0) < 1.0 || y_at(10.5) < 1.0);
            let v = tau[r * 20 + c];
            if crosses {
                assert!(v.is_infinite(), "({x}, {y}) should be blocked, τ = {v}");
                blocked += 1;
            } else {
                let want = f64::from(alpha) * (d - 0.05);
                assert!((f64::from(v) - want).abs() < 1e-4 * want, "({x}, {y}): τ {v} vs {want}");
                if want <= 8.0 {
                    seen += 1;
                }
            }
        }
    }
    let csv = std::fs::read_to_string(dir.path().join("out/maps.csv")).unwrap();
    let line = csv.lines().nth(1).unwrap();
    assert!(
        line.starts_with("0,0.000000,\"Exit sign, 1.5 m\",exit,"),
        "the name with a comma is quoted: {line}"
    );
    let row: Vec<&str> = line.rsplitn(4, ',').collect();
    assert_eq!(row[2], "80");
    assert!(
        (row[1].parse::<f64>().unwrap() - seen as f64 / 80.0).abs() < 1e-6,
        "{csv}"
    );
    assert!(
        (row[0].parse::<f64>().unwrap() - blocked as f64 / 80.0).abs() < 1e-6,
        "{csv}"
    );
    assert!(seen > 0 && blocked > 0 && seen + blocked < 80);
}
