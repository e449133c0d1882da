//! Observation, the twin of step.wgsl's `observe` and `record_sample`, in the same order: the
//! rod-wide maxima and sums over every node, then each measure point, then the bit. The
//! derived quantities (a measure point's lateral offset, its axial vibration velocity, the bit
//! speed ratio) are small functions named as their WGSL twins and computed once, in the step's
//! precision, for the accumulators and the time series alike.

use super::{r, Batch};
use crate::integrate::system::{tiers, BLOCK};
use crate::observe::{self, compensated_add, slot, Observables, Sample};
use crate::real::Real;
use crate::setup::tables::{DriveState, MeasurePoint, Tables};

/// What the derived quantities read: the new state's rows and each lane's nominal loads.
struct Derived<'a, R> {
    tables: &'a Tables<R>,
    lanes: usize,
    x: &'a [R],
    z: &'a [R],
    v_axial: &'a [R],
    v_torsion: &'a [R],
    bit_weight: &'a [R],
    bit_torque: &'a [R],
}

impl<R: Real> Derived<'_, R> {
    /// Lane `l`'s lateral (x, z) offset from its static position at measure point `m`
    /// (WGSL `lateral_offset`).
    fn lateral_offset(&self, l: usize, m: &MeasurePoint) -> (R, R) {
        let (i0, i1) = (
            2 * m.node * self.lanes + l,
            2 * (m.node + 1) * self.lanes + l,
        );
        let wt = R::of(m.weight);
        let lerp = |v: &[R]| v[i0] + wt * (v[i1] - v[i0]);
        (lerp(self.x), lerp(self.z))
    }

    /// Lane `l`'s axial vibration velocity at measure point `m`: the physical speed less the
    /// nominal feed (WGSL `axial_vibration`).
    fn axial_vibration(&self, l: usize, s_dot: R, m: &MeasurePoint) -> R {
        let t = self.tables;
        let w0 = self.bit_weight[l];
        let (j0, j1) = (m.node * self.lanes + l, (m.node + 1) * self.lanes + l);
        let v0 = self.v_axial[j0] - s_dot * w0 * t.axial_green[m.node];
        let v1 = self.v_axial[j1] - s_dot * w0 * t.axial_green[m.node + 1];
        v0 + R::of(m.weight) * (v1 - v0)
    }

    /// Lane `l`'s bit angular speed over Ω (WGSL `bit_speed_ratio`).
    fn bit_speed_ratio(&self, l: usize, d: &DriveState) -> R {
        let t = self.tables;
        let bit = t.nodes - 1;
        let omega_bit = r::<R>(d.s) * t.omega
            - r::<R>(d.s_dot) * self.bit_torque[l] * t.torsion_green[bit]
            + self.v_torsion[bit * self.lanes + l];
        omega_bit / t.omega
    }
}

impl<R: Real> Batch<'_, R> {
    fn derived(&self) -> Derived<'_, R> {
        Derived {
            tables: self.tables,
            lanes: self.lanes,
            x: &self.lateral_x.h[0],
            z: &self.lateral_z.h[0],
            v_axial: &self.v_axial_new,
            v_torsion: &self.v_torsion_new,
            bit_weight: &self.bit_weight,
            bit_torque: &self.bit_torque,
        }
    }

    /// Accumulates the observables of step n+1 (`count` = steps observed so far, this one too).
    pub(super) fn observe(&mut self, d: &DriveState, count: f64) {
        let t = self.tables;
        let lanes = self.lanes;
        let g = t.measure.len() * slot::PER_POINT;
        let count = R::of(count);
        let s_dot = r::<R>(d.s_dot);
        // Anywhere on the rod, node by node (per lane the same order as the WGSL's loop), a
        // block of lanes at a time so that the running values stay in registers: the largest
        // radius and penetration, and the sums of the axial friction against the feed and of
        // the normal forces.
        {
            let rows = RodRows {
                x: &self.lateral_x.h[0],
                z: &self.lateral_z.h[0],
                worst_penetration: &self.worst_penetration,
                friction: &self.axial_friction,
                normal: &self.normal,
                any: &self.acc[(g + slot::RADIUS_ANY_MAX) * lanes..][..lanes],
                pen: &self.acc[(g + slot::PENETRATION_MAX) * lanes..][..lanes],
                cells: t.cells,
                lanes,
            };
            let [full, quarter] = tiers(lanes);
            for l0 in (0..full).step_by(BLOCK) {
                rod_sums_block::<R, BLOCK>(&rows, l0, &mut self.rod_sums);
            }
            for l0 in (full..quarter).step_by(BLOCK / 4) {
                rod_sums_block::<R, { BLOCK / 4 }>(&rows, l0, &mut self.rod_sums);
            }
            for l0 in quarter..lanes {
                rod_sums_block::<R, 1>(&rows, l0, &mut self.rod_sums);
            }
        }
        // Then slot by slot over all lanes (unit stride: an accumulator's lanes are one row), per
        // lane the operations of the WGSL's `observe` in its order. A diverged lane keeps every
        // accumulator as it was. The accumulators are out of the batch while they are written,
        // so that the derived quantities can read the rest of it.
        let mut acc = std::mem::take(&mut self.acc);
        let derived = self.derived();
        let (point_acc, global_acc) = acc.split_at_mut(g * lanes);
        let global: [&mut [R]; slot::GLOBAL] = {
            let mut rows = global_acc.chunks_exact_mut(lanes);
            std::array::from_fn(|_| rows.next().expect("a global slot's row"))
        };
        let [any_row, pen_row, speed_mean, speed_m2, speed_min, bounce, friction_mean, normal_mean, bit_x, bit_z, tilt_x, tilt_z, diverged, speed_mean_lost, speed_m2_lost, friction_mean_lost, normal_mean_lost, bit_x_lost, bit_z_lost, tilt_x_lost, tilt_z_lost] =
            global;
        let dead = |l: usize| diverged[l] > R::zero();
        let one = R::one();
        for (p, m) in t.measure.iter().enumerate() {
            let rows =
                &mut point_acc[p * slot::PER_POINT * lanes..(p + 1) * slot::PER_POINT * lanes];
            let [r_max, r_mean, r_m2, a_peak, a_last, a_cross, impacts, c_steps, in_contact, n_peak, r_mean_lost, r_m2_lost]: [&mut [R]; slot::PER_POINT] = {
                let mut it = rows.chunks_exact_mut(lanes);
                std::array::from_fn(|_| it.next().expect("a point slot's row"))
            };
            for l in 0..lanes {
                let keep = dead(l);
                let (x, dz) = derived.lateral_offset(l, m);
                let radius = (x * x + dz * dz).sqrt();
                let v = derived.axial_vibration(l, s_dot, m);
                let fn_ = self.normal[m.nearest * lanes + l];
                let pick = |new: R, old: R| if keep { old } else { new };
                r_max[l] = pick(r_max[l].max(radius), r_max[l]);
                let mean = r_mean[l];
                let delta = radius - mean;
                let (mean_new, mean_lost) = compensated_add(mean, r_mean_lost[l], delta / count);
                let (m2_new, m2_lost) =
                    compensated_add(r_m2[l], r_m2_lost[l], delta * (radius - mean_new));
                r_mean[l] = pick(mean_new, mean);
                r_mean_lost[l] = pick(mean_lost, r_mean_lost[l]);
                r_m2[l] = pick(m2_new, r_m2[l]);
                r_m2_lost[l] = pick(m2_lost, r_m2_lost[l]);
                a_peak[l] = pick(a_peak[l].max(v.abs()), a_peak[l]);
                // Zero crossings of the vibration velocity (its mean is zero: see
                // PointObservables::axial_frequency_hz).
                let last = a_last[l];
                let crossed = count > one && v * last < R::zero();
                a_cross[l] = if crossed && !keep {
                    a_cross[l] + one
                } else {
                    a_cross[l]
                };
                a_last[l] = pick(v, last);
                let touching = fn_ > R::zero();
                let was = in_contact[l] > R::zero();
                // The first observed step sets the contact state without counting: a node
                // resting on the wall when observation starts has not hit it.
                let hit = touching && !was && count > one;
                impacts[l] = if hit && !keep {
                    impacts[l] + one
                } else {
                    impacts[l]
                };
                c_steps[l] = if touching && !keep {
                    c_steps[l] + one
                } else {
                    c_steps[l]
                };
                in_contact[l] = pick(if touching { one } else { R::zero() }, in_contact[l]);
                n_peak[l] = pick(n_peak[l].max(fn_), n_peak[l]);
            }
        }
        let [any, pen, friction, normal] = &self.rod_sums;
        for l in 0..lanes {
            if dead(l) {
                continue;
            }
            any_row[l] = any[l];
            pen_row[l] = pen[l];
            let ratio = derived.bit_speed_ratio(l, d);
            let mean = speed_mean[l];
            let delta = ratio - mean;
            let mean_new;
            (mean_new, speed_mean_lost[l]) =
                compensated_add(mean, speed_mean_lost[l], delta / count);
            speed_mean[l] = mean_new;
            (speed_m2[l], speed_m2_lost[l]) =
                compensated_add(speed_m2[l], speed_m2_lost[l], delta * (ratio - mean_new));
            speed_min[l] = speed_min[l].min(ratio);
            if self.bouncing[l] {
                bounce[l] = bounce[l] + one;
            }
            // A running mean, compensated: mean += (x − mean)/count.
            let running = |mean: &mut R, lost: &mut R, x: R| {
                (*mean, *lost) = compensated_add(*mean, *lost, (x - *mean) / count);
            };
            running(
                &mut friction_mean[l],
                &mut friction_mean_lost[l],
                friction[l],
            );
            running(&mut normal_mean[l], &mut normal_mean_lost[l], normal[l]);
            let bit_w = 2 * (t.nodes - 1) * lanes + l;
            let (x, z) = (derived.x, derived.z);
            running(&mut bit_x[l], &mut bit_x_lost[l], x[bit_w]);
            running(&mut bit_z[l], &mut bit_z_lost[l], z[bit_w]);
            running(&mut tilt_x[l], &mut tilt_x_lost[l], x[bit_w + lanes]);
            running(&mut tilt_z[l], &mut tilt_z_lost[l], z[bit_w + lanes]);
        }
        self.acc = acc;
    }

    /// The observables of every lane so far.
    pub fn observables(&self) -> Vec<Observables> {
        let t = self.tables;
        let points = t.measure.len();
        let observed = self.step.saturating_sub(t.settle_steps);
        let n_slots = observe::slots(points);
        (0..self.lanes)
            .map(|l| {
                let acc: Vec<f64> = (0..n_slots)
                    .map(|s| self.acc[s * self.lanes + l].f64())
                    .collect();
                observe::finish(&acc, points, observed, t.params.dt_s)
            })
            .collect()
    }

    /// Lane 0's state now, as `timeseries.csv` samples it (WGSL `record_sample`): each measure
    /// point's absolute (x, z), its radius about the static position and its axial vibration
    /// velocity, and the bit speed ratio.
    pub fn sample(&self) -> Sample {
        let t = self.tables;
        let d = t.drive(self.step);
        let s_dot = r::<R>(d.s_dot);
        let points = t
            .measure
            .iter()
            .map(|m| {
                let (x, dz) = self.derived().lateral_offset(0, m);
                let (i0, i1) = (2 * m.node * self.lanes, 2 * (m.node + 1) * self.lanes);
                let (z0, z1) = (self.static_lateral[i0], self.static_lateral[i1]);
                let z = z0 + R::of(m.weight) * (z1 - z0) + dz;
                let radius = (x * x + dz * dz).sqrt();
                [x, z, radius, self.derived().axial_vibration(0, s_dot, m)].map(Real::f64)
            })
            .collect();
        Sample {
            time_s: self.step as f64 * t.params.dt_s,
            points,
            bit_speed_ratio: self.bit_speed_ratio_now(0),
        }
    }

    /// Lane `l`'s bit angular speed over Ω at the last step.
    pub fn bit_speed_ratio_now(&self, l: usize) -> f64 {
        self.derived()
            .bit_speed_ratio(l, &self.tables.drive(self.step))
            .f64()
    }
}

/// What the rod-wide maxima and sums read: the new lateral displacements, this step's contact
/// rows and worst penetration, and the running maxima so far.
struct RodRows<'a, R> {
    x: &'a [R],
    z: &'a [R],
    worst_penetration: &'a [R],
    friction: &'a [R],
    normal: &'a [R],
    any: &'a [R],
    pen: &'a [R],
    cells: usize,
    lanes: usize,
}

/// The rod-wide [radius max, penetration max, friction sum, normal sum] of lanes l0..l0 + W.
#[inline(always)]
fn rod_sums_block<R: Real, const W: usize>(rows: &RodRows<R>, l0: usize, out: &mut [Vec<R>; 4]) {
    let lanes = rows.lanes;
    let block = |v: &[R], row: usize| -> [R; W] {
        v[row * lanes + l0..][..W]
            .try_into()
            .expect("a block of W lanes")
    };
    let mut any: [R; W] = rows.any[l0..][..W].try_into().expect("W lanes");
    // The step's worst penetration is the cells' maximum (a NaN never counts: it diverged).
    let worst: [R; W] = rows.worst_penetration[l0..][..W]
        .try_into()
        .expect("W lanes");
    let mut pen: [R; W] = rows.pen[l0..][..W].try_into().expect("W lanes");
    for l in 0..W {
        pen[l] = pen[l].max(worst[l]);
    }
    let mut friction = [R::zero(); W];
    let mut normal = [R::zero(); W];
    for i in 0..rows.cells {
        let (x, z) = (block(rows.x, 2 * i), block(rows.z, 2 * i));
        let (fa, fn_) = (block(rows.friction, i), block(rows.normal, i));
        for l in 0..W {
            any[l] = any[l].max((x[l] * x[l] + z[l] * z[l]).sqrt());
            friction[l] = friction[l] - fa[l];
            normal[l] = normal[l] + fn_[l];
        }
    }
    for (k, v) in [any, pen, friction, normal].iter().enumerate() {
        out[k][l0..l0 + W].copy_from_slice(v);
    }
}
