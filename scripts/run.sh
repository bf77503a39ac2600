#!/usr/bin/env bash
# The project's main job: builds the `dualeuler` command (release) and runs it.
# Now: Table 1 of Ying & Kim (2002), the gimbal accuracy test of Section 3.1, streamed from the
# Flock of Birds emulator (noise after the manual's specification, seed 1) over a
# pseudo-terminal through the real serial path, fitted with the closed form and the paper's SQP
# estimator, beside the paper's values. The ankle study (Figs. 5-6, `dualeuler ankle`) joins
# here when it lands. Arguments replace the default command, e.g. `scripts/run.sh demo` or
# `scripts/run.sh gimbal --noise none`.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --quiet --release --bin dualeuler
run() { cargo run --quiet --release --bin dualeuler -- "$@"; }
if [ "$#" -gt 0 ]; then
    run "$@"
else
    run gimbal --noise manual --seed 1
fi
