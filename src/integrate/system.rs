//! One implicit step of one linear system (chain or beam plane) for every lane, in increment
//! form, and the scheme's predictor. Shared by the batch step and the integrator's own tests.

use crate::integrate::effective::SystemTables;
use crate::integrate::scheme::Integrator;
use crate::lanes::{Lanes, Scalars};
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

/// Adds δ (all lanes) to DOF `i`'s newest increment, after `integrate_system`: the state the
/// step would have reached with A⁻¹·f more (Houbolt: u[n+1] and Δ[n+1]; Newmark: u, and v and a
/// by their linear dependence on the increment, 2/Δt and 4/Δt²).
#[inline(always)]
pub fn add_increment<R: Real>(
    hist: &mut History<R>,
    i: usize,
    lanes: usize,
    delta: &[R],
    scheme: Scheme<R>,
) {
    let at = i * lanes..(i + 1) * lanes;
    let [u, b, c] = &mut hist.h;
    let (u, b, c) = (&mut u[at.clone()], &mut b[at.clone()], &mut c[at]);
    match scheme.integrator {
        Integrator::Houbolt => {
            for l in 0..lanes {
                u[l] = u[l] + delta[l];
                b[l] = b[l] + delta[l];
            }
        }
        Integrator::Newmark => {
            let (dv, da) = (
                r::<R>(2.0) / scheme.dt,
                r::<R>(4.0) / (scheme.dt * scheme.dt),
            );
            for l in 0..lanes {
                u[l] = u[l] + delta[l];
                b[l] = b[l] + dv * delta[l];
                c[l] = c[l] + da * delta[l];
            }
        }
    }
}

/// The predictor's increment Δₚ = uₚ − u[n] from a DOF's history values (b, c) = (Δ[n], Δ[n−1])
/// under Houbolt, (v, a) under Newmark (`Form::predicted_increment`): one lane's, or a block's.
#[inline(always)]
pub fn predicted_increment<R: Real, V: Lanes<R>>(b: V, c: V, integ: Integrator, dt: R) -> V {
    let dt = V::splat(dt);
    match integ {
        Integrator::Houbolt => all::<R, V>(2.0) * b - c,
        Integrator::Newmark => dt * b + all::<R, V>(0.5) * dt * dt * c,
    }
}

/// One implicit step of one system in increment form, for every lane: solves A·Δ = r for the
/// increment Δ = u[n+1] − u[n], so that f32 never subtracts two nearly equal displacements.
/// Writes the velocity at t[n+1] of every DOF into `velocity` where one is asked for. `force`
/// holds a row for every `force.every`-th DOF, the others' forces being zero (the beam's
/// rotations take no load, so its force rows are the displacements' only).
///
/// Houbolt, slots (u[n], Δ[n], Δ[n−1]):
///   r = F − K·(u[n] − c/Δt·(7/6·Δ[n] − 1/3·Δ[n−1])) + M/Δt²·(3Δ[n] − Δ[n−1]),
///   v[n+1] = (11Δ − 7Δ[n] + 2Δ[n−1])/(6Δt).
/// Newmark, slots (u, v, a): r = F − K·(u − c·v) + M·(4v/Δt + a).
///
/// Two sweeps over the DOFs, not seven passes: the forward sweep forms each row's right-hand
/// side, its K·x product and its forward substitution in one go from a sliding window of the
/// rows it needs, and stores only the pivoted row z = D⁻¹·L⁻¹·r in `pivoted`; the backward sweep
/// finishes the solve and updates the history. Houbolt's history rotates instead of being copied:
/// the new increment is written over Δ[n−1] and the two increment slots swap (`History::h`
/// stays in logical order), so Δ[n] is never rewritten. The windows hold a block of lanes
/// (`lanes::Lanes`) in registers (or L1), so per DOF and lane the sweeps read the history in the
/// forward sweep, u[n] (and the increments where a velocity is asked for) in the backward one,
/// the force and `pivoted` rows, and nothing else (backend/traffic.rs counts it). Each entry
/// sees the same operations in the same order as `BandedOperator::mul_add_lanes` then
/// `BandedFactor::solve_lanes_last`, so the result is the same to the bit (tests/fused_sweep.rs)
/// and the WGSL twin's `integrate_system` agrees.
#[allow(clippy::too_many_arguments)]
pub fn integrate_system<R: Real>(
    hist: &mut History<R>,
    sys: &SystemTables<R>,
    force: ForceRows<R>,
    pivoted: &mut Vec<R>,
    outputs: StepOutputs<R>,
    last_damper: Option<(&[R], &[R])>,
    lane_dampers: Option<LaneDampers<R>>,
    scheme: Scheme<R>,
    lanes: usize,
) {
    let StepOutputs {
        velocity,
        increments,
    } = outputs;
    // One scratch for every system: grown to the largest, never shrunk (a regrowth would
    // rewrite its tail every step).
    let len = sys.mass.len() * lanes;
    let grow = |v: &mut Vec<R>| {
        if v.len() < len {
            v.resize(len, R::zero());
        }
    };
    grow(pivoted);
    let pivoted = &mut pivoted[..len];
    let lane_dampers = lane_dampers.map(|d| {
        assert_eq!(
            sys.factor.bandwidth, 1,
            "per-lane pivots are for the tridiagonal chains"
        );
        grow(d.inv_pivot);
        (d.diagonal, &mut d.inv_pivot[..len])
    });
    let rows = Rows {
        hist: hist.h.each_mut().map(|v| &mut v[..]),
        force,
        pivoted,
        velocity,
        increments,
        last_damper,
        lane_dampers,
        lanes,
    };
    let rotated = crate::simd::widest(
        #[inline(always)]
        || match scheme.integrator {
            Integrator::Houbolt => by_bandwidth(&HouboltForm::new(scheme), sys, rows),
            Integrator::Newmark => by_bandwidth(&NewmarkForm::new(scheme), sys, rows),
        },
    );
    if rotated {
        // The new increment was written over Δ[n−1]: the two increment slots swap roles.
        hist.h.swap(1, 2);
    }
}

/// What a step writes besides the history, where asked: per DOF and lane the velocity at n+1
/// and the increment Δ = u[n+1] − u[n] (which Newmark's history does not keep).
pub struct StepOutputs<'a, R> {
    pub velocity: Option<&'a mut [R]>,
    pub increments: Option<&'a mut [R]>,
}

/// Dampers that differ per lane on a chain's diagonal: the linearised wall friction, whose slope
/// c = −∂F/∂v at the predicted state is taken implicitly, F(v[n+1]) ≈ F(vₚ) − c·(v[n+1] − vₚ).
/// `diagonal` holds e = c·(the scheme's damper coefficient) per DOF and lane; the sweep adds e to
/// the lane's pivot and e·Δₚ to its right-hand side (v[n+1] − vₚ is the coefficient times
/// Δ − Δₚ under either scheme), so each lane's matrix is factored anew in the forward sweep, a
/// tridiagonal LDLᵀ with one reciprocal per DOF. `inv_pivot` is its scratch (the inverse pivots
/// the backward sweep reads).
pub struct LaneDampers<'a, R> {
    pub diagonal: &'a [R],
    pub inv_pivot: &'a mut Vec<R>,
}

/// A system's force rows: one for every `every`-th DOF, lane-major.
#[derive(Clone, Copy)]
pub struct ForceRows<'a, R> {
    pub rows: &'a [R],
    pub every: usize,
}

/// Lanes one block of the sweeps holds in its windows. Measured on the 2-core Xeon (40 cells,
/// 10 000 instances, default SSE2 target): see docs/PERFORMANCE.md.
pub const BLOCK: usize = 16;

/// Lanes per block of the sweeps under AVX-512: four vectors of 16 lanes (`lanes::F32x64` for
/// f32), so that four independent lanes' chains of dependent multiply-adds are in flight at each
/// DOF (one 16-lane vector left the FMA units waiting on each result). AVX2 and SSE2 already hold `BLOCK` lanes in
/// two and four vectors, and wider blocks ran slower there (docs/PERFORMANCE.md).
pub const WIDE_BLOCK: usize = 64;

/// Lanes per full block of the sweeps on this CPU's vector unit.
pub fn sweep_block_lanes() -> usize {
    if crate::simd::chosen_width() == crate::simd::Width::Avx512 {
        WIDE_BLOCK
    } else {
        BLOCK
    }
}

/// The widest half-bandwidth the sweeps' windows hold (the beam's is 3, the chains' 1).
pub const MAX_BANDWIDTH: usize = 3;
/// The sweeps' rings of DOF rows: a power of two (an index is a mask) covering a window of
/// 2·MAX_BANDWIDTH + 1 DOFs.
const RING: usize = (2 * MAX_BANDWIDTH + 1).next_power_of_two();

/// What a scheme contributes to the sweeps: a DOF's right-hand side and K-operand from its
/// history, the bit damper's history term, and the update from the increment. Each is written
/// once over a block of lanes `V`, so that every kind of block computes the same operations.
trait Form<R: Real> {
    /// Whether the update's third slot is the second's old value, so that the slots rotate.
    const ROTATES: bool;
    /// (right-hand side without K·x, the vector K multiplies) of a DOF.
    fn entry<V: Lanes<R>>(&self, mass: V, force: V, h: [V; 3]) -> (V, V);
    /// The history part of −c_bit·v[n+1] at the bit.
    fn damper<V: Lanes<R>>(&self, damper: V, h: [V; 3]) -> V;
    /// (v[n+1], new history) from the increment Δ.
    fn update<V: Lanes<R>>(&self, h: [V; 3], d: V) -> (V, [V; 3]);
    /// The predictor's increment Δₚ = uₚ − u[n], about which a lane's linearised damper acts.
    fn predicted_increment<V: Lanes<R>>(&self, h: [V; 3]) -> V;
}

/// A constant in every lane.
#[inline(always)]
fn all<R: Real, V: Lanes<R>>(x: f64) -> V {
    V::splat(r::<R>(x))
}

struct HouboltForm<R> {
    dt: R,
    inv_dt2: R,
    c_dt: R,
    inv_6dt: R,
}

impl<R: Real> HouboltForm<R> {
    fn new(s: Scheme<R>) -> Self {
        HouboltForm {
            dt: s.dt,
            inv_dt2: R::one() / (s.dt * s.dt),
            c_dt: s.damping / s.dt,
            inv_6dt: R::one() / (r::<R>(6.0) * s.dt),
        }
    }
}

impl<R: Real> Form<R> for HouboltForm<R> {
    const ROTATES: bool = true;

    #[inline(always)]
    fn entry<V: Lanes<R>>(&self, mass: V, force: V, [u, d1, d2]: [V; 3]) -> (V, V) {
        let m = mass * V::splat(self.inv_dt2);
        (
            force + m * (all::<R, V>(3.0) * d1 - d2),
            u - V::splat(self.c_dt) * (all::<R, V>(7.0 / 6.0) * d1 - d2 / all::<R, V>(3.0)),
        )
    }

    #[inline(always)]
    fn damper<V: Lanes<R>>(&self, damper: V, [_, d1, d2]: [V; 3]) -> V {
        // −c·v[n+1]: its 11Δ/(6Δt) part sits in the pivot, the history part here.
        damper * (all::<R, V>(7.0) * d1 - all::<R, V>(2.0) * d2) * V::splat(self.inv_6dt)
    }

    #[inline(always)]
    fn update<V: Lanes<R>>(&self, [u, d1, d2]: [V; 3], d: V) -> (V, [V; 3]) {
        let v = (all::<R, V>(11.0) * d - all::<R, V>(7.0) * d1 + all::<R, V>(2.0) * d2)
            * V::splat(self.inv_6dt);
        (v, [u + d, d, d1])
    }

    #[inline(always)]
    fn predicted_increment<V: Lanes<R>>(&self, [_, d1, d2]: [V; 3]) -> V {
        predicted_increment(d1, d2, Integrator::Houbolt, self.dt)
    }
}

struct NewmarkForm<R> {
    dt: R,
    a0: R,
    a1: R,
    damping: R,
}

impl<R: Real> NewmarkForm<R> {
    fn new(s: Scheme<R>) -> Self {
        NewmarkForm {
            dt: s.dt,
            a0: r::<R>(4.0) / (s.dt * s.dt),
            a1: r::<R>(4.0) / s.dt,
            damping: s.damping,
        }
    }
}

impl<R: Real> Form<R> for NewmarkForm<R> {
    const ROTATES: bool = false;

    #[inline(always)]
    fn entry<V: Lanes<R>>(&self, mass: V, force: V, [u, v, a]: [V; 3]) -> (V, V) {
        (
            force + mass * (V::splat(self.a1) * v + a),
            u - V::splat(self.damping) * v,
        )
    }

    #[inline(always)]
    fn damper<V: Lanes<R>>(&self, damper: V, [_, v, _]: [V; 3]) -> V {
        // −c·v[n+1] = −c·(2Δ/Δt − v): 2c/Δt sits in the pivot, c·v here.
        damper * v
    }

    #[inline(always)]
    fn update<V: Lanes<R>>(&self, [u, v, a]: [V; 3], d: V) -> (V, [V; 3]) {
        let a_new = V::splat(self.a0) * (d - V::splat(self.dt) * v) - a;
        let v_new = v + all::<R, V>(0.5) * V::splat(self.dt) * (a + a_new);
        (v_new, [u + d, v_new, a_new])
    }

    #[inline(always)]
    fn predicted_increment<V: Lanes<R>>(&self, [_, v, a]: [V; 3]) -> V {
        predicted_increment(v, a, Integrator::Newmark, self.dt)
    }
}

/// The sweeps monomorphised on the half-bandwidth, so that the windows' indices are constants;
/// returns whether the history's increment slots are to swap (`Form::ROTATES`).
#[inline(always)]
fn by_bandwidth<R: Real, F: Form<R>>(form: &F, sys: &SystemTables<R>, rows: Rows<R>) -> bool {
    let bw = sys.factor.bandwidth;
    assert_eq!(
        bw, sys.stiffness.bandwidth,
        "K and its factor differ in bandwidth"
    );
    match bw {
        0 => by_block::<R, F, 0>(form, sys, rows),
        1 => by_block::<R, F, 1>(form, sys, rows),
        2 => by_block::<R, F, 2>(form, sys, rows),
        3 => by_block::<R, F, 3>(form, sys, rows),
        _ => panic!("half-bandwidth {bw} is wider than the sweeps' windows ({MAX_BANDWIDTH})"),
    }
    F::ROTATES
}

/// The lane-major rows the sweeps read and write.
struct Rows<'a, R> {
    /// The history's three rows as slices held here, so that the sweeps read their pointers
    /// and lengths from this struct (a local) rather than from the batch after every store.
    hist: [&'a mut [R]; 3],
    force: ForceRows<'a, R>,
    pivoted: &'a mut [R],
    velocity: Option<&'a mut [R]>,
    increments: Option<&'a mut [R]>,
    last_damper: Option<(&'a [R], &'a [R])>,
    /// `LaneDampers`' rows: (e per DOF and lane, the inverse pivots' scratch).
    lane_dampers: Option<(&'a [R], &'a mut [R])>,
    lanes: usize,
}

/// Where the lanes of a batch of `lanes` split into blocks: [end of the full blocks of `BLOCK`,
/// end of the quarter blocks]; the rest go a lane at a time. Every lane sees the same operations
/// whatever its block.
pub fn tiers(lanes: usize) -> [usize; 2] {
    let full = lanes / BLOCK * BLOCK;
    let quarter = full + (lanes - full) / (BLOCK / 4) * (BLOCK / 4);
    [full, quarter]
}

/// Full blocks of `sweep_block_lanes()` lanes (`Real::Wide`), then of `BLOCK`, then quarter
/// blocks, then the rest a lane at a time. Every lane sees the same operations whatever its
/// block.
#[inline(always)]
fn by_block<R: Real, F: Form<R>, const BW: usize>(
    form: &F,
    sys: &SystemTables<R>,
    mut rows: Rows<R>,
) {
    const { assert!(<R::Wide as Lanes<R>>::WIDTH == WIDE_BLOCK) };
    let lanes = rows.lanes;
    let mut l0 = 0;
    if sweep_block_lanes() == WIDE_BLOCK {
        while l0 + WIDE_BLOCK <= lanes {
            block_at::<R, R::Wide, F, BW>(form, sys, &mut rows, l0);
            l0 += WIDE_BLOCK;
        }
    }
    while l0 + BLOCK <= lanes {
        block_at::<R, Scalars<R, BLOCK>, F, BW>(form, sys, &mut rows, l0);
        l0 += BLOCK;
    }
    while l0 + BLOCK / 4 <= lanes {
        block_at::<R, Scalars<R, { BLOCK / 4 }>, F, BW>(form, sys, &mut rows, l0);
        l0 += BLOCK / 4;
    }
    while l0 < lanes {
        block_at::<R, Scalars<R, 1>, F, BW>(form, sys, &mut rows, l0);
        l0 += 1;
    }
}

/// One block's sweeps: the per-lane pivots where the chain's friction is implicit, else the
/// shared factor's.
#[inline(always)]
fn block_at<R: Real, V: Lanes<R>, F: Form<R>, const BW: usize>(
    form: &F,
    sys: &SystemTables<R>,
    rows: &mut Rows<R>,
    l0: usize,
) {
    if rows.lane_dampers.is_some() && BW == 1 {
        lane_pivot_block::<R, V, F>(form, sys, rows, l0);
    } else {
        sweep_block::<R, V, F, BW>(form, sys, rows, l0);
    }
}

/// DOF i's three history values, lanes l0.. of a block.
#[inline(always)]
fn history<R: Real, V: Lanes<R>>(rows: &Rows<R>, l0: usize, i: usize) -> [V; 3] {
    let at = i * rows.lanes + l0;
    // Not `map`: its closure would be a function of its own, compiled without the caller's
    // vector unit, and every load in it a call.
    let [u, h1, h2] = &rows.hist;
    [V::load(&u[at..]), V::load(&h1[at..]), V::load(&h2[at..])]
}

/// DOF j's right-hand side (without K·x), K-operand and predicted increment Δₚ (for a lane's
/// damper; unused, it compiles away), lanes l0.. of a block.
#[inline(always)]
fn enter<R: Real, V: Lanes<R>, F: Form<R>>(
    form: &F,
    sys: &SystemTables<R>,
    rows: &Rows<R>,
    l0: usize,
    j: usize,
) -> (V, V, V) {
    let h = history::<R, V>(rows, l0, j);
    let every = rows.force.every;
    // Every DOF's row in the step: no integer division per DOF there.
    let f = if every == 1 || j.is_multiple_of(every) {
        let row = if every == 1 { j } else { j / every } * rows.lanes + l0;
        V::load(&rows.force.rows[row..])
    } else {
        V::splat(R::zero())
    };
    let (rhs, combo) = form.entry(V::splat(sys.mass[j]), f, h);
    (rhs, combo, form.predicted_increment(h))
}

/// Both sweeps for the block of lanes at l0.
#[inline(always)]
fn sweep_block<R: Real, V: Lanes<R>, F: Form<R>, const BW: usize>(
    form: &F,
    sys: &SystemTables<R>,
    rows: &mut Rows<R>,
    l0: usize,
) {
    let n = sys.mass.len();
    let lanes = rows.lanes;
    let at = |i: usize| i * lanes + l0;
    let (k_band, l_band) = (&sys.stiffness.lower, &sys.factor.l);
    let kw = BW + 1;
    let zero = V::splat(R::zero());
    // Rings indexed by DOF modulo RING, so that moving on a DOF copies nothing: rhs[j % RING] and
    // combo[j % RING] hold DOF j's right-hand side and K-operand for DOFs i..=i + BW and
    // i − BW..=i + BW. They are written BW + 1 DOFs before they are read, off the chain of
    // dependent operations, so they may live in L1.
    let mut rhs = [zero; RING];
    let mut combo = [zero; RING];
    let ring = |j: usize| j & (RING - 1);
    for j in 0..=BW.min(n - 1) {
        (rhs[j], combo[j], _) = enter::<R, V, F>(form, sys, rows, l0, j);
    }
    // fwd[k − 1]: DOF i − k after forward substitution. Each DOF's substitution waits on the
    // last, so this window is values (registers), shifted at each DOF.
    let mut fwd = [zero; BW];
    for i in 0..n {
        let mut y = rhs[ring(i)];
        // y −= K·combo, in mul_add_lanes's order: the diagonal, then each k below and above.
        y = y + V::splat(-k_band[i * kw]) * combo[ring(i)];
        for k in 1..=BW {
            if i >= k {
                y = y + V::splat(-k_band[i * kw + k]) * combo[ring(i - k)];
            }
            if i + k < n {
                y = y + V::splat(-k_band[(i + k) * kw + k]) * combo[ring(i + k)];
            }
        }
        let is_last = i == n - 1;
        if let (true, Some((damper, _))) = (is_last, rows.last_damper) {
            y = y + form.damper(V::load(&damper[l0..]), history::<R, V>(rows, l0, i));
        }
        // Forward substitution L·y = b, k = 1..=min(BW, i) in solve_lanes_last's order.
        for k in 1..=BW {
            if k <= i {
                y = y - V::splat(l_band[i * BW + k - 1]) * fwd[k - 1];
            }
        }
        shift_in(&mut fwd, y);
        let z = match (is_last, rows.last_damper) {
            (true, Some((_, last_inv))) => y * V::load(&last_inv[l0..]),
            _ => y * V::splat(sys.factor.inv_d[i]),
        };
        z.store(&mut rows.pivoted[at(i)..]);
        let j = i + BW + 1;
        if j < n {
            (rhs[ring(j)], combo[ring(j)], _) = enter::<R, V, F>(form, sys, rows, l0, j);
        }
    }
    // Backward substitution Lᵀ·x = z, k = 1..=min(BW, n − 1 − i), then the update; back[k − 1]:
    // DOF i + k's x.
    let mut back = [zero; BW];
    for i in (0..n).rev() {
        let mut x = V::load(&rows.pivoted[at(i)..]);
        for k in 1..=BW {
            if i + k < n {
                x = x - V::splat(l_band[(i + k) * BW + k - 1]) * back[k - 1];
            }
        }
        shift_in(&mut back, x);
        finish_dof::<R, V, F>(form, rows, l0, i, x);
    }
}

/// Moves a window of the last `BW` DOFs on by one, `newest` into slot 0 (values, not a ring:
/// the compiler keeps them in registers).
#[inline(always)]
fn shift_in<V: Copy, const BW: usize>(window: &mut [V; BW], newest: V) {
    if BW > 0 {
        for k in (1..BW).rev() {
            window[k] = window[k - 1];
        }
        window[0] = newest;
    }
}

/// DOF i's update from its increment x, lanes l0.. of a block: the history and the velocity at
/// n+1 where one is asked for.
#[inline(always)]
fn finish_dof<R: Real, V: Lanes<R>, F: Form<R>>(
    form: &F,
    rows: &mut Rows<R>,
    l0: usize,
    i: usize,
    x: V,
) {
    let at = i * rows.lanes + l0;
    let zero = V::splat(R::zero());
    // A rotating history without a velocity to give needs only u[n] here.
    let u = V::load(&rows.hist[0][at..]);
    let increments_read = !F::ROTATES || rows.velocity.is_some();
    let (h1, h2) = if increments_read {
        (V::load(&rows.hist[1][at..]), V::load(&rows.hist[2][at..]))
    } else {
        (zero, zero)
    };
    let (v, new) = form.update([u, h1, h2], x);
    new[0].store(&mut rows.hist[0][at..]);
    if F::ROTATES {
        // The new Δ over Δ[n−1]; the slots swap after the sweeps.
        new[1].store(&mut rows.hist[2][at..]);
    } else {
        new[1].store(&mut rows.hist[1][at..]);
        new[2].store(&mut rows.hist[2][at..]);
    }
    if let Some(increments) = rows.increments.as_deref_mut() {
        x.store(&mut increments[at..]);
    }
    if let Some(velocity) = rows.velocity.as_deref_mut() {
        v.store(&mut velocity[at..]);
    }
}

/// Both sweeps of a tridiagonal chain for the block of lanes at l0, each lane with its own
/// pivots: the shared effective matrix A plus `LaneDampers`' e on the diagonal (and the bit
/// damper's on the last), factored as it is solved. Per DOF i: lᵢ = A(i,i−1)/dᵢ₋₁,
/// dᵢ = A(i,i) + eᵢ − A(i,i−1)·lᵢ, yᵢ = bᵢ − lᵢ·yᵢ₋₁ with bᵢ = rᵢ + eᵢ·Δₚ,ᵢ, zᵢ = yᵢ/dᵢ; then
/// xᵢ = zᵢ − lᵢ₊₁·xᵢ₊₁. The right-hand side and K·x are `sweep_block`'s, term for term; WGSL's
/// `integrate_system` computes the same.
#[inline(always)]
fn lane_pivot_block<R: Real, V: Lanes<R>, F: Form<R>>(
    form: &F,
    sys: &SystemTables<R>,
    rows: &mut Rows<R>,
    l0: usize,
) {
    let n = sys.mass.len();
    let lanes = rows.lanes;
    let at = |i: usize| i * lanes + l0;
    let k_band = &sys.stiffness.lower;
    let (a_diag, a_lower) = (&sys.effective_diagonal, &sys.effective_lower);
    let damper_coefficient = V::splat(R::of(sys.damper_coefficient));
    let zero = V::splat(R::zero());
    // Out of `rows` while the sweeps borrow it, back at the end.
    let (diagonal, inv_pivot) = rows
        .lane_dampers
        .take()
        .expect("lane_pivot_block runs with LaneDampers");
    // DOF j's right-hand side with its damper's e·Δₚ, and its K-operand.
    #[inline(always)]
    fn enter_damped<R: Real, V: Lanes<R>, F: Form<R>>(
        form: &F,
        sys: &SystemTables<R>,
        rows: &Rows<R>,
        l0: usize,
        e: V,
        j: usize,
    ) -> (V, V) {
        let (rhs, combo, dp) = enter::<R, V, F>(form, sys, rows, l0, j);
        (rhs + e * dp, combo)
    }
    // combo[k]: DOF i − 1 + k's K-operand; rhs_next: DOF i + 1's right-hand side.
    let mut combo = [zero; 3];
    let mut e_here = V::load(&diagonal[at(0)..]);
    let (mut rhs_here, c0) = enter_damped::<R, V, F>(form, sys, rows, l0, e_here, 0);
    combo[1] = c0;
    let mut e_next = zero;
    let mut rhs_next = zero;
    if n > 1 {
        e_next = V::load(&diagonal[at(1)..]);
        (rhs_next, combo[2]) = enter_damped::<R, V, F>(form, sys, rows, l0, e_next, 1);
    }
    let mut y_prev = zero;
    let mut inv_prev = zero;
    for i in 0..n {
        let mut y = rhs_here;
        // y −= K·combo in sweep_block's order: the diagonal, then below, then above.
        y = y + V::splat(-k_band[i * 2]) * combo[1];
        if i >= 1 {
            y = y + V::splat(-k_band[i * 2 + 1]) * combo[0];
        }
        if i + 1 < n {
            y = y + V::splat(-k_band[(i + 1) * 2 + 1]) * combo[2];
        }
        let mut pivot = V::splat(a_diag[i]) + e_here;
        if let (true, Some((damper, _))) = (i == n - 1, rows.last_damper) {
            let damper = V::load(&damper[l0..]);
            y = y + form.damper(damper, history::<R, V>(rows, l0, i));
            pivot = pivot + damper * damper_coefficient;
        }
        if i >= 1 {
            let a = V::splat(a_lower[i]);
            let li = a * inv_prev;
            pivot = pivot - a * li;
            y = y - li * y_prev;
        }
        let inv = V::splat(R::one()) / pivot;
        (y * inv).store(&mut rows.pivoted[at(i)..]);
        inv.store(&mut inv_pivot[at(i)..]);
        (y_prev, inv_prev) = (y, inv);
        combo = [combo[1], combo[2], zero];
        (rhs_here, e_here) = (rhs_next, e_next);
        if i + 2 < n {
            e_next = V::load(&diagonal[at(i + 2)..]);
            (rhs_next, combo[2]) = enter_damped::<R, V, F>(form, sys, rows, l0, e_next, i + 2);
        }
    }
    // Backward substitution xᵢ = zᵢ − lᵢ₊₁·xᵢ₊₁, then sweep_block's update.
    let mut x_next = zero;
    for i in (0..n).rev() {
        let mut x = V::load(&rows.pivoted[at(i)..]);
        if i + 1 < n {
            let a = V::splat(a_lower[i + 1]);
            x = x - a * V::load(&inv_pivot[at(i)..]) * x_next;
        }
        x_next = x;
        finish_dof::<R, V, F>(form, rows, l0, i, x);
    }
    rows.lane_dampers = Some((diagonal, inv_pivot));
}
