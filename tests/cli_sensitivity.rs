//! `[sensitivity]` sweeps end to end: the files, SALib on the rods' own outputs, determinism
//! across threads and shards, and bad input.

mod common;

use common::{assert_ok, auger, failure_text, python_reference, SMALL_SENSITIVITY_SWEEP};
use std::path::Path;

fn write_sweep(dir: &Path, text: &str) -> std::path::PathBuf {
    let file = dir.join("s.toml");
    std::fs::write(&file, text).unwrap();
    file
}

fn sweep(file: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    auger()
        .arg("sweep")
        .arg(file)
        .args(["--backend", "cpu"])
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

#[test]
fn a_sensitivity_sweep_writes_indices_that_salib_reproduces_from_the_rods_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_sweep(dir.path(), SMALL_SENSITIVITY_SWEEP);
    let out = dir.path().join("out");
    let o = sweep(&file, &out, &["--csv"]);
    assert_ok(&o);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("Sobol' indices (N = 16, 80 runs"),
        "{stdout}"
    );
    let s: serde_json::Value = serde_json::from_str(&read(&out.join("sensitivity.json"))).unwrap();
    assert_eq!(
        s["factors"],
        serde_json::json!(["clearance_m", "wall_friction", "pick_load_noise"])
    );
    assert_eq!(s["runs"], 80);
    let outputs = s["grid_points"][0]["outputs"].as_array().unwrap();
    assert_eq!(outputs.len(), 3);
    for svg in ["max_radius_any_mm", "p2_max_radius_mm", "exceedance"] {
        assert!(read(&out.join(format!("sensitivity_{svg}.svg"))).contains("<svg"));
    }
    // 3 outputs × 3 factors, and the header.
    assert_eq!(read(&out.join("sensitivity.csv")).lines().count(), 10);

    // SALib on the same numbers: the rods' outputs in instance order from instances.csv.
    let csv = read(&out.join("instances.csv"));
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column = header
        .iter()
        .position(|h| *h == "max_radius_any_mm")
        .unwrap();
    let y: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(column).unwrap())
        .collect();
    let ypath = dir.path().join("y.txt");
    std::fs::write(&ypath, y.join("\n")).unwrap();
    let Some(salib) = python_reference(
        "a_sensitivity_sweep_writes_indices_that_salib_reproduces_from_the_rods_outputs",
        "salib_sobol.py",
        &[ypath.to_str().unwrap(), "3", "0"],
    ) else {
        return;
    };
    let ours = &outputs[0];
    assert_eq!(ours["output"], "max_radius_any_mm");
    for (i, f) in ours["factors"].as_array().unwrap().iter().enumerate() {
        for k in ["S1", "ST"] {
            let (a, b) = (f[k].as_f64().unwrap(), salib[k][i].as_f64().unwrap());
            println!("{} {k}: auger {a:.6}, SALib {b:.6}", f["factor"]);
            assert!((a - b).abs() < 1e-9, "{k} of {}: {a} vs {b}", f["factor"]);
        }
    }
}

#[test]
fn threads_and_shards_give_the_same_sensitivity_json() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_sweep(dir.path(), SMALL_SENSITIVITY_SWEEP);
    let one = dir.path().join("one");
    assert_ok(&sweep(&file, &one, &["--threads", "1"]));
    let two = dir.path().join("two");
    assert_ok(&sweep(&file, &two, &["--threads", "2"]));
    let reference = read(&one.join("sensitivity.json"));
    assert_eq!(
        reference,
        read(&two.join("sensitivity.json")),
        "1 vs 2 threads"
    );
    let mut shards = vec![];
    for i in 0..3 {
        let d = dir.path().join(format!("shard-{i}"));
        assert_ok(&sweep(&file, &d, &["--shard", &format!("{i}/3")]));
        assert!(
            !d.join("sensitivity.json").exists(),
            "a shard writes no indices"
        );
        shards.push(d);
    }
    let merged = dir.path().join("merged");
    let o = auger()
        .arg("merge")
        .args(shards.iter().rev())
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert_ok(&o);
    assert_eq!(
        reference,
        read(&merged.join("sensitivity.json")),
        "merged shards"
    );
}

#[test]
fn bad_sensitivity_input_is_one_line_naming_the_field_and_writes_nothing() {
    let cases: [(&str, &str, &str); 6] = [
        (
            "base_samples = 16",
            "base_samples = 24",
            "sensitivity.base_samples",
        ),
        (
            "base_samples = 16",
            "base_samples = 8",
            "sensitivity.base_samples",
        ),
        (
            "outputs = [\"max_radius_any_mm\", \"p2_max_radius_mm\", \"exceedance\"]",
            "outputs = [\"max_radius\"]",
            "sensitivity.outputs",
        ),
        (
            "bootstrap = 200",
            "bootstrap = 200\nconfidence = 1.5",
            "sensitivity.confidence",
        ),
        ("[sweep]\n", "[sweep]\ninstances = 7\n", "sweep.instances"),
        (
            "bootstrap = 200",
            "bootstrap = 200\nmethod = \"morris\"",
            "sensitivity.method",
        ),
    ];
    for (from, to, field) in cases {
        let dir = tempfile::tempdir().unwrap();
        let file = write_sweep(dir.path(), &SMALL_SENSITIVITY_SWEEP.replace(from, to));
        let out = dir.path().join("out");
        let err = failure_text(&sweep(&file, &out, &[]));
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
        assert!(err.contains(field), "{to}: {err}");
        assert!(!out.join("sensitivity.json").exists());
        println!("{to}: {}", err.trim());
    }
    // No factors at all.
    let dir = tempfile::tempdir().unwrap();
    let text = "[sweep]\n[sensitivity]\nbase_samples = 16\noutputs = [\"impacts\"]\n";
    let err = failure_text(&sweep(
        &write_sweep(dir.path(), text),
        &dir.path().join("o"),
        &[],
    ));
    assert!(err.contains("[random.*]"), "{err}");
}
