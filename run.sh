#!/usr/bin/env bash
# ventreserve quick start. Creates .venv (Python 3.11) on first use, then:
#   ./run.sh all            build the whole paper: snakemake all (settings: profiles/default)
#   ./run.sh test [ARGS]    run the test suite (pytest)
#   ./run.sh snakemake ...  any snakemake command inside the environment
#   ./run.sh ventreserve .. the package CLI (audit, ...)
#   ./run.sh python ...     the environment's Python
# Works on the checkout it lies in: everything runs as `.venv/bin/python -m ...` with this
# checkout's workflow/ first on PYTHONPATH, so a copied or moved checkout (and a .venv
# copied along, whose scripts still point at the original) runs its own code.
set -euo pipefail
cd "$(dirname "$0")"
HERE=$PWD

PYTHON=${PYTHON:-python3.11}
command -v "$PYTHON" >/dev/null 2>&1 || PYTHON=python3
"$PYTHON" - <<'PY' || { echo "ventreserve needs Python 3.11 (found $("$PYTHON" --version 2>&1)); set PYTHON=/path/to/python3.11" >&2; exit 1; }
import sys; sys.exit(0 if sys.version_info[:2] == (3, 11) else 1)
PY

VENV=.venv
STAMP="$VENV/.environment.sha256"
want=$(cat environment.txt pyproject.toml | sha256sum | cut -d' ' -f1)
pip_install() {
  # pip's own output, less this machine's notes about absent local index folders.
  set +e
  "$VENV/bin/python" -m pip install --quiet "$@" 2>&1 | grep -v "is ignored: it is neither a file nor a directory" >&2
  local rc=${PIPESTATUS[0]}
  set -e
  return "$rc"
}
requirements() {
  # environment.txt, less its CPU-torch index line where pip finds the pinned torch wheel in a
  # local find-links folder: such a machine has no route beyond PyPI, and pip would wait on the
  # unreachable index for every package.
  "$VENV/bin/python" - <<'PY'
import glob, os, re, subprocess, sys, tomllib
pins = tomllib.load(open("pyproject.toml", "rb"))["project"]["dependencies"]
torch = next((p.split("==")[1] for p in pins if p.startswith("torch==")), None)
links = os.environ.get("PIP_FIND_LINKS", "").split()
try:
    links += subprocess.run([sys.executable, "-m", "pip", "config", "get", "global.find-links"],
                            capture_output=True, text=True).stdout.split()
except OSError:
    pass
local = torch and any(glob.glob(os.path.join(d.removeprefix("file://"), f"torch-{torch}*.whl")) for d in links)
for line in open("environment.txt"):
    if local and re.match(r"\s*--extra-index-url\s+\S*download\.pytorch\.org", line):
        continue
    sys.stdout.write(line)
PY
}
if [ ! -x "$VENV/bin/python" ] || [ "$(cat "$STAMP" 2>/dev/null)" != "$want" ]; then
  echo "[run.sh] creating the environment in $VENV (pinned in pyproject.toml; a few minutes) ..." >&2
  [ -x "$VENV/bin/python" ] || "$PYTHON" -m venv "$VENV"
  pip_install --upgrade pip
  req=$(mktemp "$HERE/.requirements.XXXXXX.txt"); trap 'rm -f "$req"' EXIT
  requirements > "$req"
  pip_install -r "$req"
  rm -f "$req"
  echo "$want" > "$STAMP"
  echo "[run.sh] environment ready" >&2
fi
# A .venv copied or moved from another checkout: its editable install (and its scripts'
# #! lines) point at the original. Re-point the editable install here (offline: no
# dependency resolution, the venv's own setuptools), and run everything through
# `python -m`, which does not read those #! lines. $VENV/.editable_checkout records the
# checkout a re-pointed install points at, so the next call does not repeat it (~1.3 s).
made_for=$(sed -n 's/^VIRTUAL_ENV=["'\'']\{0,1\}\([^"'\'']*\).*/\1/p' "$VENV/bin/activate" | head -n 1)
if [ -n "$made_for" ] && [ "$(cd "$made_for" 2>/dev/null && pwd -P)" != "$(cd "$VENV" && pwd -P)" ] \
   && [ "$(cat "$VENV/.editable_checkout" 2>/dev/null)" != "$(pwd -P)" ]; then
  echo "[run.sh] $VENV was made for $made_for: re-pointing its editable install at $HERE" >&2
  if pip_install --no-deps --no-build-isolation -e .; then
    pwd -P > "$VENV/.editable_checkout"
  else
    echo "[run.sh] could not re-point the editable install; this checkout's code is still used (PYTHONPATH)" >&2
  fi
fi
export PATH="$HERE/$VENV/bin:$PATH"
export PYTHONPATH="$HERE/workflow${PYTHONPATH:+:$PYTHONPATH}"
export MPLBACKEND=Agg
# Keep glibc from returning the heap top to the kernel after every free: the plant's
# batch temporaries would otherwise be page-faulted back in on every step (up to ~1.8x
# slower, measured by benchmarks/plant.py). Setting either value also freezes glibc's mmap
# threshold at 128 KiB, so every larger block (the planner's 1.6-3.4 MB activations) would be
# a fresh mmap, page-faulted on every torch op: the robustness batch ran 1.8x slower
# (docs/plant.md, measured). 32 MiB (glibc's maximum) keeps such blocks on the heap.
export MALLOC_TRIM_THRESHOLD_=${MALLOC_TRIM_THRESHOLD_:-2147483647}
export MALLOC_TOP_PAD_=${MALLOC_TOP_PAD_:-67108864}
export MALLOC_MMAP_THRESHOLD_=${MALLOC_MMAP_THRESHOLD_:-33554432}

PY="$VENV/bin/python"
cmd=${1:-all}; [ $# -gt 0 ] && shift
case "$cmd" in
  all)         exec "$PY" -m snakemake all "$@" ;;
  test)        exec "$PY" -m pytest -q "$@" ;;
  snakemake)   exec "$PY" -m snakemake "$@" ;;
  ventreserve) exec "$PY" -m ventreserve.cli "$@" ;;
  python)      exec "$PY" "$@" ;;
  *) echo "usage: ./run.sh [all|test|snakemake ARGS|ventreserve ARGS|python ARGS]" >&2; exit 2 ;;
esac
