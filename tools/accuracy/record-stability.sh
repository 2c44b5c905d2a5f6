#!/bin/sh
# Re-record the errors that tests/reference_stability_test.cpp guards, from the committed references:
# renders each case with the step map (lavapipe is fine) and writes
# tests/data/references/stability_recorded.json. Run after a deliberate change of the method,
# and say in the commit why the numbers moved.
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${BUILD:-$ROOT/build}
cmake --build "$BUILD" --target stability_record >/dev/null
[ -n "${XDG_RUNTIME_DIR:-}" ] || { XDG_RUNTIME_DIR=$(mktemp -d); export XDG_RUNTIME_DIR; }
"$BUILD/tests/stability_record" "$ROOT/tests/data/references/stability_recorded.json"
