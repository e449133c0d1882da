//! The rock surface the bit's cutters leave on the coal face, for the `depth_of_cut` law: the
//! regenerative, state-dependent delay of Richard, Germay & Detournay ("A simplified model to
//! explore the root cause of stick–slip vibrations in drilling systems with drag bits", J. Sound
//! Vib. 305, 2007) kept as an angular profile, so that the bit's axial and angular motion both
//! set the depth each cutter takes. `shaders/rock_surface.wgsl` is its twin, operation for
//! operation.
//!
//! The bit's axial position is y = λ·A + w: A the bit's unwrapped angle in bins (B bins a
//! revolution), λ = δ/B the nominal feed per bin (δ = 2π·V/Ω per revolution) and w the axial
//! offset from that helix, small in f32 (w = u − (V/Ω)·φ with u and φ the state's axial and
//! angular offsets from the nominal motion). A is held as a whole turn count T and an angle
//! p₀ ∈ [0, B): y = δ·T + λ·p₀ + w. Bin b (its centre at rock angle b + ½) keeps the surface the
//! last cutter to cross its centre left, as E_b = λ·p₀ + w and T_b at that crossing, so that a
//! cutter at that angle now cuts
//!
//! ```text
//! d = δ·(T − T_b) + (λ·p₀ + w) − E_b,
//! ```
//!
//! linearly interpolated between the two bins around it. Each term stays small however long the
//! run, and the delay τ (φ(t) − φ(t − τ) = 2π/n) is whatever the bit's rotation made it. A cutter
//! that is not cutting (d ≤ 0: bit bounce) leaves the surface as it was.
//!
//! A cutter's crossing is written to its bin only when it crosses the next centre (until then it
//! is the cutter's pending crossing): between two centres a cutter reads both as the cutter ahead
//! left them, not the one behind it as it left it itself a moment ago.

use crate::real::Real;

/// Each lane's rock profile, lane-major: the surfaces E_b and turns T_b of every bin (`bins`
/// rows), and the bit's turn and angle in bins at the last step (`model::rock_surface`). Empty
/// under the laws that keep none.
pub struct RockRows<R> {
    pub surface: Vec<R>,
    pub turns: Vec<R>,
    pub bit_turn: Vec<R>,
    pub bit_angle: Vec<R>,
    /// The bit's level λ·p₀ + w at the last step (`BitPosition::level`).
    pub bit_level: Vec<R>,
    /// Per pick and lane (rows 3·j .. 3·j + 3): its pending crossing, [bin (−1: none), E, T].
    pub pending: Vec<R>,
}

/// One lane's view of the bit this step: its turn, its angle in bins, and its level λ·p₀ + w.
#[derive(Clone, Copy, Debug)]
pub struct BitPosition<R> {
    pub turn: R,
    pub angle: R,
    pub level: R,
    /// The angle's change since the last step, in bins (the turn's wrap taken out).
    pub advance: R,
    /// The last step's level in this step's turn.
    pub last_level: R,
}

/// `x` wrapped into [0, bins) (`bins` a whole number), by a product and a floor only, as the
/// WGSL twin does (`wrap_bins`).
#[inline(always)]
pub fn wrap_bins<R: Real>(x: R, bins: R, inv_bins: R) -> R {
    x - (x * inv_bins).floor() * bins
}

/// The bit's turn and angle this step from its angle θ (rad), given the last step's turn, angle
/// and level: a change of more than half a revolution in one step is a wrap of the angle, not a
/// motion (the step limit keeps the bit far below a bin a step).
#[inline(always)]
pub fn advance_bit<R: Real>(
    theta: R,
    w: R,
    last: [R; 3],
    c: &ProfileConstants<R>,
) -> BitPosition<R> {
    let [last_turn, last_angle, last_level] = last;
    let angle = wrap_bins(theta * c.bins_per_rad, c.bins, c.inv_bins);
    let mut advance = angle - last_angle;
    let mut turn = last_turn;
    let mut last_level = last_level;
    if advance < -c.half_bins {
        turn = turn + R::one();
        advance = advance + c.bins;
        last_level = last_level - c.advance_per_turn;
    } else if advance > c.half_bins {
        turn = turn - R::one();
        advance = advance - c.bins;
        last_level = last_level + c.advance_per_turn;
    }
    BitPosition {
        turn,
        angle,
        level: c.feed_per_bin * angle + w,
        advance,
        last_level,
    }
}

/// A rod's constants of the profile.
#[derive(Clone, Copy, Debug)]
pub struct ProfileConstants<R> {
    pub bins: R,
    pub inv_bins: R,
    pub half_bins: R,
    pub bins_per_rad: R,
    /// δ = 2π·V/Ω, the nominal depth per revolution (m).
    pub advance_per_turn: R,
    /// λ = δ/B (m per bin).
    pub feed_per_bin: R,
}

impl<R: Real> ProfileConstants<R> {
    pub fn new(bins: u32, advance_per_turn_m: f64) -> Self {
        let b = bins as f64;
        ProfileConstants {
            bins: R::of(b),
            inv_bins: R::of(1.0 / b),
            half_bins: R::of(0.5 * b),
            bins_per_rad: R::of(b / std::f64::consts::TAU),
            advance_per_turn: R::of(advance_per_turn_m),
            feed_per_bin: R::of(advance_per_turn_m / b),
        }
    }
}

/// Where a cutter is on the profile: the two bins around it and the weight of the second.
#[derive(Clone, Copy, Debug)]
pub struct CutterSpot<R> {
    pub first: usize,
    pub second: usize,
    pub weight: R,
    /// The cutter's angle less ½ (bin centres at whole values), unwrapped from `first`.
    pub centred: R,
    pub floor: R,
}

/// The bins around a cutter `offset` bins ahead of the bit's reference angle.
#[inline(always)]
pub fn cutter_spot<R: Real>(
    bit: &BitPosition<R>,
    offset: R,
    c: &ProfileConstants<R>,
) -> CutterSpot<R> {
    let at = wrap_bins(bit.angle + offset, c.bins, c.inv_bins);
    let centred = at - R::of(0.5);
    let floor = centred.floor();
    let bins = c.bins.f64() as i64;
    let first = (floor.f64() as i64).rem_euclid(bins) as usize;
    CutterSpot {
        first,
        second: (first + 1) % bins as usize,
        weight: centred - floor,
        centred,
        floor,
    }
}

/// The depth a cutter at `spot` takes now, from bin surfaces `surface[b]` and turns `turns[b]`.
#[inline(always)]
pub fn depth_at<R: Real>(
    bit: &BitPosition<R>,
    spot: &CutterSpot<R>,
    bin: impl Fn(usize) -> (R, R),
    c: &ProfileConstants<R>,
) -> R {
    let (e0, t0) = bin(spot.first);
    let (e1, t1) = bin(spot.second);
    let d0 = c.advance_per_turn * (bit.turn - t0) + bit.level - e0;
    let d1 = c.advance_per_turn * (bit.turn - t1) + bit.level - e1;
    d0 + spot.weight * (d1 - d0)
}

/// The bin whose centre the cutter crossed this step, and its surface then: the bit's level
/// interpolated in time between the last step's and this one's at the crossing (ε/advance of the
/// step ago, ε how far past the centre the cutter is now), or None where it crossed none.
#[inline(always)]
pub fn crossing<R: Real>(
    bit: &BitPosition<R>,
    spot: &CutterSpot<R>,
    c: &ProfileConstants<R>,
) -> Option<(usize, R)> {
    let before = (spot.centred - bit.advance).floor();
    if before == spot.floor {
        return None;
    }
    let centre = if bit.advance > R::zero() {
        spot.floor
    } else {
        spot.floor + R::one()
    };
    let since = (spot.centred - centre) / bit.advance;
    let bins = c.bins.f64() as i64;
    let bin = (centre.f64() as i64).rem_euclid(bins) as usize;
    Some((bin, bit.level - (bit.level - bit.last_level) * since))
}

/// At a cutter's crossing of `crossed` (bin, surface) this step: its pending crossing is written
/// (`write(bin, E, T)`), and this one becomes pending where the cutter cuts; one that does not
/// cut leaves the surface as it was.
#[inline(always)]
pub fn settle<R: Real>(
    pending: &mut [R; 3],
    crossed: (usize, R),
    turn: R,
    cutting: bool,
    mut write: impl FnMut(usize, R, R),
) {
    if pending[0] >= R::zero() {
        write(pending[0].f64() as usize, pending[1], pending[2]);
    }
    *pending = if cutting {
        [R::of(crossed.0 as f64), crossed.1, turn]
    } else {
        [-R::one(), R::zero(), R::zero()]
    };
}

/// The profile a steadily cutting bit has left at t = 0, scaled by the drive's s(0) (1: the
/// steady helix, 0: a flat face the bit rests on), for a bit at angle `angle0` (bins, turn 0)
/// and offset `w0`, with cutters at `offsets` (bins).
pub struct SteadyProfile {
    /// Per bin its (E_b, T_b).
    pub bins: Vec<(f64, f64)>,
    /// Per cutter its pending crossing [bin, E, T]: of the last centre it crossed.
    pub pending: Vec<[f64; 3]>,
}

pub fn steady_profile(
    bins: u32,
    angle0: f64,
    w0: f64,
    s0: f64,
    offsets: &[f64],
    advance_per_turn_m: f64,
) -> SteadyProfile {
    let b = bins as f64;
    let lambda = advance_per_turn_m / b;
    let surface = |behind: f64| {
        let pass = angle0 - s0 * behind;
        let turn = (pass / b).floor();
        (w0 + lambda * (pass - turn * b), turn)
    };
    // How far the bit has turned since cutter `o` crossed the centre of bin `bin`.
    let since = |o: f64, bin: usize| (angle0 + o - (bin as f64 + 0.5)).rem_euclid(b);
    let last: Vec<usize> = offsets
        .iter()
        .map(|&o| ((angle0 + o - 0.5).floor() as i64).rem_euclid(bins as i64) as usize)
        .collect();
    SteadyProfile {
        bins: (0..bins as usize)
            .map(|bin| {
                // The most recent crossing written: a cutter's own last one is still pending,
                // so there its one before, a revolution earlier.
                let behind = offsets
                    .iter()
                    .zip(&last)
                    .map(|(&o, &l)| since(o, bin) + if l == bin { b } else { 0.0 })
                    .fold(f64::INFINITY, f64::min);
                surface(behind)
            })
            .collect(),
        pending: offsets
            .iter()
            .zip(&last)
            .map(|(&o, &l)| {
                let (e, turn) = surface(since(o, l));
                [l as f64, e, turn]
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BINS: u32 = 128;
    const DELTA: f64 = 0.0167;

    /// One rod's profile and its cutters, stepped as the batch steps them.
    struct Face {
        c: ProfileConstants<f64>,
        offsets: Vec<f64>,
        surface: Vec<f64>,
        turns: Vec<f64>,
        pending: Vec<[f64; 3]>,
        last: [f64; 3],
    }

    impl Face {
        /// A steady profile for a bit at angle 0 with `picks` cutters evenly spaced, δ = `delta`.
        fn steady(picks: usize, delta: f64, w0: f64) -> Self {
            let b = BINS as f64;
            let offsets: Vec<f64> = (0..picks).map(|j| b * j as f64 / picks as f64).collect();
            let s = steady_profile(BINS, 0.0, w0, 1.0, &offsets, delta);
            let (surface, turns) = s.bins.into_iter().unzip();
            Face {
                c: ProfileConstants::new(BINS, delta),
                offsets,
                surface,
                turns,
                pending: s.pending,
                last: [0.0, 0.0, w0],
            }
        }

        /// The bit at angle θ (rad) and axial offset w: each cutter's depth, the crossings
        /// settled where it cuts.
        fn cut(&mut self, theta: f64, w: f64) -> Vec<f64> {
            let c = self.c;
            let bit = advance_bit(theta, w, self.last, &c);
            self.last = [bit.turn, bit.angle, bit.level];
            let mut depths = vec![];
            for j in 0..self.offsets.len() {
                let spot = cutter_spot(&bit, self.offsets[j], &c);
                let (surface, turns) = (&self.surface, &self.turns);
                let d = depth_at(&bit, &spot, |i| (surface[i], turns[i]), &c);
                if let Some(crossed) = crossing(&bit, &spot, &c) {
                    let (surface, turns) = (&mut self.surface, &mut self.turns);
                    settle(
                        &mut self.pending[j],
                        crossed,
                        bit.turn,
                        d > 0.0,
                        |i, e, t| {
                            surface[i] = e;
                            turns[i] = t;
                        },
                    );
                }
                depths.push(d);
            }
            depths
        }
    }

    /// Turns a bit steadily from a steady profile for `revolutions`, with its axial offset
    /// `w(A)` (A the angle in bins since t = 0), and returns each step's angle and its cutters'
    /// depths.
    fn turn(
        picks: usize,
        steps_per_rev: usize,
        revolutions: f64,
        w: impl Fn(f64) -> f64,
    ) -> Vec<(f64, Vec<f64>)> {
        let mut face = Face::steady(picks, DELTA, w(0.0));
        let b = BINS as f64;
        let steps = (steps_per_rev as f64 * revolutions) as usize;
        (1..=steps)
            .map(|k| {
                let a = b * k as f64 / steps_per_rev as f64;
                (a, face.cut(a / face.c.bins_per_rad, w(a)))
            })
            .collect()
    }

    #[test]
    fn a_steady_bit_cuts_its_nominal_depth_per_cutter_at_every_angle() {
        // δ/n for each of 6 cutters, over 3 revolutions at a step that is no divisor of a bin.
        for (_, depths) in turn(6, 997, 3.0, |_| 0.0) {
            for d in depths {
                assert!((d - DELTA / 6.0).abs() < 1e-12, "{d}");
            }
        }
    }

    #[test]
    fn a_bit_held_axially_cuts_less_until_the_cutter_ahead_and_then_nothing() {
        // From t = 0 the bit turns but does not advance (w = −λ·A): each cutter's depth falls
        // linearly, d = λ·(B/n − A), to zero when it reaches where the cutter ahead stood at
        // t = 0, and stays zero (the surface it left is where the bit still is).
        let lambda = DELTA / BINS as f64;
        let spacing = BINS as f64 / 4.0;
        for (a, depths) in turn(4, 1000, 1.5, |a| -lambda * a) {
            // The linear interpolation rounds the kink off over the bins around it.
            if (a - spacing).abs() < 2.0 {
                continue;
            }
            let expected = (lambda * (spacing - a)).max(0.0);
            for d in depths {
                assert!(
                    (d.max(0.0) - expected).abs() < 1e-12,
                    "A = {a}: {d} against {expected}"
                );
            }
        }
    }

    #[test]
    fn a_bit_turning_back_recuts_nothing() {
        // Half a revolution forward (each of 4 cutters the last over a quarter revolution
        // behind it), then back by under a quarter: going back each cutter meets the surface it
        // just left, a depth of zero (not a revolution's).
        let half = BINS as f64 / 2.0;
        let mut face = Face::steady(4, DELTA, 0.0);
        let path: Vec<f64> = (1..=500)
            .map(|k| half * k as f64 / 500.0)
            .chain((1..=220).map(|k| half - half * k as f64 / 500.0))
            .collect();
        for (k, &a) in path.iter().enumerate() {
            // The bit's position follows its angle on the helix, as a steady bit's does.
            let depths = face.cut(a / face.c.bins_per_rad, 0.0);
            // Once back past the last centre it crossed going forward (under two bins).
            if k >= 520 {
                for d in depths {
                    assert!(d.abs() < 1e-12, "step {k}: {d}");
                }
            }
        }
    }

    /// The regenerative chatter of a single degree of freedom cut through the profile:
    /// m·ẍ + c·ẋ + k·x = −k_c·(d − δ), d the depth of one cutter per revolution
    /// (d − δ = x(t) − x(t − τ)). Its absolute stability limit is k_c = 2·k·ζ·(1 + ζ) (Tlusty;
    /// Altintas, "Manufacturing Automation", ch. 5), reached at the chatter frequency
    /// ω_n·√(1 + 2ζ) and the delay whose phase meets it; returns the late over the early
    /// amplitude of a run at `factor` times that limit and that delay.
    fn regenerative_growth(factor: f64) -> f64 {
        use std::f64::consts::TAU;
        let (m, k, zeta) = (1.0, (TAU * 10.0f64).powi(2), 0.05);
        let wn = (k / m).sqrt();
        let c = 2.0 * zeta * (k * m).sqrt();
        let limit = 2.0 * k * zeta * (1.0 + zeta);
        // The delay at the lobe's bottom: 1 + k_c·G·(1 − e^(−iωτ)) = 0 at ω_c with
        // k_c = −1/(2·Re G), three whole waves and the phase's rest per revolution.
        let wc = wn * (1.0 + 2.0 * zeta).sqrt();
        let (re, im) = {
            let (a, b) = (k - m * wc * wc, c * wc);
            (a / (a * a + b * b), -b / (a * a + b * b))
        };
        let g2 = re * re + im * im;
        let phase = (-2.0 * re * im / g2)
            .atan2(1.0 - 2.0 * re * re / g2)
            .rem_euclid(TAU);
        let tau = (3.0 * TAU + phase) / wc;
        let delta = 1e-3;
        let mut face = Face::steady(1, delta, 0.0);
        // A step that is no divisor of a bin's passage.
        let dt = tau / (BINS as f64 * 7.3);
        let omega = TAU / tau;
        let kc = factor * limit;
        let (mut x, mut v) = (1e-6, 0.0);
        let period = (TAU / wc / dt).round() as usize;
        let steps = (30.0 / dt) as usize;
        let (mut early, mut late) = (0.0f64, 0.0f64);
        for n in 0..steps {
            let d = face.cut(omega * n as f64 * dt, x)[0];
            assert!(d > 0.0, "the cutter never leaves the face here");
            // Semi-implicit Euler: symplectic, so the scheme adds no damping of its own.
            let a = (-kc * (d - delta) - c * v - k * x) / m;
            v += a * dt;
            x += v * dt;
            if (5 * period..25 * period).contains(&n) {
                early = early.max(x.abs());
            }
            if n + 20 * period >= steps {
                late = late.max(x.abs());
            }
        }
        late / early
    }

    #[test]
    fn a_regenerative_cut_just_below_the_absolute_limit_decays_and_just_above_grows() {
        let below = regenerative_growth(0.95);
        let above = regenerative_growth(1.05);
        println!("late/early amplitude at 0.95 and 1.05 of 2kζ(1+ζ): {below:.3}, {above:.3}");
        assert!(below < 0.5, "{below}");
        assert!(above > 2.0, "{above}");
    }

    /// The total depth per revolution the cutters take from a bit advancing at v(t), against
    /// the `rate` law's 2π·v/Ω, over revolutions 3..6 of a modulation of period
    /// `revolutions_per_wave`.
    fn worst_rate_error(revolutions_per_wave: f64) -> f64 {
        use std::f64::consts::TAU;
        let mut face = Face::steady(3, DELTA, 0.0);
        let steps_per_rev = 2000usize;
        let dt = 1.0 / steps_per_rev as f64;
        // v/V = 1 + 0.3·sin(2π·t/T) from t = 0, as w = ∫(v − V): y = V·t + w.
        let wave = revolutions_per_wave;
        let w = |t: f64| 0.3 * DELTA * wave / TAU * (1.0 - (TAU * t / wave).cos());
        let speed = |t: f64| 1.0 + 0.3 * (TAU * t / wave).sin();
        let mut worst = 0.0f64;
        for n in 1..=6 * steps_per_rev {
            let t = n as f64 * dt;
            let total: f64 = face.cut(TAU * t, w(t)).iter().map(|d| d.max(0.0)).sum();
            if t > 3.0 {
                worst = worst.max((total / (DELTA * speed(t)) - 1.0).abs());
            }
        }
        worst
    }

    #[test]
    fn the_depth_of_cut_is_the_rate_law_when_the_speed_varies_slowly_against_a_revolution() {
        // The n cutters each take y(t) − y(t − τ/n) (τ a revolution), so their sum is 2π·v/Ω
        // with v averaged over the last 1/n revolution: the `rate` law less a lag of τ/(2n),
        // a relative error of (τ/2n)·|v̇|/v = (1/6 s)·0.3·2π/T here to first order. At T = 100
        // revolutions it is 0.3 %; at T = 2 it is over 5 % (and the rod's axial periods are
        // shorter than a revolution: there `rate` is no approximation at all).
        let predicted = |t: f64| 0.3 * std::f64::consts::TAU / t / 6.0;
        let slow = worst_rate_error(100.0);
        let fast = worst_rate_error(2.0);
        println!(
            "largest |Σd/(2πv/Ω) − 1| at T = 100 and 2 revolutions: {slow:.2e}, {fast:.2e} (lag: {:.2e}, {:.2e})",
            predicted(100.0),
            predicted(2.0)
        );
        assert!(slow < 5e-3, "{slow}");
        assert!((slow / predicted(100.0) - 1.0).abs() < 0.2, "{slow}");
        assert!(fast > 0.05, "{fast}");
    }
}
