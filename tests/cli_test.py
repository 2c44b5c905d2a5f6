"""End-to-end tests of stepmap-render, as a user runs it (CTest: cli_render).

- Every bad input in tests/data/bad/ (listed in its README with the message it must produce) makes
  stepmap-render exit with status 1, print that message in one `error:` line, and write no image
  (a bad .npy density volume through a scene file that names it).
- A missing output folder, a missing scene file, no matching device and a grid too big for the
  device (which names the largest N that fits) do too; usage errors (a resolution below 2, an
  unsupported output extension, a bad or missing value, options that conflict) exit 2 with one line.
- The default scene renders to a PNG, and --dump-grid writes every field with grid.json; --stats
  says how many of the image's pixels the draw cleared and rasterized (all, in a first frame).
  --dump-scene writes scene.json with every field, the mesh's path as given.
- A mesh with zero-area triangles renders, with one warning that counts them.
- An open mesh (assets/bunny_open.glb) renders with a boundary-edge warning.
- --deform/--time render deformed frames (different at two times); their mistakes are one line.
- Scenes with a .npy density volume and a shell render; --stats shows the density field's memory.
- --vertex-lighting on lights the vertices, off (the default) the pixels, as --stats says; a bad
  mode is one line.
- --lit-mesh simplified builds the grid from fewer triangles than full (the default), as --stats
  says, and the images differ; a bad mode is one line.
- --draw-mesh simplified draws fewer triangles than full (the default), within a pixel of the
  surface, as --stats says; the image is close to the full mesh's but not the same; a bad mode is
  one line.
- --res auto picks the N that docs/accuracy/auto_res.json gives for the scene's kind and method, and
  says why; --budget-ms picks the largest N whose printed frame time fits (consistent with the
  times it prints; no speed is asserted); both together take the smaller; bad values are one line.
Usage: python3 -m pytest -q tests/cli_test.py --render PATH/stepmap-render
"""
import json
import os
import re
import shutil

import numpy as np
from PIL import Image
import pytest

from cli_common import ROOT, bad_input_args, bad_input_cases, detail, error_lines, read_bytes, run

SCENES = os.path.join(ROOT, "tests", "data", "scenes")
BAD_CASES = bad_input_cases()


def expect_error(render, args, substring, out):
    """`render args --out out` exits 1 with one error line holding `substring` and writes nothing."""
    r = run(render, args + ["--out", out])
    lines = error_lines(r.stderr)
    assert r.returncode == 1 and len(lines) == 1 and substring in lines[0], f"{detail(r)}, expected {substring!r}"
    assert not os.path.exists(out), f"{out} was written"


def test_bad_input_table_is_not_empty():
    assert len(BAD_CASES) >= 10, f"{len(BAD_CASES)} rows in tests/data/bad/README.md"


@pytest.mark.parametrize("fname, message", BAD_CASES, ids=[fname for fname, _ in BAD_CASES])
def test_bad_input(render, tmp_path, fname, message):
    expect_error(render, bad_input_args(fname, str(tmp_path)), message, str(tmp_path / "out.png"))


# (test id, arguments, the error line's text, the output's name): exit 1, nothing written.
# "{tmp}" in an argument is the test's own temporary folder.
RUNTIME_ERRORS = [
    ("missing output folder", [], "does not exist", "nope/out.png"),
    ("missing scene file", ["{tmp}/absent.json"], "absent.json", "out.png"),
    ("no matching Vulkan device", ["--device", "no-such-gpu"], "no usable Vulkan device; found", "out.png"),
    ("--deform animation on a mesh without one", ["--deform", "animation"], "has no glTF animation", "out.png"),
]


@pytest.mark.parametrize("args, substring, out", [c[1:] for c in RUNTIME_ERRORS], ids=[c[0] for c in RUNTIME_ERRORS])
def test_runtime_error(render, tmp_path, args, substring, out):
    expect_error(render, [a.format(tmp=tmp_path) for a in args], substring, str(tmp_path / out))


# (test id, arguments, the text of the one error line): exit 2, nothing written.
USAGE_ERRORS = [
    ("resolution below 2", ["--res", "1"], '--res: expected an integer N >= 2 or "auto", got "1"'),
    ("--res neither N nor auto", ["--res", "fine"], '--res: expected an integer N >= 2 or "auto", got "fine"'),
    ("unsupported extension", ["--out", "out.bmp"], "unsupported image format"),
    ("size below 16", ["--size", "8x8"], "--size: expected WxH with width and height in 16..16384"),
    ("--cutoff out of range", ["--cutoff", "1"], "--cutoff: expected a number in [0, 1)"),
    ("--msaa not a sample count", ["--msaa", "3"], "--msaa: expected 1, 2, 4 or 8 samples"),
    ("--out without a value", ["--out"], "--out needs a value"),
    ("two scene files", ["a.json", "b.json"], "more than one scene file given (a.json, b.json)"),
    ("unknown deformer", ["--deform", "wobble"], "unknown deformer"),
    ("--time needs a number", ["--time", "soon"], "--time"),
    ("--softmin out of range", ["--softmin", "-1"], "--softmin: expected a temperature in [0, 10]"),
    ("--propagation with an unknown method", ["--propagation", "dijkstra"],
     "--propagation: expected exact, softmin, multi or fluence"),
    ("--propagation fluence with --softmin", ["--propagation", "fluence", "--softmin", "0.1"], "cannot be combined"),
    ("--fluence-terms with an unknown term", ["--propagation", "fluence", "--fluence-terms", "single,sometimes"],
     "--fluence-terms: expected all, none or a list of unscattered, single and exit"),
    ("--fluence-terms with the step map", ["--propagation", "exact", "--fluence-terms", "none"],
     "--fluence-terms is only for the fluence method"),
    ("--material with an unknown name", ["--material", "jade"], "--material: unknown material \"jade\""),
    ("--size-mm without --material", ["--size-mm", "40"], "--size-mm is only for --material"),
    ("--size-mm out of range", ["--material", "marble", "--size-mm", "0"], "--size-mm: expected a size in [0.01, 1e6]"),
    ("--exposure not a number", ["--exposure", "bright"], "--exposure: expected auto or a number of stops in [-20, 20]"),
    ("--exposure out of range", ["--exposure", "40"], "--exposure: expected auto or a number of stops in [-20, 20]"),
    ("--tonemap with an unknown curve", ["--tonemap", "filmic"], "--tonemap: expected none, neutral or aces"),
    ("--multi out of range", ["--multi", "9"], "--multi: expected a cluster count from 1 to 8"),
    ("--vertex-lighting with a bad mode", ["--vertex-lighting", "sometimes"], "--vertex-lighting: expected off, on or auto"),
    ("--lit-mesh with a bad mode", ["--lit-mesh", "coarse"], "--lit-mesh: expected full, simplified or auto"),
    ("--draw-mesh with a bad mode", ["--draw-mesh", "coarse"], "--draw-mesh: expected full, simplified or auto"),
    ("--technique with an unknown name", ["--technique", "raytraced"], "--technique: expected voxel, thickness or screen-space"),
    ("unknown option", ["--frobnicate"], "unknown option"),
    ("--budget-ms with a fixed N", ["--res", "32", "--budget-ms", "10"], "cannot be combined with --res 32"),
] + [(f"--budget-ms {bad} refused", ["--budget-ms", bad], "--budget-ms: expected a frame time") for bad in ["0", "-5", "soon", "inf"]]


@pytest.mark.parametrize("args, substring", [c[1:] for c in USAGE_ERRORS], ids=[c[0] for c in USAGE_ERRORS])
def test_usage_error_exits_2(render, tmp_path, args, substring):
    out = str(tmp_path / "out.png")
    r = run(render, ["--out", out] + [a.format(tmp=tmp_path) for a in args], cwd=str(tmp_path))
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert r.returncode == 2 and len(lines) == 1 and lines[0].startswith("stepmap-render: error: ") \
        and substring in lines[0], f"{detail(r)}, expected {substring!r}"
    assert not os.path.exists(out) and os.listdir(tmp_path) == [], f"{os.listdir(tmp_path)} was written"


def test_grid_too_big_for_the_device_names_the_largest_n_that_fits(render, tmp_path):
    # The torus at N = 1024 needs a 5 GiB light-sum buffer, above any device's storage buffer range.
    out = str(tmp_path / "out.png")
    r = run(render, ["--res", "1024", "--out", out])
    errors = error_lines(r.stderr)
    assert r.returncode == 1 and len(errors) == 1 and "does not fit this device" in errors[0], detail(r)
    assert re.search(r"the largest resolution that fits is [1-9][0-9]*$", errors[0]), detail(r)
    assert not os.path.exists(out), f"{out} was written"


TWIST_TIMES = ["0.25", "1.25"]


def twisted_frame(render_once, tmp, t):
    out = os.path.join(tmp, f"twist_{t}.png")
    return render_once(["--deform", "twist", "--amplitude", "1.5", "--time", t, "--res", "16", "--size", "64x64",
                        "--stats", "--out", out]), out


@pytest.mark.parametrize("t", TWIST_TIMES)
def test_twisted_frame_renders(render_once, tmp, t):
    r, _ = twisted_frame(render_once, tmp, t)
    assert r.returncode == 0 and "deform" in r.stdout and f"t = {t}" in r.stdout, detail(r)


def test_twisted_frames_at_two_times_differ(render_once, tmp):
    (_, a), (_, b) = (twisted_frame(render_once, tmp, t) for t in TWIST_TIMES)
    assert os.path.exists(a) and os.path.exists(b), "a twisted frame is missing"
    assert read_bytes(a) != read_bytes(b), "the frames at two times are the same"


def test_softmin_runs_the_softmin_pass(render_once, tmp):
    soft = os.path.join(tmp, "soft.png")
    r = render_once(["--softmin", "0.1", "--res", "12", "--stats", "--out", soft])
    assert r.returncode == 0 and os.path.exists(soft) and "softmin" in r.stdout, detail(r)


# Density volumes and shells: a scene that names the committed .npy field renders, and --stats
# shows the density field's memory; a homogeneous medium keeps none.
FIELD = os.path.join(ROOT, "tests", "data", "references", "fields", "strata_32.npy")
DENSITY_KINDS = [("npy", {"kind": "npy", "file": FIELD, "scale": 0.5}, "density field 128.0 KiB"),
                 ("shell", {"kind": "shell", "thickness": 0.08, "samples": 24}, "density field 54.0 KiB"),
                 ("uniform", {"kind": "uniform"}, "homogeneous medium: no density field")]


@pytest.mark.parametrize("kind, density, memory", DENSITY_KINDS, ids=[k[0] for k in DENSITY_KINDS])
def test_density_kind_renders_and_stats_show_its_memory(render, tmp_path, kind, density, memory):
    scene = str(tmp_path / f"sphere_{kind}.json")
    with open(scene, "w") as f:
        json.dump({"mesh": "procedural:sphere", "resolution": 16, "image": {"width": 64, "height": 64},
                   "material": {"density": density}}, f)
    image = str(tmp_path / f"sphere_{kind}.png")
    r = run(render, [scene, "--stats", "--out", image])
    assert r.returncode == 0 and os.path.exists(image) and memory in r.stdout, detail(r)


def test_propagation_fluence_runs_the_fluence_pass_and_reports_its_solve(render_once, tmp):
    fluence = os.path.join(tmp, "fluence.png")
    r = render_once(["--propagation", "fluence", "--res", "12", "--stats", "--out", fluence])
    assert r.returncode == 0 and os.path.exists(fluence), detail(r)
    assert "fluence " in r.stdout and "V-cycles" in r.stdout and "propagate" not in r.stdout, detail(r)


@pytest.mark.parametrize("technique, passes", [("thickness", ["lightdepth", "thickness"]),
                                               ("screen-space", ["lightdepth", "irradiance", "ssblur"])])
def test_technique_runs_its_passes_and_no_voxel_pass(render_once, tmp, technique, passes):
    out = os.path.join(tmp, f"technique_{technique}.png")
    r = render_once(["--technique", technique, "--size", "96x80", "--stats", "--out", out])
    assert r.returncode == 0 and os.path.exists(out), detail(r)
    for p in passes + ["draw", "readback"]:
        assert re.search(rf"^  {p} ", r.stdout, re.M), f"no {p} pass: {detail(r)}"
    for p in ["voxelize", "light", "propagate", "fluence", "radiance", "shade"]:
        assert not re.search(rf"^  {p} ", r.stdout, re.M), f"voxel pass {p} ran: {detail(r)}"


# --fluence-terms: the near-surface terms on and off.
FLUENCE_TERMS = ["none", "all", "exit"]


def fluence_terms_image(render_once, tmp, terms):
    out = os.path.join(tmp, f"fluence_{terms}.png")
    return render_once(["--propagation", "fluence", "--fluence-terms", terms, "--res", "12", "--out", out]), out


@pytest.mark.parametrize("terms", FLUENCE_TERMS)
def test_fluence_terms_render(render_once, tmp, terms):
    r, out = fluence_terms_image(render_once, tmp, terms)
    assert r.returncode == 0 and os.path.exists(out), detail(r)


def test_fluence_terms_change_the_image(render_once, tmp):
    files = {t: fluence_terms_image(render_once, tmp, t)[1] for t in FLUENCE_TERMS}
    assert all(os.path.exists(f) for f in files.values()), f"missing: {[f for f in files.values() if not os.path.exists(f)]}"
    images = {t: read_bytes(f) for t, f in files.items()}
    assert images["none"] != images["all"], "--fluence-terms none and all give the same image"
    assert images["exit"] != images["none"], "--fluence-terms exit and none give the same image"
    assert images["exit"] != images["all"], "--fluence-terms exit and all give the same image"


def test_multi_runs_the_several_maps_pass(render_once, tmp):
    several = os.path.join(tmp, "multi.png")
    r = render_once(["--multi", "3", "--res", "12", "--stats", "--out", several])
    assert r.returncode == 0 and os.path.exists(several) and "multisources" in r.stdout, detail(r)


# --vertex-lighting: on lights the vertices, off (the default) the pixels; --stats says which.
VERTEX_LIGHTING = [("on", "draw lit per vertex"), ("off", "draw lit per pixel"), (None, "draw lit per pixel")]


def lit_image(render_once, tmp, mode):
    out = os.path.join(tmp, f"lit_{mode}.png")
    args = ["--res", "12", "--size", "96x96", "--stats", "--out", out] + (["--vertex-lighting", mode] if mode else [])
    return render_once(args), out


@pytest.mark.parametrize("mode, says", VERTEX_LIGHTING, ids=["on", "off", "default"])
def test_vertex_lighting_renders_and_stats_say_how(render_once, tmp, mode, says):
    r, out = lit_image(render_once, tmp, mode)
    assert r.returncode == 0 and os.path.exists(out) and says in r.stdout, f"expected {says!r}: {detail(r)}"


def test_vertex_lighting_images_differ_and_the_default_is_per_pixel(render_once, tmp):
    on, off, default = (read_bytes(lit_image(render_once, tmp, mode)[1]) for mode in ["on", "off", None])
    assert on != off, "per-vertex and per-pixel images are the same"
    assert off == default, "the default image is not the per-pixel one"


# --lit-mesh simplified builds and lights the grid from a simplified copy within a fifth of a voxel;
# --draw-mesh simplified draws a simplified copy within a pixel of the surface; full (the default)
# takes the mesh's own triangles. --stats says which, and how many.
MESH_CHOICES = {
    "--lit-mesh": {"res": "24", "says": "voxel grid built and lit from", "unit": "voxels", "bound": 0.2, "what": "the grid"},
    "--draw-mesh": {"res": "12", "says": "drawn from", "unit": "pixels", "bound": 1.0, "what": "the draw"},
}


def mesh_choice_image(render_once, tmp, option, mode):
    out = os.path.join(tmp, f"{option[2:]}_{mode}.png")
    args = ["--res", MESH_CHOICES[option]["res"], "--size", "96x96", "--stats", "--out", out] + ([option, mode] if mode else [])
    return render_once(args), out


@pytest.mark.parametrize("mode", ["simplified", "full", None], ids=["simplified", "full", "default"])
@pytest.mark.parametrize("option", list(MESH_CHOICES))
def test_mesh_choice_renders_and_stats_say_which_triangles(render_once, tmp, option, mode):
    c = MESH_CHOICES[option]
    r, out = mesh_choice_image(render_once, tmp, option, mode)
    assert r.returncode == 0 and os.path.exists(out), detail(r)
    m = re.search(r"mesh (\d+) triangles", r.stdout)
    assert m, f"--stats names no mesh triangle count: {detail(r)}"
    if mode == "simplified":
        copy = re.search(c["says"] + r" a simplified copy of the mesh: (\d+) triangles, within ([0-9.e-]+) " + c["unit"], r.stdout)
        assert copy and int(copy.group(1)) < int(m.group(1)) and float(copy.group(2)) <= c["bound"], \
            f"{c['what']} should take fewer triangles, within {c['bound']} {c['unit']}: {detail(r)}"
    else:
        own = re.search(c["says"] + r" the mesh's own (\d+) triangles", r.stdout)
        assert own and own.group(1) == m.group(1), f"{c['what']} should take the mesh's own triangles: {detail(r)}"


@pytest.mark.parametrize("option", list(MESH_CHOICES))
def test_mesh_choice_simplified_gives_another_image_and_the_default_is_full(render_once, tmp, option):
    simplified, full, default = (read_bytes(mesh_choice_image(render_once, tmp, option, mode)[1])
                                 for mode in ["simplified", "full", None])
    assert simplified != full, f"{option} simplified gives the full mesh's image"
    assert full == default, f"{option}: the default image is not the full mesh's"


# The default scene, its grid dump and its stats.
@pytest.fixture(scope="module")
def default_scene(render_once, tmp):
    """(run, image, grid dump folder) of the default scene by the step map at N = 16 with --dump-grid and --stats."""
    out, dump = os.path.join(tmp, "out.png"), os.path.join(tmp, "grid")
    return render_once(["--out", out, "--dump-grid", dump, "--stats", "--res", "16", "--propagation", "exact"]), out, dump


def test_the_default_scene_is_the_framed_skin_bunny_by_the_fluence_method(render, tmp_path):
    # With no scene file: the assets' bunny in skin (skin1), framed, by the fluence method, auto-exposed.
    out = str(tmp_path / "default.png")
    r = run(render, ["--res", "16", "--stats", "--out", out])
    assert r.returncode == 0 and os.path.getsize(out) > 1000, detail(r)
    assert "fluence " in r.stdout and "V-cycles" in r.stdout and "propagate" not in r.stdout, detail(r)
    assert re.search(r"mesh \d+ triangles", r.stdout) and "mesh 4096 triangles" not in r.stdout, detail(r)
    m = re.search(r"exposure auto: ([-+0-9.]+) EV \(tonemap neutral\): ([0-9.]+) % of the object's (\d+) pixels at full scale, "
                  r"mean level (\d+) %", r.stderr)
    assert m and float(m.group(2)) <= 2.0 and 20 <= int(m.group(4)) <= 70, detail(r)
    # The image as written: the object's pixels (those not the background's colour) match what was said.
    img = np.asarray(Image.open(out).convert("RGB"), dtype=np.float64) / 255.0
    background = img[0, 0]
    obj = np.any(np.abs(img - background) > 1.5 / 255.0, axis=2)
    assert abs(int(obj.sum()) - int(m.group(3))) <= 0.02 * int(m.group(3)), (int(obj.sum()), m.group(3))
    assert (img[obj].max(axis=1) >= 254.5 / 255.0).mean() <= 0.02
    assert 0.2 <= img[obj].mean() <= 0.7, img[obj].mean()
    # Asking for a method or an exposure keeps the step map or the linear image.
    r = run(render, ["--res", "16", "--propagation", "exact", "--exposure", "0", "--stats", "--out", out])
    assert r.returncode == 0 and "propagate" in r.stdout and "exposure auto" not in r.stderr, detail(r)


@pytest.mark.parametrize("method", [["--propagation", "exact"], ["--softmin", "0.05"], ["--multi", "4"],
                                    ["--propagation", "fluence"]], ids=["exact", "softmin", "multi", "fluence"])
def test_the_default_scene_with_auto_exposure_is_in_range_for_every_method(render, tmp_path, method):
    # The PNG of the default scene with --exposure auto: at most 2 % of the object's pixels at full
    # scale, the object's mean between 20 % and 70 % of full scale, whatever the method.
    out = str(tmp_path / "default.png")
    r = run(render, ["--res", "16", "--exposure", "auto", "--out", out] + method)
    assert r.returncode == 0 and "exposure auto:" in r.stderr, detail(r)
    img = np.asarray(Image.open(out).convert("RGB"), dtype=np.float64) / 255.0
    obj = np.any(np.abs(img - img[0, 0]) > 1.5 / 255.0, axis=2)
    clipped = float((img[obj].max(axis=1) >= 254.5 / 255.0).mean())
    assert obj.sum() > 1000 and clipped <= 0.02 and 0.2 <= img[obj].mean() <= 0.7, (int(obj.sum()), clipped, img[obj].mean())


def test_material_list_prints_every_preset(render):
    r = run(render, ["--material", "list"])
    assert r.returncode == 0, detail(r)
    names = [line.split()[0] for line in r.stdout.splitlines()[1:]]
    assert names == ["apple", "chicken1", "chicken2", "cream", "ketchup", "marble", "potato", "skimmilk", "skin1", "skin2",
                     "wholemilk"], r.stdout
    assert "sigma_s' 2.19 2.62 3.00  sigma_a 0.0021 0.0041 0.0071" in r.stdout, r.stdout


def test_mesh_is_framed_and_takes_a_material(render, tmp_path):
    dump = str(tmp_path / "dump")
    r = run(render, ["--mesh", os.path.join(ROOT, "assets", "dragon.glb"), "--material", "skin1", "--size-mm", "120", "--res", "16",
                     "--dump-scene", dump, "--out", str(tmp_path / "dragon.png")])
    assert r.returncode == 0, detail(r)
    with open(os.path.join(dump, "scene.json")) as f:
        scene = json.load(f)
    # The dragon's own orientation (no rotation), and skin1's coefficients for a 120 mm dragon.
    rows = scene["object_to_world"]
    assert all(abs(rows[i][j] - (1.0 if i == j else 0.0)) < 1e-6 for i in range(3) for j in range(3)), rows
    assert abs(scene["sigma_a"][2] - 0.48 * 120.0) < 1e-2 * 0.48 * 120.0, scene["sigma_a"]
    assert "exposure auto" in r.stderr, detail(r)


def test_default_scene_renders(default_scene):
    r, out, _ = default_scene
    assert r.returncode == 0 and os.path.getsize(out) > 1000, detail(r)


def test_stats_print_every_pass(default_scene):
    r = default_scene[0]
    missing = [p for p in ["voxelize", "light", "propagate", "radiance", "shade", "draw"] if p not in r.stdout]
    assert not missing, f"--stats names no {missing}: {r.stdout}"


def test_stats_say_the_first_frame_draw_covered_the_whole_image(default_scene):
    # A single frame's draw clears and rasterizes the whole image (256x256, the default size);
    # later frames only the object's rectangle (renderer_live_test).
    r = default_scene[0]
    m = re.search(r"draw cleared and rasterized (\d+) of the image's (\d+) pixels", r.stdout)
    assert m is not None and int(m.group(2)) == 256 * 256 and int(m.group(1)) == int(m.group(2)), r.stdout


def read_grid_json(default_scene):
    with open(os.path.join(default_scene[2], "grid.json")) as f:
        return json.load(f)


def test_grid_json_fields(default_scene):
    grid = read_grid_json(default_scene)
    assert all(k in grid for k in ["dims", "origin", "voxel_size", "cutoff"]) and max(grid["dims"]) == 18, str(grid)


def test_grid_json_has_exactly_its_documented_fields(default_scene):
    grid = read_grid_json(default_scene)
    assert list(grid) == ["dims", "array_shape", "origin", "voxel_size", "cutoff", "cutoff_depth", "channels", "note"], str(grid)
    assert grid["array_shape"] == grid["dims"][::-1] and grid["channels"] in (1, 3), str(grid)
    assert all(isinstance(v, (int, float)) for v in grid["origin"] + [grid["voxel_size"], grid["cutoff"]]), str(grid)
    assert grid["voxel_size"] > 0 and grid["cutoff_depth"] > 0, str(grid)


@pytest.mark.parametrize("field", ["solid", "surface", "a", "w", "cost"])
def test_grid_dump_array_has_the_grid_shape(default_scene, field):
    dims = read_grid_json(default_scene)["dims"]
    shape = np.load(os.path.join(default_scene[2], field + ".npy")).shape
    assert shape == (dims[2], dims[1], dims[0]), f"{field}.npy: {shape} vs dims {dims}"


SCENE_JSON_FIELDS = ["mesh", "mesh_source", "triangles", "object_to_world", "sigma_s", "sigma_a", "g", "transmittance",
                     "colour", "specular", "calibration", "radiance_scale", "light", "lights", "camera", "image",
                     "background", "density"]


def test_dump_scene_writes_every_field_and_the_mesh_path_as_given(render, tmp_path):
    # A file name with a quote, a backslash and a tab: JSON must escape each, and keep them.
    mesh = str(tmp_path / 'open "bunny"\\copy\t1.glb')
    shutil.copy(os.path.join(ROOT, "assets", "bunny_open.glb"), mesh)
    dump = str(tmp_path / "dump")
    r = run(render, ["--mesh", mesh, "--res", "8", "--size", "32x32", "--dump-scene", dump, "--out", str(tmp_path / "x.png")])
    assert r.returncode == 0, detail(r)
    with open(os.path.join(dump, "scene.json")) as f:
        scene = json.load(f)
    assert list(scene) == SCENE_JSON_FIELDS, str(list(scene))
    assert scene["mesh"] == "mesh.ply" and scene["mesh_source"] == mesh, scene["mesh_source"]
    assert scene["density"] is None and len(scene["object_to_world"]) == 4, str(scene)
    assert [len(row) for row in scene["object_to_world"]] == [4] * 4 and scene["lights"], str(scene)
    assert list(scene["camera"]) == ["position", "target", "up", "fov_y_degrees"], str(scene["camera"])
    assert sorted(os.listdir(dump)) == ["mesh.ply", "scene.json"], os.listdir(dump)


def test_dump_scene_of_a_density_volume_names_its_file(render, tmp_path):
    scene_file = str(tmp_path / "scene.json")
    with open(scene_file, "w") as f:
        json.dump({"mesh": "procedural:sphere", "material": {"density": {"kind": "npy", "file": FIELD}}}, f)
    dump = str(tmp_path / "dump")
    r = run(render, [scene_file, "--res", "8", "--size", "32x32", "--dump-scene", dump, "--out", str(tmp_path / "x.png")])
    assert r.returncode == 0, detail(r)
    with open(os.path.join(dump, "scene.json")) as f:
        density = json.load(f)["density"]
    assert density is not None and density["file"] == "density.npy", str(density)
    assert list(density) == ["file", "dims", "box_min", "box_max", "note"], str(density)
    assert np.load(os.path.join(dump, "density.npy")).shape == tuple(density["dims"][::-1]), str(density)


def test_zero_area_triangles_are_skipped_with_a_counted_warning(render, tmp_path):
    cube = str(tmp_path / "cube.png")
    r = run(render, ["--mesh", os.path.join(ROOT, "tests", "data", "meshes", "cube_with_degenerates.gltf"), "--res", "8",
                     "--stats", "--out", cube])
    warnings = [line for line in r.stderr.splitlines() if "warning:" in line]
    assert r.returncode == 0 and os.path.exists(cube), detail(r)
    assert len(warnings) == 1 and "skipped 2 zero-area triangles" in warnings[0], detail(r)
    assert "2 degenerate triangles skipped" in r.stdout, detail(r)


def test_open_mesh_renders_with_a_boundary_edge_warning(render, tmp_path):
    assets = os.environ.get("STEPMAP_ASSETS") or os.path.join(ROOT, "assets")
    bunny_open = os.path.join(assets, "bunny_open.glb")
    r = run(render, ["--mesh", bunny_open, "--res", "16", "--size", "64x64", "--out", str(tmp_path / "out.png")])
    warnings = [line for line in r.stderr.splitlines() if "warning:" in line and "223 boundary edges" in line]
    assert r.returncode == 0 and len(warnings) == 1, f"{bunny_open}: {detail(r)}"


# --res auto and --budget-ms.
def table_row(method, kind):
    with open(os.path.join(ROOT, "docs", "accuracy", "auto_res.json")) as f:
        table = json.load(f)
    return next((r for r in table["rows"] if r["method"] == method and r["kind"] == kind), None)


def wrote_n(stderr):
    m = re.search(r"wrote .* N=(\d+)\)", stderr)
    return int(m.group(1)) if m else None


def timings(stderr):
    """The (N, ms) pairs --budget-ms printed as it timed each N."""
    return [(int(n), float(ms)) for n, ms in re.findall(r"timing N=(\d+): ([0-9.]+) ms a full frame", stderr)]


def test_a_budget_nothing_fits_is_one_error_naming_the_smallest_n_time(render, tmp_path):
    out = str(tmp_path / "auto.png")
    r = run(render, ["--budget-ms", "0.001", "--size", "64x64", "--out", out])
    errors = error_lines(r.stderr)
    assert r.returncode == 1 and len(errors) == 1, detail(r)
    assert re.search(r"no resolution fits: the smallest, N=16, took [0-9.]+ ms", errors[0]), detail(r)
    assert not os.path.exists(out), f"{out} was written"


# (test id, scene file, options, method): --res auto takes the table's N for the scene's kind and method.
RES_AUTO = [("default scene", None, [], "fluence"),
            ("side-lit sphere, diffusion", "sphere_side.json", ["--calibration", "diffusion"], "diffusion"),
            ("thin plate, diffusion", "plate_back.json", ["--calibration", "diffusion"], "diffusion"),
            ("dense-core sphere, paper_scaled", "sphere_core.json", ["--calibration", "paper_scaled"], "paper_scaled")]


@pytest.mark.parametrize("scene, extra, method", [c[1:] for c in RES_AUTO], ids=[c[0] for c in RES_AUTO])
def test_res_auto_takes_the_table_n_and_says_why(render, tmp_path, scene, extra, method):
    args = ([os.path.join(SCENES, scene)] if scene else []) + extra
    k = run(render, args + ["--scene-kind"])
    kind = k.stdout.split()[0] if k.returncode == 0 and k.stdout.split() else None
    row = table_row(method, kind)
    r = run(render, args + ["--res", "auto", "--size", "64x64", "--out", str(tmp_path / "auto.png")])
    n = wrote_n(r.stderr)
    assert r.returncode == 0 and row is not None and n == row["chosen_res"], f"kind {kind}, row {row}, {detail(r)}"
    assert f"accuracy: N={n} for a " in r.stderr and "within 5 % of the best" in r.stderr, detail(r)
    assert f"method {method}" in r.stderr, detail(r)


@pytest.mark.parametrize("scene, kind", [("plate_back.json", "thin"), ("sphere_core.json", "heterogeneous")],
                         ids=["thin", "heterogeneous"])
def test_scene_kind_tells(render, scene, kind):
    r = run(render, [os.path.join(SCENES, scene), "--scene-kind"])
    assert kind in r.stdout, detail(r)


@pytest.mark.parametrize("budget", ["40", "120"])
def test_budget_ms_takes_the_largest_n_whose_measured_time_fits(render, tmp_path, budget):
    # The printed times are what it decided on; no speed is asserted.
    r = run(render, ["--budget-ms", budget, "--size", "64x64", "--out", str(tmp_path / "auto.png")])
    times = timings(r.stderr)
    fits = [n for n, ms in times if ms <= float(budget)]
    if r.returncode == 1 and "no resolution fits" in r.stderr:  # a loaded machine: N=16 itself was over
        assert len(times) == 1 and not fits, f"over budget at N=16 must be the one error: {detail(r)}"
        return
    assert r.returncode == 0 and times and fits and wrote_n(r.stderr) == max(fits), detail(r)
    assert times[-1][1] > float(budget) or times[-1][0] == 128, f"it stopped before a time over the budget: {detail(r)}"
    assert "budget bound only" in r.stderr, detail(r)


def test_res_auto_with_budget_ms_takes_the_smaller_bound(render, tmp_path):
    # The budget only times N up to the accuracy bound.
    r = run(render, ["--res", "auto", "--budget-ms", "100000", "--size", "64x64", "--out", str(tmp_path / "auto.png")])
    times = [n for n, _ in timings(r.stderr)]
    acc = re.search(r"accuracy: N=(\d+)", r.stderr)
    assert r.returncode == 0 and acc and times, detail(r)
    assert max(times) == int(acc.group(1)) and wrote_n(r.stderr) == int(acc.group(1)), detail(r)
    assert "the accuracy bound, and it fits the budget" in r.stderr, detail(r)


def test_no_temporary_files_left(tmp):
    # Last: after every run that wrote into the shared folder (stepmap's outputs are staged in a
    # .stepmap-XXXXXX folder and written as NAME.tmp-XXXXXX before they are renamed into place).
    leftovers = [os.path.join(folder, f) for folder, dirs, files in os.walk(tmp) for f in dirs + files
                 if f.startswith((".tmp", ".stepmap-")) or ".tmp-" in f]
    assert not leftovers, str(leftovers)
