//! Hostile EnSight Gold input: each damaged file gives a clear error of the expected kind naming
//! the file (and the place) — never a panic, never an allocation of what a header claims before
//! it is checked against the bytes left and the limits. Plus truncation at every length of real
//! geometry files (binary and ASCII), of a case file and of a variable file, and random byte
//! edits.
use proptest::prelude::*;
use sightline_input::ensight::{open, parse_case_bytes, parse_geometry_bytes};
use sightline_input::{FieldOptions, InputError, Limits};
use std::path::{Path, PathBuf};

fn vtk_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/ensight/vtk")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sightline_ensight_bad_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn small_limits() -> Limits {
    Limits::default()
        .with_max_values(1 << 20)
        .with_max_mesh_items(1 << 20)
        .with_memory_limit(256 << 20)
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Want {
    Malformed,
    Limit,
    Unsupported,
    Missing,
    Budget,
}

fn kind(e: &InputError) -> Option<Want> {
    match e {
        InputError::Malformed { .. } => Some(Want::Malformed),
        InputError::Limit { .. } => Some(Want::Limit),
        InputError::Unsupported { .. } => Some(Want::Unsupported),
        InputError::Missing { .. } => Some(Want::Missing),
        InputError::Budget { .. } => Some(Want::Budget),
        _ => None,
    }
}

fn s80(t: &str) -> Vec<u8> {
    let mut r = vec![0u8; 80];
    r[..t.len()].copy_from_slice(t.as_bytes());
    r
}

fn i32s(v: &[i32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// A one-hexahedron C Binary geometry with `nn` claimed nodes, the hexa8 count `ne`, its
/// connectivity `conn` and the element keyword `ty`.
fn hex_geo(nn: i32, ty: &str, ne: i32, conn: &[i32], x0: f32) -> Vec<u8> {
    let mut b = [
        s80("C Binary"),
        s80("a"),
        s80("b"),
        s80("node id off"),
        s80("element id off"),
    ]
    .concat();
    b.extend(s80("part"));
    b.extend(i32s(&[1]));
    b.extend(s80("fluid"));
    b.extend(s80("coordinates"));
    b.extend(i32s(&[nn]));
    let pts: [[f32; 3]; 8] = [
        [x0, 0., 0.],
        [1., 0., 0.],
        [1., 1., 0.],
        [0., 1., 0.],
        [0., 0., 1.],
        [1., 0., 1.],
        [1., 1., 1.],
        [0., 1., 1.],
    ];
    for k in 0..3 {
        b.extend(f32s(&pts.iter().map(|p| p[k]).collect::<Vec<_>>()));
    }
    b.extend(s80(ty));
    b.extend(i32s(&[ne]));
    b.extend(i32s(conn));
    b
}

fn var(values: &[f32]) -> Vec<u8> {
    [s80("K"), s80("part"), i32s(&[1]), s80("hexa8"), f32s(values)].concat()
}

const HEX: [i32; 8] = [1, 2, 3, 4, 5, 6, 7, 8];
const CASE: &str = "FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: g.geo\nVARIABLE\nscalar per element: K k\n";

/// (name, case text, geometry bytes, variable bytes, limits, error kind, text the message holds).
type Row = (&'static str, String, Vec<u8>, Vec<u8>, Limits, Want, &'static str);

fn rows() -> Vec<Row> {
    use Want::*;
    let good = || hex_geo(8, "hexa8", 1, &HEX, 0.0);
    let l = small_limits;
    let c = || CASE.to_string();
    vec![
        ("good", c(), good(), var(&[0.5]), l(), Malformed, ""),
        (
            "nodes_huge",
            c(),
            hex_geo(i32::MAX, "hexa8", 1, &HEX, 0.0),
            var(&[0.5]),
            l(),
            Limit,
            "2147483647 nodes",
        ),
        (
            "nodes_beyond_file",
            c(),
            hex_geo(100_000, "hexa8", 1, &HEX, 0.0),
            var(&[0.5]),
            Limits::default(),
            Malformed,
            "truncated",
        ),
        (
            "nodes_negative",
            c(),
            hex_geo(-3, "hexa8", 1, &HEX, 0.0),
            var(&[0.5]),
            l(),
            Malformed,
            "negative count -3",
        ),
        (
            "elements_beyond_file",
            c(),
            hex_geo(8, "hexa8", 50_000, &HEX, 0.0),
            var(&[0.5]),
            l(),
            Malformed,
            "truncated",
        ),
        (
            "node_out_of_range",
            c(),
            hex_geo(8, "hexa8", 1, &[1, 2, 3, 4, 5, 6, 7, 9], 0.0),
            var(&[0.5]),
            l(),
            Malformed,
            "node 9",
        ),
        (
            "node_zero",
            c(),
            hex_geo(8, "hexa8", 1, &[0, 2, 3, 4, 5, 6, 7, 8], 0.0),
            var(&[0.5]),
            l(),
            Malformed,
            "node 0",
        ),
        (
            "unknown_element",
            c(),
            hex_geo(8, "hexa9", 1, &HEX, 0.0),
            var(&[0.5]),
            l(),
            Malformed,
            "'hexa9'",
        ),
        (
            "nsided_two_nodes",
            c(),
            hex_geo(8, "nsided", 1, &[2, 1, 2], 0.0),
            var(&[0.5]),
            l(),
            Malformed,
            "at least 3",
        ),
        (
            "nfaced_three_faces",
            c(),
            hex_geo(8, "nfaced", 1, &[3, 3, 3, 3], 0.0),
            var(&[0.5]),
            l(),
            Malformed,
            "at least 4",
        ),
        (
            "only_a_surface",
            c(),
            hex_geo(8, "quad4", 1, &[1, 2, 3, 4], 0.0),
            var(&[0.5]),
            l(),
            Unsupported,
            "no 3-D elements",
        ),
        (
            "nan_coordinate",
            c(),
            hex_geo(8, "hexa8", 1, &HEX, f32::NAN),
            var(&[0.5]),
            l(),
            Malformed,
            "not a finite",
        ),
        (
            "three_cells_one_face",
            c(),
            hex_geo(8, "hexa8", 3, &[HEX, HEX, HEX].concat(), 0.0),
            var(&[0.5, 0.5, 0.5]),
            l(),
            Malformed,
            "more than two cells",
        ),
        (
            "var_truncated",
            c(),
            good(),
            var(&[])[..170].to_vec(),
            l(),
            Malformed,
            "truncated",
        ),
        (
            "var_wrong_part",
            c(),
            good(),
            [s80("K"), s80("part"), i32s(&[7])].concat(),
            l(),
            Malformed,
            "part 7 is not in the geometry",
        ),
        (
            "var_wrong_type",
            c(),
            good(),
            [s80("K"), s80("part"), i32s(&[1]), s80("tetra4"), f32s(&[1.0])].concat(),
            l(),
            Malformed,
            "no 'tetra4' block",
        ),
        ("var_nan", c(), good(), var(&[f32::NAN]), l(), Malformed, "not a finite"),
        (
            "var_partial",
            c(),
            good(),
            [s80("K"), s80("part"), i32s(&[1]), s80("hexa8 partial")].concat(),
            l(),
            Unsupported,
            "partial",
        ),
        (
            "budget_too_small",
            c(),
            good(),
            var(&[0.5]),
            Limits::default().with_memory_limit(600),
            Budget,
            "memory budget",
        ),
        (
            "fortran_binary",
            c(),
            [s80("Fortran Binary"), good()[80..].to_vec()].concat(),
            var(&[0.5]),
            l(),
            Unsupported,
            "Fortran",
        ),
        (
            "missing_geometry",
            CASE.replace("g.geo", "nope.geo"),
            good(),
            var(&[0.5]),
            l(),
            Missing,
            "nope.geo",
        ),
        (
            "missing_variable",
            CASE.replace(" k\n", " nope\n"),
            good(),
            var(&[0.5]),
            l(),
            Missing,
            "nope",
        ),
        (
            "no_format",
            CASE.replace("type: ensight gold", "type: plot3d"),
            good(),
            var(&[0.5]),
            l(),
            Malformed,
            "unknown format type",
        ),
        (
            "no_model",
            CASE.replace("model: g.geo", ""),
            good(),
            var(&[0.5]),
            l(),
            Malformed,
            "no 'model:'",
        ),
        (
            "steps_huge",
            CASE.replace("K k", "1 K k*") + "TIME\ntime set: 1\nnumber of steps: 99999999999\n",
            good(),
            var(&[0.5]),
            l(),
            Limit,
            "99999999999 time steps",
        ),
        (
            "times_decrease",
            CASE.replace("K k", "1 K k*") + "TIME\ntime set: 1\nnumber of steps: 2\ntime values: 5 1\n",
            good(),
            var(&[0.5]),
            l(),
            Malformed,
            "must increase",
        ),
        (
            "too_few_times",
            CASE.replace("K k", "1 K k*") + "TIME\ntime set: 1\nnumber of steps: 3\ntime values: 1 2\n",
            good(),
            var(&[0.5]),
            l(),
            Malformed,
            "3 steps but 2 time values",
        ),
        (
            "time_set_undefined",
            CASE.replace("K k", "4 K k*"),
            good(),
            var(&[0.5]),
            l(),
            Malformed,
            "time set 4",
        ),
        (
            "file_set_short",
            CASE.replace("K k", "1 1 K k")
                + "TIME\ntime set: 1\nnumber of steps: 2\ntime values: 1 2\nFILE\nfile set: 1\nnumber of steps: 2\n",
            good(),
            var(&[0.5]),
            l(),
            Malformed,
            "BEGIN TIME STEP",
        ),
    ]
}

#[test]
fn every_bad_case_gives_a_clear_error() {
    for (name, case, geo, v, limits, want, needle) in rows() {
        let d = tmp(name);
        std::fs::write(d.join("c.case"), &case).unwrap();
        std::fs::write(d.join("g.geo"), &geo).unwrap();
        std::fs::write(d.join("k"), &v).unwrap();
        let options = FieldOptions {
            extinction: Some("K".into()),
            limits,
            ..FieldOptions::default()
        };
        let r = open(&d.join("c.case"), &options).and_then(|c| c.sources[0].read(0).map(|_| ()));
        if name == "good" {
            r.unwrap();
            continue;
        }
        let e = match r {
            Ok(()) => panic!("{name}: read without error"),
            Err(e) => e,
        };
        let msg = e.to_string();
        println!("{name}: {msg}");
        assert_eq!(kind(&e), Some(want), "{name}: {msg}");
        assert!(msg.contains(needle), "{name}: '{needle}' not in: {msg}");
        assert!(
            msg.contains(&d.display().to_string()),
            "{name}: the file is not named: {msg}"
        );
    }
}

/// Parses every `every`-th prefix of `bytes` as a geometry file; none may panic, every error names the file.
fn truncations(bytes: &[u8], name: &str, every: usize) -> usize {
    let path = Path::new(name);
    let limits = small_limits();
    let mut errors = 0;
    for n in (0..bytes.len()).step_by(every) {
        match parse_geometry_bytes(path, &bytes[..n], &limits) {
            Ok(_) => {}
            Err(e) => {
                assert!(e.to_string().contains(name), "{e}");
                errors += 1;
            }
        }
    }
    assert_eq!(limits.budget.used(), 0, "every charge is returned");
    errors
}

#[test]
fn truncation_at_every_length_never_panics() {
    // Every length of two files; every 13th of the larger single-file series.
    for (f, binary, every) in [
        ("test_bin.geo", true, 1),
        ("elements.geo", false, 1),
        ("blow1_bin.geo", true, 13),
    ] {
        let bytes = std::fs::read(vtk_dir().join(f)).unwrap();
        assert!(parse_geometry_bytes(Path::new(f), &bytes, &small_limits()).is_ok());
        let errors = truncations(&bytes, f, every);
        let cuts = bytes.len().div_ceil(every);
        println!("{f}: {cuts} prefixes, {errors} errors");
        // A binary geometry cut anywhere but at a part's end is an error.
        if binary {
            assert!(errors as f64 > 0.95 * cuts as f64, "{f}: {errors}");
        }
    }
    // The case file, cut at every length, through the whole open (the files it names exist).
    let d = tmp("case_cut");
    for f in [
        "TEST_bin.case",
        "test_bin.geo",
        "test_bin.pressure.0001",
        "test_bin.velocity.0001",
    ] {
        std::fs::copy(vtk_dir().join(f), d.join(f)).unwrap();
    }
    let text = std::fs::read(vtk_dir().join("TEST_bin.case")).unwrap();
    let options = FieldOptions {
        extinction: Some("Pressure".into()),
        limits: small_limits(),
        ..FieldOptions::default()
    };
    let mut opened = 0;
    for n in 0..text.len() {
        std::fs::write(d.join("cut.case"), &text[..n]).unwrap();
        match open(&d.join("cut.case"), &options) {
            Ok(c) => {
                opened += 1;
                let _ = c.sources.first().map(|s| s.read(0));
            }
            Err(e) => assert!(
                e.to_string().contains("cut.case") || e.to_string().contains("test_bin"),
                "{e}"
            ),
        }
        let _ = parse_case_bytes(&d.join("cut.case"), &text[..n], &small_limits());
    }
    println!("TEST_bin.case: {} prefixes, {opened} opened", text.len());
    // A variable file cut at every length: an error for every prefix but the whole file.
    let v = std::fs::read(vtk_dir().join("test_bin.pressure.0001")).unwrap();
    let c = open(&d.join("TEST_bin.case"), &options).unwrap();
    for n in 0..v.len() {
        std::fs::write(d.join("test_bin.pressure.0001"), &v[..n]).unwrap();
        let e = c.sources[0].read(0).expect_err("a cut variable file reads");
        assert!(e.to_string().contains("test_bin.pressure.0001"), "{e}");
    }
    std::fs::write(d.join("test_bin.pressure.0001"), &v).unwrap();
    c.sources[0].read(0).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]
    #[test]
    fn mutated_geometry_never_panics(edits in prop::collection::vec((0usize..16940, any::<u8>()), 1..8), which in 0usize..2) {
        let f = ["test_bin.geo", "elements.geo"][which];
        let mut bytes = std::fs::read(vtk_dir().join(f)).unwrap();
        for (at, b) in edits {
            let n = bytes.len();
            bytes[at % n] = b;
        }
        let limits = small_limits();
        if let Err(e) = parse_geometry_bytes(Path::new(f), &bytes, &limits) {
            prop_assert!(e.to_string().contains(f));
        }
        prop_assert_eq!(limits.budget.used(), 0);
    }
}
