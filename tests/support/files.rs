//! The marker files the tests read: committed fixtures and the shared real trials.

use std::path::{Path, PathBuf};

use dualeuler::trial::Trial;

/// A committed fixture of `tests/data/markers` (written by tools/make_marker_fixtures.py).
pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/markers")
        .join(name)
}

/// The real trials beside the repository (`../shared/data`, as in CI).
pub fn shared(rel: &str) -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(rel);
    assert!(
        p.exists(),
        "{} is missing: the shared data folder must sit beside the repository",
        p.display()
    );
    p
}

/// A trial that must read.
pub fn load(p: &Path) -> Trial {
    Trial::load(p, None).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}
