//! Sweeps: determinism contracts (seed, threads, shards), sampling designs, intervals and
//! bad input.

mod common;

use common::auger;

use std::path::Path;

use auger::analysis::stats::{summarise, wilson95};
use auger::backend::Engine;
use auger::sweep::plan::SweepPlan;
use auger::sweep::run::run_range;
use auger::sweep::schema::parse;

/// Two hardness levels, 6 Latin-hypercube rods each, drawing clearance and perturbation.
fn small() -> String {
    format!(
        "[sweep]\ninstances = 6\nseed = 11\ndesign = \"latin-hypercube\"\n{}{SMALL_TAIL}",
        common::SHORT_RODS
    )
}

const SMALL_TAIL: &str = r#"[random.perturbation_std]
dist = "triangular"
low = 0.05
mode = 0.15
high = 0.3
[grid]
hardness_f = [4.65, 2.7]
"#;

fn plan(text: &str) -> SweepPlan {
    SweepPlan::new(parse(text, "test").unwrap()).unwrap()
}

#[test]
fn same_seed_gives_identical_results_and_another_seed_does_not() {
    let p = plan(&small());
    let a = run_range(
        &p,
        0..p.total_instances(),
        &Engine::cpu(1),
        &auger::progress::Stage::quiet(),
    )
    .unwrap();
    let b = run_range(
        &p,
        0..p.total_instances(),
        &Engine::cpu(1),
        &auger::progress::Stage::quiet(),
    )
    .unwrap();
    assert_eq!(a, b);
    let q = plan(&small().replace("seed = 11", "seed = 12"));
    let c = run_range(
        &q,
        0..q.total_instances(),
        &Engine::cpu(1),
        &auger::progress::Stage::quiet(),
    )
    .unwrap();
    assert_ne!(a, c);
}

/// Two grid points of 100 rods: one worker thread batches them 112 lanes wide, two threads 64
/// wide (`cpu_lanes`), so the rods meet different batch neighbours and run on different
/// threads; their records are the same bits.
#[test]
fn one_and_two_threads_give_identical_results() {
    let p = plan(&small().replace("instances = 6", "instances = 100"));
    let n = p.total_instances() as usize;
    assert_ne!(
        auger::backend::engine::cpu_lanes(n, 1),
        auger::backend::engine::cpu_lanes(n, 2),
        "the batches differ between the two runs"
    );
    let run = |threads| {
        run_range(
            &p,
            0..p.total_instances(),
            &Engine::cpu(threads),
            &auger::progress::Stage::quiet(),
        )
        .unwrap()
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn an_instance_does_not_depend_on_its_batch() {
    // Instance 5 alone and inside the full range give the same record.
    let p = plan(&small());
    let all = run_range(
        &p,
        0..p.total_instances(),
        &Engine::cpu(2),
        &auger::progress::Stage::quiet(),
    )
    .unwrap();
    let one = run_range(&p, 5..6, &Engine::cpu(1), &auger::progress::Stage::quiet()).unwrap();
    assert_eq!(all[5], one[0]);
}

#[test]
fn latin_hypercube_stratifies_every_dimension() {
    let text = r#"
[sweep]
instances = 25
design = "latin-hypercube"
[random.clearance_m]
dist = "uniform"
low = 0.0
high = 1.0
[random.wall_friction]
dist = "uniform"
low = 0.0
high = 1.0
[random.hardness_f]
dist = "uniform"
low = 1.0
high = 2.0
"#;
    let p = plan(text);
    for dim in 0..3 {
        let mut strata: Vec<u32> = (0..25)
            .map(|i| (p.unit(i, dim) * 25.0).floor() as u32)
            .collect();
        strata.sort();
        assert_eq!(strata, (0..25).collect::<Vec<_>>(), "dimension {dim}");
    }
    // Plain Monte Carlo does not stratify (with overwhelming probability).
    let mc = plan(&text.replace("latin-hypercube", "monte-carlo"));
    let mut strata: Vec<u32> = (0..25)
        .map(|i| (mc.unit(i, 0) * 25.0).floor() as u32)
        .collect();
    strata.sort();
    strata.dedup();
    assert!(strata.len() < 25);
}

#[test]
fn intervals_cover_a_known_answer_at_about_the_stated_rate() {
    // Synthetic: normal(3, 2) samples of 40 from the generator; and Bernoulli(0.2) counts of 60.
    let dist = auger::sweep::schema::Distribution::Normal {
        mean: 3.0,
        std: 2.0,
    };
    let (mut mean_hits, mut wilson_hits, reps) = (0, 0, 1000u32);
    for r in 0..reps {
        let xs: Vec<f64> = (0..40)
            .map(|i| {
                dist.quantile(
                    auger::low_level::rng::unit_f64(auger::low_level::rng::block(77, r, 1, i))
                        .max(1e-12),
                )
            })
            .collect();
        let s = summarise(&xs);
        if (s.mean - 3.0).abs() <= 1.96 * s.mean_se {
            mean_hits += 1;
        }
        let k = (0..60)
            .filter(|&i| {
                auger::low_level::rng::unit_f64(auger::low_level::rng::block(78, r, 2, i)) < 0.2
            })
            .count();
        let ci = wilson95(k as u64, 60);
        if ci[0] <= 0.2 && 0.2 <= ci[1] {
            wilson_hits += 1;
        }
    }
    let (m, w) = (
        mean_hits as f64 / reps as f64,
        wilson_hits as f64 / reps as f64,
    );
    println!("coverage of nominal 95 %: mean ± 1.96 SE {m:.3}, Wilson {w:.3}");
    assert!((0.92..=0.975).contains(&m), "mean interval coverage {m}");
    assert!((0.92..=0.99).contains(&w), "Wilson coverage {w}");
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn shards_merged_give_the_single_run_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "s.toml", &small());
    let whole = dir.path().join("whole");
    let st = auger()
        .arg("sweep")
        .arg(&file)
        .args(["--csv", "--out"])
        .arg(&whole)
        .output()
        .unwrap();
    common::assert_ok(&st);
    let mut shard_dirs = vec![];
    for i in 0..3 {
        let d = dir.path().join(format!("shard{i}"));
        let st = auger()
            .arg("sweep")
            .arg(&file)
            .args(["--shard", &format!("{i}/3"), "--threads", "1", "--out"])
            .arg(&d)
            .output()
            .unwrap();
        common::assert_ok(&st);
        assert!(
            !d.join("results.json").exists(),
            "a shard alone is not a complete result"
        );
        shard_dirs.push(d);
    }
    // Given in any order: here last to first.
    let merged = dir.path().join("merged");
    let st = auger()
        .arg("merge")
        .args(shard_dirs.iter().rev())
        .args(["--csv", "--out"])
        .arg(&merged)
        .output()
        .unwrap();
    common::assert_ok(&st);
    // One shard: the whole run's own folder merges into itself.
    let single = dir.path().join("single");
    common::assert_ok(
        &auger()
            .arg("merge")
            .arg(&whole)
            .args(["--csv", "--out"])
            .arg(&single)
            .output()
            .unwrap(),
    );
    for name in [
        "instances.parquet",
        "manifest.json",
        "results.json",
        "instances.csv",
    ] {
        let w = std::fs::read(whole.join(name)).unwrap();
        assert_eq!(
            w,
            std::fs::read(single.join(name)).unwrap(),
            "{name}: 1 shard"
        );
        assert_eq!(
            w,
            std::fs::read(merged.join(name)).unwrap(),
            "{name}: 3 shards"
        );
    }
    let a = std::fs::read(whole.join("results.json")).unwrap();
    let b = std::fs::read(merged.join("results.json")).unwrap();
    // results.json is the typed SweepResults: it reads back into the struct, which writes the
    // same JSON again.
    let typed: auger::sweep::results::ensemble::SweepResults = serde_json::from_slice(&a).unwrap();
    let again = serde_json::to_value(&typed).unwrap();
    assert_eq!(
        again,
        serde_json::from_slice::<serde_json::Value>(&a).unwrap()
    );
    assert_eq!(typed.groups.len(), 2);
    if a != b {
        let (ta, tb) = (String::from_utf8_lossy(&a), String::from_utf8_lossy(&b));
        let first = ta.lines().zip(tb.lines()).find(|(x, y)| x != y);
        panic!("merged results.json differs from the single run's: {first:?}");
    }
    assert_eq!(
        std::fs::read(whole.join("instances.csv")).unwrap(),
        std::fs::read(merged.join("instances.csv")).unwrap()
    );
    // Names other tools read.
    let v: serde_json::Value = serde_json::from_slice(&a).unwrap();
    let g = &v["groups"][0];
    for k in ["hardness_f", "spacing_m", "instances", "measure_points_m"] {
        assert!(g.get(k).is_some(), "groups[].{k}");
    }
    for k in ["mean", "std", "p5", "p50", "p95", "mean_se"] {
        assert_eq!(
            g["max_radius_mm"][k].as_array().unwrap().len(),
            5,
            "max_radius_mm.{k}"
        );
        assert!(g["peak_axial_velocity_mm_s"][k].is_array());
    }
    for k in ["a_mm", "b_per_m", "b_ci95", "r2"] {
        assert!(g["fit"].get(k).is_some(), "fit.{k}");
    }
    let s = &v["spacing_study"][0];
    for k in [
        "hardness_f",
        "spacings_m",
        "exceedance_probability",
        "exceedance_ci95",
        "recommended_spacing_m",
        "jump_rule_spacing_m",
    ] {
        assert!(s.get(k).is_some(), "spacing_study[].{k}");
    }
    for svg in [
        "exceedance.svg",
        "peak_axial_velocity.svg",
        "radius_depth_group0.svg",
    ] {
        assert!(whole.join(svg).exists(), "{svg}");
    }

    // A missing shard is named and nothing is written.
    let partial = dir.path().join("partial");
    let st = auger()
        .arg("merge")
        .args(&shard_dirs[..2])
        .arg("--out")
        .arg(&partial)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(
        !st.status.success() && err.contains("missing") && err.contains("2/3"),
        "{err}"
    );
    assert!(!partial.join("results.json").exists());
    // A shard of another seed is refused.
    let other = write(
        dir.path(),
        "o.toml",
        &small().replace("seed = 11", "seed = 12"),
    );
    let od = dir.path().join("other");
    assert!(auger()
        .arg("sweep")
        .arg(&other)
        .args(["--shard", "2/3", "--out"])
        .arg(&od)
        .status()
        .unwrap()
        .success());
    let st = auger()
        .arg("merge")
        .args(&shard_dirs[..2])
        .arg(&od)
        .arg("--out")
        .arg(&partial)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(!st.status.success() && err.contains("fingerprint"), "{err}");
}

#[test]
fn bad_sweep_inputs_name_the_field_and_write_no_results() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(&str, String, &str)> = vec![
        ("malformed", "[sweep\ninstances = 3".into(), "s.toml"),
        (
            "unknown key",
            small().replace("seed = 11", "seed = 11\ncolour = 3"),
            "colour",
        ),
        (
            "negative",
            small().replace("instances = 6", "instances = -6"),
            "sweep.instances = -6",
        ),
        (
            "zero",
            small().replace("instances = 6", "instances = 0"),
            "sweep.instances",
        ),
        (
            "nan",
            small().replace("low = 0.045", "low = nan"),
            "random.clearance_m.low",
        ),
        (
            "negative value",
            small().replace("duration_s = 0.6", "duration_s = -1.0"),
            "duration_s",
        ),
        (
            "empty grid",
            small().replace("hardness_f = [4.65, 2.7]", "hardness_f = []"),
            "grid.hardness_f",
        ),
        (
            "rod property",
            small().replace("[random.clearance_m]", "[random.length_m]"),
            "length_m",
        ),
        (
            "bad distribution",
            small().replace("dist = \"uniform\"", "dist = \"cauchy\""),
            "cauchy",
        ),
    ];
    for (what, text, needle) in cases {
        let file = write(dir.path(), "s.toml", &text);
        let out = dir.path().join(what.replace(' ', "_"));
        let st = auger()
            .arg("sweep")
            .arg(&file)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&st.stderr);
        assert!(!st.status.success(), "{what} must fail");
        assert!(err.contains(needle), "{what}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{what}: one line: {err}");
        assert!(!out.join("results.json").exists());
        println!("{what}: {}", err.trim());
    }
    let file = write(dir.path(), "s.toml", &small());
    let st = auger()
        .arg("sweep")
        .arg(&file)
        .args(["--shard", "3/2"])
        .output()
        .unwrap();
    assert!(!st.status.success() && String::from_utf8_lossy(&st.stderr).contains("--shard"));
    let st = auger()
        .args(["sweep", "no/such/file.toml"])
        .output()
        .unwrap();
    assert!(
        !st.status.success() && String::from_utf8_lossy(&st.stderr).contains("no/such/file.toml")
    );
}
