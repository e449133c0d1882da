//! `auger statics`: the BHA analysis of the rod at rest in a straight hole (`model::bha`),
//! with its load against the rod's buckling loads (`model::buckling`).

use std::io::Write;

use anyhow::{bail, Result};
use serde::Serialize;

use auger::model::bha::{self, BhaResult, BhaSetup};
use auger::model::buckling::{Buckling, SpanState};

use super::RodArgs;

#[derive(clap::Args, Debug)]
pub struct StaticsArgs {
    /// The rod flags (bit_rotational_stiffness_n_m_per_rad among the rod's keys); --set also
    /// takes the analysis's own: weight_on_bit_n, geometric_stiffness,
    /// stabilizer_positions_from_bit_m (a list), stabilizer_clearance_m, element_m.
    #[command(flatten)]
    pub rod: RodArgs,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// The keys `--set` gives the analysis rather than the rod.
const ANALYSIS_KEYS: &[&str] = &[
    "weight_on_bit_n",
    "geometric_stiffness",
    "stabilizer_positions_from_bit_m",
    "stabilizer_clearance_m",
    "element_m",
];

#[derive(Serialize)]
struct Report<'a> {
    setup: &'a BhaSetup,
    #[serde(flatten)]
    result: &'a BhaResult,
    /// The weight on bit against the rod's buckling loads: the solve is in the vertical plane
    /// and cannot see the sideways (sinusoidal) buckling these state.
    buckling: &'a Buckling,
    /// One line per critical load the weight on bit passes.
    warnings: Vec<String>,
}

pub fn run(a: StaticsArgs) -> Result<()> {
    let (analysis, rest): (Vec<&String>, Vec<&String>) = a.rod.set.iter().partition(|kv| {
        let key = kv.split_once('=').map_or(kv.as_str(), |(k, _)| k).trim();
        ANALYSIS_KEYS.contains(&key)
    });
    let mut rod_args = a.rod.clone();
    rod_args.set = rest.into_iter().cloned().collect();
    // A spacing means stabilizers every s m back from the bit, as the drill-ahead model fits
    // them; the rod itself is analysed bare.
    let spacing = rod_args.spacing.take();
    // A static analysis takes no time step: the step limit is not its to refuse.
    rod_args.allow_coarse_dt = true;
    let p = rod_args.params()?;
    let mut setup = BhaSetup::of(&p);
    if let Some(s) = spacing.filter(|s| s != "none") {
        let s: f64 = s
            .parse()
            .ok()
            .filter(|s: &f64| s.is_finite() && *s > 0.0)
            .ok_or_else(|| {
                anyhow::anyhow!("invalid --spacing = {s}: a positive number of metres or none")
            })?;
        setup.stabilizers_from_bit_m = (1..)
            .map(|k| k as f64 * s)
            .take_while(|&d| d < p.length_m)
            .collect();
    }
    for kv in analysis {
        let (key, value) = kv.split_once('=').expect("partitioned on its key");
        let (key, value) = (key.trim(), value.trim());
        let number = || -> Result<f64> {
            value
                .parse()
                .map_err(|_| anyhow::anyhow!("invalid --set {key} = {value}: not a number"))
        };
        match key {
            "weight_on_bit_n" => setup.weight_on_bit_n = number()?,
            "stabilizer_clearance_m" => setup.stabilizer_clearance_m = number()?,
            "element_m" => setup.element_m = number()?,
            "geometric_stiffness" => {
                setup.geometric_stiffness = match value {
                    "true" => true,
                    "false" => false,
                    _ => bail!("invalid --set geometric_stiffness = {value}: true or false"),
                }
            }
            "stabilizer_positions_from_bit_m" => {
                let list: serde_json::Value = serde_json::from_str(value).map_err(|_| {
                    anyhow::anyhow!(
                        "invalid --set stabilizer_positions_from_bit_m = {value}: a list of metres, e.g. [0.77, 2.27]"
                    )
                })?;
                setup.stabilizers_from_bit_m = list
                    .as_array()
                    .and_then(|v| v.iter().map(|x| x.as_f64()).collect::<Option<Vec<f64>>>())
                    .ok_or_else(|| {
                        anyhow::anyhow!(
                            "invalid --set stabilizer_positions_from_bit_m = {value}: a list of metres"
                        )
                    })?;
            }
            _ => unreachable!("an analysis key"),
        }
    }
    let buckling = Buckling::of(&p, setup.weight_on_bit_n);
    let warnings = buckling.warnings();
    // A span outside the hole past its Euler load has no equilibrium to report: say which.
    let r = bha::solve(&p, &setup).map_err(|e| {
        match (buckling.free_span_state, buckling.free_span_euler_n) {
            (Some(SpanState::Buckled), Some(euler)) => anyhow::anyhow!(
                "{e}: the {:.2} m span outside the hole buckles at {:.1} kN",
                buckling.free_span_m.unwrap_or(0.0),
                1e-3 * euler
            ),
            _ => e.into(),
        }
    })?;
    // Written, not printed: a reader that leaves (`| head`) ends the run quietly.
    let mut out = std::io::stdout().lock();
    if a.json {
        writeln!(
            out,
            "{}",
            serde_json::to_string_pretty(&Report {
                setup: &setup,
                result: &r,
                buckling: &buckling,
                warnings,
            })?
        )?;
        return Ok(());
    }
    let tendency = match r.bit_side_force_n.z {
        f if f > 0.0 => "builds",
        f if f < 0.0 => "drops",
        _ => "holds",
    };
    let at = |v: Option<f64>| v.map_or("none".to_string(), |d| format!("{d:.2} m from the bit"));
    let stabilizers: Vec<String> = setup
        .stabilizers_from_bit_m
        .iter()
        .map(|d| format!("{d}"))
        .collect();
    writeln!(
        out,
        "BHA statics: the rod in a straight hole, {} elements of {:.3} m; geometric stiffness {}; bit {}",
        r.elements,
        p.length_m / r.elements as f64,
        if setup.geometric_stiffness { "on" } else { "off" },
        if p.bit_rotational_stiffness_n_m_per_rad == 0.0 {
            "pinned".to_string()
        } else {
            format!(
                "restrained by {:e} N·m/rad",
                p.bit_rotational_stiffness_n_m_per_rad
            )
        }
    )?;
    writeln!(
        out,
        "  axial load at the bit     {:.0} N",
        r.axial_load_at_bit_n
    )?;
    writeln!(
        out,
        "  bit side force (z, up +)  {:.1} N ({tendency})",
        r.bit_side_force_n.z
    )?;
    writeln!(
        out,
        "  bit tilt (z, up +)        {:.2} mrad",
        1e3 * r.bit_tilt_rad.z
    )?;
    writeln!(
        out,
        "  first contact             {} (a rigid wall's tangency: {})",
        at(r.first_contact_from_bit_m),
        at(r.tangency_from_bit_m)
    )?;
    writeln!(
        out,
        "  stabilizers (m from bit)  {}",
        if stabilizers.is_empty() {
            "none".into()
        } else {
            format!(
                "{} at {:.4} m radial clearance",
                stabilizers.join(", "),
                setup.stabilizer_clearance_m
            )
        }
    )?;
    let kn = |v: f64| format!("{:.1} kN", 1e-3 * v);
    writeln!(
        out,
        "  buckling in the hole      {} at {}: sinusoidal (Dawson–Paslay) {}, helical {}",
        buckling.state.name(),
        kn(buckling.hole_load_n),
        kn(buckling.sinusoidal_n),
        kn(buckling.helical_n)
    )?;
    if let (Some(span), Some(euler)) = (buckling.free_span_m, buckling.free_span_euler_n) {
        writeln!(
            out,
            "  span outside the hole     {span:.2} m, Euler load {} (clamped at the chuck, pinned at the mouth)",
            kn(euler)
        )?;
    }
    for w in &warnings {
        writeln!(out, "warning: {w}")?;
    }
    Ok(())
}
