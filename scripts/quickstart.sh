#!/usr/bin/env bash
# Install what is missing, build, and render the default scene to stepmap-default.png.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
. "$root/scripts/env.sh"
out="${1:-$root/stepmap-default.png}"
"${STEPMAP_BUILD_DIR:-$root/build}/tools/render/stepmap-render" --out "$out" --stats
echo "quickstart: the default scene is in $out"
