//! The rod's buckling loads, stated beside every compressive load (docs/MODEL.md, "Buckling"):
//!
//! - in the hole, the sinusoidal (Dawson–Paslay) load F_s = 2·√(EI·q·sinθ/c), where the rod's
//!   weight q·sinθ presses it on the low side of the hole with the gravity "pendulum" stiffness
//!   q·sinθ/c per metre (Dawson & Paslay, "Drill pipe buckling in inclined holes", JPT 36(10),
//!   1984, SPE-11167-PA);
//! - the helical onset load F_hel = 2√2·√(EI·q·sinθ/c) = √2·F_s (Chen, Lin & Cheatham,
//!   "Tubing and casing buckling in horizontal wells", JPT 42(2), 1990, SPE-19176-PA);
//! - the Euler load of the span outside a hole shorter than the rod, clamped by the chuck and
//!   pinned at the hole's mouth: F_E = (4.4934/L_f)²·EI (k = 0.6992).
//!
//! θ is the hole's inclination from vertical; the model's `incline_deg` β is the seam's rise
//! from horizontal, so sinθ = cos β. q is the rod's weight per metre (tube and flight), c the
//! radial clearance between flight and wall, EI the tube's bending stiffness.

use serde::{Deserialize, Serialize};

use crate::model::params::Params;

/// (β₁L)² of a clamped–pinned column, β₁L = 4.493 409 457 9 the first root of tan x = x: its
/// Euler load is this·EI/L².
pub const CLAMPED_PINNED: f64 = 20.190_728_556_4;

/// What the rod in its hole does under a compressive load.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum State {
    /// Below F_s: the straight rod lying on the low side is stable.
    Straight,
    /// From F_s to F_hel: it snakes from side to side on the low side of the hole.
    Sinusoidal,
    /// From F_hel: it coils against the wall in a helix.
    Helical,
}

impl State {
    pub fn name(self) -> &'static str {
        match self {
            State::Straight => "straight",
            State::Sinusoidal => "sinusoidal",
            State::Helical => "helical",
        }
    }
}

/// What the span outside the hole does: it has no wall, so past its Euler load there is no
/// stable straight shape and nothing to hold a sinusoidal or helical one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpanState {
    Straight,
    Buckled,
}

/// The rod's critical loads (N), from its parameters alone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticalLoads {
    pub sinusoidal_n: f64,
    pub helical_n: f64,
    /// The sinusoidal buckle's half-wavelength π·(EI·c/(q·sinθ))^¼ (m), beside F_s: the hole
    /// must be several of them long for F_s to be the load (a shorter one buckles higher).
    pub sinusoidal_half_wave_m: f64,
    /// The span outside the hole (m) and its Euler load (N); None where the hole is as long as
    /// the rod.
    pub free_span_m: Option<f64>,
    pub free_span_euler_n: Option<f64>,
}

impl CriticalLoads {
    pub fn of(p: &Params) -> Self {
        let ei = p.bending_stiffness_n_m2();
        let foundation = pendulum_stiffness_n_per_m2(p);
        let span = Some(p.free_span_m()).filter(|&l| l > 0.0);
        CriticalLoads {
            sinusoidal_n: 2.0 * (ei * foundation).sqrt(),
            helical_n: 2.0 * std::f64::consts::SQRT_2 * (ei * foundation).sqrt(),
            sinusoidal_half_wave_m: std::f64::consts::PI * (ei / foundation).powf(0.25),
            free_span_m: span,
            free_span_euler_n: span.map(|l| CLAMPED_PINNED * ei / (l * l)),
        }
    }

    /// The rod in the hole at compression `load_n`.
    pub fn state(&self, load_n: f64) -> State {
        if load_n >= self.helical_n {
            State::Helical
        } else if load_n >= self.sinusoidal_n {
            State::Sinusoidal
        } else {
            State::Straight
        }
    }

    /// The free span at compression `load_n`; None where there is none.
    pub fn span_state(&self, load_n: f64) -> Option<SpanState> {
        self.free_span_euler_n.map(|e| {
            if load_n >= e {
                SpanState::Buckled
            } else {
                SpanState::Straight
            }
        })
    }
}

/// The weight's lateral part over the clearance, q·sinθ/c (N/m²): the stiffness per metre
/// with which gravity holds a rod on the low side of a round hole against a sideways shift.
pub fn pendulum_stiffness_n_per_m2(p: &Params) -> f64 {
    weight_per_m_n(p) * p.incline_deg.to_radians().cos() / p.clearance_m
}

/// q: the rod's weight per metre, tube and flight (N/m).
pub fn weight_per_m_n(p: &Params) -> f64 {
    p.mass_per_m() * p.gravity_m_s2
}

/// A compressive load against the rod's critical loads, as `auger statics --json`,
/// `summary.json` and `results.json` give it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Buckling {
    /// The compression at the bit (N): the weight on bit.
    pub load_n: f64,
    /// The largest compression in the hole and in the span outside it (N): the load at the
    /// bit plus, in a rising hole, the rod's own weight along the hole between (q·sinβ per
    /// metre); the load at the bit in a level hole. The span's is None where there is none.
    pub hole_load_n: f64,
    pub free_span_load_n: Option<f64>,
    pub sinusoidal_n: f64,
    pub helical_n: f64,
    pub sinusoidal_half_wave_m: f64,
    pub free_span_m: Option<f64>,
    pub free_span_euler_n: Option<f64>,
    /// The rod in the hole at `hole_load_n`, and the free span at `free_span_load_n`.
    pub state: State,
    pub free_span_state: Option<SpanState>,
}

impl Buckling {
    /// Rod `p` under the compression `load_n` at the bit.
    pub fn of(p: &Params, load_n: f64) -> Self {
        let c = CriticalLoads::of(p);
        // The compression at distance s from the bit is W + q·sinβ·s (the rod's weight along
        // a rising hole adds towards the chuck, a falling one takes away): each part's largest
        // is at one of its ends. The hole runs from the bit (s = 0) to the mouth (s = depth),
        // the span from the mouth to the chuck (s = length).
        let along = weight_per_m_n(p) * p.incline_deg.to_radians().sin();
        let depth = p.length_m - p.free_span_m();
        let hole_load_n = load_n + (along * depth).max(0.0);
        let free_span_load_n = c
            .free_span_m
            .map(|_| load_n + (along * depth).max(along * p.length_m));
        Buckling {
            load_n,
            hole_load_n,
            free_span_load_n,
            sinusoidal_n: c.sinusoidal_n,
            helical_n: c.helical_n,
            sinusoidal_half_wave_m: c.sinusoidal_half_wave_m,
            free_span_m: c.free_span_m,
            free_span_euler_n: c.free_span_euler_n,
            state: c.state(hole_load_n),
            free_span_state: free_span_load_n.and_then(|l| c.span_state(l)),
        }
    }

    /// Rod `p` under its cutting law's nominal weight on bit (`bit::CuttingLaw`).
    pub fn at_weight_on_bit(p: &Params) -> Self {
        Self::of(p, crate::model::bit::CuttingLaw::new(p).weight_on_bit_n)
    }

    /// One line per critical load the compression passes, each beginning "buckling:"; none
    /// where the rod stays straight.
    pub fn warnings(&self) -> Vec<String> {
        let kn = |v: f64| format!("{:.1} kN", 1e-3 * v);
        let mut out = vec![];
        match self.state {
            State::Straight => {}
            State::Sinusoidal => out.push(format!(
                "buckling: the compression in the hole, {}, passes the rod's sinusoidal (Dawson–Paslay) load {}: the straight rod is unstable sideways and snakes along the low side of the hole in half-waves of about {:.1} m (helical from {})",
                kn(self.hole_load_n),
                kn(self.sinusoidal_n),
                self.sinusoidal_half_wave_m,
                kn(self.helical_n)
            )),
            State::Helical => out.push(format!(
                "buckling: the compression in the hole, {}, passes the rod's helical onset load (Chen–Cheatham) {} (sinusoidal from {}): the rod coils against the wall",
                kn(self.hole_load_n),
                kn(self.helical_n),
                kn(self.sinusoidal_n)
            )),
        }
        if let (Some(SpanState::Buckled), Some(load), Some(euler), Some(span)) = (
            self.free_span_state,
            self.free_span_load_n,
            self.free_span_euler_n,
            self.free_span_m,
        ) {
            out.push(format!(
                "buckling: the compression outside the hole, {}, passes the Euler load {} of the {span:.2} m span between the chuck and the hole's mouth (clamped there, pinned here): with no wall to hold it the span buckles",
                kn(load),
                kn(euler)
            ));
        }
        out
    }
}
