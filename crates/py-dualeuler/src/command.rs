//! `dualeuler._core.main`: the `dualeuler` command line ([`dualeuler_cli::program::main`]) for
//! the wheel's console script (`python/dualeuler/_cli.py`).

use pyo3::prelude::*;

/// Runs the ``dualeuler`` command on ``argv`` (the program name first, as ``sys.argv``),
/// printing to the process's standard output and error as the Rust binary does, and returns
/// its exit code (0 success, 2 usage error, 3-6 as ``dualeuler --help`` lists). The GIL is
/// released while it runs, so Python's ``KeyboardInterrupt`` can only be raised after it
/// returns; the console script restores the default ``SIGINT`` action so that Ctrl-C ends the
/// program at once, as it does the binary.
#[pyfunction(name = "main")]
#[pyo3(signature = (argv))]
pub(crate) fn main_py(py: Python<'_>, argv: Vec<String>) -> u8 {
    py.detach(move || dualeuler_cli::program::main(argv))
}
