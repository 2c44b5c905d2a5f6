#!/usr/bin/env bash
# Run the GPU test programs of an existing build (./build, or $STEPMAP_BUILD_DIR) once more with
# the validation layer's synchronization validation on: a missing or wrong barrier between passes
# becomes a validation message, and any validation message fails the test. The command-line and
# app tests (labels cli, viewer) are left out: they run the same passes and only add time.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
. "$root/scripts/env.sh"
export STEPMAP_SYNC_VALIDATION=1
cd "${STEPMAP_BUILD_DIR:-$root/build}"
ctest --output-on-failure -j "$(nproc)" -L gpu -LE "cli|viewer" "$@"
