#!/usr/bin/env bash
# Build and run the whole test suite with CTest (Vulkan validation on; any message fails a test).
# Extra arguments go to ctest, e.g. scripts/test.sh -L cpu
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/build.sh" -DSTEPMAP_WERROR=ON
. "$root/scripts/env.sh"
cd "${STEPMAP_BUILD_DIR:-$root/build}"
ctest --output-on-failure -j "$(nproc)" "$@"
