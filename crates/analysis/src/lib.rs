//! # sightline-analysis — numbers from visibility images
//!
//! Statistics of opacity images and of their time series: the paper's image standard deviation
//! λ (section "Quantification of Visibility"), the mean opacity, the obscured fraction, the
//! points A (global maximum of λ) and B (the minimum that follows it). (Distances along lines of
//! sight need the ray table's ordered rows: `RayTable::distance_to_optical_depth` in
//! `sightline-render`.)
//!
//! Units: opacities are dimensionless in 0..1; times in s; distances in m.
//!
//! ```
//! use sightline_analysis::ImageStats;
//! let s = ImageStats::of(&[0.0, 0.5, 1.0], 0.5);
//! assert_eq!(s.mean, 0.5);
//! assert!((s.std_dev - 0.5).abs() < 1e-12); // N − 1 in the denominator
//! assert!((s.obscured_fraction - 2.0 / 3.0).abs() < 1e-12);
//! ```
#![deny(missing_docs)]

/// Statistics of one opacity image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageStats {
    /// Mean opacity Ī.
    pub mean: f64,
    /// The paper's λ = sqrt(Σ (I_i − Ī)² / (N − 1)); 0 for a single pixel.
    pub std_dev: f64,
    /// Fraction of pixels whose opacity is at least the threshold.
    pub obscured_fraction: f64,
}

impl ImageStats {
    /// Statistics of `opacity` with the obscuration `threshold`. Two passes (mean, then
    /// squared deviations) in f64, in pixel order, so the result is deterministic and does not
    /// suffer the cancellation of the one-pass formula.
    pub fn of(opacity: &[f64], threshold: f64) -> ImageStats {
        let n = opacity.len();
        if n == 0 {
            return ImageStats {
                mean: 0.0,
                std_dev: 0.0,
                obscured_fraction: 0.0,
            };
        }
        let mean = opacity.iter().sum::<f64>() / n as f64;
        let ss: f64 = opacity.iter().map(|&x| (x - mean) * (x - mean)).sum();
        let std_dev = if n > 1 { (ss / (n - 1) as f64).sqrt() } else { 0.0 };
        let obscured = opacity.iter().filter(|&&x| x >= threshold).count();
        ImageStats {
            mean,
            std_dev,
            obscured_fraction: obscured as f64 / n as f64,
        }
    }
}

/// A marked point of a time series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mark {
    /// Index of the frame.
    pub index: usize,
    /// Its time (s).
    pub time_s: f64,
    /// The value there.
    pub value: f64,
}

/// The paper's points on λ(t) (Fig. 6a): A, the global maximum, and B, the lowest value after
/// A (before λ climbs back). The first frame wins ties. `None` for an empty series; B is `None`
/// when A is the last frame.
pub fn peak_and_dip(times: &[f64], values: &[f64]) -> Option<(Mark, Option<Mark>)> {
    let n = times.len().min(values.len());
    if n == 0 {
        return None;
    }
    let mut a = 0;
    for i in 1..n {
        if values[i] > values[a] {
            a = i;
        }
    }
    let mut b: Option<usize> = None;
    for i in a + 1..n {
        if b.is_none_or(|b| values[i] < values[b]) {
            b = Some(i);
        }
    }
    let mark = |i: usize| Mark {
        index: i,
        time_s: times[i],
        value: values[i],
    };
    Some((mark(a), b.map(mark)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn std_dev_uses_n_minus_one() {
        // 1, 2, 3, 4: mean 2.5, Σ(x−x̄)² = 5, λ = sqrt(5/3).
        let s = ImageStats::of(&[0.1, 0.2, 0.3, 0.4], 0.25);
        assert!((s.std_dev - (0.05f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!(s.obscured_fraction, 0.5);
        assert_eq!(ImageStats::of(&[], 0.5).mean, 0.0);
        assert_eq!(ImageStats::of(&[0.7], 0.5).std_dev, 0.0);
    }

    #[test]
    fn marks_a_then_b() {
        let t = [0.0, 5.0, 10.0, 15.0, 20.0, 25.0];
        let l = [0.0, 0.3, 0.45, 0.2, 0.1, 0.4];
        let (a, b) = peak_and_dip(&t, &l).unwrap();
        assert_eq!((a.index, a.time_s), (2, 10.0));
        assert_eq!(b.unwrap().index, 4);
        let (a, b) = peak_and_dip(&[0.0, 1.0], &[0.0, 1.0]).unwrap();
        assert_eq!(a.index, 1);
        assert!(b.is_none());
        assert!(peak_and_dip(&[], &[]).is_none());
    }

    proptest! {
        #[test]
        fn stats_are_bounded(v in prop::collection::vec(0.0f64..=1.0, 1..200), th in 0.0f64..1.0) {
            let s = ImageStats::of(&v, th);
            prop_assert!((0.0..=1.0).contains(&s.mean));
            prop_assert!(s.std_dev >= 0.0 && s.std_dev <= 1.0);
            prop_assert!((0.0..=1.0).contains(&s.obscured_fraction));
        }
    }
}
