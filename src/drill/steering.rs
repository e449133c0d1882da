//! The bit/rock steering law: how the bit's side force and tilt turn the hole.
//!
//! The bit is loaded along the resultant of its axis, tilted φ from the hole's axis, and its
//! side force F against the weight on bit W: the angle φ + F/W from the hole's axis. An
//! isotropic bit would cut along that resultant; a bit whose gauge resists cutting sideways
//! cuts at the fraction χ of it (χ: the bit's lateral steerability, 1 − the anisotropy index of
//! Ho's model and of Perneder and Detournay's bit; the drill-ahead simulators' lateral-to-axial
//! penetration ratio). The tilt acts through χ too: the bit is as wide as the hole, so turning
//! to its axis needs its gauge to cut sideways. The bit's body, of length ℓ_b, turns into the
//! direction it cuts over its own length, so the hole's curvature is
//!
//! ```text
//! κ = χ·(w·φ + F/W) / ℓ_b
//! ```
//!
//! in each plane, where the tilt weight w sets the tilt's response apart from the side
//! force's. w = 1 (the default, the law as first built) gives tilt and side force one
//! steerability; Ho's anisotropic-bit model (SPE 16658), where the bit cuts along its axis and
//! only the side force's share is scaled by the anisotropy, is w = 1/χ; a bit that only the
//! side force steers is w = 0. Perneder and Detournay's bit–rock interaction law likewise gives
//! the tilt and the side force separate responses. Which holds for the auger bit is a
//! measurement the paper does not report: tilt and side-force tests of the bit on its test
//! bed.
//!
//! The rod sets φ and F (its bending in the hole and the face's reaction), so a curving hole
//! bends the rod, which tilts and pushes the bit back: the feedback Marck and Detournay analyse
//! for directional stability with stabilizers.

use serde::Serialize;

/// How a study sets the tilt weight w: a number, or Ho's bit (w = 1/χ, so that the tilt turns
/// the hole unscaled whatever the calibrated χ).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TiltWeight {
    Fixed(f64),
    Ho,
}

impl TiltWeight {
    /// w for steerability χ.
    pub fn at(self, steerability: f64) -> f64 {
        match self {
            TiltWeight::Fixed(w) => w,
            TiltWeight::Ho => 1.0 / steerability.max(1e-12),
        }
    }
}

impl std::fmt::Display for TiltWeight {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TiltWeight::Fixed(w) => write!(f, "w = {w}"),
            TiltWeight::Ho => f.write_str("w = 1/χ (Ho)"),
        }
    }
}

impl std::str::FromStr for TiltWeight {
    type Err = String;

    fn from_str(text: &str) -> std::result::Result<Self, String> {
        if text == "ho" {
            return Ok(TiltWeight::Ho);
        }
        match text.parse::<f64>() {
            Ok(w) if w.is_finite() && w >= 0.0 => Ok(TiltWeight::Fixed(w)),
            _ => Err("expected a number >= 0 or ho".into()),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SteeringLaw {
    /// χ, the bit's lateral-to-axial steerability (dimensionless).
    pub steerability: f64,
    /// ℓ_b, the length over which the bit's body turns into its cut (m): the bit's length.
    pub bit_length_m: f64,
    /// w, the tilt's weight against the side force's (1: one steerability for both; 1/χ:
    /// Ho's bit, cutting along its axis; 0: the side force alone).
    pub tilt_weight: f64,
}

impl SteeringLaw {
    /// The hole's curvature (1/m) in one plane for a bit tilted `tilt_rad` from the hole's
    /// axis, pressing the face sideways with `side_force_n` while it pushes `weight_n` ahead.
    pub fn curvature(&self, tilt_rad: f64, side_force_n: f64, weight_n: f64) -> f64 {
        self.steerability * (self.tilt_weight * tilt_rad + side_force_n / weight_n)
            / self.bit_length_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drill::path::PlanePath;

    #[test]
    fn a_constant_side_force_builds_a_constant_curvature_arc() {
        // A bit kept aligned with the hole (no tilt) under a constant side force: the build
        // rate is χ·F/(W·ℓ_b) everywhere, so the hole is the arc of that curvature, whatever
        // the section length it is drilled in.
        let law = SteeringLaw {
            steerability: 0.02,
            bit_length_m: 0.77,
            tilt_weight: 1.0,
        };
        let (f, w) = (1500.0, 50_000.0);
        let kappa = law.curvature(0.0, f, w);
        assert!((kappa - 0.02 * 0.03 / 0.77).abs() < 1e-15);
        for section in [1.5, 0.5] {
            let mut p = PlanePath::collar(section);
            while p.depth_m() < 30.0 - 1e-9 {
                p.advance(law.curvature(0.0, f, w));
            }
            // The small-angle arc through the collar: z = κy²/2, slope κy (a 1.3 km radius
            // differs from it by 1e-7 m over 30 m).
            let y = 30.0;
            assert!((p.offset_at(y) - 0.5 * kappa * y * y).abs() < 1e-12);
            assert!((p.slope_at(y) - kappa * y).abs() < 1e-13);
        }
        // The tilt adds its own build, χ·φ/ℓ_b; an unsteerable bit builds none.
        assert!((law.curvature(1e-3, 0.0, w) - 0.02 * 1e-3 / 0.77).abs() < 1e-15);
        let rigid = SteeringLaw {
            steerability: 0.0,
            ..law
        };
        assert_eq!(rigid.curvature(1e-3, f, w), 0.0);
    }

    #[test]
    fn the_tilt_weight_scales_the_tilt_alone() {
        let law = |tilt_weight| SteeringLaw {
            steerability: 0.025,
            bit_length_m: 0.77,
            tilt_weight,
        };
        let (phi, f, w) = (0.0229, -1396.0, 49_500.0);
        // Side force only.
        assert_eq!(law(0.0).curvature(phi, f, w), 0.025 * (f / w) / 0.77);
        // Ho's bit (w = 1/χ): the tilt turns the hole unscaled, the side force through χ.
        let ho = law(1.0 / 0.025).curvature(phi, f, w);
        assert!((ho - (phi + 0.025 * f / w) / 0.77).abs() < 1e-15);
        // The sign of the net turn can hang on w: here w = 1 drops and Ho's law builds.
        assert!(law(1.0).curvature(phi, f, w) < 0.0 && ho > 0.0);
    }
}
