#!/usr/bin/env python3
"""End-to-end checks of stepmap-viewer, as a user (or CI) runs it.

Usage: viewer_test.py <stepmap-viewer> headless <stepmap-render> | viewer_test.py <stepmap-viewer> window

headless: bad input gives one error line and a nonzero exit; --headless writes N PNG frames that
          show the object and differ from each other only where the object is (it moves);
          scripted input (orbit, light, radiance-only view, CPU reference path) changes the image
          through the same handlers the window uses, and a run is deterministic; a scene file
          renders as stepmap-render renders it (also with --lit-mesh simplified and with
          --draw-mesh simplified, which differ from the full mesh), and every bad scene or glTF file of tests/data/bad fails with its
          message.
window:   under Xvfb (xvfb-run) on lavapipe the window opens, runs a few seconds, survives scripted
          resizes and writes a screenshot that shows the object and the panel. Skipped (exit 77)
          without xvfb-run.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

import numpy as np

import cli_common
from cli_common import bad_input_args, check, error_lines, failures, read_png, run  # noqa: F401

SIZE = "160x120"
bad_scene_cases = cli_common.bad_input_cases  # (folder): the rows of folder/README.md's bad-input table


def expect_error(viewer, name, args, substring, code=1, env=None):
    r = run(viewer, args, env=env)
    lines = [l for l in r.stderr.splitlines() if l.strip()]
    check(name, r.returncode == code and len(lines) == 1 and substring in lines[0],
          f"exit {r.returncode}, stderr {r.stderr.strip()!r}, expected {substring!r}")


def background_of(img):
    """The most common colour: the background."""
    flat = img[..., :3].reshape(-1, 3)
    colours, counts = np.unique(flat, axis=0, return_counts=True)
    return colours[np.argmax(counts)]


def object_mask(img, tolerance=12, bg=None):
    bg = (background_of(img) if bg is None else bg).astype(int)
    return np.abs(img[..., :3].astype(int) - bg).max(axis=2) > tolerance


def window_mask(img, tolerance=12):
    """A window screenshot's pixels unlike its background, the colour at the top right corner
    (the panel is at the left, the object centred beside it)."""
    return object_mask(img, tolerance, img[2, -3, :3])


def check_framed_beside_panel(name, img, panel_right=308):
    """The object is centred in the part of the window right of the panel (Camera::imageShift from
    the panel's span, the default panel at x 8-308): the centroid of its pixels there lies within
    30 pixels of that part's centre. Centred in the whole window instead, the default torus's
    visible part centres 80-140 pixels further left."""
    m = window_mask(img)
    xs = np.nonzero(m[:, panel_right + 4:])[1] + panel_right + 4
    centre = (panel_right + img.shape[1]) / 2
    check(name, xs.size > 0 and abs(xs.mean() - centre) < 30,
          f"object centroid x {xs.mean() if xs.size else float('nan'):.1f}, free part's centre {centre:.1f}")


def frames(viewer, tmp, name, args):
    out = os.path.join(tmp, name)
    r = run(viewer, ["--headless", "--size", SIZE, "--out", out] + args)
    if r.returncode != 0:
        return r, []
    files = sorted(f for f in os.listdir(out) if f.endswith(".png"))
    return r, [read_png(os.path.join(out, f)) for f in files]


def mean_abs(a, b):
    return float(np.abs(a.astype(float) - b.astype(float)).mean())


def headless(viewer, render):
    tmp = tempfile.mkdtemp(prefix="stepmap-viewer-")
    r = run(viewer, ["--help"])
    check("--help lists options and controls", r.returncode == 0 and "--headless" in r.stdout and "orbit the camera" in r.stdout,
          r.stdout[:200])

    # Bad input: one line, nonzero exit, nothing written.
    bad = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "bad")
    expect_error(viewer, "resolution below 2", ["--headless", "--res", "1"], "at least 2")
    expect_error(viewer, "missing glTF", ["--headless", "--mesh", os.path.join(tmp, "absent.glb")], "absent.glb")
    expect_error(viewer, "broken glTF", ["--headless", "--mesh", os.path.join(bad, "truncated.glb")], "truncated.glb")
    expect_error(viewer, "unknown model", ["--headless", "--model", "teapot"], "no such model")
    expect_error(viewer, "zero frames", ["--headless", "--frames", "0"], "at least 1")
    expect_error(viewer, "bad script", ["--headless", "--script", "2:jump 3"], "unknown action")
    expect_error(viewer, "no matching Vulkan device", ["--headless", "--out", os.path.join(tmp, "d"), "--device", "no-such-gpu"],
                 "no usable Vulkan device")
    open(os.path.join(tmp, "a-file"), "w").close()
    expect_error(viewer, "--out is a file", ["--headless", "--out", os.path.join(tmp, "a-file")], "not a folder")
    expect_error(viewer, "bad size", ["--size", "10x"], "expected WxH", code=2)
    expect_error(viewer, "bad screenshot extension", ["--screenshot", os.path.join(tmp, "shot.bmp")], "unsupported image format")
    expect_error(viewer, "unknown option", ["--frobnicate"], "unknown option", code=2)
    expect_error(viewer, "bad --vertex-lighting", ["--headless", "--vertex-lighting", "half"], "expected off, on or auto", code=2)
    expect_error(viewer, "bad --lit-mesh", ["--headless", "--lit-mesh", "half"], "expected full, simplified or auto", code=2)
    expect_error(viewer, "bad --draw-mesh", ["--headless", "--draw-mesh", "half"], "expected full, simplified or auto", code=2)
    nodisplay = {"DISPLAY": "", "WAYLAND_DISPLAY": ""}
    expect_error(viewer, "no display", ["--frames", "1"], "cannot open a window", env=nodisplay)
    cases = bad_scene_cases(bad)
    check("bad-input table is not empty", len(cases) >= 10, str(cases))
    for fname, substring in cases:
        args = bad_input_args(fname, tmp, bad)
        expect_error(viewer, f"bad input {fname}", args + ["--headless", "--out", os.path.join(tmp, "d")], substring)
    check("no stray output from bad runs", not os.path.exists(os.path.join(tmp, "d")),
          [n for n in os.listdir(tmp) if not n.startswith("uses_")])

    # A scene file starts the viewer where stepmap-render renders it (same renderer, same scene).
    scene = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "scenes", "sphere_side.json")
    ref = os.path.join(tmp, "render.png")
    rr = run(render, [scene, "--out", ref])
    r = run(viewer, [scene, "--headless", "--frames", "1", "--out", os.path.join(tmp, "scene")])
    ok = rr.returncode == 0 and r.returncode == 0
    if ok:
        a, b = read_png(os.path.join(tmp, "scene", "frame_0000.png")), read_png(ref)
    check("a scene file renders as stepmap-render renders it", ok and a.shape == b.shape and mean_abs(a, b) < 0.05,
          (rr.stderr + r.stderr) if not ok else f"shapes {a.shape} {b.shape}, mean abs {mean_abs(a, b) if a.shape == b.shape else '-'}")

    # --vertex-lighting on: the same scene lit per vertex, close to the per-pixel frame but not equal.
    r = run(viewer, [scene, "--headless", "--frames", "1", "--vertex-lighting", "on", "--out", os.path.join(tmp, "vlit")])
    ok = ok and r.returncode == 0
    if ok:
        c = read_png(os.path.join(tmp, "vlit", "frame_0000.png"))
    check("--vertex-lighting on draws the scene lit per vertex", ok and c.shape == a.shape and 0 < mean_abs(a, c) < 2.0,
          r.stderr if not ok else f"mean abs {mean_abs(a, c) if c.shape == a.shape else '-'}")

    # --lit-mesh simplified: the grid from a simplified copy of the mesh, as stepmap-render makes it
    # (at N = 12, where the sphere's 3k triangles are several to a voxel face).
    rs, rf = os.path.join(tmp, "render_simplified.png"), os.path.join(tmp, "render_full.png")
    rr = run(render, [scene, "--res", "12", "--lit-mesh", "simplified", "--out", rs])
    rg = run(render, [scene, "--res", "12", "--out", rf])
    r = run(viewer, [scene, "--headless", "--frames", "1", "--res", "12", "--lit-mesh", "simplified", "--out", os.path.join(tmp, "simplified")])
    ok = rr.returncode == 0 and rg.returncode == 0 and r.returncode == 0
    if ok:
        d, e, f = read_png(os.path.join(tmp, "simplified", "frame_0000.png")), read_png(rs), read_png(rf)
    check("--lit-mesh simplified renders as stepmap-render renders it, and not as the full mesh",
          ok and d.shape == e.shape == f.shape and mean_abs(d, e) < 0.05 and mean_abs(e, f) > 0,
          (rr.stderr + rg.stderr + r.stderr) if not ok else
          f"mean abs {mean_abs(d, e) if d.shape == e.shape else '-'} against stepmap-render, {mean_abs(e, f) if e.shape == f.shape else '-'} full to simplified")

    # --draw-mesh simplified: the draw from a simplified copy of the mesh, as stepmap-render draws it.
    ds = os.path.join(tmp, "render_draw_simplified.png")
    rr = run(render, [scene, "--res", "12", "--draw-mesh", "simplified", "--out", ds])
    r = run(viewer, [scene, "--headless", "--frames", "1", "--res", "12", "--draw-mesh", "simplified", "--out", os.path.join(tmp, "drawsimple")])
    ok = rr.returncode == 0 and rg.returncode == 0 and r.returncode == 0
    if ok:
        g, h = read_png(os.path.join(tmp, "drawsimple", "frame_0000.png")), read_png(ds)
    check("--draw-mesh simplified renders as stepmap-render renders it, and not as the full mesh",
          ok and g.shape == h.shape == f.shape and mean_abs(g, h) < 0.05 and mean_abs(h, f) > 0,
          (rr.stderr + r.stderr) if not ok else
          f"mean abs {mean_abs(g, h) if g.shape == h.shape else '-'} against stepmap-render, {mean_abs(h, f) if h.shape == f.shape else '-'} full to simplified")

    # The moving default scene: N frames, each showing the object, differing only where it is.
    r, imgs = frames(viewer, tmp, "default", ["--frames", "4", "--dt", "0.5"])
    check("headless writes 4 frames", r.returncode == 0 and len(imgs) == 4, r.stderr)
    if len(imgs) == 4:
        for i, img in enumerate(imgs):
            m = object_mask(img)
            colours = len(np.unique(img[..., :3].reshape(-1, 3), axis=0))
            check(f"frame {i} shows the object", img.shape[:2] == (120, 160) and 0.05 < m.mean() < 0.9 and colours > 100,
                  f"shape {img.shape}, object share {m.mean():.3f}, {colours} colours")
        for i in range(3):
            a, b = imgs[i], imgs[i + 1]
            diff = np.abs(a.astype(int) - b.astype(int)).max(axis=2) > 12
            where = object_mask(a) | object_mask(b)
            inside = (diff & where).sum() / max(1, diff.sum())
            check(f"frames {i} and {i + 1} differ where the object moves", diff.mean() > 0.01 and inside > 0.99,
                  f"{diff.mean():.4f} of pixels changed, {inside:.4f} of them on the object")
        leftovers = [f for f in os.listdir(os.path.join(tmp, "default")) if not f.startswith("frame_")]
        check("only frame files written (atomic writes leave no temporaries)", not leftovers, str(leftovers))

    # Scripted input goes through the window's handlers; frame 0 equal (deterministic), frame 1 not.
    base_args = ["--frames", "2", "--dt", "0.1"]
    _, base = frames(viewer, tmp, "base", base_args)
    for name, script, least in [("orbit drag", "1:drag 80 0", 1.0), ("light drag", "1:lightdrag 0 120", 0.5),
                                ("key L turns the light", "1:key L", 0.5), ("zoom", "1:scroll 3", 1.0),
                                ("radiance-only view", "1:key 5", 0.5), ("pause", "0:key space", 0.3),
                                ("next deformer (live)", "1:key D", 0.3),
                                ("deformer off (new static renderer)", "1:key D;1:key D;1:key D;1:key D", 0.3),
                                ("next model", "1:key M", 1.0)]:
        r, imgs = frames(viewer, tmp, name.replace(" ", "_"), base_args + ["--script", script])
        ok = r.returncode == 0 and len(imgs) == 2 and len(base) == 2
        check(f"{name}: same first frame", ok and mean_abs(imgs[0], base[0]) == 0.0,
              r.stderr if not ok else f"{mean_abs(imgs[0], base[0]):.3f}")
        check(f"{name}: changes the image", ok and mean_abs(imgs[1], base[1]) > least,
              r.stderr if not ok else f"mean abs difference {mean_abs(imgs[1], base[1]):.3f} <= {least}")
    # The controls beyond the paper: lights, propagation variants, calibration, density, colour, N.
    for name, script, least in [("add a point light", "1:light add point", 0.3),
                                ("add a spot light", "1:light add spot;1:light cone 25 5", 0.3),
                                ("light intensity", "1:light intensity 1", 0.5),
                                ("light colour", "1:light colour 1 0.3 0.1", 0.5),
                                ("light from the side", "1:light angles 90 0", 0.5),
                                ("light direction", "1:light direction -1 0 0", 0.5),
                                ("point light position", "1:light type point;1:light position 0 0 -2", 0.5),
                                ("spot light cone", "1:light type spot;1:light cone 8 2", 0.3),
                                ("second light, then its colour", "1:light add directional;1:light angles 0 0;1:light colour 0 0 1", 0.3),
                                ("moving light (orbit)", "0:light orbit on;0:orbit-speed 400", 0.3),
                                ("moving light (key O)", "0:key O;0:orbit-speed 400", 0.3),
                                ("soft-min propagation", "1:propagation softmin 0.05", 0.1),
                                ("soft-min (key T)", "1:key T", 0.1),
                                ("several step maps", "1:propagation multi 4", 0.1),
                                ("fluence method", "1:propagation fluence", 0.1),
                                ("calibration diffusion", "1:calibration diffusion", 0.5),
                                ("calibration (key K)", "1:key K", 0.3),
                                ("density veins", "1:density veins contrast 8 frequency 6", 0.1),
                                ("density core", "1:density core inner_density 10 inner_radius 0.3", 0.1),
                                ("density (key H)", "1:key H", 0.1),
                                ("RGB coefficients", "1:rgb on;1:sigma_a 1 8 30", 0.3),
                                ("grey coefficients", "1:sigma_s 40;1:sigma_a 2", 0.3),
                                ("transmittance", "1:transmittance 0.95", 0.3),
                                ("material colour", "1:colour 0.2 0.6 1", 0.5),
                                ("resolution N", "1:res 12", 0.1),
                                ("resolution auto (key A)", "1:key A", 0.1)]:
        r, imgs = frames(viewer, tmp, name.replace(" ", "_").replace("(", "").replace(")", ""),
                         base_args + ["--script", script])
        ok = r.returncode == 0 and len(imgs) == 2 and len(base) == 2
        check(f"{name}: same first frame", ok and (script.startswith("0:") or mean_abs(imgs[0], base[0]) == 0.0),
              r.stderr if not ok else f"{mean_abs(imgs[0], base[0]):.3f}")
        check(f"{name}: changes the image", ok and mean_abs(imgs[1], base[1]) > least,
              r.stderr if not ok else f"mean abs difference {mean_abs(imgs[1], base[1]):.3f} <= {least}")
    # A light added and removed again leaves the image as it was; reset (R) takes the lights home.
    for name, script in [("light added and removed", "0:light add spot;1:light remove"),
                         ("reset takes the lights home", "0:light add point;0:light angles 30 10;1:key R"),
                         ("soft-min and back to exact", "0:propagation softmin 0.1;1:propagation exact")]:
        r, imgs = frames(viewer, tmp, name.replace(" ", "_"), base_args + ["--script", script])
        ok = r.returncode == 0 and len(imgs) == 2 and len(base) == 2
        check(f"{name}: frame 0 differs, frame 1 is the base image", ok and mean_abs(imgs[0], base[0]) > 0.05
              and mean_abs(imgs[1], base[1]) == 0.0, r.stderr if not ok else f"{mean_abs(imgs[0], base[0]):.3f} "
              f"{mean_abs(imgs[1], base[1]):.3f}")
    # --res auto at the start: the accuracy table's N for the scene's kind, with the reason.
    r, imgs = frames(viewer, tmp, "res_auto", ["--frames", "1", "--res", "auto"])
    chosen = re.search(r"chose N=(\d+)", r.stderr)
    check("--res auto: chooses N, says why, renders at it", r.returncode == 0 and len(imgs) == 1 and chosen
          and "accuracy: N=" in r.stderr and "within 5 % of the best" in r.stderr
          and f"N={chosen.group(1)}, " in r.stderr.splitlines()[-1], r.stderr)
    r, imgs = frames(viewer, tmp, "budget", ["--frames", "1", "--res", "auto", "--budget-ms", "100000"])
    check("--res auto --budget-ms: both bounds", r.returncode == 0 and len(imgs) == 1 and "timing N=" in r.stderr
          and "the accuracy bound, and it fits the budget" in r.stderr, r.stderr)
    # Bad values are refused: when the script is read (one line, exit 1), or when the state refuses.
    for name, script, text in [("negative intensity", "2:light intensity -1", "must be a number >= 0"),
                               ("unknown light type", "2:light add lamp", "directional, point or spot"),
                               ("cone too wide", "2:light cone 100 5", "must be a number >= 0 and <= 90"),
                               ("soft edge wider than the cone", "2:light cone 10 20", "soft edge"),
                               ("zero temperature", "2:propagation softmin 0", "must be a number > 0"),
                               ("too many clusters", "2:propagation multi 9", "must be a number >= 1 and <= 8"),
                               ("fractional clusters", "2:propagation multi 2.5", "must be an integer from 1 to 8"),
                               ("unknown calibration", "2:calibration best", "paper, paper_scaled or diffusion"),
                               ("density key of another kind", "2:density veins inner_radius 2", "unknown key"),
                               ("density samples", "2:density core samples 1", "must be an integer >= 2"),
                               ("transmittance above 1", "2:transmittance 2", "must be a number >= 0 and <= 1"),
                               ("removing the last light", "1:light remove", "the last light cannot be removed"),
                               ("selecting a light that is not there", "0:light select 3", "there is 1 light"),
                               ("a ninth light", ";".join(["0:light add point"] * 8), "the most a scene may have")]:
        expect_error(viewer, f"refused: {name}", ["--headless", "--frames", "3", "--out", os.path.join(tmp, "bad"),
                                                  "--script", script], text)
    expect_error(viewer, "--budget-ms not a number", ["--headless", "--budget-ms", "soon"], "--budget-ms: expected a frame time")
    expect_error(viewer, "--budget-ms with a fixed N", ["--headless", "--res", "32", "--budget-ms", "5"],
                 "cannot be combined with --res 32", code=2)
    expect_error(viewer, "--res neither N nor auto", ["--headless", "--res", "fine"], 'expected an integer N >= 2 or "auto"')
    r = run(viewer, ["--headless", "--frames", "1", "--budget-ms", "0.001", "--out", os.path.join(tmp, "over-budget")])
    errors = error_lines(r.stderr)
    check("a budget nothing fits: one error, nothing written", r.returncode == 1 and len(errors) == 1
          and "no resolution fits" in errors[0] and not os.path.exists(os.path.join(tmp, "over-budget")), r.stderr)

    density_kinds(viewer, tmp, base_args, base)

    # The CPU reference path through the viewer gives the GPU's image (to 8-bit rounding).
    r, cpu = frames(viewer, tmp, "cpu", base_args + ["--reference-cpu"])
    ok = r.returncode == 0 and len(cpu) == 2 and len(base) == 2
    check("CPU reference path matches the GPU", ok and all(mean_abs(c, g) < 0.5 for c, g in zip(cpu, base)),
          r.stderr if not ok else [mean_abs(c, g) for c, g in zip(cpu, base)])
    devices_headless(viewer, tmp)
    shutil.rmtree(tmp, ignore_errors=True)


def devices_headless(viewer, tmp):
    """--devices N: the frames taken in turn by N renderers, each brought in line with the state
    when its turn comes, are the files one renderer writes, through live changes and new renderers
    (a model change, a new density field, the deformer switched off and a light added)."""
    expect_error(viewer, "--devices 0", ["--headless", "--devices", "0"], "must be a device count from 1 to 4")
    expect_error(viewer, "--devices 5", ["--headless", "--devices", "5"], "must be a device count from 1 to 4")
    expect_error(viewer, "--devices not a number", ["--headless", "--devices", "two"], "is not an integer", code=2)
    args = ["--frames", "9", "--dt", "0.2", "--script",
            "1:drag 40 0;2:key L;3:light orbit on;4:density veins;5:key M;6:key D;7:light add point;8:scroll 2"]
    r1, one = frames(viewer, tmp, "devices1", args)
    check("--devices 1 writes 9 frames", r1.returncode == 0 and len(one) == 9, r1.stderr)
    for n in (2, 3):
        r, imgs = frames(viewer, tmp, f"devices{n}", args + ["--devices", str(n)])
        ok = r.returncode == 0 and len(imgs) == len(one) == 9
        check(f"--devices {n} writes the frames --devices 1 writes, bit for bit",
              ok and all(np.array_equal(a, b) for a, b in zip(imgs, one)),
              r.stderr if not ok else [mean_abs(a, b) for a, b in zip(imgs, one)])
        check(f"--devices {n} says so", f"{n} devices in turn" in r.stderr, r.stderr)
    check("the frames of the scripted run change", len(one) == 9 and all(mean_abs(one[i], one[i + 1]) > 0 for i in range(8)),
          [mean_abs(one[i], one[i + 1]) for i in range(len(one) - 1)])


def density_kinds(viewer, tmp, base_args, base):
    """The shell and .npy density kinds: scripted (density shell ..., density npy FILE [scale S]) and by
    key H; a new field with the renderer's sample count goes in live and gives the image a new
    renderer gives; a missing or malformed .npy stops the run with one line naming the file."""
    # An 8x8x8 float32 volume (numpy's a[z, y, x]) with a dense core in a thin medium.
    z, y, x = np.meshgrid(*[np.linspace(-1.0, 1.0, 8)] * 3, indexing="ij")
    npy = os.path.join(tmp, "core8.npy")
    np.save(npy, (0.3 + 12.0 * np.exp(-(x * x + y * y + z * z) / 0.3)).astype(np.float32))
    broken = os.path.join(tmp, "broken.npy")
    with open(npy, "rb") as f:
        data = f.read()
    with open(broken, "wb") as f:
        f.write(data[: len(data) // 2])  # a valid header, half the values
    not_npy = os.path.join(tmp, "not_a_volume.npy")
    with open(not_npy, "w") as f:
        f.write("these are not numpy bytes\n")

    def run_frames(name, script, extra=None):
        r, imgs = frames(viewer, tmp, "density_" + name, base_args + (extra or []) + ["--script", script])
        return r, (imgs if r.returncode == 0 and len(imgs) == 2 and len(base) == 2 else None)

    shown = {}
    for name, script in [("shell", "1:density shell thickness 0.04 outer_density 1 inner_density 12"),
                         ("shell smooth", "1:density shell thickness 0.06 transition 0.04 inner_density 0.2 samples 48"),
                         ("npy", f"1:density npy {npy}"),
                         ("npy scaled", f"1:density npy {npy} scale 4")]:
        r, imgs = run_frames(name.replace(" ", "_"), script)
        check(f"density {name}: same first frame", imgs is not None and mean_abs(imgs[0], base[0]) == 0.0,
              r.stderr if imgs is None else f"{mean_abs(imgs[0], base[0]):.3f}")
        if imgs is None:
            continue
        m = object_mask(imgs[1])
        lit = imgs[1][..., :3][m]
        check(f"density {name}: changes the image and is not black",
              mean_abs(imgs[1], base[1]) > 0.1 and m.mean() > 0.05 and lit.size and lit.max() > 60,
              f"mean abs difference {mean_abs(imgs[1], base[1]):.3f}, object share {m.mean():.3f}, "
              f"brightest {lit.max() if lit.size else '-'}")
        shown[name] = imgs[1]
    r, imgs = run_frames("npy_bare_scale", f"1:density npy {npy} 4")
    check("density npy PATH S is density npy PATH scale S", imgs is not None and "npy scaled" in shown
          and mean_abs(imgs[1], shown["npy scaled"]) == 0.0, r.stderr if imgs is None else "images differ")
    if "npy" in shown and "npy scaled" in shown:
        check("density npy: the scale changes the image", mean_abs(shown["npy"], shown["npy scaled"]) > 0.1,
              f"{mean_abs(shown['npy'], shown['npy scaled']):.3f}")
    if "shell" in shown and "shell smooth" in shown:
        check("density shell: the keys change the image", mean_abs(shown["shell"], shown["shell smooth"]) > 0.1,
              f"{mean_abs(shown['shell'], shown['shell smooth']):.3f}")
    # Live: the same sample count, so Renderer::setMaterial takes the new field; the frame is the one
    # a renderer made for it gives (same passes, same inputs).
    for name, live, fresh in [("npy scale", f"0:density npy {npy};1:density npy scale 4", "npy scaled"),
                              ("shell keys", "0:density shell thickness 0.06 transition 0.04 inner_density 5 samples 48;"
                               "1:density shell inner_density 0.2", "shell smooth")]:
        r, imgs = run_frames("live_" + name.replace(" ", "_"), live)
        check(f"density {name} changed live: the image a new renderer gives", imgs is not None and fresh in shown
              and mean_abs(imgs[1], shown[fresh]) == 0.0 and mean_abs(imgs[0], base[0]) > 0.1,
              r.stderr if imgs is None else f"{mean_abs(imgs[1], shown.get(fresh, imgs[1])):.4f}")
    # Key H: uniform, core, veins, shell, the loaded volume (only once one is loaded), uniform.
    r, shell_default = run_frames("shell_default", "1:density shell")
    for name, script, want in [("key H three times is shell", "1:key H;1:key H;1:key H", shell_default),
                               ("key H four times, no volume loaded, is uniform", "1:key H;1:key H;1:key H;1:key H",
                                base),
                               ("key H four times after a volume was loaded is the volume",
                                f"0:density npy {npy} scale 4;0:density uniform;1:key H;1:key H;1:key H;1:key H",
                                [None, shown.get("npy scaled")])]:
        r, imgs = run_frames(name.replace(" ", "_"), script)
        ok = imgs is not None and want is not None and want[1] is not None
        check(name, ok and mean_abs(imgs[1], want[1]) == 0.0,
              r.stderr if imgs is None else (f"{mean_abs(imgs[1], want[1]):.4f}" if ok else "no image to compare"))
    # The CPU reference path sees the same fields.
    for name, script in [("shell", "0:density shell inner_density 12"), ("npy", f"0:density npy {npy}")]:
        r, gpu = run_frames("gpu_" + name, script)
        r2, cpu = run_frames("cpu_" + name, script, ["--reference-cpu"])
        check(f"density {name}: CPU reference path matches the GPU", gpu is not None and cpu is not None
              and all(mean_abs(c, g) < 0.5 for c, g in zip(cpu, gpu)),
              (r.stderr + r2.stderr) if gpu is None or cpu is None else [mean_abs(c, g) for c, g in zip(cpu, gpu)])
    # Bad files and values: one line, exit 1, naming the file or the part that is wrong.
    bad_out = ["--headless", "--frames", "3", "--out", os.path.join(tmp, "density_bad")]
    absent = os.path.join(tmp, "absent.npy")
    for name, script, text in [("missing .npy", f"1:density npy {absent}", "absent.npy"),
                               ("truncated .npy", f"1:density npy {broken}", "broken.npy"),
                               ("not a .npy", f"1:density npy {not_npy}", "not_a_volume.npy"),
                               ("npy with no file loaded", "1:density npy scale 2", "no .npy file loaded yet"),
                               ("npy scale negative", f"1:density npy {npy} scale -1", "must be a number >= 0"),
                               ("npy samples", f"1:density npy {npy} samples 8", 'unknown key "samples"'),
                               ("shell thickness 0", "1:density shell thickness 0", "must be a number > 0"),
                               ("shell key of another kind", "1:density shell contrast 3", 'unknown key "contrast"'),
                               ("shell samples", "1:density shell samples 300", "must be an integer >= 2 and <= 256"),
                               ("unknown density kind", "1:density marble", "uniform, core, veins or shell")]:
        expect_error(viewer, f"refused: density {name}", bad_out + ["--script", script], text)
    shutil.rmtree(os.path.join(tmp, "density_bad"), ignore_errors=True)
    r = run(viewer, bad_out + ["--script", f"0:density core;2:density npy {broken}"])
    check("a bad .npy is refused before anything runs: the command named, nothing written",
          r.returncode == 1 and f'"2:density npy {broken}"' in r.stderr
          and not os.path.exists(os.path.join(tmp, "density_bad")), r.stderr)


def density_window(viewer, tmp, wrap):
    """The window with the shell and then a .npy volume (the panel shows its path, size and scale)."""
    npy = os.path.join(tmp, "ramp.npy")
    np.save(npy, np.linspace(0.2, 6.0, 6 * 5 * 4, dtype=np.float32).reshape(6, 5, 4))
    shot = os.path.join(tmp, "shot_density.png")
    r = run(viewer, ["--size", "900x800", "--frames", "20", "--screenshot", shot, "--script",
                     f"2:density shell thickness 0.04 inner_density 12;6:density npy {npy} scale 2"], wrap=wrap, timeout=240)
    check("window with a shell, then a .npy volume, writes a screenshot", r.returncode == 0 and os.path.exists(shot),
          r.stderr)
    if os.path.exists(shot):
        m = window_mask(read_png(shot))[:, 360:]
        check("the .npy volume's screenshot shows the object", m.mean() > 0.05, f"object share {m.mean():.3f}")
        if os.environ.get("STEPMAP_VIEWER_SHOTS"):
            shutil.copy(shot, os.path.join(os.environ["STEPMAP_VIEWER_SHOTS"], "shot_density.png"))


def window(viewer):
    xvfb = shutil.which("xvfb-run")
    if not xvfb:
        print("skip: xvfb-run is not installed (Debian: apt-get install xvfb xauth)")
        return 77
    tmp = tempfile.mkdtemp(prefix="stepmap-viewer-window-")
    wrap = [xvfb, "-a", "-s", "-screen 0 1280x800x24"]
    shot = os.path.join(tmp, "shot.png")
    r = run(viewer, ["--size", "640x480", "--frames", "30", "--screenshot", shot], wrap=wrap, timeout=240)
    check("window runs 30 frames and writes a screenshot", r.returncode == 0 and os.path.exists(shot), r.stderr)
    if os.path.exists(shot):
        img = read_png(shot)
        colours = len(np.unique(img[..., :3].reshape(-1, 3), axis=0))
        right = window_mask(img)[:, 360:]  # right of the panel
        check("screenshot is the window's size", img.shape[:2] == (480, 640), str(img.shape))
        check("screenshot is not blank or one colour", colours > 200, f"{colours} colours")
        check("screenshot shows the object beside the panel", right.mean() > 0.05, f"object share {right.mean():.3f}")
        left = window_mask(img)[:, :300]
        check("screenshot shows the panel", left.mean() > 0.3, f"panel share {left.mean():.3f}")
        check_framed_beside_panel("the object is centred beside the panel, not behind it", img)

    # Resizes and vsync toggles recreate the swapchain (and resizes the renderer's image); hiding the
    # panel shows more object.
    shot2 = os.path.join(tmp, "shot2.png")
    r = run(viewer, ["--size", "640x480", "--frames", "40", "--no-vsync", "--screenshot", shot2,
                     "--script", "4:resize 500 400;8:key V;10:key tab;14:key V;18:resize 720 360"], wrap=wrap, timeout=240)
    check("resized window with the panel hidden writes a screenshot", r.returncode == 0 and os.path.exists(shot2), r.stderr)
    if os.path.exists(shot2) and os.path.exists(shot):
        img2 = read_png(shot2)
        check("screenshot has the resized size", img2.shape[:2] == (360, 720), str(img2.shape))
        m = window_mask(img2)
        xs = np.nonzero(m[48:])[1]  # below the hint line at the top left
        check("without the panel the object is in the middle", m[:, 250:470].mean() > 0.1 and m[:, :60].mean() < 0.1
              and xs.size > 0 and abs(xs.mean() - 360) < 30,
              f"middle {m[:, 250:470].mean():.3f}, left edge {m[:, :60].mean():.3f}, "
              f"centroid x {xs.mean() if xs.size else float('nan'):.1f}")
    # The panel with every new control showing: several lights (a spot), a density, soft-min, N chosen.
    shot3 = os.path.join(tmp, "shot3.png")
    r = run(viewer, ["--size", "900x700", "--frames", "30", "--screenshot", shot3, "--script",
                     "2:light add spot;3:light orbit on;4:density veins;6:propagation softmin 0.05;8:key A;10:light add point"],
            wrap=wrap, timeout=240)
    check("window with lights, density, soft-min and --res auto writes a screenshot", r.returncode == 0
          and os.path.exists(shot3) and "chose N=" in r.stderr, r.stderr)
    density_window(viewer, tmp, wrap)
    # Two devices taking the frames in turn, the window's device showing them, with a debug view
    # (each shown frame's grid from the renderer that drew it) and a resize (new renderers).
    shot4 = os.path.join(tmp, "shot4.png")
    r = run(viewer, ["--size", "640x480", "--frames", "30", "--devices", "2", "--no-vsync", "--screenshot", shot4,
                     "--script", "3:key 1;8:resize 600 460;14:key 0"], wrap=wrap, timeout=240)
    check("window on two devices in turn writes a screenshot", r.returncode == 0 and os.path.exists(shot4)
          and "2 devices taking frames in turn" in r.stderr, r.stderr)
    if os.path.exists(shot4):
        img = read_png(shot4)
        right = window_mask(img)[:, 360:]
        check("the two devices' screenshot shows the object beside the panel", img.shape[:2] == (460, 600)
              and right.mean() > 0.05 and window_mask(img)[:, :300].mean() > 0.3,
              f"shape {img.shape}, object share {right.mean():.3f}")
        check_framed_beside_panel("the two devices' frames are centred beside the panel", img)
    if os.environ.get("STEPMAP_VIEWER_SHOTS"):  # keep the screenshots to look at
        for f in ["shot.png", "shot2.png", "shot3.png", "shot4.png"]:
            if os.path.exists(os.path.join(tmp, f)):
                shutil.copy(os.path.join(tmp, f), os.path.join(os.environ["STEPMAP_VIEWER_SHOTS"], f))
    shutil.rmtree(tmp, ignore_errors=True)
    return 0


def main():
    viewer, mode = sys.argv[1], sys.argv[2]
    if mode == "window":
        code = window(viewer)
        if code == 77:
            return 77
    else:
        headless(viewer, sys.argv[3])
    return cli_common.summary()


if __name__ == "__main__":
    sys.exit(main())
