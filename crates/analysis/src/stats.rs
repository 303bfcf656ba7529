//! Statistics of one opacity image: mean Ī, the paper's image standard deviation λ
//! (section "Quantification of Visibility", N − 1 in the denominator) and the obscured fraction.
//!
//! Units: opacities are dimensionless in 0..1. Invariant: sums run in pixel order in f64, so the
//! result does not depend on threads.

/// Statistics of one opacity image.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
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
