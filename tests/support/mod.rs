//! What the root package's tests and the accuracy study share: a small deterministic
//! generator (SplitMix64, Steele, Lea & Flood 2014) with Box–Muller normals, so they draw
//! noise, clusters and motions from a seed.

// each test binary compiles this module and uses a part of it
#![allow(dead_code)]

use nalgebra::{Quaternion, Rotation3, UnitQuaternion, Vector3};

/// SplitMix64 state.
pub struct Rng(pub u64);

impl Rng {
    /// A uniform draw from `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A standard normal draw (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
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
