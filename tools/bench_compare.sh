#!/usr/bin/env bash
# Old against new in one run: builds the criterion benches of REV (a worktree under
# target/bench-compare) and of the working tree, then runs each bench binary alternately,
# old, new, old, new, and prints criterion's throughput lines of both. On these shared 2-core
# machines only figures measured side by side like this are compared.
#
# Usage: tools/bench_compare.sh REV [BENCH...]   (default benches: dual_euler fit decode)
# BENCH_ARGS passes criterion options, e.g. BENCH_ARGS="--warm-up-time 1 --measurement-time 3".
set -euo pipefail
cd "$(dirname "$0")/.."
rev=${1:?usage: tools/bench_compare.sh REV [BENCH...]}
shift
benches=("${@:-dual_euler fit decode}")
read -r -a benches <<< "${benches[*]}"
old=target/bench-compare/old
if [ ! -d "$old" ]; then
  git worktree add --detach "$old" "$rev" >/dev/null
else
  git -C "$old" checkout --quiet --detach "$rev"
fi
# the old tree builds into a target directory of its own: cargo names a workspace member's
# artefacts alike wherever the tree lies, so one directory for both would mix their builds
binary() { # the bench binary of BENCH built in DIR (into target dir TARGET)
  (cd "$1" && CARGO_TARGET_DIR=$3 cargo bench --quiet -p dualeuler --bench "$2" --no-run --message-format=json 2>/dev/null) |
    python3 -c 'import json,sys
for l in sys.stdin:
    m = json.loads(l)
    if m.get("reason") == "compiler-artifact" and m["target"]["kind"] == ["bench"] and m.get("executable"):
        print(m["executable"])' | tail -1
}
for bench in "${benches[@]}"; do
  old_bin=$(binary "$old" "$bench" "$PWD/target/bench-compare/target")
  new_bin=$(binary . "$bench" "$PWD/target")
  for round in 1 2; do
    for side in old new; do
      bin=$old_bin; [ "$side" = new ] && bin=$new_bin
      echo "== $bench round $round: $side"
      "$bin" --bench --noplot ${BENCH_ARGS:-} 2>&1 | grep -E '^[^ ].*|thrpt:' | grep -vE '^(Benchmarking|Found|Gnuplot|Warning)' || true
    done
  done
done
