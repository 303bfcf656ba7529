//! FDS reader tests on synthetic cases written by the fixture writer, against analytic values.
mod fds_support;
use fds_support::*;
use sightline_field::{Domain, Location, MultiMesh, SmokeFrame, SmokeQuantity, SurfaceClass, GAS};
use sightline_input::fds::{self, FdsOptions};
use sightline_input::{Case, InputError, Limits, SourceKind};
use sightline_testkit::fds_writer::{self, ObstSpec, VentSpec};

fn multimesh(case: &Case) -> &MultiMesh {
    match &case.domain {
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

/// Cell-centred 3-D extinction slices over two meshes of different resolution (one stretched):
/// every global cell holds the analytic value at its centre; the layer FDS writes below the
/// region (filled with −7 here) appears nowhere.
#[test]
fn cell_centred_3d_slice_lands_on_global_cells() {
    let dir = Tmp::new("cc3d");
    let meshes = two_meshes();
    for (m, mesh) in meshes.iter().enumerate() {
        write_slice(
            &dir,
            &format!("case_{}_1.sf", m + 1),
            mesh,
            full(mesh),
            true,
            "SOOT EXTINCTION COEFFICIENT",
            "1/m",
        );
    }
    let smv = smv(&dir, meshes.clone(), |w| {
        for (m, mesh) in meshes.iter().enumerate() {
            w.slice_entry(
                true,
                m + 1,
                full(mesh),
                1,
                &format!("case_{}_1.sf", m + 1),
                "SOOT EXTINCTION COEFFICIENT",
                "ext_coef_C",
                "1/m",
            );
        }
    });
    let case = fds::open(&smv, &FdsOptions::default()).unwrap();
    let mm = multimesh(&case);
    assert_eq!(case.sources.len(), 1);
    let src = &case.sources[0];
    assert_eq!(src.info().quantity, SmokeQuantity::Extinction);
    assert_eq!(src.info().location, Location::Cell);
    assert_eq!(src.info().kind, SourceKind::FdsSlice3d);
    assert_eq!(src.info().times, TIMES.to_vec());
    for (f, &t) in TIMES.iter().enumerate() {
        let v = values(src.read(f).unwrap());
        assert_eq!(v.len(), mm.cell_count());
        assert!(!v.contains(&-7.0));
        for (m, g) in mm.meshes().iter().enumerate() {
            let [nx, ny, nz] = g.cells();
            for k in 0..nz {
                for j in 0..ny {
                    for i in 0..nx {
                        let c = |a: usize, i: usize| 0.5 * (g.nodes(a)[i] + g.nodes(a)[i + 1]);
                        let want = field([c(0, i), c(1, j), c(2, k)], t);
                        let got = v[mm.cell_offset(m) as usize + g.cell_index(i, j, k)];
                        assert_close(got, want, 1e-6, "cell value");
                    }
                }
            }
        }
    }
}

/// A node-centred 3-D soot-density slice covering part of mesh A and all of mesh B, in mg/m³:
/// covered nodes hold the analytic value × 1e-6 (kg/m³), uncovered nodes 0.
#[test]
fn node_centred_partial_slice_and_units() {
    let dir = Tmp::new("nc3d");
    let meshes = two_meshes();
    let part = [1, 3, 0, 2, 1, 2];
    write_slice(&dir, "a.sf", &meshes[0], part, false, "SOOT DENSITY", "mg/m3");
    write_slice(
        &dir,
        "b.sf",
        &meshes[1],
        full(&meshes[1]),
        false,
        "SOOT DENSITY",
        "mg/m3",
    );
    let smv = smv(&dir, meshes.clone(), |w| {
        w.slice_entry(false, 1, part, 1, "a.sf", "SOOT DENSITY", "rho_C", "mg/m3");
        w.slice_entry(false, 2, full(&meshes[1]), 1, "b.sf", "SOOT DENSITY", "rho_C", "mg/m3");
    });
    let case = fds::open(&smv, &FdsOptions::default()).unwrap();
    let mm = multimesh(&case);
    let src = &case.sources[0];
    assert_eq!(src.info().quantity, SmokeQuantity::SootDensity);
    assert_eq!(src.info().location, Location::Node);
    let v = values(src.read(1).unwrap());
    assert_eq!(v.len(), mm.node_count());
    for (m, g) in mm.meshes().iter().enumerate() {
        let [nx, ny, nz] = g.cells();
        for k in 0..=nz {
            for j in 0..=ny {
                for i in 0..=nx {
                    let inside = m == 1 || ((1..=3).contains(&i) && j <= 2 && (1..=2).contains(&k));
                    let want = if inside {
                        field([g.nodes(0)[i], g.nodes(1)[j], g.nodes(2)[k]], TIMES[1]) * 1e-6
                    } else {
                        0.0
                    };
                    let got = v[mm.node_offset(m) as usize + g.node_index(i, j, k)];
                    assert_close(got, want, 1e-6, "node value");
                }
            }
        }
    }
}

/// Sources are ranked: extinction slice, soot-density slice, SMOKE3D; `prefer` forces one.
#[test]
fn sources_are_ranked_and_prefer_forces() {
    let dir = Tmp::new("rank");
    let meshes = two_meshes();
    for (m, mesh) in meshes.iter().enumerate() {
        write_slice(
            &dir,
            &format!("s_{m}.sf"),
            mesh,
            full(mesh),
            false,
            "SOOT DENSITY",
            "kg/m3",
        );
        write_slice(
            &dir,
            &format!("e_{m}.sf"),
            mesh,
            full(mesh),
            true,
            "SOOT EXTINCTION COEFFICIENT",
            "1/m",
        );
        write_s3d(&dir, &format!("s_{m}.s3d"), mesh, 2, |i, _, _, _| i as u8);
    }
    let smv = smv(&dir, meshes.clone(), |w| {
        for (m, mesh) in meshes.iter().enumerate() {
            w.smoke3d_entry(m + 1, Some(8700.0), &format!("s_{m}.s3d"), "SOOT DENSITY", "kg/m3");
            w.slice_entry(
                false,
                m + 1,
                full(mesh),
                1,
                &format!("s_{m}.sf"),
                "SOOT DENSITY",
                "rho",
                "kg/m3",
            );
            w.slice_entry(
                true,
                m + 1,
                full(mesh),
                2,
                &format!("e_{m}.sf"),
                "soot extinction coefficient",
                "ext",
                "1/m",
            );
        }
    });
    let case = fds::open(&smv, &FdsOptions::default()).unwrap();
    let kinds: Vec<(SourceKind, SmokeQuantity)> = case
        .sources
        .iter()
        .map(|s| (s.info().kind, s.info().quantity))
        .collect();
    assert_eq!(
        kinds,
        vec![
            (SourceKind::FdsSlice3d, SmokeQuantity::Extinction),
            (SourceKind::FdsSlice3d, SmokeQuantity::SootDensity),
            (SourceKind::FdsSmoke3d, SmokeQuantity::Extinction),
        ]
    );
    let ins = fds::inspect(&smv, &fds::InspectOptions::default()).unwrap();
    assert_eq!(ins.smoke_sources.len(), 3, "{:?}", ins.smoke_sources);
    assert!(ins.smoke_sources[0].starts_with("3-D slice SOOT EXTINCTION COEFFICIENT, cell"));
    assert!(ins.smoke_sources[1].starts_with("3-D slice SOOT DENSITY, node"));
    assert!(ins.smoke_sources[2].starts_with("SMOKE3D SOOT DENSITY"));
    let opts = FdsOptions {
        prefer: Some(SourceKind::FdsSmoke3d),
        ..FdsOptions::default()
    };
    let case = fds::open(&smv, &opts).unwrap();
    assert_eq!(case.sources.len(), 1);
    assert_eq!(case.sources[0].info().kind, SourceKind::FdsSmoke3d);
    let opts = FdsOptions {
        prefer: Some(SourceKind::FdsPlot3d),
        ..FdsOptions::default()
    };
    assert!(matches!(fds::open(&smv, &opts), Err(InputError::Request { .. })));
}

/// DENSITY + SOOT MASS FRACTION 3-D slices pair into one density × mass-fraction source.
#[test]
fn density_and_mass_fraction_pair() {
    let dir = Tmp::new("dmf");
    let meshes = two_meshes();
    let smv = smv(&dir, meshes.clone(), |w| {
        for (m, mesh) in meshes.iter().enumerate() {
            w.slice_entry(
                true,
                m + 1,
                full(mesh),
                1,
                &format!("d_{m}.sf"),
                "DENSITY",
                "rho",
                "kg/m3",
            );
            w.slice_entry(
                true,
                m + 1,
                full(mesh),
                2,
                &format!("y_{m}.sf"),
                "SOOT MASS FRACTION",
                "Y_C",
                "kg/kg",
            );
        }
    });
    for (m, mesh) in meshes.iter().enumerate() {
        write_slice(&dir, &format!("d_{m}.sf"), mesh, full(mesh), true, "DENSITY", "kg/m3");
        write_slice(
            &dir,
            &format!("y_{m}.sf"),
            mesh,
            full(mesh),
            true,
            "SOOT MASS FRACTION",
            "kg/kg",
        );
    }
    let case = fds::open(&smv, &FdsOptions::default()).unwrap();
    assert_eq!(case.sources.len(), 1);
    assert_eq!(case.sources[0].info().quantity, SmokeQuantity::DensityAndMassFraction);
    match case.sources[0].read(0).unwrap() {
        SmokeFrame::DensityAndMassFraction { density, mass_fraction } => {
            assert_eq!(density.len(), multimesh(&case).cell_count());
            assert_eq!(density, mass_fraction);
            assert!(density.iter().all(|&x| x >= 1.0));
        }
        other => panic!("{other:?}"),
    }
}

/// A slice file the .smv names but that is missing: Missing naming it and the .smv line; with
/// missing_mesh_as_clear the mesh reads as zeros and a warning names the file.
#[test]
fn missing_slice_file() {
    let dir = Tmp::new("missing");
    let meshes = two_meshes();
    write_slice(
        &dir,
        "e_0.sf",
        &meshes[0],
        full(&meshes[0]),
        true,
        "SOOT EXTINCTION COEFFICIENT",
        "1/m",
    );
    let smv = smv(&dir, meshes.clone(), |w| {
        for (m, mesh) in meshes.iter().enumerate() {
            w.slice_entry(
                true,
                m + 1,
                full(mesh),
                1,
                &format!("e_{m}.sf"),
                "SOOT EXTINCTION COEFFICIENT",
                "ext",
                "1/m",
            );
        }
    });
    let text = std::fs::read_to_string(&smv).unwrap();
    let line = text.lines().position(|l| l.starts_with("SLCC     2")).unwrap() + 1;
    match fds::open(&smv, &FdsOptions::default()) {
        Err(e @ InputError::Missing { .. }) => {
            let InputError::Missing { ref path, place, .. } = e else {
                unreachable!()
            };
            assert!(path.ends_with("e_1.sf"));
            assert_eq!(place, sightline_input::Place::Line(line));
            let msg = e.to_string();
            assert!(msg.contains("e_1.sf") && msg.contains("case.smv"), "{msg}");
        }
        other => panic!("{other:?}"),
    }
    let opts = FdsOptions {
        missing_mesh_as_clear: true,
        ..FdsOptions::default()
    };
    let case = fds::open(&smv, &opts).unwrap();
    assert!(case
        .warnings
        .iter()
        .any(|w| w.contains("e_1.sf") && w.contains("smoke-free")));
    let mm = multimesh(&case);
    let v = values(case.sources[0].read(0).unwrap());
    let b = mm.cell_offset(1) as usize;
    assert!(v[b..].iter().all(|&x| x == 0.0));
    assert!(v[..b].iter().all(|&x| x > 0.0));
}

/// A partly written last frame is ignored (floor division), with a warning.
#[test]
fn partial_last_frame_is_ignored() {
    let dir = Tmp::new("partial");
    let meshes = vec![two_meshes().remove(1)];
    let p = write_slice(
        &dir,
        "e.sf",
        &meshes[0],
        full(&meshes[0]),
        true,
        "SOOT EXTINCTION COEFFICIENT",
        "1/m",
    );
    let mut bytes = std::fs::read(&p).unwrap();
    bytes.truncate(bytes.len() - 10);
    std::fs::write(&p, bytes).unwrap();
    let smv = smv(&dir, meshes.clone(), |w| {
        w.slice_entry(
            true,
            1,
            full(&meshes[0]),
            1,
            "e.sf",
            "SOOT EXTINCTION COEFFICIENT",
            "ext",
            "1/m",
        );
    });
    let case = fds::open(&smv, &FdsOptions::default()).unwrap();
    assert_eq!(case.sources[0].info().times, vec![0.0, 2.5]);
    assert!(case.warnings.iter().any(|w| w.contains("partly written")));
}

/// Obstructions: index boxes block exactly their cells in each mesh (an obstruction spanning
/// the interface is listed in both meshes); thin obstructions block one layer; each is a
/// Surface of class Obstruction with its SURF colour; OPEN vents on the outer boundary become
/// openings, an OPEN vent on the shared interface does not.
#[test]
fn obstructions_and_openings() {
    let dir = Tmp::new("geom");
    let mut meshes = two_meshes();
    meshes[0].obsts.push(ObstSpec {
        ijk: [3, 4, 0, 1, 0, 2],
        surface: 0,
        id: Some("Wall".into()),
    });
    meshes[1].obsts.push(ObstSpec {
        ijk: [0, 1, 0, 1, 0, 2],
        surface: 0,
        id: Some("Wall".into()),
    });
    meshes[1].obsts.push(ObstSpec {
        ijk: [1, 2, 3, 3, 0, 2],
        surface: 0,
        id: None,
    });
    // OPEN (surface 1) vents: x = 2 outer face of mesh B; x = 1 interface face of mesh A.
    meshes[1].vents.push(VentSpec {
        ijk: [2, 2, 0, 3, 0, 2],
        surface: 1,
    });
    meshes[0].vents.push(VentSpec {
        ijk: [4, 4, 0, 2, 0, 2],
        surface: 1,
    });
    let smv = smv(&dir, meshes, |_| {});
    let case = fds::open(&smv, &FdsOptions::default()).unwrap();
    assert!(case.sources.is_empty());
    assert!(case.warnings.iter().any(|w| w.contains("no smoke source")));
    let mm = multimesh(&case);
    let a = &mm.meshes()[0];
    let solid_a: Vec<usize> = (0..a.cell_count()).filter(|&c| a.blockers()[c] != GAS).collect();
    let want_a: Vec<usize> = (0..2).map(|k| a.cell_index(3, 0, k)).collect();
    assert_eq!(solid_a, want_a);
    let b = &mm.meshes()[1];
    let solid_b = (0..b.cell_count()).filter(|&c| b.blockers()[c] != GAS).count();
    assert_eq!(
        solid_b,
        2 + 2,
        "2 cells of the wall + 2 of the thin plate (j = 3 → layer 2)"
    );
    assert_ne!(b.blockers()[b.cell_index(1, 2, 0)], GAS);
    let s = &mm.surfaces()[a.blockers()[want_a[0]] as usize];
    assert_eq!(s.class, SurfaceClass::Obstruction);
    assert_eq!(s.name, "Wall");
    assert_eq!(s.colour, Some([1.0, 0.8, 0.4]));
    assert_eq!(mm.openings().len(), 1);
    let o = &mm.openings()[0];
    assert_eq!((o.min[0], o.max[0]), (2.0, 2.0));
    assert_eq!(mm.surfaces()[o.surface as usize].class, SurfaceClass::Opening);
}

/// `.smv` forms: GRID with 9 integers, FDSVERSION spellings, every slice tail layout, `%ID`,
/// OBST `! ID`, HIDE_OBST/SHOW_OBST events, repeated mesh IDs, CRLF line ends.
#[test]
fn smv_forms() {
    let mut w = fds_writer::SmvWriter::new("forms");
    w.version = "FDS-6.9.1-0-g889da6a-release".into();
    w.meshes = vec![
        fds_writer::MeshSpec::uniform("M", [0.0; 3], [1.0; 3], [2, 2, 2]),
        fds_writer::MeshSpec::uniform("M", [1.0, 0.0, 0.0], [2.0, 1.0, 1.0], [2, 2, 2]),
    ];
    w.raw("SLCF     1 # STRUCTURED &     0     2     0     2     0     2\n a.sf\n SOOT DENSITY\n rho\n kg/m3\n");
    w.raw(
        "SLCF     2 # STRUCTURED &     0     2     0     2     0     2 !      4\n b.sf\n SOOT DENSITY\n rho\n kg/m3\n",
    );
    w.raw("SLCC     1 # STRUCTURED %vol &     0     2     0     2     0     2 !      5      1      0\n c.sf\n X\n x\n -\n");
    w.raw("SLCF     2 # STRUCTURED\n d.sf\n Y\n y\n -\n");
    w.raw("HIDE_OBST     2\n     1      12.50\nSHOW_OBST     2\n     1      20.00\n");
    w.raw("PL3D       10.06     1\n q.q\n");
    for _ in 0..5 {
        w.raw(" TEMPERATURE\n temp\n C\n");
    }
    let text = w.text().replace(
        "    2    2    2    0\n",
        "    2    2    2     0     0     1     0     0     0\n",
    );
    let text = text.replace('\n', "\r\n");
    let smv = fds::parse_smv(std::path::Path::new("/x/forms.smv"), &text, &Limits::default()).unwrap();
    assert_eq!(smv.version_numbers, Some((6, 9, 1)));
    assert_eq!(smv.meshes.len(), 2);
    assert_eq!(smv.meshes[1].id, "M");
    assert_eq!(smv.meshes[0].cells, [2, 2, 2]);
    let s = &smv.slices;
    assert_eq!((s[0].slcf_index, s[0].cc_flag), (None, None));
    assert_eq!((s[1].slcf_index, s[1].cc_flag), (Some(4), None));
    assert_eq!(
        (s[2].slcf_index, s[2].cc_flag, s[2].id.as_deref()),
        (Some(5), Some(1), Some("vol"))
    );
    assert_eq!(s[3].bounds, None);
    assert_eq!(s[0].is_3d(), Some(true));
    assert_eq!(smv.obst_events.len(), 2);
    assert_eq!(smv.obst_events[0].keyword, "HIDE_OBST");
    assert_eq!(
        (
            smv.obst_events[1].mesh,
            smv.obst_events[1].number,
            smv.obst_events[1].time
        ),
        (2, 1, 20.0)
    );
    assert_eq!(smv.plot3d[0].time, 10.06);
    for (v, want) in [
        ("FDS6.7.9-0-gec52dee-HEAD", (6, 7, 9)),
        ("FDS-6.9.1-0-g889da6a-release", (6, 9, 1)),
        ("FDS6.7.0-0-g5ccea76-master", (6, 7, 0)),
        ("6.10.1", (6, 10, 1)),
    ] {
        assert_eq!(fds::parse_version(v), Some(want), "{v}");
    }
}

/// SMOKE3D: opacity bytes written from a known K field invert to K within half a byte step;
/// both empty-frame layouts read as zero frames; the quantisation report counts saturated and
/// lowest-step bytes.
#[test]
fn smoke3d_inversion_and_empty_frames() {
    let dir = Tmp::new("s3d");
    let meshes = two_meshes();
    let km = 8700.0;
    // K(x) = 0.2 + 2 x (1/m) → ρ = K/K_m.
    let kfun = |x: f64| 0.2 + 2.0 * x;
    for (m, mesh) in meshes.iter().enumerate() {
        let c = cells(mesh);
        let dx = mesh.nodes[0][1] - mesh.nodes[0][0];
        let mut frames = Vec::new();
        for f in 0..3 {
            let mut b = Vec::new();
            for k in 0..=c[2] {
                for _j in 0..=c[1] {
                    for i in 0..=c[0] {
                        let x = mesh.nodes[0][i];
                        let rho = if f == 2 && k == 0 { 1.0 } else { kfun(x) / km };
                        b.push(fds_writer::soot_byte(rho, km, dx));
                    }
                }
            }
            frames.push((f as f32, b, f == 1));
        }
        let empty = if m == 0 {
            fds_writer::EmptyFrame::Omit
        } else {
            fds_writer::EmptyFrame::EmptyRecord
        };
        let (bytes, sz) = fds_writer::smoke3d_file(c, &frames, empty);
        dir.write(&format!("s_{m}.s3d"), bytes);
        dir.write(&format!("s_{m}.s3d.sz"), fds_writer::sz_file(&sz));
    }
    let smv = smv(&dir, meshes.clone(), |w| {
        for m in 0..2 {
            w.smoke3d_entry(m + 1, None, &format!("s_{m}.s3d"), "SOOT DENSITY", "kg/m3");
        }
    });
    let case = fds::open(&smv, &FdsOptions::default()).unwrap();
    assert!(case.warnings.iter().any(|w| w.contains("quantised")));
    let mm = multimesh(&case);
    let src = &case.sources[0];
    assert_eq!(src.info().times, vec![0.0, 1.0, 2.0]);
    let v = values(src.read(0).unwrap());
    for (m, g) in mm.meshes().iter().enumerate() {
        let dx = g.nodes(0)[1] - g.nodes(0)[0];
        let [nx, ny, nz] = g.cells();
        for k in 0..=nz {
            for j in 0..=ny {
                for i in 0..=nx {
                    let want = kfun(g.nodes(0)[i]);
                    let got = v[mm.node_offset(m) as usize + g.node_index(i, j, k)] as f64;
                    // Half a byte step in K: dK = 0.5/254 / (1 − b/254) / dx.
                    let b = fds_writer::soot_byte(want / km, km, dx) as f64;
                    let tol = 0.5 / 254.0 / (1.0 - b / 254.0) / dx;
                    assert!(
                        (got - want).abs() <= tol * 1.01,
                        "mesh {m} node {i},{j},{k}: {got} vs {want} (tol {tol})"
                    );
                }
            }
        }
    }
    assert!(values(src.read(1).unwrap()).iter().all(|&x| x == 0.0));
    // Frame 2: the k = 0 layer saturates (ρ = 1 kg/m³).
    let file = fds::Smoke3dFile::open(&dir.path("s_0.s3d"), None, &Limits::default()).unwrap();
    assert_eq!(file.frames.len(), 3);
    assert_eq!(file.frames[1].n_out, 0);
    let bytes = file.frame_bytes(2).unwrap();
    let sat = bytes.iter().filter(|&&b| b == 254).count();
    assert_eq!(sat, (cells(&meshes[0])[0] + 1) * (cells(&meshes[0])[1] + 1));
}

/// The quantisation report of the SMOKE3D reader.
#[test]
fn smoke3d_quantisation_report() {
    let dir = Tmp::new("quant");
    let meshes = two_meshes();
    for (m, mesh) in meshes.iter().enumerate() {
        write_s3d(&dir, &format!("s_{m}.s3d"), mesh, 2, |i, _, _, f| {
            if f == 1 && i == 0 {
                254
            } else {
                (i % 2) as u8
            }
        });
    }
    let smv_path = smv(&dir, meshes.clone(), |w| {
        for m in 0..2 {
            w.smoke3d_entry(m + 1, Some(8700.0), &format!("s_{m}.s3d"), "SOOT DENSITY", "kg/m3");
        }
    });
    let smv = fds::parse_smv_file(&smv_path, &Limits::default()).unwrap();
    let mut warnings = Vec::new();
    let (mm, _) = fds::build_domain(&smv, &Limits::default(), &mut warnings).unwrap();
    let r = fds::open_smoke3d(&smv, &mm, &FdsOptions::default(), &mut warnings)
        .unwrap()
        .unwrap();
    let q = r.quantisation(1).unwrap();
    let nodes: usize = meshes
        .iter()
        .map(|m| cells(m).iter().map(|c| c + 1).product::<usize>())
        .sum();
    assert_eq!(q.nodes, nodes);
    let sat: usize = meshes.iter().map(|m| (cells(m)[1] + 1) * (cells(m)[2] + 1)).sum();
    assert_eq!(q.saturated, sat);
    assert!(q.lowest_step > 0 && q.zero > 0);
    assert_eq!(r.mass_extinction(), 8700.0);
    // K of one step on mesh A (dx = 0.1 m): −ln(1 − 1/254)/0.1.
    assert!((q.k_step - (-(1.0f64 - 1.0 / 254.0).ln() / 0.1)).abs() < 1e-9);
}

/// `.s3dd` density bytes (linear, × frame maximum from the .sz 6th column) rank above `.s3d`.
#[test]
fn smoke3d_density_file() {
    let dir = Tmp::new("s3dd");
    let meshes = vec![two_meshes().remove(1)];
    let c = cells(&meshes[0]);
    let n = (c[0] + 1) * (c[1] + 1) * (c[2] + 1);
    let frames: Vec<(f32, Vec<u8>, bool)> = (0..2)
        .map(|f| (f as f32, (0..n).map(|i| (i % 255) as u8).collect(), false))
        .collect();
    let (bytes, sz) = fds_writer::smoke3d_file(c, &frames, fds_writer::EmptyFrame::EmptyRecord);
    dir.write("d.s3d", &bytes);
    dir.write("d.s3dd", &bytes);
    let mut szt = String::from("0\n");
    for (k, (t, a, b, m)) in sz.iter().enumerate() {
        szt.push_str(&format!("{t} {a} {b} {m} {b} {}\n", 0.002 * (k + 1) as f64));
    }
    dir.write("d.s3d.sz", szt);
    let smv = smv(&dir, meshes, |w| {
        w.smoke3d_entry(1, Some(8700.0), "d.s3d", "SOOT DENSITY", "kg/m3")
    });
    let case = fds::open(&smv, &FdsOptions::default()).unwrap();
    assert_eq!(case.sources[0].info().kind, SourceKind::FdsSmoke3dDensity);
    assert_eq!(case.sources[0].info().quantity, SmokeQuantity::SootDensity);
    assert_eq!(case.sources[1].info().kind, SourceKind::FdsSmoke3d);
    let v = values(case.sources[0].read(1).unwrap());
    for (i, &x) in v.iter().enumerate() {
        let b = (i % 255).min(254) as f64;
        assert_close(x, (b / 254.0 * 0.004) as f32, 1e-6, "density");
    }
}

/// Plot3D with a SOOT DENSITY quantity is a (lowest-ranked) node source, one frame per time.
#[test]
fn plot3d_source() {
    let dir = Tmp::new("q");
    let meshes = vec![two_meshes().remove(1)];
    let c = cells(&meshes[0]);
    let nodes = [c[0] + 1, c[1] + 1, c[2] + 1];
    let n = nodes.iter().product::<usize>();
    let q: [Vec<f32>; 5] = std::array::from_fn(|k| (0..n).map(|i| (k * 1000 + i) as f32).collect());
    dir.write("a.q", fds_writer::plot3d_file(nodes, &q));
    let smv = smv(&dir, meshes, |w| {
        w.plot3d_entry(
            10.06,
            1,
            "a.q",
            &[
                ("TEMPERATURE", "C"),
                ("SOOT DENSITY", "mg/m3"),
                ("U-VELOCITY", "m/s"),
                ("V-VELOCITY", "m/s"),
                ("W-VELOCITY", "m/s"),
            ],
        );
    });
    let case = fds::open(&smv, &FdsOptions::default()).unwrap();
    assert_eq!(case.sources.len(), 1);
    let s = &case.sources[0];
    assert_eq!(s.info().kind, SourceKind::FdsPlot3d);
    assert_eq!(s.info().times, vec![10.06]);
    let v = values(s.read(0).unwrap());
    for (i, &x) in v.iter().enumerate() {
        assert_close(x, (1000 + i) as f32 * 1e-6, 1e-6, "plot3d");
    }
    let ins = fds::inspect(&smv, &fds::InspectOptions::default()).unwrap();
    assert!(ins.files[0].status.starts_with("ok"), "{}", ins.files[0].status);
    assert!(ins.to_string().contains("PL3D"));
}

/// Inspection of a synthetic case: version, meshes (stretched flag), entries, ranges, JSON.
#[test]
fn inspect_synthetic() {
    let dir = Tmp::new("insp");
    let meshes = two_meshes();
    for (m, mesh) in meshes.iter().enumerate() {
        write_slice(
            &dir,
            &format!("e_{m}.sf"),
            mesh,
            full(mesh),
            false,
            "SOOT EXTINCTION COEFFICIENT",
            "1/m",
        );
    }
    let smv = smv(&dir, meshes.clone(), |w| {
        for (m, mesh) in meshes.iter().enumerate() {
            w.slice_entry(
                false,
                m + 1,
                full(mesh),
                1,
                &format!("e_{m}.sf"),
                "SOOT EXTINCTION COEFFICIENT",
                "ext",
                "1/m",
            );
        }
        w.smoke3d_entry(1, Some(8700.0), "gone.s3d", "SOOT DENSITY", "kg/m3");
    });
    let ins = fds::inspect(&smv, &fds::InspectOptions::default()).unwrap();
    assert_eq!(ins.format, "FDS 6.7.9");
    assert!(ins.meshes[0].stretched && !ins.meshes[1].stretched);
    assert_eq!(ins.files.len(), 3);
    assert!(ins.files[0].is_3d);
    assert_eq!(ins.files[0].frames, 3);
    // Range: min at node (0,0,0), t = 0 → 1; max at mesh B's far corner at t = 5.
    let r = ins.quantities[0].clone();
    assert_eq!(r.min, 1.0);
    assert_close(r.max as f32, field([2.0, 1.0, 1.0], 5.0), 1e-6, "max");
    assert!(ins.files[2].status.starts_with("missing"));
    assert!(ins.messages.iter().any(|m| m.contains("gone.s3d")));
    let json: serde_json::Value = serde_json::from_str(&ins.to_json()).unwrap();
    assert_eq!(json["meshes"].as_array().unwrap().len(), 2);
    assert_eq!(json["files"][0]["times"].as_array().unwrap().len(), 3);
}

/// Byte order is detected from the first marker: a big-endian slice file reads the same values.
#[test]
fn big_endian_slice() {
    let dir = Tmp::new("be");
    let meshes = vec![two_meshes().remove(1)];
    let p = write_slice(
        &dir,
        "e.sf",
        &meshes[0],
        full(&meshes[0]),
        true,
        "SOOT EXTINCTION COEFFICIENT",
        "1/m",
    );
    let le = std::fs::read(&p).unwrap();
    // Swap every marker and every numeric payload word (records 1–3 are text).
    let mut be = Vec::new();
    let mut off = 0;
    let mut rec = 0;
    while off < le.len() {
        let n = u32::from_le_bytes(le[off..off + 4].try_into().unwrap()) as usize;
        be.extend_from_slice(&(n as u32).to_be_bytes());
        let payload = &le[off + 4..off + 4 + n];
        if rec < 3 {
            be.extend_from_slice(payload);
        } else {
            for w in payload.chunks(4) {
                be.extend(w.iter().rev());
            }
        }
        be.extend_from_slice(&(n as u32).to_be_bytes());
        off += n + 8;
        rec += 1;
    }
    let smv = smv(&dir, meshes.clone(), |w| {
        w.slice_entry(
            true,
            1,
            full(&meshes[0]),
            1,
            "e.sf",
            "SOOT EXTINCTION COEFFICIENT",
            "e",
            "1/m",
        );
    });
    let a = values(
        fds::open(&smv, &FdsOptions::default()).unwrap().sources[0]
            .read(2)
            .unwrap(),
    );
    std::fs::write(&p, be).unwrap();
    let case = fds::open(&smv, &FdsOptions::default()).unwrap();
    assert_eq!(case.sources[0].info().times, TIMES.to_vec());
    assert_eq!(values(case.sources[0].read(2).unwrap()), a);
}
