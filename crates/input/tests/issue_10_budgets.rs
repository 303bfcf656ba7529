//! Issue 10, "Budgets instead of aborts", for the readers.
//!
//! The catalogue: tiny inputs whose headers claim huge sizes, over every reader (FDS `.smv`
//! meshes, slice, SMOKE3D and Plot3D headers; OpenFOAM label and point lists and gzip bombs;
//! VTK legacy counts and dimensions, XML extents, `NumberOfPoints`, appended and zlib headers).
//! Each case runs in a child process (this test binary re-executed on [`child_case`] with the
//! case's name in `SIGHTLINE_ISSUE10_CASE`) under `ulimit -v`, so a reader that allocates what a
//! header claims makes the child abort, which fails the case, instead of swapping the machine.
//! Each case must end in an error that names the memory budget (or the limit it exceeds); the
//! number of cases that ran is asserted, so the catalogue cannot silently shrink. Bombs are
//! generated here with flate2, never committed.
//!
//! Beside it: frame reads return their charge, a real case under a small budget is refused
//! with the budget named, negative values are clamped and counted, and OBST marking costs
//! about the mesh whatever the overlap.
mod fds_support;
use fds_support::*;
use flate2::write::{GzEncoder, ZlibEncoder};
use flate2::Compression;
use sightline_field::{SmokeFrame, GAS};
use sightline_input::fds::{self, FdsOptions, Plot3dFile, SliceFile, Smoke3dFile};
use sightline_input::openfoam::{self, parse_mesh_bytes};
use sightline_input::{vtk, FieldOptions, InputError, Limits};
use sightline_testkit::fds_writer::{self, MeshSpec, ObstSpec};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

const CASE_ENV: &str = "SIGHTLINE_ISSUE10_CASE";
/// Address-space limit of each child, KiB (about 1.9 GiB): the default budget there is half.
const ULIMIT_KB: u64 = 2_000_000;
const MIB: u64 = 1 << 20;

type Outcome = Result<(), InputError>;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Expect {
    /// [`InputError::Budget`]: names the memory budget and what to do.
    Budget,
    /// [`InputError::Limit`]: names the limit.
    Limit,
    /// [`InputError::Malformed`] naming the claim against the data present.
    Claim,
}

struct CatalogueCase {
    name: &'static str,
    expect: Expect,
    /// Text the message must contain.
    needle: &'static str,
    run: fn(&Tmp) -> Outcome,
}

const CASES: &[CatalogueCase] = &[
    // ---- FDS
    CatalogueCase {
        name: "smv_eight_meshes_of_600_cubed",
        expect: Expect::Budget,
        needle: " of 8 ('M",
        run: smv_eight_meshes_of_600_cubed,
    },
    CatalogueCase {
        name: "smv_cells_summed_over_meshes",
        expect: Expect::Budget,
        needle: "mesh 5 of 5 ('M4', 160 x 160 x 160 cells; 20480000 cells in meshes 1..=5)",
        run: smv_cells_summed_over_meshes,
    },
    CatalogueCase {
        name: "slice_header_claims_8e9_values",
        expect: Expect::Limit,
        needle: "claim 8012006001 values per frame (limit 268435456)",
        run: slice_header_claims_8e9_values,
    },
    CatalogueCase {
        name: "s3d_empty_frame_of_a_600_cubed_grid",
        expect: Expect::Budget,
        needle: "217081801 node bytes",
        run: s3d_empty_frame_of_a_600_cubed_grid,
    },
    CatalogueCase {
        name: "plot3d_header_claims_1000_cubed",
        expect: Expect::Limit,
        needle: "1000 x 1000 x 1000 nodes x 5 quantities (limit 268435456)",
        run: plot3d_header_claims_1000_cubed,
    },
    // ---- OpenFOAM
    CatalogueCase {
        name: "foam_owner_uniform_list",
        expect: Expect::Budget,
        needle: "the uniform list of 200000000 owner",
        run: foam_owner_uniform_list,
    },
    CatalogueCase {
        name: "foam_points_uniform_list_default_budget",
        expect: Expect::Budget,
        needle: "the uniform list of 100000000 points",
        run: foam_points_uniform_list_default_budget,
    },
    CatalogueCase {
        name: "foam_gzip_bomb_points",
        expect: Expect::Budget,
        needle: "decompressing the gzip file",
        run: foam_gzip_bomb_points,
    },
    CatalogueCase {
        name: "foam_gzip_bomb_field",
        expect: Expect::Limit,
        needle: "gzip bomb",
        run: foam_gzip_bomb_field,
    },
    // ---- VTK
    CatalogueCase {
        name: "vtk_legacy_points_count",
        expect: Expect::Limit,
        needle: "claims 300000000 points (limit 268435456)",
        run: vtk_legacy_points_count,
    },
    CatalogueCase {
        name: "vtk_legacy_cells_count",
        expect: Expect::Limit,
        needle: "claims 300000000 cells (limit 268435456)",
        run: vtk_legacy_cells_count,
    },
    CatalogueCase {
        name: "vtk_legacy_dimensions",
        expect: Expect::Budget,
        needle: "the grid of 645 x 645 x 645 points",
        run: vtk_legacy_dimensions,
    },
    CatalogueCase {
        name: "vtk_xml_extent_beside_8_values",
        expect: Expect::Claim,
        needle: "has 8 tuples but the grid has 262144000 points",
        run: vtk_xml_extent_beside_8_values,
    },
    CatalogueCase {
        name: "vtk_xml_extent_without_arrays",
        expect: Expect::Budget,
        needle: "the grid of 640 x 640 x 640 points",
        run: vtk_xml_extent_without_arrays,
    },
    CatalogueCase {
        name: "vtk_xml_extent_with_zlib_bomb_default_budget",
        expect: Expect::Budget,
        needle: "blocks inflating to 1073344500 bytes",
        run: vtk_xml_extent_with_zlib_bomb_default_budget,
    },
    CatalogueCase {
        name: "vtk_xml_appended_zlib_header",
        expect: Expect::Budget,
        needle: "1 blocks inflating to 1073741824 bytes",
        run: vtk_xml_appended_zlib_header,
    },
    CatalogueCase {
        name: "vtk_xml_number_of_points",
        expect: Expect::Limit,
        needle: "NumberOfPoints=\"300000000\" (limit 268435456)",
        run: vtk_xml_number_of_points,
    },
];

// ---- the catalogue's two halves ---------------------------------------------------------------

/// Runs every case in its own child under `ulimit -v`; each must end in its expected error.
#[test]
fn catalogue_of_huge_claims_under_ulimit() {
    let exe = std::env::current_exe().unwrap();
    let mut ran = 0;
    let mut failures = Vec::new();
    for c in CASES {
        let out = Command::new("sh")
            .arg("-c")
            .arg(format!("ulimit -v {ULIMIT_KB} && exec \"$0\" \"$@\""))
            .arg(&exe)
            .args(["child_case", "--exact", "--ignored", "--nocapture", "--test-threads=1"])
            .env(CASE_ENV, c.name)
            .output()
            .expect("sh runs");
        let stdout = String::from_utf8_lossy(&out.stdout);
        let tag = format!("ISSUE10 {} ", c.name);
        // The harness may print "test child_case ... " before the case's line.
        match stdout.lines().find_map(|l| l.find(&tag).map(|i| &l[i..])) {
            Some(line) if out.status.success() => {
                println!("{line}");
                ran += 1;
            }
            _ => failures.push(format!(
                "{}: child {} (a reader that allocates what the header claims aborts under ulimit -v {ULIMIT_KB})\n--- stdout\n{}\n--- stderr\n{}",
                c.name,
                out.status,
                tail(&stdout),
                tail(&String::from_utf8_lossy(&out.stderr))
            )),
        }
    }
    assert!(
        failures.is_empty(),
        "{} case(s) failed:\n{}",
        failures.len(),
        failures.join("\n\n")
    );
    assert_eq!(ran, CASES.len(), "every case ran");
    assert!(ran >= 15, "the catalogue has only {ran} cases");
}

fn tail(s: &str) -> String {
    let lines: Vec<&str> = s.lines().collect();
    lines[lines.len().saturating_sub(15)..].join("\n")
}

/// One case, in a child process (see [`catalogue_of_huge_claims_under_ulimit`]); does nothing
/// without `SIGHTLINE_ISSUE10_CASE`.
#[test]
#[ignore = "run by catalogue_of_huge_claims_under_ulimit in a child process"]
fn child_case() {
    let Ok(name) = std::env::var(CASE_ENV) else { return };
    let c = CASES
        .iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no case {name}"));
    let tmp = Tmp::new(&name);
    let e = match (c.run)(&tmp) {
        Ok(()) => panic!("{name}: read without error"),
        Err(e) => e,
    };
    let msg = e.to_string();
    let kind_ok = match c.expect {
        Expect::Budget => {
            matches!(e, InputError::Budget { .. })
                && msg.contains("memory budget")
                && msg.contains("raise --memory-limit or use a coarser output")
        }
        Expect::Limit => matches!(e, InputError::Limit { .. }) && msg.contains("(limit "),
        Expect::Claim => matches!(e, InputError::Malformed { .. }),
    };
    assert!(kind_ok, "{name}: expected {:?}, got: {msg}", c.expect);
    assert!(msg.contains(c.needle), "{name}: '{}' not in: {msg}", c.needle);
    println!("ISSUE10 {name} [{:?}]: {msg}", c.expect);
}

// ---- FDS cases --------------------------------------------------------------------------------

fn limits(bytes: u64) -> Limits {
    Limits::default().with_memory_limit(bytes)
}

fn cube_meshes(n: usize, cells: usize) -> Vec<MeshSpec> {
    (0..n)
        .map(|m| {
            let x = m as f64 * 10.0;
            MeshSpec::uniform(&format!("M{m}"), [x, 0.0, 0.0], [x + 10.0, 10.0, 10.0], [cells; 3])
        })
        .collect()
}

/// The case: 8 meshes of 600³ declared in a ~290 KB `.smv` (6.9 GB of blockers), under
/// the default budget (half of the child's address space).
fn smv_eight_meshes_of_600_cubed(t: &Tmp) -> Outcome {
    let p = smv(t, cube_meshes(8, 600), |_| {});
    println!("{} bytes of .smv", std::fs::metadata(&p).unwrap().len());
    fds::open(&p, &FdsOptions::default()).map(|_| ())
}

/// Each mesh fits the budget, the sum does not.
fn smv_cells_summed_over_meshes(t: &Tmp) -> Outcome {
    let p = smv(t, cube_meshes(5, 160), |_| {});
    let options = FdsOptions {
        limits: limits(64 * MIB),
        ..FdsOptions::default()
    };
    fds::open(&p, &options).map(|_| ())
}

fn slice_header_claims_8e9_values(t: &Tmp) -> Outcome {
    let b = fds_writer::slice_file("SOOT DENSITY", "rho_C", "kg/m3", [0, 2000, 0, 2000, 0, 2000], &[]);
    let p = t.write("huge.sf", b);
    SliceFile::open(&p, None, &Limits::default()).map(|_| ())
}

fn i32s(v: &[i32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// A 600³ header and one empty frame (n_out = 0, which reads as 601³ zero bytes).
fn s3d_empty_frame_of_a_600_cubed_grid(t: &Tmp) -> Outcome {
    let mut b = Vec::new();
    fds_writer::record(&mut b, &i32s(&[1, 0, 0, 600, 0, 600, 0, 600]));
    fds_writer::record(&mut b, &0f32.to_le_bytes());
    fds_writer::record(&mut b, &i32s(&[601 * 601 * 601, 0]));
    fds_writer::record(&mut b, &[]);
    let p = t.write("huge.s3d", b);
    let f = Smoke3dFile::open(&p, None, &limits(64 * MIB))?;
    f.frame_bytes(0).map(|_| ())
}

fn plot3d_header_claims_1000_cubed(t: &Tmp) -> Outcome {
    let mut b = Vec::new();
    fds_writer::record(&mut b, &i32s(&[1000, 1000, 1000]));
    fds_writer::record(&mut b, &[0u8; 16]);
    let p = t.write("huge.q", b);
    Plot3dFile::open(&p, None, &Limits::default()).map(|_| ())
}

// ---- OpenFOAM cases ---------------------------------------------------------------------------

fn foam_header(class: &str, object: &str) -> String {
    format!("FoamFile\n{{\n    version 2.0;\n    format ascii;\n    class {class};\n    object {object};\n}}\n")
}

fn foam_owner_uniform_list(_: &Tmp) -> Outcome {
    let text = format!("{}\n200000000{{0}}\n", foam_header("labelList", "owner"));
    parse_mesh_bytes(Path::new("owner"), "owner", text.into_bytes(), &limits(64 * MIB)).map(|_| ())
}

fn foam_points_uniform_list_default_budget(_: &Tmp) -> Outcome {
    let text = format!("{}\n100000000{{(0 0 0)}}\n", foam_header("vectorField", "points"));
    parse_mesh_bytes(Path::new("points"), "points", text.into_bytes(), &Limits::default()).map(|_| ())
}

/// `members` gzip members of 64 MiB of `fill` each: 2 GiB from about 2 MB with 32.
fn gzip_bomb(prefix: &[u8], members: usize) -> Vec<u8> {
    let block = {
        let mut e = GzEncoder::new(Vec::new(), Compression::best());
        e.write_all(&vec![b' '; 64 << 20]).unwrap();
        e.finish().unwrap()
    };
    let mut head = GzEncoder::new(Vec::new(), Compression::best());
    head.write_all(prefix).unwrap();
    let mut out = head.finish().unwrap();
    for _ in 0..members {
        out.extend_from_slice(&block);
    }
    out
}

fn two_hex_copy(t: &Tmp) -> PathBuf {
    fn copy(from: &Path, to: &Path) {
        std::fs::create_dir_all(to).unwrap();
        for e in std::fs::read_dir(from).unwrap() {
            let e = e.unwrap();
            if e.path().is_dir() {
                copy(&e.path(), &to.join(e.file_name()));
            } else {
                std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
            }
        }
    }
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/openfoam/two_hex");
    let dst = t.path("case");
    copy(&src, &dst);
    dst
}

/// The case: a 2 MB gzip that inflates to 2 GiB, as the mesh's points.
fn foam_gzip_bomb_points(t: &Tmp) -> Outcome {
    let case = two_hex_copy(t);
    let pm = case.join("constant/polyMesh");
    std::fs::remove_file(pm.join("points")).unwrap();
    let bomb = gzip_bomb(foam_header("vectorField", "points").as_bytes(), 32);
    println!("{} bytes of gzip", bomb.len());
    std::fs::write(pm.join("points.gz"), bomb).unwrap();
    let options = FieldOptions {
        limits: limits(256 * MIB),
        ..FieldOptions::default()
    };
    openfoam::open(&case, &options).map(|_| ())
}

/// A bomb as a field (0.5 MB inflating to 512 MiB): refused once it inflates past what a field
/// of the mesh can take (default limits). The 2 MB one is refused unread: the file alone is
/// larger than that.
fn foam_gzip_bomb_field(t: &Tmp) -> Outcome {
    let case = two_hex_copy(t);
    std::fs::remove_file(case.join("1.5/rho")).unwrap();
    std::fs::write(
        case.join("1.5/rho.gz"),
        gzip_bomb(foam_header("volScalarField", "rho").as_bytes(), 8),
    )
    .unwrap();
    let c = openfoam::open(&case, &FieldOptions::default())?;
    for s in &c.sources {
        for f in 0..s.info().times.len() {
            s.read(f)?;
        }
    }
    Ok(())
}

// ---- VTK cases --------------------------------------------------------------------------------

fn open_vtk(p: &Path, limits: Limits) -> Outcome {
    let options = FieldOptions {
        limits,
        ..FieldOptions::default()
    };
    let c = vtk::open(p, &options)?;
    for s in &c.sources {
        s.read(0)?;
    }
    Ok(())
}

fn vtk_legacy_points_count(t: &Tmp) -> Outcome {
    let text = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 300000000 float\n0 0 0\n";
    open_vtk(&t.write("p.vtk", text), Limits::default())
}

fn vtk_legacy_cells_count(t: &Tmp) -> Outcome {
    let text =
        "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nCELLS 300000000 1200000000\n4 0 1 2 3\n";
    open_vtk(&t.write("c.vtk", text), Limits::default())
}

fn vtk_legacy_dimensions(t: &Tmp) -> Outcome {
    let text = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 645 645 645\nORIGIN 0 0 0\nSPACING 1 1 1\n";
    open_vtk(&t.write("d.vtk", text), limits(64 * MIB))
}

/// The shipped fixture: a 445-byte `.vti` claiming 640³ points beside arrays of 8 values.
fn vtk_xml_extent_beside_8_values(_: &Tmp) -> Outcome {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/bad/vtk/xml_image_huge_extent.vti");
    open_vtk(&p, Limits::default())
}

fn vti(extent: &str, compressor: &str, point_data: &str, appended: &[u8]) -> Vec<u8> {
    let mut b = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt32\"{compressor}>\n <ImageData WholeExtent=\"{extent}\" Origin=\"0 0 0\" Spacing=\"1 1 1\">\n  \
         <Piece Extent=\"{extent}\">\n   <PointData>{point_data}</PointData>\n  </Piece>\n </ImageData>\n"
    )
    .into_bytes();
    if !appended.is_empty() {
        b.extend_from_slice(b" <AppendedData encoding=\"raw\">\n_");
        b.extend_from_slice(appended);
        b.extend_from_slice(b"\n </AppendedData>\n");
    }
    b.extend_from_slice(b"</VTKFile>\n");
    b
}

fn vtk_xml_extent_without_arrays(t: &Tmp) -> Outcome {
    let b = vti("0 639 0 639 0 639", "", "", &[]);
    println!("{} bytes of .vti", b.len());
    open_vtk(&t.write("e.vti", b), limits(256 * MIB))
}

const ZLIB: &str = " compressor=\"vtkZLibDataCompressor\"";
const APPENDED_RHO: &str = "<DataArray type=\"Float32\" Name=\"rho\" format=\"appended\" offset=\"0\"/>";

/// A 645³ image whose point array is real zlib data for 645³ float32 zeros (1 GiB inflated from
/// about 1 MB), under the default budget: refused before any block is inflated.
fn vtk_xml_extent_with_zlib_bomb_default_budget(t: &Tmp) -> Outcome {
    let total: u64 = 645 * 645 * 645 * 4;
    let bs: u64 = 64 << 20;
    let nb = total.div_ceil(bs);
    let last = total - (nb - 1) * bs;
    let block = |n: u64| {
        let mut e = ZlibEncoder::new(Vec::new(), Compression::best());
        e.write_all(&vec![0u8; n as usize]).unwrap();
        e.finish().unwrap()
    };
    let (full, tail) = (block(bs), block(last));
    let mut data = Vec::new();
    for v in [nb, bs, last] {
        data.extend_from_slice(&(v as u32).to_le_bytes());
    }
    for k in 0..nb {
        let n = if k + 1 == nb { tail.len() } else { full.len() };
        data.extend_from_slice(&(n as u32).to_le_bytes());
    }
    for k in 0..nb {
        data.extend_from_slice(if k + 1 == nb { &tail } else { &full });
    }
    let b = vti("0 644 0 644 0 644", ZLIB, APPENDED_RHO, &data);
    println!("{} bytes of .vti", b.len());
    open_vtk(&t.write("z.vti", b), Limits::default())
}

/// A 2³ image whose appended zlib header claims one 1 GiB block from 16 bytes.
fn vtk_xml_appended_zlib_header(t: &Tmp) -> Outcome {
    let mut data = Vec::new();
    for v in [1u32, 1 << 30, 1 << 30, 16] {
        data.extend_from_slice(&v.to_le_bytes());
    }
    data.extend_from_slice(&[0x78; 16]);
    let b = vti("0 1 0 1 0 1", ZLIB, APPENDED_RHO, &data);
    open_vtk(&t.write("h.vti", b), limits(64 * MIB))
}

fn vtk_xml_number_of_points(_: &Tmp) -> Outcome {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/bad/vtk/xml_number_of_points_huge.vtu");
    open_vtk(&p, Limits::default())
}

// ---- budgets over whole reads -------------------------------------------------------------------

/// A two-mesh case with a cell-centred soot density slice per mesh.
fn slice_case(t: &Tmp) -> PathBuf {
    let meshes = two_meshes();
    for (m, mesh) in meshes.iter().enumerate() {
        write_slice(t, &format!("s_{m}.sf"), mesh, full(mesh), true, "SOOT DENSITY", "kg/m3");
    }
    smv(t, meshes.clone(), |w| {
        for (m, mesh) in meshes.iter().enumerate() {
            w.slice_entry(
                true,
                m + 1,
                full(mesh),
                1,
                &format!("s_{m}.sf"),
                "SOOT DENSITY",
                "rho_C",
                "kg/m3",
            );
        }
    })
}

/// The domain stays charged after `open`; a frame read charges its buffers and returns them;
/// a budget that holds the domain but not a frame refuses the read with the budget named.
#[test]
fn frame_reads_return_their_charge() {
    let t = Tmp::new("charge");
    let p = slice_case(&t);
    let lim = limits(64 * MIB);
    let case = fds::open(
        &p,
        &FdsOptions {
            limits: lim.clone(),
            ..FdsOptions::default()
        },
    )
    .unwrap();
    let domain = lim.budget.used();
    let cells = case.domain.cell_count() as u64;
    assert!(domain >= 4 * cells, "domain charged: {domain} bytes for {cells} cells");
    for f in 0..case.sources[0].info().times.len() {
        case.sources[0].read(f).unwrap();
        assert_eq!(lim.budget.used(), domain, "frame {f} returned its charge");
    }
    assert!(lim.budget.peak() >= domain + 4 * cells, "peak {}", lim.budget.peak());
    let tight = limits(domain + 8);
    let case = fds::open(
        &p,
        &FdsOptions {
            limits: tight,
            ..FdsOptions::default()
        },
    )
    .unwrap();
    let e = case.sources[0].read(0).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, InputError::Budget { .. }), "{msg}");
    assert!(msg.contains("frame 0 of 3-D slice 'SOOT DENSITY'"), "{msg}");
    assert!(msg.contains("s_0.sf"), "{msg}");
}

/// The shipped OpenFOAM room fire under 1 MiB: refused, naming the file and the budget; under
/// the default budget the mesh stays charged and frames return their charge.
#[test]
fn real_case_under_a_small_budget_is_refused() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/room_fire/data");
    let options = FieldOptions {
        limits: limits(MIB),
        ..FieldOptions::default()
    };
    let e = openfoam::open(&dir, &options).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, InputError::Budget { .. }), "{msg}");
    assert!(
        msg.contains("polyMesh") && msg.contains("memory budget is 1.0 MiB"),
        "{msg}"
    );
    let lim = Limits::default();
    let options = FieldOptions {
        limits: lim.clone(),
        ..FieldOptions::default()
    };
    let case = openfoam::open(&dir, &options).unwrap();
    let kept = lim.budget.used();
    assert!(kept > 8910 * 36, "the mesh is charged: {kept} bytes");
    case.sources[0].read(36).unwrap();
    assert_eq!(lim.budget.used(), kept);
}

/// A plain (not gzipped) field larger than a field of its mesh can be is refused before it is
/// read.
#[test]
fn plain_field_larger_than_its_mesh_allows() {
    let t = Tmp::new("plain_field");
    let case = two_hex_copy(&t);
    let mut text = foam_header("volScalarField", "rho").into_bytes();
    text.resize(text.len() + (2 << 20), b' ');
    std::fs::write(case.join("1.5/rho"), text).unwrap();
    let c = openfoam::open(&case, &FieldOptions::default()).unwrap();
    let e = c.sources[0].read(1).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, InputError::Limit { .. }), "{msg}");
    assert!(
        msg.contains("1.5/rho") && msg.contains("more than a field of the mesh's 2 cells and 11 faces"),
        "{msg}"
    );
}

// ---- negative values ----------------------------------------------------------------------------

#[test]
fn negative_values_are_clamped_and_counted() {
    let mut f = SmokeFrame::DensityAndMassFraction {
        density: vec![1.2, -0.1, 1.1],
        mass_fraction: vec![-1e-6, 2e-3, -0.0],
    };
    assert_eq!(sightline_input::clamp_negative(&mut f), 2);
    assert_eq!(
        f,
        SmokeFrame::DensityAndMassFraction {
            density: vec![1.2, 0.0, 1.1],
            mass_fraction: vec![0.0, 2e-3, -0.0],
        }
    );
    assert_eq!(
        sightline_input::clamp_negative(&mut f),
        0,
        "a clamped frame has none left"
    );
    let mut e = SmokeFrame::Extinction(vec![-3.0; 5]);
    assert_eq!(sightline_input::clamp_negative(&mut e), 5);
    let mut s = SmokeFrame::SootDensity(Vec::new());
    assert_eq!(sightline_input::clamp_negative(&mut s), 0);
}

// ---- OBST marking -------------------------------------------------------------------------------

/// 20,000 obstructions each covering the whole 200³ mesh (OBSTs × cells = 1.6·10¹¹ cell writes
/// for box-by-box filling, about 50 s): marking costs about the mesh, and every cell keeps the
/// last obstruction.
#[test]
fn obstruction_marking_costs_about_the_mesh() {
    let mut m = MeshSpec::uniform("A", [0.0; 3], [20.0; 3], [200, 200, 200]);
    let n = 20_000;
    m.obsts = (0..n)
        .map(|k| ObstSpec {
            ijk: [(k % 3) as i64, 200, 0, 200 - (k % 5) as i64, 0, 200],
            surface: 0,
            id: None,
        })
        .collect();
    // The last one covers everything, so every cell ends with it.
    m.obsts.push(ObstSpec {
        ijk: [0, 200, 0, 200, 0, 200],
        surface: 0,
        id: Some("LAST".into()),
    });
    let mut w = sightline_testkit::fds_writer::SmvWriter::new("case");
    w.meshes = vec![m];
    let smv = fds::parse_smv(Path::new("/x/case.smv"), &w.text(), &Limits::default()).unwrap();
    let t = std::time::Instant::now();
    let (mm, stats) = fds::build_domain(&smv, &Limits::default(), &mut Vec::new()).unwrap();
    let took = t.elapsed();
    println!("{} obstructions on 200^3: {took:?}", stats.obstructions);
    assert!(took.as_secs_f64() < 20.0, "OBST marking took {took:?}");
    assert_eq!(stats.solid_cells, 8_000_000);
    let last = n as u32;
    assert!(mm.meshes()[0].blockers().iter().all(|&b| b == last));
    assert_eq!(mm.surfaces()[last as usize].name, "LAST");
    assert!(mm.meshes()[0].blockers().iter().all(|&b| b != GAS));
}

#[test]
fn rle_too_short_for_the_grid_fails_before_allocating() {
    let e = fds::decode_rle(&[255, 0, 255], 1 << 28).unwrap_err();
    assert!(e.contains("at most 257 values, fewer than the 268435456"), "{e}");
    assert_eq!(fds::decode_rle(&[255, 7, 255, 255, 7, 3], 258).unwrap(), vec![7; 258]);
}
