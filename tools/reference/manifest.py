#!/usr/bin/env python3
"""Collect the per-reference sidecars (exr/NAME.json) into manifest.json: spp, render time,
noise estimate and mean radiance of every committed reference."""
import glob
import json
import os
import sys

folder = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "../../tests/data/references")
entries = {}
for path in sorted(glob.glob(os.path.join(folder, "exr", "*.json"))):
    with open(path) as f:
        meta = json.load(f)
    name = os.path.basename(path)[:-5]
    meta["image"] = f"exr/{name}.exr"
    entries[name] = meta
tmp = os.path.join(folder, "manifest.json.tmp")
with open(tmp, "w") as f:
    json.dump({"references": entries}, f, indent=2)
    f.write("\n")
os.replace(tmp, os.path.join(folder, "manifest.json"))
print(f"manifest: {len(entries)} references")
