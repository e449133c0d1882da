//! The GPU backend's host side: the step pipeline is built once; per rod the tables, drive
//! schedule and the lane-major state are uploaded once per batch and stay on the device while
//! dispatches of many steps each run; only the accumulators (and lane 0's time series, if asked
//! for) come back.

use std::time::Instant;

use bytemuck::cast_slice;

use crate::backend::gpu::context::GpuContext;
use crate::backend::gpu::layout::{self, DeviceLayout, DispatchRange, StepConfig};
use crate::backend::gpu::shaders;
use crate::backend::gpu::tuning::{GpuTuning, MAX_STEPS_PER_DISPATCH};
use crate::error::{Error, Result};
use crate::model::hole::HoleShape;
use crate::model::instance::InstanceParams;
use crate::observe::{self, Observables, Sample};
use crate::progress::Stage;
use crate::setup::InitialState;
use crate::setup::Tables;

/// The state buffer's ceiling, below the adapter's own limits, so a batch never asks a small
/// GPU (or a shared one) for most of its memory.
const STATE_BUDGET_BYTES: u64 = 1 << 30;
/// Steps per dispatch are adapted so that each dispatch takes about this long: long enough
/// that the per-dispatch round trip is noise, short enough for a moving progress bar and well
/// under any driver watchdog (about 2 s on desktop drivers).
const DISPATCH_TARGET_S: f64 = 0.1;

#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Lane 0 records a sample every this many steps (0: no time series).
    pub series_every: u32,
    /// At most this many lanes per batch (tests use it to force several batches).
    pub max_lanes: Option<u32>,
    /// A fixed number of steps per dispatch instead of the tuning's (tests use it to show that
    /// the chunking does not change results).
    pub steps_per_dispatch: Option<u32>,
}

pub struct GpuRun {
    pub observables: Vec<Observables>,
    /// Lane 0's samples, 4·points + 1 values each (see shaders/step.wgsl `record_sample`).
    pub series: Vec<f32>,
    pub batches: usize,
    pub lanes_per_batch: u32,
    pub dispatches: usize,
}

impl GpuRun {
    /// Lane 0's series as samples, the `every`-th step's first (`record_sample`'s layout: 4
    /// values per measure point, then the bit speed ratio).
    pub fn samples(&self, tables: &Tables<f32>, every: u32) -> Vec<Sample> {
        let points = tables.measure.len();
        let dt = tables.params.dt_s;
        self.series
            .chunks_exact(4 * points + 1)
            .enumerate()
            .map(|(k, s)| Sample {
                time_s: ((k as u32 + 1) * every) as f64 * dt,
                points: (0..points)
                    .map(|j| std::array::from_fn(|c| s[4 * j + c] as f64))
                    .collect(),
                bit_speed_ratio: s[4 * points] as f64,
            })
            .collect()
    }
}

pub struct GpuStepper {
    pub ctx: GpuContext,
    pipeline: wgpu::ComputePipeline,
    pub tuning: GpuTuning,
}

/// A run's device buffers, made once and reused by every batch and dispatch.
struct RunBuffers {
    // Bound, never touched again by the host.
    _table: wgpu::Buffer,
    _drive: wgpu::Buffer,
    instances: wgpu::Buffer,
    state: wgpu::Buffer,
    series: wgpu::Buffer,
    uniform: wgpu::Buffer,
    range: wgpu::Buffer,
    staging: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

/// Steps per dispatch: doubled or halved after each dispatch towards `DISPATCH_TARGET_S`
/// (unless fixed by the options), within the adapter's loop budget.
struct DispatchPlan {
    chunk: u32,
    max_chunk: u32,
    fixed: bool,
}

impl DispatchPlan {
    fn new(stepper: &GpuStepper, cfg: &StepConfig, opts: &RunOptions) -> Self {
        // On llvmpipe a dispatch must stay under its loop limiter (see `loop_headers_per_step`).
        let max_chunk = if stepper.ctx.adapter.software {
            let per_step = layout::loop_headers_per_step(cfg);
            ((layout::SOFTWARE_LOOP_BUDGET / per_step) as u32).clamp(1, MAX_STEPS_PER_DISPATCH)
        } else {
            MAX_STEPS_PER_DISPATCH
        };
        let fixed = opts
            .steps_per_dispatch
            .or(stepper.tuning.steps_per_dispatch);
        DispatchPlan {
            chunk: fixed.unwrap_or(1).clamp(1, max_chunk),
            max_chunk,
            fixed: fixed.is_some(),
        }
    }

    fn adapt(&mut self, elapsed_s: f64) {
        if self.fixed {
            return;
        }
        if elapsed_s < 0.5 * DISPATCH_TARGET_S {
            self.chunk = (self.chunk * 2).min(self.max_chunk);
        } else if elapsed_s > 2.0 * DISPATCH_TARGET_S {
            self.chunk = (self.chunk / 2).max(1);
        }
    }
}

/// The drive's (s, ṡ, s̈, phase) per step, computed in f64 on the host, as the device reads it.
fn drive_table(tables: &Tables<f32>, limits: &wgpu::Limits) -> Result<Vec<[f32; 4]>> {
    let steps = tables.steps;
    let drive: Vec<[f32; 4]> = (0..=steps)
        .map(|s| {
            let d = tables.drive(s);
            [d.s as f32, d.s_dot as f32, d.s_ddot as f32, d.phase as f32]
        })
        .collect();
    if std::mem::size_of_val(drive.as_slice()) as u64 > limits.max_storage_buffer_binding_size {
        return Err(Error::invalid(
            "duration_s",
            tables.params.duration_s,
            &format!("{steps} steps exceed this adapter's storage limit for the drive table"),
        ));
    }
    Ok(drive)
}

/// Bytes of a lane-major region of `rows` rows, `lanes` wide.
fn row_bytes(rows: u32, lanes: u32) -> u64 {
    rows as u64 * lanes as u64 * 4
}

/// Re-strides a lane-major vector from `from` lanes to `to` lanes (zero padding).
fn restride(v: &[f32], from: usize, to: usize) -> Vec<f32> {
    if from == to {
        return v.to_vec();
    }
    let rows = v.len() / from.max(1);
    let mut out = vec![0.0; rows * to];
    for r in 0..rows {
        out[r * to..r * to + from].copy_from_slice(&v[r * from..(r + 1) * from]);
    }
    out
}

impl GpuStepper {
    /// The step pipeline at the configuration `AUGER_GPU_TUNING` names, else the default.
    pub fn new(ctx: GpuContext) -> Result<Self> {
        let tuning = GpuTuning::from_env()?.unwrap_or_default();
        Self::with_tuning(ctx, tuning)
    }

    /// The step pipeline at `tuning` (refused by field where the adapter cannot launch it).
    pub fn with_tuning(ctx: GpuContext, tuning: GpuTuning) -> Result<Self> {
        tuning.validate(&ctx.limits)?;
        let source = shaders::step_source_for(tuning.workgroup_size);
        let pipeline = ctx.pipeline("step", &source, "run_steps")?;
        Ok(GpuStepper {
            ctx,
            pipeline,
            tuning,
        })
    }

    /// Lanes per batch for a rod with `rows` state rows: the state buffer within the adapter's
    /// storage-binding and buffer limits and the budget, a whole number of workgroups.
    pub fn capacity(&self, rows: u32) -> u32 {
        let l = &self.ctx.limits;
        let bytes = l
            .max_storage_buffer_binding_size
            .min(l.max_buffer_size)
            .min(STATE_BUDGET_BYTES);
        let lanes = bytes / row_bytes(rows, 1);
        let group = self.tuning.workgroup_size as u64;
        let groups = (lanes / group).min(l.max_compute_workgroups_per_dimension as u64);
        (groups * group).min(u32::MAX as u64) as u32
    }

    /// Runs every instance of `params` (one rod, `tables`) for the rod's full step count.
    /// `progress` gets the number of instance-equivalents finished (fractional batches count).
    ///
    /// The phases: size the batches to the adapter, make the buffers once, then per batch
    /// upload its instances and initial state, step it in dispatches sized to a target time
    /// (reading lane 0's series after each), and read back its accumulators.
    pub fn run(
        &self,
        tables: &Tables<f32>,
        params: &[InstanceParams],
        opts: &RunOptions,
        progress: &Stage,
    ) -> Result<GpuRun> {
        self.run_in_holes(tables, params, &[], opts, progress)
    }

    /// `run` with instance i in `holes[i]` (straight where `holes` is shorter).
    pub fn run_in_holes(
        &self,
        tables: &Tables<f32>,
        params: &[InstanceParams],
        holes: &[HoleShape],
        opts: &RunOptions,
        progress: &Stage,
    ) -> Result<GpuRun> {
        let layout = DeviceLayout::new(tables);
        let lanes = self.lanes_per_batch(&layout, params.len() as u32, opts)?;
        let drive = drive_table(tables, &self.ctx.limits)?;
        let bufs = self.buffers(tables, &layout, &drive, lanes, opts.series_every);
        let mut cfg = layout.config;
        cfg.lanes = lanes;
        cfg.series_every = opts.series_every;
        let mut dispatch = DispatchPlan::new(self, &cfg, opts);
        let mut run = GpuRun {
            observables: Vec::with_capacity(params.len()),
            series: Vec::new(),
            batches: 0,
            lanes_per_batch: lanes,
            dispatches: 0,
        };
        for (b, batch) in params.chunks(lanes as usize).enumerate() {
            // Between batches: a cancelled run uploads no more of them.
            progress.check()?;
            run.batches += 1;
            cfg.active_lanes = batch.len() as u32;
            self.ctx
                .queue
                .write_buffer(&bufs.uniform, 0, bytemuck::bytes_of(&cfg));
            let batch_holes = HoleShape::batch(holes, b * lanes as usize, batch.len());
            self.upload(
                &cfg,
                &bufs.state,
                &bufs.instances,
                tables,
                batch,
                batch_holes,
            )?;
            let batch_progress = |done: u32| {
                let steps = tables.steps.max(1) as u64;
                progress.done(b as u64 * lanes as u64 + batch.len() as u64 * done as u64 / steps);
                // Between dispatches: a cancelled run submits no more of them.
                progress.check()
            };
            self.step_batch(
                &bufs,
                &cfg,
                tables,
                &mut dispatch,
                &mut run,
                &batch_progress,
            )?;
            self.read_observables(&bufs, &cfg, tables, &mut run.observables)?;
        }
        Ok(run)
    }

    /// Lanes per batch: a whole number of workgroups, within the adapter's capacity for this
    /// rod's state, no wider than the instances need (or `opts.max_lanes`).
    fn lanes_per_batch(&self, layout: &DeviceLayout, total: u32, opts: &RunOptions) -> Result<u32> {
        let capacity = self.capacity(layout.rows);
        if capacity == 0 {
            return Err(Error::Gpu(format!(
                "one instance needs {} bytes of state, more than this adapter's storage limit",
                row_bytes(layout.rows, 1)
            )));
        }
        let group = self.tuning.workgroup_size;
        let wanted = total.div_ceil(group) * group;
        Ok(capacity
            .min(wanted.max(group))
            .min(opts.max_lanes.map_or(u32::MAX, |m| m.max(1))))
    }

    /// The run's buffers and bind group, made once and reused by every batch.
    fn buffers(
        &self,
        tables: &Tables<f32>,
        layout: &DeviceLayout,
        drive: &[[f32; 4]],
        lanes: u32,
        every: u32,
    ) -> RunBuffers {
        let ctx = &self.ctx;
        let dev = &ctx.device;
        let none = wgpu::BufferUsages::empty();
        let copy_dst = wgpu::BufferUsages::COPY_DST;
        let buffer = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let table = ctx.storage_with("tables", cast_slice(&layout.tables), none);
        let drive = ctx.storage_with("drive", cast_slice(drive), none);
        let instances = buffer(
            "instances",
            (lanes as usize * std::mem::size_of::<InstanceParams>()) as u64,
            wgpu::BufferUsages::STORAGE | copy_dst,
        );
        let state = buffer(
            "state",
            row_bytes(layout.rows, lanes),
            wgpu::BufferUsages::STORAGE | copy_dst | wgpu::BufferUsages::COPY_SRC,
        );
        let stride = 4 * tables.measure.len() as u32 + 1;
        let max_samples = MAX_STEPS_PER_DISPATCH
            .checked_div(every)
            .map_or(0, |k| k + 1);
        let series_bytes = 4 * (max_samples * stride).max(1) as u64;
        let series = buffer(
            "series",
            series_bytes,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        );
        let uniform = buffer(
            "config",
            std::mem::size_of::<StepConfig>() as u64,
            wgpu::BufferUsages::UNIFORM | copy_dst,
        );
        let range = buffer(
            "range",
            std::mem::size_of::<DispatchRange>() as u64,
            wgpu::BufferUsages::STORAGE | copy_dst,
        );
        // One staging buffer for every read-back of the run: the series after each dispatch
        // and the accumulators after each batch (wgpu's repeated_compute reuses its the same way).
        let acc_bytes = row_bytes(observe::slots(tables.measure.len()) as u32, lanes);
        let staging = buffer(
            "readback",
            series_bytes.max(acc_bytes),
            wgpu::BufferUsages::MAP_READ | copy_dst,
        );
        let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("step"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &[
                (0, &uniform),
                (1, &table),
                (2, &drive),
                (3, &instances),
                (4, &state),
                (5, &series),
                (6, &range),
            ]
            .map(|(binding, buf)| wgpu::BindGroupEntry {
                binding,
                resource: buf.as_entire_binding(),
            }),
        });
        RunBuffers {
            _table: table,
            _drive: drive,
            instances,
            state,
            series,
            uniform,
            range,
            staging,
            bind,
        }
    }

    /// Steps one uploaded batch through the rod's steps, a dispatch at a time; lane 0's series
    /// is read after every dispatch that recorded samples.
    fn step_batch(
        &self,
        bufs: &RunBuffers,
        cfg: &StepConfig,
        tables: &Tables<f32>,
        plan: &mut DispatchPlan,
        run: &mut GpuRun,
        progress: &dyn Fn(u32) -> Result<()>,
    ) -> Result<()> {
        let ctx = &self.ctx;
        let steps = tables.steps;
        let every = cfg.series_every;
        let stride = 4 * cfg.points + 1;
        let mut done = 0u32;
        while done < steps {
            let count = plan.chunk.min(steps - done);
            let range = DispatchRange {
                step_begin: done,
                step_count: count,
                series_base: done.checked_div(every).unwrap_or(0),
                one: 1.0,
            };
            ctx.queue
                .write_buffer(&bufs.range, 0, bytemuck::bytes_of(&range));
            let started = Instant::now();
            let mut enc = ctx.device.create_command_encoder(&Default::default());
            {
                let mut pass = enc.begin_compute_pass(&Default::default());
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &bufs.bind, &[]);
                pass.dispatch_workgroups(
                    cfg.active_lanes.div_ceil(self.tuning.workgroup_size),
                    1,
                    1,
                );
            }
            ctx.queue.submit([enc.finish()]);
            ctx.wait()?;
            run.dispatches += 1;
            plan.adapt(started.elapsed().as_secs_f64());
            if let Some(after) = (done + count).checked_div(every) {
                let samples = after - done / every;
                if samples > 0 {
                    let bytes = 4 * (samples * stride) as u64;
                    let data = ctx.read_back_via(&bufs.series, 0, bytes, &bufs.staging)?;
                    run.series.extend_from_slice(cast_slice::<u8, f32>(&data));
                }
            }
            done += count;
            progress(done)?;
        }
        Ok(())
    }

    /// The batch's accumulators, read back and finished into each active lane's observables.
    fn read_observables(
        &self,
        bufs: &RunBuffers,
        cfg: &StepConfig,
        tables: &Tables<f32>,
        out: &mut Vec<Observables>,
    ) -> Result<()> {
        let points = cfg.points as usize;
        let slots = observe::slots(points);
        let lanes = cfg.lanes as usize;
        let bytes = self.ctx.read_back_via(
            &bufs.state,
            row_bytes(cfg.acc, cfg.lanes),
            row_bytes(slots as u32, cfg.lanes),
            &bufs.staging,
        )?;
        let acc: &[f32] = cast_slice(&bytes);
        let observed = tables.steps.saturating_sub(tables.settle_steps);
        for l in 0..cfg.active_lanes as usize {
            let lane: Vec<f64> = (0..slots).map(|s| acc[s * lanes + l] as f64).collect();
            out.push(observe::finish(&lane, points, observed, tables.params.dt_s));
        }
        Ok(())
    }

    /// Zeroes the state and writes one batch's instances and initial state, the same vectors
    /// the CPU batch starts from.
    fn upload(
        &self,
        cfg: &StepConfig,
        state: &wgpu::Buffer,
        instances: &wgpu::Buffer,
        tables: &Tables<f32>,
        batch: &[InstanceParams],
        holes: &[HoleShape],
    ) -> Result<()> {
        let ctx = &self.ctx;
        let lanes = cfg.lanes;
        // The clear is submitted first: queued writes run before the next submission's commands.
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        enc.clear_buffer(state, 0, None);
        ctx.queue.submit([enc.finish()]);
        ctx.queue.write_buffer(instances, 0, cast_slice(batch));
        let init = InitialState::<f32>::in_holes(tables, batch, holes);
        let from = batch.len();
        let to = lanes as usize;
        for (row, v) in [
            (cfg.static_lateral, &init.static_lateral),
            (cfg.static_reaction, &init.static_reaction),
            (cfg.static_offset_x, &init.static_offset_x),
            (cfg.static_reaction_x, &init.static_reaction_x),
            (cfg.static_shape, &init.static_shape),
            (cfg.xi_prev, &init.xi_prev),
            (cfg.xi_next, &init.xi_next),
            (cfg.acc, &init.acc),
            (cfg.bit_damping, &init.bit_damping),
            (cfg.axial_last_inv, &init.axial_last_inv),
            (cfg.rock_surface, &init.rock_surface),
            (cfg.rock_turns, &init.rock_turns),
            (cfg.rock_bit, &init.rock_bit_turn),
            (cfg.rock_bit + 1, &init.rock_bit_angle),
            (cfg.rock_bit + 2, &init.rock_bit_level),
            (cfg.rock_bit + 3, &init.rock_pending),
        ]
        .into_iter()
        .chain((0..3).flat_map(|slot| {
            let rows = |sys: u32| {
                let c = cfg.systems[sys as usize];
                c.history + slot as u32 * c.n
            };
            [
                (rows(layout::SYS_TORSION), &init.torsion_history[slot]),
                (rows(layout::SYS_AXIAL), &init.axial_history[slot]),
            ]
        })) {
            if v.is_empty() {
                continue;
            }
            let data = restride(v, from, to);
            ctx.queue
                .write_buffer(state, row_bytes(row, lanes), cast_slice(&data));
        }
        Ok(())
    }
}
