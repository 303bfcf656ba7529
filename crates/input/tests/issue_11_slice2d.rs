//! Issue 11: horizontal 2-D slices (`&SLCF PBZ=…`) as smoke sources over their own slab.
//! Synthetic cases from the testkit FDS writer with an analytic field; truths: the field at each
//! cell centre or node of the plane, FDS's definitions of OPTICAL DENSITY (K/2.3) and VISIBILITY
//! (C/max(C/S_max, K)), the layer FDS stores (cell K between nodes K−1 and K), and the case's
//! solids in that layer.
mod fds_support;
use fds_support::*;
use sightline_field::{Domain, MultiMesh, SmokeFrame, GAS};
use sightline_input::fds::{self, FdsOptions};
use sightline_input::{InputError, SourceKind};
use sightline_testkit::fds_writer::{self, MeshSpec, ObstSpec, SmvWriter};

fn slab(d: &Domain) -> &MultiMesh {
    match d {
        Domain::Rectilinear(m) => m,
        _ => panic!("not rectilinear"),
    }
}

fn values(f: SmokeFrame) -> Vec<f32> {
    match f {
        SmokeFrame::Extinction(v) | SmokeFrame::SootDensity(v) | SmokeFrame::FuelConcentration(v) => v,
        SmokeFrame::DensityAndMassFraction { density, .. } => density,
    }
}

fn plane_field(x: f64, y: f64, t: f64) -> f32 {
    (0.05 + 0.1 * x + 0.2 * y + 0.01 * t) as f32
}

/// Values of a horizontal plane of `m` at index `k` as FDS stores them: cell-centred with the
/// leading x and y layer (`ghost`), or node values; `map` turns the field into stored values.
fn plane_values(m: &MeshSpec, cell: bool, t: f64, map: &dyn Fn(f32) -> f32) -> Vec<f32> {
    let c = cells(m);
    let mut v = Vec::new();
    for jj in 0..=c[1] {
        for ii in 0..=c[0] {
            if cell {
                if ii == 0 || jj == 0 {
                    v.push(-7.0);
                    continue;
                }
                let cx = 0.5 * (m.nodes[0][ii - 1] + m.nodes[0][ii]);
                let cy = 0.5 * (m.nodes[1][jj - 1] + m.nodes[1][jj]);
                v.push(map(plane_field(cx, cy, t)));
            } else {
                v.push(map(plane_field(m.nodes[0][ii], m.nodes[1][jj], t)));
            }
        }
    }
    v
}

struct Plane<'a> {
    file: &'a str,
    mesh: usize,
    cell: bool,
    k: i32,
    label: &'a str,
    units: &'a str,
    slcf: usize,
}

fn write_plane(dir: &Tmp, meshes: &[MeshSpec], p: &Plane, map: &dyn Fn(f32) -> f32) -> [i32; 6] {
    let m = &meshes[p.mesh - 1];
    let c = cells(m);
    let b = [0, c[0] as i32, 0, c[1] as i32, p.k, p.k];
    let frames: Vec<(f32, Vec<f32>)> = TIMES
        .iter()
        .map(|&t| (t as f32, plane_values(m, p.cell, t, map)))
        .collect();
    dir.write(p.file, fds_writer::slice_file(p.label, "short", p.units, b, &frames));
    b
}

fn entry(w: &mut SmvWriter, p: &Plane, b: [i32; 6]) {
    w.slice_entry(p.cell, p.mesh, b, p.slcf, p.file, p.label, "short", p.units);
}

/// Two meshes (A stretched in x, B uniform) with an obstruction in A's upper layer (kept in
/// the slab) and one in its lower layer (not in the slab).
fn meshes() -> Vec<MeshSpec> {
    let mut m = two_meshes();
    m[0].obsts.push(ObstSpec {
        ijk: [1, 2, 0, 1, 1, 2],
        surface: 0,
        id: Some("Upper".into()),
    });
    m[0].obsts.push(ObstSpec {
        ijk: [3, 4, 1, 2, 0, 1],
        surface: 0,
        id: Some("Lower".into()),
    });
    m
}

fn forced() -> FdsOptions {
    FdsOptions {
        prefer: Some(SourceKind::FdsSlice2d),
        ..FdsOptions::default()
    }
}

/// A cell-centred extinction plane at K = 2 (cell 0.5–1.0 m) over both meshes: the slab is one
/// cell thick at 0.5–1.0 m, holds the upper obstruction (same surface) and not the lower one,
/// every slab cell holds the field at its centre, and a camera is refused with the 3-D lines.
#[test]
fn cell_centred_plane_is_a_slab_source() {
    let dir = Tmp::new("p2d-cell");
    let ms = meshes();
    let planes: Vec<Plane> = (1..=2)
        .map(|m| Plane {
            file: if m == 1 { "k_1.sf" } else { "k_2.sf" },
            mesh: m,
            cell: true,
            k: 2,
            label: "SOOT EXTINCTION COEFFICIENT",
            units: "1/m",
            slcf: 3,
        })
        .collect();
    let bs: Vec<[i32; 6]> = planes.iter().map(|p| write_plane(&dir, &ms, p, &|v| v)).collect();
    let smv = smv(&dir, ms.clone(), |w| {
        for (p, b) in planes.iter().zip(&bs) {
            entry(w, p, *b);
        }
    });
    // Nothing 3-D: the plane is the case's source even unforced.
    let case = fds::open(&smv, &FdsOptions::default()).unwrap();
    assert_eq!(case.sources.len(), 1);
    let src = &case.sources[0];
    assert_eq!(src.info().kind, SourceKind::FdsSlice2d);
    assert_eq!(src.info().times, TIMES.to_vec());
    let s = slab(src.domain().expect("own domain"));
    let full = slab(&case.domain);
    assert_eq!(s.meshes().len(), 2);
    for g in s.meshes() {
        assert_eq!(g.cells()[2], 1);
        assert_eq!(g.nodes(2), &[0.5, 1.0]);
    }
    assert_eq!(s.surfaces(), full.surfaces(), "same surfaces, same indices");
    let a = &s.meshes()[0];
    let fa = &full.meshes()[0];
    let upper = fa.blockers()[fa.cell_index(1, 0, 1)];
    assert_ne!(upper, GAS);
    assert_eq!(a.blockers()[a.cell_index(1, 0, 0)], upper);
    let solid: usize = s
        .meshes()
        .iter()
        .map(|g| g.blockers().iter().filter(|&&b| b != GAS).count())
        .sum();
    assert_eq!(solid, 1, "only the upper layer's obstruction");
    for (f, &t) in TIMES.iter().enumerate() {
        let v = values(src.read(f).unwrap());
        assert_eq!(v.len(), s.cell_count());
        for (m, g) in s.meshes().iter().enumerate() {
            let [nx, ny, _] = g.cells();
            for j in 0..ny {
                for i in 0..nx {
                    let c = |a: usize, i: usize| 0.5 * (g.nodes(a)[i] + g.nodes(a)[i + 1]);
                    let got = v[s.cell_offset(m) as usize + g.cell_index(i, j, 0)];
                    assert_close(got, plane_field(c(0, i), c(1, j), t), 1e-6, "slab cell");
                }
            }
        }
    }
    let why = src.no_camera_view().expect("no camera");
    assert!(why.contains("camera view needs 3-D"), "{why}");
    assert!(
        why.contains("&SLCF XB=0,2,0,1,0,1, QUANTITY='SOOT DENSITY', CELL_CENTERED=T /"),
        "{why}"
    );
    assert!(why.contains("SMOKE3D") && why.contains("z = 0.5–1 m"), "{why}");
}

/// A node-centred plane at node K = 1 (z = 0.5 m): the slab is the layer above (0.5–1.0 m) and
/// both of its node layers hold the plane's node values (constant in z).
#[test]
fn node_centred_plane_fills_both_node_layers() {
    let dir = Tmp::new("p2d-node");
    let ms = meshes();
    let planes: Vec<Plane> = (1..=2)
        .map(|m| Plane {
            file: if m == 1 { "n_1.sf" } else { "n_2.sf" },
            mesh: m,
            cell: false,
            k: 1,
            label: "SOOT DENSITY",
            units: "mg/m3",
            slcf: 1,
        })
        .collect();
    let bs: Vec<[i32; 6]> = planes.iter().map(|p| write_plane(&dir, &ms, p, &|v| v)).collect();
    let smv = smv(&dir, ms.clone(), |w| {
        for (p, b) in planes.iter().zip(&bs) {
            entry(w, p, *b);
        }
    });
    let case = fds::open(&smv, &forced()).unwrap();
    let src = &case.sources[0];
    let s = slab(src.domain().unwrap());
    for g in s.meshes() {
        assert_eq!(g.nodes(2), &[0.5, 1.0]);
    }
    let v = values(src.read(2).unwrap());
    assert_eq!(v.len(), s.node_count());
    for (m, g) in s.meshes().iter().enumerate() {
        let [nx, ny, _] = g.cells();
        for k in 0..2 {
            for j in 0..=ny {
                for i in 0..=nx {
                    let got = v[s.node_offset(m) as usize + g.node_index(i, j, k)];
                    let want = plane_field(g.nodes(0)[i], g.nodes(1)[j], 5.0) * 1e-6;
                    assert_close(got, want, 1e-6, "node (mg/m3 → kg/m3)");
                }
            }
        }
    }
}

/// OPTICAL DENSITY is K/2.3 in FDS; VISIBILITY is C/max(C/S_max, K) with `&MISC` constants of the
/// case's `.fds`: the sources give K back (the bound C/S_max at the cap), and the samples at the
/// cap are counted in a warning.
#[test]
fn optical_density_and_visibility_give_extinction() {
    let dir = Tmp::new("p2d-odvis");
    let ms = meshes();
    let (c, smax) = (8.0f32, 20.0f32);
    dir.write(
        "case.fds",
        "&HEAD CHID='case' /\n&MISC VISIBILITY_FACTOR=8., MAXIMUM_VISIBILITY = 20.0 /\n&TAIL /\n",
    );
    // K = 2 × (field − 0.05) makes some cells clearer than C/S_max = 0.4 1/m.
    let k_of = |v: f32| 2.0 * (v - 0.05);
    let od = Plane {
        file: "od.sf",
        mesh: 2,
        cell: true,
        k: 1,
        label: "SOOT OPTICAL DENSITY",
        units: "1/m",
        slcf: 1,
    };
    let vis = Plane {
        file: "vis.sf",
        mesh: 2,
        cell: true,
        k: 1,
        label: "SOOT VISIBILITY",
        units: "m",
        slcf: 2,
    };
    let b1 = write_plane(&dir, &ms, &od, &|v| k_of(v) / 2.3);
    let b2 = write_plane(&dir, &ms, &vis, &|v| c / (c / smax).max(k_of(v)));
    let smv = smv(&dir, ms.clone(), |w| {
        entry(w, &od, b1);
        entry(w, &vis, b2);
    });
    let case = fds::open(&smv, &forced()).unwrap();
    let labels: Vec<&str> = case.sources.iter().map(|s| s.info().label.as_str()).collect();
    assert_eq!(labels, ["SOOT OPTICAL DENSITY", "SOOT VISIBILITY"]);
    let m = &ms[1];
    let mut capped = 0;
    for (f, &t) in TIMES.iter().enumerate() {
        let od_k = values(case.sources[0].read(f).unwrap());
        let vis_k = values(case.sources[1].read(f).unwrap());
        let s = slab(case.sources[0].domain().unwrap());
        assert_eq!(s.meshes().len(), 1, "mesh B only");
        let g = &s.meshes()[0];
        let [nx, ny, _] = g.cells();
        for j in 0..ny {
            for i in 0..nx {
                let cx = 0.5 * (m.nodes[0][i] + m.nodes[0][i + 1]);
                let cy = 0.5 * (m.nodes[1][j] + m.nodes[1][j + 1]);
                let k = k_of(plane_field(cx, cy, t));
                let id = g.cell_index(i, j, 0);
                assert_close(od_k[id], k, 1e-6, "K from OD");
                if k <= c / smax {
                    capped += 1;
                    assert_close(vis_k[id], c / smax, 1e-6, "bound at the cap");
                } else {
                    assert_close(vis_k[id], k, 1e-5, "K from S");
                }
            }
        }
    }
    assert!(
        capped > 0 && capped < 18,
        "the case must hit the cap sometimes: {capped}"
    );
    let note = case
        .warnings
        .iter()
        .find(|w| w.contains("SOOT VISIBILITY") && w.contains("MAXIMUM_VISIBILITY"))
        .unwrap_or_else(|| panic!("{:?}", case.warnings));
    assert!(note.contains(&format!("{capped} of 18 samples")), "{note}");
    assert!(note.contains("C = 8, S_max = 20 m"), "{note}");
    assert!(note.contains("K <= 0.4 1/m"), "{note}");
}

/// Planes at two heights: forcing slice2d needs `slice_z_m`, which picks the one whose layer
/// holds it (bounds included); a height in neither lists the planes. Asking for 3-D data
/// answers in the scene file's words.
#[test]
fn heights_and_messages() {
    let dir = Tmp::new("p2d-heights");
    let ms = meshes();
    let low = Plane {
        file: "low.sf",
        mesh: 1,
        cell: true,
        k: 1,
        label: "SOOT EXTINCTION COEFFICIENT",
        units: "1/m",
        slcf: 1,
    };
    let high = Plane {
        file: "high.sf",
        mesh: 1,
        cell: true,
        k: 2,
        label: "SOOT EXTINCTION COEFFICIENT",
        units: "1/m",
        slcf: 2,
    };
    let b1 = write_plane(&dir, &ms, &low, &|v| v);
    let b2 = write_plane(&dir, &ms, &high, &|v| v);
    let smv = smv(&dir, ms.clone(), |w| {
        entry(w, &low, b1);
        entry(w, &high, b2);
    });
    let e = fds::open(&smv, &forced()).unwrap_err().to_string();
    assert!(
        e.contains("slice_z_m") && e.contains("z = 0–0.5 m") && e.contains("z = 0.5–1 m"),
        "{e}"
    );
    for (z, lo) in [(0.5, 0.0), (0.2, 0.0), (0.75, 0.5), (1.0, 0.5)] {
        let opts = FdsOptions {
            slice_z_m: Some(z),
            ..forced()
        };
        let case = fds::open(&smv, &opts).unwrap();
        let (l, _) = case.sources[0].domain().unwrap().bounds();
        assert_eq!(l[2], lo, "z = {z}");
    }
    let e = fds::open(
        &smv,
        &FdsOptions {
            slice_z_m: Some(1.5),
            ..forced()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("slice_z_m = 1.5 m"), "{e}");
    let e = fds::open(
        &smv,
        &FdsOptions {
            prefer: Some(SourceKind::FdsSlice3d),
            ..FdsOptions::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("source = \"slice3d\"") && e.contains("source = \"slice2d\""),
        "{e}"
    );
    assert!(!e.contains("FdsSlice"), "{e}");
}

/// A missing piece leaves its mesh out of the slab (warning); with `missing_mesh_as_clear` the
/// mesh stays, smoke-free.
#[test]
fn missing_piece() {
    let dir = Tmp::new("p2d-missing");
    let ms = meshes();
    let planes: Vec<Plane> = (1..=2)
        .map(|m| Plane {
            file: if m == 1 { "m_1.sf" } else { "m_2.sf" },
            mesh: m,
            cell: true,
            k: 2,
            label: "SOOT EXTINCTION COEFFICIENT",
            units: "1/m",
            slcf: 1,
        })
        .collect();
    let b = write_plane(&dir, &ms, &planes[0], &|v| v);
    let b2 = [0, 2, 0, 3, 2, 2];
    let smv = smv(&dir, ms.clone(), |w| {
        entry(w, &planes[0], b);
        entry(w, &planes[1], b2);
    });
    let case = fds::open(&smv, &forced()).unwrap();
    assert_eq!(slab(case.sources[0].domain().unwrap()).meshes().len(), 1);
    assert!(
        case.warnings
            .iter()
            .any(|w| w.contains("m_2.sf") && w.contains("leaves those meshes out")),
        "{:?}",
        case.warnings
    );
    let opts = FdsOptions {
        missing_mesh_as_clear: true,
        ..forced()
    };
    let case = fds::open(&smv, &opts).unwrap();
    let s = slab(case.sources[0].domain().unwrap());
    assert_eq!(s.meshes().len(), 2);
    let v = values(case.sources[0].read(0).unwrap());
    let off = s.cell_offset(1) as usize;
    assert!(v[off..].iter().all(|&x| x == 0.0));
    assert!(v[..off].iter().all(|&x| x > 0.0));
}

/// Hostile plane files: each fails with an error naming the file (and the place), never a panic.
#[test]
fn hostile_plane_files() {
    let ms = meshes();
    let p = Plane {
        file: "h.sf",
        mesh: 2,
        cell: true,
        k: 1,
        label: "SOOT VISIBILITY",
        units: "m",
        slcf: 1,
    };
    let good = |dir: &Tmp| write_plane(dir, &ms, &p, &|v| 3.0 / v.max(0.1));
    type Make<'a> = Box<dyn Fn(&Tmp) -> [i32; 6] + 'a>;
    let cases: Vec<(&str, Make, &str)> = vec![
        (
            "header cut",
            Box::new(|d: &Tmp| {
                let b = good(d);
                let bytes = std::fs::read(d.path("h.sf")).unwrap();
                d.write("h.sf", &bytes[..100]);
                b
            }),
            "h.sf",
        ),
        (
            "bounds beyond the mesh",
            Box::new(|d: &Tmp| {
                good(d);
                let frames = vec![(0.0f32, vec![1.0f32; 4 * 5])];
                d.write(
                    "h.sf",
                    fds_writer::slice_file("SOOT VISIBILITY", "s", "m", [0, 3, 0, 4, 1, 1], &frames),
                );
                [0, 3, 0, 4, 1, 1]
            }),
            "leave mesh 2",
        ),
        (
            "a zero visibility",
            Box::new(|d: &Tmp| {
                let frames = vec![(0.0f32, vec![0.0f32; 3 * 4])];
                d.write(
                    "h.sf",
                    fds_writer::slice_file("SOOT VISIBILITY", "s", "m", [0, 2, 0, 3, 1, 1], &frames),
                );
                [0, 2, 0, 3, 1, 1]
            }),
            "impossible",
        ),
        (
            "NaN",
            Box::new(|d: &Tmp| {
                let mut v = vec![5.0f32; 3 * 4];
                v[7] = f32::NAN;
                d.write(
                    "h.sf",
                    fds_writer::slice_file("SOOT VISIBILITY", "s", "m", [0, 2, 0, 3, 1, 1], &[(0.0, v)]),
                );
                [0, 2, 0, 3, 1, 1]
            }),
            "not a finite number",
        ),
        (
            "unknown units",
            Box::new(|d: &Tmp| {
                let frames = vec![(0.0f32, vec![5.0f32; 3 * 4])];
                d.write(
                    "h.sf",
                    fds_writer::slice_file("SOOT VISIBILITY", "s", "ft", [0, 2, 0, 3, 1, 1], &frames),
                );
                [0, 2, 0, 3, 1, 1]
            }),
            "units",
        ),
    ];
    for (name, make, want) in cases {
        let dir = Tmp::new(&format!("p2d-bad-{}", name.replace(' ', "-")));
        let b = make(&dir);
        let units = if name == "unknown units" { "ft" } else { "m" };
        let smv = smv(&dir, ms.clone(), |w| {
            w.slice_entry(true, 2, b, 1, "h.sf", "SOOT VISIBILITY", "s", units);
        });
        let err: InputError = match fds::open(&smv, &forced()) {
            Err(e) => e,
            Ok(case) => match case.sources[0].read(0) {
                Err(e) => e,
                Ok(_) => panic!("{name}: no error"),
            },
        };
        let msg = err.to_string();
        assert!(msg.contains(want), "{name}: {msg}");
        assert!(msg.contains("h.sf") || msg.contains("case.smv"), "{name}: {msg}");
    }
    // Truncation at every length inside the frames: a partial frame is dropped, never a panic.
    let dir = Tmp::new("p2d-trunc");
    let b = good(&dir);
    let bytes = std::fs::read(dir.path("h.sf")).unwrap();
    let smv = smv(&dir, ms.clone(), |w| entry(w, &p, b));
    for cut in (0..bytes.len()).step_by(7) {
        dir.write("h.sf", &bytes[..cut]);
        if let Ok(case) = fds::open(&smv, &forced()) {
            let s = &case.sources[0];
            for f in 0..s.info().times.len() {
                s.read(f).unwrap();
            }
        }
    }
}

/// `inspect` says for every file what it can serve and why not, in the scene file's words.
#[test]
fn inspect_says_what_each_file_serves() {
    let real = |c: &str| sightline_testkit::shared_data(&format!("fds_real/{c}"));
    let Some(demo) = real("fds_toolbox_demohaus2") else {
        return;
    };
    let ins = fds::inspect(&demo.join("DemoHaus2.smv"), &fds::InspectOptions::default()).unwrap();
    let text = ins.to_string();
    println!("{text}");
    let by_file = |f: &str| ins.files.iter().find(|x| x.file == f).unwrap().serves.clone();
    let vis = by_file("DemoHaus2_0001_21.sf");
    assert!(
        vis.starts_with("maps, targets and beams inside its layer z = 10.2–10.5 m (source = \"slice2d\")"),
        "{vis}"
    );
    assert!(vis.contains("no camera views"), "{vis}");
    let od = by_file("DemoHaus2_0004_39.sf");
    assert!(od.contains("source = \"slice2d\"") && od.contains("z = 12.6"), "{od}");
    assert!(by_file("DemoHaus2_0002_12.sf").contains("TEMPERATURE is not a smoke quantity"));
    let smoke3d = ins
        .files
        .iter()
        .find(|x| x.keyword == "SMOKF3D" && x.quantity.contains("SOOT"))
        .unwrap();
    assert!(
        smoke3d
            .serves
            .starts_with("nothing now: the file is missing; with it: camera views"),
        "{}",
        smoke3d.serves
    );
    assert!(ins
        .files
        .iter()
        .any(|x| x.serves.starts_with("nothing: a vertical plane")));
    assert!(!text.contains("FdsSlice"));
    let Some(py) = real("pyfdstools_stretched_mesh") else {
        return;
    };
    let smv = std::fs::read_dir(&py)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|e| e == "smv"))
        .unwrap();
    let ins = fds::inspect(&smv, &fds::InspectOptions::default()).unwrap();
    assert!(ins.smoke_sources.is_empty());
    let note = ins
        .messages
        .iter()
        .find(|m| m.contains("no smoke quantity"))
        .expect("a note");
    assert!(
        note.contains("&SLCF XB=") && note.contains("QUANTITY='SOOT DENSITY'") && note.contains("PBZ="),
        "{note}"
    );
    assert!(
        ins.files.iter().all(|x| x.serves.starts_with("nothing")),
        "temperature only"
    );
}
