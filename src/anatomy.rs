//! Anatomical frames and sensor-to-segment transforms (paper Section 3.3 and Appendix B.2–B.5,
//! `conventions.md` §8).
//!
//! # The shank frame
//!
//! From four digitised landmarks, the distal apices of the medial and lateral malleoli (MM,
//! LM), the apex of the head of the fibula (HF) and the prominence of the tibial tuberosity
//! (TT), all in one frame (usually the transmitter's), Section 3.3 defines:
//!
//! * origin `O` at the midpoint of MM and LM;
//! * `Y` normal to the quasi-frontal plane through MM, LM and HF;
//! * `Z` normal to the quasi-sagittal plane that contains the `Y` axis (through `O`) and TT;
//! * `X = Y × Z`, along the long axis of the shank.
//!
//! The paper leaves the directions of the normals open. This module fixes them so that, for
//! both legs, **positive** rotations of the foot relative to the shank in the paper's z, y′, x″
//! sequence (`"ZYX"`, `conventions.md` §4) mean the same clinical motion. A right-handed frame
//! cannot be mirrored, so the left-leg frame is the mirror image of the right-leg frame with all
//! three axes reversed: a pseudo-vector (rotation) keeps its clinical meaning under that map, a
//! vector (translation) changes sign. With anatomical directions for a subject standing in the
//! neutral pose:
//!
//! | axis | right leg | left leg | formula |
//! |------|-----------|----------|---------|
//! | `Y` | anterior | posterior | `(HF − O) × (LM − MM)`, normalised |
//! | `Z` | lateral (to the subject's right) | medial (to the subject's right) | right: `Y × (TT − O)`; left: `(TT − O) × Y` |
//! | `X` | distal | proximal | `Y × Z` |
//!
//! `Z` points to the subject's right for either leg, so the frames of the two legs differ by a
//! half turn about the medio-lateral axis. Clinical meaning of positive values, foot relative
//! to shank (exact for single-axis motions from neutral, and the usual reading of the
//! sequence):
//!
//! | screw | rotation (both legs) | translation, right leg | translation, left leg |
//! |-------|----------------------|------------------------|-----------------------|
//! | about / along `z` | dorsiflexion (plantarflexion < 0) | lateral shift | medial shift |
//! | about / along `y′` | inversion (eversion < 0) | anterior drawer | posterior drawer |
//! | about / along `x″` | external rotation (internal < 0) | distraction | compression |
//!
//! So for mirror-symmetric motions of two feet the three dual-angle rotations are equal and the
//! three translations are negatives of each other; negate the left leg's translations to read
//! them with the right leg's names.
//!
//! The sign of `((HF − O) × (LM − MM)) · (TT − O)` tells the legs apart (the tuberosity is
//! anterior to the plane of the malleoli and the fibular head): positive for a right leg,
//! negative for a left one. [`shank_frame`] checks it against the [`Side`] given, which catches
//! swapped malleoli and wrong side labels.
//!
//! # Sensor-to-segment transforms
//!
//! At the neutral pose the foot frame coincides with the shank frame (Section 3.3), the
//! landmarks and the foot markers are digitised in transmitter coordinates, and the poses of the
//! shank and foot sensors are recorded. Then (poses as [`Isometry3`], `x_T = R x + d`):
//!
//! * (B.2) foot markers in the foot frame: `ᶠr = N⁻¹ ᵀr`, `N` the anatomical frame at neutral;
//! * (B.3) the anatomical frame rides on its sensor: `A_i = S_i S_N⁻¹ N`, with `S_i` the
//!   sensor's pose at frame `i` and `S_N` at neutral ([`SensorToSegment`]);
//! * (B.4) foot relative to shank: `ˢF_i = A_shank,i⁻¹ A_foot,i`, i.e. `ˢR_F = R_S⁻¹ R_F` and
//!   `ˢd_F = R_S⁻¹ (d_F − d_S)`;
//! * (B.5) foot markers in the shank frame: `ˢr_i = ˢF_i ᶠr` ([`FootMarkers`]).
//!
//! The paper prints (B.4) as `[ˢR_F] = [ᵀR_F][ᵀR_S]⁻¹`, which is the relative rotation in
//! transmitter axes, not in shank axes; it agrees with `R_S⁻¹ R_F` only when the two commute.
//! Its translation line is the shank-axes form, and so is the code here.
//!
//! # Examples
//!
//! ```
//! use dualeuler::anatomy::{shank_frame, ShankLandmarks, Side};
//! use nalgebra::{Point3, Vector3};
//!
//! // a right shank in a lab frame with x anterior, y up, z to the subject's right (mm)
//! let lm = ShankLandmarks {
//!     mm: Point3::new(10.0, 0.0, -35.0),
//!     lm: Point3::new(-5.0, -10.0, 35.0),
//!     hf: Point3::new(-10.0, 380.0, 30.0),
//!     tt: Point3::new(35.0, 370.0, 0.0),
//! };
//! let frame = shank_frame(&lm, Side::Right)?;
//! let r = frame.rotation.to_rotation_matrix();
//! // the axes are the columns of R
//! assert!((r * Vector3::y()).x > 0.9); // Y anterior
//! assert!((r * Vector3::z()).z > 0.9); // Z lateral = to the right
//! assert!((r * Vector3::x()).y < -0.9); // X distal
//! # Ok::<(), dualeuler::anatomy::AnatomyError>(())
//! ```

use std::fmt;

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion};

/// Landmarks closer than this (mm) are coincident.
pub const COINCIDENCE_TOLERANCE_MM: f64 = 1e-6;

/// Smallest sine of the angle between two constructing directions that is accepted
/// (malleolar line and fibular head; frontal normal and tuberosity).
pub const COLLINEARITY_TOLERANCE: f64 = 1e-6;

/// Which leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Right leg.
    Right,
    /// Left leg.
    Left,
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Right => "right",
            Self::Left => "left",
        })
    }
}

/// One of the four shank landmarks of Section 3.2.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Landmark {
    /// Distal apex of the medial malleolus (MM).
    MedialMalleolus,
    /// Distal apex of the lateral malleolus (LM).
    LateralMalleolus,
    /// Apex of the head of the fibula (HF).
    HeadOfFibula,
    /// Prominence of the tibial tuberosity (TT).
    TibialTuberosity,
}

impl fmt::Display for Landmark {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::MedialMalleolus => "medial malleolus",
            Self::LateralMalleolus => "lateral malleolus",
            Self::HeadOfFibula => "head of fibula",
            Self::TibialTuberosity => "tibial tuberosity",
        })
    }
}

/// The four shank landmarks, in one frame (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShankLandmarks {
    /// Medial malleolus.
    pub mm: Point3<f64>,
    /// Lateral malleolus.
    pub lm: Point3<f64>,
    /// Head of the fibula.
    pub hf: Point3<f64>,
    /// Tibial tuberosity.
    pub tt: Point3<f64>,
}

impl ShankLandmarks {
    fn named(&self) -> [(Landmark, Point3<f64>); 4] {
        [
            (Landmark::MedialMalleolus, self.mm),
            (Landmark::LateralMalleolus, self.lm),
            (Landmark::HeadOfFibula, self.hf),
            (Landmark::TibialTuberosity, self.tt),
        ]
    }
}

/// Why an anatomical frame or a marker transform was refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum AnatomyError {
    /// A landmark has a NaN or infinite coordinate.
    #[error("{landmark} is not finite")]
    NonFiniteLandmark {
        /// Which one.
        landmark: Landmark,
    },
    /// Two landmarks closer than [`COINCIDENCE_TOLERANCE_MM`].
    #[error("{first} and {second} coincide")]
    Coincident {
        /// The first of the pair.
        first: Landmark,
        /// The second of the pair.
        second: Landmark,
    },
    /// MM, LM and HF (nearly) collinear: no quasi-frontal plane.
    #[error("malleoli and head of fibula are collinear: no quasi-frontal plane")]
    MalleoliAndFibulaCollinear,
    /// TT (nearly) on the normal of the frontal plane through the origin: no quasi-sagittal
    /// plane.
    #[error("tibial tuberosity lies on the frontal-plane normal: no quasi-sagittal plane")]
    TuberosityOnFrontalNormal,
    /// The landmarks' handedness contradicts the side given (TT behind the frontal plane as
    /// oriented for that side): swapped malleoli or the wrong leg.
    #[error("landmarks do not form a {given} leg (malleoli swapped or wrong side?)")]
    SideMismatch {
        /// The side given.
        given: Side,
    },
    /// A sensor pose contains NaN or infinity.
    #[error("sensor pose {frame} is not finite")]
    NonFinitePose {
        /// Frame index (0 for a single pose).
        frame: usize,
    },
    /// A marker position contains NaN or infinity.
    #[error("marker {marker} is not finite")]
    NonFiniteMarker {
        /// Marker index.
        marker: usize,
    },
    /// Shank and foot pose sequences differ in length.
    #[error("{shank} shank-sensor poses but {foot} foot-sensor poses")]
    FrameCountMismatch {
        /// Shank-sensor poses.
        shank: usize,
        /// Foot-sensor poses.
        foot: usize,
    },
}

/// The shank anatomical frame of Section 3.3 as a pose in the landmarks' frame: the rotation's
/// columns are the `X`, `Y`, `Z` axes, the translation is the origin. Axis directions per leg
/// are in the [module docs](self#the-shank-frame).
///
/// # Errors
///
/// [`AnatomyError::NonFiniteLandmark`], [`AnatomyError::Coincident`],
/// [`AnatomyError::MalleoliAndFibulaCollinear`], [`AnatomyError::TuberosityOnFrontalNormal`],
/// or [`AnatomyError::SideMismatch`].
///
/// # Examples
///
/// ```
/// use dualeuler::anatomy::{shank_frame, AnatomyError, ShankLandmarks, Side};
/// use nalgebra::Point3;
///
/// let right = ShankLandmarks {
///     mm: Point3::new(0.0, 0.0, -35.0),
///     lm: Point3::new(0.0, 0.0, 35.0),
///     hf: Point3::new(0.0, 380.0, 30.0),
///     tt: Point3::new(30.0, 370.0, 0.0),
/// };
/// let frame = shank_frame(&right, Side::Right)?;
/// assert!((frame.translation.vector.norm()) < 1e-12); // midpoint of the malleoli
/// // the same landmarks cannot be a left leg
/// assert_eq!(
///     shank_frame(&right, Side::Left),
///     Err(AnatomyError::SideMismatch { given: Side::Left })
/// );
/// # Ok::<(), AnatomyError>(())
/// ```
pub fn shank_frame(landmarks: &ShankLandmarks, side: Side) -> Result<Isometry3<f64>, AnatomyError> {
    let named = landmarks.named();
    for (landmark, p) in named {
        if !p.coords.iter().all(|v| v.is_finite()) {
            return Err(AnatomyError::NonFiniteLandmark { landmark });
        }
    }
    for i in 0..4 {
        for j in i + 1..4 {
            if (named[i].1 - named[j].1).norm() < COINCIDENCE_TOLERANCE_MM {
                return Err(AnatomyError::Coincident {
                    first: named[i].0,
                    second: named[j].0,
                });
            }
        }
    }
    let ShankLandmarks { mm, lm, hf, tt } = *landmarks;
    // Section 3.3: origin at the midpoint of MM and LM
    let origin = Point3::from((mm.coords + lm.coords) / 2.0);
    let malleolar = lm - mm;
    let to_fibula = hf - origin;
    // Y ⟂ quasi-frontal plane (MM, LM, HF); anterior for a right leg, posterior for a left
    let frontal_normal = to_fibula.cross(&malleolar);
    if frontal_normal.norm() < COLLINEARITY_TOLERANCE * to_fibula.norm() * malleolar.norm() {
        return Err(AnatomyError::MalleoliAndFibulaCollinear);
    }
    let y = frontal_normal.normalize();
    let to_tuberosity = tt - origin;
    // handedness: TT lies anterior of the frontal plane
    let looks_right = y.dot(&to_tuberosity) > 0.0;
    if looks_right != (side == Side::Right) {
        return Err(AnatomyError::SideMismatch { given: side });
    }
    // Z ⟂ quasi-sagittal plane (Y axis and TT), pointing to the subject's right on both legs
    let sagittal_normal = match side {
        Side::Right => y.cross(&to_tuberosity),
        Side::Left => to_tuberosity.cross(&y),
    };
    if sagittal_normal.norm() < COLLINEARITY_TOLERANCE * to_tuberosity.norm() {
        return Err(AnatomyError::TuberosityOnFrontalNormal);
    }
    let z = sagittal_normal.normalize();
    // X = Y × Z completes a right-handed frame along the long axis
    let x = y.cross(&z);
    let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Ok(Isometry3::from_parts(
        Translation3::from(origin.coords),
        UnitQuaternion::from_rotation_matrix(&rotation),
    ))
}

fn is_finite_pose(p: &Isometry3<f64>) -> bool {
    p.translation.vector.iter().all(|v| v.is_finite())
        && p.rotation.coords.iter().all(|v| v.is_finite())
}

/// The fixed pose of an anatomical frame relative to the sensor strapped to its segment,
/// found at the neutral pose (paper Eq. B.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorToSegment {
    segment_in_sensor: Isometry3<f64>,
}

impl SensorToSegment {
    /// From the sensor's pose and the anatomical frame's pose, both in transmitter
    /// coordinates, at the neutral pose: `S_N⁻¹ N`.
    ///
    /// # Errors
    ///
    /// [`AnatomyError::NonFinitePose`] (`frame` 0 for the sensor, 1 for the segment).
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::anatomy::SensorToSegment;
    /// use nalgebra::Isometry3;
    ///
    /// let sensor = Isometry3::translation(100.0, 0.0, 0.0);
    /// let segment = Isometry3::translation(100.0, -50.0, 0.0);
    /// let cal = SensorToSegment::from_neutral(&sensor, &segment)?;
    /// // the sensor moves 10 mm along x: so does the segment frame
    /// let moved = cal.segment_pose(&Isometry3::translation(110.0, 0.0, 0.0));
    /// assert_eq!(moved, Isometry3::translation(110.0, -50.0, 0.0));
    /// # Ok::<(), dualeuler::anatomy::AnatomyError>(())
    /// ```
    pub fn from_neutral(
        sensor_at_neutral: &Isometry3<f64>,
        segment_at_neutral: &Isometry3<f64>,
    ) -> Result<Self, AnatomyError> {
        if !is_finite_pose(sensor_at_neutral) {
            return Err(AnatomyError::NonFinitePose { frame: 0 });
        }
        if !is_finite_pose(segment_at_neutral) {
            return Err(AnatomyError::NonFinitePose { frame: 1 });
        }
        Ok(Self {
            segment_in_sensor: sensor_at_neutral.inverse() * segment_at_neutral,
        })
    }

    /// The anatomical frame's pose in the segment's sensor frame.
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::anatomy::SensorToSegment;
    /// use nalgebra::Isometry3;
    ///
    /// let sensor = Isometry3::translation(0.0, 150.0, 0.0);
    /// let cal = SensorToSegment::from_neutral(&sensor, &Isometry3::identity())?;
    /// assert_eq!(*cal.segment_in_sensor(), Isometry3::translation(0.0, -150.0, 0.0));
    /// # Ok::<(), dualeuler::anatomy::AnatomyError>(())
    /// ```
    #[must_use]
    pub fn segment_in_sensor(&self) -> &Isometry3<f64> {
        &self.segment_in_sensor
    }

    /// The anatomical frame's pose (transmitter coordinates) for a sensor pose (Eq. B.3):
    /// `A_i = S_i S_N⁻¹ N`. See [`from_neutral`](Self::from_neutral) for an example.
    #[must_use]
    pub fn segment_pose(&self, sensor_pose: &Isometry3<f64>) -> Isometry3<f64> {
        sensor_pose * self.segment_in_sensor
    }
}

/// Foot markers carried by the foot sensor and expressed in the shank frame, frame by frame
/// (paper Eqs. B.2–B.5).
#[derive(Debug, Clone, PartialEq)]
pub struct FootMarkers {
    shank: SensorToSegment,
    foot: SensorToSegment,
    markers_in_foot: Vec<Point3<f64>>,
}

impl FootMarkers {
    /// Calibrates at the neutral pose, where the foot frame coincides with the shank frame
    /// `shank_frame_at_neutral` (from [`shank_frame`]); `markers_at_neutral` are the foot
    /// markers digitised in transmitter coordinates at the same time.
    ///
    /// # Errors
    ///
    /// [`AnatomyError::NonFinitePose`] (`frame` 0 shank sensor, 1 foot sensor, 2 shank frame)
    /// or [`AnatomyError::NonFiniteMarker`].
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::anatomy::FootMarkers;
    /// use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
    ///
    /// let shank_frame = Isometry3::translation(200.0, 0.0, 0.0);
    /// let shank_sensor = Isometry3::translation(200.0, 150.0, 0.0);
    /// let foot_sensor = Isometry3::translation(170.0, -40.0, 20.0);
    /// let markers = [Point3::new(260.0, -60.0, 0.0), Point3::new(230.0, -70.0, 20.0)];
    /// let chain = FootMarkers::from_neutral(&shank_frame, &shank_sensor, &foot_sensor, &markers)?;
    /// // at neutral, markers in the shank frame are the digitised ones minus its origin
    /// let at_neutral = chain.markers_in_shank(&shank_sensor, &foot_sensor)?;
    /// assert!((at_neutral[0] - Point3::new(60.0, -60.0, 0.0)).norm() < 1e-12);
    /// # Ok::<(), dualeuler::anatomy::AnatomyError>(())
    /// ```
    pub fn from_neutral(
        shank_frame_at_neutral: &Isometry3<f64>,
        shank_sensor_at_neutral: &Isometry3<f64>,
        foot_sensor_at_neutral: &Isometry3<f64>,
        markers_at_neutral: &[Point3<f64>],
    ) -> Result<Self, AnatomyError> {
        if !is_finite_pose(shank_frame_at_neutral) {
            return Err(AnatomyError::NonFinitePose { frame: 2 });
        }
        if let Some(marker) = markers_at_neutral
            .iter()
            .position(|p| !p.coords.iter().all(|v| v.is_finite()))
        {
            return Err(AnatomyError::NonFiniteMarker { marker });
        }
        let shank = SensorToSegment::from_neutral(shank_sensor_at_neutral, shank_frame_at_neutral)?;
        // foot frame = shank frame at neutral (Section 3.3)
        let foot = SensorToSegment::from_neutral(foot_sensor_at_neutral, shank_frame_at_neutral)
            .map_err(|_| AnatomyError::NonFinitePose { frame: 1 })?;
        // (B.2) ᶠr = N⁻¹ ᵀr
        let inverse = shank_frame_at_neutral.inverse();
        let markers_in_foot = markers_at_neutral.iter().map(|p| inverse * p).collect();
        Ok(Self {
            shank,
            foot,
            markers_in_foot,
        })
    }

    /// The foot markers in foot-frame coordinates (Eq. B.2), constant.
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::anatomy::FootMarkers;
    /// use nalgebra::{Isometry3, Point3};
    ///
    /// let n = Isometry3::translation(200.0, 0.0, 0.0); // shank = foot frame at neutral
    /// let s = Isometry3::identity();
    /// let chain = FootMarkers::from_neutral(&n, &s, &s, &[Point3::new(260.0, -60.0, 0.0)])?;
    /// assert_eq!(chain.markers_in_foot(), &[Point3::new(60.0, -60.0, 0.0)]);
    /// # Ok::<(), dualeuler::anatomy::AnatomyError>(())
    /// ```
    #[must_use]
    pub fn markers_in_foot(&self) -> &[Point3<f64>] {
        &self.markers_in_foot
    }

    /// Pose of the foot frame relative to the shank frame (Eqs. B.3–B.4):
    /// `(S_shank,i S_shank,N⁻¹ N)⁻¹ (S_foot,i S_foot,N⁻¹ N)`.
    ///
    /// # Errors
    ///
    /// [`AnatomyError::NonFinitePose`] (`frame` 0).
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::anatomy::FootMarkers;
    /// use nalgebra::{Isometry3, Point3};
    ///
    /// let n = Isometry3::identity();
    /// let chain = FootMarkers::from_neutral(&n, &n, &n, &[Point3::new(0.0, 50.0, 0.0)])?;
    /// // at neutral the foot frame coincides with the shank frame
    /// assert_eq!(chain.foot_in_shank(&n, &n)?, Isometry3::identity());
    /// # Ok::<(), dualeuler::anatomy::AnatomyError>(())
    /// ```
    pub fn foot_in_shank(
        &self,
        shank_sensor: &Isometry3<f64>,
        foot_sensor: &Isometry3<f64>,
    ) -> Result<Isometry3<f64>, AnatomyError> {
        if !(is_finite_pose(shank_sensor) && is_finite_pose(foot_sensor)) {
            return Err(AnatomyError::NonFinitePose { frame: 0 });
        }
        let shank = self.shank.segment_pose(shank_sensor);
        let foot = self.foot.segment_pose(foot_sensor);
        // (B.4), in shank axes: ˢR_F = R_S⁻¹ R_F, ˢd_F = R_S⁻¹ (d_F − d_S)
        Ok(shank.inverse() * foot)
    }

    /// The foot markers in shank-frame coordinates for one frame (Eq. B.5).
    ///
    /// # Errors
    ///
    /// [`AnatomyError::NonFinitePose`] (`frame` 0).
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::anatomy::FootMarkers;
    /// use nalgebra::{Isometry3, Point3, Vector3};
    ///
    /// let n = Isometry3::identity();
    /// let chain = FootMarkers::from_neutral(&n, &n, &n, &[Point3::new(0.0, 100.0, 0.0)])?;
    /// // the foot sensor turns 90° about z while the shank stays: the marker follows
    /// let foot = Isometry3::rotation(Vector3::z() * std::f64::consts::FRAC_PI_2);
    /// let m = chain.markers_in_shank(&n, &foot)?;
    /// assert!((m[0] - Point3::new(-100.0, 0.0, 0.0)).norm() < 1e-12);
    /// # Ok::<(), dualeuler::anatomy::AnatomyError>(())
    /// ```
    pub fn markers_in_shank(
        &self,
        shank_sensor: &Isometry3<f64>,
        foot_sensor: &Isometry3<f64>,
    ) -> Result<Vec<Point3<f64>>, AnatomyError> {
        let relative = self.foot_in_shank(shank_sensor, foot_sensor)?;
        Ok(self.markers_in_foot.iter().map(|p| relative * p).collect())
    }

    /// [`markers_in_shank`](Self::markers_in_shank) for every frame of a recording; element
    /// `i` holds the markers of frame `i`, in calibration order.
    ///
    /// # Errors
    ///
    /// [`AnatomyError::FrameCountMismatch`], or [`AnatomyError::NonFinitePose`] naming the
    /// first bad frame.
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::anatomy::FootMarkers;
    /// use nalgebra::{Isometry3, Point3};
    ///
    /// let n = Isometry3::identity();
    /// let chain = FootMarkers::from_neutral(&n, &n, &n, &[Point3::new(0.0, 50.0, 0.0)])?;
    /// let shank = vec![n; 3];
    /// let foot: Vec<_> = (0..3).map(|i| Isometry3::translation(i as f64, 0.0, 0.0)).collect();
    /// let tracks = chain.track(&shank, &foot)?;
    /// assert_eq!(tracks[2][0], Point3::new(2.0, 50.0, 0.0));
    /// # Ok::<(), dualeuler::anatomy::AnatomyError>(())
    /// ```
    pub fn track(
        &self,
        shank_sensor: &[Isometry3<f64>],
        foot_sensor: &[Isometry3<f64>],
    ) -> Result<Vec<Vec<Point3<f64>>>, AnatomyError> {
        if shank_sensor.len() != foot_sensor.len() {
            return Err(AnatomyError::FrameCountMismatch {
                shank: shank_sensor.len(),
                foot: foot_sensor.len(),
            });
        }
        shank_sensor
            .iter()
            .zip(foot_sensor)
            .enumerate()
            .map(|(frame, (s, f))| {
                self.markers_in_shank(s, f)
                    .map_err(|_| AnatomyError::NonFinitePose { frame })
            })
            .collect()
    }
}
