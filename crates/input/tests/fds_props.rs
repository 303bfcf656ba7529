//! Property tests: RLE round trip, and 3-D slices over random multi-mesh (stretched) layouts
//! landing on the right global cells and nodes.
mod fds_support;
use fds_support::*;
use proptest::prelude::*;
use sightline_field::Domain;
use sightline_input::fds::{self, decode_rle, FdsOptions};
use sightline_testkit::fds_writer::{self, MeshSpec};

proptest! {
    #[test]
    fn rle_round_trip(data in proptest::collection::vec(prop_oneof![0u8..=254, Just(0u8), Just(254u8)], 0..3000)) {
        let enc = fds_writer::rle_encode(&data);
        prop_assert!(enc.len() <= data.len());
        prop_assert_eq!(decode_rle(&enc, data.len()).unwrap(), data);
    }

    #[test]
    fn rle_decoder_never_panics(data in proptest::collection::vec(any::<u8>(), 0..500), n in 0usize..2000) {
        let _ = decode_rle(&data, n);
    }
}

/// Strictly increasing node list from positive widths.
fn axis(start: f64, widths: &[f64]) -> Vec<f64> {
    let mut v = vec![start];
    for w in widths {
        // Round to the 5 decimals the .smv keeps, so writer and reader agree exactly.
        let next = ((v.last().unwrap() + w) * 1e5).round() / 1e5;
        v.push(next);
    }
    v
}

fn widths(n: std::ops::Range<usize>) -> impl Strategy<Value = Vec<f64>> {
    proptest::collection::vec(0.05f64..0.6, n)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    /// Meshes stacked along x with their own (stretched) widths and resolutions; cell-centred and
    /// node-centred 3-D slices of an analytic field: every global sample holds the field at its
    /// own cell centre or node.
    #[test]
    fn random_multimesh_slices(
        xs in proptest::collection::vec(widths(1..5), 1..4),
        ys in widths(1..4),
        zs in widths(1..4),
        cell in any::<bool>(),
    ) {
        let dir = Tmp::new(&format!("prop-{}", std::thread::current().name().unwrap_or("t").len()));
        let mut meshes = Vec::new();
        let mut x0 = 0.0;
        for (m, w) in xs.iter().enumerate() {
            let x = axis(x0, w);
            x0 = *x.last().unwrap();
            meshes.push(MeshSpec {
                id: format!("m{m}"),
                nodes: [x, axis(0.0, &ys), axis(-1.0, &zs)],
                obsts: Vec::new(),
                vents: Vec::new(),
            });
        }
        for (m, mesh) in meshes.iter().enumerate() {
            write_slice(&dir, &format!("e{m}.sf"), mesh, full(mesh), cell, "SOOT EXTINCTION COEFFICIENT", "1/m");
        }
        let smv = smv(&dir, meshes.clone(), |w| {
            for (m, mesh) in meshes.iter().enumerate() {
                w.slice_entry(cell, m + 1, full(mesh), 1, &format!("e{m}.sf"), "SOOT EXTINCTION COEFFICIENT", "e", "1/m");
            }
        });
        let case = fds::open(&smv, &FdsOptions::default()).unwrap();
        let Domain::Rectilinear(mm) = &case.domain else { panic!() };
        let SmokeFrameValues(v) = SmokeFrameValues::from(case.sources[0].read(2).unwrap());
        for (m, g) in mm.meshes().iter().enumerate() {
            let [nx, ny, nz] = g.cells();
            if cell {
                prop_assert_eq!(v.len(), mm.cell_count());
                for k in 0..nz { for j in 0..ny { for i in 0..nx {
                    let c = |a: usize, i: usize| 0.5 * (g.nodes(a)[i] + g.nodes(a)[i + 1]);
                    let want = field([c(0, i), c(1, j), c(2, k)], TIMES[2]);
                    let got = v[mm.cell_offset(m) as usize + g.cell_index(i, j, k)];
                    prop_assert!((got - want).abs() <= 1e-5 * want.abs().max(1.0), "{} vs {}", got, want);
                }}}
            } else {
                prop_assert_eq!(v.len(), mm.node_count());
                for k in 0..=nz { for j in 0..=ny { for i in 0..=nx {
                    let want = field([g.nodes(0)[i], g.nodes(1)[j], g.nodes(2)[k]], TIMES[2]);
                    let got = v[mm.node_offset(m) as usize + g.node_index(i, j, k)];
                    prop_assert!((got - want).abs() <= 1e-5 * want.abs().max(1.0), "{} vs {}", got, want);
                }}}
            }
        }
    }
}

struct SmokeFrameValues(Vec<f32>);
impl From<sightline_field::SmokeFrame> for SmokeFrameValues {
    fn from(f: sightline_field::SmokeFrame) -> Self {
        match f {
            sightline_field::SmokeFrame::Extinction(v) => SmokeFrameValues(v),
            other => panic!("{other:?}"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]
    /// Random obstruction index boxes (not thin) on a stretched mesh: a cell is solid exactly when
    /// its centre lies inside one of the boxes' real-space extents (independent of indices).
    #[test]
    fn obstruction_cells_match_real_space_boxes(
        xw in widths(2..7), yw in widths(2..6), zw in widths(2..5),
        boxes in proptest::collection::vec((0usize..6, 1usize..6, 0usize..5, 1usize..5, 0usize..4, 1usize..4), 0..4),
    ) {
        let dir = Tmp::new("prop-obst");
        let mut mesh = MeshSpec { id: "m".into(), nodes: [axis(0.0, &xw), axis(0.0, &yw), axis(0.0, &zw)], obsts: Vec::new(), vents: Vec::new() };
        let c = cells(&mesh);
        let mut real = Vec::new();
        for (i1, di, j1, dj, k1, dk) in boxes {
            let (i1, j1, k1) = (i1.min(c[0] - 1), j1.min(c[1] - 1), k1.min(c[2] - 1));
            let (i2, j2, k2) = ((i1 + di).min(c[0]), (j1 + dj).min(c[1]), (k1 + dk).min(c[2]));
            mesh.obsts.push(fds_writer::ObstSpec { ijk: [i1 as i64, i2 as i64, j1 as i64, j2 as i64, k1 as i64, k2 as i64], surface: 0, id: None });
            real.push([mesh.nodes[0][i1], mesh.nodes[0][i2], mesh.nodes[1][j1], mesh.nodes[1][j2], mesh.nodes[2][k1], mesh.nodes[2][k2]]);
        }
        let smv = smv(&dir, vec![mesh], |_| {});
        let case = fds::open(&smv, &FdsOptions::default()).unwrap();
        let Domain::Rectilinear(mm) = &case.domain else { panic!() };
        let g = &mm.meshes()[0];
        for k in 0..c[2] { for j in 0..c[1] { for i in 0..c[0] {
            let p = [0.5 * (g.nodes(0)[i] + g.nodes(0)[i + 1]), 0.5 * (g.nodes(1)[j] + g.nodes(1)[j + 1]), 0.5 * (g.nodes(2)[k] + g.nodes(2)[k + 1])];
            let inside = real.iter().any(|b| (0..3).all(|a| p[a] > b[2 * a] && p[a] < b[2 * a + 1]));
            prop_assert_eq!(g.blockers()[g.cell_index(i, j, k)] != sightline_field::GAS, inside, "cell {},{},{}", i, j, k);
        }}}
    }
}
