//! Fluent CFF through the job API: the shipped 1 m OpenFOAM room fire written as a 3-D CFF case
//! (`tools/make_cff_from_foam.py examples/room_fire/data 180 testdata/cff/room_fire_1m`)
//! renders the same optical depths as the OpenFOAM original (to 1e-6 in τ); the real 2-D room
//! case is inspected with its fields and refused for a camera view.
use sightline_job::{inspect, open_for, FrameSpec, Job, Plan};
use sightline_render::camera::{Aim, Camera, Viewport};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The paper's camera at the centre door (as `examples/api.rs`), 120 × 80 rays, t = 180 s,
/// α_m = 10 m²/g on ρ·Ysoot.
fn plan(data: PathBuf, eye: [f64; 3], dir: [f64; 3]) -> Plan {
    let camera = Camera::new(
        eye,
        Aim::Direction(dir),
        [0.0, 0.0, 1.0],
        Viewport::Plane {
            distance_m: 1.0,
            width_m: 2.4,
            height_m: 1.6,
        },
        [120, 80],
    )
    .unwrap();
    let mut plan = Plan::new(data, camera);
    plan.optics.mass_extinction_m2_per_kg = 10.0 * 1000.0;
    plan.data.field_names.density = "rho".into();
    plan.data.field_names.soot_mass_fraction = "Ysoot".into();
    plan.frames = FrameSpec::Times {
        times_s: vec![180.0],
        interpolate: false,
    };
    plan.output.images = false;
    plan
}

fn tau(plan: Plan) -> Vec<f32> {
    let case = open_for(&plan).unwrap();
    let job = Job::new(plan, case, None).unwrap();
    job.frame(0).unwrap().optical_depth
}

#[test]
fn cff_room_fire_renders_as_its_openfoam_original() {
    let foam = root().join("examples/room_fire/data");
    let cff = root().join("testdata/cff/room_fire_1m.cas.h5");
    let views = [
        ([0.5, 15.0, 2.0], [1.0, 0.0, 0.0]),
        ([29.0, 3.0, 8.0], [-1.0, 0.8, -0.3]),
    ];
    for (eye, dir) in views {
        let a = tau(plan(foam.clone(), eye, dir));
        let b = tau(plan(cff.clone(), eye, dir));
        assert_eq!(a.len(), b.len());
        let worst = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
        eprintln!("view from {eye:?}: largest |τ_OpenFOAM − τ_CFF| = {worst:e}");
        let smoky = a.iter().filter(|&&t| t > 0.1).count();
        assert!(
            smoky > a.len() / 10,
            "the view sees smoke ({smoky} of {} pixels)",
            a.len()
        );
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert!(
                (x - y).abs() <= 1e-6 * x.abs().max(1.0),
                "pixel {i}: OpenFOAM τ {x}, CFF τ {y}"
            );
        }
    }
    // The data file opened directly finds its case file.
    let dat = root().join("testdata/cff/room_fire_1m.dat.h5");
    let c = tau(plan(dat, [0.5, 15.0, 2.0], [1.0, 0.0, 0.0]));
    assert_eq!(c, tau(plan(cff, [0.5, 15.0, 2.0], [1.0, 0.0, 0.0])));
}

#[test]
fn cff_patches_keep_the_openfoam_classes() {
    let foam = inspect(&root().join("examples/room_fire/data")).unwrap();
    let cff = inspect(&root().join("testdata/cff/room_fire_1m.cas.h5")).unwrap();
    let classes = |r: &sightline_job::CaseReport| {
        r.polyhedral
            .as_ref()
            .unwrap()
            .patches
            .iter()
            .filter(|p| p.faces > 0)
            .map(|p| (p.name.clone(), p.faces, p.class))
            .collect::<Vec<_>>()
    };
    assert_eq!(classes(&foam), classes(&cff));
    assert_eq!(cff.cells, 8910);
    let listing = cff.listing.as_ref().unwrap();
    assert_eq!(listing.dimension, 3);
    assert_eq!(listing.times_s, vec![180.0]);
    let names: Vec<&str> = listing.fields.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["SV_DENSITY", "SV_YSOOT"]);
    assert_eq!(cff.sources[0].label, "SV_DENSITY*SV_YSOOT");
    let text = cff.to_string();
    assert!(text.contains("field 'SV_YSOOT' (cell data): 8910 values"), "{text}");
}

#[test]
fn a_2d_cff_case_is_inspected_but_not_rendered() {
    let room = root().join("testdata/cff/room.cas.h5");
    let r = inspect(&room).unwrap();
    assert_eq!(r.cells, 4338);
    let text = r.to_string();
    assert!(
        text.contains("2-D mesh") && text.contains("field 'SV_T' (cell data): 4338 values"),
        "{text}"
    );
    let e = open_for(&plan(room, [1.0, 1.0, 0.5], [1.0, 0.0, 0.0])).unwrap_err();
    assert!(e.to_string().contains("a camera view needs a 3-D case"), "{e}");
}

#[test]
fn cff_box_gives_the_analytic_optical_depth() {
    // tools/make_cff_fixtures.py: 4 unit cubes along x with K = 0.5, 1.0, 1.5, 2.0 /m (SV_EXT),
    // ρ = 1.2 kg/m³ and Ysoot = 0.01 (i + 1). The centre ray from x = 0.25 along +x crosses
    // 0.75 m of cell 0 and 1 m of each other cell.
    let data = root().join("testdata/cff/box.cas.h5");
    let mut p = plan(data.clone(), [0.25, 0.5, 0.5], [1.0, 0.0, 0.0]);
    p.cameras[0].camera = Camera::new(
        [0.25, 0.5, 0.5],
        Aim::Direction([1.0, 0.0, 0.0]),
        [0.0, 0.0, 1.0],
        Viewport::Plane {
            distance_m: 1.0,
            width_m: 1e-3,
            height_m: 1e-3,
        },
        [3, 3],
    )
    .unwrap();
    p.frames = FrameSpec::Times {
        times_s: vec![42.0],
        interpolate: false,
    };
    let mut ext = p.clone();
    ext.data.field_names.extinction = Some("SV_EXT".into());
    let t = tau(ext);
    let want = 0.5 * 0.75 + 1.0 + 1.5 + 2.0;
    assert!((t[4] as f64 - want).abs() < 1e-6, "τ {} vs {want}", t[4]);
    // ρ·Ysoot with α_m = 10 m²/g: τ = α_m Σ ρ Y L.
    let t = tau(p);
    let want = 1e4 * 1.2 * (0.01 * 0.75 + 0.02 + 0.03 + 0.04);
    assert!((t[4] as f64 - want).abs() < 1e-6 * want, "τ {} vs {want}", t[4]);
}
