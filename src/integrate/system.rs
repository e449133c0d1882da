//! One implicit step of one linear system (chain or beam plane) for every lane, in increment
//! form, and the scheme's predictor. Shared by the batch step and the integrator's own tests.

use crate::integrate::effective::SystemTables;
use crate::integrate::scheme::Integrator;
use crate::real::Real;

#[inline(always)]
fn r<R: Real>(x: f64) -> R {
    R::of(x)
}

/// Three history vectors of one system: Houbolt (u[n], Δ[n], Δ[n−1]) with Δ[n] = u[n] − u[n−1];
/// Newmark (u, v, a).
#[derive(Clone, Debug)]
pub struct History<R> {
    pub h: [Vec<R>; 3],
}

impl<R: Real> History<R> {
    pub fn at_rest(initial: Vec<R>, integrator: Integrator) -> Self {
        let zeros = vec![R::zero(); initial.len()];
        match integrator {
            // At rest before t = 0, so the past increments are exactly zero (Houbolt's
            // starter); Newmark starts from zero velocity and acceleration.
            Integrator::Houbolt | Integrator::Newmark => History {
                h: [initial, zeros.clone(), zeros],
            },
        }
    }
}

/// The scheme, its step and the stiffness-proportional damping coefficient c (C = c·K).
#[derive(Clone, Copy, Debug)]
pub struct Scheme<R> {
    pub integrator: Integrator,
    pub dt: R,
    pub damping: R,
}

/// Predicted displacement and velocity of DOF `i`, lane `l`, at t[n+1].
#[inline(always)]
pub fn predict<R: Real>(
    h: &History<R>,
    i: usize,
    l: usize,
    lanes: usize,
    integ: Integrator,
    dt: R,
) -> (R, R) {
    let k = i * lanes + l;
    // Houbolt slots (u[n], Δ[n], Δ[n−1]): quadratic extrapolation 3u[n] − 3u[n−1] + u[n−2];
    // Newmark slots (u, v, a).
    predict_values(h.h[0][k], h.h[1][k], h.h[2][k], integ, dt)
}

/// The three history rows (all lanes) of DOF `i`, for loops the compiler can vectorise.
#[inline(always)]
pub fn history_row<R>(h: &History<R>, i: usize, lanes: usize) -> (&[R], &[R], &[R]) {
    let r = i * lanes..(i + 1) * lanes;
    (&h.h[0][r.clone()], &h.h[1][r.clone()], &h.h[2][r])
}

/// `predict` on one lane's history values (a, b, c) of a row from `history_row`.
#[inline(always)]
pub fn predict_values<R: Real>(a: R, b: R, c: R, integ: Integrator, dt: R) -> (R, R) {
    match integ {
        Integrator::Houbolt => (
            a + r::<R>(2.0) * b - c,
            (r::<R>(2.5) * b - r::<R>(1.5) * c) / dt,
        ),
        Integrator::Newmark => (a + dt * b + r::<R>(0.5) * dt * dt * c, b + dt * c),
    }
}

/// One implicit step of one system in increment form, for every lane: solves A·Δ = r for the
/// increment Δ = u[n+1] − u[n], so that f32 never subtracts two nearly equal displacements.
/// Writes the velocity at t[n+1] of every DOF into `velocity`.
///
/// Houbolt, slots (u[n], Δ[n], Δ[n−1]):
///   r = F − K·(u[n] − c/Δt·(7/6·Δ[n] − 1/3·Δ[n−1])) + M/Δt²·(3Δ[n] − Δ[n−1]),
///   v[n+1] = (11Δ − 7Δ[n] + 2Δ[n−1])/(6Δt).
/// Newmark, slots (u, v, a): r = F − K·(u − c·v) + M·(4v/Δt + a).
#[allow(clippy::too_many_arguments)]
pub fn integrate_system<R: Real>(
    hist: &mut History<R>,
    sys: &SystemTables<R>,
    force: &[R],
    combo: &mut Vec<R>,
    solved: &mut Vec<R>,
    velocity: &mut [R],
    last_damper: Option<(&[R], &[R])>,
    scheme: Scheme<R>,
    lanes: usize,
) {
    let last = (n_of(sys) - 1) * lanes;
    let n = sys.mass.len();
    let len = n * lanes;
    let dt = scheme.dt;
    combo.resize(len, R::zero());
    solved.resize(len, R::zero());
    let c = scheme.damping;
    match scheme.integrator {
        Integrator::Houbolt => {
            let inv_dt2 = R::one() / (dt * dt);
            let c_dt = c / dt;
            for i in 0..n {
                let m = sys.mass[i] * inv_dt2;
                for l in 0..lanes {
                    let k = i * lanes + l;
                    let (u, d1, d2) = (hist.h[0][k], hist.h[1][k], hist.h[2][k]);
                    solved[k] = force[k] + m * (r::<R>(3.0) * d1 - d2);
                    combo[k] = u - c_dt * (r::<R>(7.0 / 6.0) * d1 - d2 / r::<R>(3.0));
                }
            }
            sys.stiffness
                .mul_add_lanes(&combo[..len], &mut solved[..len], -R::one(), lanes);
            let inv_6dt = R::one() / (r::<R>(6.0) * dt);
            if let Some((damper, _)) = last_damper {
                // −c·v[n+1]: its 11Δ/(6Δt) part sits in the pivot, the history part here.
                for l in 0..lanes {
                    let k = last + l;
                    let (d1, d2) = (hist.h[1][k], hist.h[2][k]);
                    solved[k] =
                        solved[k] + damper[l] * (r::<R>(7.0) * d1 - r::<R>(2.0) * d2) * inv_6dt;
                }
            }
            sys.factor
                .solve_lanes_last(&mut solved[..len], lanes, last_damper.map(|d| d.1));
            for k in 0..len {
                let (u, d1, d2) = (hist.h[0][k], hist.h[1][k], hist.h[2][k]);
                let d = solved[k];
                velocity[k] = (r::<R>(11.0) * d - r::<R>(7.0) * d1 + r::<R>(2.0) * d2) * inv_6dt;
                hist.h[0][k] = u + d;
                hist.h[1][k] = d;
                hist.h[2][k] = d1;
            }
        }
        Integrator::Newmark => {
            let a1 = r::<R>(4.0) / dt;
            for i in 0..n {
                let m = sys.mass[i];
                for l in 0..lanes {
                    let k = i * lanes + l;
                    let (u, v, a) = (hist.h[0][k], hist.h[1][k], hist.h[2][k]);
                    solved[k] = force[k] + m * (a1 * v + a);
                    combo[k] = u - c * v;
                }
            }
            sys.stiffness
                .mul_add_lanes(&combo[..len], &mut solved[..len], -R::one(), lanes);
            if let Some((damper, _)) = last_damper {
                // −c·v[n+1] = −c·(2Δ/Δt − v): 2c/Δt sits in the pivot, c·v here.
                for l in 0..lanes {
                    let k = last + l;
                    solved[k] = solved[k] + damper[l] * hist.h[1][k];
                }
            }
            sys.factor
                .solve_lanes_last(&mut solved[..len], lanes, last_damper.map(|d| d.1));
            let a0 = r::<R>(4.0) / (dt * dt);
            for k in 0..len {
                let (u, v, a) = (hist.h[0][k], hist.h[1][k], hist.h[2][k]);
                let d = solved[k];
                let a_new = a0 * (d - dt * v) - a;
                let v_new = v + r::<R>(0.5) * dt * (a + a_new);
                velocity[k] = v_new;
                hist.h[0][k] = u + d;
                hist.h[1][k] = v_new;
                hist.h[2][k] = a_new;
            }
        }
    }
}

fn n_of<R: Real>(sys: &SystemTables<R>) -> usize {
    sys.mass.len()
}
