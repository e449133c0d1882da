//! `auger simulate` and `auger modes`.

use std::path::PathBuf;

use anyhow::{bail, Result};

use auger::backend::BackendChoice;
use auger::low_level::plot;
use auger::output::atomic;
use auger::report::summary;

use super::RodArgs;

#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub rod: RodArgs,
    /// Seed of the pick-load perturbations.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder.
    #[arg(long, default_value = "out/simulate")]
    pub out: PathBuf,
    /// Time-series sampling interval in s.
    #[arg(long, default_value_t = 0.005)]
    pub sample_interval: f64,
    /// Backend: auto (a hardware GPU if present, else the CPU), cpu or gpu.
    #[arg(long, default_value = "auto")]
    pub backend: BackendChoice,
}

#[derive(clap::Args, Debug)]
pub struct ModesArgs {
    #[command(flatten)]
    pub rod: RodArgs,
    /// How many of each to print.
    #[arg(long, default_value_t = 5)]
    pub count: usize,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: SimulateArgs) -> Result<()> {
    let p = &a.rod.params()?;
    let (seed, out, sample_interval) = (a.seed, a.out.as_path(), a.sample_interval);
    if !(sample_interval.is_finite() && sample_interval > 0.0) {
        bail!("invalid --sample-interval = {sample_interval}: must be > 0");
    }
    let every = ((sample_interval / p.dt_s).round() as u32).max(1);
    // Claimed before computing: an unwritable or busy folder fails now, and an earlier run's
    // summary.json (the completion marker) is gone before this run can fail.
    let _out = auger::output::outdir::OutDir::claim(out)?;
    let engine = super::engine(a.backend, 1)?;
    let sim = auger::simulate::simulate(p, seed, every, &engine)?;
    summary::write_timeseries(&out.join("timeseries.csv"), &sim)?;
    let labels: Vec<String> = p
        .measure_points_m
        .iter()
        .enumerate()
        .map(|(i, y)| format!("point {} ({y} m)", i + 1))
        .collect();
    let settle = p.settle_s;
    let trails: Vec<Vec<(f64, f64)>> = (0..p.measure_points_m.len())
        .map(|k| {
            sim.samples
                .iter()
                .filter(|s| s.time_s >= settle)
                .map(|s| {
                    let pt = s.points[k];
                    (1e3 * pt[0], 1e3 * pt[1])
                })
                .collect()
        })
        .collect();
    plot::trails(
        &out.join("trails.svg"),
        &labels,
        &trails,
        1e3 * p.clearance_m,
    )?;
    let radii: Vec<f64> = sim
        .observables
        .points
        .iter()
        .map(|o| o.max_radius_mm)
        .collect();
    plot::radius_depth(
        &out.join("radius_depth.svg"),
        &format!("max vibration radius, f = {}", p.hardness_f),
        &p.measure_points_m,
        ("max radius of this rod (mm)", &radii),
        None,
        sim.fit.as_ref(),
    )?;
    // The summary last: its presence means the run completed.
    let summary = summary::Summary::of(&sim);
    atomic::write_json(&out.join("summary.json"), &summary)?;
    for w in &summary.warnings {
        eprintln!("warning: {w}");
    }
    let steps = p.steps() as f64;
    println!(
        "simulated {:.1} s in {} steps ({:.2} s wall, {:.0} steps/s, {} backend: {}); wrote {}",
        p.duration_s,
        p.steps(),
        sim.wall_s,
        steps / sim.wall_s,
        engine.kind(),
        engine.device(),
        out.display()
    );
    println!("point  y(m)  max r(mm)  mean r(mm)  var(mm²)  peak v_ax(mm/s)  f_ax(Hz)  contact");
    for (i, (o, y)) in sim
        .observables
        .points
        .iter()
        .zip(&p.measure_points_m)
        .enumerate()
    {
        println!(
            "{:>5}  {:>4}  {:>9.3}  {:>10.3}  {:>8.4}  {:>15.3}  {:>8.2}  {:>7.3}",
            i + 1,
            y,
            o.max_radius_mm,
            o.mean_radius_mm,
            o.radius_variance_mm2,
            o.peak_axial_velocity_mm_s,
            o.axial_frequency_hz,
            o.contact_fraction
        );
    }
    if let Some(f) = &sim.fit {
        println!(
            "fit: r = {:.4} mm · exp({:.5}/m · d), R² = {:.3}",
            f.a_mm, f.b_per_m, f.r2
        );
    }
    Ok(())
}

pub fn modes(a: ModesArgs) -> Result<()> {
    let (p, count, json) = (&a.rod.params()?, a.count, a.json);
    let m = summary::modes(p);
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary::modes_json(p, &m, count))?
        );
        return Ok(());
    }
    let show = |name: &str, v: &[f64]| {
        let s: Vec<String> = v.iter().take(count).map(|f| format!("{f:.4}")).collect();
        println!("{name:<10} {}", s.join("  "));
    };
    println!(
        "natural frequencies (Hz) of the linear model, {} cells:",
        p.cells
    );
    show("torsional", &m.torsional_hz);
    show("axial", &m.axial_hz);
    show("lateral", &m.lateral_hz);
    Ok(())
}
