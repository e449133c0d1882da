//! `auger optimize-spacing`: the sequential search on a model with a known exceedance curve, on
//! the rod against a fixed grid of the same rods, and bad input.

mod common;

use common::{assert_ok, failure_text};

use auger::analysis::sequential::{search, wilson, Decision, Sequential};
use auger::backend::Engine;
use auger::low_level::setup::Tables;
use auger::sweep::optimize::{count_exceeding, optimize, Optimize};
use auger::sweep::plan::SweepPlan;
use auger::sweep::schema::parse;

/// p(s) = 1 / (1 + e^{−(s − 8)}): the widest candidate of 2, 2.5, …, 16 m with p ≤ 0.1 is
/// 5.5 m (p = 0.076; 6 m has 0.119).
fn p_true(s: f64) -> f64 {
    1.0 / (1.0 + (-(s - 8.0)).exp())
}

#[test]
fn the_search_finds_the_true_spacing_within_one_step_at_the_stated_confidence() {
    let candidates: Vec<f64> = (0..=28).map(|k| 2.0 + 0.5 * k as f64).collect();
    let truth = candidates
        .iter()
        .copied()
        .filter(|&s| p_true(s) <= 0.1)
        .fold(f64::MIN, f64::max);
    assert_eq!(truth, 5.5);
    let seq = Sequential {
        target: 0.1,
        confidence: 0.95,
        round: 32,
        max_rods: 512,
    };
    let seeds = 40;
    let (mut hits, mut rods, mut trials) = (0, 0u64, 0usize);
    for seed in 0..seeds {
        // Common random numbers: rod i exceeds at spacing s iff its own u_i < p(s).
        let u = |i: u32| {
            let w = auger::low_level::rng::block(seed, i, 7, 0);
            auger::low_level::rng::unit_f64(w)
        };
        let mut decide = |s: f64| {
            seq.decide(s, &mut |from, to| {
                Ok((from..to).filter(|&i| u(i) < p_true(s)).count() as u32)
            })
        };
        let found = search(&candidates, 2, &mut decide).unwrap();
        let got = found.recommended.map(|i| candidates[i]);
        if got.is_some_and(|s| (s - truth).abs() <= 0.5 + 1e-9) {
            hits += 1;
        }
        rods += found.trials.iter().map(|t| t.rods as u64).sum::<u64>();
        trials += found.trials.len();
        // Whatever is recommended was shown below the target.
        if let Some(i) = found.recommended {
            let t = found
                .trials
                .iter()
                .find(|t| t.spacing_m == candidates[i])
                .unwrap();
            assert_eq!(t.decision, Decision::Below);
        }
    }
    let fixed = seeds * candidates.len() as u64 * seq.max_rods as u64;
    println!(
        "within one step in {hits} of {seeds} seeds; {trials} spacings tried and {rods} rods in all, against {fixed} for fixed grids"
    );
    assert!(hits as f64 >= 0.95 * seeds as f64, "{hits} of {seeds}");
    assert!(rods * 4 < fixed, "the search saves rods");
}

#[test]
fn on_the_rod_the_search_agrees_with_a_fixed_grid_of_the_same_rods() {
    let plan = SweepPlan::new(parse(&common::optimize_small(), "test").unwrap()).unwrap();
    let opt = Optimize::of(&plan).unwrap();
    let engine = Engine::cpu(0);
    let found = &optimize(&plan, &opt, &engine, &auger::progress::Quiet).unwrap()[0];
    // The fixed grid: every candidate on all 32 rods, at the same interval level.
    let tables = Tables::<f32>::new(&plan.base);
    let level = opt.sequential.look_level();
    let mut fixed_best = None;
    for &s in &opt.candidates_m {
        let k = count_exceeding(
            &plan,
            0,
            s,
            0..32,
            &engine,
            &tables,
            &auger::progress::Quiet,
        )
        .unwrap()
        .exceeding;
        let ci = wilson(k, 32, level);
        println!(
            "fixed grid: {s} m: {k}/32 exceed, interval [{:.3}, {:.3}]",
            ci[0], ci[1]
        );
        if ci[1] <= opt.sequential.target {
            fixed_best = Some(s);
        }
    }
    println!(
        "search: {:?} after {} rods ({:?}); fixed grid: {fixed_best:?} after {} rods",
        found.recommended_spacing_m,
        found.rods,
        found
            .trials
            .iter()
            .map(|t| (t.spacing_m, t.rods, t.decision))
            .collect::<Vec<_>>(),
        found.fixed_grid_rods
    );
    match (found.recommended_spacing_m, fixed_best) {
        (Some(a), Some(b)) => assert!((a - b).abs() <= opt.resolution_m + 1e-9),
        (a, b) => assert_eq!(a, b),
    }
    assert!(found.rods <= 3 * 32);
}

#[test]
fn the_command_writes_spacing_json_and_refuses_bad_input_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let (o, out) = common::command_on_text(
        "optimize-spacing",
        dir.path(),
        "o",
        &common::optimize_small(),
        &[],
    );
    assert_ok(&o);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("spacing.json")).unwrap()).unwrap();
    let point = &v["grid_points"][0];
    assert!(point["trials"].as_array().unwrap().len() >= 2);
    assert!(point["fixed_grid_rods"].as_u64().unwrap() >= point["rods"].as_u64().unwrap());
    assert!(std::fs::read_to_string(out.join("spacing.svg"))
        .unwrap()
        .contains("<svg"));
    for (from, to, field) in [
        (
            "max_spacing_m = 12.0",
            "max_spacing_m = 4.0",
            "optimize.max_spacing_m",
        ),
        (
            "resolution_m = 4.0",
            "resolution_m = 0.0",
            "optimize.resolution_m",
        ),
        (
            "resolution_m = 4.0",
            "resolution_m = 20.0",
            "optimize.resolution_m",
        ),
        ("max_rods = 32", "max_rods = 4", "optimize.max_rods"),
        (
            "round = 8",
            "round = 8\nconfidence = 1.0",
            "optimize.confidence",
        ),
        (
            "[optimize]",
            "[grid]\nstabilizer_spacing_m = [4.0]\n[optimize]",
            "grid.stabilizer_spacing_m",
        ),
        (
            "target_probability = 0.3",
            "target_probability = 1.5",
            "target_probability",
        ),
    ] {
        let (o, out) = common::command_on_text(
            "optimize-spacing",
            dir.path(),
            "bad",
            &common::optimize_small().replace(from, to),
            &[],
        );
        let err = failure_text(&o);
        assert_eq!(err.trim().lines().count(), 1, "{to}: {err}");
        assert!(err.contains(field), "{to}: {err}");
        assert!(!out.join("spacing.json").exists());
    }
}

/// `stabilizer_positions_m` listing a uniform spacing's positions is that spacing, rod for rod.
#[test]
fn an_explicit_layout_of_a_uniform_spacing_runs_the_same_rods() {
    let dir = tempfile::tempdir().unwrap();
    let base = r#"
[sweep]
instances = 4
seed = 2
[overrides]
duration_s = 0.6
settle_s = 0.2
LAYOUT
[random.clearance_m]
dist = "uniform"
low = 0.045
high = 0.055
"#;
    let positions: Vec<String> = (1..=12).map(|k| format!("{:.1}", 4.0 * k as f64)).collect();
    let mut tables = vec![];
    for (name, layout) in [
        ("uniform", "stabilizer_spacing_m = 4.0".to_string()),
        (
            "listed",
            format!("stabilizer_positions_m = [{}]", positions.join(", ")),
        ),
    ] {
        let (o, out) = common::sweep_text(
            dir.path(),
            name,
            &base.replace("LAYOUT", &layout),
            &["--csv"],
        );
        assert_ok(&o);
        let csv = std::fs::read_to_string(out.join("instances.csv")).unwrap();
        // Every column but spacing_m ("4" against "positions").
        let rows: Vec<Vec<String>> = csv
            .lines()
            .map(|l| {
                l.split(',')
                    .enumerate()
                    .filter(|(i, _)| *i != 3)
                    .map(|(_, v)| v.to_string())
                    .collect()
            })
            .collect();
        tables.push(rows);
    }
    assert_eq!(tables[0], tables[1]);
}
