#!/usr/bin/env bash
# Creates (or reuses) the project's Python environment in .venv and prints its python.
# Everything Python the project needs is installed here, so a fresh machine needs nothing by hand.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
venv="$root/.venv"
# Tests run in parallel and may all ask for the venv on a fresh clone: one creates it, the
# others wait for it.
exec 9>"$root/.venv.lock"
flock 9
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv" >&2
fi
stamp="$venv/.requirements.sha"
want=$(sha256sum "$root/tools/requirements.txt" | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  "$venv/bin/python" -m pip install --quiet --upgrade pip >&2
  "$venv/bin/python" -m pip install --quiet -r "$root/tools/requirements.txt" >&2
  echo "$want" > "$stamp"
fi
echo "$venv/bin/python"
