//! Optics: from smoke quantities to the extinction coefficient α, and from optical depth to
//! transmission and opacity.
//!
//! Units: SI inside. Mass-specific quantities are in m²/kg here (1 m²/g = 1000 m²/kg); the
//! scene file states them in m²/g, as the literature does. α in 1/m, τ dimensionless.
//!
//! Equations (numbers from the paper):
//! - Eq. 2: α = 2.303 δ_m m_f (mass optical density × fuel mass concentration);
//! - Eq. 3: α = α_m m_s (mass specific extinction × soot mass concentration);
//! - Eq. 6: δ_m = α_m Y_s / 2.303, and its inverse α_m = 2.303 δ_m / Y_s;
//! - Eq. 7: α = α_m ρ ω_s (density × soot mass fraction);
//! - Eqs. 8–10: I/I₀ = exp(−∫α ds) = exp(−Σ α_i s_i) = exp(−τ).
use sightline_field::SmokeFrame;
use thiserror::Error;

/// ln 10, the factor between decadic and natural optical density (the paper's 2.303).
pub const LN_10: f64 = std::f64::consts::LN_10;

/// Why an optics setting cannot be used.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum OpticsError {
    /// A coefficient that is not a positive finite number.
    #[error("{name} must be a positive finite number, got {value}")]
    NotPositive {
        /// Setting name.
        name: &'static str,
        /// Value given.
        value: f64,
    },
    /// Fuel concentration data but no mass optical density (and no α_m with Y_s to derive it).
    #[error("fuel mass concentration needs the mass optical density δ_m (or α_m and the soot yield Y_s, Eq. 6)")]
    NeedsOpticalDensity,
    /// A value in a frame is not finite.
    #[error("sample {index} of the frame is {value}; smoke data must be finite")]
    NotFinite {
        /// Sample index.
        index: usize,
        /// The value.
        value: f32,
    },
}

/// Mass optical density from mass specific extinction and soot yield (paper Eq. 6):
/// δ_m = α_m Y_s / 2.303. Units of δ_m follow those of α_m.
pub fn optical_density_from_extinction(alpha_m: f64, soot_yield: f64) -> f64 {
    alpha_m * soot_yield / LN_10
}

/// Mass specific extinction from mass optical density and soot yield (paper Eq. 6, inverted):
/// α_m = 2.303 δ_m / Y_s.
pub fn extinction_from_optical_density(delta_m: f64, soot_yield: f64) -> f64 {
    LN_10 * delta_m / soot_yield
}

/// Named literature values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// Polystyrene: α_m = 10 m²/g [paper ref. 3], Y_s = 0.164 g/g, δ_m = 0.79 m²/g [ref. 2].
    Polystyrene,
    /// FDS's default MASS_EXTINCTION_COEFFICIENT, 8700 m²/kg = 8.7 m²/g.
    FdsDefault,
    /// The "universal" α_m = 8.7 ± 1.1 m²/g (95 %) at 633 nm for over-ventilated flames [ref. 3].
    Universal,
}

impl Preset {
    /// Parses a scene-file name: `polystyrene`, `fds-default`, `universal`.
    pub fn from_name(name: &str) -> Option<Preset> {
        match name {
            "polystyrene" => Some(Preset::Polystyrene),
            "fds-default" | "fds" => Some(Preset::FdsDefault),
            "universal" | "universal-633nm" => Some(Preset::Universal),
            _ => None,
        }
    }

    /// The names accepted by [`Preset::from_name`].
    pub const NAMES: &'static [&'static str] = &["polystyrene", "fds-default", "universal"];

    /// The optics this preset stands for.
    pub fn optics(self) -> Optics {
        match self {
            Preset::Polystyrene => Optics {
                mass_extinction_m2_per_kg: 10_000.0,
                soot_yield: Some(0.164),
                mass_optical_density_m2_per_kg: Some(790.0),
            },
            Preset::FdsDefault => Optics {
                mass_extinction_m2_per_kg: 8_700.0,
                soot_yield: None,
                mass_optical_density_m2_per_kg: None,
            },
            Preset::Universal => Optics {
                mass_extinction_m2_per_kg: 8_700.0,
                soot_yield: None,
                mass_optical_density_m2_per_kg: None,
            },
        }
    }

    /// The 95 % half-width of α_m (m²/kg), where the literature gives one.
    pub fn uncertainty_m2_per_kg(self) -> Option<f64> {
        match self {
            Preset::Universal => Some(1_100.0),
            _ => None,
        }
    }
}

/// Optical properties of the smoke, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Optics {
    /// α_m, m²/kg.
    pub mass_extinction_m2_per_kg: f64,
    /// Y_s, kg soot per kg fuel, if known.
    pub soot_yield: Option<f64>,
    /// δ_m, m²/kg, if known.
    pub mass_optical_density_m2_per_kg: Option<f64>,
}

fn positive(name: &'static str, value: f64) -> Result<f64, OpticsError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(OpticsError::NotPositive { name, value })
    }
}

impl Optics {
    /// Checks every coefficient is positive and finite.
    pub fn validated(self) -> Result<Self, OpticsError> {
        positive("mass_extinction_m2_per_g", self.mass_extinction_m2_per_kg)?;
        if let Some(y) = self.soot_yield {
            positive("soot_yield", y)?;
        }
        if let Some(d) = self.mass_optical_density_m2_per_kg {
            positive("mass_optical_density_m2_per_g", d)?;
        }
        Ok(self)
    }

    /// δ_m (m²/kg): the given value, else derived from α_m and Y_s by Eq. 6.
    pub fn mass_optical_density(&self) -> Option<f64> {
        self.mass_optical_density_m2_per_kg.or_else(|| {
            self.soot_yield
                .map(|y| optical_density_from_extinction(self.mass_extinction_m2_per_kg, y))
        })
    }

    /// The extinction coefficient α (1/m) of every sample of `frame`, as f32.
    ///
    /// Soot density: Eq. 3; density and mass fraction: Eq. 7; fuel concentration: Eq. 2;
    /// extinction: used as it is. Negative values (solver undershoot) count as zero smoke.
    pub fn alpha(&self, frame: &SmokeFrame) -> Result<Vec<f32>, OpticsError> {
        let am = self.mass_extinction_m2_per_kg;
        let finite = |v: &[f32]| -> Result<(), OpticsError> {
            match v.iter().position(|x| !x.is_finite()) {
                Some(index) => Err(OpticsError::NotFinite { index, value: v[index] }),
                None => Ok(()),
            }
        };
        let scaled = |v: &[f32], k: f64| {
            v.iter()
                .map(|&x| (k * f64::from(x.max(0.0))) as f32)
                .collect::<Vec<f32>>()
        };
        Ok(match frame {
            SmokeFrame::SootDensity(v) => {
                finite(v)?;
                scaled(v, am)
            }
            SmokeFrame::DensityAndMassFraction { density, mass_fraction } => {
                // One pass that also notes any value not finite (then the first one is named).
                let mut bad = false;
                let alpha: Vec<f32> = density
                    .iter()
                    .zip(mass_fraction)
                    .map(|(&rho, &w)| {
                        bad |= !(rho.is_finite() & w.is_finite());
                        (am * f64::from(rho.max(0.0)) * f64::from(w.max(0.0))) as f32
                    })
                    .collect();
                if bad || density.len() != mass_fraction.len() {
                    finite(density)?;
                    finite(mass_fraction)?;
                }
                alpha
            }
            SmokeFrame::FuelConcentration(v) => {
                finite(v)?;
                let dm = self.mass_optical_density().ok_or(OpticsError::NeedsOpticalDensity)?;
                scaled(v, LN_10 * dm)
            }
            SmokeFrame::Extinction(v) => {
                finite(v)?;
                v.iter().map(|&x| x.max(0.0)).collect()
            }
        })
    }
}

/// Transmission I/I₀ = exp(−τ) (paper Eqs. 8–10).
#[inline]
pub fn transmission(tau: f64) -> f64 {
    (-tau).exp()
}

/// Opacity 1 − I/I₀, the paper's measure of darkness: 0 clear, 1 opaque.
#[inline]
pub fn opacity(tau: f64) -> f64 {
    -(-tau).exp_m1()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_worked_numbers_eq6() {
        // δ_m = 10.0 × 0.164 / 2.303 = 0.71 m²/g; α_m = 0.79 × 2.303 / 0.164 = 11.1 m²/g.
        assert_eq!(format!("{:.2}", optical_density_from_extinction(10.0, 0.164)), "0.71");
        assert_eq!(format!("{:.1}", extinction_from_optical_density(0.79, 0.164)), "11.1");
        let ps = Preset::Polystyrene.optics();
        let back = extinction_from_optical_density(
            optical_density_from_extinction(ps.mass_extinction_m2_per_kg, 0.164),
            0.164,
        );
        assert!((back - 10_000.0).abs() < 1e-9);
    }

    #[test]
    fn fds_beam_detector_case() {
        // FDS User Guide, beam detector: 71.9 mg/m³ soot, K_m = 8700 m²/kg → K = 0.626 1/m;
        // over 10 m the path obscuration is 99.81 %.
        let optics = Preset::FdsDefault.optics();
        let alpha = optics.alpha(&SmokeFrame::SootDensity(vec![71.9e-6])).unwrap()[0] as f64;
        assert_eq!(format!("{alpha:.3}"), "0.626");
        assert_eq!(format!("{:.2}", 100.0 * opacity(alpha * 10.0)), "99.81");
    }

    #[test]
    fn eq7_and_eq2_agree_with_eq3() {
        let o = Preset::Polystyrene.optics();
        let eq7 = o
            .alpha(&SmokeFrame::DensityAndMassFraction {
                density: vec![1.2],
                mass_fraction: vec![5e-4],
            })
            .unwrap();
        let eq3 = o.alpha(&SmokeFrame::SootDensity(vec![1.2 * 5e-4])).unwrap();
        assert!((eq7[0] - eq3[0]).abs() <= 1e-6 * eq3[0]);
        // Eq. 2 with δ_m = 0.79 m²/g: α = 2.303 × 790 × m_f.
        let eq2 = o.alpha(&SmokeFrame::FuelConcentration(vec![1e-3])).unwrap()[0] as f64;
        assert!((eq2 - LN_10 * 790.0 * 1e-3).abs() < 1e-5);
    }

    #[test]
    fn non_finite_and_bad_coefficients_are_errors() {
        let o = Preset::FdsDefault.optics();
        assert!(matches!(
            o.alpha(&SmokeFrame::Extinction(vec![0.1, f32::NAN])),
            Err(OpticsError::NotFinite { index: 1, .. })
        ));
        let bad = Optics {
            mass_extinction_m2_per_kg: -1.0,
            soot_yield: None,
            mass_optical_density_m2_per_kg: None,
        };
        assert!(bad.validated().is_err());
        assert_eq!(
            o.alpha(&SmokeFrame::FuelConcentration(vec![1.0])),
            Err(OpticsError::NeedsOpticalDensity)
        );
    }

    #[test]
    fn opacity_is_one_minus_transmission() {
        for tau in [0.0, 1e-12, 0.3, 5.0, 50.0] {
            assert!((opacity(tau) + transmission(tau) - 1.0).abs() < 1e-15);
        }
    }
}
