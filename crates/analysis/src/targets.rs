//! Targets (exit signs, doors, windows): is the target visible through the smoke at this frame?
//!
//! A target is seen by the pixels whose line of sight meets it before the surface they stop at
//! (`sightline_render::compose::pixels_seeing`); its optical depth is the mean τ over those
//! pixels and it is visible while τ ≤ C, with C the constant of FDS's visibility S = C/K (8 for
//! light-emitting signs, 3 for light-reflecting surfaces). Unlike S = C/K from one local K,
//! this τ is integrated along the actual line of sight. τ is dimensionless.

/// A target at one frame.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TargetResult {
    /// Pixels that see the target.
    pub pixels: usize,
    /// Mean optical depth τ over those pixels; NaN when no pixel sees it.
    pub mean_optical_depth: f64,
    /// Transmission exp(−τ) of that mean (paper Eq. 8).
    pub transmission: f64,
    /// τ ≤ C; `None` when no pixel sees the target.
    pub visible: Option<bool>,
}

impl TargetResult {
    /// The target seen by `pixels` (indices into `tau`), against the visibility constant `c`.
    /// Sums in pixel order, so the result is deterministic.
    pub fn of(pixels: &[usize], tau: &[f64], c: f64) -> TargetResult {
        if pixels.is_empty() {
            return TargetResult {
                pixels: 0,
                mean_optical_depth: f64::NAN,
                transmission: f64::NAN,
                visible: None,
            };
        }
        let mean = pixels.iter().map(|&p| tau[p]).sum::<f64>() / pixels.len() as f64;
        TargetResult {
            pixels: pixels.len(),
            mean_optical_depth: mean,
            transmission: (-mean).exp(),
            visible: Some(mean <= c),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_over_the_target_pixels_against_c() {
        let tau = [0.0, 7.0, 9.0, 100.0];
        let r = TargetResult::of(&[1, 2], &tau, 8.0);
        assert_eq!((r.pixels, r.mean_optical_depth, r.visible), (2, 8.0, Some(true)));
        assert!((r.transmission - (-8.0f64).exp()).abs() < 1e-15);
        assert_eq!(TargetResult::of(&[2, 3], &tau, 8.0).visible, Some(false));
        let none = TargetResult::of(&[], &tau, 8.0);
        assert!(none.mean_optical_depth.is_nan() && none.visible.is_none());
    }
}
