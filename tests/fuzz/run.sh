#!/usr/bin/env bash
# Build the libFuzzer targets with clang in build-fuzz/ and fuzz each for $FUZZ_SECONDS (default
# 60), starting from a scratch copy of tests/fuzz/corpus/<target> (the committed corpus is never
# written). Every file in tests/fuzz/regressions/<target>/ is replayed once first. Exits nonzero
# if any target crashes, leaks, times out or runs out of memory; the crash file path is printed.
set -uo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
seconds=${FUZZ_SECONDS:-60}
build=${FUZZ_BUILD_DIR:-build-fuzz}
start=$(date +%s)

if [ ! -f "$build/build.ninja" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DSTEPMAP_FUZZ=ON \
    -DSTEPMAP_BUILD_VIEWER=OFF -DSTEPMAP_BUILD_TESTS=ON || exit 2
fi
cmake --build "$build" --target fuzz_scene fuzz_gltf fuzz_npy || exit 2
echo "build done after $(( $(date +%s) - start )) s"

work=$(mktemp -d "${TMPDIR:-/tmp}/stepmap-fuzz.XXXXXX")
status=0
for target in fuzz_scene fuzz_gltf fuzz_npy; do
  name=${target#fuzz_}
  exe="$root/$build/tests/fuzz/$target"
  regress="$root/tests/fuzz/regressions/$target"
  artifacts="$work/artifacts/$target/"
  mkdir -p "$work/corpus/$target" "$artifacts"
  cp -r "$root/tests/fuzz/corpus/$name/." "$work/corpus/$target/"

  # Replay the saved crash inputs once (libFuzzer runs files given as arguments and exits).
  shopt -s nullglob
  regressions=("$regress"/*)
  shopt -u nullglob
  if [ ${#regressions[@]} -gt 0 ]; then
    echo "== $target: ${#regressions[@]} regression input(s)"
    if ! (cd "$work" && "$exe" -rss_limit_mb=2048 -timeout=10 "${regressions[@]}" > "$work/$target.regress.log" 2>&1); then
      echo "FAIL: $target regression inputs (log: $work/$target.regress.log)"
      grep -E "ERROR|SUMMARY|Running:" "$work/$target.regress.log" | tail -n 20
      status=1
    fi
  fi

  echo "== $target: fuzzing for $seconds s"
  log="$work/$target.log"
  (cd "$work" && "$exe" "$work/corpus/$target" -max_total_time="$seconds" \
      -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 -artifact_prefix="$artifacts" > "$log" 2>&1)
  rc=$?
  grep -E "^Done [0-9]+ runs|stat::number_of_executed_units|stat::average_exec_per_sec|stat::new_units_added" "$log"
  if [ $rc -ne 0 ]; then
    echo "FAIL: $target exited with $rc (log: $log)"
    grep -E "ERROR|SUMMARY|Test unit written to" "$log" | tail -n 20
    status=1
  fi
done
echo "total wall time: $(( $(date +%s) - start )) s (work dir: $work)"
exit $status
