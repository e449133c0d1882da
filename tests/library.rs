//! The library's front door: a sweep run through `auger::Sweep`, cancelled by its observer
//! between batches on either backend, leaves what an interrupted run leaves (no completion
//! marker, its checkpoint), and resumes to the uninterrupted run's outputs byte for byte.

mod common;

use std::path::Path;

use auger::progress::Stage;
use auger::{Cancel, Engine, Error, Observer, Outcome, Quiet, RunOptions, Sweep, Tick};

/// Raises its cancellation once `chunks` checkpointed chunks are done, counting the batches
/// it is asked about after that.
struct StopAfter {
    chunks: u64,
    cancel: Cancel,
}

impl Observer for StopAfter {
    fn tick(&self, t: &Tick) {
        if t.chunk.is_some_and(|[done, _]| done >= self.chunks) {
            self.cancel.raise();
        }
    }
    fn cancelled(&self) -> bool {
        self.cancel.is_raised()
    }
}

/// Four grid points of 0.6 s rods, 12 each: 48 instances, 6 chunks of 8.
fn small_sweep() -> Sweep {
    let text = format!(
        "[sweep]\ninstances = 12\nseed = 11\n{}[grid]\nhardness_f = [2.7, 4.65]\nstabilizer_spacing_m = [4.0, \"none\"]\n",
        common::SHORT_RODS
    );
    Sweep::from_toml(&text, "small.toml").unwrap()
}

fn outputs(dir: &Path) -> Vec<(&'static str, Vec<u8>)> {
    [
        "results.json",
        "instances.parquet",
        "manifest.json",
        "exceedance.svg",
    ]
    .into_iter()
    .map(|n| (n, std::fs::read(dir.join(n)).unwrap()))
    .collect()
}

fn cancelled_then_resumed(engine: &Engine) {
    let sweep = small_sweep();
    let dir = tempfile::tempdir().unwrap();
    let (whole, broken) = (dir.path().join("whole"), dir.path().join("broken"));
    let opts = RunOptions::default().checkpoint_every(8);
    let Outcome::Complete { complete, .. } = sweep.run(engine, &whole, &opts, &Quiet).unwrap()
    else {
        panic!("a whole sweep is complete")
    };
    assert_eq!(complete.results.groups.len(), 4);

    let stop = StopAfter {
        chunks: 2,
        cancel: Cancel::new(),
    };
    match sweep.run(engine, &broken, &opts, &stop) {
        Err(Error::Cancelled) => {}
        Err(e) => panic!("cancelled with another error: {e}"),
        Ok(_) => panic!("the run ignored its cancellation"),
    }
    assert!(!broken.join("results.json").exists());
    assert!(!broken.join("report.html").exists());
    let chunks = std::fs::read_dir(broken.join("checkpoint"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "parquet")
        })
        .count();
    assert_eq!(
        chunks, 2,
        "the checkpoint holds the chunks done before the stop"
    );

    sweep.run(engine, &broken, &opts.resumed(), &Quiet).unwrap();
    assert_eq!(outputs(&whole), outputs(&broken));
}

#[test]
fn a_cancelled_cpu_sweep_resumes_to_the_uninterrupted_outputs() {
    cancelled_then_resumed(&Engine::cpu(0));
}

#[test]
fn a_cancelled_gpu_sweep_resumes_to_the_uninterrupted_outputs() {
    let Some(gpu) =
        common::gpu_or_skip("a_cancelled_gpu_sweep_resumes_to_the_uninterrupted_outputs")
    else {
        return;
    };
    cancelled_then_resumed(&Engine::Gpu(Box::new(gpu)));
}

/// The engine asks between batches on both backends: a raised cancellation runs nothing.
#[test]
fn the_engine_stops_at_its_first_batch_boundary_on_both_backends() {
    let p = common::short_rod(0.6, 0.2);
    let tables = auger::low_level::setup::Tables::<f32>::new(&p);
    let params: Vec<_> = (0..4)
        .map(|i| auger::model::instance::InstanceParams::new(&p, 1, i))
        .collect();
    let cancel = Cancel::new();
    cancel.raise();
    let stage = Stage::new(&cancel, "test", 4);
    let mut engines = vec![Engine::cpu(0)];
    if let Some(gpu) = common::gpu_or_skip("the_engine_stops_at_its_first_batch_boundary") {
        engines.push(Engine::Gpu(Box::new(gpu)));
    }
    for engine in &engines {
        match engine.run(&tables, &params, &stage) {
            Err(Error::Cancelled) => {}
            other => panic!("{}: {:?}", engine.kind(), other.map(|o| o.len())),
        }
        // Not raised: the same call runs.
        let ran = engine.run(&tables, &params, &Stage::quiet()).unwrap();
        assert_eq!(ran.len(), 4);
    }
}

/// The CLI's SIGINT goes through the same observer: the run unwinds at a batch boundary (said
/// on stderr), exits 130, keeps its checkpoint, and `--resume` finishes it.
#[test]
fn sigint_cancels_a_sweep_at_a_batch_boundary_and_it_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("long.toml");
    std::fs::write(
        &file,
        format!(
            "[sweep]\ninstances = 4000\nseed = 3\n{}",
            common::SHORT_RODS
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    let run = |extra: &[&str]| {
        let mut c = common::auger();
        c.args(["sweep", file.to_str().unwrap(), "--backend", "cpu"])
            .args(["--checkpoint-every", "256", "--progress", "none", "--out"])
            .arg(&out)
            .args(extra);
        c
    };
    let child = run(&[])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Once a chunk is checkpointed the run is mid-way.
    let start = std::time::Instant::now();
    while !out.join("checkpoint/progress.json").exists() {
        assert!(start.elapsed().as_secs() < 120, "no chunk was checkpointed");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let _ = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{stderr}");
    assert!(
        stderr.contains("interrupted by SIGINT: stopped at a batch boundary"),
        "{stderr}"
    );
    assert!(!out.join("results.json").exists());
    common::assert_ok(&run(&["--resume"]).output().unwrap());
    assert!(out.join("results.json").exists());
}
