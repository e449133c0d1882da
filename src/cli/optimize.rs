//! `auger optimize-spacing`.

use std::path::PathBuf;

use anyhow::Result;

use auger::backend::BackendChoice;
use auger::output::outdir::OutDir;
use auger::sweep::optimize::{self, Optimize};

#[derive(clap::Args, Debug)]
pub struct OptimizeArgs {
    /// The sweep file with an [optimize] section (min_spacing_m, max_spacing_m, resolution_m)
    /// and [spacing_study]'s radius limit and target; its grid (without the spacing) gives the
    /// grid points, its [random.*] the rods' draws.
    pub file: PathBuf,
    /// Backend: auto (a hardware GPU if present, else the CPU), cpu or gpu.
    #[arg(long, default_value = "auto")]
    pub backend: BackendChoice,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    #[command(flatten)]
    pub progress: super::progress::ProgressArgs,
    /// Output folder for spacing.json and spacing.svg.
    #[arg(long, default_value = "out/optimize")]
    pub out: PathBuf,
}

pub fn run(a: OptimizeArgs) -> Result<()> {
    let plan = auger::sweep::load_for(&a.file, auger::sweep::sections::Reader::OptimizeSpacing)?;
    let opt = Optimize::of(&plan)?;
    let show = super::progress::Renderer::new(&a.progress);
    for (_, w) in opt.preflight(&plan)? {
        show.warn(&w);
    }
    let out = OutDir::claim(&a.out)?;
    let engine = super::engine(a.backend, a.threads)?;
    opt.check_memory(&plan, &engine)?;
    let start = std::time::Instant::now();
    let points = optimize::optimize(&plan, &opt, &engine, &show)?;
    show.finish();
    let wall = start.elapsed().as_secs_f64();
    let info = auger::report::pages::RunInfo {
        input_name: a.file.display().to_string(),
        input_text: std::fs::read_to_string(&a.file).unwrap_or_default(),
        backend: format!("{} ({})", engine.kind(), engine.device()),
        wall_s: Some(wall),
        stopped: None,
        warnings: show.warnings(),
    };
    auger::report::optimize::write(&out.path, &plan, &opt, &points, &info)?;
    println!(
        "wrote {} ({wall:.1} s on the {} backend: {})",
        out.join("spacing.json").display(),
        engine.kind(),
        engine.device()
    );
    for p in &points {
        let at = p.recommended_trial().map_or(String::new(), |t| {
            format!(
                ", P = {:.3} [{:.3}, {:.3}] on {} rods",
                t.probability, t.ci[0], t.ci[1], t.rods
            )
        });
        println!(
            "  {}: recommended {}{at}; {} spacings tried, {} rods (a fixed grid: {})",
            p.label,
            p.recommendation,
            p.trials.len(),
            p.rods,
            p.fixed_grid_rods
        );
        if let Some(list) = p.narrower_above_text() {
            println!(
                "    warning: narrower spacings exceed the target: {list} (the exceedance is not monotone in the spacing)"
            );
        }
    }
    Ok(())
}
