// Evaluates the generator for a list of (counter, key) cases, so a test can compare its bits with
// src/rng.rs. Case i: cases[2i] is the counter, cases[2i+1].xy the key.

@group(0) @binding(0) var<storage, read> cases: array<vec4<u32>>;
@group(0) @binding(1) var<storage, read_write> blocks: array<vec4<u32>>;
@group(0) @binding(2) var<storage, read_write> normals: array<f32>;

@compute @workgroup_size(WORKGROUP_SIZE)
fn rng_check(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= arrayLength(&blocks) {
        return;
    }
    let w = philox4x32_10(cases[2u * i], cases[2u * i + 1u].xy);
    blocks[i] = w;
    normals[i] = normal_f32(w.x, w.y);
}
