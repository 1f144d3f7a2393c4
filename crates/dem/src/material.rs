//! The material of the beads and of the walls: what both the configuration ([`crate::config`])
//! and the contact law ([`crate::contact`]) read, kept apart so that neither needs the other's
//! file for it.

use serde::{Deserialize, Serialize};

/// Material of the beads and of the walls (the walls are the same material).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    /// Bead diameter d (m). Default: 1e-3.
    pub diameter: f64,
    /// Density (kg/m³). Default: 8730 (bronze).
    pub density: f64,
    /// Young's modulus Y (Pa). Default: 5e6.
    pub youngs_modulus: f64,
    /// Shear modulus G (Pa). Default: 1e6 (as in the reference simulations, not Y/2(1+ν)).
    pub shear_modulus: f64,
    /// Poisson's ratio ν, in [0, 0.5). Default: 0.3.
    pub poisson_ratio: f64,
    /// Coefficient of restitution e, in (0, 1]. Default: 0.85 (particle–particle and particle–wall).
    pub restitution: f64,
    /// Friction coefficient μ ≥ 0. Default: 0.4 (particle–particle and particle–wall).
    pub friction: f64,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            diameter: granclust_cell::BEAD_DIAMETER_M,
            density: 8730.0,
            youngs_modulus: 5e6,
            shear_modulus: 1e6,
            poisson_ratio: 0.3,
            restitution: 0.85,
            friction: 0.4,
        }
    }
}

impl Material {
    /// Bead radius (m).
    pub fn radius(&self) -> f64 {
        0.5 * self.diameter
    }
    /// Bead mass m = ρ π d³ / 6 (kg). Default material: 4.571e-6.
    pub fn mass(&self) -> f64 {
        self.density * std::f64::consts::PI * self.diameter.powi(3) / 6.0
    }
}
