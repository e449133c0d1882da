//! The implicit schemes' coefficients: what multiplies M, C and K in the effective matrix and in
//! the right-hand side, for Houbolt and for Newmark average acceleration.

use serde::{Deserialize, Serialize};

/// Which implicit scheme integrates the linear part of the rod.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// Houbolt's third-order backward scheme (the paper's choice; damps high modes).
    Houbolt,
    /// Newmark average acceleration (trapezoidal; conserves energy of the linear part).
    Newmark,
}

/// A = m_coeff·M + c_coeff·C + K for the effective matrix of a scheme at step Δt.
#[derive(Clone, Copy, Debug)]
pub struct EffectiveCoefficients {
    pub mass: f64,
    pub damping: f64,
}

impl EffectiveCoefficients {
    pub fn of(integrator: Integrator, dt: f64) -> Self {
        match integrator {
            Integrator::Houbolt => EffectiveCoefficients {
                mass: 2.0 / (dt * dt),
                damping: 11.0 / (6.0 * dt),
            },
            Integrator::Newmark => EffectiveCoefficients {
                mass: 4.0 / (dt * dt),
                damping: 2.0 / dt,
            },
        }
    }
}
