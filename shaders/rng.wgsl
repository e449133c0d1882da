// Philox4x32-10, the twin of src/rng.rs: the same bits for the same (seed, instance, stream,
// counter). WGSL has no 64-bit integers, so the 32×32→64 multiply is split into 16-bit halves.

const PHILOX_M0: u32 = 0xD2511F53u;
const PHILOX_M1: u32 = 0xCD9E8D57u;
const PHILOX_W0: u32 = 0x9E3779B9u;
const PHILOX_W1: u32 = 0xBB67AE85u;

// (high word, low word) of a·b.
fn mulhilo(a: u32, b: u32) -> vec2<u32> {
    let a_lo = a & 0xFFFFu;
    let a_hi = a >> 16u;
    let b_lo = b & 0xFFFFu;
    let b_hi = b >> 16u;
    let ll = a_lo * b_lo;
    let lh = a_lo * b_hi;
    let hl = a_hi * b_lo;
    let hh = a_hi * b_hi;
    let mid = (ll >> 16u) + (lh & 0xFFFFu) + (hl & 0xFFFFu);
    let hi = hh + (lh >> 16u) + (hl >> 16u) + (mid >> 16u);
    return vec2<u32>(hi, a * b);
}

fn philox4x32_10(counter: vec4<u32>, key: vec2<u32>) -> vec4<u32> {
    var c = counter;
    var k = key;
    for (var pass_index = 0u; pass_index < 10u; pass_index++) {
        if pass_index > 0u {
            k = k + vec2<u32>(PHILOX_W0, PHILOX_W1);
        }
        let p0 = mulhilo(PHILOX_M0, c.x);
        let p1 = mulhilo(PHILOX_M1, c.z);
        c = vec4<u32>(p1.x ^ c.y ^ k.x, p1.y, p0.x ^ c.w ^ k.y, p0.y);
    }
    return c;
}

// Four words for (seed, instance, stream, counter), as rng::block.
fn rng_block(seed_lo: u32, seed_hi: u32, instance: u32, stream: u32, counter: u32) -> vec4<u32> {
    return philox4x32_10(vec4<u32>(instance, stream, counter, 0u), vec2<u32>(seed_lo, seed_hi));
}

// Uniform in (0, 1] from the top 24 bits (exact in f32).
fn unit_open0(word: u32) -> f32 {
    return f32((word >> 8u) + 1u) * (1.0 / 16777216.0);
}

// Uniform in [0, 1) from the top 24 bits (exact in f32).
fn unit(word: u32) -> f32 {
    return f32(word >> 8u) * (1.0 / 16777216.0);
}

// Box–Muller, as rng::normal_f32.
fn normal_f32(w0: u32, w1: u32) -> f32 {
    let r = sqrt(-2.0 * log(unit_open0(w0)));
    return r * cos(6.2831855 * unit(w1));
}
