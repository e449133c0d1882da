//! `auger reproduce` and `auger calibrate`.

use std::path::PathBuf;

use anyhow::Result;

use auger::backend::BackendChoice;
use auger::drill::HoleCourse;
use auger::output::outdir::{self, OutDir};

use auger::reproduce::{self, calibrate, report, ReproduceConfig};

/// What `reproduce` and `calibrate` share.
#[derive(clap::Args, Debug)]
pub struct StudyArgs {
    /// Backend: auto, cpu or gpu.
    #[arg(long, default_value = "auto")]
    pub backend: BackendChoice,
    /// A reduced run (shorter cases, fewer rods), as the test runs it.
    #[arg(long)]
    pub quick: bool,
    /// The field holes' course in the 8° seam: strike (level, the default) or up-dip (rising
    /// at the seam's incline, as docs/MODEL.md reads the field experiment).
    #[arg(long, default_value = "strike")]
    pub hole_course: HoleCourse,
    #[command(flatten)]
    pub progress: super::progress::ProgressArgs,
}

#[derive(clap::Args, Debug)]
pub struct ReproduceArgs {
    /// Output folder for report.md, report.json and the figures.
    #[arg(long, default_value = "out/reproduce")]
    pub out: PathBuf,
    /// Bracket the field order over the choices the paper does not fix (48 recalibrated
    /// drill-ahead studies: minutes more).
    #[arg(long)]
    pub bracket: bool,
    #[command(flatten)]
    pub study: StudyArgs,
}

#[derive(clap::Args, Debug)]
pub struct CalibrateArgs {
    /// Output JSON file.
    #[arg(long, default_value = "out/calibration.json")]
    pub out: PathBuf,
    #[command(flatten)]
    pub study: StudyArgs,
}

fn config(study: &StudyArgs) -> ReproduceConfig {
    let mut cfg = if study.quick {
        ReproduceConfig::quick()
    } else {
        ReproduceConfig::full()
    };
    cfg.field.course = study.hole_course;
    cfg
}

pub fn run(a: ReproduceArgs) -> Result<()> {
    let (out, study) = (a.out.as_path(), &a.study);
    // The folder is this run's before anything is computed: an earlier report in it is
    // removed, so an interrupted run leaves nothing that looks complete.
    let claimed = OutDir::claim(out)?;
    let engine = super::engine(study.backend, 0)?;
    let mut cfg = config(study);
    cfg.bracket = a.bracket;
    let show = super::progress::Renderer::new(&study.progress);
    let r = reproduce::reproduce(&engine, &cfg, &show)?;
    show.finish();
    report::write(&claimed.path, &r)?;
    println!("{}", report::markdown(&r));
    println!("wrote {} (report.json, report.md, SVGs)", out.display());
    Ok(())
}

pub fn calibrate(a: CalibrateArgs) -> Result<()> {
    let (out, study) = (a.out.as_path(), &a.study);
    outdir::claim_file(out)?;
    let engine = super::engine(study.backend, 0)?;
    let cfg = config(study);
    let show = super::progress::Renderer::new(&study.progress);
    let (c, _) = calibrate::calibrate(&engine, &cfg.field, cfg.duration_s, &show)?;
    show.finish();
    auger::output::atomic::write_json(out, &c)?;
    println!(
        "specific_energy_ratio = {:.4} (peak axial velocity {:.3} mm/s at f = 4.65, paper 6.474; {} runs)",
        c.specific_energy_ratio, c.peak_axial_velocity_mm_s, c.iterations
    );
    println!(
        "field: steerability {:.5} (group 4 leaves the seam at {:.2} m, paper 27; {} runs), cylinder area {:.3e} m² (group 4's feed-force rise reads 7 MPa; holes along the {})",
        c.field_steerability,
        c.field_group4_depth_m,
        c.field_iterations,
        c.field_cylinder_area_m2,
        c.field_hole_course
    );
    println!("wrote {}", out.display());
    Ok(())
}
