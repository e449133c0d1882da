//! The counted memory traffic (backend/traffic.rs) against what the compiled CPU step does:
//! valgrind's DHAT counts every byte loaded and stored in each heap block, so running one batch
//! (examples/traffic.rs) for two step counts and taking the difference gives the step's bytes per
//! instance-step in the batch's state and scratch. A pass that gains or loses a row changes that
//! measurement; the count must follow it.
//!
//! Needs valgrind and the example binary (`cargo test` builds it). Without valgrind the test
//! skips with a note, unless AUGER_REQUIRE_VALGRIND=1 (set by .ci/run), where it fails.

use std::path::PathBuf;
use std::process::Command;

use auger::low_level::bench::bench_params;
use auger::low_level::integrate::scheme::Integrator;
use auger::low_level::setup::Tables;
use auger::low_level::traffic::{Side, StepTraffic};
use auger::model::params::BitLaw;

fn required() -> bool {
    std::env::var("AUGER_REQUIRE_VALGRIND").is_ok_and(|v| v == "1")
}

/// The example binary beside this test's (target/<profile>/examples/traffic).
fn example() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let path = exe.parent()?.parent()?.join("examples").join("traffic");
    path.exists().then_some(path)
}

fn valgrind() -> bool {
    Command::new("valgrind")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Bytes (read, written) in blocks allocated by `Batch::new` after `steps` steps.
fn dhat_state_bytes(
    exe: &PathBuf,
    lanes: u32,
    steps: u32,
    cells: u32,
    integrator: &str,
    geometric: bool,
    law: BitLaw,
) -> (f64, f64) {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let out = dir.path().join("dhat.json");
    let status = Command::new("valgrind")
        .arg("--tool=dhat")
        .arg(format!("--dhat-out-file={}", out.display()))
        .arg(exe)
        .args([lanes, steps, cells].map(|v| v.to_string()))
        .arg(integrator)
        .args(geometric.then_some("geometric"))
        .arg(format!("vreg={UNSTIFF_VREG}"))
        .arg(format!("law={}", law.name()))
        .output()
        .expect("valgrind runs");
    assert!(status.status.success(), "{status:?}");
    let data: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("DHAT's output"))
            .expect("DHAT's JSON");
    let frames = data["ftbl"].as_array().expect("ftbl");
    let (mut read, mut written) = (0.0, 0.0);
    for pp in data["pps"].as_array().expect("pps") {
        let in_batch = pp["fs"].as_array().expect("fs").iter().any(|i| {
            let f = frames[i.as_u64().unwrap() as usize].as_str().unwrap_or("");
            f.contains("Batch<R>::new") || f.contains("batch::Batch")
        });
        if in_batch {
            read += pp["rb"].as_f64().unwrap_or(0.0);
            written += pp["wb"].as_f64().unwrap_or(0.0);
        }
    }
    (read, written)
}

/// The friction regularisation the measured batches run with: wide enough that no node's slope
/// reaches `STIFF_SLOPE`, so the friction correction after the solves, which the count leaves
/// out (it runs only where a node sticks: src/backend/traffic.rs), never runs (if it did, DHAT
/// would read far more than the count and this test would fail). At the preset's 0.01 m/s the rods stick in these early
/// steps and DHAT reads about twice the count (docs/PERFORMANCE.md).
const UNSTIFF_VREG: f64 = 0.1;

#[test]
fn counted_cpu_traffic_matches_what_the_compiled_step_does() {
    let Some(exe) = example() else {
        let why = "examples/traffic is not built (`cargo test` builds it)";
        assert!(!required(), "{why}");
        println!("skipped: {why}");
        return;
    };
    if !valgrind() {
        assert!(!required(), "valgrind is not installed");
        println!("skipped: valgrind is not installed (apt-get install valgrind)");
        return;
    }
    // Full and quarter blocks and a tail lane, both integrators, two rods, the geometric
    // stiffness off and on, each bit law.
    for (lanes, cells, integrator, geometric, law) in [
        (37, 10, "houbolt", false, BitLaw::DepthOfCut),
        (32, 20, "newmark", false, BitLaw::DepthOfCut),
        (37, 10, "houbolt", true, BitLaw::DepthOfCut),
        (37, 10, "houbolt", false, BitLaw::Prescribed),
        (37, 10, "houbolt", false, BitLaw::Rate),
    ] {
        let (s0, s1) = (10, 30);
        let (r0, w0) = dhat_state_bytes(&exe, lanes, s0, cells, integrator, geometric, law);
        let (r1, w1) = dhat_state_bytes(&exe, lanes, s1, cells, integrator, geometric, law);
        let per = (lanes * (s1 - s0)) as f64;
        let (read, written) = ((r1 - r0) / per, (w1 - w0) / per);
        let mut p = bench_params(cells, s1).unwrap();
        p.integrator = match integrator {
            "houbolt" => Integrator::Houbolt,
            _ => Integrator::Newmark,
        };
        p.geometric_stiffness = geometric;
        p.bit_law = law;
        let tables = Tables::<f32>::new(&p);
        let counted = StepTraffic::of(
            &tables,
            Side::Cpu {
                lanes: lanes as usize,
            },
        );
        let (cr, cw) = counted.state_bytes();
        println!(
            "{cells} cells, {lanes} lanes, {integrator}, geometric {geometric}, {}: DHAT {read:.1} B read, {written:.1} B \
             written per instance-step; counted {cr:.1}, {cw:.1}",
            law.name()
        );
        for (what, measured, count) in [("read", read, cr), ("written", written, cw)] {
            let off = (count - measured).abs() / measured;
            assert!(
                off < 0.01,
                "{what}: counted {count:.1} B against DHAT's {measured:.1} B per instance-step \
                 ({:.1} % off): the count no longer follows the code",
                100.0 * off
            );
        }
    }
}
