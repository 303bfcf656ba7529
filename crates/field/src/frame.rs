//! One time step of smoke data, in SI units, in the domain's global sample order.
//!
//! Invariant: every array has exactly one value per sample of the domain at the frame's
//! [`crate::Location`] (cells or nodes). Units: kg/m³ for densities and concentrations, kg/kg for
//! mass fractions, 1/m for extinction coefficients. Optics (in `sightline-render`) turns a frame
//! into the extinction coefficient α.

/// Which physical quantity a smoke source provides.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum SmokeQuantity {
    /// Soot mass concentration m_s = ρ·Y_s (kg/m³); α = α_m m_s (paper Eq. 3).
    SootDensity,
    /// Gas density ρ (kg/m³) and soot mass fraction ω_s (kg/kg); α = α_m ρ ω_s (paper Eq. 7).
    DensityAndMassFraction,
    /// Fuel mass concentration m_f (kg/m³); α = 2.303 δ_m m_f (paper Eq. 2).
    FuelConcentration,
    /// The extinction coefficient α itself (1/m).
    Extinction,
}

impl SmokeQuantity {
    /// A short human name, for messages and summaries.
    pub fn name(self) -> &'static str {
        match self {
            SmokeQuantity::SootDensity => "soot density",
            SmokeQuantity::DensityAndMassFraction => "density x soot mass fraction",
            SmokeQuantity::FuelConcentration => "fuel mass concentration",
            SmokeQuantity::Extinction => "extinction coefficient",
        }
    }
}

/// One frame of smoke data.
#[derive(Debug, Clone, PartialEq)]
pub enum SmokeFrame {
    /// Soot mass concentration (kg/m³).
    SootDensity(Vec<f32>),
    /// Gas density (kg/m³) and soot mass fraction (kg/kg), sample by sample.
    DensityAndMassFraction {
        /// ρ, kg/m³.
        density: Vec<f32>,
        /// ω_s, kg/kg.
        mass_fraction: Vec<f32>,
    },
    /// Fuel mass concentration (kg/m³).
    FuelConcentration(Vec<f32>),
    /// Extinction coefficient (1/m).
    Extinction(Vec<f32>),
}

impl SmokeFrame {
    /// The quantity this frame holds.
    pub fn quantity(&self) -> SmokeQuantity {
        match self {
            SmokeFrame::SootDensity(_) => SmokeQuantity::SootDensity,
            SmokeFrame::DensityAndMassFraction { .. } => SmokeQuantity::DensityAndMassFraction,
            SmokeFrame::FuelConcentration(_) => SmokeQuantity::FuelConcentration,
            SmokeFrame::Extinction(_) => SmokeQuantity::Extinction,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        match self {
            SmokeFrame::SootDensity(v) | SmokeFrame::FuelConcentration(v) | SmokeFrame::Extinction(v) => v.len(),
            SmokeFrame::DensityAndMassFraction { density, .. } => density.len(),
        }
    }

    /// True when the frame has no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
