#!/usr/bin/env bash
# Runs every test of the project: the Rust workspace (all crates but the wheel, doctests
# included), then the Python package built as a wheel and installed into a fresh venv.
set -euo pipefail
cd "$(dirname "$0")/.."
# proptest draws the same cases on every run (hypothesis: the profile in the Python conftest)
export PROPTEST_RNG_SEED=${PROPTEST_RNG_SEED:-1647}
cargo test --workspace --exclude py-dualeuler
scripts/test-python.sh
