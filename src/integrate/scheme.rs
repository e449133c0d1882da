//! The implicit schemes' coefficients: what multiplies M, C and K in the effective matrix and in
//! the right-hand side, for Houbolt and for Newmark average acceleration.

use crate::model::params::Integrator;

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

/// Houbolt's history combinations (MODEL.md):
/// RHS = F + M/Δt²·(5u0 − 4u1 + u2) + C/Δt·(3u0 − 1.5u1 + u2/3), with u0 = u[n].
pub mod houbolt {
    pub const MASS_HISTORY: [f64; 3] = [5.0, -4.0, 1.0];
    pub const DAMPING_HISTORY: [f64; 3] = [3.0, -1.5, 1.0 / 3.0];
    /// v[n+1]·6Δt = 11u[n+1] − 18u[n] + 9u[n−1] − 2u[n−2].
    pub const VELOCITY: [f64; 4] = [11.0 / 6.0, -3.0, 1.5, -1.0 / 3.0];
    /// a[n+1]·Δt² = 2u[n+1] − 5u[n] + 4u[n−1] − u[n−2].
    pub const ACCELERATION: [f64; 4] = [2.0, -5.0, 4.0, -1.0];
    /// Quadratic extrapolation to t[n+1]: u ≈ 3u[n] − 3u[n−1] + u[n−2].
    pub const PREDICT_DISPLACEMENT: [f64; 3] = [3.0, -3.0, 1.0];
    /// Its slope at t[n+1], times Δt: (5u[n] − 8u[n−1] + 3u[n−2])/2.
    pub const PREDICT_VELOCITY: [f64; 3] = [2.5, -4.0, 1.5];
}
