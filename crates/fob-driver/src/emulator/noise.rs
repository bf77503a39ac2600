//! Measurement noise after the manual's specification (MAN p.153), drawn from a seeded
//! generator so every run with the same seed gives the same bytes.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng;

/// Measurement noise after the manual's specification (MAN p.153): static accuracy
/// 0.07 in RMS position and 0.5° RMS orientation (a fixed error per sensor), resolution
/// 0.03 in and 0.1° at 12 in (white noise per measurement) growing with range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseModel {
    /// RMS of the fixed position error per sensor, mm (over the three axes).
    pub accuracy_mm: f64,
    /// RMS of the fixed orientation error per sensor, radians.
    pub accuracy_rad: f64,
    /// RMS of the per-measurement position noise at the reference range, mm.
    pub resolution_mm: f64,
    /// RMS of the per-measurement orientation noise at the reference range, radians.
    pub resolution_rad: f64,
    /// Range at which the resolution figures hold, mm (12 in).
    pub reference_range_mm: f64,
    /// Noise ∝ (range / reference)^exponent. The manual gives figures at 12 in only; 2 is
    /// an assumption (`fob-protocol.md` is silent).
    pub range_exponent: f64,
}

impl NoiseModel {
    /// The manual's figures.
    pub fn manual() -> NoiseModel {
        NoiseModel {
            accuracy_mm: 0.07 * 25.4,
            accuracy_rad: 0.5f64.to_radians(),
            resolution_mm: 0.03 * 25.4,
            resolution_rad: 0.1f64.to_radians(),
            reference_range_mm: 12.0 * 25.4,
            range_exponent: 2.0,
        }
    }

    /// No noise at all.
    pub fn none() -> NoiseModel {
        NoiseModel {
            accuracy_mm: 0.0,
            accuracy_rad: 0.0,
            resolution_mm: 0.0,
            resolution_rad: 0.0,
            reference_range_mm: 12.0 * 25.4,
            range_exponent: 0.0,
        }
    }
}

/// The emulator's seeded generator: xoshiro256++ (Blackman & Vigna 2018) seeded from the
/// configuration's `u64`, with standard normal draws from `rand_distr`.
#[derive(Debug, Clone)]
pub(super) struct Rng(Xoshiro256PlusPlus);

impl Rng {
    pub(super) fn seeded(seed: u64) -> Rng {
        Rng(Xoshiro256PlusPlus::seed_from_u64(seed))
    }

    /// Isotropic 3-vector whose RMS length is `rms` (each axis N(0, rms²/3)).
    pub(super) fn vector(&mut self, rms: f64) -> Vector3<f64> {
        let s = rms / 3f64.sqrt();
        Vector3::from_fn(|_, _| {
            let z: f64 = StandardNormal.sample(&mut self.0);
            s * z
        })
    }
}

/// The fixed error of one sensor (static accuracy), drawn once at power-up.
#[derive(Debug, Clone, Copy)]
pub(super) struct SensorBias {
    position: Vector3<f64>,
    rotation: UnitQuaternion<f64>,
}

impl NoiseModel {
    /// Draw a sensor's fixed error: rotation vector, then position offset.
    pub(super) fn draw_bias(&self, rng: &mut Rng) -> SensorBias {
        let rotation = UnitQuaternion::from_scaled_axis(rng.vector(self.accuracy_rad));
        SensorBias {
            position: rng.vector(self.accuracy_mm),
            rotation,
        }
    }

    /// The true pose as the sensor measures it: its fixed error plus white noise whose RMS
    /// is the resolution times (range / reference range)^exponent.
    pub(super) fn measure(
        &self,
        truth: &Isometry3<f64>,
        bias: &SensorBias,
        rng: &mut Rng,
    ) -> Isometry3<f64> {
        let range = truth.translation.vector.norm().max(1.0);
        let grow = (range / self.reference_range_mm).powf(self.range_exponent);
        let dp = rng.vector(self.resolution_mm * grow);
        let dr = rng.vector(self.resolution_rad * grow);
        Isometry3::from_parts(
            Translation3::from(truth.translation.vector + bias.position + dp),
            UnitQuaternion::from_scaled_axis(dr) * bias.rotation * truth.rotation,
        )
    }
}
