#!/usr/bin/env bash
# Make the Python environment of the accuracy tools: .venv/ in the repository (ignored by git),
# with the pinned packages of tools/requirements.txt (Mitsuba 3, FLIP, matplotlib, NumPy).
# Safe to run again. Needs python3 with venv (scripts/setup.sh installs python3-venv).
#   scripts/setup-python.sh            # then: .venv/bin/python tools/accuracy/accuracy.py ...
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
python=${PYTHON:-python3}
if [ ! -x "$root/.venv/bin/python" ]; then
  echo "setup-python: creating $root/.venv"
  "$python" -m venv "$root/.venv"
fi
"$root/.venv/bin/python" -m pip install --quiet --upgrade pip
"$root/.venv/bin/python" -m pip install --quiet -r "$root/tools/requirements.txt"
"$root/.venv/bin/python" -c "import mitsuba, flip_evaluator, matplotlib; mitsuba.set_variant('scalar_rgb'); print('setup-python: mitsuba', mitsuba.__version__, 'ready in .venv/')"
