//! A bounded fuzz run of the parsers a user feeds: the sweep file (parsed, planned, and each
//! command's section checks and settings) and the calibration JSON, on mutations of the
//! shipped files; and the plots on arbitrary floats. Each input must end in a value or an
//! error: a panic or a hang (no answer within a bound) fails with the input that caused it.

use std::time::Duration;

use proptest::prelude::*;

use auger::sweep::sections::{check, Reader};
use auger::sweep::{optimize::Optimize, schema::parse, stopping::Stopping, SweepPlan};

/// Values a user might type in place of a number.
const HOSTILE: &[&str] = &[
    "0",
    "-1",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-308",
    "nan",
    "inf",
    "-inf",
    "1e9",
    "4294967296",
    "18446744073709551616",
    "\"text\"",
    "[]",
    "[1, 2]",
    "true",
    "{}",
    "0.5",
];

/// Runs `f` on its own thread: Err with the panic's message, or with "hang" when it has not
/// answered within `limit`.
fn answers(limit: Duration, f: impl FnOnce() + Send + 'static) -> Result<(), String> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
        let _ = tx.send(r.map_err(|e| {
            e.downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default()
        }));
    });
    match rx.recv_timeout(limit) {
        Ok(r) => r.map_err(|m| format!("panic: {m}")),
        Err(_) => Err("hang".into()),
    }
}

/// One mutation of `text`: a number replaced by a hostile value, a span deleted, characters
/// inserted, or a line repeated.
fn mutate(text: &str, kind: u8, at: usize, len: usize, pick: usize, junk: &str) -> String {
    let n = text.len().max(1);
    let mut at = at % n;
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    match kind % 4 {
        0 => {
            let numbers: Vec<(usize, usize)> = number_spans(text);
            if numbers.is_empty() {
                return text.to_string();
            }
            let (a, b) = numbers[pick % numbers.len()];
            format!(
                "{}{}{}",
                &text[..a],
                HOSTILE[pick % HOSTILE.len()],
                &text[b..]
            )
        }
        1 => {
            let mut end = (at + len % 24).min(text.len());
            while !text.is_char_boundary(end) {
                end -= 1;
            }
            format!("{}{}", &text[..at], &text[end..])
        }
        2 => format!("{}{junk}{}", &text[..at], &text[at..]),
        _ => {
            let lines: Vec<&str> = text.lines().collect();
            let k = pick % lines.len().max(1);
            let mut out: Vec<&str> = lines.clone();
            if let Some(l) = lines.get(k) {
                out.insert(k, l);
            }
            out.join("\n")
        }
    }
}

/// Byte spans of the numeric literals in `text`.
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = vec![];
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0 || !b[i - 1].is_ascii_alphanumeric() && b[i - 1] != b'_');
        if starts {
            let s = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b"._-+".contains(&b[i])) {
                i += 1;
            }
            spans.push((s, i));
        } else {
            i += 1;
        }
    }
    spans
}

fn sweep_files() -> Vec<String> {
    let mut texts: Vec<String> = std::fs::read_dir("sweeps")
        .unwrap()
        .map(|e| std::fs::read_to_string(e.unwrap().path()).unwrap())
        .collect();
    texts.sort();
    texts
}

/// Everything a command does with a sweep file before it runs rods.
fn plan_everything(text: String) {
    let Ok(file) = parse(&text, "fuzz") else {
        return;
    };
    let _ = check(&file, Reader::Sweep);
    let _ = check(&file, Reader::OptimizeSpacing);
    let Ok(plan) = SweepPlan::new(file) else {
        return;
    };
    let _ = Stopping::of(&plan.file, plan.base.measure_points_m.len());
    if let Ok(opt) = Optimize::of(&plan) {
        let _ = opt.preflight(&plan);
    }
    // The first rods' draws and checks (a plan's size is refused by the commands' estimates
    // before any draw, so only small ones are drawn here).
    if plan.instances_per_group <= 100_000 {
        for i in 0..plan.total_instances().min(4) {
            if let Ok((p, _)) = plan.instance(i) {
                let _ = auger::model::limits::check(&p, false, true);
            }
        }
    }
}

const CALIBRATION: &str = r#"{"specific_energy_ratio":0.8636,"peak_axial_velocity_mm_s":6.475,"iterations":4,"field_steerability":0.0288,"field_group4_depth_m":27.0,"field_iterations":3,"field_cylinder_area_m2":7e-6,"field_hole_course":"strike","field_duration_s":2.0}"#;

const BOUND: Duration = Duration::from_secs(20);

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn sweep_files_never_panic_or_hang(
        file in 0usize..64, kinds in proptest::collection::vec((any::<u8>(), any::<usize>(), 0usize..64, any::<usize>(), "[ -~\n]{0,12}"), 1..4)
    ) {
        let texts = sweep_files();
        let mut text = texts[file % texts.len()].clone();
        for (kind, at, len, pick, junk) in &kinds {
            text = mutate(&text, *kind, *at, *len, *pick, junk);
        }
        let input = text.clone();
        let r = answers(BOUND, move || plan_everything(text));
        prop_assert!(r.is_ok(), "{:?} on:\n{}", r, input);
    }

    #[test]
    fn calibrations_never_panic_or_hang(
        kinds in proptest::collection::vec((any::<u8>(), any::<usize>(), 0usize..64, any::<usize>(), "[ -~]{0,12}"), 1..4)
    ) {
        let mut text = CALIBRATION.to_string();
        for (kind, at, len, pick, junk) in &kinds {
            text = mutate(&text, *kind, *at, *len, *pick, junk);
        }
        let input = text.clone();
        let r = answers(BOUND, move || {
            let _ = auger::reproduce::calibration_file::parse(&text, "fuzz");
        });
        prop_assert!(r.is_ok(), "{:?} on:\n{}", r, input);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 150, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn plots_of_any_floats_return(points in proptest::collection::vec((proptest::num::f64::ANY, proptest::num::f64::ANY), 0..6)) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.svg");
        let input = points.clone();
        let r = answers(BOUND, move || {
            auger::low_level::plot::lines(&path, "fuzz", "x", "y", &[("s".into(), points)]).unwrap();
        });
        prop_assert!(r.is_ok(), "{:?} on {:?}", r, input);
    }
}
