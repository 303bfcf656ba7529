//! Tests on the trimmed real fixtures in testdata/fds (2-mesh subsets of MIT-licensed FDS runs,
//! made by testdata/fds/trim.py; they run without the shared data).
use sightline_field::{Domain, Location, SmokeFrame};
use sightline_input::fds::{self, FdsOptions, InspectOptions, SliceFile, Smoke3dFile};
use sightline_input::{Limits, SourceKind};
use sightline_testkit::fds_writer;
use std::path::{Path, PathBuf};

fn fixture(case: &str, smv: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/fds")
        .join(case)
        .join(smv)
}

#[test]
fn fixtures_inspect() {
    for (c, s, version, meshes) in [
        ("room_fire_2mesh", "model.smv", "FDS 6.7.9", 2),
        ("stretched_2mesh", "stretched_mesh_example.smv", "FDS 6.7.9", 2),
        ("hfg_2mesh", "hfg_slice.smv", "FDS 6.9.1", 2),
    ] {
        let ins = fds::inspect(&fixture(c, s), &InspectOptions::default()).unwrap();
        assert_eq!(ins.format, version);
        assert_eq!(ins.meshes.len(), meshes);
        assert!(ins.files.iter().all(|f| f.status.starts_with("ok")), "{ins}");
        assert!(ins.files.iter().all(|f| f.frames == 3), "{ins}");
    }
}

/// The stretched fixture: TRNZ nodes as listed (6.67 m below z = 905, 25.7 m above), 3-D node
/// slices detected, and no smoke source (TEMPERATURE only).
#[test]
fn stretched_fixture() {
    let smv = fds::parse_smv_file(
        &fixture("stretched_2mesh", "stretched_mesh_example.smv"),
        &Limits::default(),
    )
    .unwrap();
    let z = &smv.meshes[0].nodes[2];
    assert_eq!(z.len(), 11);
    assert!(
        (z[1] - z[0] - 6.66667).abs() < 1e-4 && (z[4] - z[3] - 25.71429).abs() < 1e-4,
        "{z:?}"
    );
    assert!(smv.slices.iter().all(|s| s.is_3d() == Some(true)));
    let case = fds::open(
        &fixture("stretched_2mesh", "stretched_mesh_example.smv"),
        &FdsOptions::default(),
    )
    .unwrap();
    assert!(case.sources.is_empty());
    let ins = fds::inspect(
        &fixture("stretched_2mesh", "stretched_mesh_example.smv"),
        &InspectOptions::default(),
    )
    .unwrap();
    assert!(ins.meshes.iter().all(|m| m.stretched));
    assert_eq!(ins.obstructions, 2);
}

/// Room-fire fixture (meshes 1 and 5, frames 100/125/150): s3d-inverted K (mean of the 8 corner
/// nodes of each cell) against the SOOT EXTINCTION COEFFICIENT plane at z = 2 m: within 5 % in
/// the mean (fds.md §4.3 reports ~2 % on the full case).
#[test]
fn room_fire_fixture_s3d_vs_slice() {
    let smv = fixture("room_fire_2mesh", "model.smv");
    let case = fds::open(&smv, &FdsOptions::default()).unwrap();
    let Domain::Rectilinear(mm) = &case.domain else {
        panic!()
    };
    let src = &case.sources[0];
    assert_eq!(src.info().kind, SourceKind::FdsSmoke3d);
    assert_eq!(src.info().location, Location::Node);
    let (mut a, mut b) = (0f64, 0f64);
    for (m, f) in [(0usize, "model_1_3.sf"), (1, "model_5_3.sf")] {
        let sf = SliceFile::open(&smv.with_file_name(f), None, &Limits::default()).unwrap();
        let g = &mm.meshes()[m];
        let off = mm.node_offset(m) as usize;
        for fi in 0..3 {
            assert!((sf.times[fi] - src.info().times[fi]).abs() < 0.1);
            let v = sf.read_frame(fi).unwrap();
            let SmokeFrame::Extinction(k) = src.read(fi).unwrap() else {
                panic!()
            };
            for j in 0..50 {
                for i in 0..50 {
                    a += v[(i + 1) + 51 * (j + 1)] as f64;
                    b += (0..8)
                        .map(|c| k[off + g.node_index(i + (c & 1), j + ((c >> 1) & 1), 20 + ((c >> 2) & 1))] as f64)
                        .sum::<f64>()
                        / 8.0;
                }
            }
        }
    }
    println!("fixture: mean-K ratio s3d/slice = {:.4}", b / a);
    assert!(a > 0.0 && (b / a - 1.0).abs() < 0.05, "{}", b / a);
}

/// The writer's RLE encoder reproduces FDS's encoding of real frames byte for byte, and the
/// s3d writer reproduces the real file from the decoded bytes; the `.sz` maximum rounds to the
/// frame's largest byte.
#[test]
fn rle_and_s3d_writer_match_real_bytes() {
    for (c, f) in [("room_fire_2mesh", "model_1_1.s3d"), ("hfg_2mesh", "hfg_slice_1_1.s3d")] {
        let p = fixture(c, f);
        let s = Smoke3dFile::open(&p, None, &Limits::default()).unwrap();
        let frames: Vec<(f32, Vec<u8>, bool)> = (0..s.frames.len())
            .map(|i| (s.frames[i].time as f32, s.frame_bytes(i).unwrap(), false))
            .collect();
        let (bytes, sz) = fds_writer::smoke3d_file(s.cells, &frames, fds_writer::EmptyFrame::EmptyRecord);
        assert!(bytes == std::fs::read(&p).unwrap(), "{f}: writer bytes differ");
        // .sz: same n_out per frame.
        let real = fds::SzFile::open(&p.with_extension("s3d.sz")).unwrap();
        for (l, w) in real.lines.iter().zip(sz.iter()) {
            assert_eq!(l.n_out as usize, w.2);
            // The .sz maximum is the unrounded 254·(1 − e^(−K_m ρ Δx)) of the frame; the largest
            // byte is its NINT (found here; fds.md §4.3 says "the largest byte value").
            assert_eq!(l.max_value.round() as f32, w.3, "max byte of frame at t = {}", l.time);
        }
    }
}

/// hfg fixture (FDS 6.9.1 forms): OBST `! ID`, VENT `! IOR`, OPEN vents → openings.
#[test]
fn hfg_fixture_forms() {
    let smv = fds::parse_smv_file(&fixture("hfg_2mesh", "hfg_slice.smv"), &Limits::default()).unwrap();
    assert_eq!(smv.meshes[0].obsts[0].id.as_deref(), Some("OBST-1"));
    assert_eq!(smv.meshes[0].id, smv.meshes[1].id);
    let case = fds::open(&fixture("hfg_2mesh", "hfg_slice.smv"), &FdsOptions::default()).unwrap();
    let Domain::Rectilinear(mm) = &case.domain else {
        panic!()
    };
    // Mesh 1: OPEN at x = −1 and z = 2; mesh 2: x = +1 and z = 2; y = −1 is INERT.
    assert_eq!(mm.openings().len(), 4, "{:?}", mm.openings());
    assert_eq!(mm.surfaces().iter().filter(|s| s.name == "OBST-1").count(), 2);
    assert_eq!(case.sources[0].info().times.len(), 3);
    let ins = fds::inspect(&fixture("hfg_2mesh", "hfg_slice.smv"), &InspectOptions::default()).unwrap();
    assert_eq!(ins.obstruction_list[0].id, "OBST-1");
    assert_eq!(ins.obstruction_list[0].max, [0.0, 0.0, 0.2]);
    assert_eq!(ins.vent_list.iter().filter(|v| v.surface == "OPEN").count(), 4);
    assert!(ins.to_string().contains("OPEN x4"), "{ins}");
}

/// Truncating the real fixture files at many lengths never panics.
#[test]
fn fixture_truncation_never_panics() {
    let src = fixture("room_fire_2mesh", "model.smv");
    let dir = std::env::temp_dir().join(format!("sightline-fds-fixture-trunc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let names = [
        "model.smv",
        "model_1_3.sf",
        "model_5_3.sf",
        "model_1_1.s3d",
        "model_1_1.s3d.sz",
        "model_5_1.s3d",
        "model_5_1.s3d.sz",
    ];
    for n in names {
        std::fs::copy(src.with_file_name(n), dir.join(n)).unwrap();
    }
    let smv = dir.join("model.smv");
    let mut runs = 0;
    for n in names {
        let good = std::fs::read(dir.join(n)).unwrap();
        let step = (good.len() / 150).max(1);
        for len in (0..good.len()).step_by(step) {
            std::fs::write(dir.join(n), &good[..len]).unwrap();
            if let Ok(case) = fds::open(&smv, &FdsOptions::default()) {
                for s in &case.sources {
                    for f in 0..s.info().times.len() {
                        let _ = s.read(f);
                    }
                }
            }
            runs += 1;
        }
        std::fs::write(dir.join(n), &good).unwrap();
    }
    let _ = std::fs::remove_dir_all(&dir);
    println!("{runs} truncated fixture variants, no panic");
}

/// With no scan budget, inspect takes SMOKE3D ranges from the `.sz` maxima: the same maximum K
/// as reading every frame (the `.sz` maximum rounds to the largest byte).
#[test]
fn inspect_without_scanning_uses_sz() {
    let smv = fixture("room_fire_2mesh", "model.smv");
    let full = fds::inspect(&smv, &InspectOptions::default()).unwrap();
    let quick = fds::inspect(
        &smv,
        &InspectOptions {
            max_scan_bytes: 0,
            ..InspectOptions::default()
        },
    )
    .unwrap();
    for (a, b) in full.files.iter().zip(quick.files.iter()) {
        if a.keyword == "SMOKF3D" {
            assert!(b.status.contains(".sz"), "{}", b.status);
            assert_eq!(a.range.unwrap()[1], b.range.unwrap()[1]);
        } else {
            assert_eq!(b.range, None, "no .sf.bnd in the fixture");
        }
    }
}
