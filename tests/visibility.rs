//! Line-of-sight visibility distance against analytic answers: in uniform extinction α the
//! distance at which τ reaches C is C/α (when that is short of the wall), and in a two-layer
//! field it follows from the layer crossing.
//!
//! Issue 9: each tester runs over traversal method (exact; the paper's fixed step at its default,
//! half the smallest cell, and at an odd 0.4 m that straddles cell faces) × mesh kind
//! (rectilinear grid; the same lattice as polyhedral hexahedra and as tetrahedra). Tolerances:
//! - uniform fields: the same for all, since τ = α × length for any attribution of the ray to
//!   cells and every method's pieces add up to the exact chord;
//! - the two layers: exact as before; the fixed step within the bound derived at
//!   [`fixed_step_layer_bound`];
//! - node data: rectilinear only (a polyhedral mesh has no node data, by design; the refusal is
//!   asserted), each method against the distance its own cell table gives analytically.
mod common;
use common::MeshKind;
use sightline::render_case;
use sightline_field::{Domain, Location, SmokeFrame, SmokeQuantity};
use sightline_render::traverse::Method;

fn run(frames: Vec<Vec<f32>>, domain: Domain, camera: &str, method: Method) -> (tempfile::TempDir, String) {
    let times = (0..frames.len()).map(|i| i as f64).collect();
    let case = common::synthetic_case_in(
        domain,
        Location::Cell,
        SmokeQuantity::Extinction,
        times,
        vec![],
        move |i| SmokeFrame::Extinction(frames[i].clone()),
    );
    let dir = tempfile::tempdir().unwrap();
    let scene = format!(
        "[data]\npath = \"{d}/input/none.smv\"\n[camera]\n{camera}\n{trace}[output]\ndir = \"{d}/out\"\nanimation = \"none\"\nvisibility_factor = 3.0\n",
        d = dir.path().display(),
        trace = common::trace_section(method)
    );
    let plan = sightline::scene::plan_from_str(&scene, &dir.path().join("scene.toml")).unwrap();
    assert_eq!(plan.method, method);
    render_case(&plan, case, true).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("out/visibility.csv")).unwrap();
    (dir, csv)
}

fn uniform_smoke(kind: MeshKind, method: Method) {
    let case_name = format!("{kind:?} × {method:?}");
    let domain = common::box_domain(kind, [0.0; 3], [20.0, 4.0, 3.0], [40, 8, 6], &[]);
    let n = domain.cell_count();
    // α = 0 (see the wall at 20 m), 0.3 (S = 10 m), 1.0 (S = 3 m).
    let frames = vec![vec![0.0; n], vec![0.3; n], vec![1.0; n]];
    let (dir, csv) = run(
        frames,
        domain,
        "eye = [0.0, 2.0, 1.5]\ndirection = [1.0, 0.0, 0.0]\nvertical_fov_deg = 0.01\nresolution = [1, 1]",
        method,
    );
    let d: Vec<f32> = (0..3)
        .map(|f| common::frame_f32(&dir.path().join("out"), "visibility_distance", f)[0])
        .collect();
    assert!((d[0] - 20.0).abs() < 1e-5, "{case_name}: clear: the wall at {}", d[0]);
    assert!((d[1] - 10.0).abs() < 1e-4, "{case_name}: α = 0.3: {}", d[1]);
    assert!((d[2] - 3.0).abs() < 1e-5, "{case_name}: α = 1: {}", d[2]);
    let limited: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    assert_eq!(limited, vec![0.0, 1.0, 1.0], "{case_name}");
}

#[test]
fn uniform_smoke_gives_c_over_alpha() {
    uniform_smoke(MeshKind::Rect, Method::Exact);
}

/// Issue 9: the same expectations for every other method × mesh kind.
#[test]
fn issue_9_uniform_smoke_over_methods_and_meshes() {
    for (kind, method) in common::issue_9_combinations() {
        uniform_smoke(kind, method);
    }
}

/// Bound on the fixed step's visibility-distance error in a two-layer field (m), for meshes
/// whose cell of nearest centre is the cell holding the point (a uniform lattice of boxes: the
/// rectilinear grid, whose march picks the nearest centre per axis, and its hexahedra, whose
/// centres' Voronoi cells are the hexahedra). Each step is given whole to the cell holding its
/// midpoint, so the only step attributed to the wrong layer is the one that straddles the layer
/// plane, and only its shorter part, at most h/2: from then on τ is off by at most |α₂ − α₁|·h/2.
/// Past that step both τ grow at α₂, so the distance where τ reaches C moves by at most
/// |α₂ − α₁|·h / (2·α₂). (On tetrahedra the nearest centre can lie across the layer plane for
/// points up to a cell size from it; along a ray rising 1 in 10 that is metres of ray, so no
/// useful bound exists there and that combination is not run, see below.)
fn fixed_step_layer_bound(a1: f64, a2: f64, h: f64) -> f64 {
    (a2 - a1).abs() * h / (2.0 * a2)
}

fn two_layers(kind: MeshKind, method: Method) {
    let case_name = format!("{kind:?} × {method:?}");
    // α = 0.1 below z = 1.5 m and 2.0 above; a ray from (0, 2, 0.5) rising at 1 in 10 crosses
    // z = 1.5 after L₁ = 10·√1.01 m with τ₁ = 0.1·L₁ ≈ 1.005, then needs (3 − τ₁)/2 more metres.
    let domain = common::box_domain(kind, [0.0; 3], [40.0, 4.0, 3.0], [80, 8, 12], &[]);
    let (a1, a2) = (0.1f32, 2.0f32);
    // No cell straddles z = 1.5 (a lattice plane), so the cell centre gives its layer.
    let alpha: Vec<f32> = common::cell_centres(&domain)
        .iter()
        .map(|c| if c[2] < 1.5 { a1 } else { a2 })
        .collect();
    let tolerance_fixed =
        common::step_of(&domain, method).map_or(0.0, |h| fixed_step_layer_bound(f64::from(a1), f64::from(a2), h));
    let (dir, _) = run(
        vec![alpha],
        domain,
        "eye = [0.0, 2.0, 0.5]\ndirection = [1.0, 0.0, 0.1]\nup = [0.0, 0.0, 1.0]\nvertical_fov_deg = 0.001\nresolution = [1, 1]",
        method,
    );
    let l1 = 10.0 * 1.01f64.sqrt();
    let tau1 = f64::from(a1) * l1;
    let want = l1 + (3.0 - tau1) / 2.0;
    let d = common::frame_f32(&dir.path().join("out"), "visibility_distance", 0)[0] as f64;
    assert!(
        (d - want).abs() < 1e-4 * want + tolerance_fixed,
        "{case_name}: {d} vs {want} (fixed-step bound {tolerance_fixed})"
    );
}

#[test]
fn two_layers_along_a_tilted_ray() {
    two_layers(MeshKind::Rect, Method::Exact);
}

/// Issue 9: the same expectation for every other method × mesh kind, except the fixed step on
/// tetrahedra (no useful bound, see [`fixed_step_layer_bound`]); exact on tetrahedra is run.
#[test]
fn issue_9_two_layers_over_methods_and_meshes() {
    let mut ran = 0;
    for (kind, method) in common::issue_9_combinations() {
        if kind == MeshKind::PolyTet && method != Method::Exact {
            continue;
        }
        two_layers(kind, method);
        ran += 1;
    }
    assert_eq!(ran, 6);
}

/// Where τ reaches C = 3 along the +x axis ray from x = 0 through the cell table of the
/// node-data run, α being the cell means of the nodes' α = 0.05·x (f32, as the reader gives
/// them), when the ray is cut into pieces of `piece` m from the eye and each piece is given to
/// the x cell (0.5 m wide) holding its midpoint: the exact traversal with `piece` = 0.5 (the
/// pieces are the cells), the fixed step with `piece` = its step. α depends on x only, so the
/// other axes do not matter; τ is linear within each piece, as the table's distance pass takes
/// it.
fn node_reach(piece: f64) -> f64 {
    let node = |i: usize| f64::from((0.05 * (0.5 * i as f64)) as f32);
    // Mean of the 8 corners in f64 then f32, as `MultiMesh::node_to_cell_mean`.
    let cell = |i: usize| f64::from((4.0 * (node(i) + node(i + 1)) / 8.0) as f32);
    let (mut tau, mut k) = (0.0, 0);
    loop {
        let (t0, t1) = (k as f64 * piece, ((k + 1) as f64 * piece).min(20.0));
        assert!(t0 < 20.0, "τ never reaches 3");
        let a = cell((0.5 * (t0 + t1) / 0.5) as usize);
        if tau + a * (t1 - t0) >= 3.0 {
            return t0 + (3.0 - tau) / a;
        }
        tau += a * (t1 - t0);
        k += 1;
    }
}

/// A node-data case on `domain`: frame 0 α = 0.5 everywhere, frame 1 α = 0.05·x at the nodes.
fn node_case(domain: Domain, nodes_x: Vec<f64>) -> sightline_input::Case {
    let nodes = nodes_x.len();
    common::synthetic_case_in(
        domain,
        Location::Node,
        SmokeQuantity::Extinction,
        vec![0.0, 1.0],
        vec![],
        move |i| {
            SmokeFrame::Extinction(if i == 0 {
                vec![0.5; nodes]
            } else {
                nodes_x.iter().map(|&x| (0.05 * x) as f32).collect()
            })
        },
    )
}

fn node_scene(dir: &std::path::Path, method: Method) -> String {
    format!(
        "[data]\npath = \"{d}/input/none.smv\"\n[camera]\neye = [0.0, 2.0, 1.5]\ndirection = [1.0, 0.0, 0.0]\nvertical_fov_deg = 0.01\nresolution = [1, 1]\n{trace}[output]\ndir = \"{d}/out\"\nanimation = \"none\"\n",
        d = dir.display(),
        trace = common::trace_section(method)
    )
}

/// Node data (FDS SLCF, SMOKE3D): distances come from a cell table of the same rays with each
/// cell's mean of its 8 nodes. Uniform α gives C/α exactly; a field rising linearly in x gives
/// the distance of that piecewise-constant cell field, [`node_reach`], which is within
/// τ''·Δx²/(8·α) ≈ 3 mm of the analytic √120 m.
fn node_data(method: Method) {
    let case_name = format!("Rect × {method:?}");
    let domain = common::box_domain(MeshKind::Rect, [0.0; 3], [20.0, 4.0, 3.0], [40, 8, 6], &[]);
    let Domain::Rectilinear(mm) = &domain else {
        unreachable!()
    };
    let grid = &mm.meshes()[0];
    let xs: Vec<f64> = (0..grid.node_count()).map(|n| grid.nodes(0)[n % 41]).collect();
    let dx = 0.5;
    let step = common::step_of(&domain, method);
    // Frame 0: α = 0.5 everywhere (S = 6 m); frame 1: α = 0.05·x, so τ(L) = 0.025 L² = 3 at
    // L = √120 ≈ 10.95 m.
    let case = node_case(domain, xs);
    let dir = tempfile::tempdir().unwrap();
    let plan =
        sightline::scene::plan_from_str(&node_scene(dir.path(), method), &dir.path().join("scene.toml")).unwrap();
    assert_eq!(plan.method, method);
    render_case(&plan, case, true).unwrap();
    let d0 = common::frame_f32(&dir.path().join("out"), "visibility_distance", 0)[0] as f64;
    let d1 = common::frame_f32(&dir.path().join("out"), "visibility_distance", 1)[0] as f64;
    assert!((d0 - 6.0).abs() < 1e-5, "{case_name}: {d0}");
    // The cell means are the cell-centre values 0.05·x_c: the midpoint rule is exact for a
    // linear α, so the cell field's τ equals 0.025·x² at every cell face, and in between it is
    // the chord of that parabola. τ = 3 falls in the cell 10.5–11 m (α = 0.5375, τ(10.5) =
    // 2.75625): L = 10.5 + 0.24375 / 0.5375 = 10.95349 m, 0.96 mm short of √120.
    let cells_reach = 10.5 + 0.24375 / 0.5375;
    assert!((node_reach(dx) - cells_reach).abs() < 1e-6, "{}", node_reach(dx));
    let want = node_reach(step.unwrap_or(dx));
    // Left: f32 weights (≤ 6e-8 relative on ≤ 20 m of pieces, about 1e-6 m), f32 node values
    // and means (≤ 1e-7 relative on τ, ≤ 1e-6 m here) and the f32 output (ulp 1e-6 m at 11 m).
    assert!((d1 - want).abs() < 1e-5, "{case_name}: {d1} vs {want}");
    // Where the pieces are the cells (exact, and a step dividing the 0.5 m cells from the eye at
    // x = 0), the result is the cell field's and within the chord error of √120: at most
    // τ''·Δx²/8 = 0.05·0.25/8 in τ, over α ≥ 0.525 in the cells near 10.95 m, ≤ 3.0 mm.
    if step.is_none_or(|h| (dx / h).fract() == 0.0) {
        assert!((d1 - cells_reach).abs() < 1e-5, "{case_name}: {d1} vs {cells_reach}");
        let bound = 0.05 * dx * dx / 8.0 / 0.525;
        assert!(
            (d1 - 120f64.sqrt()).abs() <= bound,
            "{case_name}: {d1} vs {} (bound {bound})",
            120f64.sqrt()
        );
    }
    // τ itself is the exact trilinear integral: 0.025 · 20² = 10 over the whole 20 m. With the
    // fixed step a piece may extend past the cell it is given to; the trilinear interpolant of a
    // field linear in x is that field also there, so τ stays exact.
    let tau1 = common::frame_f32(&dir.path().join("out"), "optical_depth", 1)[0] as f64;
    assert!((tau1 - 10.0).abs() < 1e-4, "{case_name}: {tau1}");
}

#[test]
fn node_data_visibility_distance() {
    node_data(Method::Exact);
}

/// Issue 9: the same expectations with the fixed step.
#[test]
fn issue_9_node_data_visibility_distance_over_methods() {
    for method in common::METHODS.into_iter().filter(|&m| m != Method::Exact) {
        node_data(method);
    }
}

/// Issue 9: node-located data needs grid nodes, which a polyhedral mesh does not have (the
/// trilinear basis is a rectilinear-cell notion): the job refuses it, with every method, before
/// writing anything.
#[test]
fn issue_9_node_data_is_refused_on_polyhedral_meshes() {
    for kind in [MeshKind::PolyHex, MeshKind::PolyTet] {
        for method in common::METHODS {
            let case_name = format!("{kind:?} × {method:?}");
            let domain = common::box_domain(kind, [0.0; 3], [20.0, 4.0, 3.0], [40, 8, 6], &[]);
            let Domain::Polyhedral(p) = &domain else { unreachable!() };
            let xs: Vec<f64> = p.points().iter().map(|q| q[0]).collect();
            let case = node_case(domain, xs);
            let dir = tempfile::tempdir().unwrap();
            let plan = sightline::scene::plan_from_str(&node_scene(dir.path(), method), &dir.path().join("scene.toml"))
                .unwrap();
            let err = render_case(&plan, case, true).expect_err(&case_name);
            assert!(
                err.to_string().contains("node-located data needs a rectilinear domain"),
                "{case_name}: {err}"
            );
            let out = dir.path().join("out");
            let written: Vec<_> = std::fs::read_dir(&out)
                .map(|d| d.map(|e| e.unwrap().file_name()).collect())
                .unwrap_or_default();
            assert!(
                written.is_empty(),
                "{case_name}: a refused run writes nothing: {written:?}"
            );
        }
    }
}
