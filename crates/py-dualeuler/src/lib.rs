//! Python bindings of dualeuler: the compiled module `dualeuler._core`.
//!
//! The files mirror the Python surface: [`dual`] (`Dual`), [`kinematics`] (`compose`,
//! `dual_matrix`, `rigid_motion`, `screw_axis`), [`extraction`] (`extract`, `Extraction`),
//! [`fit`] (`fit`, `FitReport`), [`pipeline`] (`dual_euler_angles`), [`trial`] (`read_trial`,
//! `Trial`, `Event`), [`signals`] (`smooth`, `normalize_cycles`, `pivot_calibration`),
//! [`joints`] (`segment_frame`, `track`, `joint_angles`, `jcs`), [`fob`] (`dualeuler.fob`:
//! the Flock of Birds driver), [`command`] (`main`: the `dualeuler` command line),
//! [`convert`] (array-likes in and out), [`protocols`] (unpacking, pickling, `with`) and
//! [`error`] (the exception classes). Binding decisions: `README.md`.

use pyo3::prelude::*;

mod command;
mod convert;
mod dual;
mod error;
mod extraction;
mod fit;
mod fob;
mod joints;
mod kinematics;
mod pipeline;
mod protocols;
mod signals;
mod trial;

/// Dual Euler angles (Ying & Kim, J. Biomech. 35 (2002)): the compiled core of ``dualeuler``.
#[pymodule]
mod _core {
    use pyo3::prelude::*;

    #[pymodule_export]
    use crate::command::main_py;
    #[pymodule_export]
    use crate::dual::PyDual;
    #[pymodule_export]
    use crate::extraction::{Extraction, extract_py};
    #[pymodule_export]
    use crate::fit::{FitReport, fit_py};
    #[pymodule_export]
    use crate::fob::{PyEmulator, PyFlock, Records, decode_py, read_capture_py};
    #[pymodule_export]
    use crate::joints::{
        Frames, Jcs, JointAngles, jcs_py, joint_angles_py, segment_frame_py, track_py,
    };
    #[pymodule_export]
    use crate::kinematics::{compose_py, dual_matrix_py, rigid_motion_py, screw_axis_py};
    #[pymodule_export]
    use crate::pipeline::dual_euler_angles_py;
    #[pymodule_export]
    use crate::signals::{PivotCalibration, normalize_cycles_py, pivot_calibration_py, smooth_py};
    #[pymodule_export]
    use crate::trial::{Trial, read_trial_py};

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        use crate::error::{
            DualEulerError, FitError, FitWarning, GimbalLockWarning, NonFiniteError, RotationError,
            SequenceError, ShapeError, TrialError,
        };
        let py = m.py();
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        m.add(
            "ORTHOGONALITY_TOLERANCE",
            dualeuler_core::ORTHOGONALITY_TOLERANCE,
        )?;
        m.add(
            "DEFAULT_LOCK_THRESHOLD",
            dualeuler_core::ExtractOptions::<f64>::default().lock_threshold,
        )?;
        m.add("DualEulerError", py.get_type::<DualEulerError>())?;
        m.add("ShapeError", py.get_type::<ShapeError>())?;
        m.add("NonFiniteError", py.get_type::<NonFiniteError>())?;
        m.add("SequenceError", py.get_type::<SequenceError>())?;
        m.add("RotationError", py.get_type::<RotationError>())?;
        m.add("FitError", py.get_type::<FitError>())?;
        m.add("TrialError", py.get_type::<TrialError>())?;
        m.add("GimbalLockWarning", py.get_type::<GimbalLockWarning>())?;
        m.add("FitWarning", py.get_type::<FitWarning>())?;
        m.add("FlockError", py.get_type::<crate::fob::FlockError>())?;
        m.add(
            "DEFAULT_COLLINEARITY_TOLERANCE",
            dualeuler_core::DEFAULT_COLLINEARITY_TOLERANCE,
        )?;
        crate::joints::add_to(m)?;
        crate::trial::add_to(m)?;
        Ok(())
    }
}
