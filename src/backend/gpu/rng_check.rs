//! Runs shaders/rng_check.wgsl: the device's Philox blocks and normals for given inputs, which
//! the tests compare with src/rng.rs.

use bytemuck::cast_slice;

use crate::backend::gpu::context::GpuContext;
use crate::backend::gpu::shaders::{self, WORKGROUP_SIZE};
use crate::error::Result;

/// (seed, instance, stream, counter) → (the four words, the normal of the first two).
pub fn device_blocks(
    ctx: &GpuContext,
    cases: &[(u64, u32, u32, u32)],
) -> Result<Vec<([u32; 4], f32)>> {
    let pipeline = ctx.pipeline("rng_check", &shaders::rng_check_source(), "rng_check")?;
    let input: Vec<[u32; 4]> = cases
        .iter()
        .flat_map(|&(seed, instance, stream, counter)| {
            [
                [instance, stream, counter, 0],
                [seed as u32, (seed >> 32) as u32, 0, 0],
            ]
        })
        .collect();
    let n = cases.len() as u64;
    let src = wgpu::BufferUsages::COPY_SRC;
    let input_buf = ctx.storage_with("cases", cast_slice(&input), wgpu::BufferUsages::empty());
    let blocks = ctx.storage_with("blocks", &vec![0u8; (16 * n) as usize], src);
    let normals = ctx.storage_with("normals", &vec![0u8; (4 * n) as usize], src);
    let bind = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("rng_check"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[(0, &input_buf), (1, &blocks), (2, &normals)].map(|(binding, b)| {
            wgpu::BindGroupEntry {
                binding,
                resource: b.as_entire_binding(),
            }
        }),
    });
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups((n as u32).div_ceil(WORKGROUP_SIZE), 1, 1);
    }
    ctx.queue.submit([enc.finish()]);
    let words = ctx.read_back(&blocks, 0, 16 * n)?;
    let values = ctx.read_back(&normals, 0, 4 * n)?;
    let words: &[[u32; 4]] = cast_slice(&words);
    let values: &[f32] = cast_slice(&values);
    Ok(words.iter().copied().zip(values.iter().copied()).collect())
}
