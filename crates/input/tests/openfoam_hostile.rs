//! Hostile OpenFOAM input (testdata/bad/openfoam): each file replaces one file of the good
//! two-hexahedron case and must give a clear error of the expected kind that names the file —
//! never a panic, never an allocation of what a header claims. Plus truncation loops: every
//! prefix of good files (ASCII, binary, gzip) is rejected or read, without panicking.
use sightline_input::openfoam::{open, parse_field_bytes, parse_mesh_bytes, FoamOptions};
use sightline_input::{InputError, Limits};
use std::io::Write;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata")
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let t = to.join(e.file_name());
        if e.path().is_dir() {
            copy_dir(&e.path(), &t);
        } else {
            std::fs::copy(e.path(), t).unwrap();
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Want {
    Malformed,
    Limit,
    Unsupported,
    Mesh,
}

fn kind(e: &InputError) -> Option<Want> {
    match e {
        InputError::Malformed { .. } => Some(Want::Malformed),
        InputError::Limit { .. } => Some(Want::Limit),
        InputError::Unsupported { .. } => Some(Want::Unsupported),
        InputError::Mesh { .. } => Some(Want::Mesh),
        _ => None,
    }
}

#[test]
fn every_bad_file_gives_a_clear_error() {
    use Want::*;
    let table: &[(&str, Want, &str)] = &[
        ("boundary_missing_nfaces", Malformed, "no 'nFaces'"),
        ("boundary_overlapping", Mesh, "starts at face 9"),
        ("faces_compact_bad_offsets", Malformed, "offset"),
        ("faces_missing_point", Malformed, "point 99"),
        ("neighbour_negative", Malformed, "non-negative"),
        ("owner_count_beyond_file", Malformed, "truncated"),
        ("owner_huge_count", Limit, "4000000000"),
        ("owner_list_short", Malformed, "count is wrong"),
        ("owner_ten_for_eleven", Malformed, "10 owner entries for 11 faces"),
        // Issue 10: a uniform list claiming more owners than faces, refused before allocation.
        (
            "owner_uniform_beyond_faces",
            Limit,
            "claims 200000000 owner cells but the faces file holds 11",
        ),
        ("points.gz", Malformed, "gzip"),
        ("points_arch_label16", Unsupported, "label=16"),
        ("points_short_block", Malformed, "12 points"),
        ("points_truncated", Malformed, "truncated"),
        ("points_unclosed_comment", Malformed, "comment"),
        ("points_unknown_format", Malformed, "binery"),
        ("rho_binary_short", Malformed, "field values"),
        // Issue 10: 2 KB of gzip inflating past what a field of 2 cells and 11 faces can hold.
        ("rho_gzip_bomb", Limit, "gzip bomb"),
        (
            "rho_huge_uniform_list",
            Malformed,
            "4000000000 values but the mesh has 2 cells",
        ),
        ("rho_no_internal_field", Malformed, "internalField"),
        ("rho_not_a_number", Malformed, "nan"),
        ("rho_unterminated", Malformed, "expected"),
        ("rho_vector", Malformed, "volVectorField"),
        ("rho_wrong_count", Malformed, "3 values but the mesh has 2 cells"),
    ];
    let bad = root().join("bad/openfoam");
    let mut listed: Vec<String> = std::fs::read_dir(&bad)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    listed.sort();
    let mut names: Vec<String> = table.iter().map(|t| t.0.to_string()).collect();
    names.sort();
    assert_eq!(listed, names, "every file in testdata/bad/openfoam has a row here");
    let base = std::env::temp_dir().join(format!("sightline_foam_bad_{}", std::process::id()));
    for (i, &(name, want, needle)) in table.iter().enumerate() {
        let case = base.join(format!("c{i}"));
        copy_dir(&root().join("openfoam/two_hex"), &case);
        let stem = name.split('_').next().unwrap().trim_end_matches(".gz");
        let target = if stem == "rho" {
            case.join("0/rho")
        } else {
            let pm = case.join("constant/polyMesh");
            std::fs::remove_file(pm.join(stem)).unwrap();
            pm.join(if name.ends_with(".gz") {
                name.to_string()
            } else {
                stem.to_string()
            })
        };
        std::fs::copy(bad.join(name), &target).unwrap();
        let r = open(&case, &FoamOptions::default()).and_then(|c| c.sources[0].read(0).map(|_| ()));
        let e = match r {
            Ok(()) => panic!("{name}: read without error"),
            Err(e) => e,
        };
        let msg = e.to_string();
        println!("{name}: {msg}");
        assert_eq!(kind(&e), Some(want), "{name}: {msg}");
        assert!(msg.contains(needle), "{name}: '{needle}' not in: {msg}");
        let file_named = target.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            msg.contains(&file_named) || (want == Mesh && msg.contains("polyMesh")),
            "{name}: file not named: {msg}"
        );
        if want == Malformed && stem != "faces" && stem != "owner" || name == "owner_list_short" {
            assert!(
                msg.contains("line ") || msg.contains("byte offset"),
                "{name}: no place: {msg}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&base);
}

fn binary_points() -> Vec<u8> {
    let mut b =
        b"FoamFile\n{\n format binary;\n class vectorField;\n arch \"LSB;label=32;scalar=64\";\n}\n12\n(".to_vec();
    for z in [0.0f64, 1.0] {
        for y in [0.0f64, 1.0] {
            for x in [0.0f64, 1.0, 2.0] {
                for v in [x, y, z] {
                    b.extend_from_slice(&v.to_le_bytes());
                }
            }
        }
    }
    b.extend_from_slice(b")\n");
    b
}

#[test]
fn truncation_loop_never_panics() {
    let lim = Limits::default();
    let t = root().join("openfoam/two_hex");
    let mut files: Vec<(&str, Vec<u8>)> = ["points", "faces", "owner", "neighbour", "boundary"]
        .iter()
        .map(|k| (*k, std::fs::read(t.join("constant/polyMesh").join(k)).unwrap()))
        .collect();
    files.push(("points", binary_points()));
    for (kind, data) in &files {
        let full = parse_mesh_bytes(Path::new(kind), kind, data.clone(), &lim).unwrap();
        assert!(full > 0);
        let mut errors = 0;
        for n in 0..data.len() {
            match parse_mesh_bytes(Path::new(kind), kind, data[..n].to_vec(), &lim) {
                Err(e) => {
                    errors += 1;
                    assert!(e.to_string().starts_with(kind), "{e}");
                }
                // A prefix that still holds a complete list (trailing text cut) reads the same.
                Ok(m) => assert_eq!(m, full, "{kind}: prefix {n} read {m} items"),
            }
        }
        assert!(errors * 2 > data.len(), "{kind}: most prefixes must fail");
    }
    for f in ["0/rho", "0/Ysoot", "1.5/Ysoot"] {
        let data = std::fs::read(t.join(f)).unwrap();
        for n in 0..data.len() {
            let _ = parse_field_bytes(Path::new(f), data[..n].to_vec(), 2, 1, &lim);
        }
    }
}

#[test]
fn truncated_gzip_is_an_error() {
    let base = std::env::temp_dir().join(format!("sightline_foam_gz_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    copy_dir(&root().join("openfoam/two_hex"), &base);
    let pm = base.join("constant/polyMesh");
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    e.write_all(&binary_points()).unwrap();
    let gz = e.finish().unwrap();
    std::fs::remove_file(pm.join("points")).unwrap();
    for n in (0..gz.len()).step_by(7) {
        std::fs::write(pm.join("points.gz"), &gz[..n]).unwrap();
        let r = open(&base, &FoamOptions::default());
        let e = r.expect_err("truncated gzip read");
        assert!(e.to_string().contains("points.gz"), "{e}");
    }
    std::fs::write(pm.join("points.gz"), &gz).unwrap();
    assert!(open(&base, &FoamOptions::default()).is_ok());
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn real_file_truncations() {
    let Some(p) = sightline_testkit::shared_data("room_fire/openfoam_1m/constant/polyMesh/owner.gz") else {
        return;
    };
    let p = p.as_path();
    let raw = std::fs::read(p).unwrap();
    let mut d = flate2::read::GzDecoder::new(&raw[..]);
    let mut data = Vec::new();
    std::io::Read::read_to_end(&mut d, &mut data).unwrap();
    let lim = Limits::default();
    assert_eq!(parse_mesh_bytes(p, "owner", data.clone(), &lim).unwrap(), 28317);
    let mut errors = 0;
    for n in (0..data.len()).step_by(331) {
        match parse_mesh_bytes(p, "owner", data[..n].to_vec(), &lim) {
            Err(_) => errors += 1,
            // Only a cut in the trailing comment still reads, and reads everything.
            Ok(m) => assert!(
                m == 28317 && n + 120 > data.len(),
                "prefix {n} of {} read {m}",
                data.len()
            ),
        }
    }
    assert!(errors > 300);
}

mod mutations {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// Random byte edits of good files (ASCII and binary) never panic; whatever reads must
        /// stay within the limits.
        #[test]
        fn mutated_files_never_panic(edits in prop::collection::vec((0usize..4096, any::<u8>()), 1..8), which in 0usize..7) {
            let t = root().join("openfoam/two_hex");
            let (kind, mut data) = match which {
                0 => ("points", std::fs::read(t.join("constant/polyMesh/points")).unwrap()),
                1 => ("faces", std::fs::read(t.join("constant/polyMesh/faces")).unwrap()),
                2 => ("owner", std::fs::read(t.join("constant/polyMesh/owner")).unwrap()),
                3 => ("boundary", std::fs::read(t.join("constant/polyMesh/boundary")).unwrap()),
                4 => ("points", binary_points()),
                5 => ("field", std::fs::read(t.join("1.5/Ysoot")).unwrap()),
                _ => ("field", std::fs::read(t.join("1.5/U")).unwrap()),
            };
            for (pos, byte) in edits {
                let n = data.len();
                data[pos % n] = byte;
            }
            let lim = Limits::default().with_max_values(1 << 16).with_max_mesh_items(1 << 16);
            if kind == "field" {
                if let Ok(f) = parse_field_bytes(Path::new(kind), data, 2, 0, &lim) {
                    prop_assert_eq!(f.values.len(), 2 * f.comps);
                }
            } else if let Ok(n) = parse_mesh_bytes(Path::new(kind), kind, data, &lim) {
                prop_assert!(n as u64 <= lim.max_mesh_items + 1);
            }
        }
    }
}
