"""End-to-end tests of stepmap-viewer, as a user (or CI) runs it.

Usage: python3 -m pytest -q tests/viewer_test.py --viewer PATH/stepmap-viewer --render PATH/stepmap-render
CTest runs the headless tests as viewer_headless (-m "not window") and the window's as viewer_window
(-m window).

headless: bad input gives one error line and a nonzero exit; --headless writes N PNG frames that
          show the object and differ from each other only where the object is (it moves);
          scripted input (orbit, light, radiance-only view, CPU reference path) changes the image
          through the same handlers the window uses, and a run is deterministic; a scene file
          renders as stepmap-render renders it (also with --lit-mesh simplified and with
          --draw-mesh simplified, which differ from the full mesh), and every bad scene or glTF
          file of tests/data/bad fails with its message.
window:   under Xvfb (xvfb-run) on lavapipe the window opens, runs a few seconds, survives scripted
          resizes and writes a screenshot that shows the object and the panel. Skipped without
          xvfb-run.
"""
import os
import re
import shutil

import numpy as np
import pytest

from cli_common import Runs, bad_input_args, bad_input_cases, detail, error_lines, read_png, run

HERE = os.path.dirname(os.path.abspath(__file__))
BAD = os.path.join(HERE, "data", "bad")
BAD_CASES = bad_input_cases(BAD)
SCENE = os.path.join(HERE, "data", "scenes", "sphere_side.json")
SIZE = "160x120"
BASE_ARGS = ["--frames", "2", "--dt", "0.1"]


def expect_error(r, substring, code=1):
    """The run exited with `code` and printed one line, holding `substring`."""
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert r.returncode == code and len(lines) == 1 and substring in lines[0], \
        f"exit {r.returncode}, stderr {r.stderr.strip()!r}, expected exit {code} and {substring!r}"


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


def assert_framed_beside_panel(img, panel_right=308):
    """The object is centred in the part of the window right of the panel (Camera::imageShift from
    the panel's span, the default panel at x 8-308): the centroid of its pixels there lies within
    30 pixels of that part's centre. Centred in the whole window instead, the default torus's
    visible part centres 80-140 pixels further left."""
    m = window_mask(img)
    xs = np.nonzero(m[:, panel_right + 4:])[1] + panel_right + 4
    centre = (panel_right + img.shape[1]) / 2
    assert xs.size > 0 and abs(xs.mean() - centre) < 30, \
        f"object centroid x {xs.mean() if xs.size else float('nan'):.1f}, free part's centre {centre:.1f}"


def mean_abs(a, b):
    return float(np.abs(a.astype(float) - b.astype(float)).mean())


def folder_name(name):
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


@pytest.fixture(scope="module")
def viewer_once(viewer):
    """stepmap-viewer, each distinct command run once for the file."""
    return Runs(viewer)


class Frames:
    """frames(name, args): (run, frames as arrays) of `stepmap-viewer --headless --size SIZE --out
    TMP/name args` (no --size with size=None: a scene file's own); run once per name (a name always
    goes with the same arguments)."""

    def __init__(self, viewer_once, tmp):
        self.viewer_once, self.tmp, self.done = viewer_once, tmp, {}

    def __call__(self, name, args, size=SIZE):
        args = (["--size", size] if size else []) + args
        if name in self.done:
            assert self.done[name][0] == args, f"frames {name!r}: run with {self.done[name][0]}, now {args}"
            return self.done[name][1]
        out = os.path.join(self.tmp, name)
        r = self.viewer_once(["--headless", "--out", out] + args)
        imgs = []
        if r.returncode == 0:
            imgs = [read_png(os.path.join(out, f)) for f in sorted(f for f in os.listdir(out) if f.endswith(".png"))]
        self.done[name] = (args, (r, imgs))
        return r, imgs


@pytest.fixture(scope="module")
def frames(viewer_once, tmp):
    return Frames(viewer_once, tmp)


@pytest.fixture(scope="module")
def base(frames):
    """The two frames of the default scene that scripted runs are compared with."""
    r, imgs = frames("base", BASE_ARGS)
    assert r.returncode == 0 and len(imgs) == 2, f"the base run: {detail(r)}"
    return imgs


def scripted(frames, name, script, extra=None):
    """(run, the two frames or None when the run failed) of the default scene with `script`."""
    r, imgs = frames(folder_name(name), BASE_ARGS + (extra or []) + ["--script", script])
    return r, (imgs if r.returncode == 0 and len(imgs) == 2 else None)


def test_help_lists_options_and_controls(viewer):
    r = run(viewer, ["--help"])
    assert r.returncode == 0 and "--headless" in r.stdout and "orbit the camera" in r.stdout, r.stdout[:200]


# (test id, arguments, the one line's text, exit status, environment): bad input, one line, nothing
# run. "{tmp}" in an argument is the test's own temporary folder, which holds an empty file a-file.
NO_DISPLAY = {"DISPLAY": "", "WAYLAND_DISPLAY": ""}
ERRORS = [
    ("resolution below 2", ["--headless", "--res", "1"], 'expected an integer N >= 2 or "auto"', 2, None),
    ("missing glTF", ["--headless", "--mesh", "{tmp}/absent.glb"], "absent.glb", 1, None),
    ("broken glTF", ["--headless", "--mesh", os.path.join(BAD, "truncated.glb")], "truncated.glb", 1, None),
    ("unknown model", ["--headless", "--model", "teapot"], "no such model", 1, None),
    ("zero frames", ["--headless", "--frames", "0"], "--frames: expected an integer >= 1", 2, None),
    ("bad script", ["--headless", "--script", "2:jump 3"], "unknown action", 1, None),
    ("no matching Vulkan device", ["--headless", "--out", "{tmp}/d", "--device", "no-such-gpu"], "no usable Vulkan device", 1,
     None),
    ("--out is a file", ["--headless", "--out", "{tmp}/a-file"], "not a folder", 1, None),
    ("bad size", ["--size", "10x"], "expected WxH", 2, None),
    ("size below 16", ["--headless", "--size", "8x8"], "--size: expected WxH with width and height in 16..16384", 2, None),
    ("bad --tonemap", ["--headless", "--tonemap", "filmic"], "--tonemap: expected none, neutral or aces", 2, None),
    ("two scene files", ["--headless", "a.json", "b.json"], "more than one scene file given (a.json, b.json)", 2, None),
    ("bad screenshot extension", ["--screenshot", "{tmp}/shot.bmp"], "unsupported image format", 2, None),
    ("unknown option", ["--frobnicate"], "unknown option", 2, None),
    ("bad --vertex-lighting", ["--headless", "--vertex-lighting", "half"], "expected off, on or auto", 2, None),
    ("bad --lit-mesh", ["--headless", "--lit-mesh", "half"], "expected full, simplified or auto", 2, None),
    ("bad --draw-mesh", ["--headless", "--draw-mesh", "half"], "expected full, simplified or auto", 2, None),
    ("no display", ["--frames", "1"], "cannot open a window", 1, NO_DISPLAY),
    ("--budget-ms not a number", ["--headless", "--budget-ms", "soon"], "--budget-ms: expected a frame time", 2, None),
    ("--budget-ms with a fixed N", ["--headless", "--res", "32", "--budget-ms", "5"], "cannot be combined with --res 32", 2,
     None),
    ("--res neither N nor auto", ["--headless", "--res", "fine"], 'expected an integer N >= 2 or "auto"', 2, None),
    ("--devices 0", ["--headless", "--devices", "0"], "--devices: expected a device count from 1 to 8", 2, None),
    ("--devices 9", ["--headless", "--devices", "9"], "--devices: expected a device count from 1 to 8", 2, None),
    ("--devices not a number", ["--headless", "--devices", "two"], "--devices: expected a device count from 1 to 8", 2, None),
]
# Bad values in a script are refused when the script is read (one line, exit 1), or when the state refuses.
REFUSED = [("negative intensity", "2:light intensity -1", "must be a number >= 0"),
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
           ("a ninth light", ";".join(["0:light add point"] * 8), "the most a scene may have")]
ERRORS += [(f"refused: {name}", ["--headless", "--frames", "3", "--out", "{tmp}/bad", "--script", script], text, 1, None)
           for name, script, text in REFUSED]


@pytest.mark.parametrize("args, substring, code, env", [c[1:] for c in ERRORS], ids=[c[0] for c in ERRORS])
def test_bad_input_is_one_line(viewer, tmp_path, args, substring, code, env):
    (tmp_path / "a-file").touch()
    expect_error(run(viewer, [a.format(tmp=tmp_path) for a in args], env=env), substring, code)


def test_bad_input_table_is_not_empty():
    assert len(BAD_CASES) >= 10, str(BAD_CASES)


@pytest.fixture(scope="module")
def bad_file_runs(viewer_once, tmp_path_factory):
    """run(file name) -> (run, its output folder) of the viewer given that bad file of tests/data/bad."""
    folders = {}

    def run_bad(fname):
        if fname not in folders:
            folders[fname] = str(tmp_path_factory.mktemp("bad-" + folder_name(fname)))
        out = os.path.join(folders[fname], "d")
        return viewer_once(bad_input_args(fname, folders[fname], BAD) + ["--headless", "--out", out]), out
    return run_bad


@pytest.mark.parametrize("fname, message", BAD_CASES, ids=[fname for fname, _ in BAD_CASES])
def test_bad_file_fails_with_its_message(bad_file_runs, fname, message):
    expect_error(bad_file_runs(fname)[0], message)


@pytest.mark.parametrize("fname", [fname for fname, _ in BAD_CASES])
def test_bad_file_writes_no_output(bad_file_runs, fname):
    r, out = bad_file_runs(fname)
    assert not os.path.exists(out), f"{out} was written: {detail(r)}"


# A scene file starts the viewer where stepmap-render renders it (same renderer, same scene).
def viewer_frame(frames, name, args):
    r, imgs = frames(name, [SCENE, "--frames", "1"] + args, size=None)
    assert r.returncode == 0 and len(imgs) == 1, f"the viewer's frame: {detail(r)}"
    return imgs[0]


def render_image(render_once, tmp, name, args):
    out = os.path.join(tmp, name + ".png")
    r = render_once([SCENE] + args + ["--out", out])
    assert r.returncode == 0, f"stepmap-render: {detail(r)}"
    return read_png(out)


def test_a_scene_file_renders_as_stepmap_render_renders_it(frames, render_once, tmp):
    a, b = viewer_frame(frames, "scene", []), render_image(render_once, tmp, "render", [])
    assert a.shape == b.shape and mean_abs(a, b) < 0.05, \
        f"shapes {a.shape} {b.shape}, mean abs {mean_abs(a, b) if a.shape == b.shape else '-'}"


def test_vertex_lighting_on_draws_the_scene_lit_per_vertex(frames):
    # Close to the per-pixel frame but not equal.
    a, c = viewer_frame(frames, "scene", []), viewer_frame(frames, "vlit", ["--vertex-lighting", "on"])
    assert c.shape == a.shape and 0 < mean_abs(a, c) < 2.0, f"mean abs {mean_abs(a, c) if c.shape == a.shape else '-'}"


@pytest.mark.parametrize("option", ["--lit-mesh", "--draw-mesh"])
def test_simplified_mesh_renders_as_stepmap_render_renders_it_and_not_as_the_full_mesh(frames, render_once, tmp, option):
    # At N = 12, where the sphere's 3k triangles are several to a voxel face: --lit-mesh builds the
    # grid from a simplified copy of the mesh, --draw-mesh draws one, as stepmap-render does.
    d = viewer_frame(frames, option[2:] + "_simplified", ["--res", "12", option, "simplified"])
    e = render_image(render_once, tmp, "render_" + option[2:] + "_simplified", ["--res", "12", option, "simplified"])
    f = render_image(render_once, tmp, "render_full", ["--res", "12"])
    assert d.shape == e.shape == f.shape, f"shapes {d.shape} {e.shape} {f.shape}"
    assert mean_abs(d, e) < 0.05 and mean_abs(e, f) > 0, \
        f"mean abs {mean_abs(d, e)} against stepmap-render, {mean_abs(e, f)} full to simplified"


# The moving default scene: N frames, each showing the object, differing only where it is.
def default_frames(frames):
    return frames("default", ["--frames", "4", "--dt", "0.5"])


def test_headless_writes_4_frames(frames):
    r, imgs = default_frames(frames)
    assert r.returncode == 0 and len(imgs) == 4, detail(r)


@pytest.mark.parametrize("i", range(4))
def test_frame_shows_the_object(frames, i):
    imgs = default_frames(frames)[1]
    assert len(imgs) == 4, "the default run wrote no 4 frames"
    img = imgs[i]
    m = object_mask(img)
    colours = len(np.unique(img[..., :3].reshape(-1, 3), axis=0))
    assert img.shape[:2] == (120, 160) and 0.05 < m.mean() < 0.9 and colours > 100, \
        f"shape {img.shape}, object share {m.mean():.3f}, {colours} colours"


@pytest.mark.parametrize("i", range(3))
def test_frames_differ_where_the_object_moves(frames, i):
    imgs = default_frames(frames)[1]
    assert len(imgs) == 4, "the default run wrote no 4 frames"
    a, b = imgs[i], imgs[i + 1]
    diff = np.abs(a.astype(int) - b.astype(int)).max(axis=2) > 12
    where = object_mask(a) | object_mask(b)
    inside = (diff & where).sum() / max(1, diff.sum())
    assert diff.mean() > 0.01 and inside > 0.99, f"{diff.mean():.4f} of pixels changed, {inside:.4f} of them on the object"


def test_only_frame_files_are_written(frames, tmp):
    # Atomic writes leave no temporaries.
    r, imgs = default_frames(frames)
    assert r.returncode == 0, detail(r)
    leftovers = [f for f in os.listdir(os.path.join(tmp, "default")) if not f.startswith("frame_")]
    assert not leftovers, str(leftovers)


# Scripted input goes through the window's handlers; frame 0 equal (deterministic), frame 1 not.
# (name, script, the least mean difference frame 1 must show, whether frame 0 may differ).
SCRIPTED = [(name, script, least, False) for name, script, least in [
    ("orbit drag", "1:drag 80 0", 1.0), ("light drag", "1:lightdrag 0 120", 0.5),
    ("key L turns the light", "1:key L", 0.5), ("zoom", "1:scroll 3", 1.0),
    ("radiance-only view", "1:key 5", 0.5), ("pause", "0:key space", 0.3),
    ("next deformer (live)", "1:key D", 0.3),
    ("deformer off (new static renderer)", "1:key D;1:key D;1:key D;1:key D", 0.3),
    ("next model", "1:key M", 1.0)]]
# The controls beyond the paper: lights, propagation variants, calibration, density, colour, N.
# A script that acts at frame 0 changes frame 0 too.
SCRIPTED += [(name, script, least, script.startswith("0:")) for name, script, least in [
    ("add a point light", "1:light add point", 0.3),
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
    ("resolution auto (key A)", "1:key A", 0.1),
    ("exposure", "1:exposure 1", 1.0),
    ("tone map", "1:tonemap aces", 0.5)]]


@pytest.mark.parametrize("name, script, first_may_differ", [(c[0], c[1], c[3]) for c in SCRIPTED], ids=[c[0] for c in SCRIPTED])
def test_scripted_input_same_first_frame(frames, base, name, script, first_may_differ):
    r, imgs = scripted(frames, name, script)
    assert imgs is not None, detail(r)
    assert first_may_differ or mean_abs(imgs[0], base[0]) == 0.0, f"{mean_abs(imgs[0], base[0]):.3f}"


@pytest.mark.parametrize("name, script, least", [c[:3] for c in SCRIPTED], ids=[c[0] for c in SCRIPTED])
def test_scripted_input_changes_the_image(frames, base, name, script, least):
    r, imgs = scripted(frames, name, script)
    assert imgs is not None, detail(r)
    assert mean_abs(imgs[1], base[1]) > least, f"mean abs difference {mean_abs(imgs[1], base[1]):.3f} <= {least}"


# A light added and removed again leaves the image as it was; reset (R) takes the lights home.
@pytest.mark.parametrize("name, script", [("light added and removed", "0:light add spot;1:light remove"),
                                          ("reset takes the lights home", "0:light add point;0:light angles 30 10;1:key R"),
                                          ("soft-min and back to exact", "0:propagation softmin 0.1;1:propagation exact")],
                         ids=["light added and removed", "reset", "soft-min and back"])
def test_frame_0_differs_and_frame_1_is_the_base_image(frames, base, name, script):
    r, imgs = scripted(frames, name, script)
    assert imgs is not None, detail(r)
    assert mean_abs(imgs[0], base[0]) > 0.05 and mean_abs(imgs[1], base[1]) == 0.0, \
        f"{mean_abs(imgs[0], base[0]):.3f} {mean_abs(imgs[1], base[1]):.3f}"


# --res auto at the start: the accuracy table's N for the scene's kind, with the reason.
def test_res_auto_chooses_n_says_why_and_renders_at_it(frames):
    r, imgs = frames("res_auto", ["--frames", "1", "--res", "auto"])
    chosen = re.search(r"chose N=(\d+)", r.stderr)
    assert r.returncode == 0 and len(imgs) == 1 and chosen, detail(r)
    assert "accuracy: N=" in r.stderr and "within 5 % of the best" in r.stderr, detail(r)
    assert f"N={chosen.group(1)}, " in r.stderr.splitlines()[-1], detail(r)


def test_res_auto_with_budget_ms_takes_both_bounds(frames):
    r, imgs = frames("budget", ["--frames", "1", "--res", "auto", "--budget-ms", "100000"])
    assert r.returncode == 0 and len(imgs) == 1 and "timing N=" in r.stderr, detail(r)
    assert "the accuracy bound, and it fits the budget" in r.stderr, detail(r)


def test_a_budget_nothing_fits_is_one_error_and_nothing_is_written(viewer, tmp_path):
    out = str(tmp_path / "over-budget")
    r = run(viewer, ["--headless", "--frames", "1", "--budget-ms", "0.001", "--out", out])
    errors = error_lines(r.stderr)
    assert r.returncode == 1 and len(errors) == 1 and "no resolution fits" in errors[0], detail(r)
    assert not os.path.exists(out), f"{out} was written"


# The shell and .npy density kinds: scripted (density shell ..., density npy FILE [scale S]) and by
# key H; a new field with the renderer's sample count goes in live and gives the image a new
# renderer gives; a missing or malformed .npy stops the run with one line naming the file.
@pytest.fixture(scope="module")
def npy_files(tmp):
    """{"npy": an 8x8x8 float32 volume (numpy's a[z, y, x]) with a dense core in a thin medium,
    "broken": its first half, "not_npy": text, "absent": a path with no file}."""
    z, y, x = np.meshgrid(*[np.linspace(-1.0, 1.0, 8)] * 3, indexing="ij")
    files = {name: os.path.join(tmp, f) for name, f in
             [("npy", "core8.npy"), ("broken", "broken.npy"), ("not_npy", "not_a_volume.npy"), ("absent", "absent.npy")]}
    np.save(files["npy"], (0.3 + 12.0 * np.exp(-(x * x + y * y + z * z) / 0.3)).astype(np.float32))
    with open(files["npy"], "rb") as f:
        data = f.read()
    with open(files["broken"], "wb") as f:
        f.write(data[: len(data) // 2])  # a valid header, half the values
    with open(files["not_npy"], "w") as f:
        f.write("these are not numpy bytes\n")
    return files


DENSITIES = {"shell": "1:density shell thickness 0.04 outer_density 1 inner_density 12",
             "shell smooth": "1:density shell thickness 0.06 transition 0.04 inner_density 0.2 samples 48",
             "npy": "1:density npy {npy}",
             "npy scaled": "1:density npy {npy} scale 4"}


def density_frames(frames, npy_files, name, script, extra=None):
    return scripted(frames, "density_" + name, script.format(**npy_files), extra)


def shown(frames, npy_files, name):
    """Frame 1 of the density run `name` of DENSITIES."""
    r, imgs = density_frames(frames, npy_files, name, DENSITIES[name])
    assert imgs is not None, f"density {name}: {detail(r)}"
    return imgs[1]


@pytest.mark.parametrize("name", list(DENSITIES))
def test_density_same_first_frame(frames, base, npy_files, name):
    r, imgs = density_frames(frames, npy_files, name, DENSITIES[name])
    assert imgs is not None, detail(r)
    assert mean_abs(imgs[0], base[0]) == 0.0, f"{mean_abs(imgs[0], base[0]):.3f}"


@pytest.mark.parametrize("name", list(DENSITIES))
def test_density_changes_the_image_and_is_not_black(frames, base, npy_files, name):
    img = shown(frames, npy_files, name)
    m = object_mask(img)
    lit = img[..., :3][m]
    assert mean_abs(img, base[1]) > 0.1 and m.mean() > 0.05 and lit.size and lit.max() > 60, \
        f"mean abs difference {mean_abs(img, base[1]):.3f}, object share {m.mean():.3f}, brightest {lit.max() if lit.size else '-'}"


def test_density_npy_path_s_is_density_npy_path_scale_s(frames, npy_files):
    r, imgs = density_frames(frames, npy_files, "npy_bare_scale", "1:density npy {npy} 4")
    assert imgs is not None, detail(r)
    assert mean_abs(imgs[1], shown(frames, npy_files, "npy scaled")) == 0.0, "images differ"


@pytest.mark.parametrize("a, b", [("npy", "npy scaled"), ("shell", "shell smooth")], ids=["npy scale", "shell keys"])
def test_density_keys_change_the_image(frames, npy_files, a, b):
    diff = mean_abs(shown(frames, npy_files, a), shown(frames, npy_files, b))
    assert diff > 0.1, f"{a} against {b}: {diff:.3f}"


# Live: the same sample count, so Renderer::setMaterial takes the new field; the frame is the one a
# renderer made for it gives (same passes, same inputs).
@pytest.mark.parametrize("name, live, fresh", [
    ("npy scale", "0:density npy {npy};1:density npy scale 4", "npy scaled"),
    ("shell keys", "0:density shell thickness 0.06 transition 0.04 inner_density 5 samples 48;1:density shell inner_density 0.2",
     "shell smooth")], ids=["npy scale", "shell keys"])
def test_density_changed_live_gives_the_image_a_new_renderer_gives(frames, base, npy_files, name, live, fresh):
    r, imgs = density_frames(frames, npy_files, "live_" + name, live)
    assert imgs is not None, detail(r)
    want = shown(frames, npy_files, fresh)
    assert mean_abs(imgs[1], want) == 0.0 and mean_abs(imgs[0], base[0]) > 0.1, \
        f"{mean_abs(imgs[1], want):.4f}, frame 0 against the base {mean_abs(imgs[0], base[0]):.4f}"


# Key H: uniform, core, veins, shell, the loaded volume (only once one is loaded), uniform.
@pytest.mark.parametrize("name, script, want", [
    ("key H three times is shell", "1:key H;1:key H;1:key H", "shell default"),
    ("key H four times, no volume loaded, is uniform", "1:key H;1:key H;1:key H;1:key H", "base"),
    ("key H four times after a volume was loaded is the volume",
     "0:density npy {npy} scale 4;0:density uniform;1:key H;1:key H;1:key H;1:key H", "npy scaled")],
    ids=["three times", "four times", "four times after a volume"])
def test_key_h_steps_through_the_density_kinds(frames, base, npy_files, name, script, want):
    if want == "base":
        want_img = base[1]
    elif want == "shell default":
        r, imgs = density_frames(frames, npy_files, "shell_default", "1:density shell")
        assert imgs is not None, detail(r)
        want_img = imgs[1]
    else:
        want_img = shown(frames, npy_files, want)
    r, imgs = density_frames(frames, npy_files, name, script)
    assert imgs is not None, detail(r)
    assert mean_abs(imgs[1], want_img) == 0.0, f"{mean_abs(imgs[1], want_img):.4f}"


# The CPU reference path sees the same fields.
@pytest.mark.parametrize("name, script", [("shell", "0:density shell inner_density 12"), ("npy", "0:density npy {npy}")])
def test_density_cpu_reference_path_matches_the_gpu(frames, npy_files, name, script):
    r, gpu = density_frames(frames, npy_files, "gpu_" + name, script)
    r2, cpu = density_frames(frames, npy_files, "cpu_" + name, script, ["--reference-cpu"])
    assert gpu is not None and cpu is not None, detail(r) + detail(r2)
    assert all(mean_abs(c, g) < 0.5 for c, g in zip(cpu, gpu)), [mean_abs(c, g) for c, g in zip(cpu, gpu)]


# Bad files and values: one line, exit 1, naming the file or the part that is wrong.
DENSITY_REFUSED = [
    ("missing .npy", "1:density npy {absent}", "absent.npy"),
    ("truncated .npy", "1:density npy {broken}", "broken.npy"),
    ("not a .npy", "1:density npy {not_npy}", "not_a_volume.npy"),
    ("npy with no file loaded", "1:density npy scale 2", "no .npy file loaded yet"),
    ("npy scale negative", "1:density npy {npy} scale -1", "must be a number >= 0"),
    ("npy samples", "1:density npy {npy} samples 8", 'unknown key "samples"'),
    ("shell thickness 0", "1:density shell thickness 0", "must be a number > 0"),
    ("shell key of another kind", "1:density shell contrast 3", 'unknown key "contrast"'),
    ("shell samples", "1:density shell samples 300", "must be an integer >= 2 and <= 256"),
    ("unknown density kind", "1:density marble", "uniform, core, veins or shell")]


@pytest.mark.parametrize("script, text", [c[1:] for c in DENSITY_REFUSED], ids=[c[0] for c in DENSITY_REFUSED])
def test_density_refused(viewer, tmp_path, npy_files, script, text):
    r = run(viewer, ["--headless", "--frames", "3", "--out", str(tmp_path / "density_bad"), "--script",
                            script.format(**npy_files)])
    expect_error(r, text)


def test_a_bad_npy_is_refused_before_anything_runs(viewer, tmp_path, npy_files):
    out = str(tmp_path / "density_bad")
    r = run(viewer, ["--headless", "--frames", "3", "--out", out, "--script",
                            f"0:density core;2:density npy {npy_files['broken']}"])
    assert r.returncode == 1 and f'"2:density npy {npy_files["broken"]}"' in r.stderr, detail(r)
    assert not os.path.exists(out), f"{out} was written"


# The CPU reference path through the viewer gives the GPU's image (to 8-bit rounding).
def test_cpu_reference_path_matches_the_gpu(frames, base):
    r, cpu = frames("cpu", BASE_ARGS + ["--reference-cpu"])
    assert r.returncode == 0 and len(cpu) == 2, detail(r)
    assert all(mean_abs(c, g) < 0.5 for c, g in zip(cpu, base)), [mean_abs(c, g) for c, g in zip(cpu, base)]


# --devices N: the frames taken in turn by N renderers, each brought in line with the state when its
# turn comes, are the files one renderer writes, through live changes and new renderers (a model
# change, a new density field, the deformer switched off and a light added).
DEVICES_ARGS = ["--frames", "9", "--dt", "0.2", "--script",
                "1:drag 40 0;2:key L;3:light orbit on;4:density veins;5:key M;6:key D;7:light add point;8:scroll 2"]


def device_frames(frames, n):
    return frames(f"devices{n}", DEVICES_ARGS + (["--devices", str(n)] if n != 1 else []))


def test_devices_1_writes_9_frames(frames):
    r, one = device_frames(frames, 1)
    assert r.returncode == 0 and len(one) == 9, detail(r)


@pytest.mark.parametrize("n", [2, 3])
def test_devices_n_writes_the_frames_devices_1_writes_bit_for_bit(frames, n):
    one = device_frames(frames, 1)[1]
    r, imgs = device_frames(frames, n)
    assert r.returncode == 0 and len(imgs) == len(one) == 9, detail(r)
    assert all(np.array_equal(a, b) for a, b in zip(imgs, one)), [mean_abs(a, b) for a, b in zip(imgs, one)]


@pytest.mark.parametrize("n", [2, 3])
def test_devices_n_says_so(frames, n):
    r = device_frames(frames, n)[0]
    assert f"{n} devices in turn" in r.stderr, detail(r)


def test_the_frames_of_the_scripted_run_change(frames):
    one = device_frames(frames, 1)[1]
    assert len(one) == 9 and all(mean_abs(one[i], one[i + 1]) > 0 for i in range(8)), \
        [mean_abs(one[i], one[i + 1]) for i in range(len(one) - 1)]


# The window, under Xvfb.
@pytest.fixture(scope="module")
def xvfb():
    """The xvfb-run command line the window tests run the viewer under; skips them without xvfb-run."""
    path = shutil.which("xvfb-run")
    if not path:
        pytest.skip("xvfb-run is not installed (Debian: apt-get install xvfb xauth)")
    return [path, "-a", "-s", "-screen 0 1280x800x24"]


def keep_shot(shot):
    if os.environ.get("STEPMAP_VIEWER_SHOTS") and os.path.exists(shot):  # keep the screenshots to look at
        shutil.copy(shot, os.path.join(os.environ["STEPMAP_VIEWER_SHOTS"], os.path.basename(shot)))


@pytest.fixture(scope="module")
def window_shot(viewer_once, xvfb, tmp):
    """A function: (run, screenshot path) of the viewer's window with `args`, the screenshot `name`."""
    def shoot(name, args):
        shot = os.path.join(tmp, name)
        r = viewer_once(args + ["--screenshot", shot], wrap=xvfb, timeout=240)
        keep_shot(shot)
        return r, shot
    return shoot


def screenshot(window_shot, name, args):
    """The screenshot as an array; fails when the run did not write it."""
    r, shot = window_shot(name, args)
    assert r.returncode == 0 and os.path.exists(shot), detail(r)
    return read_png(shot)


FIRST = ("shot.png", ["--size", "640x480", "--frames", "30"])


@pytest.mark.window
def test_window_runs_30_frames_and_writes_a_screenshot(window_shot):
    r, shot = window_shot(*FIRST)
    assert r.returncode == 0 and os.path.exists(shot), detail(r)


@pytest.mark.window
def test_window_screenshot_is_the_window_size(window_shot):
    img = screenshot(window_shot, *FIRST)
    assert img.shape[:2] == (480, 640), str(img.shape)


@pytest.mark.window
def test_window_screenshot_is_not_blank_or_one_colour(window_shot):
    colours = len(np.unique(screenshot(window_shot, *FIRST)[..., :3].reshape(-1, 3), axis=0))
    assert colours > 200, f"{colours} colours"


@pytest.mark.window
def test_window_screenshot_shows_the_object_beside_the_panel(window_shot):
    right = window_mask(screenshot(window_shot, *FIRST))[:, 360:]  # right of the panel
    assert right.mean() > 0.05, f"object share {right.mean():.3f}"


@pytest.mark.window
def test_window_screenshot_shows_the_panel(window_shot):
    left = window_mask(screenshot(window_shot, *FIRST))[:, :300]
    assert left.mean() > 0.3, f"panel share {left.mean():.3f}"


@pytest.mark.window
def test_window_object_is_centred_beside_the_panel_not_behind_it(window_shot):
    assert_framed_beside_panel(screenshot(window_shot, *FIRST))


# Resizes and vsync toggles recreate the swapchain (and resize the renderer's image); hiding the
# panel shows more object.
RESIZED = ("shot2.png", ["--size", "640x480", "--frames", "40", "--no-vsync", "--script",
                         "4:resize 500 400;8:key V;10:key tab;14:key V;18:resize 720 360"])


@pytest.mark.window
def test_window_resized_with_the_panel_hidden_writes_a_screenshot(window_shot):
    r, shot = window_shot(*RESIZED)
    assert r.returncode == 0 and os.path.exists(shot), detail(r)


@pytest.mark.window
def test_window_screenshot_has_the_resized_size(window_shot):
    img = screenshot(window_shot, *RESIZED)
    assert img.shape[:2] == (360, 720), str(img.shape)


@pytest.mark.window
def test_window_without_the_panel_the_object_is_in_the_middle(window_shot):
    m = window_mask(screenshot(window_shot, *RESIZED))
    xs = np.nonzero(m[48:])[1]  # below the hint line at the top left
    assert m[:, 250:470].mean() > 0.1 and m[:, :60].mean() < 0.1 and xs.size > 0 and abs(xs.mean() - 360) < 30, \
        f"middle {m[:, 250:470].mean():.3f}, left edge {m[:, :60].mean():.3f}, " \
        f"centroid x {xs.mean() if xs.size else float('nan'):.1f}"


@pytest.mark.window
def test_window_with_lights_density_softmin_and_res_auto_writes_a_screenshot(window_shot):
    # The panel with every new control showing: several lights (a spot), a density, soft-min, N chosen.
    r, shot = window_shot("shot3.png", ["--size", "900x700", "--frames", "30", "--script",
                                        "2:light add spot;3:light orbit on;4:density veins;6:propagation softmin 0.05;"
                                        "8:key A;10:light add point"])
    assert r.returncode == 0 and os.path.exists(shot) and "chose N=" in r.stderr, detail(r)


DENSITY_SHOT = "shot_density.png"


@pytest.fixture(scope="module")
def density_window_args(tmp):
    """The window with the shell and then a .npy volume (the panel shows its path, size and scale)."""
    npy = os.path.join(tmp, "ramp.npy")
    np.save(npy, np.linspace(0.2, 6.0, 6 * 5 * 4, dtype=np.float32).reshape(6, 5, 4))
    return ["--size", "900x800", "--frames", "20", "--script", f"2:density shell thickness 0.04 inner_density 12;6:density npy {npy} scale 2"]


@pytest.mark.window
def test_window_with_a_shell_then_a_npy_volume_writes_a_screenshot(window_shot, density_window_args):
    r, shot = window_shot(DENSITY_SHOT, density_window_args)
    assert r.returncode == 0 and os.path.exists(shot), detail(r)


@pytest.mark.window
def test_window_npy_volume_screenshot_shows_the_object(window_shot, density_window_args):
    m = window_mask(screenshot(window_shot, DENSITY_SHOT, density_window_args))[:, 360:]
    assert m.mean() > 0.05, f"object share {m.mean():.3f}"


# Two devices taking the frames in turn, the window's device showing them, with a debug view (each
# shown frame's grid from the renderer that drew it) and a resize (new renderers).
TWO_DEVICES = ("shot4.png", ["--size", "640x480", "--frames", "30", "--devices", "2", "--no-vsync",
                             "--script", "3:key 1;8:resize 600 460;14:key 0"])


@pytest.mark.window
def test_window_on_two_devices_in_turn_writes_a_screenshot(window_shot):
    r, shot = window_shot(*TWO_DEVICES)
    assert r.returncode == 0 and os.path.exists(shot) and "2 devices taking frames in turn" in r.stderr, detail(r)


@pytest.mark.window
def test_window_two_devices_screenshot_shows_the_object_beside_the_panel(window_shot):
    img = screenshot(window_shot, *TWO_DEVICES)
    right = window_mask(img)[:, 360:]
    assert img.shape[:2] == (460, 600) and right.mean() > 0.05 and window_mask(img)[:, :300].mean() > 0.3, \
        f"shape {img.shape}, object share {right.mean():.3f}"


@pytest.mark.window
def test_window_two_devices_frames_are_centred_beside_the_panel(window_shot):
    assert_framed_beside_panel(screenshot(window_shot, *TWO_DEVICES))


# The display look (the panel's exposure controls, --script exposure / tonemap): the draw applies
# it, so the frames show it. Paused at frame 0, so frame 1 differs by the look alone.
def srgb_to_linear(img):
    c = img[..., :3].astype(float) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def paused_pair(frames, name, change):
    r, imgs = frames(name, BASE_ARGS + ["--script", "0:key space;" + change])
    assert r.returncode == 0 and len(imgs) == 2, detail(r)
    return r, imgs


def test_exposure_plus_one_ev_doubles_the_linear_level(frames):
    _, (before, after) = paused_pair(frames, "exposure +1 EV", "1:exposure 1")
    a, b = srgb_to_linear(before), srgb_to_linear(after)
    # Pixels well above the 8-bit steps and below full scale after the change.
    usable = (a > 0.05) & (b < 0.9)
    ratio = b[usable] / a[usable]
    assert usable.sum() > 1000 and abs(np.median(ratio) - 2.0) < 0.05, \
        f"{usable.sum()} pixels, median ratio {np.median(ratio) if usable.any() else float('nan'):.3f}"


def test_neutral_tone_map_compresses_what_would_clip(frames):
    _, (_, plain) = paused_pair(frames, "exposure +3 EV", "1:exposure 3")
    _, (_, mapped) = paused_pair(frames, "exposure +3 EV, neutral", "1:exposure 3;1:tonemap neutral")
    m = object_mask(plain)
    clipped = lambda img: float((img[..., :3][m] >= 254).any(axis=1).mean())
    assert clipped(plain) > 0.05 and clipped(mapped) < 0.5 * clipped(plain), (clipped(plain), clipped(mapped))
    assert (mapped[..., :3].astype(int) <= plain[..., :3].astype(int) + 1).all(), "the tone map brightened a pixel"


def test_auto_exposure_says_what_it_chose_and_keeps_the_object_in_range(frames):
    r, (_, img) = paused_pair(frames, "exposure auto", "1:exposure auto")
    lines = [line for line in r.stderr.splitlines() if "exposure auto:" in line]
    assert len(lines) == 1 and " EV " in lines[0], detail(r)
    m = object_mask(img)
    clipped = float((img[..., :3][m] >= 254).any(axis=1).mean())
    level = float(img[..., :3][m].mean()) / 255.0
    assert clipped <= 0.02 and 0.2 <= level <= 0.7, f"{clipped:.3f} clipped, mean level {level:.2f}: {lines[0]}"


# A model chosen live is framed as stepmap-render --mesh frames it: upright, centred, its screen box
# 40-90 % of the image's shorter side; the next model (M) too.
def test_a_model_switch_frames_the_model(frames):
    r, imgs = frames("bunny then dragon", ["--frames", "2", "--dt", "0", "--model", "bunny", "--script", "1:key M"])
    assert r.returncode == 0 and len(imgs) == 2, detail(r)
    for name, img in zip(["bunny", "dragon"], imgs):
        m = object_mask(img)
        ys, xs = np.nonzero(m)
        assert xs.size > 0, f"{name}: no object pixels"
        short = min(img.shape[0], img.shape[1])
        cover = max(xs.max() - xs.min() + 1, ys.max() - ys.min() + 1) / short
        centre = ((xs.min() + xs.max()) / 2 / img.shape[1], (ys.min() + ys.max()) / 2 / img.shape[0])
        assert 0.4 <= cover <= 0.9 and all(abs(c - 0.5) < 0.12 for c in centre), \
            f"{name}: box covers {cover:.2f} of the shorter side, centred at {centre}"
