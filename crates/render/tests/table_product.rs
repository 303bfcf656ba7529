//! The table product's fast path (rays stepped four at a time, distances walked only where τ
//! reaches the limit) against its one-ray-at-a-time reference, on random tables: τ and the
//! distance at which τ reaches C must be equal bit for bit, for any row lengths, zero and
//! negative α, and limits at, below and above every τ.
use proptest::prelude::*;
use sightline_render::table::RayTable;

/// A cell table with these rows, through its on-disk layout (the only public way to make one
/// from raw rows).
fn table(samples: usize, rows: &[Vec<(u32, f32)>]) -> RayTable {
    let entries: usize = rows.iter().map(Vec::len).sum();
    let mut bytes = vec![0u8];
    for n in [samples, rows.len(), entries] {
        bytes.extend_from_slice(&(n as u64).to_le_bytes());
    }
    let mut offset = 0u64;
    bytes.extend_from_slice(&offset.to_le_bytes());
    for r in rows {
        offset += r.len() as u64;
        bytes.extend_from_slice(&offset.to_le_bytes());
    }
    rows.iter()
        .flatten()
        .for_each(|(id, _)| bytes.extend_from_slice(&id.to_le_bytes()));
    rows.iter()
        .flatten()
        .for_each(|(_, w)| bytes.extend_from_slice(&w.to_le_bytes()));
    RayTable::read_from(&mut bytes.as_slice(), bytes.len() as u64).expect("a valid table")
}

/// Rows of (sample id, weight m).
type Rows = Vec<Vec<(u32, f32)>>;

/// A sample count, rows over it, and α per sample (1/m).
fn case() -> impl Strategy<Value = (usize, Rows, Vec<f32>)> {
    (1usize..50).prop_flat_map(|samples| {
        let row = prop::collection::vec((0..samples as u32, 0.0f32..2.0), 0..40);
        (
            Just(samples),
            prop::collection::vec(row, 0..23),
            prop::collection::vec(
                prop_oneof![3 => 0.0f32..1.5, 1 => Just(0.0f32), 1 => -0.5f32..0.0],
                samples,
            ),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    #[test]
    fn fast_product_equals_reference((samples, rows, alpha) in case(), limit in prop_oneof![Just(-1.0f64), Just(0.0), 0.01f64..20.0, Just(1e30)]) {
        let t = table(samples, &rows);
        prop_assert_eq!(t.optical_depth(&alpha).unwrap(), t.optical_depth_reference(&alpha).unwrap());
        let non_negative: Vec<f32> = alpha.iter().map(|a| a.max(0.0)).collect();
        for a in [&alpha, &non_negative] {
            let fast = t.optical_depth_and_distance(a, limit).unwrap();
            let slow = t.optical_depth_and_distance_reference(a, limit).unwrap();
            prop_assert_eq!(fast, slow);
        }
    }
}

#[test]
fn reach_is_where_tau_crosses_the_limit() {
    // One ray: 1 m at α = 1, then 2 m at α = 0.5 (τ = 1 + 1 = 2). τ = 1.5 is reached 1 m into
    // the second segment; τ = 3 never.
    let t = table(2, &[vec![(0, 1.0), (1, 2.0)]]);
    let (tau, reach) = t.optical_depth_and_distance(&[1.0, 0.5], 1.5).unwrap();
    assert_eq!(tau, vec![2.0]);
    assert_eq!(reach, vec![Some(2.0)]);
    assert_eq!(t.optical_depth_and_distance(&[1.0, 0.5], 3.0).unwrap().1, vec![None]);
}
