#!/usr/bin/env bash
# Build the whole project with AddressSanitizer + UndefinedBehaviorSanitizer into ./build-asan
# and run the test suite there. Mesa's lavapipe itself is not instrumented.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-asan"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTEPMAP_SANITIZE=ON -DSTEPMAP_WERROR=ON \
      -DSTEPMAP_BUILD_VIEWER=OFF >/dev/null
cmake --build "$build" -j "$(nproc)"
. "$root/scripts/env.sh"
# cmake/StepmapHelpers.cmake preloads lavapipe into the tests so that leak reports name their
# module; scripts/lsan.supp says which are Mesa's and why.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cd "$build"
ctest --output-on-failure -j "$(nproc)" "$@"
