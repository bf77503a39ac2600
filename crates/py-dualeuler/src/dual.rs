//! `Dual`: the dual number `real + eps dual` (conventions §2) as a frozen Python value class.
//!
//! Every method delegates to `dualeuler_core::Dual64`, so singular points behave as documented
//! there (IEEE parts), with one Python convention on top: `/` by a dual number whose real part
//! is zero raises `ZeroDivisionError`, as float division does.

use dualeuler_core::Dual64;
use pyo3::exceptions::PyZeroDivisionError;
use pyo3::prelude::*;
use pyo3::pyclass::CompareOp;
use pyo3::types::PyTuple;

/// A dual number ``real + eps * dual`` with ``eps**2 = 0``.
///
/// A dual angle ``theta + eps * s`` is a screw displacement: rotation ``theta`` about and
/// translation ``s`` along one line. Every smooth function lifts by
/// ``f(a + eps b) = f(a) + eps b f'(a)``, so the dual part of ``f(Dual(x, 1.0))`` is the
/// derivative ``f'(x)``.
///
/// Arithmetic (``+ - * /``, unary ``-`` and ``+``, ``abs``) mixes with floats and ints; integer
/// powers are ``powi``.
/// At singular points the methods return IEEE values as documented per method (``sqrt`` at 0,
/// ``asin``/``acos`` at +-1, ``recip`` at 0); the ``try_*`` variants return ``None`` there
/// instead. Division ``/`` by a dual number with zero real part raises ``ZeroDivisionError``.
///
/// Parameters
/// ----------
/// real : float
///     The real part (an angle, a direction component).
/// dual : float, optional
///     The dual part (a translation, a moment component); default 0.
///
/// Examples
/// --------
/// >>> from dualeuler import Dual
/// >>> theta = Dual(0.5, 2.0)
/// >>> theta * 2 + 1
/// Dual(2.0, 4.0)
/// >>> Dual(3.0, 1.0).powi(2)  # d/dx x**2 = 2x
/// Dual(9.0, 6.0)
/// >>> str(theta)
/// '0.5 + 2ε'
#[pyclass(frozen, from_py_object, name = "Dual", module = "dualeuler._core")]
#[derive(Clone, Copy, PartialEq, Debug)]
pub(crate) struct PyDual(pub Dual64);

/// A right-hand operand: a `Dual` or anything convertible to a float.
#[derive(FromPyObject)]
pub(crate) enum Operand {
    /// A dual number.
    Dual(PyDual),
    /// A real number `x + eps 0`.
    Real(f64),
}

impl Operand {
    const fn value(&self) -> Dual64 {
        match self {
            Self::Dual(d) => d.0,
            Self::Real(x) => Dual64::new(*x, 0.0),
        }
    }
}

fn wrap(d: Dual64) -> PyDual {
    PyDual(d)
}

/// `a / b`, raising `ZeroDivisionError` when `b`'s real part is zero.
fn divide(a: Dual64, b: Dual64) -> PyResult<PyDual> {
    if b.real == 0.0 {
        Err(PyZeroDivisionError::new_err(
            "division by a dual number with zero real part",
        ))
    } else {
        Ok(wrap(a / b))
    }
}

#[pymethods]
impl PyDual {
    #[new]
    #[pyo3(signature = (real, dual = 0.0))]
    fn new(real: f64, dual: f64) -> Self {
        Self(Dual64::new(real, dual))
    }

    /// The real part.
    #[getter]
    const fn real(&self) -> f64 {
        self.0.real
    }

    /// The dual part.
    #[getter]
    const fn dual(&self) -> f64 {
        self.0.dual
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let real = self.0.real.into_pyobject(py)?.repr()?;
        let dual = self.0.dual.into_pyobject(py)?.repr()?;
        Ok(format!("Dual({real}, {dual})"))
    }

    fn __str__(&self) -> String {
        self.0.to_string()
    }

    fn __richcmp__(&self, other: &Bound<'_, PyAny>, op: CompareOp) -> PyResult<Py<PyAny>> {
        let py = other.py();
        let Ok(other) = other.extract::<PyDual>() else {
            return Ok(py.NotImplemented());
        };
        let result = match op {
            CompareOp::Eq => self.0 == other.0,
            CompareOp::Ne => self.0 != other.0,
            _ => return Ok(py.NotImplemented()),
        };
        Ok(result.into_pyobject(py)?.to_owned().into_any().unbind())
    }

    fn __hash__(&self, py: Python<'_>) -> PyResult<isize> {
        (self.0.real, self.0.dual).into_pyobject(py)?.hash()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let d = slf.get().0;
        crate::protocols::reduce(slf.as_any(), (d.real, d.dual))
    }

    fn __add__(&self, other: Operand) -> Self {
        wrap(self.0 + other.value())
    }

    fn __radd__(&self, other: Operand) -> Self {
        wrap(other.value() + self.0)
    }

    fn __sub__(&self, other: Operand) -> Self {
        wrap(self.0 - other.value())
    }

    fn __rsub__(&self, other: Operand) -> Self {
        wrap(other.value() - self.0)
    }

    fn __mul__(&self, other: Operand) -> Self {
        wrap(self.0 * other.value())
    }

    fn __rmul__(&self, other: Operand) -> Self {
        wrap(other.value() * self.0)
    }

    fn __truediv__(&self, other: Operand) -> PyResult<Self> {
        divide(self.0, other.value())
    }

    fn __rtruediv__(&self, other: Operand) -> PyResult<Self> {
        divide(other.value(), self.0)
    }

    fn __neg__(&self) -> Self {
        wrap(-self.0)
    }

    fn __pos__(&self) -> Self {
        *self
    }

    fn __abs__(&self) -> Self {
        self.abs()
    }

    /// ``sin(a + eps b) = sin a + eps b cos a``.
    fn sin(&self) -> Self {
        wrap(self.0.sin())
    }

    /// ``cos(a + eps b) = cos a - eps b sin a``.
    fn cos(&self) -> Self {
        wrap(self.0.cos())
    }

    /// ``tan(a + eps b) = tan a + eps b sec^2 a``; IEEE values where ``cos a = 0``.
    fn tan(&self) -> Self {
        wrap(self.0.tan())
    }

    /// ``(sin, cos)`` of a dual angle.
    ///
    /// Examples
    /// --------
    /// >>> from dualeuler import Dual
    /// >>> s, c = Dual(0.0, 2.0).sin_cos()
    /// >>> s, c
    /// (Dual(0.0, 2.0), Dual(1.0, -0.0))
    fn sin_cos(&self) -> (Self, Self) {
        let (s, c) = self.0.sin_cos();
        (wrap(s), wrap(c))
    }

    /// ``asin(a + eps b) = asin a + eps b / sqrt(1 - a^2)``.
    ///
    /// At ``a = +-1`` the dual part is ``+-inf`` (0 when ``b = 0``); outside [-1, 1] the real
    /// part is NaN. See ``try_asin``.
    fn asin(&self) -> Self {
        wrap(self.0.asin())
    }

    /// ``asin``, or ``None`` when ``|a| >= 1``.
    fn try_asin(&self) -> Option<Self> {
        self.0.try_asin().map(wrap)
    }

    /// ``acos(a + eps b) = acos a - eps b / sqrt(1 - a^2)``; singular points as ``asin``.
    fn acos(&self) -> Self {
        wrap(self.0.acos())
    }

    /// ``acos``, or ``None`` when ``|a| >= 1``.
    fn try_acos(&self) -> Option<Self> {
        self.0.try_acos().map(wrap)
    }

    /// ``atan(a + eps b) = atan a + eps b / (1 + a^2)``.
    fn atan(&self) -> Self {
        wrap(self.0.atan())
    }

    /// ``atan2(self, x)``: the angle of the point ``(x, self)``, with dual part
    /// ``(x y' - y x') / (x^2 + y^2)``, accurate also where ``x^2 + y^2`` overflows or
    /// underflows; at an infinite ``x`` or ``self`` the dual part is its limit 0, at the origin 0.
    fn atan2(&self, x: Operand) -> Self {
        wrap(self.0.atan2(x.value()))
    }

    /// ``sqrt(a + eps b) = sqrt a + eps b / (2 sqrt a)``.
    ///
    /// At ``a = 0``: ``Dual(0.0, 0.0)`` when ``b = 0``, else the dual part is ``+-inf``;
    /// negative ``a`` gives a NaN real part. See ``try_sqrt``.
    fn sqrt(&self) -> Self {
        wrap(self.0.sqrt())
    }

    /// ``sqrt``, or ``None`` when ``a <= 0``.
    fn try_sqrt(&self) -> Option<Self> {
        self.0.try_sqrt().map(wrap)
    }

    /// ``exp(a + eps b) = exp a + eps b exp a``.
    fn exp(&self) -> Self {
        wrap(self.0.exp())
    }

    /// ``ln(a + eps b) = ln a + eps b / a``; ``-inf`` real part at 0, NaN below.
    fn ln(&self) -> Self {
        wrap(self.0.ln())
    }

    /// ``(a + eps b)**n = a**n + eps n a**(n-1) b``; ``powi(0)`` is ``Dual(1.0, 0.0)``.
    fn powi(&self, n: i32) -> Self {
        wrap(self.0.powi(n))
    }

    /// ``|a + eps b| = |a| + eps b sign(a)``; at ``a = 0`` the result is ``Dual(0.0, |b|)``.
    fn abs(&self) -> Self {
        wrap(self.0.abs())
    }

    /// ``sqrt(self**2 + other**2)`` with dual part ``(x x' + y y') / hypot``; at an infinite
    /// operand ``inf`` with the limit of the dual part (``+-y'`` along an infinite ``y``).
    fn hypot(&self, other: Operand) -> Self {
        wrap(self.0.hypot(other.value()))
    }

    /// ``1 / (a + eps b) = 1/a - eps b / a^2``; at ``a = 0`` the real part is IEEE ``1/a``
    /// (+-inf) and the dual part ``-b * inf`` (0 when ``b = 0``). See ``try_recip``.
    fn recip(&self) -> Self {
        wrap(self.0.recip())
    }

    /// ``recip``, or ``None`` when ``a = 0``.
    fn try_recip(&self) -> Option<Self> {
        self.0.try_recip().map(wrap)
    }
}
