//! The one seeded random stream every sampler and generator draws from.
//!
//! SplitMix64 (Steele, Lea & Flood 2014, "Fast splittable pseudorandom
//! number generators"; constants of Vigna's `splitmix64.c`): a 64-bit state
//! advanced by a fixed odd increment and mixed by two multiply-xorshift
//! rounds (the finalizer). A keyed stream (one per work item) starts from
//! the finalizer applied to the seed and the key in turn, so two streams
//! are shifted copies of each other only if their starting states differ
//! by a small multiple of the increment: about 2^-52 per pair within a lag
//! of a thousand, where a plain `seed ^ key * increment` start makes most
//! streams of a small seed copies of their neighbours (issue 27). Normals come from Box–Muller, with `libm`'s logarithm and cosine
//! so that a seed draws the same numbers, and a generator writes the same
//! bytes, on every platform.

/// The increment of the state: 2^64 over the golden ratio, odd.
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's finalizer (Stafford's "Mix13"): a bijection of 64-bit words
/// in which every input bit flips each output bit with probability near 1/2.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A SplitMix64 stream; the tuple field is its state (the seed, at first).
#[derive(Debug, Clone)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The stream keyed by (`seed`, `key`): one per work item (a bootstrap
    /// replicate, a Monte Carlo replicate), so what an item draws depends
    /// on its key alone, not on which thread runs it or in what order.
    /// The start is mix(mix(seed + g) ^ key), g the increment: for one
    /// seed, distinct keys give distinct starts (mix is a bijection), and
    /// nearby seeds or keys give unrelated ones. Seed and key play
    /// different parts, so (a, b) and (b, a) are different streams.
    pub fn keyed(seed: u64, key: u64) -> SplitMix64 {
        SplitMix64(mix(mix(seed.wrapping_add(GAMMA)) ^ key))
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(GAMMA);
        mix(self.0)
    }

    /// Uniform in [0, 1), from the top 53 bits of one draw.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Uniform in 0..n (n > 0), by the multiply-shift map of one draw; its
    /// bias, below n / 2^64, is nothing for the sizes used here.
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next_u64() as u128 * n as u128) >> 64) as usize
    }

    /// Standard normal by Box–Muller: two uniforms per draw, u1 taken in
    /// (0, 1] so that its logarithm is finite, the cosine branch kept.
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(std::f64::consts::TAU * u2)
    }
}
