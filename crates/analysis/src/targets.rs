//! Targets (exit signs, doors, windows): is the target visible through the smoke at this frame?
//!
//! A target is seen by the pixels whose line of sight meets it before the surface they stop at
//! (`sightline_render::compose::pixels_seeing`); its optical depth is the mean τ over those
//! pixels and it is visible while τ ≤ C, with C the constant of FDS's visibility S = C/K (8 for
//! light-emitting signs, 3 for light-reflecting surfaces). Unlike S = C/K from one local K,
//! this τ is integrated along the actual line of sight. τ is dimensionless.
//!
//! A sign that faces one way ([`Facing`]) is seen from an observer at angle θ to its normal
//! iff τ ≤ C·cos θ and, when a largest distance is set, the distance ≤ that distance · cos θ:
//! the rule of fdsvismap (FireDynamics/fdsvismap, MIT licence: the visibility S = C/K of each
//! line of sight, capped at 30 m, times the cosine of the view angle, against the distance to
//! the sign). Since τ = K̄·d along a line of length d with mean extinction K̄, S·cos θ ≥ d is
//! the same as τ ≤ C·cos θ. From behind (cos θ ≤ 0) a facing sign is never seen.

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

/// Which way a target faces and how far it can be read; the default faces every way.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Facing {
    /// The direction the target's face looks (towards its readers); `None`: seen from every side.
    pub normal: Option<[f64; 3]>,
    /// The largest distance at which it can be read head-on (m); `None`: no limit.
    pub max_distance_m: Option<f64>,
}

impl Facing {
    /// The largest τ at which a target centred at `centre` with visibility constant `c` is
    /// seen from `observer` (m): C·cos θ, or C without a normal; −∞ (never seen) from behind or
    /// beyond `max_distance_m`·cos θ.
    pub fn tau_limit(&self, c: f64, centre: [f64; 3], observer: [f64; 3]) -> f64 {
        let to_observer = [
            observer[0] - centre[0],
            observer[1] - centre[1],
            observer[2] - centre[2],
        ];
        let d = (to_observer.iter().map(|v| v * v).sum::<f64>()).sqrt();
        let cos = match self.normal {
            None => 1.0,
            Some(n) => {
                let nn = (n.iter().map(|v| v * v).sum::<f64>()).sqrt();
                if d == 0.0 || nn == 0.0 {
                    return f64::NEG_INFINITY;
                }
                (n[0] * to_observer[0] + n[1] * to_observer[1] + n[2] * to_observer[2]) / (nn * d)
            }
        };
        if cos <= 0.0 {
            return f64::NEG_INFINITY;
        }
        match self.max_distance_m {
            Some(m) if d > m * cos => f64::NEG_INFINITY,
            _ => c * cos,
        }
    }
}

impl TargetResult {
    /// The target seen by `pixels` (indices into `tau`), visible while the mean τ ≤ `limit`
    /// (C, or [`Facing::tau_limit`] for a facing target). Sums in pixel order, so the result is
    /// deterministic.
    pub fn of(pixels: &[usize], tau: &[f64], limit: f64) -> TargetResult {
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
            visible: Some(mean <= limit),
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

    #[test]
    fn facing_targets_are_seen_within_c_cos_theta_and_never_from_behind() {
        let centre = [0.0, 0.0, 2.0];
        let every_way = Facing::default();
        assert_eq!(every_way.tau_limit(8.0, centre, [-3.0, 0.0, 2.0]), 8.0);
        let east = Facing {
            normal: Some([2.0, 0.0, 0.0]),
            max_distance_m: None,
        };
        assert_eq!(east.tau_limit(8.0, centre, [5.0, 0.0, 2.0]), 8.0);
        // 60° off the normal: cos θ = ½.
        let p = [1.0, 3f64.sqrt(), 2.0];
        assert!((east.tau_limit(8.0, centre, p) - 4.0).abs() < 1e-12);
        assert_eq!(east.tau_limit(8.0, centre, [-1.0, 0.0, 2.0]), f64::NEG_INFINITY);
        assert_eq!(east.tau_limit(8.0, centre, [0.0, 1.0, 2.0]), f64::NEG_INFINITY);
        // 30 m cap, shortened by cos θ: at 60° a point 20 m away is beyond 15 m.
        let capped = Facing {
            max_distance_m: Some(30.0),
            ..east
        };
        assert_eq!(capped.tau_limit(3.0, centre, [29.0, 0.0, 2.0]), 3.0);
        assert_eq!(capped.tau_limit(3.0, centre, [31.0, 0.0, 2.0]), f64::NEG_INFINITY);
        let far = [10.0, 10.0 * 3f64.sqrt(), 2.0];
        assert_eq!(capped.tau_limit(3.0, centre, far), f64::NEG_INFINITY);
        let near = [7.0, 7.0 * 3f64.sqrt(), 2.0];
        assert!((capped.tau_limit(3.0, centre, near) - 1.5).abs() < 1e-12);
    }
}
