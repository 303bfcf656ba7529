//! Line-of-sight visibility distance: per pixel, the distance along the line of sight at which
//! the optical depth τ reaches C (the path-integrated form of FDS's S = C/K), or the distance to
//! the surface the ray stops at when it never does.
//!
//! Units: m. The distances where τ reaches C come from the ray table's ordered rows
//! (`RayTable::optical_depth_and_distance` in `sightline-render`); this module only summarises.

/// Visibility distances of one frame.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LineOfSight {
    /// Per pixel, row-major: where τ reaches C, else the hit distance (m).
    pub distance_m: Vec<f32>,
    /// Mean of `distance_m` over pixels (m).
    pub mean_m: f64,
    /// Fraction of pixels whose line of sight the smoke cuts short (τ reaches C before the
    /// surface).
    pub limited_fraction: f64,
}

impl LineOfSight {
    /// From the per-pixel distance at which τ reaches C (`None`: never) and the per-pixel hit
    /// distance (m). The mean sums the stored `f32` values in pixel order.
    pub fn from_reach(reach: &[Option<f64>], hit_distance_m: &[f64]) -> LineOfSight {
        let limited = reach.iter().filter(|d| d.is_some()).count();
        let distance_m: Vec<f32> = reach
            .iter()
            .zip(hit_distance_m)
            .map(|(d, &hit)| d.unwrap_or(hit) as f32)
            .collect();
        let n = distance_m.len().max(1) as f64;
        let mean_m = distance_m.iter().map(|&d| f64::from(d)).sum::<f64>() / n;
        LineOfSight {
            distance_m,
            mean_m,
            limited_fraction: limited as f64 / n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surface_distance_where_tau_never_reaches_c() {
        let v = LineOfSight::from_reach(&[Some(2.0), None, Some(4.0), None], &[10.0, 6.0, 10.0, 8.0]);
        assert_eq!(v.distance_m, vec![2.0, 6.0, 4.0, 8.0]);
        assert_eq!(v.mean_m, 5.0);
        assert_eq!(v.limited_fraction, 0.5);
    }
}
