//! One linear system's effective matrix in the step's precision: M, K (for C·x = c·K·x) and the
//! factor of m·M + c·C + K that every implicit step solves with.

use crate::integrate::banded::{BandedFactor, BandedMatrix, BandedOperator};
use crate::integrate::scheme::{EffectiveCoefficients, Integrator};
use crate::real::Real;

/// One linear system in the step's precision: M, K (for C·x = c·K·x) and the effective factor.
#[derive(Clone, Debug)]
pub struct SystemTables<R> {
    pub mass: Vec<R>,
    pub stiffness: BandedOperator<R>,
    pub factor: BandedFactor<R>,
    /// The effective matrix's last pivot D[n−1] in f64, for per-instance bit terms.
    pub last_pivot: f64,
    /// What multiplies a damper in the effective matrix (Houbolt 11/(6Δt), Newmark 2/Δt).
    pub damper_coefficient: f64,
    /// The effective matrix's diagonal A(i,i) and first subdiagonal A(i,i−1) (0 at i = 0), from
    /// which a chain with per-lane dampers is factored per lane (`LaneDampers`).
    pub effective_diagonal: Vec<R>,
    pub effective_lower: Vec<R>,
    /// A⁻¹(i, i) per DOF: how far DOF i's increment moves under a unit force on its own row,
    /// for a force correction found after the solve (the lateral friction's implicit slope).
    pub self_compliance: Vec<R>,
}

impl<R: Real> SystemTables<R> {
    /// From M (a diagonal) and K, with stiffness-proportional damping C = `damping`·K.
    pub fn new(
        mass: &[f64],
        stiffness: &BandedMatrix,
        integrator: Integrator,
        dt: f64,
        damping: f64,
    ) -> Self {
        let co = EffectiveCoefficients::of(integrator, dt);
        let mut a = stiffness.combine(1.0 + co.damping * damping, stiffness, 0.0);
        a.add_diagonal(&mass.iter().map(|m| co.mass * m).collect::<Vec<_>>());
        let factor = a.factor().expect("effective matrix is positive definite");
        let n = mass.len();
        let self_compliance = (0..n)
            .map(|i| {
                let mut e = vec![0.0; n];
                e[i] = 1.0;
                R::of(factor.solve_one(&e)[i])
            })
            .collect();
        SystemTables {
            self_compliance,
            effective_diagonal: (0..n).map(|i| R::of(a.get(i, i))).collect(),
            effective_lower: (0..n)
                .map(|i| R::of(if i > 0 { a.get(i, i - 1) } else { 0.0 }))
                .collect(),
            mass: mass.iter().map(|&m| R::of(m)).collect(),
            stiffness: stiffness.cast(),
            last_pivot: 1.0 / factor.inv_d[factor.n - 1],
            damper_coefficient: co.damping,
            factor: factor.cast(),
        }
    }
}
