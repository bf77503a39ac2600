//! What the benches share: a fixed-seed generator, so the inputs are the same on every run.

use nalgebra::Vector3;

/// SplitMix64 (Steele, Lea & Flood 2014): small, fast, and good enough for benchmark inputs.
pub struct SplitMix(pub u64);

impl SplitMix {
    /// A uniform draw from `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A vector with each coordinate uniform in `[-s, s)`.
    #[allow(dead_code)] // not every bench draws vectors
    pub fn vector(&mut self, s: f64) -> Vector3<f64> {
        Vector3::new(
            self.uniform(-s, s),
            self.uniform(-s, s),
            self.uniform(-s, s),
        )
    }
}
