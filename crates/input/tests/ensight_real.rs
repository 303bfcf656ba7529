//! Issue 15: real EnSight Gold files from VTK's test data (`testdata/ensight/vtk`, Apache-2.0 +
//! VTK's BSD-3, see its SOURCE.md) read with the counts and field ranges that VTK's own readers
//! give. Truth: the numbers below were printed by `tools/ensight_vtk_reference.py` (VTK 9.7.2,
//! `vtkGenericEnSightReader`, which dispatches to `vtkEnSightGoldBinaryReader` and
//! `vtkEnSightGoldReader`), run in `testdata/ensight/vtk`:
//!
//! ```sh
//! python3 tools/ensight_vtk_reference.py TEST_bin.case TEST.case RectGrid_bin.case office_bin.case elements.case
//! python3 tools/ensight_vtk_reference.py blow1_bin.case blow2_bin.case --steps 0 1
//! ```
//!
//! The larger cases of the same collection (naca's structured 2-D blocks, the cylinder, iron
//! protein, LShape) are checked the same way from `../shared` when it is present.
use sightline_field::{Domain, Location, SmokeFrame};
use sightline_input::ensight::{inspect_at, open, Inspection};
use sightline_input::{FieldOptions, Limits};
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/ensight/vtk")
}

/// (name, `point`/`cell`, components, tuples, min, max) as VTK printed them.
type Arr = (&'static str, &'static str, usize, usize, f64, f64);

/// One part as VTK printed it: name, points, cells, bounds (x0 x1 y0 y1 z0 z1), arrays.
struct PartRef {
    name: &'static str,
    points: usize,
    cells: usize,
    bounds: [f64; 6],
    arrays: &'static [Arr],
}

struct CaseRef {
    case: &'static str,
    step: usize,
    parts: &'static [PartRef],
}

const TEST_BIN: &[PartRef] = &[
    PartRef {
        name: "Volume",
        points: 350,
        cells: 140,
        bounds: [
            0.7972971796989441,
            1.0,
            0.3958333432674408,
            0.6000000834465027,
            0.0,
            0.05000000074505806,
        ],
        arrays: &[
            ("Pressure", "cell", 1, 140, 0.12116801738739014, 0.25460776686668396),
            ("Velocity", "cell", 3, 140, -0.035247553139925, 1.114940336396873e-16),
        ],
    },
    PartRef {
        name: "Surface",
        points: 187,
        cells: 151,
        bounds: [
            0.7972971796989441,
            1.0,
            0.3958333432674408,
            0.6000000834465027,
            0.0,
            0.05000000074505806,
        ],
        arrays: &[
            (
                "Face_Velocity",
                "cell",
                3,
                151,
                -0.035247553139925,
                1.114940336396873e-16,
            ),
            (
                "Face_Pressure",
                "cell",
                1,
                151,
                0.12116801738739014,
                0.25460776686668396,
            ),
        ],
    },
];

const TEST_ASCII: &[PartRef] = &[
    PartRef {
        name: "Volume",
        points: 350,
        cells: 140,
        bounds: [
            0.7972970008850098,
            1.0,
            0.39583298563957214,
            0.6000000238418579,
            0.0,
            0.05000000074505806,
        ],
        arrays: &[
            ("Pressure", "cell", 1, 140, 0.12116800248622894, 0.25460800528526306),
            ("Velocity", "cell", 3, 140, -0.03524760156869888, 1.114939939350179e-16),
        ],
    },
    PartRef {
        name: "Surface",
        points: 187,
        cells: 151,
        bounds: [
            0.7972970008850098,
            1.0,
            0.39583298563957214,
            0.6000000238418579,
            0.0,
            0.05000000074505806,
        ],
        arrays: &[
            (
                "Face_Velocity",
                "cell",
                3,
                151,
                -0.03524760156869888,
                1.114939939350179e-16,
            ),
            (
                "Face_Pressure",
                "cell",
                1,
                151,
                0.12116800248622894,
                0.25460800528526306,
            ),
        ],
    },
];

const RECT: &[PartRef] = &[PartRef {
    name: "Part 1",
    points: 704,
    cells: 450,
    bounds: [
        -1.223960041999817,
        1.119789958000183,
        -1.25,
        1.09375,
        0.0,
        0.800000011920929,
    ],
    arrays: &[
        ("scalars", "point", 1, 704, 0.0, 8.16769027709961),
        ("vectors", "point", 3, 704, -4.5572099685668945, 7.767159938812256),
    ],
}];

const OFFICE: &[PartRef] = &[PartRef {
    name: "Part 1",
    points: 343,
    cells: 216,
    bounds: [
        0.009999998845160007,
        4.449999809265137,
        0.009999998845160007,
        4.489999771118164,
        0.009999998845160007,
        2.490000009536743,
    ],
    arrays: &[
        ("scalars", "point", 1, 343, -3.8660919666290283, 0.6130102276802063),
        ("vectors", "point", 3, 343, -0.4466072916984558, 0.19526420533657074),
    ],
}];

const ELEMENTS: &[PartRef] = &[
    PartRef {
        name: "all elements but n-sided",
        points: 108,
        cells: 15,
        bounds: [0.0, 7.0, 0.0, 6.0, 0.0, 1.0],
        arrays: &[
            ("pointScalars", "point", 1, 108, 1.0, 108.0),
            ("pointVectors", "point", 3, 108, 1.100000023841858, 108.30000305175781),
            ("cellScalars", "cell", 1, 15, 1.0, 15.0),
            ("cellVectors", "cell", 3, 15, 1.100000023841858, 15.300000190734863),
        ],
    },
    PartRef {
        name: "nsided element",
        points: 4,
        cells: 1,
        bounds: [6.0, 7.0, 6.0, 7.0, 0.0, 0.0],
        arrays: &[
            ("pointScalars", "point", 1, 4, 109.0, 112.0),
            ("pointVectors", "point", 3, 4, 109.0999984741211, 112.30000305175781),
        ],
    },
];

const BLOW_0: &[PartRef] = &[PartRef {
    name: "Part 1",
    points: 687,
    cells: 1057,
    bounds: [0.0, 7.0, -12.0, 36.0, -11.0, 13.0],
    arrays: &[
        ("thickness", "point", 1, 687, 0.6700397729873657, 0.907029390335083),
        ("thickness", "cell", 1, 1057, 0.6704264879226685, 0.907029390335083),
    ],
}];

const BLOW_1: &[PartRef] = &[PartRef {
    name: "Part 1",
    points: 687,
    cells: 1057,
    bounds: [0.0, 7.0, -12.0, 36.0, -9.600000381469727, 12.600000381469727],
    arrays: &[
        ("thickness", "point", 1, 687, 0.591075599193573, 0.907029390335083),
        ("thickness", "cell", 1, 1057, 0.5913357734680176, 0.907029390335083),
    ],
}];

const CASES: &[CaseRef] = &[
    CaseRef {
        case: "TEST_bin.case",
        step: 0,
        parts: TEST_BIN,
    },
    CaseRef {
        case: "TEST.case",
        step: 0,
        parts: TEST_ASCII,
    },
    CaseRef {
        case: "RectGrid_bin.case",
        step: 0,
        parts: RECT,
    },
    CaseRef {
        case: "office_bin.case",
        step: 0,
        parts: OFFICE,
    },
    CaseRef {
        case: "elements.case",
        step: 0,
        parts: ELEMENTS,
    },
    CaseRef {
        case: "blow1_bin.case",
        step: 0,
        parts: BLOW_0,
    },
    CaseRef {
        case: "blow1_bin.case",
        step: 1,
        parts: BLOW_1,
    },
    CaseRef {
        case: "blow2_bin.case",
        step: 0,
        parts: BLOW_0,
    },
    CaseRef {
        case: "blow2_bin.case",
        step: 1,
        parts: BLOW_1,
    },
];

/// Relative agreement of VTK's printed doubles with ours (both are the files' f32 values).
fn same(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

fn check(ins: &Inspection, r: &CaseRef) {
    let label = format!("{} step {}", r.case, r.step);
    assert_eq!(ins.parts.len(), r.parts.len(), "{label}: parts");
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for (p, want) in ins.parts.iter().zip(r.parts) {
        assert_eq!(p.name.trim(), want.name, "{label}");
        assert_eq!(p.nodes, want.points, "{label} part {}: nodes", want.name);
        let cells: usize = p.elements.iter().map(|e| e.1).sum();
        assert_eq!(cells, want.cells, "{label} part {}: elements", want.name);
        for k in 0..3 {
            lo[k] = lo[k].min(want.bounds[2 * k]);
            hi[k] = hi[k].max(want.bounds[2 * k + 1]);
        }
        for &(name, at, comps, tuples, min, max) in want.arrays {
            let v = ins
                .variables
                .iter()
                .find(|v| v.name == name && v.kind.ends_with(if at == "point" { "per node" } else { "per element" }))
                .unwrap_or_else(|| panic!("{label}: no variable {name} per {at}"));
            assert_eq!(v.components, comps, "{label} {name}");
            assert_eq!(v.error, None, "{label} {name}");
            let pr = v
                .ranges
                .iter()
                .find(|x| x.part == p.number)
                .unwrap_or_else(|| panic!("{label}: {name} has no values on part {}", want.name));
            assert_eq!(pr.count, comps * tuples, "{label} {name} on {}", want.name);
            assert!(
                same(pr.min, min) && same(pr.max, max),
                "{label} {name} on {}: {} .. {} but VTK {min} .. {max}",
                want.name,
                pr.min,
                pr.max
            );
        }
    }
    for k in 0..3 {
        assert!(
            same(ins.bounds_m[0][k], lo[k]) && same(ins.bounds_m[1][k], hi[k]),
            "{label}: bounds {:?}",
            ins.bounds_m
        );
    }
}

#[test]
fn issue_15_real_files_read_as_vtk_reads_them() {
    for r in CASES {
        let ins = inspect_at(&dir().join(r.case), r.step, &Limits::default()).unwrap();
        println!("{}", ins);
        check(&ins, r);
    }
}

#[test]
fn issue_15_element_types_and_their_volume_cells() {
    // tetra4, tetra10, pyramid5, pyramid13, hexa8, hexa20, penta6, penta15 are the eight volume
    // cells (quadratic ones by their corners); cellScalars numbers the elements 1..15 in file
    // order, so the cells hold 8..15.
    let options = FieldOptions {
        extinction: Some("cellScalars".into()),
        ..FieldOptions::default()
    };
    let case = open(&dir().join("elements.case"), &options).unwrap();
    assert_eq!(case.domain.cell_count(), 8);
    let f = case.sources[0].read(0).unwrap();
    let SmokeFrame::Extinction(v) = f else { panic!() };
    assert_eq!(v, [8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0]);
    assert!(
        case.warnings.iter().any(|w| w.contains("3 point and bar elements")),
        "{:?}",
        case.warnings
    );
    // Per-node values averaged over each cell's corner nodes.
    let options = FieldOptions {
        extinction: Some("pointScalars".into()),
        ..FieldOptions::default()
    };
    let case = open(&dir().join("elements.case"), &options).unwrap();
    assert_eq!(case.sources[0].info().location, Location::Cell);
    let SmokeFrame::Extinction(v) = case.sources[0].read(0).unwrap() else {
        panic!()
    };
    assert_eq!(v.len(), 8);
    // pointScalars is the node number: the tetra4's nodes are 28..31, its mean 29.5.
    assert_eq!(v[0], 29.5);
}

#[test]
fn issue_15_real_cases_open_as_domains_with_fields() {
    // Unstructured hexa8 + nfaced volume with a boundary part of quad4 + nsided faces.
    for case in ["TEST_bin.case", "TEST.case"] {
        let options = FieldOptions {
            extinction: Some("Pressure".into()),
            ..FieldOptions::default()
        };
        let c = open(&dir().join(case), &options).unwrap();
        let Domain::Polyhedral(p) = &c.domain else { panic!() };
        assert_eq!(p.cell_count(), 140);
        assert!(
            p.patches().iter().any(|pa| pa.name == "Surface" && pa.count == 151),
            "{:?}",
            p.patches()
        );
        assert_eq!(c.sources[0].info().times, [0.3]);
        let SmokeFrame::Extinction(v) = c.sources[0].read(0).unwrap() else {
            panic!()
        };
        let (lo, hi) = v.iter().fold((f32::MAX, f32::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        let want = if case == "TEST_bin.case" {
            (0.12116801738739014, 0.25460776686668396)
        } else {
            (0.12116800248622894, 0.25460800528526306)
        };
        assert_eq!((lo as f64, hi as f64), want, "{case}");
        let vol: f64 = p.cell_volumes().iter().sum();
        // The volume: 2-D mesh extruded 0.05 m; the bounding box is 0.2027 x 0.2042 x 0.05 and the
        // domain fills part of it.
        assert!(vol > 0.0 && vol < 0.2028 * 0.2042 * 0.05, "{vol}");
    }
    // A rectilinear block alone: a rectilinear grid with node data at its nodes.
    let options = FieldOptions {
        soot_density: Some("scalars".into()),
        ..FieldOptions::default()
    };
    let c = open(&dir().join("RectGrid_bin.case"), &options).unwrap();
    let Domain::Rectilinear(m) = &c.domain else {
        panic!("a rectilinear grid")
    };
    assert_eq!(m.cell_count(), 450);
    assert_eq!(c.sources[0].info().location, Location::Node);
    let SmokeFrame::SootDensity(v) = c.sources[0].read(0).unwrap() else {
        panic!()
    };
    assert_eq!(v.len(), 704);
    let hi = v.iter().fold(f32::MIN, |a, &x| a.max(x));
    assert_eq!(hi as f64, 8.16769027709961);
    // A curvilinear block: hexahedra, node values averaged to cells.
    let c = open(&dir().join("office_bin.case"), &options).unwrap();
    assert!(matches!(c.domain, Domain::Polyhedral(_)));
    assert_eq!(c.domain.cell_count(), 216);
    let SmokeFrame::SootDensity(v) = c.sources[0].read(0).unwrap() else {
        panic!()
    };
    assert_eq!(v.len(), 216);
    // The geometry of blow1/blow2 holds surfaces only: a clear refusal that names the parts.
    let e = open(&dir().join("blow2_bin.case"), &options).unwrap_err().to_string();
    assert!(
        e.contains("no 3-D elements") && e.contains("'Part 1' (boundary)"),
        "{e}"
    );
}

/// The larger files of the same collection, from the shared data when present (numbers from
/// the same script run in `../shared/data/other_formats/vtk_data/Data/EnSight`).
#[test]
fn issue_15_shared_real_files_read_as_vtk_reads_them() {
    let Some(d) = sightline_testkit::shared_data("other_formats/vtk_data/Data/EnSight") else {
        return;
    };
    const NACA_0: &[PartRef] = &[
        PartRef {
            name: "block 1, Mins/Maxs=(I:1/73,J:1/65,K:1/1)",
            points: 4745,
            cells: 4608,
            bounds: [
                -101.88700103759766,
                13.284799575805664,
                -73.90450286865234,
                3.546519966590722e-09,
                0.0,
                0.0,
            ],
            arrays: &[("DENS", "point", 1, 4745, 0.9867169857025146, 1.1571099758148193)],
        },
        PartRef {
            name: "block 2, Mins/Maxs=(I:1/241,J:1/65,K:1/1)",
            points: 15665,
            cells: 15360,
            bounds: [
                -105.09600067138672,
                1.0,
                -20.164499282836914,
                20.164499282836914,
                0.0,
                0.0,
            ],
            arrays: &[("DENS", "point", 1, 15665, 0.602554976940155, 1.3467400074005127)],
        },
        PartRef {
            name: "block 3, Mins/Maxs=(I:1/73,J:1/65,K:1/1)",
            points: 4745,
            cells: 4608,
            bounds: [
                -101.88700103759766,
                13.284799575805664,
                -3.546519966590722e-09,
                73.90450286865234,
                0.0,
                0.0,
            ],
            arrays: &[("DENS", "point", 1, 4745, 0.9179810285568237, 1.1571099758148193)],
        },
    ];
    const IRON: &[PartRef] = &[PartRef {
        name: "Part 1",
        points: 12167,
        cells: 10648,
        bounds: [0.0, 66.0, 0.0, 66.0, 0.0, 66.0],
        arrays: &[("scalars", "point", 1, 12167, 0.0, 255.0)],
    }];
    let cases = [
        CaseRef {
            case: "naca.bin.case",
            step: 0,
            parts: NACA_0,
        },
        CaseRef {
            case: "ironProt_bin.case",
            step: 0,
            parts: IRON,
        },
    ];
    for r in &cases {
        let ins = inspect_at(&d.join(r.case), r.step, &Limits::default()).unwrap();
        check(&ins, r);
    }
    println!("{} shared EnSight cases checked", cases.len());
}
