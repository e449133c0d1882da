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

/// `$block::<R, W>($input, l0, $out)` over a row of `lanes` lanes: full blocks of `BLOCK`, then
/// quarter blocks, then the rest a lane at a time (`tiers`); every lane sees the same operations
/// whatever its block.
macro_rules! in_blocks {
    ($lanes:expr, $block:ident, $input:expr, $out:expr) => {{
        let lanes = $lanes;
        let [full, quarter] = tiers(lanes);
        for l0 in (0..full).step_by(BLOCK) {
            $block::<R, BLOCK>($input, l0, $out);
        }
        for l0 in (full..quarter).step_by(BLOCK / 4) {
            $block::<R, { BLOCK / 4 }>($input, l0, $out);
        }
        for l0 in quarter..lanes {
            $block::<R, 1>($input, l0, $out);
        }
    }};
}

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

/// Lanes at..at + W of a lane-major row, as a block.
#[inline(always)]
fn block<R: Copy, const W: usize>(row: &[R], at: usize) -> [R; W] {
    row[at..at + W].try_into().expect("a block of W lanes")
}

/// Lanes at i0.. and i1.. of a row interpolated at `wt` (a function, not a closure: the closure
/// was compiled out of line, without the caller's vector unit).
#[inline(always)]
fn lerp<R: Real, const W: usize>(row: &[R], i0: usize, i1: usize, wt: R) -> [R; W] {
    let (mut a, b): ([R; W], [R; W]) = (block(row, i0), block(row, i1));
    for l in 0..W {
        a[l] = a[l] + wt * (b[l] - a[l]);
    }
    a
}

/// Lanes at..at + W of each of K rows. A loop, not `from_fn` or `map`: their closures were
/// compiled as functions of their own, without the caller's vector unit.
#[inline(always)]
fn blocks<R: Real, const W: usize, const K: usize>(
    rows: &[impl std::ops::Deref<Target = [R]>; K],
    at: usize,
) -> [[R; W]; K] {
    let mut out = [[R::zero(); W]; K];
    for k in 0..K {
        out[k] = block(&rows[k], at);
    }
    out
}

impl<R: Real> Derived<'_, R> {
    /// Lanes l0..l0 + W's lateral (x, z) offsets from their static positions at measure point
    /// `m` (WGSL `lateral_offset`, a lane at a time).
    #[inline(always)]
    fn lateral_offset<const W: usize>(&self, l0: usize, m: &MeasurePoint) -> ([R; W], [R; W]) {
        let (i0, i1) = (
            2 * m.node * self.lanes + l0,
            2 * (m.node + 1) * self.lanes + l0,
        );
        let wt = R::of(m.weight);
        (lerp(self.x, i0, i1, wt), lerp(self.z, i0, i1, wt))
    }

    /// Lanes l0..l0 + W's axial vibration velocities at measure point `m`: the physical speed
    /// less the nominal feed (WGSL `axial_vibration`).
    #[inline(always)]
    fn axial_vibration<const W: usize>(&self, l0: usize, s_dot: R, m: &MeasurePoint) -> [R; W] {
        let t = self.tables;
        let (j0, j1) = (m.node * self.lanes + l0, (m.node + 1) * self.lanes + l0);
        let (w0, a, b): ([R; W], [R; W], [R; W]) = (
            block(self.bit_weight, l0),
            block(self.v_axial, j0),
            block(self.v_axial, j1),
        );
        let (g0, g1, wt) = (
            t.axial_green[m.node],
            t.axial_green[m.node + 1],
            R::of(m.weight),
        );
        let mut v = [R::zero(); W];
        for l in 0..W {
            let v0 = a[l] - s_dot * w0[l] * g0;
            let v1 = b[l] - s_dot * w0[l] * g1;
            v[l] = v0 + wt * (v1 - v0);
        }
        v
    }

    /// Lanes l0..l0 + W's bit angular speeds over Ω (WGSL `bit_speed_ratio`).
    #[inline(always)]
    fn bit_speed_ratio<const W: usize>(&self, l0: usize, d: &DriveState) -> [R; W] {
        let t = self.tables;
        let bit = t.nodes - 1;
        let spin: [R; W] = block(self.v_torsion, bit * self.lanes + l0);
        let torque: [R; W] = block(self.bit_torque, l0);
        let mut ratio = [R::zero(); W];
        for l in 0..W {
            let omega_bit = r::<R>(d.s) * t.omega
                - r::<R>(d.s_dot) * torque[l] * t.torsion_green[bit]
                + spin[l];
            ratio[l] = omega_bit / t.omega;
        }
        ratio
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
        crate::simd::widest(
            #[inline(always)]
            || self.observe_in_width(d, count),
        );
    }

    /// `observe`'s work, inlined into the widest vector unit's copy.
    #[inline(always)]
    fn observe_in_width(&mut self, d: &DriveState, count: f64) {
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
            in_blocks!(lanes, rod_sums_block, &rows, &mut self.rod_sums);
        }
        // Then slot by slot over all lanes (unit stride: an accumulator's lanes are one row), per
        // lane the operations of the WGSL's `observe` in its order. A diverged lane keeps every
        // accumulator as it was. The accumulators are out of the batch while they are written,
        // so that the derived quantities can read the rest of it.
        let mut acc = std::mem::take(&mut self.acc);
        let derived = self.derived();
        let (point_acc, global_acc) = acc.split_at_mut(g * lanes);
        let mut global: [&mut [R]; slot::GLOBAL] = {
            let mut rows = global_acc.chunks_exact_mut(lanes);
            std::array::from_fn(|_| rows.next().expect("a global slot's row"))
        };
        for (p, m) in t.measure.iter().enumerate() {
            let rows =
                &mut point_acc[p * slot::PER_POINT * lanes..(p + 1) * slot::PER_POINT * lanes];
            let mut point_rows: [&mut [R]; slot::PER_POINT] = {
                let mut it = rows.chunks_exact_mut(lanes);
                std::array::from_fn(|_| it.next().expect("a point slot's row"))
            };
            let inputs = PointInputs {
                derived: &derived,
                point: m,
                normal: &self.normal[m.nearest * lanes..(m.nearest + 1) * lanes],
                diverged: &global[slot::DIVERGED_STEP][..],
                s_dot,
                count,
            };
            in_blocks!(lanes, point_block, &inputs, &mut point_rows);
        }
        let inputs = GlobalInputs {
            derived: &derived,
            rod_sums: &self.rod_sums,
            bouncing: &self.bouncing,
            drive: d,
            count,
        };
        in_blocks!(lanes, global_block, &inputs, &mut global);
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
                let ([x], [dz]) = self.derived().lateral_offset::<1>(0, m);
                let (i0, i1) = (2 * m.node * self.lanes, 2 * (m.node + 1) * self.lanes);
                let (z0, z1) = (self.static_lateral[i0], self.static_lateral[i1]);
                let z = z0 + R::of(m.weight) * (z1 - z0) + dz;
                let radius = (x * x + dz * dz).sqrt();
                let [v] = self.derived().axial_vibration::<1>(0, s_dot, m);
                [x, z, radius, v].map(Real::f64)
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
        let [ratio] = self
            .derived()
            .bit_speed_ratio::<1>(l, &self.tables.drive(self.step));
        ratio.f64()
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
    let row_block = |v: &[R], row: usize| -> [R; W] { block(v, row * lanes + l0) };
    let mut any: [R; W] = block(rows.any, l0);
    // The step's worst penetration is the cells' maximum (a NaN never counts: it diverged).
    let worst: [R; W] = block(rows.worst_penetration, l0);
    let mut pen: [R; W] = block(rows.pen, l0);
    for l in 0..W {
        pen[l] = pen[l].max(worst[l]);
    }
    let mut friction = [R::zero(); W];
    let mut normal = [R::zero(); W];
    // The largest radius is the square root of the largest square, the same bits as the largest
    // of the roots (a correctly rounded root is monotone), for one root per lane, not per cell.
    let mut largest_square = [R::zero(); W];
    for i in 0..rows.cells {
        let (x, z) = (row_block(rows.x, 2 * i), row_block(rows.z, 2 * i));
        let (fa, fn_) = (row_block(rows.friction, i), row_block(rows.normal, i));
        for l in 0..W {
            largest_square[l] = largest_square[l].max(x[l] * x[l] + z[l] * z[l]);
            friction[l] = friction[l] - fa[l];
            normal[l] = normal[l] + fn_[l];
        }
    }
    for l in 0..W {
        any[l] = any[l].max(largest_square[l].sqrt());
    }
    for (k, v) in [any, pen, friction, normal].iter().enumerate() {
        out[k][l0..l0 + W].copy_from_slice(v);
    }
}

/// What a measure point's accumulators read: the derived quantities' rows, the nearest node's
/// normal forces, which lanes diverged, and the step's drive and count.
struct PointInputs<'a, R> {
    derived: &'a Derived<'a, R>,
    point: &'a MeasurePoint,
    normal: &'a [R],
    diverged: &'a [R],
    s_dot: R,
    count: R,
}

/// A measure point's accumulators (`slot` order) for lanes l0..l0 + W, a block at a time so that
/// the lanes vectorise: per lane the operations of the WGSL's `observe` in its order. A diverged
/// lane keeps every accumulator as it was.
#[inline(always)]
fn point_block<R: Real, const W: usize>(
    c: &PointInputs<R>,
    l0: usize,
    acc: &mut [&mut [R]; slot::PER_POINT],
) {
    let one = R::one();
    let count = c.count;
    let mut a = blocks::<R, W, { slot::PER_POINT }>(acc, l0);
    let [r_max, r_mean, r_m2, a_peak, a_last, a_cross, impacts, c_steps, in_contact, n_peak, r_mean_lost, r_m2_lost] =
        &mut a;
    // Every input row as a block first: indexing the rows lane by lane inside the loops kept
    // them scalar.
    let (x, dz) = c.derived.lateral_offset::<W>(l0, c.point);
    let v = c.derived.axial_vibration::<W>(l0, c.s_dot, c.point);
    let (normal, diverged): ([R; W], [R; W]) = (block(c.normal, l0), block(c.diverged, l0));
    let mut radius = [R::zero(); W];
    for l in 0..W {
        radius[l] = (x[l] * x[l] + dz[l] * dz[l]).sqrt();
    }
    // One loop per accumulator group, each over the lanes alone (one loop for all of them
    // stayed scalar). A diverged lane keeps every accumulator: `pick`.
    let pick = |l: usize, new: R, old: R| if diverged[l] > R::zero() { old } else { new };
    for l in 0..W {
        r_max[l] = pick(l, r_max[l].max(radius[l]), r_max[l]);
    }
    for l in 0..W {
        let mean = r_mean[l];
        let delta = radius[l] - mean;
        let (mean_new, mean_lost) = compensated_add(mean, r_mean_lost[l], delta / count);
        let (m2_new, m2_lost) =
            compensated_add(r_m2[l], r_m2_lost[l], delta * (radius[l] - mean_new));
        r_mean[l] = pick(l, mean_new, mean);
        r_mean_lost[l] = pick(l, mean_lost, r_mean_lost[l]);
        r_m2[l] = pick(l, m2_new, r_m2[l]);
        r_m2_lost[l] = pick(l, m2_lost, r_m2_lost[l]);
    }
    for l in 0..W {
        a_peak[l] = pick(l, a_peak[l].max(v[l].abs()), a_peak[l]);
    }
    // Zero crossings of the vibration velocity (its mean is zero: see
    // PointObservables::axial_frequency_hz).
    let counting = count > one;
    for l in 0..W {
        let last = a_last[l];
        let crossed = counting && v[l] * last < R::zero();
        a_cross[l] = pick(
            l,
            if crossed {
                a_cross[l] + one
            } else {
                a_cross[l]
            },
            a_cross[l],
        );
        a_last[l] = pick(l, v[l], last);
    }
    // The first observed step sets the contact state without counting: a node resting on the
    // wall when observation starts has not hit it.
    for l in 0..W {
        let touching = normal[l] > R::zero();
        let was = in_contact[l] > R::zero();
        let hit = touching && !was && counting;
        impacts[l] = pick(
            l,
            if hit { impacts[l] + one } else { impacts[l] },
            impacts[l],
        );
        c_steps[l] = pick(
            l,
            if touching {
                c_steps[l] + one
            } else {
                c_steps[l]
            },
            c_steps[l],
        );
        in_contact[l] = pick(l, if touching { one } else { R::zero() }, in_contact[l]);
    }
    for l in 0..W {
        n_peak[l] = pick(l, n_peak[l].max(normal[l]), n_peak[l]);
    }
    for (row, block) in acc.iter_mut().zip(&a) {
        row[l0..l0 + W].copy_from_slice(block);
    }
}

/// What the rod-wide and bit accumulators read.
struct GlobalInputs<'a, R> {
    derived: &'a Derived<'a, R>,
    rod_sums: &'a [Vec<R>; 4],
    bouncing: &'a [bool],
    drive: &'a DriveState,
    count: R,
}

/// The rod-wide and bit accumulators (`slot`'s global order) for lanes l0..l0 + W, a block at a
/// time: per lane the operations of the WGSL's `observe` in its order. A diverged lane keeps
/// every accumulator as it was.
#[inline(always)]
fn global_block<R: Real, const W: usize>(
    c: &GlobalInputs<R>,
    l0: usize,
    acc: &mut [&mut [R]; slot::GLOBAL],
) {
    let count = c.count;
    let old = blocks::<R, W, { slot::GLOBAL }>(acc, l0);
    let mut new = old;
    let derived = c.derived;
    let lanes = derived.lanes;
    // Every input row as a block first (indexing the rows lane by lane kept the loops scalar),
    // then one loop per accumulator group.
    let [any, pen, friction, normal] = blocks::<R, W, 4>(c.rod_sums, l0);
    let bouncing: [bool; W] = block(c.bouncing, l0);
    let ratio = derived.bit_speed_ratio::<W>(l0, c.drive);
    let bit_w = 2 * (derived.tables.nodes - 1) * lanes + l0;
    let (x, z) = (derived.x, derived.z);
    let bit_rows = [
        block(x, bit_w),
        block(z, bit_w),
        block(x, bit_w + lanes),
        block(z, bit_w + lanes),
    ];
    new[slot::RADIUS_ANY_MAX] = any;
    new[slot::PENETRATION_MAX] = pen;
    for l in 0..W {
        let mean = old[slot::SPEED_MEAN][l];
        let delta = ratio[l] - mean;
        let mean_new;
        (mean_new, new[slot::SPEED_MEAN_LOST][l]) =
            compensated_add(mean, old[slot::SPEED_MEAN_LOST][l], delta / count);
        new[slot::SPEED_MEAN][l] = mean_new;
        (new[slot::SPEED_M2][l], new[slot::SPEED_M2_LOST][l]) = compensated_add(
            old[slot::SPEED_M2][l],
            old[slot::SPEED_M2_LOST][l],
            delta * (ratio[l] - mean_new),
        );
    }
    for l in 0..W {
        new[slot::SPEED_MIN][l] = old[slot::SPEED_MIN][l].min(ratio[l]);
    }
    for l in 0..W {
        if bouncing[l] {
            new[slot::BOUNCE_STEPS][l] = old[slot::BOUNCE_STEPS][l] + R::one();
        }
    }
    // Running means, compensated: mean += (x − mean)/count.
    let runnings = [
        (slot::FRICTION_MEAN, slot::FRICTION_MEAN_LOST, friction),
        (slot::NORMAL_SUM_MEAN, slot::NORMAL_SUM_MEAN_LOST, normal),
        (
            slot::BIT_OFFSET_X_MEAN,
            slot::BIT_OFFSET_X_MEAN_LOST,
            bit_rows[0],
        ),
        (
            slot::BIT_OFFSET_Z_MEAN,
            slot::BIT_OFFSET_Z_MEAN_LOST,
            bit_rows[1],
        ),
        (
            slot::BIT_TILT_X_MEAN,
            slot::BIT_TILT_X_MEAN_LOST,
            bit_rows[2],
        ),
        (
            slot::BIT_TILT_Z_MEAN,
            slot::BIT_TILT_Z_MEAN_LOST,
            bit_rows[3],
        ),
    ];
    for (mean, lost, value) in runnings {
        for l in 0..W {
            (new[mean][l], new[lost][l]) = compensated_add(
                old[mean][l],
                old[lost][l],
                (value[l] - old[mean][l]) / count,
            );
        }
    }
    let mut dead = [false; W];
    for l in 0..W {
        dead[l] = old[slot::DIVERGED_STEP][l] > R::zero();
    }
    for k in 0..slot::GLOBAL {
        for l in 0..W {
            if dead[l] {
                new[k][l] = old[k][l];
            }
        }
        acc[k][l0..l0 + W].copy_from_slice(&new[k]);
    }
}
