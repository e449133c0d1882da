//! `auger drill-ahead`: the drill-ahead model's reachable depth for a list of stabilizer
//! spacings against none, and the spacing whose stabilizers buy the most depth each.

use std::path::PathBuf;

use anyhow::Result;
use serde::Serialize;

use auger::backend::BackendChoice;
use auger::drill::economy::{self, Tradeoff};
use auger::drill::steering::TiltWeight;
use auger::drill::DrillGroup;
use auger::drill::STUDY_PARAMETERS;
use auger::low_level::plot;
use auger::output::atomic;
use auger::output::outdir::OutDir;
use auger::reproduce::calibrate::Calibration;
use auger::reproduce::calibration_file;
use auger::reproduce::field::{drill_ahead, field_rod, predict, FieldModel, FieldPrediction};
use auger::reproduce::paper;
use auger::sweep::estimate;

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
    /// The steering law's tilt weight w: κ = χ·(w·φ + F/W)/ℓ_b (1: as calibrated; 1/χ: Ho's
    /// bit, cutting along its axis; 0: the side force alone).
    #[arg(long, default_value = "1")]
    pub tilt_weight: TiltWeight,
    /// The first stabilizer's distance from the bit (m), e.g. 0.77 (the first rod joint);
    /// the others follow every spacing [default: one spacing back].
    #[arg(long)]
    pub first_stabilizer_m: Option<f64>,
    /// Static steps of the path per section.
    #[arg(long, default_value_t = 6)]
    pub steps_per_section: u32,
    /// Any rod parameter by its JSON name, as `simulate --set` (repeatable): e.g.
    /// stabilizer_oversize_m=0.06.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    #[arg(long, default_value_t = 4)]
    pub seed: u64,
    /// Run even with a step (`--set dt_s=...`) above the limit that resolves the contact and
    /// friction (experts: the depths are then not converged in Δt; drill.json says so).
    #[arg(long)]
    pub allow_coarse_dt: bool,
    /// Backend: auto, cpu or gpu.
    #[arg(long, default_value = "auto")]
    pub backend: BackendChoice,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Bracket the verdict: drill every combination of the choices the paper does not fix
    /// (geometric stiffness on or off; tilt weight 1, 1/χ, 0; bit pinned or clamped; E printed
    /// or steel's; first stabilizer one spacing back or at the first joint), each with χ
    /// recalibrated on group 4, and claim a sign only where all agree (bracket.json,
    /// bracket.md).
    #[arg(long)]
    pub bracket: bool,
    #[command(flatten)]
    pub progress: super::progress::ProgressArgs,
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
    /// What the conclusions depend on: censored holes, diverged holes, intervals that do not
    /// exist (each also on the console and in drill.md).
    warnings: &'a [String],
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
    refuse_study_sets(&a.set)?;
    let chosen = !a.set.is_empty()
        || a.tilt_weight != TiltWeight::Fixed(1.0)
        || a.first_stabilizer_m.is_some();
    if a.bracket && chosen {
        anyhow::bail!(
            "invalid --bracket with --set, --tilt-weight or --first-stabilizer-m: the bracket sets the choices itself"
        );
    }
    if let Some(d) = a.first_stabilizer_m {
        if !(d.is_finite() && d > 0.0) {
            anyhow::bail!(
                "invalid --first-stabilizer-m = {d}: a positive distance from the bit in m"
            );
        }
    }
    // The folder first, as `sweep` claims it: a refused run leaves no earlier result there.
    let out = OutDir::claim(&a.out)?;
    let calibration = calibration_file::read(&a.calibration).map_err(|e| match e {
        auger::Error::File { path, message } => {
            anyhow::anyhow!("invalid --calibration = {path}: {message}")
        }
        other => other.into(),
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
    if a.tilt_weight != TiltWeight::Fixed(1.0) {
        eprintln!(
            "note: --tilt-weight: {} but the steerability was calibrated with w = 1, so group 4's depth is no longer the calibrated 27 m",
            a.tilt_weight
        );
    }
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
        tilt_weight: a.tilt_weight,
        first_stabilizer_m: a.first_stabilizer_m,
    };
    let mut layouts: Vec<Option<f64>> = a.spacings.iter().map(|&s| Some(s)).collect();
    layouts.push(None);
    // Every rod the study will run, checked before any runs, as `sweep` checks its rods.
    let study = drill_ahead(&model, calibration.field_steerability);
    let step_chosen = a.set.iter().any(|kv| kv.trim_start().starts_with("dt_s"));
    let show = super::progress::Renderer::new(&a.progress);
    for (_, w) in study.preflight(&rod, &layouts, a.allow_coarse_dt, step_chosen)? {
        show.warn(&w);
    }
    // What the step limit would have refused, kept to mark the outputs.
    let coarse = match a.allow_coarse_dt {
        true => study
            .preflight(&rod, &layouts, false, false)
            .err()
            .map(|e| e.to_string()),
        false => None,
    };
    check_size(&study, &layouts, &rod, &a.out)?;
    if a.bracket {
        return run_bracket(&a, &model, &calibration, &out);
    }
    let engine = super::engine(a.backend, a.threads)?;
    let start = std::time::Instant::now();
    let groups = model.drill(
        &engine,
        &rod,
        calibration.field_steerability,
        &layouts,
        &show,
    )?;
    show.finish();
    let (stabilized, none) = groups.split_at(groups.len() - 1);
    let rows = economy::tradeoff(stabilized, &none[0]);
    let predictions: Vec<FieldPrediction> = groups
        .iter()
        .map(|g| predict(g, calibration.field_cylinder_area_m2))
        .collect();
    let baseline = &predictions[predictions.len() - 1];
    let mut caveats = economy::caveats(&groups, model.max_length_m());
    if let Some(why) = &coarse {
        caveats.push(format!(
            "run with --allow-coarse-dt above the step limit ({why}): the depths are not converged in the step"
        ));
    }
    for c in &caveats {
        eprintln!("warning: {c}");
    }
    let table = format!(
        "# auger drill-ahead\n\nNo stabilizers: {}.\n\n{}{}",
        economy::depth_text(&baseline.depth_m, baseline.censored, model.max_length_m()),
        economy::markdown(
            &rows,
            baseline.censored,
            paper::FIELD_SECTION_M,
            model.max_length_m()
        ),
        caveats
            .iter()
            .map(|c| format!("\n**Warning:** {c}\n"))
            .collect::<String>()
    );
    plot::depth_tradeoff(
        &out.join("depth_per_stabilizer.svg"),
        &rows,
        baseline.depth_m.mean,
    )?;
    atomic::write(&out.join("drill.md"), table.as_bytes())?;
    let info = auger::report::pages::RunInfo {
        input_name: a.calibration.display().to_string(),
        input_text: std::fs::read_to_string(&a.calibration).unwrap_or_default(),
        backend: format!("{} ({})", engine.kind(), engine.device()),
        wall_s: Some(start.elapsed().as_secs_f64()),
        stopped: None,
        warnings: show.warnings(),
    };
    let verdict = economy::verdict(
        &rows,
        baseline.censored,
        paper::FIELD_SECTION_M,
        model.max_length_m(),
    );
    let page = auger::report::pages::drill(
        &out.path,
        &rows,
        (&baseline.depth_m, baseline.censored),
        &verdict,
        &caveats,
        &info,
        model.max_length_m(),
    )?;
    auger::report::html::write(&out.path, &page)?;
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
        warnings: &caveats,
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

/// `--bracket`: every combination of the open choices, recalibrated, and the verdict per layout.
fn run_bracket(
    a: &DrillArgs,
    model: &FieldModel,
    calibration: &Calibration,
    out: &OutDir,
) -> Result<()> {
    use auger::reproduce::bracket::{self, Choice};
    let engine = super::engine(a.backend, a.threads)?;
    let show = super::progress::Renderer::new(&a.progress);
    let start = std::time::Instant::now();
    let b = bracket::bracket(
        &engine,
        model,
        calibration.specific_energy_ratio,
        &a.spacings,
        &Choice::all(),
        &show,
    )?;
    show.finish();
    let md = format!(
        "# auger drill-ahead --bracket\n\n{}",
        bracket::markdown(&b, &a.spacings)
    );
    atomic::write(&out.join("bracket.md"), md.as_bytes())?;
    atomic::write_json(
        &out.join("bracket.json"),
        &serde_json::json!({
            "model": model,
            "calibration": calibration,
            "bracket": b,
            "backend": format!("{} ({})", engine.kind(), engine.device()),
            "wall_s": start.elapsed().as_secs_f64(),
        }),
    )?;
    println!("{md}");
    println!("wrote {}", out.join("bracket.json").display());
    Ok(())
}

/// A `--set` of a parameter the study sets itself would be silently overridden: refused.
fn refuse_study_sets(sets: &[String]) -> Result<()> {
    for kv in sets {
        let key = kv.split_once('=').map_or(kv.as_str(), |(k, _)| k).trim();
        if STUDY_PARAMETERS.contains(&key) {
            let instead = match key {
                "duration_s" | "settle_s" => "use --duration",
                "specific_energy_ratio" => "it is the calibration's",
                "stabilizer_spacing_m" | "stabilizer_positions_m" => "use --spacings",
                "hole_depth_m" => "each section's rod is in the hole it has drilled",
                _ => "the study sets it per hole and section",
            };
            anyhow::bail!(
                "invalid --set {kv}: drill-ahead sets {key} itself ({instead}); leave it out"
            );
        }
    }
    Ok(())
}

/// Memory for every hole of every layout, and disk for drill.json, before anything runs.
fn check_size(
    study: &auger::drill::DrillAhead,
    layouts: &[Option<f64>],
    rod: &auger::Params,
    out: &std::path::Path,
) -> Result<()> {
    let holes = study.holes;
    let need = study.peak_bytes(layouts.len(), rod);
    if let Some((need, have)) = estimate::memory_shortfall(need, estimate::available_memory()) {
        anyhow::bail!(
            "invalid --holes = {holes}: {} layouts of {holes} holes need about {need:.1} GB of memory, this machine has {have:.1} GB available; drill fewer holes or layouts",
            layouts.len()
        );
    }
    let disk = study.report_bytes(layouts.len());
    let probe = out
        .ancestors()
        .find(|d| d.is_dir())
        .unwrap_or(std::path::Path::new("."));
    if let Some(free) = estimate::free_disk(probe) {
        if disk > free {
            anyhow::bail!(
                "invalid --holes = {holes}: drill.json needs up to {:.1} GB of disk in {}, which has {:.1} GB free; drill fewer holes",
                disk as f64 / 1e9,
                out.display(),
                free as f64 / 1e9
            );
        }
    }
    Ok(())
}
