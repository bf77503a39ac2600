//! A marker cluster tracked over a trial, carrying an anatomical frame calibrated once in a
//! static trial: the CAST technical → anatomical calibration (Cappozzo et al. 1995), which is
//! also the paper's sensor-to-segment step (B.2–B.5) with a cluster in place of the sensor.
//!
//! Each sample's cluster pose `(Rₙ, tₙ)` maps static-trial coordinates to the sample's
//! (`rₙ ≈ Rₙ r₀ + tₙ`, the [`Estimator`]'s fit); the anatomical frame `(A, a)` given in
//! static-trial lab coordinates then rides on the cluster: `(Rₙ A, Rₙ a + tₙ)`. Without an
//! anatomical frame the tracked frame has the lab's axes and the static cluster's centroid as
//! origin in the static trial.
//!
//! # Examples
//! ```
//! use dualeuler::{estimator::Estimator, track::track};
//! use nalgebra::{Rotation3, Vector3};
//! let cluster = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(40.0, 0.0, 0.0), Vector3::new(0.0, 30.0, 5.0)];
//! let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.5);
//! let moved: Vec<_> = cluster.iter().map(|p| turn * p + Vector3::new(1.0, 2.0, 3.0)).collect();
//! let t = track(&cluster, &moved, None, &Estimator::default())?;
//! assert!(t.frames.valid[0] && t.rms[0] < 1e-9);
//! assert!((t.frames.rotation[0] - turn.matrix()).norm() < 1e-9);
//! # Ok::<(), dualeuler::track::TrackError>(())
//! ```

use nalgebra::{Matrix3, Vector3};

use crate::estimator::{Estimator, FramesError};
use crate::frames::Frames;

/// A tracked segment: its frames and the fit's RMS residual per sample (mm; NaN without a fit).
#[derive(Clone, Debug, PartialEq)]
pub struct Tracked {
    /// The anatomical (or technical) frames; invalid where the cluster could not be fitted.
    pub frames: Frames,
    /// RMS of the cluster fit per sample, mm.
    pub rms: Vec<f64>,
}

/// Why a cluster could not be tracked.
#[derive(Clone, Copy, PartialEq, Debug, thiserror::Error)]
pub enum TrackError {
    /// The static cluster (too few or collinear markers) or the trial's shape.
    #[error("cluster fit: {0}")]
    Fit(#[from] FramesError),
    /// The anatomical frame has a non-finite entry.
    #[error("the anatomical frame has a non-finite entry")]
    Anatomical,
}

/// Fits `static_cluster` (`M` markers of the static trial) to every sample of `markers`
/// (sample-major, `M` a sample, NaN for missing markers) and carries `anatomical` (a rotation
/// and origin in the static trial's lab coordinates) along (module docs).
///
/// # Errors
/// [`TrackError::Fit`] for a static cluster the estimator rejects or markers that are not
/// whole samples; [`TrackError::Anatomical`] for a non-finite anatomical frame.
pub fn track(
    static_cluster: &[Vector3<f64>],
    markers: &[Vector3<f64>],
    anatomical: Option<(Matrix3<f64>, Vector3<f64>)>,
    estimator: &Estimator,
) -> Result<Tracked, TrackError> {
    let (axes, origin) = match anatomical {
        Some((r, o)) if r.iter().chain(o.iter()).all(|v| v.is_finite()) => (r, o),
        Some(_) => return Err(TrackError::Anatomical),
        None => {
            let n = static_cluster.len().max(1) as f64;
            (
                Matrix3::identity(),
                static_cluster.iter().sum::<Vector3<f64>>() / n,
            )
        }
    };
    let samples = markers.len() / static_cluster.len().max(1);
    let mut frames = Frames {
        rotation: Vec::with_capacity(samples),
        origin: Vec::with_capacity(samples),
        valid: Vec::with_capacity(samples),
        nearly_parallel: vec![false; samples],
    };
    let mut rms = Vec::with_capacity(samples);
    estimator
        .fit_frames(static_cluster, markers, |_, fit| {
            let valid = fit.status.is_valid();
            let (r, t) = if valid {
                (fit.rotation, fit.translation)
            } else {
                (Matrix3::repeat(f64::NAN), Vector3::repeat(f64::NAN))
            };
            frames.rotation.push(r * axes);
            frames.origin.push(r * origin + t);
            frames.valid.push(valid);
            rms.push(fit.rms);
        })
        .map_err(FramesError::from)?;
    Ok(Tracked { frames, rms })
}
