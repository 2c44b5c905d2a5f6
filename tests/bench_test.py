#!/usr/bin/env python3
"""End-to-end checks of stepmap-bench (the timing harness), run by CTest as `bench_cli`:
- a small run writes JSON and CSV with one row per (model, N) and every field docs/benchmarks.md names
  (model, res, dims, fps, frame_ms, one <pass>_ms per pass, dijkstra_ms, ratio = propagate/dijkstra);
  the step map equals the CPU Dijkstra on that grid (w_max_rel_diff); progress lines go to stderr;
- --deform makes the deform pass run (its column is filled) while static frames run only the readback;
- draw_lighting says how the draw was lit: per pixel by default, per vertex with --vertex-lighting on
  (rows named model/vertex-lit); a bad mode exits 2;
- lit_triangles says how many triangles voxelize and light read: all of them by default, fewer with
  --lit-mesh simplified (rows named model/simplified); a bad mode exits 2;
  draw_triangles is the whole mesh by default and fewer with --draw-mesh simplified (rows named
  model/draw-simplified); a bad mode exits 2; draw_pixels counts the pixels the draw covered
  (at most the image's);
- the second table's kinds of frame skip what did not change: a static frame runs only the
  readback, a camera-only frame no voxelize or propagate, a light-only frame no voxelize;
- --res auto rows take the N docs/accuracy/auto_res.json gives and say why (res_choice);
  --budget-ms with a fixed N, or a budget nothing fits, is an error;
- the full frames are also timed on two devices in turn (alternate-frame rendering: afr_devices,
  afr_frame_ms, afr_fps, in the JSON and the CSV); --devices 1 turns that off, 3 uses three, 0 or a
  word is an error;
- bad input (a missing or broken mesh, N below 2, bad size, an output folder that does not exist)
  gives exit status 1 and one `error:` line, and writes no output file.
Timings are never asserted: speed stays out of the test suite.
usage: bench_test.py path/to/stepmap-bench
"""
import csv
import json
import os
import re
import sys
import tempfile

import cli_common
from cli_common import ROOT, check, error_lines

PASSES = ["deform", "voxelize", "light", "propagate", "fluence", "radiance", "shade", "draw"]


def run(bench, args):
    return cli_common.run(bench, args, timeout=600)


def main():
    bench = sys.argv[1]
    tmp = tempfile.mkdtemp(prefix="stepmap-bench-test.")
    js, cs = os.path.join(tmp, "rows.json"), os.path.join(tmp, "rows.csv")
    r = run(bench, ["--models", "sphere,torus", "--res", "8,12", "--frames", "2", "--warmup", "1", "--size", "64x48",
                    "--json", js, "--csv", cs])
    check("a small run succeeds", r.returncode == 0, r.stderr)
    check("progress lines on stderr", r.stderr.count("sphere N=") >= 2 and "torus N=12" in r.stderr, r.stderr)
    rows = json.load(open(js)) if os.path.exists(js) else []
    check("one JSON row per (model, N)", [(x["model"], x["res"]) for x in rows] ==
          [("sphere", 8), ("sphere", 12), ("torus", 8), ("torus", 12)], str([(x.get("model"), x.get("res")) for x in rows]))
    for row in rows:
        name = f'{row["model"]} N={row["res"]}'
        missing = [k for k in ["model", "res", "dims", "fps", "frame_ms", "dijkstra_ms", "ratio"] + [p + "_ms" for p in PASSES]
                   if k not in row]
        check(f"{name}: every field", not missing, f"missing {missing}")
        if missing:
            continue
        check(f"{name}: dims are 3 positive integers", len(row["dims"]) == 3 and all(int(d) > 2 for d in row["dims"]), row["dims"])
        check(f"{name}: ratio = propagate_ms / dijkstra_ms",
              row["dijkstra_ms"] > 0 and abs(row["ratio"] - row["propagate_ms"] / row["dijkstra_ms"]) <= 1e-6 * row["ratio"],
              f'{row["ratio"]} vs {row["propagate_ms"]} / {row["dijkstra_ms"]}')
        check(f"{name}: fps = 1000 / frame_ms", abs(row["fps"] * row["frame_ms"] - 1000.0) < 1e-3, f'{row["fps"]} {row["frame_ms"]}')
        # frame_ms from untimed frames; timed_frame_ms from the frames between them that time
        # their passes: each of those frames holds each of its passes, so their medians do too.
        timed, outside = row.get("timed_frame_ms", "missing"), row.get("outside_passes_ms")
        longest = max(row[p + "_ms"] or 0 for p in PASSES)
        check(f"{name}: timed_frame_ms holds every pass", isinstance(timed, float) and outside is not None and
              0 < longest <= timed, f"timed {timed}, longest pass {longest}, outside {outside}")
        for p in PASSES:
            med, low = row[p + "_ms"], row.get(p + "_ms_min", "missing")
            check(f"{name}: {p}_ms_min is the fastest frame, at most the median",
                  (med is None and low is None) or (med is not None and low is not None and 0 <= low <= med), f"{low} vs {med}")
        check(f"{name}: no deform pass for a static mesh", row["deform_ms"] is None, row["deform_ms"])
        check(f"{name}: the step map equals Dijkstra", row.get("w_max_rel_diff", 1) <= 1e-4, row.get("w_max_rel_diff"))
        check(f"{name}: static frames run only the readback", row.get("steady_passes") == "readback", row.get("steady_passes"))
        view, light = row.get("view_passes", "").split("+"), row.get("light_passes", "").split("+")
        check(f"{name}: camera-only frames run no voxelize or propagate", "draw" in view and "voxelize" not in view
              and "propagate" not in view, row.get("view_passes"))
        check(f"{name}: light-only frames propagate again but do not voxelize", "propagate" in light and "voxelize" not in light,
              row.get("light_passes"))
        # Alternate-frame rendering (--devices, 2 by default): the same full frames on two devices
        # in turn, as ms per frame and FPS.
        afr_ms, afr_fps = row.get("afr_frame_ms"), row.get("afr_fps")
        check(f"{name}: by default the full frames are timed on two devices in turn too", row.get("afr_devices") == 2 and
              isinstance(afr_ms, float) and afr_ms > 0 and abs(afr_fps * afr_ms - 1000.0) < 1e-3, f"{afr_ms} {afr_fps}")
    with open(cs) as f:
        csv_rows = list(csv.DictReader(f))
    check("CSV has the same rows", [(x["model"], int(x["res"])) for x in csv_rows] == [(x["model"], x["res"]) for x in rows])
    check("CSV has the alternate-frame columns", all(float(x["afr_frame_ms"]) > 0 and float(x["afr_fps"]) > 0 for x in csv_rows),
          str([(x.get("afr_frame_ms"), x.get("afr_fps")) for x in csv_rows]))

    # --devices 1 times one device only; 3 takes the frames on three; out of range or not a number is an error.
    for devices in (1, 3):
        r = run(bench, ["--models", "torus", "--res", "8", "--frames", "3", "--warmup", "1", "--size", "64x48", "--deform",
                        "--devices", str(devices), "--json", js])
        rows = json.load(open(js)) if r.returncode == 0 else []
        timed = (lambda x: x.get("afr_frame_ms") is None and x.get("afr_fps") is None) if devices == 1 else \
            (lambda x: (x.get("afr_frame_ms") or 0) > 0)
        check(f"--devices {devices}: afr_devices {devices}", len(rows) == 1 and rows[0].get("afr_devices") == devices
              and timed(rows[0]), r.stderr + str(rows))
    r = run(bench, ["--models", "torus", "--devices", "0", "--json", out_devices := os.path.join(tmp, "devices.json")])
    check("--devices 0: one error, no output", r.returncode == 1 and len(error_lines(r.stderr)) == 1 and
          "device count from 1 to 8" in r.stderr and not os.path.exists(out_devices), r.stderr)
    r = run(bench, ["--models", "torus", "--devices", "two"])
    check("--devices not a number exits 2", r.returncode == 2 and "is not an integer" in r.stderr, r.stderr)

    r = run(bench, ["--models", "sphere", "--res", "8", "--frames", "2", "--warmup", "1", "--size", "64x48", "--deform", "--json", js])
    rows = json.load(open(js)) if r.returncode == 0 else []
    check("--deform runs the deform pass every full frame", len(rows) == 1 and (rows[0]["deform_ms"] or 0) > 0, r.stderr)

    # --vertex-lighting: the rows say how the draw was lit (pixel by default) and are named for it.
    check("the default draw is lit per pixel", len(rows) == 1 and rows[0].get("draw_lighting") == "pixel",
          str(rows[0].get("draw_lighting")) if rows else "no row")
    r = run(bench, ["--models", "sphere", "--res", "8", "--frames", "1", "--warmup", "0", "--size", "64x48",
                    "--vertex-lighting", "on", "--json", js])
    rows = json.load(open(js)) if r.returncode == 0 else []
    check("--vertex-lighting on: a sphere/vertex-lit row lit per vertex", len(rows) == 1 and rows[0]["model"] == "sphere/vertex-lit"
          and rows[0].get("draw_lighting") == "vertex", r.stderr + str(rows))
    r = run(bench, ["--models", "sphere", "--vertex-lighting", "maybe"])
    check("--vertex-lighting with a bad mode exits 2", r.returncode == 2 and "expected off, on or auto" in r.stderr, r.stderr)

    # --lit-mesh: lit_triangles is the whole mesh by default, fewer for a simplified copy.
    r = run(bench, ["--models", "sphere", "--res", "8", "--frames", "1", "--warmup", "0", "--size", "64x48", "--json", js])
    rows = json.load(open(js)) if r.returncode == 0 else []
    check("by default voxelize and light read every triangle", len(rows) == 1 and rows[0].get("lit_triangles") == rows[0]["triangles"],
          r.stderr + str(rows))
    check("draw_pixels: the draw covered some of the 64x48 image's pixels, at most all",
          len(rows) == 1 and 0 < rows[0].get("draw_pixels", 0) <= 64 * 48, r.stderr + str(rows))
    check("by default the draw rasterizes every triangle", len(rows) == 1 and rows[0].get("draw_triangles") == rows[0]["triangles"],
          r.stderr + str(rows))
    # Simplified, fewer: --lit-mesh (lit_triangles, rows model/simplified) and --draw-mesh
    # (draw_triangles, rows model/draw-simplified); a bad mode exits 2.
    for option, suffix, field, what in [("--lit-mesh", "simplified", "lit_triangles", "reads"),
                                        ("--draw-mesh", "draw-simplified", "draw_triangles", "draws")]:
        r = run(bench, ["--models", "sphere", "--res", "8", "--frames", "1", "--warmup", "0", "--size", "64x48",
                        option, "simplified", "--json", js])
        rows = json.load(open(js)) if r.returncode == 0 else []
        check(f"{option} simplified: a sphere/{suffix} row that {what} fewer triangles",
              len(rows) == 1 and rows[0]["model"] == f"sphere/{suffix}" and 0 < rows[0].get(field, 0) < rows[0]["triangles"],
              r.stderr + str(rows))
        r = run(bench, ["--models", "sphere", option, "half"])
        check(f"{option} with a bad mode exits 2", r.returncode == 2 and "expected full, simplified or auto" in r.stderr, r.stderr)

    # --res auto: the table's N for the row's scene kind and method, with the reason in the JSON.
    r = run(bench, ["--models", "sphere", "--res", "auto,8", "--frames", "1", "--warmup", "0", "--size", "64x48", "--json", js])
    rows = json.load(open(js)) if r.returncode == 0 else []
    m = re.search(r"for a (\w+)-lit, (\w+), (\w+) scene \(method (\w+)", rows[0].get("res_choice") or "") if rows else None
    table = json.load(open(os.path.join(ROOT, "docs", "accuracy", "auto_res.json")))
    row = next((x for x in table["rows"] if m and x["method"] == m.group(4) and x["kind"] == "/".join(m.groups()[:3])), None)
    check("--res auto: the table's N, and why", len(rows) == 2 and row is not None and rows[0]["res"] == row["chosen_res"]
          and rows[1]["res"] == 8 and rows[1]["res_choice"] is None and "accuracy: N=" in r.stderr, r.stderr)
    r = run(bench, ["--models", "sphere", "--res", "16", "--budget-ms", "10"])
    check("--budget-ms with a fixed N exits 2", r.returncode == 2 and "--budget-ms chooses N itself" in r.stderr, r.stderr)
    r = run(bench, ["--models", "sphere", "--budget-ms", "0.001", "--size", "64x48"])
    errors = error_lines(r.stderr)
    check("--budget-ms nothing fits: one error", r.returncode == 1 and len(errors) == 1 and "no resolution fits" in errors[0],
          r.stderr)
    r = run(bench, ["--models", "sphere", "--budget-ms", "fast"])
    check("--budget-ms not a number: one error", r.returncode == 1 and "--budget-ms: expected a frame time" in r.stderr, r.stderr)

    fl = os.path.join(tmp, "fluence.json")
    r = run(bench, ["--models", "sphere", "--res", "12", "--frames", "2", "--warmup", "1", "--size", "64x48", "--devices", "1",
                    "--propagation", "fluence", "--json", fl])
    rows = json.load(open(fl)) if r.returncode == 0 and os.path.exists(fl) else []
    row = rows[0] if rows else {}
    check("--propagation fluence: the fluence pass timed instead of light, propagate and radiance",
          r.returncode == 0 and row.get("model") == "sphere/fluence" and (row.get("fluence_ms") or 0) > 0
          and all(row.get(p + "_ms") is None for p in ["light", "propagate", "radiance"]) and "propagation_rounds" in row,
          r.stderr + str(row))
    r = run(bench, ["--models", "sphere", "--propagation", "softmin"])
    check("--propagation with an unknown method exits 2", r.returncode == 2 and "--propagation: expected exact or fluence" in r.stderr,
          r.stderr)

    out = os.path.join(tmp, "bad.json")
    bad = [
        ("missing mesh", ["--models", os.path.join(tmp, "absent.glb")], "no such file"),
        ("broken mesh", ["--models", os.path.join(ROOT, "tests", "data", "bad", "nan_position.gltf")], "is not finite"),
        ("N below 2", ["--models", "sphere", "--res", "1"], "at least 2"),
        ("zero image size", ["--models", "sphere", "--size", "0x5"], "width and height"),
        ("missing output folder", ["--models", "sphere", "--res", "8", "--json", os.path.join(tmp, "no", "x.json")],
         "does not exist"),
    ]
    for name, args, text in bad:
        target = args[-1] if args[-2] == "--json" else out
        r = run(bench, args + ["--frames", "1", "--warmup", "0"] + ([] if "--json" in args else ["--json", out]))
        errors = error_lines(r.stderr)
        check(f"bad input: {name}", r.returncode == 1 and len(errors) == 1 and text in errors[0] and not os.path.exists(target),
              f"exit {r.returncode}, stderr {r.stderr.strip()!r}")
    return cli_common.summary()


if __name__ == "__main__":
    sys.exit(main())
