//! The table product on random tables against a plain sum written here: τ = Σ w·α per row,
//! and the distance at which τ first reaches C (τ linear within each segment), for any row
//! lengths, zero and negative α, and limits at, below and above every τ; and the product of
//! several frames in one pass over the table against each frame's own product, to the bit.
use proptest::prelude::*;
use sightline_render::table::RayTable;

/// A cell table with these rows.
fn table(samples: usize, rows: &[Vec<(u32, f32)>]) -> RayTable {
    RayTable::from_rows(samples, rows).expect("a valid table")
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

/// τ of a row and where it first reaches `limit`, entry by entry.
fn by_hand(row: &[(u32, f32)], alpha: &[f32], limit: f64) -> (f64, Option<f64>) {
    let (mut tau, mut dist, mut reach) = (0.0f64, 0.0f64, None);
    for &(id, w) in row {
        let (a, w) = (f64::from(alpha[id as usize]), f64::from(w));
        if reach.is_none() && a > 0.0 && tau + w * a >= limit {
            reach = Some(dist + (limit - tau) / a);
        }
        tau += w * a;
        dist += w;
    }
    (tau, reach)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn product_and_distances_equal_a_sum_by_hand((samples, rows, alpha) in case(), limit in prop_oneof![Just(-1.0f64), Just(0.0), 0.01f64..20.0, Just(1e30)]) {
        let t = table(samples, &rows);
        let (tau, reach) = t.optical_depth_and_distance(&alpha, limit).unwrap();
        prop_assert_eq!(&t.optical_depth(&alpha).unwrap(), &tau);
        for (r, row) in rows.iter().enumerate() {
            let (want_tau, want_reach) = by_hand(row, &alpha, limit);
            prop_assert!((tau[r] - want_tau).abs() <= 1e-12 * want_tau.abs().max(1.0), "row {}: {} vs {}", r, tau[r], want_tau);
            match (reach[r], want_reach) {
                (None, None) => {}
                (Some(a), Some(b)) => prop_assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "row {}: {} vs {}", r, a, b),
                other => prop_assert!(false, "row {}: {:?}", r, other),
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn frames_in_one_pass_equal_each_frame_alone(
        (samples, rows, first) in case(),
        more in prop::collection::vec(prop::collection::vec(prop_oneof![3 => 0.0f32..1.5, 1 => Just(0.0f32), 1 => -0.5f32..0.0], 50), 0..20),
        limit in prop_oneof![Just(-1.0f64), Just(0.0f64), 0.01f64..20.0],
    ) {
        let t = table(samples, &rows);
        // Up to 21 frames: batches of FRAME_BATCH, a partial one, or a single frame.
        let frames: Vec<Vec<f32>> = std::iter::once(first).chain(more.into_iter().map(|mut a| { a.truncate(samples); a })).collect();
        let views: Vec<&[f32]> = frames.iter().map(Vec::as_slice).collect();
        let together = t.optical_depth_and_distance_frames(&views, limit).unwrap();
        prop_assert_eq!(together.len(), frames.len());
        let interleaved = t.optical_depth_interleaved(&views).unwrap();
        let walked = t.optical_depth_and_distance_interleaved(&views, limit).unwrap();
        for (f, alpha) in frames.iter().enumerate() {
            let (tau, reach) = t.optical_depth_and_distance(alpha, limit).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(bits(&together[f].0), bits(&tau), "frame {}", f);
            prop_assert_eq!(bits(&interleaved[f]), bits(&tau), "frame {}", f);
            prop_assert_eq!(bits(&walked[f].0), bits(&tau), "frame {}", f);
            let reach_bits = |v: &[Option<f64>]| v.iter().map(|x| x.map(f64::to_bits)).collect::<Vec<_>>();
            prop_assert_eq!(reach_bits(&walked[f].1), reach_bits(&reach), "frame {}", f);
            prop_assert_eq!(&together[f].1, &reach, "frame {}", f);
        }
    }
}

#[test]
fn frames_of_the_wrong_size_are_refused() {
    let t = table(2, &[vec![(0, 1.0), (1, 2.0)]]);
    let (good, bad) = ([1.0f32, 0.5], [1.0f32]);
    assert!(t.optical_depth_frames(&[&good, &bad]).is_err());
    assert!(t.optical_depth_interleaved(&[&good, &bad]).is_err());
    assert_eq!(
        t.optical_depth_interleaved(&[&good, &good]).unwrap(),
        vec![vec![2.0], vec![2.0]]
    );
    assert_eq!(
        t.optical_depth_frames(&[&good, &good]).unwrap(),
        vec![vec![2.0], vec![2.0]]
    );
    assert!(t.optical_depth_frames(&[]).unwrap().is_empty());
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
