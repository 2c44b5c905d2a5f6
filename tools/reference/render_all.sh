#!/bin/sh
# Re-render every path-traced reference in tests/data/references/ (one at a time, at low CPU
# priority) and rebuild manifest.json from the per-scene sidecars. Needs the Python environment
# (scripts/setup-python.sh) and a built stepmap-render.
#   tools/reference/render_all.sh [--spp 4096] [--variant llvm_ad_rgb] [NAME[:SPP]...]
# With no names it renders every scene file there, each at the spp recorded for it in
# manifest.json (else --spp). The default variant, llvm_ad_rgb (Mitsuba's vectorised CPU
# backend, needs Debian's libllvm19, which scripts/setup.sh installs), is about 10x faster than
# scalar_rgb: 4096 spp of a 256x256 back-lit bunny take about 3 minutes on 2 cores.
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
PY=${PYTHON:-$ROOT/.venv/bin/python}
SPP=4096
VARIANT=llvm_ad_rgb
while [ $# -gt 0 ]; do
    case $1 in
        --spp) SPP=$2; shift 2 ;;
        --variant) VARIANT=$2; shift 2 ;;
        *) break ;;
    esac
done
REFS=$ROOT/tests/data/references
if [ $# -eq 0 ]; then
    set -- $(cd "$REFS" && ls *.json | grep -v -e '^manifest.json$' -e '^calibration.json$' -e '^stability_recorded.json$' | sed 's/\.json$//')
fi
# A private copy of stepmap-render, so that rebuilding the tree while the references render
# (they take a while) cannot swap the binary under them.
BIN=$(mktemp -d)
trap 'rm -rf "$BIN"' EXIT
cp "$ROOT/build/tools/render/stepmap-render" "$BIN/"
for item in "$@"; do
    name=${item%%:*}
    spp=$SPP
    case $item in *:*) spp=${item#*:} ;; esac
    if [ "$item" = "$name" ] && [ -f "$REFS/manifest.json" ]; then
        recorded=$("$PY" -c "import json,sys; m=json.load(open(sys.argv[1]))['references']; print(m.get(sys.argv[2],{}).get('spp',''))" "$REFS/manifest.json" "$name")
        [ -n "$recorded" ] && spp=$recorded
    fi
    # Passes of at most 256 samples each: the vectorised backend holds a whole pass in memory.
    passes=$(( spp / 256 )); [ "$passes" -lt 8 ] && passes=8
    echo "render_all: $name ($spp spp, $passes passes, $VARIANT)" >&2
    nice -n 19 "$PY" "$ROOT/tools/reference/render_reference.py" "$REFS/$name.json" \
        --out "$REFS/exr/$name.exr" --spp "$spp" --passes "$passes" --variant "$VARIANT" \
        --stepmap-render "$BIN/stepmap-render"
done
"$PY" "$ROOT/tools/reference/manifest.py" "$REFS"
