//! Philox4x32-10 (Salmon et al., SC'11), the counter-based generator both backends use.
//!
//! Every random number is a pure function of (seed, instance, stream, counter), so results do
//! not depend on batch size, thread count, sharding or backend. `shaders/rng.wgsl` is the same
//! algorithm with the 32×32→64 multiply split into 16-bit halves; a test compares their bits.

const M0: u32 = 0xD251_1F53;
const M1: u32 = 0xCD9E_8D57;
const W0: u32 = 0x9E37_79B9;
const W1: u32 = 0xBB67_AE85;

#[inline(always)]
fn mulhilo(a: u32, b: u32) -> (u32, u32) {
    let p = a as u64 * b as u64;
    ((p >> 32) as u32, p as u32)
}

/// The raw block function: 10 rounds over a 128-bit counter with a 64-bit key.
pub fn philox4x32_10(counter: [u32; 4], key: [u32; 2]) -> [u32; 4] {
    let mut c = counter;
    let mut k = key;
    for round in 0..10 {
        if round > 0 {
            k[0] = k[0].wrapping_add(W0);
            k[1] = k[1].wrapping_add(W1);
        }
        let (hi0, lo0) = mulhilo(M0, c[0]);
        let (hi1, lo1) = mulhilo(M1, c[2]);
        c = [hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0];
    }
    c
}

/// Named streams: each kind of random draw has its own, so adding one never shifts another.
pub mod stream {
    /// Pick-load perturbation of pick j uses stream PICK_BASE + j.
    pub const PICK_BASE: u32 = 0x100;
    /// Sampling of a sweep parameter k uses stream SAMPLE_BASE + k.
    pub const SAMPLE_BASE: u32 = 0x1000;
    /// Latin-hypercube permutations of dimension k use stream LHS_BASE + k.
    pub const LHS_BASE: u32 = 0x2000;
    /// Bootstrap resamples of the sensitivity indices (instance slot: the resample).
    pub const BOOTSTRAP: u32 = 0x3000;
    /// The drill-ahead model's seam thickness (counter 0) and hardness field (counter: station).
    pub const DRILL_SEAM: u32 = 0x4000;
    pub const DRILL_HARDNESS: u32 = 0x4001;
}

/// Four words for (seed, instance, stream, counter).
#[inline]
pub fn block(seed: u64, instance: u32, stream: u32, counter: u32) -> [u32; 4] {
    philox4x32_10(
        [instance, stream, counter, 0],
        [seed as u32, (seed >> 32) as u32],
    )
}

/// A uniform in (0, 1] from the top 24 bits of a word (exact in f32).
#[inline]
pub fn unit_open0(word: u32) -> f32 {
    ((word >> 8) + 1) as f32 * (1.0 / 16_777_216.0)
}

/// A uniform in [0, 1) from the top 24 bits of a word (exact in f32).
#[inline]
pub fn unit(word: u32) -> f32 {
    (word >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// A standard normal from two words (Box–Muller, f32 as on the device).
#[inline]
pub fn normal_f32(w0: u32, w1: u32) -> f32 {
    let r = (-2.0 * unit_open0(w0).ln()).sqrt();
    r * (std::f32::consts::TAU * unit(w1)).cos()
}

/// Uniform in [0, 1) at 53 bits, for host-side sampling in f64.
#[inline]
pub fn unit_f64(w: [u32; 4]) -> f64 {
    let bits = ((w[0] as u64) << 21) ^ (w[1] as u64 >> 11);
    (bits & ((1u64 << 53) - 1)) as f64 * (1.0 / (1u64 << 53) as f64)
}
