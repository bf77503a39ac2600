//! What the benches share: a fixed-seed generator, so the inputs are the same on every run,
//! and the root tests' marker cluster.

#[allow(dead_code)] // not every bench fits markers
#[path = "../../tests/support/cluster.rs"]
pub mod cluster;

use nalgebra::Vector3;
use rand_distr::{Distribution, Uniform};
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng;

/// A seeded xoshiro256++ generator (`rand_xoshiro`).
pub struct Rng(Xoshiro256PlusPlus);

impl Rng {
    /// The generator for `seed`.
    pub fn new(seed: u64) -> Self {
        Self(Xoshiro256PlusPlus::seed_from_u64(seed))
    }

    /// A uniform draw from `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        Uniform::new(lo, hi)
            .expect("benchmark ranges are finite with lo < hi")
            .sample(&mut self.0)
    }

    /// Three draws, the `k`-th uniform in `[-half_widths[k], half_widths[k])`.
    pub fn triple(&mut self, half_widths: [f64; 3]) -> [f64; 3] {
        half_widths.map(|w| self.uniform(-w, w))
    }

    /// A vector with each coordinate uniform in `[-s, s)`.
    #[allow(dead_code)] // not every bench draws vectors
    pub fn vector(&mut self, s: f64) -> Vector3<f64> {
        Vector3::from(self.triple([s; 3]))
    }
}
