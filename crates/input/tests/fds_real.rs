//! Tests on the real FDS output in the shared data (`../shared/data/fds_real` beside the
//! repository; skipped with a reason when absent, an error under CI). Tests that loop over
//! cases, files or meshes assert how many ran, so a suite that silently shrinks fails.
use sightline_input::fds::{self, InspectOptions};
use std::path::PathBuf;

/// The `.smv` of a real case. `None` (skip) only when the whole `fds_real` set is absent; a
/// case missing from a present set, or one without exactly one `.smv`, is an error.
fn real(case: &str) -> Option<PathBuf> {
    let d = sightline_testkit::shared_data("fds_real")?.join(case);
    let smv: Vec<PathBuf> = std::fs::read_dir(&d)
        .unwrap_or_else(|e| panic!("{}: {e} (the fds_real data set is incomplete)", d.display()))
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "smv"))
        .collect();
    assert_eq!(smv.len(), 1, "{}: expected one .smv, found {smv:?}", d.display());
    smv.into_iter().next()
}

const CASES: [&str; 6] = [
    "fds_toolbox_demohaus2",
    "fdsreader_smoke_sensor",
    "fdsreader_vort3d_plot3d",
    "fdsvismap_room_fire",
    "pyfdstools_hfg_slice",
    "pyfdstools_stretched_mesh",
];

#[test]
fn inspect_every_real_case() {
    let mut ran = 0;
    for c in CASES {
        let Some(smv) = real(c) else { return };
        let ins = fds::inspect(&smv, &InspectOptions::default()).unwrap_or_else(|e| panic!("{c}: {e}"));
        println!("{ins}");
        assert!(!ins.meshes.is_empty());
        let json = ins.to_json();
        assert!(json.contains("\"meshes\""));
        ran += 1;
    }
    println!("{ran} real cases inspected");
    assert_eq!(ran, 6);
}

use sightline_field::{Domain, Location, SmokeFrame};
use sightline_input::fds::{FdsOptions, SliceFile};
use sightline_input::{InputError, Limits, SourceKind};
use sightline_testkit::fds_writer;

/// The mesh-6 SMOKE3D file of the room fire is absent: open fails naming it, unless the mesh
/// may be read as clear, which then warns.
#[test]
fn room_fire_missing_s3d_is_named_and_optional() {
    let Some(smv) = real("fdsvismap_room_fire") else { return };
    match fds::open(&smv, &FdsOptions::default()) {
        Err(InputError::Missing { path, place, .. }) => {
            assert!(path.ends_with("model_6_1.s3d"), "{}", path.display());
            assert_eq!(place, sightline_input::Place::Line(1805));
        }
        other => panic!("expected Missing, got {other:?}"),
    }
    let opts = FdsOptions {
        missing_mesh_as_clear: true,
        ..FdsOptions::default()
    };
    let case = fds::open(&smv, &opts).unwrap();
    assert!(
        case.warnings.iter().any(|w| w.contains("model_6_1.s3d")),
        "{:?}",
        case.warnings
    );
    assert_eq!(case.format, "FDS 6.7.9");
    let src = &case.sources[0];
    assert_eq!(src.info().kind, SourceKind::FdsSmoke3d);
    assert_eq!(src.info().location, Location::Node);
    assert_eq!(src.info().times.len(), 151);
    let Domain::Rectilinear(mm) = &case.domain else {
        panic!()
    };
    assert_eq!(mm.meshes().len(), 8);
    let frame = src.read(150).unwrap();
    assert_eq!(frame.len(), mm.node_count());
    // Mesh 6 (index 5) reads as zeros.
    let (a, b) = (mm.node_offset(5) as usize, mm.node_offset(6) as usize);
    let SmokeFrame::Extinction(v) = frame else { panic!() };
    assert!(v[a..b].iter().all(|&x| x == 0.0));
    assert!(v.iter().any(|&x| x > 0.1));
}

/// s3d-inverted K against the cell-centred SOOT EXTINCTION COEFFICIENT plane at z = 2 m
/// (cells 2.0–2.1 m): each slice cell is compared with the mean of its 8 corner nodes from the
/// s3d. fds.md §4.3 reports ~2 % agreement in the mean; asserted within 5 %.
#[test]
fn room_fire_s3d_matches_extinction_slice() {
    let Some(smv) = real("fdsvismap_room_fire") else { return };
    let opts = FdsOptions {
        missing_mesh_as_clear: true,
        prefer: Some(SourceKind::FdsSmoke3d),
        ..FdsOptions::default()
    };
    let case = fds::open(&smv, &opts).unwrap();
    let Domain::Rectilinear(mm) = &case.domain else {
        panic!()
    };
    let src = &case.sources[0];
    let dir = smv.parent().unwrap();
    let (mut sum_slice, mut sum_s3d, mut n) = (0f64, 0f64, 0usize);
    let s3d_times = src.info().times.clone();
    let frames: Vec<SmokeFrame> = (0..s3d_times.len()).step_by(10).map(|f| src.read(f).unwrap()).collect();
    for m in [0usize, 1, 2, 3, 4, 6, 7] {
        let sf = SliceFile::open(&dir.join(format!("model_{}_3.sf", m + 1)), None, &Limits::default()).unwrap();
        assert_eq!(sf.bounds, [0, 50, 0, 50, 21, 21]);
        let g = &mm.meshes()[m];
        let off = mm.node_offset(m) as usize;
        for (fi, f) in (0..s3d_times.len()).step_by(10).enumerate() {
            // Nearest slice frame in time.
            let t = s3d_times[f];
            let (sfi, _) = sf
                .times
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs()))
                .unwrap();
            assert!((sf.times[sfi] - t).abs() < 0.1, "t {t} vs {}", sf.times[sfi]);
            let vals = sf.read_frame(sfi).unwrap();
            let SmokeFrame::Extinction(k) = &frames[fi] else {
                panic!()
            };
            for j in 0..50 {
                for i in 0..50 {
                    // File index (ii, jj) = (i+1, j+1): cell (i, j, 20).
                    let ks = vals[(i + 1) + 51 * (j + 1)] as f64;
                    let mut kn = 0f64;
                    for (di, dj, dk) in (0..8).map(|c| (c & 1, (c >> 1) & 1, (c >> 2) & 1)) {
                        kn += k[off + g.node_index(i + di, j + dj, 20 + dk)] as f64;
                    }
                    sum_slice += ks;
                    sum_s3d += kn / 8.0;
                    n += 1;
                }
            }
        }
    }
    let ratio = sum_s3d / sum_slice;
    println!(
        "room fire z = 2 m: mean K slice {:.5} 1/m, mean K from s3d {:.5} 1/m, ratio {ratio:.4} over {n} cell-frames",
        sum_slice / n as f64,
        sum_s3d / n as f64
    );
    assert!(sum_slice > 0.0);
    assert!((ratio - 1.0).abs() < 0.05, "ratio {ratio}");
}

/// The fixture writer reproduces the real 3-D slice files byte for byte from the parsed values.
#[test]
fn writer_reproduces_real_3d_slices() {
    let Some(smv) = real("pyfdstools_stretched_mesh") else {
        return;
    };
    let dir = smv.parent().unwrap();
    for m in 1..=14 {
        let p = dir.join(format!("stretched_mesh_example_{m}_1.sf"));
        let sf = SliceFile::open(&p, None, &Limits::default()).unwrap();
        assert_eq!(sf.times.len(), 3);
        let frames: Vec<(f32, Vec<f32>)> = (0..3)
            .map(|f| (sf.times[f] as f32, sf.read_frame(f).unwrap()))
            .collect();
        let b = sf.bounds.map(|x| x as i32);
        let bytes = fds_writer::slice_file(&sf.label, &sf.short_label, &sf.units, b, &frames);
        let real = std::fs::read(&p).unwrap();
        assert_eq!(bytes.len(), real.len(), "{}", p.display());
        assert!(bytes == real, "{} differs from the writer's bytes", p.display());
    }
}

/// The 3-D node slice of the stretched case assembled over 14 meshes of 3 resolutions: nodes
/// that two meshes share (same coordinates) carry nearly the same temperature in both pieces (FDS
/// computes interface nodes from the same cells via ghost cells; coarse/fine interfaces differ a
/// little): mean spread < 0.1 °C, worst < 1.5 °C.
#[test]
fn stretched_3d_slice_assembles_consistently() {
    let Some(smv_path) = real("pyfdstools_stretched_mesh") else {
        return;
    };
    let smv = fds::parse_smv_file(&smv_path, &Limits::default()).unwrap();
    assert!(smv.meshes.iter().all(|m| m.nodes[2]
        .windows(3)
        .any(|w| ((w[2] - w[1]) - (w[1] - w[0])).abs() > 1.0)));
    let mut warnings = Vec::new();
    let (mm, _) = fds::build_domain(&smv, &Limits::default(), &mut warnings).unwrap();
    let mut pieces = Vec::new();
    for e in &smv.slices {
        assert_eq!(e.is_3d(), Some(true));
        let f = SliceFile::open(&smv.file_path(&e.file), None, &Limits::default()).unwrap();
        pieces.push(fds::SlicePiece::new(&mm, e.mesh - 1, f, Location::Node).unwrap());
    }
    let r = fds::Slice3dReader::new(
        &mm,
        "TEMPERATURE".into(),
        "C".into(),
        sightline_field::SmokeQuantity::SootDensity,
        Location::Node,
        pieces,
        1.0,
        None,
        &mut warnings,
    )
    .unwrap();
    use sightline_input::FrameReader;
    let SmokeFrame::SootDensity(v) = r.read(2).unwrap() else {
        panic!()
    };
    assert!(v.iter().all(|&t| t > 0.0), "every node of every mesh is covered");
    // Shared nodes.
    let mut pos: std::collections::HashMap<(i64, i64, i64), Vec<f32>> = Default::default();
    for (m, g) in mm.meshes().iter().enumerate() {
        let off = mm.node_offset(m) as usize;
        let [nx, ny, nz] = g.cells();
        for k in 0..=nz {
            for j in 0..=ny {
                for i in 0..=nx {
                    let key = (
                        (g.nodes(0)[i] * 10.0).round() as i64,
                        (g.nodes(1)[j] * 10.0).round() as i64,
                        (g.nodes(2)[k] * 10.0).round() as i64,
                    );
                    pos.entry(key).or_default().push(v[off + g.node_index(i, j, k)]);
                }
            }
        }
    }
    let shared: Vec<&Vec<f32>> = pos.values().filter(|x| x.len() > 1).collect();
    assert!(shared.len() > 100, "{} shared nodes", shared.len());
    let spread: Vec<f32> = shared
        .iter()
        .map(|x| x.iter().copied().fold(f32::MIN, f32::max) - x.iter().copied().fold(f32::MAX, f32::min))
        .collect();
    let worst = spread.iter().copied().fold(0f32, f32::max);
    let mean = spread.iter().sum::<f32>() / spread.len() as f32;
    // A wrong index mapping mixes heights (the temperature spans 3.8–27.6 C with height), which
    // gives disagreements of several degrees.
    println!(
        "{} shared nodes, mean disagreement {mean} C, worst {worst} C",
        shared.len()
    );
    assert!(mean < 0.1 && worst < 1.5, "mean {mean}, worst {worst}");
}

/// Every real SMOKE3D file decodes, and re-encoding its frames with the writer reproduces the
/// file byte for byte (FDS 6.7.5, 6.7.9, 6.9.1 writers).
#[test]
fn real_s3d_files_reencode_byte_for_byte() {
    let mut checked = 0;
    for c in ["fdsvismap_room_fire", "pyfdstools_hfg_slice", "fdsreader_smoke_sensor"] {
        let Some(smv) = real(c) else { return };
        for e in std::fs::read_dir(smv.parent().unwrap()).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_none_or(|x| x != "s3d") {
                continue;
            }
            let s = fds::Smoke3dFile::open(&p, None, &Limits::default()).unwrap();
            let frames: Vec<(f32, Vec<u8>, bool)> = (0..s.frames.len())
                .map(|i| (s.frames[i].time as f32, s.frame_bytes(i).unwrap(), false))
                .collect();
            let (bytes, _) = fds_writer::smoke3d_file(s.cells, &frames, fds_writer::EmptyFrame::EmptyRecord);
            assert!(bytes == std::fs::read(&p).unwrap(), "{}", p.display());
            checked += 1;
        }
    }
    println!("{checked} real .s3d files re-encoded byte for byte");
    // 7 (room fire; mesh 6's is absent) + 12 (hfg_slice) + 8 (smoke_sensor).
    assert_eq!(checked, 27);
}

/// `open` on every real case with missing meshes read as clear: what it picks.
#[test]
fn open_every_real_case() {
    let opts = FdsOptions {
        missing_mesh_as_clear: true,
        ..FdsOptions::default()
    };
    let mut ran = 0;
    for (c, expect) in [
        ("fdsvismap_room_fire", Some(SourceKind::FdsSmoke3d)),
        ("pyfdstools_hfg_slice", Some(SourceKind::FdsSmoke3d)),
        ("fdsreader_smoke_sensor", Some(SourceKind::FdsSmoke3d)),
        ("pyfdstools_stretched_mesh", None),
    ] {
        let Some(smv) = real(c) else { return };
        let case = fds::open(&smv, &opts).unwrap_or_else(|e| panic!("{c}: {e}"));
        println!("{c}: {case:?}");
        assert_eq!(case.sources.first().map(|s| s.info().kind), expect, "{c}");
        if let Some(s) = case.sources.first() {
            let f = s.read(s.info().times.len() - 1).unwrap();
            assert_eq!(Some(f.len()), case.domain.sample_count(s.info().location));
        }
        ran += 1;
    }
    // demohaus2: no SMOKE3D file, but a SOOT OPTICAL DENSITY and a SOOT VISIBILITY plane
    // (one mesh's piece each): the 2-D planes are its sources, and the dead SMOKE3D is said.
    if let Some(smv) = real("fds_toolbox_demohaus2") {
        let case = fds::open(&smv, &FdsOptions::default()).unwrap();
        let kinds: Vec<SourceKind> = case.sources.iter().map(|s| s.info().kind).collect();
        assert!(
            !kinds.is_empty() && kinds.iter().all(|&k| k == SourceKind::FdsSlice2d),
            "{kinds:?}"
        );
        assert!(
            case.warnings
                .iter()
                .any(|w| w.contains("SMOKE3D") && w.contains("not sources")),
            "{:?}",
            case.warnings
        );
        ran += 1;
    }
    // No smoke data at all: the soot SMOKE3D files are not in this snapshot.
    let c = "fdsreader_vort3d_plot3d";
    let Some(smv) = real(c) else { return };
    let e = fds::open(&smv, &FdsOptions::default()).unwrap_err();
    assert!(matches!(e, InputError::Missing { .. }), "{c}: {e}");
    println!("{c}: {e}");
    ran += 1;
    println!("{ran} real cases opened");
    assert_eq!(ran, 6);
}

/// smoke_sensor (FDS 6.7.5): s3d-inverted K at the nodes of the SOOT EXTINCTION COEFFICIENT node
/// plane k = 9 (z = 2.25 m). fds.md reports the s3d running 5–12 % low there (node averages
/// include solid and ghost cells); asserted within 20 %.
#[test]
fn smoke_sensor_s3d_vs_node_plane() {
    let Some(smv) = real("fdsreader_smoke_sensor") else {
        return;
    };
    let case = fds::open(&smv, &FdsOptions::default()).unwrap();
    let Domain::Rectilinear(mm) = &case.domain else {
        panic!()
    };
    let src = &case.sources[0];
    let dir = smv.parent().unwrap();
    let (mut a, mut b) = (0f64, 0f64);
    for m in 0..2 {
        let sf = SliceFile::open(
            &dir.join(format!("smoke_sensor_000{}_01.sf", m + 1)),
            None,
            &Limits::default(),
        )
        .unwrap();
        assert_eq!(sf.bounds, [0, 24, 0, 36, 9, 9]);
        let g = &mm.meshes()[m];
        let off = mm.node_offset(m) as usize;
        for f in (0..src.info().times.len()).step_by(25) {
            let t = src.info().times[f];
            let sfi = sf.times.iter().position(|&x| (x - t).abs() < 0.05).unwrap();
            let v = sf.read_frame(sfi).unwrap();
            let SmokeFrame::Extinction(k) = src.read(f).unwrap() else {
                panic!()
            };
            for j in 0..=36 {
                for i in 0..=24 {
                    a += v[i + 25 * j] as f64;
                    b += k[off + g.node_index(i, j, 9)] as f64;
                }
            }
        }
    }
    println!("smoke_sensor k = 9: mean-K ratio s3d/slice = {:.4}", b / a);
    assert!(a > 0.0 && (b / a - 1.0).abs() < 0.2, "{}", b / a);
}

/// A Plot3D quantity named by the user (vort3d, TEMPERATURE read as a fuel concentration just
/// to exercise the path): one frame at t = 10.06 s, values as stored.
#[test]
fn plot3d_named_quantity() {
    let Some(smv_path) = real("fdsreader_vort3d_plot3d") else {
        return;
    };
    let smv = fds::parse_smv_file(&smv_path, &Limits::default()).unwrap();
    let mut w = Vec::new();
    let (mm, _) = fds::build_domain(&smv, &Limits::default(), &mut w).unwrap();
    let opts = FdsOptions {
        missing_mesh_as_clear: true,
        ..FdsOptions::default()
    };
    let r = fds::open_plot3d_quantity(
        &smv,
        &mm,
        "temperature",
        sightline_field::SmokeQuantity::FuelConcentration,
        &opts,
        &mut w,
    )
    .unwrap();
    use sightline_input::FrameReader;
    assert_eq!(r.info().times[0], 10.06);
    let SmokeFrame::FuelConcentration(v) = r.read(0).unwrap() else {
        panic!()
    };
    assert_eq!(v.len(), mm.node_count());
    let lo = v.iter().copied().fold(f32::MAX, f32::min);
    let hi = v.iter().copied().fold(f32::MIN, f32::max);
    println!("vort3d TEMPERATURE at 10.06 s: {lo} … {hi} C");
    // inspect() found 19.999 … 69.32 C over both meshes at 10.06 s.
    assert!(lo > 19.0 && hi < 100.0);
}

/// Plot3D reader against FDS's own `.q.bnd` (min max of each of the 5 quantities, written by
/// FDS from the same arrays): equal to float precision.
#[test]
fn plot3d_ranges_match_q_bnd() {
    let Some(smv) = real("fdsreader_vort3d_plot3d") else {
        return;
    };
    for m in 1..=2 {
        let p = smv.with_file_name(format!("vort3d_80_000{m}_00000010_06.q"));
        let q = fds::Plot3dFile::open(&p, None, &Limits::default()).unwrap();
        assert_eq!(q.nodes, [25, 37, 13]);
        let bnd = std::fs::read_to_string(p.with_extension("q.bnd")).unwrap();
        for (k, line) in bnd.lines().take(5).enumerate() {
            let v = q.read_quantity(k).unwrap();
            let lo = v.iter().copied().fold(f32::MAX, f32::min) as f64;
            let hi = v.iter().copied().fold(f32::MIN, f32::max) as f64;
            let want: Vec<f64> = line.split_whitespace().map(|x| x.parse().unwrap()).collect();
            let tol = 1e-5 * want[1].abs().max(want[0].abs()).max(1e-3);
            assert!(
                (lo - want[0]).abs() <= tol && (hi - want[1]).abs() <= tol,
                "mesh {m} q{k}: {lo}..{hi} vs {want:?}"
            );
        }
    }
}

/// Slice values against FDS's `.sf.bnd` (time min max per frame, FDS 6.7.x): for cell-centred
/// slices FDS leaves the extra leading layer out of min/max (fds.md §3.2), so min/max over the
/// kept cells must match the file exactly, which checks the layer-dropping rule on real data.
#[test]
fn slice_ranges_match_sf_bnd() {
    let (mut checked, mut files) = (0, 0);
    for (c, pattern, cell) in [
        ("fdsvismap_room_fire", "model_{}_3.sf", true),
        ("pyfdstools_stretched_mesh", "stretched_mesh_example_{}_1.sf", false),
    ] {
        let Some(smv) = real(c) else { return };
        for m in 1..=14 {
            let p = smv.with_file_name(pattern.replace("{}", &m.to_string()));
            if !p.exists() {
                continue;
            }
            let sf = SliceFile::open(&p, None, &Limits::default()).unwrap();
            files += 1;
            let b = sf.bounds;
            let ext: Vec<usize> = (0..3).map(|a| (b[2 * a + 1] - b[2 * a] + 1) as usize).collect();
            let bnd = std::fs::read_to_string(format!("{}.bnd", p.display())).unwrap();
            for (f, line) in bnd.lines().enumerate().take(sf.times.len()) {
                let want: Vec<f64> = line.split_whitespace().map(|x| x.parse().unwrap()).collect();
                assert!((want[0] - sf.times[f]).abs() < 1e-4 * want[0].abs().max(1.0));
                let v = sf.read_frame(f).unwrap();
                let (mut lo, mut hi) = (f64::MAX, f64::MIN);
                for k in 0..ext[2] {
                    for j in 0..ext[1] {
                        for i in 0..ext[0] {
                            let skip = |ii: usize, a: usize| cell && ext[a] > 1 && ii == 0;
                            if skip(i, 0) || skip(j, 1) || skip(k, 2) {
                                continue;
                            }
                            let x = v[i + ext[0] * (j + ext[1] * k)] as f64;
                            lo = lo.min(x);
                            hi = hi.max(x);
                        }
                    }
                }
                let tol = 1e-5 * want[2].abs().max(1e-6);
                assert!(
                    (lo - want[1]).abs() <= tol && (hi - want[2]).abs() <= tol,
                    "{} frame {f}: {lo}..{hi} vs {want:?}",
                    p.display()
                );
                checked += 1;
            }
        }
    }
    println!("{checked} slice frames of {files} files match their .sf.bnd");
    // 8 room-fire meshes of 151 frames and 14 stretched meshes of 3 frames.
    assert_eq!(files, 22);
    assert_eq!(checked, 8 * 151 + 14 * 3);
}

/// TRN node lists (printed with 5 decimals) against FDS's float32 `.xyz` grid files: every node
/// coordinate agrees to 1e-5 m + 1e-7 relative (the .smv rounding, and float32 at ~3000 m).
#[test]
fn trn_nodes_match_xyz_files() {
    let mut checked = 0;
    for (c, prefix) in [
        ("pyfdstools_stretched_mesh", "stretched_mesh_example"),
        ("pyfdstools_hfg_slice", "hfg_slice"),
    ] {
        let Some(smv_path) = real(c) else { return };
        let smv = fds::parse_smv_file(&smv_path, &Limits::default()).unwrap();
        for (m, mesh) in smv.meshes.iter().enumerate() {
            let b = std::fs::read(smv_path.with_file_name(format!("{prefix}_{}.xyz", m + 1))).unwrap();
            let i32at = |o: usize| i32::from_le_bytes(b[o..o + 4].try_into().unwrap()) as usize;
            let (nx, ny, nz) = (i32at(4), i32at(8), i32at(12));
            assert_eq!(
                [nx, ny, nz],
                [mesh.nodes[0].len(), mesh.nodes[1].len(), mesh.nodes[2].len()]
            );
            let n = nx * ny * nz;
            let f = |a: usize, idx: usize| {
                f32::from_le_bytes(b[24 + 4 * (a * n + idx)..28 + 4 * (a * n + idx)].try_into().unwrap()) as f64
            };
            for k in 0..nz {
                for j in 0..ny {
                    for i in 0..nx {
                        let idx = i + nx * (j + ny * k);
                        for (a, want) in [(0, mesh.nodes[0][i]), (1, mesh.nodes[1][j]), (2, mesh.nodes[2][k])] {
                            let got = f(a, idx);
                            assert!(
                                (got - want).abs() <= 1e-5 + 1e-7 * want.abs(),
                                "{c} mesh {} axis {a}: {got} vs {want}",
                                m + 1
                            );
                        }
                    }
                }
            }
            checked += 1;
        }
    }
    println!("{checked} meshes' TRN lists match their .xyz files");
    assert_eq!(checked, 18);
}

/// Solid cells from the OBST lines against FDS's own IBLK in the `.xyz` files (0 where all 8
/// cells around a node are solid): for every interior node, IBLK = 0 exactly when the domain has
/// all 8 surrounding cells blocked.
#[test]
fn obstruction_cells_match_xyz_iblank() {
    let (mut zero_nodes, mut meshes) = (0, 0);
    for (c, prefix) in [
        ("pyfdstools_stretched_mesh", "stretched_mesh_example"),
        ("pyfdstools_hfg_slice", "hfg_slice"),
    ] {
        let Some(smv_path) = real(c) else { return };
        let smv = fds::parse_smv_file(&smv_path, &Limits::default()).unwrap();
        let mut w = Vec::new();
        let (mm, _) = fds::build_domain(&smv, &Limits::default(), &mut w).unwrap();
        for (m, g) in mm.meshes().iter().enumerate() {
            let b = std::fs::read(smv_path.with_file_name(format!("{prefix}_{}.xyz", m + 1))).unwrap();
            let [cx, cy, cz] = g.cells();
            let (nx, ny, nz) = (cx + 1, cy + 1, cz + 1);
            let n = nx * ny * nz;
            let iblk =
                |idx: usize| i32::from_le_bytes(b[24 + 12 * n + 4 * idx..28 + 12 * n + 4 * idx].try_into().unwrap());
            for k in 1..nz - 1 {
                for j in 1..ny - 1 {
                    for i in 1..nx - 1 {
                        let solid = (0..8).all(|q| {
                            let c = g.cell_index(i - 1 + (q & 1), j - 1 + ((q >> 1) & 1), k - 1 + ((q >> 2) & 1));
                            g.blockers()[c] != sightline_field::GAS
                        });
                        let z = iblk(i + nx * (j + ny * k)) == 0;
                        assert_eq!(z, solid, "{c} mesh {} node {i},{j},{k}", m + 1);
                        zero_nodes += usize::from(z);
                    }
                }
            }
            meshes += 1;
        }
    }
    println!("{meshes} meshes: {zero_nodes} interior nodes inside solids, all matching IBLK");
    assert_eq!(meshes, 18);
    assert!(zero_nodes > 0);
}
