//! The fused sweeps of `integrate_system` against the seven passes they replaced, written out
//! here from the banded operator and factor (`BandedOperator::mul_add_lanes`,
//! `BandedFactor::solve_lanes_last`): the new history and velocities must be the same to the bit,
//! for both schemes, a chain (half-bandwidth 1) and a beam-like band (3), the bit's damper, force
//! rows on every DOF and on every other one, and a lane count with a wide block, a full block, a
//! quarter block and a tail.

// The reference keeps the old passes' form (index loops, `a = a + b`) as they were written.
#![allow(clippy::needless_range_loop, clippy::assign_op_pattern)]

use auger::low_level::integrate::banded::BandedMatrix;
use auger::low_level::integrate::effective::SystemTables;
use auger::low_level::integrate::scheme::Integrator;
use auger::low_level::integrate::system::{
    integrate_system, ForceRows, History, Scheme, StepOutputs,
};

/// A deterministic spread of values in [−1, 1).
fn noise(seed: u64, k: usize) -> f32 {
    let mut x =
        seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (k as u64).wrapping_mul(0xD1B5_4A32_D192_ED69);
    x ^= x >> 31;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 29;
    (x >> 40) as f32 / (1u64 << 23) as f32 - 1.0
}

/// An SPD banded stiffness (diagonally dominant) and a mass, for `n` DOFs.
fn system(n: usize, bw: usize, integrator: Integrator, dt: f64) -> SystemTables<f32> {
    let mut k = BandedMatrix::zeros(n, bw);
    for i in 0..n {
        k.add(i, i, 4.0e6 * (bw as f64 + 1.0));
        for d in 1..=bw.min(i) {
            k.add(i, i - d, -1.0e6 * (1.0 + 0.1 * d as f64));
        }
    }
    let mass: Vec<f64> = (0..n).map(|i| 2.0 + (i % 3) as f64).collect();
    SystemTables::new(&mass, &k, integrator, dt, 1e-4)
}

/// The seven passes, as the step made them before the fused sweeps.
#[allow(clippy::too_many_arguments)]
fn reference(
    hist: &mut History<f32>,
    sys: &SystemTables<f32>,
    force: &[f32],
    velocity: &mut [f32],
    damper: Option<(&[f32], &[f32])>,
    integrator: Integrator,
    dt: f32,
    c: f32,
    lanes: usize,
) {
    let n = sys.mass.len();
    let len = n * lanes;
    let last = (n - 1) * lanes;
    let (mut solved, mut combo) = (vec![0.0f32; len], vec![0.0f32; len]);
    let h = &mut hist.h;
    match integrator {
        Integrator::Houbolt => {
            let inv_dt2 = 1.0 / (dt * dt);
            let c_dt = c / dt;
            for i in 0..n {
                let m = sys.mass[i] * inv_dt2;
                for l in 0..lanes {
                    let k = i * lanes + l;
                    let (u, d1, d2) = (h[0][k], h[1][k], h[2][k]);
                    solved[k] = force[k] + m * (3.0 * d1 - d2);
                    combo[k] = u - c_dt * ((7.0f64 / 6.0) as f32 * d1 - d2 / 3.0);
                }
            }
            sys.stiffness
                .mul_add_lanes(&combo, &mut solved, -1.0, lanes);
            let inv_6dt = 1.0 / (6.0 * dt);
            if let Some((d, _)) = damper {
                for l in 0..lanes {
                    let k = last + l;
                    solved[k] = solved[k] + d[l] * (7.0 * h[1][k] - 2.0 * h[2][k]) * inv_6dt;
                }
            }
            sys.factor
                .solve_lanes_last(&mut solved, lanes, damper.map(|d| d.1));
            for k in 0..len {
                let (u, d1, d2) = (h[0][k], h[1][k], h[2][k]);
                let d = solved[k];
                velocity[k] = (11.0 * d - 7.0 * d1 + 2.0 * d2) * inv_6dt;
                h[0][k] = u + d;
                h[1][k] = d;
                h[2][k] = d1;
            }
        }
        Integrator::Newmark => {
            let a1 = 4.0 / dt;
            for i in 0..n {
                let m = sys.mass[i];
                for l in 0..lanes {
                    let k = i * lanes + l;
                    let (u, v, a) = (h[0][k], h[1][k], h[2][k]);
                    solved[k] = force[k] + m * (a1 * v + a);
                    combo[k] = u - c * v;
                }
            }
            sys.stiffness
                .mul_add_lanes(&combo, &mut solved, -1.0, lanes);
            if let Some((d, _)) = damper {
                for l in 0..lanes {
                    let k = last + l;
                    solved[k] = solved[k] + d[l] * h[1][k];
                }
            }
            sys.factor
                .solve_lanes_last(&mut solved, lanes, damper.map(|d| d.1));
            let a0 = 4.0 / (dt * dt);
            for k in 0..len {
                let (u, v, a) = (h[0][k], h[1][k], h[2][k]);
                let d = solved[k];
                let a_new = a0 * (d - dt * v) - a;
                let v_new = v + 0.5 * dt * (a + a_new);
                velocity[k] = v_new;
                h[0][k] = u + d;
                h[1][k] = v_new;
                h[2][k] = a_new;
            }
        }
    }
}

#[test]
fn fused_sweeps_equal_the_seven_passes_bit_for_bit() {
    // A wide block (AVX-512's 64 lanes, `lanes::F32x64`), a full block, a quarter
    // block and a tail lane.
    let lanes = 85;
    let dt = 1e-4f32;
    let c = 1e-4f32;
    let mut cases = 0;
    for integrator in [Integrator::Houbolt, Integrator::Newmark] {
        for (n, bw) in [(41, 1), (82, 3), (5, 3)] {
            for every in [1, 2] {
                for with_damper in [false, true] {
                    let sys = system(n, bw, integrator, dt as f64);
                    let seed = (n * 10 + bw + every * 100) as u64;
                    let len = n * lanes;
                    let h0: [Vec<f32>; 3] = std::array::from_fn(|s| {
                        (0..len).map(|k| 1e-3 * noise(seed + s as u64, k)).collect()
                    });
                    let rows = n.div_ceil(every);
                    let force_rows: Vec<f32> = (0..rows * lanes)
                        .map(|k| 50.0 * noise(seed + 7, k))
                        .collect();
                    // The same forces on every DOF, zero where no row is kept.
                    let mut force = vec![0.0f32; len];
                    for j in (0..n).step_by(every) {
                        for l in 0..lanes {
                            force[j * lanes + l] = force_rows[j / every * lanes + l];
                        }
                    }
                    let damper_values: Vec<f32> = (0..lanes).map(|l| 10.0 + l as f32).collect();
                    let last_inv: Vec<f32> = (0..lanes)
                        .map(|l| sys.factor.inv_d[n - 1] * (1.0 - 1e-3 * l as f32))
                        .collect();
                    let damper = with_damper.then_some((&damper_values[..], &last_inv[..]));

                    let mut expected = History { h: h0.clone() };
                    let mut v_expected = vec![0.0f32; len];
                    reference(
                        &mut expected,
                        &sys,
                        &force,
                        &mut v_expected,
                        damper,
                        integrator,
                        dt,
                        c,
                        lanes,
                    );

                    let mut got = History { h: h0 };
                    let mut v_got = vec![0.0f32; len];
                    let mut pivoted = vec![];
                    integrate_system(
                        &mut got,
                        &sys,
                        ForceRows {
                            rows: &force_rows,
                            every,
                        },
                        &mut pivoted,
                        StepOutputs {
                            velocity: Some(&mut v_got),
                            increments: None,
                        },
                        damper,
                        None,
                        Scheme {
                            integrator,
                            dt,
                            damping: c,
                        },
                        lanes,
                    );
                    let what = format!(
                        "{integrator:?}, n = {n}, bw = {bw}, every {every}, damper {with_damper}"
                    );
                    for s in 0..3 {
                        let same = got.h[s]
                            .iter()
                            .zip(&expected.h[s])
                            .all(|(a, b)| a.to_bits() == b.to_bits());
                        assert!(same, "{what}: history slot {s} differs");
                    }
                    assert!(
                        v_got
                            .iter()
                            .zip(&v_expected)
                            .all(|(a, b)| a.to_bits() == b.to_bits()),
                        "{what}: velocities differ"
                    );
                    assert!(
                        got.h[0]
                            .iter()
                            .zip(&got.h[1])
                            .any(|(u, d)| *u != 0.0 && *d != 0.0),
                        "{what}: a step that moved something"
                    );
                    cases += 1;
                }
            }
        }
    }
    assert_eq!(cases, 24);
}
