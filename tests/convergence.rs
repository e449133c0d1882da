//! The time-step convergence study, reduced: on the model it was measured on (the printed rod,
//! the `rate` law, the plain beam) the implicit friction removes most of the step error of the
//! stick–slip observable the paper's calibration rests on (the peak axial velocity 4 m from the
//! drive, f = 4.65, stabilizers every 4 m), which the explicit friction of the builds before
//! carries; and the study gives the same means on both backends (the default model).

mod common;

use auger::analysis::convergence::{CaseConvergence, ObservableConvergence};
use auger::backend::Engine;
use auger::sweep::convergence::{run, StudySize};
use auger::sweep::SweepPlan;

/// `legacy`: the model the implicit friction was measured on (the printed rod, the `rate` law,
/// the plain beam, the drive power's cutting scale), where the explicit friction's step error is.
fn plan(rods: u32, duration_s: f64, implicit: bool, legacy: bool) -> SweepPlan {
    let model = if legacy {
        "bit_law = \"rate\"\ngeometric_stiffness = false\nspecific_energy_ratio = 1.195\n"
    } else {
        ""
    };
    let preset = if legacy { "as-printed" } else { "paper" };
    let text = format!(
        "[sweep]\npreset = \"{preset}\"\ninstances = {rods}\nseed = 24\n\n[overrides]\nduration_s = {duration_s:?}\nimplicit_friction = {implicit}\n{model}\n[grid]\nhardness_f = [4.65]\nstabilizer_spacing_m = [4.0]\n"
    );
    SweepPlan::new(auger::sweep::schema::parse(&text, "convergence test").unwrap()).unwrap()
}

fn study(engine: &Engine, plan: &SweepPlan, size: StudySize) -> CaseConvergence {
    let (steps, mut cases) = run(plan, size, engine, &auger::progress::Quiet).unwrap();
    assert_eq!(steps.len(), size.halvings as usize + 1);
    assert_eq!(cases.len(), 1);
    cases.remove(0)
}

fn find<'a>(case: &'a CaseConvergence, name: &str) -> &'a ObservableConvergence {
    case.observables
        .iter()
        .find(|o| o.name == name)
        .unwrap_or_else(|| panic!("no {name}"))
}

/// The change from Δt to Δt/4 relative to the Δt/4 mean.
fn relative_change(o: &ObservableConvergence) -> f64 {
    o.change / o.mean[o.mean.len() - 1].mean.abs()
}

#[test]
fn the_implicit_friction_removes_most_of_the_peak_axial_velocitys_step_error() {
    let size = StudySize {
        rods: 8,
        halvings: 2,
    };
    let engine = Engine::cpu(0);
    let implicit = study(&engine, &plan(8, 10.0, true, true), size);
    let explicit = study(&engine, &plan(8, 10.0, false, true), size);
    let peak = "peak_axial_velocity_mm_s@4m";
    let (now, before) = (
        relative_change(find(&implicit, peak)),
        relative_change(find(&explicit, peak)),
    );
    println!("{peak}: Δt → Δt/4 changes the mean by {now:+.4} (implicit), {before:+.4} (explicit)");
    assert!(
        before.abs() > 0.05,
        "the explicit friction's step error is no longer there to remove: {before}"
    );
    assert!(
        now.abs() < 0.5 * before.abs(),
        "implicit {now} against explicit {before}"
    );
    // The smooth observables converge either way, and the means of everything within the
    // study's criterion (1 % or the finest mean's 95 % interval).
    for name in [
        "bit_speed_fluctuation",
        "max_radius_any_mm",
        "mean_radius_mm@4m",
    ] {
        let o = find(&implicit, name);
        assert!(relative_change(o).abs() < 0.01, "{name}: {o:?}");
    }
    let unconverged: Vec<&str> = implicit
        .observables
        .iter()
        .filter(|o| !o.converged)
        .map(|o| o.name.as_str())
        .collect();
    assert!(unconverged.is_empty(), "{unconverged:?}");
}

#[test]
fn the_study_gives_the_same_means_on_both_backends() {
    let Some(gpu) = common::gpu_or_skip("the_study_gives_the_same_means_on_both_backends") else {
        return;
    };
    let size = StudySize {
        rods: 4,
        halvings: 1,
    };
    let p = plan(4, 3.0, true, false);
    let cpu = study(&Engine::cpu(0), &p, size);
    let gpu = study(&Engine::Gpu(Box::new(gpu)), &p, size);
    let mut worst = (0.0f64, String::new());
    for (c, g) in cpu.observables.iter().zip(&gpu.observables) {
        assert_eq!(c.name, g.name);
        for (a, b) in c.mean.iter().zip(&g.mean) {
            // A zero-crossing count may part by one crossing in a rod (see gpu_agreement).
            let diff = (a.mean - b.mean).abs() / a.mean.abs().max(1e-3);
            if diff > worst.0 {
                worst = (diff, c.name.clone());
            }
            assert!(diff < 0.02, "{}: cpu {} gpu {}", c.name, a.mean, b.mean);
        }
        assert_eq!(c.converged, g.converged, "{}", c.name);
    }
    println!(
        "worst relative difference of a mean: {:.2e} ({})",
        worst.0, worst.1
    );
}

#[test]
fn the_command_writes_its_study_and_refuses_what_it_cannot_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("tiny.toml");
    std::fs::write(
        &file,
        "[sweep]\npreset = \"paper\"\ninstances = 3\nseed = 5\n\n[overrides]\nduration_s = 1.5\nsettle_s = 0.5\n\n[grid]\nhardness_f = [2.7]\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = common::auger()
        .args([
            "convergence",
            file.to_str().unwrap(),
            "--rods",
            "2",
            "--halvings",
            "1",
        ])
        .args(["--backend", "cpu", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    common::assert_ok(&o);
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("convergence.json")).unwrap()).unwrap();
    assert_eq!(report["steps_s"].as_array().unwrap().len(), 2);
    let case = &report["cases"][0];
    assert_eq!(case["rods"], 2);
    let peak = case["observables"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["name"] == "peak_axial_velocity_mm_s@4m")
        .unwrap();
    assert_eq!(peak["mean"].as_array().unwrap().len(), 2);
    assert!(std::fs::read_to_string(out.join("convergence.md"))
        .unwrap()
        .contains("| peak_axial_velocity_mm_s@4m |"));
    // One rod has no interval to judge by; an [optimize] section is another command's.
    let refused = |args: &[&str], field: &str| {
        let o = common::auger()
            .args(["convergence", file.to_str().unwrap(), "--backend", "cpu"])
            .args(["--out", dir.path().join("refused").to_str().unwrap()])
            .args(args)
            .output()
            .unwrap();
        let err = common::failure_text(&o);
        assert!(err.contains(field) && err.lines().count() == 1, "{err}");
    };
    refused(&["--rods", "1"], "invalid rods = 1");
    refused(&["--halvings", "0"], "invalid halvings = 0");
    let mut text = std::fs::read_to_string(&file).unwrap();
    text.push_str("\n[optimize]\nmin_spacing_m = 2.0\nmax_spacing_m = 8.0\n");
    std::fs::write(&file, text).unwrap();
    refused(&[], "optimize");
}
