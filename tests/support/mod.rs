//! What the root package's tests and the accuracy study share: a seeded generator
//! (xoshiro256++ from `rand_xoshiro`, normals from `rand_distr`), so they draw noise,
//! clusters and motions from a seed, and the docs' marker cluster (`cluster.rs`, which the
//! benches share too).

// each test binary compiles this module and uses a part of it
#![allow(dead_code)]

pub mod cluster;
pub mod files;

use nalgebra::{Quaternion, Rotation3, UnitQuaternion, Vector3};
use rand_distr::{Distribution, StandardNormal, StandardUniform};
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng;

/// A seeded xoshiro256++ generator (Blackman & Vigna 2018) with `rand_distr` draws.
pub struct Rng(Xoshiro256PlusPlus);

impl Rng {
    /// The generator for `seed` (the same draws on every run).
    pub fn new(seed: u64) -> Self {
        Self(Xoshiro256PlusPlus::seed_from_u64(seed))
    }

    /// A uniform draw from `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        StandardUniform.sample(&mut self.0)
    }

    /// A standard normal draw.
    pub fn normal(&mut self) -> f64 {
        StandardNormal.sample(&mut self.0)
    }

    /// `n` standard normal draws.
    pub fn normals(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.normal()).collect()
    }

    /// A vector of independent normal coordinates with standard deviation `s`.
    pub fn vector(&mut self, s: f64) -> Vector3<f64> {
        Vector3::new(self.normal(), self.normal(), self.normal()) * s
    }

    /// A uniformly distributed rotation (a normalised Gaussian quaternion).
    pub fn rotation(&mut self) -> Rotation3<f64> {
        let q = Quaternion::new(self.normal(), self.normal(), self.normal(), self.normal());
        UnitQuaternion::from_quaternion(q).to_rotation_matrix()
    }
}
