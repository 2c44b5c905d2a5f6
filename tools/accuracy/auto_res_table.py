#!/usr/bin/env python3
"""tools/accuracy/auto_res_table.py: the table --res auto chooses N from.

Reads the accuracy results (docs/accuracy/results.json, written by accuracy.py) and, for every
method and every kind of scene that --res auto tells apart (light from the back, the side or the
front of the view; a thin or a bulky object; a homogeneous or a heterogeneous medium), writes the
mean FLIP per N over the reference scenes of that kind, the best N, and the smallest N whose mean
FLIP is within the tolerance (relative, default 5 %) of the best. The kind of each reference
scene is the one stepmap-render itself sees (`stepmap-render SCENE --scene-kind`), so the
programs and this table can never disagree about it. A kind with no reference scene takes the
scenes of the nearest kind that has some (shape first, then light, then medium), and says so.

Writes docs/accuracy/auto_res.json (compiled into the programs at build time: rebuild after
regenerating) and docs/accuracy/auto_res.md (the same, for reading).

usage: auto_res_table.py [--results FILE] [--render PATH] [--tolerance 0.05] [--out FILE] [--md FILE]
"""
import argparse
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import accuracy  # noqa: E402
from accuracy import fail, load_json  # noqa: E402

accuracy.PROGRAM = "auto_res_table"
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REFS = os.path.join(ROOT, "tests", "data", "references")
LIGHTS = ["back", "side", "front"]
SHAPES = ["bulky", "thin"]
MEDIA = ["homogeneous", "heterogeneous"]
# Which attributes a kind keeps while it is widened to find reference scenes, in order.
WIDENINGS = [("light", "shape", "medium"), ("light", "shape"), ("shape", "medium"), ("shape",),
             ("light", "medium"), ("light",), ("medium",), ()]


def method_definition(m):
    """calibration / propagation / temperature a method's scene overrides ask for."""
    scene = m.get("scene", {})
    prop = scene.get("propagation", {})
    d = {"name": m["name"], "calibration": scene.get("material", {}).get("calibration", "paper"),
         "propagation": prop.get("method", "exact"), "temperature": float(prop.get("temperature", 0.0))}
    if d["propagation"] == "fluence":
        # The near-surface terms, named as stepmap's fluenceTermsName names them.
        on = [name for key, name in (("unscattered", "unscattered"), ("single_scattering", "single"),
                                     ("directional_exit", "exit")) if prop.get(key, True)]
        d["fluence_terms"] = "all" if len(on) == 3 else ("none" if not on else ",".join(on))
    return d


def scene_kind(render, name):
    path = os.path.join(REFS, name + ".json")
    if not os.path.exists(path):
        fail(f"{path}: the reference scene of results row {name!r} is missing")
    r = subprocess.run([render, path, "--scene-kind"], capture_output=True, text=True)
    if r.returncode != 0 or not r.stdout.split():
        fail(f"{render} {path} --scene-kind failed: {r.stderr.strip()}")
    kind = r.stdout.split()[0]
    parts = kind.split("/")
    if len(parts) != 3 or parts[0] not in LIGHTS or parts[1] not in SHAPES or parts[2] not in MEDIA:
        fail(f"{render} printed an unknown kind {kind!r} for {name}")
    return dict(zip(("light", "shape", "medium"), parts)), kind


def describe(kind):
    return f"{kind['light']}-lit, {kind['shape']}, {kind['medium']}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--results", default=os.path.join(ROOT, "docs", "accuracy", "results.json"))
    ap.add_argument("--methods", default=os.path.join(ROOT, "tools", "accuracy", "methods.json"))
    ap.add_argument("--render", default=os.path.join(ROOT, "build", "tools", "render", "stepmap-render"))
    ap.add_argument("--tolerance", type=float, default=0.05,
                    help="relative: an N is good enough when its mean FLIP is at most (1 + tolerance) x the best")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "accuracy", "auto_res.json"))
    ap.add_argument("--md", default=os.path.join(ROOT, "docs", "accuracy", "auto_res.md"))
    a = ap.parse_args()
    if not (a.tolerance >= 0.0):
        fail(f"--tolerance {a.tolerance}: must be >= 0")
    if not os.access(a.render, os.X_OK):
        fail(f"{a.render}: stepmap-render not found (build first, or give --render)")

    results = load_json(a.results, "accuracy results")
    rows = results.get("rows", [])
    if not rows:
        fail(f"{a.results}: no rows")
    methods_doc = load_json(a.methods, "methods file")
    measured = sorted({r["method"] for r in rows}, key=[r["method"] for r in rows].index)
    known = {m["name"]: m for m in methods_doc.get("methods", [])}
    for name in measured:
        if name not in known:
            fail(f"{a.results}: method {name!r} is not in {a.methods}")
    methods = [method_definition(known[n]) for n in measured]

    flip = {}  # (method, scene) -> {N: mean FLIP}
    for r in rows:
        flip.setdefault((r["method"], r["scene"]), {})[int(r["res"])] = float(r["mean_flip"])
    scenes = sorted({r["scene"] for r in rows})
    kinds, keys = {}, {}
    for s in scenes:
        kinds[s], keys[s] = scene_kind(a.render, s)

    out_rows = []
    for m in methods:
        for light in LIGHTS:
            for shape in SHAPES:
                for medium in MEDIA:
                    want = {"light": light, "shape": shape, "medium": medium}
                    for keep in WIDENINGS:
                        chosen = [s for s in scenes if (m["name"], s) in flip and all(kinds[s][k] == want[k] for k in keep)]
                        if chosen:
                            break
                    if not chosen:
                        fail(f"method {m['name']} has no results at all")
                    if len(keep) == 3:
                        basis = "exact"
                    else:
                        dropped = [k for k in ("light", "shape", "medium") if k not in keep]
                        basis = (f"no {describe(want)} reference; widened to any {' and '.join(dropped)}")
                    common = sorted(set.intersection(*(set(flip[(m["name"], s)]) for s in chosen)))
                    means = [sum(flip[(m["name"], s)][n] for s in chosen) / len(chosen) for n in common]
                    best = min(means)
                    best_n = common[means.index(best)]
                    limit = best * (1.0 + a.tolerance)
                    chosen_n = next(n for n, v in zip(common, means) if v <= limit)
                    out_rows.append({"method": m["name"], "kind": f"{light}/{shape}/{medium}", "scenes": chosen,
                                     "basis": basis, "resolutions": common,
                                     "mean_flip": [round(v, 6) for v in means],
                                     "best_res": best_n, "chosen_res": chosen_n})

    table = {
        "_doc": "Written by tools/accuracy/auto_res_table.py from the accuracy results; do not edit. Per method and "
                "kind of scene: the mean FLIP per N over the reference scenes of that kind, the best N and "
                "chosen_res, the smallest N within the tolerance (relative) of the best. The programs recompute "
                "chosen_res from these figures (engine/render/auto_res.cpp) and a test checks that the two agree.",
        "source": os.path.relpath(a.results, ROOT) + " (" + str(results.get("device", "device not recorded")) + ")",
        "tolerance": a.tolerance,
        "metric": "mean FLIP over the object's pixels (docs/accuracy.md)",
        "methods": methods,
        "scenes": keys,
        "rows": out_rows,
    }
    text = json.dumps(table, indent=1) + "\n"
    if "@" in text or ")stepmap_table" in text:
        fail("the table holds a character sequence the build's embedding cannot take ('@' or ')stepmap_table')")
    with open(a.out + ".tmp", "w") as f:
        f.write(text)
    os.replace(a.out + ".tmp", a.out)

    md = ["<!-- Written by tools/accuracy/auto_res_table.py from " + table["source"] + "; do not edit. -->", "",
          "# The --res auto table", "",
          f"Per method and kind of scene: the smallest N whose mean FLIP is within {a.tolerance * 100:g} % of the "
          "best N's (mean over the reference scenes of that kind). See docs/accuracy.md for the metric and "
          "README.md (`--res auto`) for how a scene's kind is found.", "",
          "Reference scenes and their kinds: " + ", ".join(f"{s} ({keys[s]})" for s in scenes) + ".", "",
          "| method | kind | scenes | mean FLIP per N | best N | chosen N |", "|---|---|---|---|---|---|"]
    for r in out_rows:
        figures = ", ".join(f"{n}: {v:.3f}" for n, v in zip(r["resolutions"], r["mean_flip"]))
        note = "" if r["basis"] == "exact" else f" ({r['basis']})"
        md.append(f"| {r['method']} | {r['kind']} | {', '.join(r['scenes'])}{note} | {figures} | {r['best_res']} | "
                  f"{r['chosen_res']} |")
    with open(a.md + ".tmp", "w") as f:
        f.write("\n".join(md) + "\n")
    os.replace(a.md + ".tmp", a.md)
    print(f"auto_res_table: wrote {os.path.relpath(a.out, ROOT)} and {os.path.relpath(a.md, ROOT)} "
          f"({len(out_rows)} rows, {len(scenes)} scenes, {len(methods)} methods)")


if __name__ == "__main__":
    main()
