#!/usr/bin/env python3
"""Soak stepmap-viewer: hundreds to thousands of live scene changes in one run, and what is alive
sampled every frame, to show that nothing grows.

    python3 tools/soak/soak.py --viewer build/samples/stepmap-viewer --cycles 6
    python3 tools/soak/soak.py --viewer ... --cycles 200 --frames-between 3 --size 160x120
    python3 tools/soak/soak.py --viewer ... --windowed --procedural-only --cycles 3

One cycle starts and ends on the first scene (the torus at N = 16, exact propagation, paper
calibration, uniform density, one directional light, the twist deformer, grey) and in between
goes through every model the viewer lists (torus, sphere, box, plate and, with the assets, the
Stanford bunny, dragon and buddha, CesiumMan, the morph sphere) and, spread over the models,
every live change: N (16 to 128 and auto), propagation (exact, softmin, multi, fluence),
calibration, density kind, lights added and removed, deformers, rgb on and off, the device count
(two devices taking the frames in turn, then one again), with frames rendered between
changes. --windowed soaks the window under Xvfb instead of --headless and starts each cycle with
the window's own changes (resizes, vsync off and on, the panel hidden and shown, a minimise).
stepmap-viewer --soak-report writes one JSON line a frame (the live Vulkan objects by kind, the
device memory the engine allocated, VK_EXT_memory_budget's usage where the device has it,
resident memory and its parts, the C heap, open file descriptors, validation messages, frame
times, the pipelines made so far and, windowed, the window's size, present mode and minimises).

Cycle 0 is the warm-up (every model loaded and cached once); from cycle 1 on, at each cycle's end,
back on the first scene:
  - the live Vulkan objects, kind by kind, and the engine's device memory equal cycle 1's exactly
    (the same scene makes the same objects: any difference is a leak or a stale object);
  - open file descriptors equal cycle 1's;
  - resident memory is within --rss-bound-mib of cycle 1's (the allocator may keep freed pages),
    plus --driver-bytes-per-frame for each frame rendered since (what the driver keeps of it);
  - windowed: the window is back at its first size and present mode, minimised once more, and
    the driver holds as many allocations for Dear ImGui's own Vulkan objects as at cycle 1;
  - no validation message at any frame (the viewer also exits 1 on one);
  - the first scene's median frame time at the last cycle is within --time-ratio of cycle 1's (a
    gross-slowdown check only: the machine may be shared; the figures are reported).
Exit 0 when all hold, 1 with one line per failed bound otherwise, 2 on bad usage.
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

# The first scene's settings, as the viewer starts with --model torus --res 16.
BASE_RES = 16
SETTLE_FRAMES = 6  # frames of the first scene at each cycle's end (the frame-time sample)

# The live changes: groups of script actions (--frames-between frames after each), each group
# ending where it began ("key R" puts the camera and the lights back). Spread over the models
# round robin, so every model sees each group over the cycles.
CHANGES = [
    ["res 24", "res 32", "res 64", "res 128", f"res {BASE_RES}"],
    ["light add point", "light intensity 2", "light colour 1 0.8 0.6", "light add spot", "light cone 40 10",
     "light remove", "light remove", "key L", "key R"],
    ["propagation softmin 0.05", "propagation multi 2", "propagation fluence", "propagation exact"],
    ["calibration paper_scaled", "transmittance 0.3", "calibration diffusion", "colour 0.8 0.9 1",
     "calibration paper", "transmittance 0.5", "colour 1 0.9 0.75", "drag 40 0", "key R"],
    ["density core", "density veins", "density shell", "density uniform"],
    ["res auto", f"res {BASE_RES}", "key L", "scroll 1", "key R"],
    ["rgb on", "sigma_s 120 140 160", "sigma_a 3 4 5", "sigma_a 4", "rgb off", "sigma_s 140"],
    ["key D", "key D", "key D", "key D", "key D"],  # deformers round; the checker sees where it ends
    ["light angles 120 30", "light intensity 0.5", "light orbit on", "light orbit off", "key L", "key R"],
    # The frames from here on two devices taking them in turn, then one again (on lavapipe, which
    # has one physical device, two logical devices on it, each its own threads; the window makes its
    # own context, swapchain and Dear ImGui backend again each time).
    ["devices 2", "propagation softmin 0.05", "propagation exact", "devices 1"],
]
# Models whose renderers are slow to rebuild on lavapipe (a million triangles): one change each.
HEAVY = {"dragon", "buddha"}
# --windowed: the window's changes, once a cycle at its start on the first scene, ending where they
# began (the first size, vsync on): resizes (a new swapchain each, and a new renderer image once
# the size has held for 0.3 s), vsync off and on again (a new swapchain in another present mode),
# the panel hidden and shown, and a minimise (no frame presented while it lasts). The rest of the
# cycle follows, so the renderer image is back at the window's size long before the cycle's end.
def window_changes(width, height):
    return [f"resize {width * 3 // 2} {height * 3 // 2}", "key V", "minimise 300", f"resize {width} {height + 40}",
            "key tab", "key V", "key tab", f"resize {width} {height}"]


def model_names(viewer, env):
    """The models the viewer lists, in its M-key order (its error for an unknown --model names them)."""
    out = subprocess.run([viewer, "--headless", "--model", "no-such-model", "--frames", "1"],
                         capture_output=True, text=True, env=env)
    marker = "available: "
    line = out.stderr.strip().splitlines()[-1] if out.stderr.strip() else ""
    if marker not in line:
        sys.exit(f"soak: cannot list the viewer's models: {out.stderr.strip()}")
    return line.split(marker, 1)[1].split(", ")


def make_script(models, cycles, between, window=None):
    """The script ("FRAME:ACTION" per line), the total frame count and each cycle's settle frames.
    `window`: the window's (width, height) for a windowed soak, else None."""
    usable = [m for m in models if m not in ("mesh", "scene")]
    if usable[0] != "torus":
        sys.exit(f"soak: expected the torus first among the models, got {usable}")
    lines, frame, settles, change = [], 0, [], 0

    def act(action):
        nonlocal frame
        lines.append(f"{frame}:{action}")
        frame += between

    for _ in range(cycles):
        if window:
            for a in window_changes(*window):
                act(a)
        for i, model in enumerate(usable):
            if i > 0:
                act("key M")
            for _ in range(1 if model in HEAVY else 2 if i > 0 else 3):
                steps = CHANGES[change % len(CHANGES)]
                change += 1
                # A deformer round on a mesh without an animation comes back in four presses
                # (the fifth kind is skipped): keep the fifth only for the glTF animations.
                if steps[0] == "key D" and model not in ("cesium_man", "morph_sphere"):
                    steps = steps[:4]
                for a in steps:
                    act(a)
        # Back to the torus and the first scene.
        act("key M")
        settles.append(list(range(frame, frame + SETTLE_FRAMES)))
        frame += SETTLE_FRAMES
    return "\n".join(lines) + "\n", frame, settles, len(lines)


def figures(sample):
    u = sample["usage"]
    return {"objects": u["objects"], "device_bytes": u["device_bytes"], "rss_bytes": u["rss_bytes"],
            "rss_file_bytes": u.get("rss_file_bytes"), "heap_in_use_bytes": u.get("heap_in_use_bytes"),
            "heap_free_bytes": u.get("heap_free_bytes"), "fds": u["fds"],
            "budget_usage_bytes": u.get("budget_usage_bytes"),
            "imgui_driver_allocations": sample.get("window", {}).get("imgui_driver_allocations")}


def mib(b):
    return f"{b / 2**20:.1f} MiB"


def check(samples, settles, args):
    """The failed bounds (empty when all hold) and a summary of the figures."""
    by_frame = {s["frame"]: s for s in samples}
    failures = []
    validation = max((s["validation"] for s in samples), default=0)
    if validation:
        failures.append(f"{validation} validation message(s)")
    ends = []
    for c, frames in enumerate(settles):
        last = by_frame.get(frames[-1])
        if last is None:
            failures.append(f"cycle {c}: no sample at frame {frames[-1]}")
            return failures, {}
        ends.append(last)
        base = (last["model"], last["n"], last["propagation"], last["calibration"], last["density"], last["lights"],
                last["rgb"])
        if base != ("torus", BASE_RES, "exact", "paper", "uniform", 1, False):
            failures.append(f"cycle {c}: the script did not come back to the first scene: {base}")
        if args.windowed:
            w = last.get("window", {})
            first_mode = samples[0]["window"]["present_mode"]  # vsync on: FIFO
            if (w.get("width"), w.get("height"), w.get("present_mode")) != (*window_size(args), first_mode):
                failures.append(f"cycle {c}: the window did not come back to its first size and vsync: {w}")
            if w.get("minimised") != c + 1:
                failures.append(f"cycle {c}: the window was minimised {w.get('minimised')} times, not {c + 1}")
    peak = max(samples, key=lambda s: s["usage"]["objects_total"])
    summary = {"frames": len(samples), "cycles": len(settles), "peak_objects_total": peak["usage"]["objects_total"],
               "peak_objects_frame": peak["frame"], "peak_device_bytes": max(s["usage"]["device_bytes"] for s in samples),
               "peak_rss_bytes": max(s["usage"]["rss_bytes"] for s in samples)}
    summary["cycle_ends"] = [figures(e) for e in ends]
    if len(ends) < 3:
        failures.append(f"{len(ends)} cycles: at least 3 are needed (a warm-up, a reference, a last)")
        return failures, summary
    ref = ends[1]
    for c, e in enumerate(ends[2:], start=2):
        ro, eo = ref["usage"]["objects"], e["usage"]["objects"]
        grown = {k: (ro[k], eo[k]) for k in ro if eo.get(k) != ro[k]}
        if grown:
            failures.append(f"cycle {c}: live objects differ from cycle 1's: " +
                            ", ".join(f"{k} {a} -> {b}" for k, (a, b) in grown.items()))
        if e["usage"]["device_bytes"] != ref["usage"]["device_bytes"]:
            failures.append(f"cycle {c}: engine device memory {ref['usage']['device_bytes']} -> "
                            f"{e['usage']['device_bytes']} bytes")
        ri, ei = (x.get("window", {}).get("imgui_driver_allocations") for x in (ref, e))
        if ri != ei:
            failures.append(f"cycle {c}: the driver's allocations for Dear ImGui's objects {ri} -> {ei}")
        if e["usage"]["fds"] != ref["usage"]["fds"]:
            failures.append(f"cycle {c}: open file descriptors {ref['usage']['fds']} -> {e['usage']['fds']}")
    rss_growth = ends[-1]["usage"]["rss_bytes"] - ref["usage"]["rss_bytes"]
    summary["rss_growth_bytes"] = rss_growth
    # What the driver keeps of every frame it rendered (see --driver-bytes-per-frame), for the frames
    # from cycle 1's end to the last cycle's.
    frames = ends[-1]["frame"] - ref["frame"]
    summary["frames_after_cycle_1"] = frames
    summary["pipelines_created_after_cycle_1"] = (ends[-1]["usage"].get("pipelines_created", 0) -
                                                  ref["usage"].get("pipelines_created", 0))
    summary["rss_bound_bytes"] = int(args.rss_bound_mib * 2**20 + frames * args.driver_bytes_per_frame)
    for key in ("heap_in_use_bytes", "rss_jit_bytes"):
        if ref["usage"].get(key, -1) >= 0 and ends[-1]["usage"].get(key, -1) >= 0:
            summary[key.replace("_bytes", "_growth_bytes")] = ends[-1]["usage"][key] - ref["usage"][key]
    if rss_growth > summary["rss_bound_bytes"]:
        failures.append(f"resident memory grew {mib(rss_growth)} from cycle 1 to the last (bound "
                        f"{args.rss_bound_mib} MiB + {frames} frames x {args.driver_bytes_per_frame} bytes "
                        f"= {mib(summary['rss_bound_bytes'])})")
    if ref["usage"].get("budget_usage_bytes") is not None:
        budget_growth = ends[-1]["usage"]["budget_usage_bytes"] - ref["usage"]["budget_usage_bytes"]
        summary["budget_usage_growth_bytes"] = budget_growth
        if budget_growth > args.rss_bound_mib * 2**20:
            failures.append(f"VK_EXT_memory_budget usage grew {mib(budget_growth)} (bound {args.rss_bound_mib} MiB)")

    def median_ms(c):
        return statistics.median(by_frame[f]["frame_ms"] for f in settles[c] if f in by_frame)

    start_ms, end_ms = median_ms(1), median_ms(len(settles) - 1)
    summary["first_scene_ms"] = {"cycle_1": start_ms, "last": end_ms, "ratio": end_ms / start_ms}
    if end_ms > args.time_ratio * start_ms:
        failures.append(f"the first scene's median frame time went from {start_ms:.1f} to {end_ms:.1f} ms "
                        f"(more than {args.time_ratio}x)")
    return failures, summary


def window_size(args):
    w, h = args.size.split("x")
    return int(w), int(h)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--viewer", required=True, help="the stepmap-viewer to soak")
    p.add_argument("--cycles", type=int, default=6, help="cycles through the models and changes (>= 3)")
    p.add_argument("--frames-between", type=int, default=2, help="frames rendered after each change")
    p.add_argument("--size", help="image size, WxH (default 96x64; --windowed: the window's, 320x240)")
    p.add_argument("--windowed", action="store_true",
                   help="soak the window under Xvfb (xvfb-run) instead of --headless: the same changes and, "
                        "each cycle, resizes, vsync off and on, the panel hidden and shown and a minimise; the "
                        "window's swapchain and frames are counted with the rest")
    p.add_argument("--rss-bound-mib", type=float, default=32.0,
                   help="most resident memory may grow from cycle 1's end to the last cycle's")
    p.add_argument("--driver-bytes-per-frame", type=int, default=16384,
                   help="resident memory the driver may keep for every frame rendered, added to the bound "
                        "(docs/testing.md says what lavapipe keeps)")
    p.add_argument("--time-ratio", type=float, default=3.0,
                   help="most the first scene's median frame time may grow (last cycle over cycle 1)")
    p.add_argument("--procedural-only", action="store_true",
                   help="only the procedural models (torus, sphere, box, plate), not the assets' meshes")
    p.add_argument("--no-validation", action="store_true",
                   help="run without the validation layer (to measure its share of the memory; the bounds "
                        "still apply, except that no validation message can be seen)")
    p.add_argument("--report", help="keep the viewer's JSON lines here (default: a temporary file)")
    p.add_argument("--summary", help="write the figures as JSON here")
    args = p.parse_args()
    if args.cycles < 3 or args.frames_between < 1:
        p.error("--cycles must be >= 3 and --frames-between >= 1")

    args.size = args.size or ("320x240" if args.windowed else "96x64")
    xvfb = []
    if args.windowed:
        if not shutil.which("xvfb-run"):
            sys.exit("soak: --windowed needs xvfb-run (Debian: apt-get install xvfb xauth)")
        w, h = window_size(args)
        xvfb = ["xvfb-run", "-a", "-s", f"-screen 0 {max(1280, 2 * w)}x{max(800, 2 * h)}x24"]
    env = dict(os.environ)
    if args.no_validation:
        env.pop("STEPMAP_VALIDATION", None)
    if args.procedural_only:  # an assets folder that does not exist: the viewer lists no asset model
        env["STEPMAP_ASSETS"] = os.path.join(tempfile.gettempdir(), "stepmap-soak-no-assets")
    models = model_names(args.viewer, env)
    script, frames, settles, changes = make_script(models, args.cycles, args.frames_between,
                                                   window_size(args) if args.windowed else None)
    with tempfile.TemporaryDirectory(prefix="stepmap-soak-") as tmp:
        script_path = os.path.join(tmp, "soak.txt")
        with open(script_path, "w") as f:
            f.write(script)
        report = args.report or os.path.join(tmp, "soak.jsonl")
        where = ["--headless", "--out", os.path.join(tmp, "frames")] if not args.windowed else []
        cmd = xvfb + [args.viewer] + where + ["--model", "torus", "--res", str(BASE_RES), "--size", args.size,
                                              "--frames", str(frames), "--script", "@" + script_path,
                                              "--soak-report", report]
        cmd += [] if args.no_validation else ["--validation"]
        print(f"soak: {len(models)} models, {args.cycles} cycles, {changes} changes, {frames} frames", flush=True)
        t0 = time.monotonic()
        run = subprocess.run(cmd, capture_output=True, text=True, env=env)
        seconds = time.monotonic() - t0
        if run.returncode != 0:
            print(run.stderr, file=sys.stderr)
            print(f"soak: stepmap-viewer exited {run.returncode}", file=sys.stderr)
            return 1
        with open(report) as f:
            samples = [json.loads(line) for line in f if line.strip()]
    failures, summary = check(samples, settles, args)
    summary.update({"changes": changes, "seconds": round(seconds, 1), "models": models, "size": args.size,
                    "windowed": args.windowed, "validation": not args.no_validation})
    if args.summary:
        with open(args.summary, "w") as f:
            json.dump(summary, f, indent=1)
    if summary.get("cycle_ends"):
        first, ref, last = summary["cycle_ends"][0], summary["cycle_ends"][min(1, len(settles) - 1)], summary["cycle_ends"][-1]
        total = lambda e: sum(e["objects"].values())
        print(f"soak: {seconds:.0f} s; live objects at the first scene: warm-up {total(first)}, cycle 1 {total(ref)}, "
              f"last {total(last)} (peak {summary['peak_objects_total']}); engine device memory "
              f"{mib(ref['device_bytes'])} -> {mib(last['device_bytes'])} (peak {mib(summary['peak_device_bytes'])}); "
              f"resident {mib(first['rss_bytes'])} / {mib(ref['rss_bytes'])} -> {mib(last['rss_bytes'])}; "
              f"fds {ref['fds']} -> {last['fds']}" +
              (f"; Dear ImGui's driver allocations {ref['imgui_driver_allocations']} -> "
               f"{last['imgui_driver_allocations']}" if args.windowed else ""))
        if "first_scene_ms" in summary:
            t = summary["first_scene_ms"]
            print(f"soak: first scene median frame {t['cycle_1']:.1f} ms at cycle 1, {t['last']:.1f} ms at the last "
                  f"({t['ratio']:.2f}x)")
    for line in failures:
        print(f"soak: FAILED: {line}", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
