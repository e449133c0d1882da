//! `auger drill-ahead`: the drill-ahead model's reachable depth for a list of stabilizer
//! spacings against none, and the spacing whose stabilizers buy the most depth each.

use std::path::PathBuf;

use anyhow::{Context, Result};
use serde::Serialize;

use auger::backend::BackendChoice;
use auger::drill::economy::{self, Tradeoff};
use auger::drill::DrillGroup;
use auger::report::outdir::OutDir;
use auger::report::{atomic, plot};
use auger::reproduce::calibrate::Calibration;
use auger::reproduce::field::{field_rod, predict, FieldModel, FieldPrediction};
use auger::reproduce::paper;

#[derive(clap::Args, Debug)]
pub struct DrillArgs {
    /// The calibration JSON `auger calibrate` writes: the cutting law's scale and the bit's
    /// steerability, and the cylinder area the pressure increments are read on.
    #[arg(long)]
    pub calibration: PathBuf,
    /// Stabilizer spacings to drill (m), comma-separated; no stabilizers is always drilled as
    /// the baseline.
    #[arg(long, value_delimiter = ',', default_value = "2,3,4,6,8,10,12")]
    pub spacings: Vec<f64>,
    /// Holes per layout (the same holes in every layout).
    #[arg(long, default_value_t = 16)]
    pub holes: u32,
    /// At most this many 1.5 m sections per hole.
    #[arg(long, default_value_t = 40)]
    pub max_sections: u32,
    /// Each section's vibration run (s), of which the first half settles [default: the
    /// calibration's, else 2].
    #[arg(long)]
    pub duration: Option<f64>,
    /// Static steps of the path per section.
    #[arg(long, default_value_t = 6)]
    pub steps_per_section: u32,
    /// Any rod parameter by its JSON name, as `simulate --set` (repeatable): e.g.
    /// stabilizer_oversize_m=0.06.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    #[arg(long, default_value_t = 4)]
    pub seed: u64,
    /// Backend: auto, cpu or gpu.
    #[arg(long, default_value = "auto")]
    pub backend: BackendChoice,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Output folder for drill.json, drill.md and depth_per_stabilizer.svg.
    #[arg(long, default_value = "out/drill")]
    pub out: PathBuf,
}

#[derive(Serialize)]
struct DrillReport<'a> {
    calibration: &'a Calibration,
    model: &'a FieldModel,
    /// The rod drilled, `--set` applied.
    rod: &'a auger::Params,
    groups: Vec<FieldPrediction>,
    tradeoff: &'a [Tradeoff],
    most_depth_per_stabilizer_m: Option<f64>,
    holes: &'a [DrillGroup],
    backend: String,
    wall_s: f64,
}

pub fn run(a: DrillArgs) -> Result<()> {
    for &s in &a.spacings {
        if !(s.is_finite() && s > 0.0) {
            anyhow::bail!("invalid --spacings: {s} (each must be a positive number of metres)");
        }
    }
    let text = std::fs::read_to_string(&a.calibration)
        .with_context(|| format!("cannot read --calibration {}", a.calibration.display()))?;
    let calibration: Calibration = serde_json::from_str(&text).with_context(|| {
        format!(
            "--calibration {} is not a calibration from `auger calibrate`",
            a.calibration.display()
        )
    })?;
    // χ was fitted with runs of the calibration's length: another length is the user's choice,
    // said once, because it moves the depths (2 → 4 s: +8 % for no stabilizers).
    let duration = match (a.duration, calibration.field_duration_s) {
        (Some(d), Some(c)) if d != c => {
            eprintln!(
                "note: --duration {d} s, but the steerability was fitted with {c} s runs; the depths are not the calibrated model's"
            );
            d
        }
        (Some(d), _) => d,
        (None, c) => c.unwrap_or(2.0),
    };
    let mut rod = field_rod(calibration.specific_energy_ratio)?;
    super::apply_sets(&mut rod, &a.set)?;
    rod.validate()?;
    let model = FieldModel {
        max_sections: a.max_sections,
        holes: a.holes,
        duration_s: duration,
        settle_s: 0.5 * duration,
        steps_per_section: a.steps_per_section,
        seed: a.seed,
        // The course the steerability was fitted with.
        course: calibration.field_hole_course,
    };
    let out = OutDir::claim(&a.out)?;
    let engine = super::engine(a.backend, a.threads)?;
    let start = std::time::Instant::now();
    let mut layouts: Vec<Option<f64>> = a.spacings.iter().map(|&s| Some(s)).collect();
    layouts.push(None);
    let groups = model.drill(
        &engine,
        &rod,
        calibration.field_steerability,
        &layouts,
        &|s| eprintln!("{s}"),
    )?;
    let (stabilized, none) = groups.split_at(groups.len() - 1);
    let rows = economy::tradeoff(stabilized, &none[0]);
    let predictions: Vec<FieldPrediction> = groups
        .iter()
        .map(|g| predict(g, calibration.field_cylinder_area_m2))
        .collect();
    let none_depth = predictions[predictions.len() - 1].depth_m.mean;
    let table = format!(
        "# auger drill-ahead\n\nNo stabilizers: {none_depth:.1} m.\n\n{}",
        economy::markdown(&rows, paper::FIELD_SECTION_M)
    );
    plot::depth_tradeoff(&out.join("depth_per_stabilizer.svg"), &rows, none_depth)?;
    atomic::write(&out.join("drill.md"), table.as_bytes())?;
    let report = DrillReport {
        calibration: &calibration,
        model: &model,
        rod: &rod,
        groups: predictions,
        tradeoff: &rows,
        most_depth_per_stabilizer_m: economy::most_depth_per_stabilizer(
            &rows,
            paper::FIELD_SECTION_M,
        )
        .map(|t| t.spacing_m),
        holes: &groups,
        backend: format!("{} ({})", engine.kind(), engine.device()),
        wall_s: start.elapsed().as_secs_f64(),
    };
    atomic::write_json(&out.join("drill.json"), &report)?;
    println!("{table}");
    println!(
        "wrote {} ({:.1} s on the {} backend)",
        out.join("drill.json").display(),
        report.wall_s,
        engine.kind()
    );
    Ok(())
}
