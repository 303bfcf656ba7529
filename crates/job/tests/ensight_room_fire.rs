//! Issue 15: the EnSight Gold export of the shipped 1 m room fire (`testdata/ensight/room_fire_1m`,
//! written by `tools/export_room_fire_ensight.py` from `examples/room_fire/data`) renders what
//! its OpenFOAM original renders: the same τ in every pixel to 1e-6, the same image statistics,
//! target τ and visibility distances, and the same line-of-sight ends (distance and class), with
//! the scene setting the classes of the EnSight boundary parts as OpenFOAM's patch types do.
//! Truth: the OpenFOAM reader on the original case (an independent reader of an independent
//! file format).
use sightline_field::SurfaceClass;
use sightline_job::{inspect, open_for, FrameSpec, Job, Plan, TargetSpec};
use sightline_render::camera::{Aim, Camera, Viewport};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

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
        times_s: vec![120.0, 180.0, 240.0],
        interpolate: false,
    };
    plan.output.images = false;
    plan.targets
        .push(TargetSpec::upright("window centre", [30.0, 15.0, 6.0], 2.0, 2.0, [0.0, 1.0, 0.0], false).unwrap());
    plan
}

#[test]
fn issue_15_ensight_room_fire_renders_as_the_openfoam_original() {
    let foam = root().join("examples/room_fire/data");
    let ens = root().join("testdata/ensight/room_fire_1m/room_fire.case");
    let views = [
        ([0.5, 15.0, 2.0], [1.0, 0.0, 0.0]),
        ([15.0, 0.5, 6.0], [0.2, 1.0, -0.1]),
    ];
    for (eye, dir) in views {
        let pf = plan(foam.clone(), eye, dir);
        let mut pe = plan(ens.clone(), eye, dir);
        // OpenFOAM's doors and windows are of type `patch` (openings); EnSight carries no types.
        pe.data.patch_classes = vec![
            ("doors".into(), SurfaceClass::Opening),
            ("windows".into(), SurfaceClass::Opening),
        ];
        let jf = Job::new(pf.clone(), open_for(&pf).unwrap(), None).unwrap();
        let je = Job::new(pe.clone(), open_for(&pe).unwrap(), None).unwrap();
        let (hf, he) = (&jf.camera_view().hits, &je.camera_view().hits);
        assert_eq!(hf.len(), he.len());
        let mut classes = [0usize; 3];
        for (a, b) in hf.iter().zip(he) {
            assert_eq!(a.class, b.class, "a line of sight ends on another kind of surface");
            assert!((a.t - b.t).abs() < 1e-9, "hit distance {} vs {}", a.t, b.t);
            classes[a.class.code() as usize] += 1;
        }
        println!("view from {eye:?}: pixels ending on wall/obstruction/opening {classes:?}");
        let mut worst = 0f64;
        let mut max_tau = 0f64;
        for k in 0..3 {
            let (a, b) = (jf.frame(k).unwrap(), je.frame(k).unwrap());
            assert_eq!(a.time_s, b.time_s);
            for (x, y) in a.optical_depth.iter().zip(&b.optical_depth) {
                let d = (*x as f64 - *y as f64).abs();
                assert!(d <= 1e-6 * (*x as f64).max(1.0), "τ {x} vs {y} at t = {}", a.time_s);
                worst = worst.max(d);
                max_tau = max_tau.max(*x as f64);
            }
            assert!(
                (a.stats.mean - b.stats.mean).abs() < 1e-6,
                "{:?} vs {:?}",
                a.stats,
                b.stats
            );
            assert!((a.stats.std_dev - b.stats.std_dev).abs() < 1e-6);
            assert_eq!(a.targets.len(), 1);
            let (ta, tb) = (&a.targets[0], &b.targets[0]);
            assert_eq!(ta.pixels, tb.pixels);
            if ta.pixels > 0 {
                let (x, y) = (ta.mean_optical_depth, tb.mean_optical_depth);
                assert!((x - y).abs() <= 1e-6 * x.max(1.0), "target τ {x} vs {y}");
            }
            assert_eq!(ta.visible, tb.visible);
        }
        println!("largest |Δτ| {worst:e} (largest τ {max_tau:.3})");
        // The smoke is real: the view is not blank at 240 s.
        assert!(max_tau > 0.5, "max τ {max_tau}");
    }
}

#[test]
fn issue_15_ensight_inspect_lists_parts_fields_and_times() {
    let ens = root().join("testdata/ensight/room_fire_1m/room_fire.case");
    let r = inspect(&ens).unwrap();
    assert_eq!(r.format, "EnSight Gold (C Binary)");
    assert_eq!(r.cells, 8910);
    let poly = r.polyhedral.as_ref().unwrap();
    let names: Vec<&str> = poly.patches.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["walls", "dropCeiling", "doors", "windows"]);
    let faces: Vec<u32> = poly.patches.iter().map(|p| p.faces).collect();
    assert_eq!(faces, [2924, 210, 24, 16], "as OpenFOAM's boundary file says");
    assert_eq!(r.sources.len(), 1);
    assert_eq!(r.sources[0].times_s, [120.0, 180.0, 240.0]);
    let l = r.listing.as_ref().unwrap();
    assert_eq!(l.times_s, [120.0, 180.0, 240.0]);
    let fields: Vec<&str> = l.fields.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(fields, ["Ysoot", "rho"]);
    assert_eq!(l.zones.len(), 5);
    let text = r.to_string();
    assert!(
        text.contains("zone 'fluid (part 1, volume)' (hexa8): 8910 elements"),
        "{text}"
    );
    // The OpenFOAM original at 120 s, its ρ range (the field is written with 6 digits).
    let rho = &l.fields[1];
    assert!(
        (rho.min - 0.845118).abs() < 1e-6 && (rho.max - 1.20384).abs() < 1e-5,
        "{rho:?}"
    );
}
