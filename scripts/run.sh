#!/usr/bin/env bash
# The project's main job: builds the `dualeuler` command and runs it.
# Now: the dual Euler angles of a sample motion in all 24 conventions.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --quiet --release --bin dualeuler -- "${@:-demo}"
