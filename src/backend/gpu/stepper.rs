//! The GPU backend's host side: the step pipeline is built once; per rod the tables, drive
//! schedule and the lane-major state are uploaded once per batch and stay on the device while
//! dispatches of many steps each run; only the accumulators (and lane 0's time series, if asked
//! for) come back.

use std::time::Instant;

use bytemuck::cast_slice;

use crate::backend::gpu::context::GpuContext;
use crate::backend::gpu::layout::{self, DeviceLayout, DispatchRange, StepConfig};
use crate::backend::gpu::shaders::{self, WORKGROUP_SIZE};
use crate::error::{Error, Result};
use crate::model::instance::InstanceParams;
use crate::observe::{self, Observables, Sample};
use crate::setup::InitialState;
use crate::setup::Tables;

/// The state buffer's ceiling, below the adapter's own limits, so a batch never asks a small
/// GPU (or a shared one) for most of its memory.
const STATE_BUDGET_BYTES: u64 = 1 << 30;
/// Steps per dispatch are adapted so that each dispatch takes about this long: long enough
/// that the per-dispatch round trip is noise, short enough for a moving progress bar and well
/// under any driver watchdog (about 2 s on desktop drivers).
const DISPATCH_TARGET_S: f64 = 0.1;
const MAX_STEPS_PER_DISPATCH: u32 = 8192;

#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Lane 0 records a sample every this many steps (0: no time series).
    pub series_every: u32,
    /// At most this many lanes per batch (tests use it to force several batches).
    pub max_lanes: Option<u32>,
    /// A fixed number of steps per dispatch instead of the adaptive one (tests use it to show
    /// that the chunking does not change results).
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
    pub fn new(ctx: GpuContext) -> Result<Self> {
        let pipeline = ctx.pipeline("step", &shaders::step_source(), "run_steps")?;
        Ok(GpuStepper { ctx, pipeline })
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
        let groups =
            (lanes / WORKGROUP_SIZE as u64).min(l.max_compute_workgroups_per_dimension as u64);
        (groups * WORKGROUP_SIZE as u64).min(u32::MAX as u64) as u32
    }

    /// Runs every instance of `params` (one rod, `tables`) for the rod's full step count.
    /// `progress` gets the number of instance-equivalents finished (fractional batches count).
    pub fn run(
        &self,
        tables: &Tables<f32>,
        params: &[InstanceParams],
        opts: &RunOptions,
        progress: &dyn Fn(u64),
    ) -> Result<GpuRun> {
        let ctx = &self.ctx;
        let layout = DeviceLayout::new(tables);
        let steps = tables.steps;
        let total = params.len() as u32;
        let capacity = self.capacity(layout.rows);
        if capacity == 0 {
            return Err(Error::Gpu(format!(
                "one instance needs {} bytes of state, more than this adapter's storage limit",
                row_bytes(layout.rows, 1)
            )));
        }
        let wanted = total.div_ceil(WORKGROUP_SIZE) * WORKGROUP_SIZE;
        let lanes = capacity
            .min(wanted.max(WORKGROUP_SIZE))
            .min(opts.max_lanes.map_or(u32::MAX, |m| m.max(1)));
        let drive: Vec<[f32; 4]> = (0..=steps)
            .map(|s| {
                let d = tables.drive(s);
                [d.s as f32, d.s_dot as f32, d.s_ddot as f32, d.phase as f32]
            })
            .collect();
        let drive_bytes = std::mem::size_of_val(drive.as_slice()) as u64;
        if drive_bytes > ctx.limits.max_storage_buffer_binding_size {
            return Err(Error::invalid(
                "duration_s",
                tables.params.duration_s,
                &format!("{steps} steps exceed this adapter's storage limit for the drive table"),
            ));
        }
        let dev = &ctx.device;
        let none = wgpu::BufferUsages::empty();
        let copy_dst = wgpu::BufferUsages::COPY_DST;
        let table_buf = ctx.storage_with("tables", cast_slice(&layout.tables), none);
        let drive_buf = ctx.storage_with("drive", cast_slice(&drive), none);
        let instance_buf = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("instances"),
            size: (lanes as usize * std::mem::size_of::<InstanceParams>()) as u64,
            usage: wgpu::BufferUsages::STORAGE | copy_dst,
            mapped_at_creation: false,
        });
        let state_buf = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("state"),
            size: row_bytes(layout.rows, lanes),
            usage: wgpu::BufferUsages::STORAGE | copy_dst | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let points = tables.measure.len() as u32;
        let stride = 4 * points + 1;
        let every = opts.series_every;
        let max_samples = MAX_STEPS_PER_DISPATCH
            .checked_div(every)
            .map_or(0, |k| k + 1);
        let series_buf = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("series"),
            size: 4 * (max_samples * stride).max(1) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let uniform_buf = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("config"),
            size: std::mem::size_of::<StepConfig>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | copy_dst,
            mapped_at_creation: false,
        });
        let range_buf = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("range"),
            size: std::mem::size_of::<DispatchRange>() as u64,
            usage: wgpu::BufferUsages::STORAGE | copy_dst,
            mapped_at_creation: false,
        });
        let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("step"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &[
                (0, &uniform_buf),
                (1, &table_buf),
                (2, &drive_buf),
                (3, &instance_buf),
                (4, &state_buf),
                (5, &series_buf),
                (6, &range_buf),
            ]
            .map(|(binding, buf)| wgpu::BindGroupEntry {
                binding,
                resource: buf.as_entire_binding(),
            }),
        });
        let mut cfg = layout.config;
        cfg.lanes = lanes;
        cfg.series_every = every;
        let slots = observe::slots(points as usize);
        let mut observables = Vec::with_capacity(params.len());
        let mut series = Vec::new();
        // On llvmpipe a dispatch must stay under its loop limiter (see `loop_headers_per_step`).
        let max_chunk = if ctx.adapter.software {
            let per_step = layout::loop_headers_per_step(&cfg);
            ((layout::SOFTWARE_LOOP_BUDGET / per_step) as u32).clamp(1, MAX_STEPS_PER_DISPATCH)
        } else {
            MAX_STEPS_PER_DISPATCH
        };
        let mut chunk = opts.steps_per_dispatch.unwrap_or(1).clamp(1, max_chunk);
        let mut dispatches = 0;
        let mut batches = 0;
        for (b, batch) in params.chunks(lanes as usize).enumerate() {
            batches += 1;
            let active = batch.len() as u32;
            cfg.active_lanes = active;
            ctx.queue
                .write_buffer(&uniform_buf, 0, bytemuck::bytes_of(&cfg));
            self.upload(&cfg, &state_buf, &instance_buf, tables, batch)?;
            let mut done = 0u32;
            while done < steps {
                let count = chunk.min(steps - done);
                let range = DispatchRange {
                    step_begin: done,
                    step_count: count,
                    series_base: done.checked_div(every).unwrap_or(0),
                    pad0: 0,
                };
                ctx.queue
                    .write_buffer(&range_buf, 0, bytemuck::bytes_of(&range));
                let started = Instant::now();
                let mut enc = dev.create_command_encoder(&Default::default());
                {
                    let mut pass = enc.begin_compute_pass(&Default::default());
                    pass.set_pipeline(&self.pipeline);
                    pass.set_bind_group(0, &bind, &[]);
                    pass.dispatch_workgroups(active.div_ceil(WORKGROUP_SIZE), 1, 1);
                }
                ctx.queue.submit([enc.finish()]);
                ctx.wait()?;
                dispatches += 1;
                let elapsed = started.elapsed().as_secs_f64();
                if let Some(after) = (done + count).checked_div(every) {
                    let samples = after - done / every;
                    if samples > 0 {
                        let bytes = ctx.read_back(&series_buf, 0, 4 * (samples * stride) as u64)?;
                        series.extend_from_slice(cast_slice::<u8, f32>(&bytes));
                    }
                }
                done += count;
                // A fixed chunk stays fixed; otherwise aim each dispatch at the target time.
                if opts.steps_per_dispatch.is_none() {
                    if elapsed < 0.5 * DISPATCH_TARGET_S {
                        chunk = (chunk * 2).min(max_chunk);
                    } else if elapsed > 2.0 * DISPATCH_TARGET_S {
                        chunk = (chunk / 2).max(1);
                    }
                }
                let finished =
                    b as u64 * lanes as u64 + active as u64 * done as u64 / steps.max(1) as u64;
                progress(finished);
            }
            let bytes = ctx.read_back(
                &state_buf,
                row_bytes(cfg.acc, lanes),
                row_bytes(slots as u32, lanes),
            )?;
            let acc: &[f32] = cast_slice(&bytes);
            let observed = steps.saturating_sub(tables.settle_steps);
            for l in 0..active as usize {
                let lane: Vec<f64> = (0..slots)
                    .map(|s| acc[s * lanes as usize + l] as f64)
                    .collect();
                observables.push(observe::finish(
                    &lane,
                    points as usize,
                    observed,
                    tables.params.dt_s,
                ));
            }
        }
        Ok(GpuRun {
            observables,
            series,
            batches,
            lanes_per_batch: lanes,
            dispatches,
        })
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
    ) -> Result<()> {
        let ctx = &self.ctx;
        let lanes = cfg.lanes;
        // The clear is submitted first: queued writes run before the next submission's commands.
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        enc.clear_buffer(state, 0, None);
        ctx.queue.submit([enc.finish()]);
        ctx.queue.write_buffer(instances, 0, cast_slice(batch));
        let init = InitialState::<f32>::new(tables, batch);
        let from = batch.len();
        let to = lanes as usize;
        for (row, v) in [
            (cfg.static_lateral, &init.static_lateral),
            (cfg.static_reaction, &init.static_reaction),
            (cfg.xi_prev, &init.xi_prev),
            (cfg.xi_next, &init.xi_next),
            (cfg.acc, &init.acc),
            (cfg.bit_damping, &init.bit_damping),
            (cfg.axial_last_inv, &init.axial_last_inv),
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
