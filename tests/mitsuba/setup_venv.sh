#!/usr/bin/env bash
# Creates (if missing) a Python virtual environment with pinned Mitsuba 3 and numpy
# for the Mitsuba cross-check (tests/mitsuba/compare.py).
#
#   bash tests/mitsuba/setup_venv.sh VENV_DIR      (e.g. build/mitsuba-venv)
#
# Pinned versions (PyPI wheels for CPython 3.11 on x86_64 Linux; Mitsuba's
# `scalar_rgb` variant, CPU only, needs no LLVM or CUDA):
#   mitsuba 3.9.1  the newest 3.x release; it pins its Dr.Jit exactly:
#   drjit   1.5.0
#   numpy   2.4.6
# Quiet and done in well under a second when VENV_DIR/.dmesh-mitsuba-stamp holds
# exactly these pins; otherwise creates the environment with `python3 -m venv`
# ($PYTHON overrides the interpreter) and installs them with pip. Exits non-zero
# (and the ctest test fails, it is never skipped) when pip cannot install them.
set -euo pipefail

if [ $# -ne 1 ]; then
  echo "usage: $0 VENV_DIR" >&2
  exit 2
fi
venv=$1
pins="mitsuba==3.9.1 drjit==1.5.0 numpy==2.4.6"
stamp="$venv/.dmesh-mitsuba-stamp"

if [ -x "$venv/bin/python" ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$pins" ]; then
  exit 0
fi

python=${PYTHON:-python3}
if [ ! -x "$venv/bin/python" ]; then
  echo "setup_venv.sh: creating $venv ($("$python" --version 2>&1))"
  if ! "$python" -m venv "$venv"; then
    echo "setup_venv.sh: '$python -m venv $venv' failed (Debian's python3 needs python3-venv)" >&2
    exit 1
  fi
fi
rm -f "$stamp"
echo "setup_venv.sh: installing $pins"
# shellcheck disable=SC2086  # the pins are separate words
if ! "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-input $pins; then
  echo "setup_venv.sh: pip could not install $pins into $venv" >&2
  exit 1
fi
"$venv/bin/python" - <<'PY'
import mitsuba as mi, numpy as np
mi.set_variant("scalar_rgb")
assert mi.__version__ == "3.9.1", mi.__version__
assert np.__version__ == "2.4.6", np.__version__
PY
echo "$pins" > "$stamp"
