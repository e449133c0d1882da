//! What a sweep will cost before it starts: peak memory (a streamed sweep holds one chunk of
//! records; a stopping sweep holds them all) and, on the CPU backend, time; a run that cannot
//! fit this machine's memory is refused before it allocates anything.

use crate::backend::Engine;
use crate::error::{Error, Result};
use crate::sweep::plan::SweepPlan;

/// Peak bytes per instance held: its record and its parameters (measured about 1 KB at 5
/// measure points: 10⁵ rods in chunks of 16 384 peak 6 MB above 10⁴ rods in one), with margin.
pub const BYTES_PER_INSTANCE: u64 = 2 * 1024;
/// The process without instances (tables, a row group of the table, the binary; measured
/// 11 MB).
pub const BASE_BYTES: u64 = 32 << 20;
/// The CPU backend's measured throughput per thread at 40 cells (docs/PERFORMANCE.md: 2.2e6
/// instance-steps/s on this project's 2 cores); it scales about as 1/cells.
pub const CPU_STEPS_PER_THREAD_S: f64 = 1.1e6;

#[derive(Clone, Debug)]
pub struct Estimate {
    pub instances: u64,
    pub instance_steps: f64,
    pub bytes: u64,
    pub available_bytes: Option<u64>,
    /// On the CPU backend; None where the speed is not known in advance (a GPU).
    pub seconds: Option<f64>,
    /// A streamed run's table: (bytes it needs at most, bytes free where it goes).
    pub disk: Option<(u64, Option<u64>)>,
}

/// Disk bytes per instance of the table, at most: every number an uncompressed double, twice
/// (the checkpoint's chunks and the joined table exist together at the end), and the CSV's
/// shortest-exact text at up to 24 bytes a number.
pub fn disk_bytes_per_instance(plan: &SweepPlan, csv: bool) -> u64 {
    let columns = crate::sweep::table::InstanceTable::new(plan)
        .columns()
        .len() as u64;
    columns * 8 * 2 + if csv { columns * 24 } else { 0 }
}

/// The estimate for a streamed run of `instances` instances, `chunk` at a time, into `out`.
pub fn of_streamed(
    plan: &SweepPlan,
    instances: u64,
    chunk: u64,
    engine: &Engine,
    out: &std::path::Path,
    csv: bool,
) -> Estimate {
    let mut e = of_sweep(plan, instances, engine);
    e.bytes = BASE_BYTES + instances.min(chunk) * BYTES_PER_INSTANCE;
    e.disk = Some((
        instances * disk_bytes_per_instance(plan, csv),
        free_disk(out),
    ));
    e
}

/// Bytes free to this user on the file system holding `dir` (statvfs); None where unknown.
pub fn free_disk(dir: &std::path::Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let path = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
    let mut s: libc::statvfs = unsafe { std::mem::zeroed() };
    // SAFETY: a NUL-terminated path and a struct for statvfs to fill.
    let rc = unsafe { libc::statvfs(path.as_ptr(), &mut s) };
    (rc == 0).then(|| s.f_bavail as u64 * s.f_frsize as u64)
}

/// The estimate for `instances` instances of `plan` held in memory on `engine`.
pub fn of_sweep(plan: &SweepPlan, instances: u64, engine: &Engine) -> Estimate {
    let instance_steps = instances as f64 * plan.base.steps() as f64;
    let cells = plan.base.cells as f64;
    // No rate is known for a GPU before it has run.
    let seconds = engine.cpu_threads().map(|n| {
        let rate = CPU_STEPS_PER_THREAD_S * n as f64 * 40.0 / cells;
        instance_steps / rate
    });
    Estimate {
        instances,
        instance_steps,
        bytes: BASE_BYTES + instances * BYTES_PER_INSTANCE,
        available_bytes: available_memory(),
        seconds,
        disk: None,
    }
}

/// (GB needed, GB available) where `bytes` would not fit in 90 % of `available` (None: the
/// machine's memory is unknown, and nothing is refused). Every command's memory refusal.
pub fn memory_shortfall(bytes: u64, available: Option<u64>) -> Option<(f64, f64)> {
    let avail = available?;
    (bytes as f64 > 0.9 * avail as f64).then(|| (bytes as f64 / 1e9, avail as f64 / 1e9))
}

/// MemAvailable from /proc/meminfo (Linux); None elsewhere.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

impl Estimate {
    /// Worth printing: over a few seconds on the CPU, or 10⁹ instance-steps on a GPU.
    pub fn worth_printing(&self) -> bool {
        self.seconds.map_or(self.instance_steps > 1e9, |s| s > 3.0)
    }

    /// Refuses a run whose memory estimate exceeds 90 % of what this machine has available, or
    /// whose table would not fit on the disk it is written to.
    pub fn check(&self) -> Result<()> {
        if let Some((need, Some(free))) = self.disk {
            if need > free {
                return Err(Error::invalid(
                    "sweep.instances",
                    format!("{} (in this run)", self.instances),
                    &format!(
                        "its table needs up to {:.1} GB of disk in the output folder, which has {:.1} GB free; split it into shards (--shard i/n) written to other disks, or run fewer instances",
                        need as f64 / 1e9,
                        free as f64 / 1e9
                    ),
                ));
            }
        }
        match self.shortfall() {
            Some((need, have)) => Err(Error::invalid(
                "sweep.instances",
                format!("{} (in this run)", self.instances),
                &format!(
                    "needs about {need:.1} GB of memory, this machine has {have:.1} GB available; lower --checkpoint-every"
                ),
            )),
            None => Ok(()),
        }
    }

    /// (GB needed, GB available) where the run would not fit in 90 % of what is available.
    pub fn shortfall(&self) -> Option<(f64, f64)> {
        memory_shortfall(self.bytes, self.available_bytes)
    }
}

impl std::fmt::Display for Estimate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "estimate: {} instances, {:.3e} instance-steps, peak memory at most about {:.0} MB",
            self.instances,
            self.instance_steps,
            self.bytes as f64 / 1e6
        )?;
        match self.seconds {
            Some(s) => write!(f, ", about {s:.0} s on the CPU backend"),
            None => write!(f, " (GPU time is not estimated before it runs)"),
        }
    }
}
