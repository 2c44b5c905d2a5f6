#!/bin/sh
# Re-render every path-traced reference in tests/data/references/ (one at a time, at low CPU
# priority) and rebuild manifest.json from the per-scene sidecars. Needs the Python environment
# (scripts/setup-python.sh) and a built stepmap-render. Takes about 5-10 CPU-minutes per scene.
#   tools/reference/render_all.sh [--spp 4096] [NAME[:SPP]...]
# With no names it renders every scene file there, each at the spp recorded for it in
# manifest.json (else --spp).
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
PY=${PYTHON:-$ROOT/.venv/bin/python}
SPP=4096
if [ "${1:-}" = "--spp" ]; then SPP=$2; shift 2; fi
REFS=$ROOT/tests/data/references
if [ $# -eq 0 ]; then
    set -- $(cd "$REFS" && ls *.json | grep -v -e '^manifest.json$' -e '^calibration.json$' -e '^recorded' | sed 's/\.json$//')
fi
for item in "$@"; do
    name=${item%%:*}
    spp=$SPP
    case $item in *:*) spp=${item#*:} ;; esac
    if [ "$item" = "$name" ] && [ -f "$REFS/manifest.json" ]; then
        recorded=$("$PY" -c "import json,sys; m=json.load(open(sys.argv[1]))['references']; print(m.get(sys.argv[2],{}).get('spp',''))" "$REFS/manifest.json" "$name")
        [ -n "$recorded" ] && spp=$recorded
    fi
    echo "render_all: $name ($spp spp)" >&2
    nice -n 19 "$PY" "$ROOT/tools/reference/render_reference.py" "$REFS/$name.json" \
        --out "$REFS/exr/$name.exr" --spp "$spp"
done
"$PY" "$ROOT/tools/reference/manifest.py" "$REFS"
