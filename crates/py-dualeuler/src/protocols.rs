//! The Python protocols several classes share, each added as a `#[pymethods]` block of its own
//! (pyo3's `multiple-pymethods`): a result that unpacks into two arrays, one that pickles by
//! its constructor's arguments, and a device that a `with` block closes.

use pyo3::PyTypeInfo;
use pyo3::prelude::*;
use pyo3::types::{PyIterator, PyTuple};

/// `a, b = result`: iterating over `$class` yields its array fields `$first` and `$second`.
macro_rules! unpacks_as {
    ($class:ident: $first:ident, $second:ident) => {
        #[::pyo3::pymethods]
        impl $class {
            fn __iter__<'py>(
                &self,
                py: ::pyo3::Python<'py>,
            ) -> ::pyo3::PyResult<::pyo3::Bound<'py, ::pyo3::types::PyIterator>> {
                $crate::protocols::iterate(py, [self.$first.bind(py), self.$second.bind(py)])
            }
        }
    };
}

/// `pickle`: `$class` rebuilt by calling it with its `$field`s, in its constructor's order.
macro_rules! pickles_as {
    ($class:ident: $($field:ident),+ $(,)?) => {
        #[::pyo3::pymethods]
        impl $class {
            fn __reduce__<'py>(
                slf: &::pyo3::Bound<'py, Self>,
            ) -> ::pyo3::PyResult<::pyo3::Bound<'py, ::pyo3::types::PyTuple>> {
                let this = slf.get();
                $crate::protocols::reduce(slf.as_any(), ($(&this.$field,)+))
            }
        }
    };
}

/// `with $class(...) as x:` returns `x` and calls `x.close()` on the way out, letting any
/// exception through.
macro_rules! closes_on_exit {
    ($class:ident) => {
        #[::pyo3::pymethods]
        impl $class {
            fn __enter__(slf: ::pyo3::Bound<'_, Self>) -> ::pyo3::Bound<'_, Self> {
                slf
            }

            #[pyo3(signature = (*_exc))]
            fn __exit__(
                &self,
                py: ::pyo3::Python<'_>,
                _exc: &::pyo3::Bound<'_, ::pyo3::types::PyTuple>,
            ) -> ::pyo3::PyResult<bool> {
                self.close(py)?;
                Ok(false)
            }
        }
    };
}

pub(crate) use {closes_on_exit, pickles_as, unpacks_as};

/// An iterator over `items` (the body of [`unpacks_as`]'s `__iter__`).
pub(crate) fn iterate<'py, T: PyTypeInfo>(
    py: Python<'py>,
    items: [&Bound<'py, T>; 2],
) -> PyResult<Bound<'py, PyIterator>> {
    PyTuple::new(py, items)?.try_iter()
}

/// `(type(slf), args)`, what `__reduce__` returns for `pickle` to call (the body of
/// [`pickles_as`]'s `__reduce__`).
pub(crate) fn reduce<'py, A: IntoPyObject<'py>>(
    slf: &Bound<'py, PyAny>,
    args: A,
) -> PyResult<Bound<'py, PyTuple>> {
    (slf.get_type(), args).into_pyobject(slf.py())
}
