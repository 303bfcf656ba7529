//! CGNS/HDF5 through the job API: every fixture of `testdata/cgns` (hexahedra, a MIXED section
//! of hexahedron, prisms, pyramids and tetrahedra, NGON_n/NFACE_n polyhedra, two zones) gives the
//! analytic optical depth of the box it describes; inspect lists its sections and fields; ADF
//! is refused through the dispatcher with the conversion to use.
use sightline_job::{inspect, open_for, FrameSpec, Job, Plan};
use sightline_render::camera::{Aim, Camera, Viewport};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/cgns")
        .join(name)
}

/// A near-parallel 3 × 3 bundle along +x from (0.25, 0.3, 0.4): the centre ray crosses 0.75 m
/// of cube 0 and 1 m of cubes 1-3 (off the pyramids' apex at the cube centres).
fn plan(data: PathBuf) -> Plan {
    let camera = Camera::new(
        [0.25, 0.3, 0.4],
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
    let mut plan = Plan::new(data, camera);
    plan.frames = FrameSpec::Times {
        times_s: vec![0.0],
        interpolate: false,
    };
    plan.output.images = false;
    plan
}

fn tau(plan: Plan) -> f64 {
    let case = open_for(&plan).unwrap();
    let job = Job::new(plan, case, None).unwrap();
    job.frame(0).unwrap().optical_depth[4] as f64
}

#[test]
fn every_cgns_fixture_gives_the_analytic_optical_depth() {
    for name in ["hexa.cgns", "mixed.cgns", "ngon.cgns", "two_zones.cgns"] {
        // EXT = 0.5 (i + 1) 1/m in cube i.
        let mut p = plan(fixture(name));
        p.data.field_names.extinction = Some("EXT".into());
        let want = 0.5 * 0.75 + 1.0 + 1.5 + 2.0;
        let t = tau(p);
        assert!((t - want).abs() < 1e-6, "{name}: τ {t} vs {want}");
        // ρ·Ysoot (Density 1.2, Ysoot 0.01 (i + 1)) with α_m = 1 m²/kg.
        let mut p = plan(fixture(name));
        p.optics.mass_extinction_m2_per_kg = 1.0;
        p.data.field_names.density = "rho".into();
        p.data.field_names.soot_mass_fraction = "Ysoot".into();
        let want = 1.2 * (0.01 * 0.75 + 0.02 + 0.03 + 0.04);
        let t = tau(p);
        assert!((t - want).abs() < 1e-6 * want.max(1.0), "{name}: τ {t} vs {want}");
    }
}

#[test]
fn cgns_inspect_and_adf() {
    let r = inspect(&fixture("mixed.cgns")).unwrap();
    assert_eq!(r.cells, 16);
    let text = r.to_string();
    assert!(text.contains("zone 'box/cells' (MIXED): 16 elements"), "{text}");
    assert!(text.contains("field 'EXT' (cell data): 16 values, 0.5 .. 2"), "{text}");
    let e = open_for(&plan(fixture("hexa_adf.cgns"))).unwrap_err();
    assert!(e.to_string().contains("adf2hdf"), "{e}");
}
