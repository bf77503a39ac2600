//! What the command's tests share: the repository's root, running the binary, scratch
//! directories.

// each test binary uses a part of it
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// The repository's root (the fixtures of the root package's tests live there; the shared
/// data beside it).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The `dualeuler` binary run on `args`.
pub fn dualeuler(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dualeuler"))
        .args(args)
        .output()
        .expect("the dualeuler binary runs")
}

/// Bytes of an output as text.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Asserts that an output's bytes contain `expected`, showing the whole output otherwise.
#[track_caller]
pub fn assert_contains(output: &[u8], expected: &str) {
    let output = text(output);
    assert!(output.contains(expected), "{expected:?} not in:\n{output}");
}

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dualeuler-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
