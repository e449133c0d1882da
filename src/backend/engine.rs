//! Choosing a backend (auto, cpu or gpu) and running instances of one rod on it: the one place
//! that knows the backends apart.

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use crate::backend::cpu::Batch;
use crate::backend::gpu::tuning::GpuTuning;
use crate::backend::gpu::{GpuContext, GpuStepper, RunOptions};
use crate::error::{Error, Result};
use crate::model::hole::HoleShape;
use crate::model::instance::InstanceParams;
use crate::observe::{Observables, Sample};
use crate::progress::{Observer, Stage};
use crate::setup::Tables;

/// Lanes per CPU batch at most: wider batches amortise each DOF loop's overhead over more
/// instances (measured on the 2-core Xeon, 4096 instances: 16 lanes 1.15e6, 32 lanes 1.83e6,
/// 64 lanes 2.05e6, 128 lanes 2.16e6, 256 lanes 2.09e6 instance-steps/s).
pub const CPU_LANES: usize = 128;
/// Lanes per CPU batch at least (one AVX-512 vector of f32).
pub const CPU_MIN_LANES: usize = 16;

/// Lanes per batch for `instances` instances on `threads` threads: the widest batch that still
/// leaves every thread two batches, in whole vectors. Results do not depend on it: every lane
/// runs the same operations whatever its batch.
pub fn cpu_lanes(instances: usize, threads: usize) -> usize {
    let per_thread = instances.div_ceil(2 * threads.max(1));
    per_thread
        .div_ceil(CPU_MIN_LANES)
        .saturating_mul(CPU_MIN_LANES)
        .clamp(CPU_MIN_LANES, CPU_LANES)
}

/// What the user asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BackendChoice {
    /// A hardware GPU if there is one, else the CPU (software adapters are not GPUs).
    Auto,
    Cpu,
    /// Any adapter, software ones too; an error if there is none.
    Gpu,
}

impl std::str::FromStr for BackendChoice {
    type Err = String;

    fn from_str(text: &str) -> std::result::Result<Self, String> {
        match text {
            "auto" => Ok(BackendChoice::Auto),
            "cpu" => Ok(BackendChoice::Cpu),
            "gpu" => Ok(BackendChoice::Gpu),
            _ => Err("expected auto, cpu or gpu".into()),
        }
    }
}

impl std::fmt::Display for BackendChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            BackendChoice::Auto => "auto",
            BackendChoice::Cpu => "cpu",
            BackendChoice::Gpu => "gpu",
        })
    }
}

/// A ready backend.
pub enum Engine {
    /// The CPU backend on `threads` worker threads (0: all cores).
    Cpu {
        threads: usize,
    },
    Gpu(Box<GpuStepper>),
}

impl Engine {
    pub fn cpu(threads: usize) -> Self {
        Engine::Cpu { threads }
    }

    /// The backend for `choice`; `observer` is told in one line why auto fell back to the CPU.
    pub fn select(choice: BackendChoice, threads: usize, observer: &dyn Observer) -> Result<Self> {
        match choice {
            BackendChoice::Cpu => Ok(Engine::cpu(threads)),
            // Without an adapter: Error::NoAdapter, for the caller to word.
            BackendChoice::Gpu => Ok(Engine::Gpu(Box::new(GpuStepper::new(GpuContext::new()?)?))),
            BackendChoice::Auto => match GpuContext::new() {
                Ok(ctx) if !ctx.adapter.software => {
                    Ok(Engine::Gpu(Box::new(GpuStepper::new(ctx)?)))
                }
                Ok(ctx) => {
                    observer.say(&format!(
                        "only a software adapter ({}); using the CPU backend (the gpu backend uses it)",
                        ctx.adapter.name
                    ));
                    Ok(Engine::cpu(threads))
                }
                Err(e) => {
                    observer.say(&format!("{e}; falling back to the CPU backend"));
                    Ok(Engine::cpu(threads))
                }
            },
        }
    }

    /// The GPU backend on the first adapter (software ones too) at `tuning`, whatever
    /// `AUGER_GPU_TUNING` says (the tuning sweep's configurations).
    pub fn gpu_tuned(tuning: GpuTuning) -> Result<Self> {
        Ok(Engine::Gpu(Box::new(GpuStepper::with_tuning(
            GpuContext::new()?,
            tuning,
        )?)))
    }

    /// A GPU engine's steps per dispatch set to `steps` (None: adaptive); the pipeline stays,
    /// since the workgroup size is all it is compiled for. Nothing on the CPU.
    pub fn set_steps_per_dispatch(&mut self, steps: Option<u32>) -> Result<()> {
        if let Engine::Gpu(g) = self {
            let tuning = GpuTuning {
                steps_per_dispatch: steps,
                ..g.tuning
            };
            tuning.validate(&g.ctx.limits)?;
            g.tuning = tuning;
        }
        Ok(())
    }

    /// The GPU's launch configuration (None on the CPU).
    pub fn gpu_tuning(&self) -> Option<GpuTuning> {
        match self {
            Engine::Cpu { .. } => None,
            Engine::Gpu(g) => Some(g.tuning),
        }
    }

    /// A streamed sweep's instances per checkpointed chunk: on the CPU, enough that each chunk
    /// keeps every core busy to its end (128 batches of 128 lanes); on a GPU, several full
    /// batches.
    pub fn default_chunk(&self) -> u32 {
        match self {
            Engine::Cpu { .. } => 16_384,
            Engine::Gpu(_) => 131_072,
        }
    }

    /// The CPU backend's worker threads (None on a GPU).
    pub fn cpu_threads(&self) -> Option<usize> {
        match self {
            Engine::Cpu { threads } => Some(worker_threads(*threads)),
            Engine::Gpu(_) => None,
        }
    }

    /// Whether the instances run on a GPU (which wants wide rounds and batches).
    pub fn is_gpu(&self) -> bool {
        matches!(self, Engine::Gpu(_))
    }

    /// Which code `traffic.rs` counts for a run of `instances` instances on this engine.
    pub fn traffic_side(&self, instances: usize) -> crate::backend::traffic::Side {
        use crate::backend::traffic::Side;
        match self {
            Engine::Cpu { threads } => Side::Cpu {
                lanes: cpu_lanes(instances, worker_threads(*threads)),
            },
            _ => Side::Gpu,
        }
    }

    /// "cpu" or "gpu", as results and benchmark rows name it.
    pub fn kind(&self) -> &'static str {
        match self {
            Engine::Cpu { .. } => "cpu",
            Engine::Gpu(_) => "gpu",
        }
    }

    /// The device, in words.
    pub fn device(&self) -> String {
        match self {
            Engine::Cpu { threads } => format!("CPU, {} threads", worker_threads(*threads)),
            Engine::Gpu(g) => g.ctx.adapter.label(),
        }
    }

    /// Runs one instance for the rod's full duration, sampling lane 0's state every `every`
    /// steps (`simulate`'s time series).
    pub fn run_sampled(
        &self,
        tables: &Tables<f32>,
        instance: InstanceParams,
        every: u32,
    ) -> Result<(Observables, Vec<Sample>)> {
        let every = every.max(1);
        match self {
            Engine::Cpu { .. } => {
                let mut batch = Batch::new(tables, vec![instance]);
                let mut samples = Vec::new();
                batch.run_with(tables.steps, |b| {
                    if b.step % every == 0 {
                        samples.push(b.sample());
                    }
                });
                Ok((batch.observables().remove(0), samples))
            }
            Engine::Gpu(gpu) => {
                let opts = RunOptions {
                    series_every: every,
                    ..Default::default()
                };
                let mut run = gpu.run(tables, &[instance], &opts, &Stage::quiet())?;
                let samples = run.samples(tables, every);
                Ok((run.observables.remove(0), samples))
            }
        }
    }

    /// Runs independent jobs that each call this engine: side by side on the CPU, where each is
    /// one small batch that alone would leave cores idle; one after another on the GPU, where
    /// each already fills the device. Results in the order of `items`.
    pub fn run_jobs<I: Sync, T: Send>(
        &self,
        items: &[I],
        job: impl Fn(&I) -> Result<T> + Sync + Send,
    ) -> Result<Vec<T>> {
        match self {
            Engine::Cpu { .. } => items.par_iter().map(job).collect(),
            Engine::Gpu(_) => items.iter().map(job).collect(),
        }
    }

    /// Runs every instance of `params` (one rod) for the rod's full duration; `progress` gets
    /// the number of instances finished so far, and is asked between batches whether to stop.
    pub fn run(
        &self,
        tables: &Tables<f32>,
        params: &[InstanceParams],
        progress: &Stage,
    ) -> Result<Vec<Observables>> {
        self.run_in_holes(tables, params, &[], progress)
    }

    /// `run` with instance i in `holes[i]` (its wall's centreline and the face's anchor;
    /// straight where `holes` is shorter).
    pub fn run_in_holes(
        &self,
        tables: &Tables<f32>,
        params: &[InstanceParams],
        holes: &[HoleShape],
        progress: &Stage,
    ) -> Result<Vec<Observables>> {
        match self {
            Engine::Cpu { threads } => run_cpu(tables, params, holes, *threads, progress),
            Engine::Gpu(g) => Ok(g
                .run_in_holes(tables, params, holes, &RunOptions::default(), progress)?
                .observables),
        }
    }
}

/// The CPU backend's worker threads for a `threads` setting (0: the global pool, all cores).
fn worker_threads(threads: usize) -> usize {
    if threads == 0 {
        rayon::current_num_threads()
    } else {
        threads
    }
}

/// Lane-major batches of consecutive instances spread over a rayon pool.
fn run_cpu(
    tables: &Tables<f32>,
    params: &[InstanceParams],
    holes: &[HoleShape],
    threads: usize,
    progress: &Stage,
) -> Result<Vec<Observables>> {
    let done = AtomicU64::new(0);
    let run = || -> Result<Vec<Vec<Observables>>> {
        let lanes = cpu_lanes(params.len(), rayon::current_num_threads());
        params
            .par_chunks(lanes)
            .enumerate()
            .map(|(b, chunk)| {
                // Between batches: a cancelled run starts no more of them.
                progress.check()?;
                let holes = HoleShape::batch(holes, b * lanes, chunk.len());
                let mut batch = Batch::in_holes(tables, chunk.to_vec(), holes);
                batch.run_with(tables.steps, |_| {});
                let n = chunk.len() as u64;
                progress.done(done.fetch_add(n, Ordering::Relaxed) + n);
                Ok(batch.observables())
            })
            .collect()
    };
    // All cores: the global pool (no pool built per call, e.g. per field length in reproduce).
    let chunks = if threads == 0 {
        run()
    } else {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::invalid("threads", threads, &e.to_string()))?
            .install(run)
    }?;
    Ok(chunks.into_iter().flatten().collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_batches_are_whole_vectors_and_leave_every_thread_two() {
        assert_eq!(cpu_lanes(1, 2), CPU_MIN_LANES);
        assert_eq!(cpu_lanes(100_000, 2), CPU_LANES);
        // 200 instances on 2 threads: 50 per batch, rounded up to whole vectors of 16.
        assert_eq!(cpu_lanes(200, 2), 64);
        for n in [1, 17, 200, 5000] {
            assert_eq!(cpu_lanes(n, 4) % CPU_MIN_LANES, 0);
        }
    }

    #[test]
    fn backend_choices_parse_and_print_the_same_names() {
        for name in ["auto", "cpu", "gpu"] {
            let c: BackendChoice = name.parse().unwrap();
            assert_eq!(c.to_string(), name);
        }
        assert!("tpu".parse::<BackendChoice>().is_err());
    }
}
