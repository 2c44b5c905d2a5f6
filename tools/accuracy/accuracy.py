#!/usr/bin/env python3
"""tools/accuracy: how far stepmap is from the path-traced references, and at what frame time.

For every reference scene (tests/data/references/NAME.json with exr/NAME.exr) and every method
(tools/accuracy/methods.json), renders the scene with stepmap-render at each N, compares it with
the reference (tools/accuracy/metrics.py: relMSE, RMSE, PSNR, mean FLIP over the object's pixels)
and times the same scene, method and N with stepmap-bench (median full-frame ms). Writes the
table as JSON and CSV, and keeps the renders (EXR) for tools/chart.

usage: accuracy.py [--scenes a,b] [--methods m1,m2] [--res 16,24,32,48,64,96,128] [--no-bench | --timing-only]
"""
import argparse
import copy
import csv
import io
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import metrics  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REFS_DEFAULT = os.path.join(ROOT, "tests", "data", "references")
REFS = REFS_DEFAULT
DEFAULT_RES = [16, 24, 32, 48, 64, 96, 128]
COLUMNS = ["scene", "method", "res", "rel_mse", "rmse", "psnr", "mean_flip", "mean_ref", "mean_test", "ratio",
           "frame_ms", "propagate_ms", "pixels", "training"]


PROGRAM = "accuracy"  # fail()'s prefix; auto_res_table.py, which reuses fail and load_json, sets its own


def fail(message):
    print(f"{PROGRAM}: error: {message}", file=sys.stderr)
    sys.exit(1)


def load_json(path, what):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        fail(f"{path}: cannot read the {what}: {e.strerror}")
    except json.JSONDecodeError as e:
        fail(f"{path}: not valid JSON ({what}): {e}")


def load_methods(path, wanted):
    doc = load_json(path, "methods file")
    methods = [m for m in doc.get("methods", []) if m.get("enabled", True)]
    for m in methods:
        if "name" not in m:
            fail(f"{path}: a method has no name")
        unknown = set(m) - {"name", "label", "scene", "render_args", "bench_args", "enabled", "doc", "timing_from",
                            "fitted_scale"}
        if unknown:
            fail(f"{path}: method {m['name']}: unknown key(s) {sorted(unknown)}")
    if wanted:
        names = {m["name"] for m in methods}
        for w in wanted:
            if w not in names:
                fail(f"--methods: no method \"{w}\" in {path} (has: {', '.join(sorted(names))})")
        methods = [m for m in methods if m["name"] in wanted]
    return methods


def reference_scenes(wanted):
    names = sorted(f[:-5] for f in os.listdir(REFS) if f.endswith(".json") and os.path.exists(os.path.join(REFS, "exr", f[:-5] + ".exr")))
    if wanted:
        for w in wanted:
            if w not in names:
                fail(f"--scenes: no reference \"{w}\" (a scene file and exr/{w}.exr in {REFS})")
        names = [n for n in names if n in wanted]
    if not names:
        fail(f"no references found in {REFS}")
    return names


def merge(base, override):
    out = copy.deepcopy(base)
    for k, v in override.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else copy.deepcopy(v)
    return out


def fitted_scale(method):
    """A "fitted_scale" method's radiance scale: calibration.json's "variants" entry that
    fit_calibration.py wrote for it, on the same training scenes as the compiled scales."""
    path = os.path.join(REFS_DEFAULT, "calibration.json")
    record = load_json(path, "calibration record") if os.path.exists(path) else {}
    v = record.get("variants", {}).get(method["name"])
    if v is None:
        fail(f"method {method['name']}: no fitted radiance scale in {path} "
             f"(run tools/accuracy/fit_calibration.py --methods {method['name']})")
    if v.get("scene") != method.get("scene", {}):
        fail(f"method {method['name']}: its scene overrides changed since the fit in {path} "
             f"(rerun tools/accuracy/fit_calibration.py --methods {method['name']})")
    return v["radiance_scale"]


def method_scene(name, method, folder, use_fit=True):
    """The reference scene with the method's overrides, written to `folder` (mesh and .npy paths made absolute).
    A "fitted_scale" method also gets its fitted material.radiance_scale (unless use_fit is False:
    the fit itself renders with the calibration's own scale)."""
    scene = load_json(os.path.join(REFS, name + ".json"), "reference scene")
    scene = merge(scene, method.get("scene", {}))
    if method.get("fitted_scale") and use_fit:
        scene = merge(scene, {"material": {"radiance_scale": fitted_scale(method)}})
    if not scene["mesh"].startswith("procedural:"):
        scene["mesh"] = os.path.normpath(os.path.join(REFS, scene["mesh"]))
    density = scene.get("material", {}).get("density", {})
    if isinstance(density, dict) and isinstance(density.get("file"), str):  # a .npy volume, relative to the scene file
        density["file"] = os.path.normpath(os.path.join(REFS, density["file"]))
    path = os.path.join(folder, f"{name}.{method['name']}.json")
    with open(path, "w") as f:
        json.dump(scene, f)
    return path


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"{' '.join(cmd)} failed: {r.stderr.strip().splitlines()[-1] if r.stderr.strip() else r.returncode}")
    return r


def bench(bench_exe, scene_path, resolutions, method, frames, warmup):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "bench.json")
        run([bench_exe, "--scene", scene_path, "--res", ",".join(map(str, resolutions)), "--frames", str(frames),
             "--warmup", str(warmup), "--json", out] + method.get("bench_args", []))
        rows = load_json(out, "bench output")
    return {r["res"]: r for r in rows}


def main():
    global REFS
    ap = argparse.ArgumentParser(description="stepmap against the path-traced references")
    ap.add_argument("--scenes", help="comma list of reference names (default: all)")
    ap.add_argument("--methods", help="comma list of method names (default: all enabled)")
    ap.add_argument("--methods-file", default=os.path.join(ROOT, "tools", "accuracy", "methods.json"))
    ap.add_argument("--references", default=REFS_DEFAULT, help="folder of reference scenes and exr/ (default tests/data/references)")
    ap.add_argument("--res", default=",".join(map(str, DEFAULT_RES)))
    ap.add_argument("--renders", default=os.path.join(ROOT, "out", "accuracy"), help="where the stepmap renders go")
    ap.add_argument("--json", default=os.path.join(ROOT, "docs", "accuracy", "results.json"))
    ap.add_argument("--csv", default=os.path.join(ROOT, "docs", "accuracy", "results.csv"))
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--update", action="store_true",
                    help="keep the rows of other scenes and methods already in --json, replace those run now")
    ap.add_argument("--no-bench", action="store_true", help="skip the timing (frame_ms left empty)")
    ap.add_argument("--timing-only", action="store_true",
                    help="render nothing: time the scenes and methods again and replace frame_ms / propagate_ms "
                         "in the rows already in --json (after a speed change that leaves the images alone)")
    ap.add_argument("--bench-frames", type=int, default=5)
    ap.add_argument("--bench-warmup", type=int, default=1)
    a = ap.parse_args()
    REFS = os.path.abspath(a.references)
    try:
        resolutions = [int(x) for x in a.res.split(",")]
    except ValueError:
        fail(f"--res: expected a comma list of integers, got \"{a.res}\"")
    render_exe = os.path.join(a.build, "tools", "render", "stepmap-render")
    bench_exe = os.path.join(a.build, "tools", "bench", "stepmap-bench")
    for exe in (render_exe, bench_exe):
        if not os.access(exe, os.X_OK):
            fail(f"{exe}: not built (run scripts/build.sh)")
    os.environ.setdefault("XDG_RUNTIME_DIR", tempfile.mkdtemp())
    methods = load_methods(a.methods_file, a.methods.split(",") if a.methods else None)
    scenes = reference_scenes(a.scenes.split(",") if a.scenes else None)
    calibration = load_json(os.path.join(REFS, "calibration.json"), "calibration record") \
        if os.path.exists(os.path.join(REFS, "calibration.json")) else {"training": []}
    training = set(calibration.get("training", []))

    if a.timing_only and a.no_bench:
        fail("--timing-only and --no-bench together would do nothing")
    if a.timing_only and not os.path.exists(a.json):
        fail(f"--timing-only: {a.json} does not exist yet (run without --timing-only first)")
    names = {m["name"] for m in methods}
    for m in methods:
        if m.get("timing_from") and m["timing_from"] not in names:
            fail(f"method {m['name']}: timing_from \"{m['timing_from']}\" is not among the methods run")
    rows = []
    devices = set()
    with tempfile.TemporaryDirectory() as tmp:
        for name in scenes:
            ref = metrics.read_exr(os.path.join(REFS, "exr", name + ".exr"))
            timings = {}
            # Methods that time themselves first, so that timing_from can reuse their numbers.
            for method in sorted(methods, key=lambda m: bool(m.get("timing_from"))):
                scene_path = method_scene(name, method, tmp)
                if a.no_bench:
                    timing = {}
                elif method.get("timing_from"):
                    timing = timings[method["timing_from"]]
                else:
                    timing = bench(bench_exe, scene_path, resolutions, method, a.bench_frames, a.bench_warmup)
                timings[method["name"]] = timing
                devices.update(t["device"] for t in timing.values() if "device" in t)
                if a.timing_only:
                    for n in resolutions:
                        t = timing.get(n, {})
                        rows.append({"scene": name, "method": method["name"], "res": n,
                                     "frame_ms": t.get("frame_ms"), "propagate_ms": t.get("propagate_ms")})
                        print(f"{name:18s} {method['name']:10s} N={n:4d} frame={t.get('frame_ms')} ms", file=sys.stderr)
                    continue
                folder = os.path.join(a.renders, name)
                os.makedirs(folder, exist_ok=True)
                for n in resolutions:
                    out = os.path.join(folder, f"{method['name']}_N{n}.exr")
                    run([render_exe, scene_path, "--res", str(n), "--out", out] + method.get("render_args", []))
                    img = metrics.read_exr(out)
                    m = metrics.compare(ref, img[..., :3])
                    t = timing.get(n, {})
                    row = {"scene": name, "method": method["name"], "res": n, **m,
                           "frame_ms": t.get("frame_ms"), "propagate_ms": t.get("propagate_ms"),
                           "training": name in training}
                    rows.append(row)
                    print(f"{name:18s} {method['name']:10s} N={n:4d} relMSE={m['rel_mse']:.4f} FLIP={m['mean_flip']:.4f} "
                          f"ratio={m['ratio']:.3f} frame={row['frame_ms'] if row['frame_ms'] is not None else '-'} ms",
                          file=sys.stderr)
    if a.timing_only:
        doc = load_json(a.json, "previous results")
        timed = {(r["scene"], r["method"], r["res"]): r for r in rows}
        for r in doc["rows"]:
            t = timed.pop((r["scene"], r["method"], r["res"]), None)
            if t is not None:
                r["frame_ms"], r["propagate_ms"] = t["frame_ms"], t["propagate_ms"]
        if timed:
            print(f"accuracy: {len(timed)} timed (scene, method, N) have no row in {a.json} (run them without "
                  "--timing-only first); ignored", file=sys.stderr)
        if devices:
            doc["device"] = devices.pop() if len(devices) == 1 else sorted(devices)
        write_results(doc, a.json, a.csv)
        return
    all_methods = [{"name": m["name"], "label": m.get("label", m["name"])} for m in methods]
    if a.update and os.path.exists(a.json):
        old = load_json(a.json, "previous results")
        resolutions = sorted(set(resolutions) | set(old.get("resolutions", [])))
        done = {(r["scene"], r["method"]) for r in rows}
        rows = [r for r in old["rows"] if (r["scene"], r["method"]) not in done] + rows
        for m in old["methods"]:
            if m["name"] not in {x["name"] for x in all_methods}:
                all_methods.append(m)
        order = [m["name"] for m in load_methods(a.methods_file, None)]
        all_methods.sort(key=lambda m: order.index(m["name"]) if m["name"] in order else len(order))
        rows.sort(key=lambda r: (r["scene"], [m["name"] for m in all_methods].index(r["method"]), r["res"]))
    doc = {"methods": all_methods,
           "resolutions": resolutions, "device": devices.pop() if len(devices) == 1 else sorted(devices),
           "metric_notes": "over the reference's object mask; relMSE eps = (0.1 * mean reference)^2; PSNR peak = "
                           "reference max over the mask; FLIP = LDR-FLIP of both images at the reference's display exposure (99th percentile -> 0.9, sRGB), mean over the mask",
           "rows": rows}
    write_results(doc, a.json, a.csv)


def write_results(doc, json_path, csv_path):
    rows = doc["rows"]
    for path in (json_path, csv_path):
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(json_path + ".tmp", "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    os.replace(json_path + ".tmp", json_path)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow(r)
    with open(csv_path + ".tmp", "w") as f:
        f.write(buf.getvalue())
    os.replace(csv_path + ".tmp", csv_path)
    print(f"accuracy: {len(rows)} rows -> {json_path}, {csv_path}", file=sys.stderr)


if __name__ == "__main__":
    main()
