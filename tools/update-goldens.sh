#!/usr/bin/env bash
# Regenerate the golden images of tests/golden/ from their scene files, on purpose.
# Usage: tools/update-goldens.sh [scene-name ...]   (default: every scene in tests/golden/scenes.txt)
# Needs a build (scripts/build.sh) first. Look at the new images before committing them.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
render="${STEPMAP_BUILD_DIR:-$root/build}/tools/render/stepmap-render"
[ -x "$render" ] || { echo "update-goldens: $render not found: run scripts/build.sh first" >&2; exit 1; }
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d /tmp/stepmap-xdg.XXXXXX)}"
chmod 700 "$XDG_RUNTIME_DIR"
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  mapfile -t names < <(grep -v '^\s*#' "$root/tests/golden/scenes.txt" | grep -v '^\s*$' | sed 's/\.json$//')
fi
for name in "${names[@]}"; do
  scene="$root/tests/data/scenes/$name.json"
  [ -f "$scene" ] || { echo "update-goldens: no scene $scene" >&2; exit 1; }
  STEPMAP_VALIDATION=1 "$render" "$scene" --size 256x256 --out "$root/tests/golden/$name.png"
done
