//! Hostile VTK input (testdata/bad/vtk): each file must give a clear error of the expected
//! kind naming the file (and, for malformed data, the place) — never a panic, never an
//! allocation of what a header claims. Plus truncation loops over good legacy (ASCII, binary)
//! and XML files, and over a real foamToVTK file when the shared data (`../shared/data` beside
//! the repository) are present.
use sightline_input::vtk::{open, parse_bytes, VtkOptions};
use sightline_input::{InputError, Limits};
use std::path::{Path, PathBuf};

fn bad() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/bad/vtk")
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Want {
    Malformed,
    Limit,
    Unsupported,
    Missing,
}

fn kind(e: &InputError) -> Option<Want> {
    match e {
        InputError::Malformed { .. } => Some(Want::Malformed),
        InputError::Limit { .. } => Some(Want::Limit),
        InputError::Unsupported { .. } => Some(Want::Unsupported),
        InputError::Missing { .. } => Some(Want::Missing),
        _ => None,
    }
}

#[test]
fn every_bad_file_gives_a_clear_error() {
    use Want::*;
    let table: &[(&str, Want, &str)] = &[
        ("bad_number.vtk", Malformed, "x1.1"),
        ("binary_points_short.vtk", Malformed, "truncated"),
        ("cells_size_wrong.vtk", Malformed, "cell"),
        ("huge_points.vtk", Limit, "4000000000"),
        // Issue 10: headers claiming a 640³ grid beside 8 values fail before the grid exists.
        ("legacy_huge_dimensions.vtk", Malformed, "262144000 points"),
        ("missing_point.vtk", Malformed, "point 99"),
        ("not_vtk.vtk", Malformed, "# vtk DataFile Version"),
        ("points_beyond_file.vtk", Malformed, "truncated"),
        ("series_missing_file.vtk.series", Missing, "nope_t000.vtk"),
        ("series_not_json.vtk.series", Malformed, "JSON"),
        ("types_count_mismatch.vtk", Malformed, "CELL_TYPES"),
        ("unknown_cell_type.vtk", Unsupported, "cell type 7"),
        ("wrong_point_count_for_type.vtk", Malformed, "needs 4 points"),
        ("xml_appended_short.vtu", Malformed, "shorter"),
        ("xml_bad_base64.vtu", Malformed, "base64"),
        ("xml_binary_short.vtu", Malformed, "shorter"),
        ("xml_image_huge_extent.vti", Malformed, "262144000 points"),
        ("xml_number_of_points_huge.vtu", Limit, "NumberOfPoints=\"300000000\""),
        ("xml_offsets_bad.vtu", Malformed, "offset 99"),
        ("xml_unclosed.vtu", Malformed, "never closed"),
        ("xml_zlib_garbage.vtu", Malformed, "corrupt"),
        ("xml_zlib_huge.vtu", Limit, "compressed"),
    ];
    let mut listed: Vec<String> = std::fs::read_dir(bad())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    listed.sort();
    let mut names: Vec<String> = table.iter().map(|t| t.0.to_string()).collect();
    names.sort();
    assert_eq!(listed, names, "every file in testdata/bad/vtk has a row here");
    for &(name, want, needle) in table {
        let r = open(&bad().join(name), &VtkOptions::default()).and_then(|c| c.sources[0].read(0).map(|_| ()));
        let e = match r {
            Ok(()) => panic!("{name}: read without error"),
            Err(e) => e,
        };
        let msg = e.to_string();
        println!("{name}: {msg}");
        assert_eq!(kind(&e), Some(want), "{name}: {msg}");
        assert!(msg.contains(needle), "{name}: '{needle}' not in: {msg}");
        assert!(
            msg.contains(name.split('.').next().unwrap()),
            "{name}: file not named: {msg}"
        );
    }
}

fn good_legacy_ascii() -> Vec<u8> {
    let mut s = String::from("# vtk DataFile Version 3.0\ngood\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 12 float\n");
    for z in [0, 1] {
        for y in [0, 1] {
            for x in [0, 1, 2] {
                s += &format!("{x} {y} {z}\n");
            }
        }
    }
    s += "CELLS 2 18\n8 0 1 4 3 6 7 10 9\n8 1 2 5 4 7 8 11 10\nCELL_TYPES 2\n12\n12\n";
    s += "CELL_DATA 2\nSCALARS rho float\nLOOKUP_TABLE default\n1.2 1.1\n";
    s.into_bytes()
}

fn good_legacy_binary() -> Vec<u8> {
    let mut b = b"# vtk DataFile Version 3.0\ngood\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 12 float\n".to_vec();
    for z in [0.0f32, 1.0] {
        for y in [0.0f32, 1.0] {
            for x in [0.0f32, 1.0, 2.0] {
                for v in [x, y, z] {
                    b.extend_from_slice(&v.to_be_bytes());
                }
            }
        }
    }
    b.extend_from_slice(b"\nCELLS 2 18\n");
    for c in [[0i32, 1, 4, 3, 6, 7, 10, 9], [1, 2, 5, 4, 7, 8, 11, 10]] {
        b.extend_from_slice(&8i32.to_be_bytes());
        for x in c {
            b.extend_from_slice(&x.to_be_bytes());
        }
    }
    b.extend_from_slice(b"\nCELL_TYPES 2\n");
    b.extend_from_slice(&12i32.to_be_bytes());
    b.extend_from_slice(&12i32.to_be_bytes());
    b.extend_from_slice(b"\nCELL_DATA 2\nSCALARS rho float 1\nLOOKUP_TABLE default\n");
    b.extend_from_slice(&1.2f32.to_be_bytes());
    b.extend_from_slice(&1.1f32.to_be_bytes());
    b.push(b'\n');
    b
}

fn good_vtu() -> Vec<u8> {
    // Appended raw: header (UInt32 byte count) + data.
    let mut app = Vec::new();
    let mut arr = |bytes: Vec<u8>| {
        let off = app.len();
        app.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
        app.extend_from_slice(&bytes);
        off
    };
    let pts: Vec<u8> = (0..12)
        .flat_map(|i: i32| [(i % 3) as f32, ((i / 3) % 2) as f32, (i / 6) as f32])
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let o_pts = arr(pts);
    let conn: Vec<u8> = [0i64, 1, 4, 3, 6, 7, 10, 9, 1, 2, 5, 4, 7, 8, 11, 10]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let o_conn = arr(conn);
    let o_off = arr([8i64, 16].iter().flat_map(|v| v.to_le_bytes()).collect());
    let o_types = arr(vec![12u8, 12]);
    let o_rho = arr([1.2f32, 1.1].iter().flat_map(|v| v.to_le_bytes()).collect());
    let mut out = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"12\" NumberOfCells=\"2\">\n\
<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{o_pts}\"/></Points>\n\
<Cells><DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\"{o_conn}\"/>\
<DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\"{o_off}\"/>\
<DataArray type=\"UInt8\" Name=\"types\" format=\"appended\" offset=\"{o_types}\"/></Cells>\n\
<CellData><DataArray type=\"Float32\" Name=\"rho\" format=\"appended\" offset=\"{o_rho}\"/></CellData>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_"
    )
    .into_bytes();
    out.extend_from_slice(&app);
    out.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
    out
}

#[test]
fn truncation_loop_never_panics() {
    let lim = Limits::default();
    for (name, data) in [
        ("a.vtk", good_legacy_ascii()),
        ("b.vtk", good_legacy_binary()),
        ("c.vtu", good_vtu()),
    ] {
        let p = Path::new(name);
        let full = parse_bytes(p, &data, &lim).unwrap_or_else(|e| panic!("{name}: {e}"));
        let got: Vec<f32> = full.cell_data[0].values.iter().map(|&v| v as f32).collect();
        assert_eq!(got, vec![1.2f32, 1.1]);
        let mut errors = 0;
        for n in 0..data.len() {
            match parse_bytes(p, &data[..n], &lim) {
                Err(e) => {
                    errors += 1;
                    assert!(e.to_string().starts_with(name), "{e}");
                }
                Ok(ds) => {
                    // A legacy file cut after a complete section is a smaller valid file: it
                    // must hold a prefix of the full contents, never garbage.
                    assert!(ds.cell_data.len() <= full.cell_data.len(), "{name}: prefix {n}");
                }
            }
        }
        assert!(
            errors * 2 > data.len(),
            "{name}: only {errors} of {} prefixes failed",
            data.len()
        );
    }
}

#[test]
fn real_file_truncations() {
    let Some(p) = sightline_testkit::shared_data("room_fire/vtk_1m/roomfire_1m_boundary_doors_t000.vtk") else {
        return;
    };
    let p = p.as_path();
    let data = std::fs::read(p).unwrap();
    let lim = Limits::default();
    parse_bytes(p, &data, &lim).unwrap();
    for n in 0..data.len() {
        let _ = parse_bytes(p, &data[..n], &lim);
    }
}

mod mutations {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// Random byte edits of good legacy (ASCII, binary) and XML files never panic.
        #[test]
        fn mutated_files_never_panic(edits in prop::collection::vec((0usize..8192, any::<u8>()), 1..8), which in 0usize..3) {
            let mut data = match which {
                0 => good_legacy_ascii(),
                1 => good_legacy_binary(),
                _ => good_vtu(),
            };
            for (pos, byte) in edits {
                let n = data.len();
                data[pos % n] = byte;
            }
            let lim = Limits::default().with_max_values(1 << 16).with_max_mesh_items(1 << 16);
            if let Ok(ds) = parse_bytes(Path::new("m"), &data, &lim) {
                for a in ds.cell_data.iter().chain(&ds.point_data) {
                    prop_assert!(a.values.len() as u64 <= lim.max_values);
                }
            }
        }
    }
}
