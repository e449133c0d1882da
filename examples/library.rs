//! A sweep from Rust: run, cancelled once its first chunk is checkpointed, then resumed.
use auger::{
    BackendChoice, Cancel, Engine, Error, Observer, Outcome, Quiet, RunOptions, Sweep, Tick,
};

/// Stops the run once a checkpointed chunk is done, as a host's stop button would.
struct StopAfterFirstChunk(Cancel);

impl Observer for StopAfterFirstChunk {
    fn tick(&self, t: &Tick) {
        if t.chunk.is_some_and(|[done, _]| done >= 1) {
            self.0.raise();
        }
    }
    fn cancelled(&self) -> bool {
        self.0.is_raised()
    }
}

fn main() -> auger::Result<()> {
    let sweep = Sweep::from_file("sweeps/smoke.toml".as_ref())?;
    let engine = Engine::select(BackendChoice::Cpu, 0, &Quiet)?;
    let out = std::env::temp_dir().join(format!("auger-library-{}", std::process::id()));
    let opts = RunOptions::default().checkpoint_every(8);
    let cancelled = sweep.run(&engine, &out, &opts, &StopAfterFirstChunk(Cancel::new()));
    assert!(matches!(cancelled, Err(Error::Cancelled)) && !out.join("results.json").exists());
    if let Outcome::Complete { complete, .. } = sweep.run(&engine, &out, &opts.resumed(), &Quiet)? {
        let first = &complete.results.groups[0];
        let radius = first.max_radius_mm.mean[0];
        println!(
            "resumed: {} rods per point, mean max radius {radius:.2} mm",
            first.instances
        );
    }
    std::fs::remove_dir_all(&out).map_err(Error::from)
}
