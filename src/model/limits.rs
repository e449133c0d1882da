//! What the model can be trusted with: the largest time step that resolves an instance's
//! fastest explicit time scales, and the plausible range of every parameter a user sets.
//!
//! The step is implicit (Houbolt or Newmark) in the rod's linear part and explicit in
//! everything the state predicts: the gap element, the regularised wall friction, the bit law
//! and the pick forcing. Each of those has a time scale set by the instance's parameters; the
//! step must be a stated fraction of the shortest. The fractions come from the Δt-halving study
//! in docs/guide/safety.md ("Time step"): on the paper's cases (f = 4.65, 3.7, 2.7, with and without
//! stabilizers, 10 s) a step at the limit changes no observable by more than 1 % against Δt/2
//! (`tests/step_limit.rs` keeps it so), with the friction regularisation at 0.1 m/s. The
//! regularised friction's own time scale sets no step: its stiff slope is implicit in each chain
//! (`implicit_friction`); with the explicit friction of the builds before it is flagged, not
//! refused (`friction_step`).

use crate::error::{Error, Result};
use crate::model::params::Params;

/// Steps per period of the stiffest contact (a node's mass on the wall or stabilizer spring).
pub const CONTACT_STEPS_PER_PERIOD: f64 = 25.0;
/// Steps per friction time τ_f = J·v_reg/(μ·W·R²): the time in which the regularised
/// friction's slope (μ·W/v_reg, explicit) changes a resting node's spin by v_reg/R.
pub const FRICTION_STEPS_PER_TIME: f64 = 7.5;
/// Steps per pick passage 2π/(n_picks·Ω), the bit's fastest forcing.
pub const PICK_STEPS_PER_PERIOD: f64 = 200.0;
/// Steps per knot interval of the pick-load perturbation (a fifth of its correlation time).
pub const KNOT_STEPS_PER_INTERVAL: f64 = 5.0;
/// Steps over the drive's spin-up, when there is one.
pub const SPIN_UP_STEPS: f64 = 50.0;
/// Steps per period of the bit on the face's cutting stiffness n·W_c/δ (`depth_of_cut`), which
/// the step takes explicitly, as the gap element's.
pub const CUTTING_STEPS_PER_PERIOD: f64 = 25.0;
/// Steps for the nominal bit to turn through one bin of its rock profile: a bit turning up to
/// this many times its nominal speed still crosses at most one bin centre a step.
pub const PROFILE_STEPS_PER_BIN: f64 = 4.0;

/// The largest step for one instance and the time scale that sets it.
#[derive(Clone, Debug, PartialEq)]
pub struct StepLimit {
    pub dt_max_s: f64,
    /// What sets it, in words with its numbers (e.g. "the stabilizer contact's period ...").
    pub reason: String,
}

/// The largest step that resolves every explicit time scale of `p`.
pub fn step_limit(p: &Params) -> StepLimit {
    use std::f64::consts::TAU;
    let dl = p.cell_length_m();
    let node_mass = p.mass_per_m() * dl;
    let fitted = crate::model::stabilizer::fitted(p);
    let mut scales: Vec<(f64, String)> = vec![];
    let mut contact = |what: &str, k: f64| {
        let period = TAU * (node_mass / k).sqrt();
        scales.push((
            period / CONTACT_STEPS_PER_PERIOD,
            format!(
                "the {what} contact's period {:.3} ms (node mass {node_mass:.1} kg on {k:.3e} N/m) over {CONTACT_STEPS_PER_PERIOD}",
                1e3 * period
            ),
        ));
    };
    contact("wall", p.wall_stiffness_n_per_m());
    if fitted {
        contact("stabilizer", p.stabilizer_stiffness_n_per_m);
    }
    let pick_period = TAU / (p.picks as f64 * p.omega_rad_s());
    scales.push((
        pick_period / PICK_STEPS_PER_PERIOD,
        format!(
            "the pick passage period {:.2} ms ({} picks at {} rev/min) over {PICK_STEPS_PER_PERIOD}",
            1e3 * pick_period,
            p.picks,
            p.rotary_speed_rpm
        ),
    ));
    if p.perturbation_std > 0.0 {
        let knot = crate::model::instance::knot_interval_s(p);
        scales.push((
            knot / KNOT_STEPS_PER_INTERVAL,
            format!(
                "the perturbation's knot interval {:.2} ms over {KNOT_STEPS_PER_INTERVAL}",
                1e3 * knot
            ),
        ));
    }
    if p.bit_law == crate::model::params::BitLaw::DepthOfCut {
        let law = crate::model::bit::CuttingLaw::new(p);
        let stiffness = p.picks as f64 * law.cutting_weight_n / law.depth_of_cut_m;
        if stiffness > 0.0 {
            let period = TAU * (p.bit_mass_kg / stiffness).sqrt();
            scales.push((
                period / CUTTING_STEPS_PER_PERIOD,
                format!(
                    "the bit's period {:.3} ms on the face's cutting stiffness {stiffness:.3e} N/m (mass {:.1} kg) over {CUTTING_STEPS_PER_PERIOD}",
                    1e3 * period,
                    p.bit_mass_kg
                ),
            ));
        }
        let bin_time = TAU / (p.rock_profile_bins as f64 * p.omega_rad_s());
        scales.push((
            bin_time / PROFILE_STEPS_PER_BIN,
            format!(
                "the rock profile's bin passage {:.3} ms ({} bins at {} rev/min) over {PROFILE_STEPS_PER_BIN}",
                1e3 * bin_time,
                p.rock_profile_bins,
                p.rotary_speed_rpm
            ),
        ));
    }
    if p.spin_up_s > 0.0 {
        scales.push((
            p.spin_up_s / SPIN_UP_STEPS,
            format!("the spin-up {} s over {SPIN_UP_STEPS}", p.spin_up_s),
        ));
    }
    let (dt_max_s, reason) = scales
        .into_iter()
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .expect("the contact scale is always there");
    StepLimit { dt_max_s, reason }
}

/// The explicit regularised friction's step: τ_f/`FRICTION_STEPS_PER_TIME` with
/// τ_f = J·v_reg/(μ·W·R²) for the wall (and the stabilizers when fitted). Not part of
/// `step_limit`: with the paper preset's v_reg = 0.01 m/s it is 2e-5 s, which the implicit
/// friction (the default) does not need; with the explicit friction a step above it is flagged
/// (`friction_warning`), not refused (its peaks then move by up to 8 % with Δt: docs/VALIDATION.md,
/// "Converged at the default step"). With v_reg = 0.1 m/s it is 2e-4 s.
pub fn friction_step(p: &Params) -> Option<StepLimit> {
    let dl = p.cell_length_m();
    let node_inertia = p.density_kg_m3 * p.polar_moment_m4 * dl;
    let node_weight = p.mass_per_m() * dl * p.gravity_m_s2 * p.incline_deg.to_radians().cos();
    let mut kinds = vec![("wall", p.wall_friction, p.rod_radius_m())];
    if crate::model::stabilizer::fitted(p) {
        kinds.push((
            "stabilizer",
            p.stabilizer_friction,
            p.rod_radius_m() + 0.5 * p.stabilizer_oversize_m,
        ));
    }
    kinds
        .into_iter()
        .filter(|&(_, mu, _)| mu > 0.0 && node_weight > 0.0)
        .map(|(what, mu, radius)| {
            let tau = node_inertia * p.friction_regularisation_m_s / (mu * node_weight * radius * radius);
            StepLimit {
                dt_max_s: tau / FRICTION_STEPS_PER_TIME,
                reason: format!(
                    "the {what} friction's time {:.3} ms (μ = {mu}, v_reg = {} m/s) over {FRICTION_STEPS_PER_TIME}",
                    1e3 * tau,
                    p.friction_regularisation_m_s
                ),
            }
        })
        .min_by(|a, b| a.dt_max_s.total_cmp(&b.dt_max_s))
}

/// A flag when `p`'s step does not resolve the regularised friction (see `friction_step`). With
/// `implicit_friction` (the default) the friction's stiff slope is in each chain's pivot and
/// its time scale sets no step (docs/VALIDATION.md, "The friction, implicit"): no flag.
pub fn friction_warning(p: &Params) -> Option<String> {
    if p.implicit_friction {
        return None;
    }
    let f = friction_step(p)?;
    (p.dt_s > f.dt_max_s * (1.0 + 1e-9)).then(|| {
        format!(
            "dt_s = {} does not resolve the explicit regularised wall friction (needs {:.2e} s: {}); stick–slip observables (peak axial velocity, bit speed, penetration) may change by 10 % or more with dt_s; implicit_friction = true (the default) resolves it at any step",
            p.dt_s, f.dt_max_s, f.reason
        )
    })
}

/// Refuses a step above `p`'s limit unless `allow_coarse` (the expert override).
pub fn check_step(p: &Params, allow_coarse: bool) -> Result<()> {
    let limit = step_limit(p);
    if p.dt_s > limit.dt_max_s * (1.0 + 1e-9) && !allow_coarse {
        return Err(Error::invalid(
            "dt_s",
            p.dt_s,
            &format!(
                "above the largest step that resolves this rod, {:.3e} s ({}); use a smaller dt_s, or allow_coarse_dt to run anyway",
                limit.dt_max_s, limit.reason
            ),
        ));
    }
    Ok(())
}

/// Everything a run checks of one instance before its first step: refuses what lies outside
/// the model's validity or above the step limit (unless `allow_coarse_dt`), and returns the
/// warnings, each with the field it names: implausible values, and an unresolved friction step
/// when `step_chosen` (the user set `dt_s`; the preset's own step is documented instead).
pub fn check(
    p: &Params,
    allow_coarse_dt: bool,
    step_chosen: bool,
) -> Result<Vec<(&'static str, String)>> {
    validity(p)?;
    check_step(p, allow_coarse_dt)?;
    let mut warnings: Vec<(&'static str, String)> = implausible(p)
        .into_iter()
        .map(|w| (w.field, w.to_string()))
        .collect();
    if step_chosen {
        warnings.extend(friction_warning(p).map(|w| ("dt_s", w)));
    }
    Ok(warnings)
}

/// A parameter outside its plausible range.
#[derive(Clone, Debug, PartialEq)]
pub struct Implausible {
    pub field: &'static str,
    pub value: f64,
    pub low: f64,
    pub high: f64,
    pub what: &'static str,
}

impl std::fmt::Display for Implausible {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} = {} is outside the plausible range {}..{} ({})",
            self.field, self.value, self.low, self.high, self.what
        )
    }
}

/// (field, low, high, what) of every parameter a sweep or `--set` commonly changes: values
/// seen in auger drilling and in the open drill-string models docs/MODEL.md cites. Outside them the
/// run goes on with a warning; `validity` refuses what the model cannot represent at all.
pub const PLAUSIBLE: &[(&str, f64, f64, &str)] = &[
    (
        "hardness_f",
        0.3,
        8.0,
        "coal and soft rock, Protodyakonov f",
    ),
    (
        "clearance_m",
        0.005,
        0.2,
        "radial gap between flight and hole wall",
    ),
    (
        "rotary_speed_rpm",
        10.0,
        200.0,
        "auger drills turn at tens of rev/min",
    ),
    ("feed_speed_m_per_min", 0.05, 10.0, "auger feed rates"),
    ("wall_friction", 0.05, 0.8, "steel on coal"),
    ("axial_friction", 0.05, 0.8, "steel on coal"),
    (
        "stabilizer_friction",
        0.02,
        0.5,
        "steel stabilizer frame on coal",
    ),
    (
        "wall_stiffness_per_hardness_n_per_m",
        1e5,
        1e8,
        "per node and per unit f",
    ),
    (
        "stabilizer_stiffness_n_per_m",
        1e6,
        1e9,
        "steel frame on coal",
    ),
    ("wall_yield_m", 1e-4, 0.01, "the wall's elastic deformation"),
    ("wall_damping_ratio", 0.0, 1.0, "fraction of critical"),
    ("perturbation_std", 0.0, 0.5, "relative pick-load scatter"),
    (
        "perturbation_correlation_s",
        0.005,
        1.0,
        "coal inhomogeneity time",
    ),
    (
        "specific_energy_ratio",
        0.02,
        3.0,
        "ε/σ_c of the cutting law",
    ),
    ("cutting_force_ratio", 0.1, 2.0, "Detournay's ζ"),
    ("incline_deg", -30.0, 30.0, "coal seam dip"),
    ("length_m", 3.0, 200.0, "drill string length"),
    (
        "friction_regularisation_m_s",
        0.01,
        0.3,
        "below the 1.4 m/s surface speed",
    ),
    (
        "density_kg_m3",
        2000.0,
        20000.0,
        "the rod's material (steel 7850)",
    ),
];

/// The plausible (low, high) of `field`, where `PLAUSIBLE` lists it.
pub fn plausible_range(field: &str) -> Option<(f64, f64)> {
    PLAUSIBLE
        .iter()
        .find(|(f, ..)| *f == field)
        .map(|&(_, low, high, _)| (low, high))
}

/// Every parameter of `p` outside its plausible range.
pub fn implausible(p: &Params) -> Vec<Implausible> {
    let json = p.to_json();
    let mut out = vec![];
    for &(field, low, high, what) in PLAUSIBLE {
        if let Some(value) = json.get(field).and_then(|v| v.as_f64()) {
            if value < low || value > high {
                out.push(Implausible {
                    field,
                    value,
                    low,
                    high,
                    what,
                });
            }
        }
    }
    // The statistics are taken after settling: a drive still spinning up then is observed as
    // if at speed.
    if p.spin_up_s > p.settle_s {
        out.push(Implausible {
            field: "spin_up_s",
            value: p.spin_up_s,
            low: 0.0,
            high: p.settle_s,
            what: "longer than settle_s: the drive is still spinning up while the run is observed",
        });
    }
    if let Some(s) = p.stabilizer_spacing_m {
        if s < p.cell_length_m() {
            out.push(Implausible {
                field: "stabilizer_spacing_m",
                value: s,
                low: p.cell_length_m(),
                high: p.length_m,
                what: "closer than one cell puts a stabilizer on every node",
            });
        }
    }
    out
}

/// The likeliest cause of a divergence of `p`, in words: its implausible values if any, else a
/// buckling load its weight on bit passes (where the beam-column feels it), else the step's
/// share of its limit, else the stiff inputs that usually drive one.
pub fn likely_divergence_cause(p: &Params) -> String {
    let odd = implausible(p);
    if !odd.is_empty() {
        let list: Vec<String> = odd.iter().map(|i| i.to_string()).collect();
        return format!("likely cause: {}", list.join("; "));
    }
    let buckled = crate::model::buckling::Buckling::at_weight_on_bit(p).warnings();
    if p.geometric_stiffness && !buckled.is_empty() {
        return format!("likely cause: {}", buckled.join("; "));
    }
    let limit = step_limit(p);
    if p.dt_s > limit.dt_max_s {
        return format!(
            "likely cause: dt_s = {} is above the step limit {:.3e} s ({})",
            p.dt_s, limit.dt_max_s, limit.reason
        );
    }
    format!(
        "likely cause: a wall too stiff or too rough for the rod (hardness_f = {}, wall_stiffness_per_hardness_n_per_m = {:e}, wall_friction = {}, wall_yield_m = {}); try a smaller dt_s",
        p.hardness_f, p.wall_stiffness_per_hardness_n_per_m, p.wall_friction, p.wall_yield_m
    )
}

/// Refuses what lies outside the model's validity (not merely implausible).
pub fn validity(p: &Params) -> Result<()> {
    // Protodyakonov's scale ends at 20 (the hardest rock); past it σ_c = 10·f MPa is no coal
    // and the cutting law's torque spins the bit backwards.
    if p.hardness_f > 20.0 {
        return Err(Error::invalid(
            "hardness_f",
            p.hardness_f,
            "past the Protodyakonov scale's 20 (σ_c = 10·f MPa is no longer coal or rock)",
        ));
    }
    if p.clearance_m >= p.bit_radius_m() {
        return Err(Error::invalid(
            "clearance_m",
            p.clearance_m,
            &format!(
                "must be smaller than the hole's radius {} m (bit_diameter_m/2)",
                p.bit_radius_m()
            ),
        ));
    }
    // A hole that holds none of the rod's nodes leaves only the bit's, which has no wall
    // contact: the rod would be all free span, with no wall to report.
    if let Some(depth) = p.hole_depth_m {
        let half_cell = 0.5 * p.cell_length_m();
        if depth < half_cell {
            return Err(Error::invalid(
                "hole_depth_m",
                depth,
                &format!(
                    "must reach the rod's last node, half a cell ({half_cell} m) from the bit"
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_preset_is_within_its_limit_and_plausible() {
        for spacing in [None, Some(4.0)] {
            let mut p = Params::paper();
            p.stabilizer_spacing_m = spacing;
            let l = step_limit(&p);
            assert!(p.dt_s <= l.dt_max_s, "{spacing:?}: {l:?}");
            assert!(implausible(&p).is_empty());
            validity(&p).unwrap();
        }
    }

    #[test]
    fn the_papers_explicit_friction_is_flagged_and_a_wider_regularisation_or_implicit_is_not() {
        let mut p = Params::paper();
        assert!(friction_warning(&p).is_none(), "implicit by default");
        p.implicit_friction = false;
        assert!(friction_warning(&p).is_some());
        p.friction_regularisation_m_s = 0.1;
        assert!(friction_warning(&p).is_none(), "{:?}", friction_step(&p));
    }

    #[test]
    fn the_contact_limit_scales_with_the_contact_period() {
        // With friction off and a long correlation time the contact sets the limit, so four
        // times the stiffness halves it (T = 2π√(m/k)).
        let mut p = Params::paper();
        p.wall_friction = 0.0;
        p.perturbation_std = 0.0;
        p.wall_stiffness_per_hardness_n_per_m = 4.0e7;
        let a = step_limit(&p);
        p.wall_stiffness_per_hardness_n_per_m = 1.6e8;
        let b = step_limit(&p);
        assert!(a.reason.contains("wall contact"), "{a:?}");
        assert!((a.dt_max_s / b.dt_max_s - 2.0).abs() < 1e-9);
    }

    #[test]
    fn a_step_above_the_limit_is_refused_by_name_unless_allowed() {
        let mut p = Params::paper();
        p.dt_s = 0.005;
        let e = check_step(&p, false).unwrap_err().to_string();
        assert!(
            e.starts_with("invalid dt_s = 0.005: above the largest step"),
            "{e}"
        );
        check_step(&p, true).unwrap();
    }

    #[test]
    fn implausible_values_are_named() {
        let mut p = Params::paper();
        p.rotary_speed_rpm = 1e6;
        p.clearance_m = 0.25;
        let found: Vec<&str> = implausible(&p).iter().map(|i| i.field).collect();
        assert_eq!(found, ["clearance_m", "rotary_speed_rpm"]);
        p.hardness_f = 100.0;
        assert!(validity(&p)
            .unwrap_err()
            .to_string()
            .contains("hardness_f = 100"));
    }
}
