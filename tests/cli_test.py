#!/usr/bin/env python3
"""End-to-end checks of the command-line tools, as a user runs them.

- Every bad input in tests/data/bad/ (listed in its README with the message it must produce) makes
  stepmap-render exit with status 1, print that message in one `error:` line, and write no image
  (a bad .npy density volume through a scene file that names it).
- Bad options (resolution below 2, unsupported output extension, missing output folder, a grid too
  big for the device, which names the largest N that fits) do too.
- The default scene renders to a PNG, and --dump-grid writes every field with grid.json; --stats
  says how many of the image's pixels the draw cleared and rasterized (all, in a first frame).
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
Usage: cli_test.py <path to stepmap-render>
"""
import json
import os
import re
import struct
import sys
import tempfile

from cli_common import ROOT, bad_input_args, bad_input_cases, check, error_lines, run, summary


def expect_error(render, name, args, substring, out):
    r = run(render, args + ["--out", out])
    lines = error_lines(r.stderr)
    check(name, r.returncode == 1 and len(lines) == 1 and substring in lines[0] and not os.path.exists(out),
          f"exit {r.returncode}, stderr {r.stderr.strip()!r}, expected {substring!r}")


def read_npy_shape(path):
    with open(path, "rb") as f:
        magic = f.read(6)
        assert magic == b"\x93NUMPY", path
        f.read(2)
        (hlen,) = struct.unpack("<H", f.read(2))
        header = f.read(hlen).decode()
    return tuple(int(x) for x in re.search(r"'shape': \(([^)]*)\)", header).group(1).split(",") if x.strip())


def table_row(method, kind):
    with open(os.path.join(ROOT, "docs", "accuracy", "auto_res.json")) as f:
        table = json.load(f)
    return next((r for r in table["rows"] if r["method"] == method and r["kind"] == kind), None)


def wrote_n(stderr):
    m = re.search(r"wrote .* N=(\d+)\)", stderr)
    return int(m.group(1)) if m else None


def res_auto(render, tmp):
    out = os.path.join(tmp, "auto.png")
    scenes = os.path.join(ROOT, "tests", "data", "scenes")
    # Bad values: one line each, nothing written.
    expect_error(render, "--res neither N nor auto", ["--res", "fine"], 'expected an integer N >= 2 or "auto"', out)
    for bad in ["0", "-5", "soon", "inf"]:
        expect_error(render, f"--budget-ms {bad} refused", ["--budget-ms", bad], "--budget-ms: expected a frame time", out)
    r = run(render, ["--res", "32", "--budget-ms", "10", "--out", out])
    check("--budget-ms with a fixed N exits 2", r.returncode == 2 and "cannot be combined with --res 32" in r.stderr
          and not os.path.exists(out), r.stderr)
    r = run(render, ["--budget-ms", "0.001", "--size", "64x64", "--out", out])
    errors = error_lines(r.stderr)
    check("a budget nothing fits is one error naming the smallest N's time",
          r.returncode == 1 and len(errors) == 1 and re.search(r"no resolution fits: the smallest, N=16, took [0-9.]+ ms", errors[0])
          and not os.path.exists(out), r.stderr)

    # --res auto: the table's N for the scene's kind and method, with the reason.
    for name, scene, extra, method in [("default scene", None, [], "paper"),
                                       ("side-lit sphere, diffusion", "sphere_side.json", ["--calibration", "diffusion"], "diffusion"),
                                       ("thin plate, diffusion", "plate_back.json", ["--calibration", "diffusion"], "diffusion"),
                                       ("dense-core sphere, paper_scaled", "sphere_core.json", ["--calibration", "paper_scaled"],
                                        "paper_scaled")]:
        args = ([os.path.join(scenes, scene)] if scene else []) + extra
        k = run(render, args + ["--scene-kind"])
        kind = k.stdout.split()[0] if k.returncode == 0 and k.stdout.split() else None
        row = table_row(method, kind)
        r = run(render, args + ["--res", "auto", "--size", "64x64", "--out", out])
        n = wrote_n(r.stderr)
        check(f"--res auto ({name}): the table's N for {kind}", r.returncode == 0 and row is not None and n == row["chosen_res"]
              and f"accuracy: N={n} for a " in r.stderr and "within 5 % of the best" in r.stderr
              and f"method {method}" in r.stderr, f"kind {kind}, row {row}, stderr {r.stderr!r}")
    check("--scene-kind tells thin from bulky", "thin" in run(render, [os.path.join(scenes, "plate_back.json"), "--scene-kind"]).stdout)
    check("--scene-kind tells heterogeneous", "heterogeneous" in run(render, [os.path.join(scenes, "sphere_core.json"),
                                                                              "--scene-kind"]).stdout)

    # --budget-ms: the largest N whose printed time fits; the printed times are what it decided on.
    for budget in ["40", "120"]:
        r = run(render, ["--budget-ms", budget, "--size", "64x64", "--out", out])
        times = [(int(n), float(ms)) for n, ms in re.findall(r"timing N=(\d+): ([0-9.]+) ms a full frame", r.stderr)]
        fits = [n for n, ms in times if ms <= float(budget)]
        n = wrote_n(r.stderr)
        if r.returncode == 1 and "no resolution fits" in r.stderr:  # a loaded machine: N=16 itself was over
            check(f"--budget-ms {budget}: over budget at N=16 is the one error", len(times) == 1 and not fits, r.stderr)
            continue
        check(f"--budget-ms {budget}: the largest N whose measured time fits", r.returncode == 0 and times and fits
              and n == max(fits) and (times[-1][1] > float(budget) or times[-1][0] == 128) and "budget bound only" in r.stderr,
              r.stderr)
    # Both: the smaller bound, and the budget only times N up to the accuracy bound.
    r = run(render, ["--res", "auto", "--budget-ms", "100000", "--size", "64x64", "--out", out])
    times = [int(n) for n, _ in re.findall(r"timing N=(\d+): ([0-9.]+) ms a full frame", r.stderr)]
    acc = re.search(r"accuracy: N=(\d+)", r.stderr)
    check("--res auto --budget-ms: both bounds, the smaller wins", r.returncode == 0 and acc and times
          and max(times) == int(acc.group(1)) and wrote_n(r.stderr) == int(acc.group(1)) and "the accuracy bound, and it fits the budget" in r.stderr,
          r.stderr)


def check_mesh_choice(render, tmp, option, res, says, unit, bound, what):
    """`option` (--lit-mesh or --draw-mesh): a bad mode exits 2; simplified takes fewer triangles
    than the mesh's, within `bound` `unit` of its surface, and full (the default) the mesh's own,
    as --stats says after `says`; the simplified image differs, the default is the full one."""
    r = run(render, [option, "coarse"])
    check(f"{option} with a bad mode exits 2", r.returncode == 2 and f"{option}: expected full, simplified or auto" in r.stderr, r.stderr)
    images = {}
    for mode in ["simplified", "full", None]:
        images[mode] = os.path.join(tmp, f"{option[2:]}_{mode}.png")
        r = run(render, ["--res", res, "--size", "96x96", "--stats", "--out", images[mode]] + ([option, mode] if mode else []))
        m = re.search(r"mesh (\d+) triangles", r.stdout)
        own = re.search(says + r" the mesh's own (\d+) triangles", r.stdout)
        copy = re.search(says + r" a simplified copy of the mesh: (\d+) triangles, within ([0-9.e-]+) " + unit, r.stdout)
        if mode == "simplified":
            ok = m is not None and copy is not None and int(copy.group(1)) < int(m.group(1)) and float(copy.group(2)) <= bound
        else:
            ok = m is not None and own is not None and own.group(1) == m.group(1)
        check(f"{option} {mode} renders and --stats says which triangles {what} takes",
              r.returncode == 0 and os.path.exists(images[mode]) and ok, r.stderr + r.stdout)
    with open(images["simplified"], "rb") as a, open(images["full"], "rb") as b, open(images[None], "rb") as c:
        simplified, full, default = a.read(), b.read(), c.read()
        check(f"{option} simplified gives another image; the default is the full mesh", simplified != full and full == default)


def main():
    render = sys.argv[1]
    tmp = tempfile.mkdtemp(prefix="stepmap-cli-")
    out = os.path.join(tmp, "out.png")
    cases = bad_input_cases()
    check("bad-input table is not empty", len(cases) >= 10, f"{len(cases)} rows")
    for fname, substring in cases:
        expect_error(render, f"bad input {fname}", bad_input_args(fname, tmp), substring, out)
    expect_error(render, "resolution below 2", ["--res", "1"], "at least 2", out)
    expect_error(render, "unsupported extension", [], "unsupported image format", os.path.join(tmp, "out.bmp"))
    expect_error(render, "missing output folder", [], "does not exist", os.path.join(tmp, "nope", "out.png"))
    # The torus at N = 1024 needs a 5 GiB light-sum buffer, above any device's storage buffer range.
    r = run(render, ["--res", "1024", "--out", out])
    errors = error_lines(r.stderr)
    check("grid too big for the device names the largest N that fits",
          r.returncode == 1 and len(errors) == 1 and "does not fit this device" in errors[0]
          and re.search(r"the largest resolution that fits is [1-9][0-9]*$", errors[0]) and not os.path.exists(out),
          f"exit {r.returncode}, stderr {r.stderr.strip()!r}")
    expect_error(render, "missing scene file", [os.path.join(tmp, "absent.json")], "absent.json", out)
    expect_error(render, "no matching Vulkan device", ["--device", "no-such-gpu"], "no usable Vulkan device; found", out)
    expect_error(render, "--deform animation on a mesh without one", ["--deform", "animation"], "has no glTF animation", out)
    r = run(render, ["--deform", "wobble"])
    check("unknown deformer exits 2", r.returncode == 2 and "unknown deformer" in r.stderr, r.stderr)
    r = run(render, ["--time", "soon"])
    check("--time needs a number", r.returncode == 2 and "--time" in r.stderr, r.stderr)
    twisted = [os.path.join(tmp, f"twist{i}.png") for i in range(2)]
    for i, t in enumerate(["0.25", "1.25"]):
        r = run(render, ["--deform", "twist", "--amplitude", "1.5", "--time", t, "--res", "16", "--size", "64x64",
                         "--stats", "--out", twisted[i]])
        check(f"twisted frame at t = {t} renders", r.returncode == 0 and "deform" in r.stdout and
              f"t = {t}" in r.stdout, r.stderr + r.stdout)
    with open(twisted[0], "rb") as a, open(twisted[1], "rb") as b:
        check("frames at two times differ", a.read() != b.read())
    r = run(render, ["--softmin", "-1"])
    check("--softmin out of range exits 2", r.returncode == 2 and "--softmin: expected a temperature in [0, 10]" in r.stderr, r.stderr)
    soft = os.path.join(tmp, "soft.png")
    r = run(render, ["--softmin", "0.1", "--res", "12", "--stats", "--out", soft])
    check("--softmin runs the soft-min pass", r.returncode == 0 and os.path.exists(soft) and "softmin" in r.stdout, r.stderr)
    # Density volumes and shells: a scene that names the committed .npy field renders, and --stats
    # shows the density field's memory; a homogeneous medium keeps none.
    field = os.path.join(ROOT, "tests", "data", "references", "fields", "strata_32.npy")
    for kind, density, memory in [("npy", {"kind": "npy", "file": field, "scale": 0.5}, "density field 128.0 KiB"),
                                  ("shell", {"kind": "shell", "thickness": 0.08, "samples": 24}, "density field 54.0 KiB"),
                                  ("uniform", {"kind": "uniform"}, "homogeneous medium: no density field")]:
        scene = os.path.join(tmp, f"sphere_{kind}.json")
        with open(scene, "w") as f:
            json.dump({"mesh": "procedural:sphere", "resolution": 16, "image": {"width": 64, "height": 64},
                       "material": {"density": density}}, f)
        image = os.path.join(tmp, f"sphere_{kind}.png")
        r = run(render, [scene, "--stats", "--out", image])
        check(f"density kind {kind} renders and --stats shows its memory",
              r.returncode == 0 and os.path.exists(image) and memory in r.stdout, r.stderr + r.stdout)
    r = run(render, ["--propagation", "dijkstra"])
    check("--propagation with an unknown method exits 2", r.returncode == 2 and "--propagation: expected exact, softmin, multi or fluence" in r.stderr, r.stderr)
    r = run(render, ["--propagation", "fluence", "--softmin", "0.1"])
    check("--propagation fluence with --softmin exits 2", r.returncode == 2 and "cannot be combined" in r.stderr, r.stderr)
    fluence = os.path.join(tmp, "fluence.png")
    r = run(render, ["--propagation", "fluence", "--res", "12", "--stats", "--out", fluence])
    check("--propagation fluence runs the fluence pass and reports its solve",
          r.returncode == 0 and os.path.exists(fluence) and "fluence " in r.stdout and "V-cycles" in r.stdout
          and "propagate" not in r.stdout, r.stdout + r.stderr)
    # --fluence-terms: the near-surface terms on and off; a bad list and the step map are usage errors.
    r = run(render, ["--propagation", "fluence", "--fluence-terms", "single,sometimes"])
    check("--fluence-terms with an unknown term exits 2",
          r.returncode == 2 and "--fluence-terms: expected all, none or a list of unscattered, single and exit" in r.stderr, r.stderr)
    r = run(render, ["--fluence-terms", "none"])
    check("--fluence-terms without the fluence method exits 2",
          r.returncode == 2 and "--fluence-terms is only for the fluence method" in r.stderr, r.stderr)
    terms = {}
    for t in ("none", "all", "exit"):
        terms[t] = os.path.join(tmp, "fluence_" + t + ".png")
        r = run(render, ["--propagation", "fluence", "--fluence-terms", t, "--res", "12", "--out", terms[t]])
        check("--fluence-terms " + t + " renders", r.returncode == 0 and os.path.exists(terms[t]), r.stderr)
    if all(os.path.exists(f) for f in terms.values()):
        images = {t: open(f, "rb").read() for t, f in terms.items()}
        check("--fluence-terms changes the image (none, exit and all differ)",
              images["none"] != images["all"] and images["exit"] != images["none"] and images["exit"] != images["all"])
    r = run(render, ["--multi", "9"])
    check("--multi out of range exits 2", r.returncode == 2 and "--multi: expected a cluster count from 1 to 8" in r.stderr, r.stderr)
    several = os.path.join(tmp, "multi.png")
    r = run(render, ["--multi", "3", "--res", "12", "--stats", "--out", several])
    check("--multi runs the several-maps pass", r.returncode == 0 and os.path.exists(several) and "multisources" in r.stdout, r.stderr)
    # --vertex-lighting: on lights the vertices, off (the default) the pixels; --stats says which.
    r = run(render, ["--vertex-lighting", "sometimes"])
    check("--vertex-lighting with a bad mode exits 2",
          r.returncode == 2 and "--vertex-lighting: expected off, on or auto" in r.stderr, r.stderr)
    lit = {}
    for mode, says in [("on", "draw lit per vertex"), ("off", "draw lit per pixel"), (None, "draw lit per pixel")]:
        lit[mode] = os.path.join(tmp, f"lit_{mode}.png")
        args = ["--res", "12", "--size", "96x96", "--stats", "--out", lit[mode]] + (["--vertex-lighting", mode] if mode else [])
        r = run(render, args)
        check(f"--vertex-lighting {mode} renders and --stats says '{says}'",
              r.returncode == 0 and os.path.exists(lit[mode]) and says in r.stdout, r.stderr + r.stdout)
    with open(lit["on"], "rb") as a, open(lit["off"], "rb") as b, open(lit[None], "rb") as c:
        on, off, default = a.read(), b.read(), c.read()
        check("per-vertex and per-pixel images differ; the default is per pixel", on != off and off == default)
    # --lit-mesh: simplified builds and lights the grid from a simplified copy within a fifth of a
    # voxel, full (the default) from the mesh's own triangles; --stats says which and how many.
    check_mesh_choice(render, tmp, "--lit-mesh", "24", "voxel grid built and lit from", "voxels", 0.2, "the grid")
    # --draw-mesh: simplified draws a simplified copy within a pixel of the surface, full (the
    # default) the mesh's own triangles.
    check_mesh_choice(render, tmp, "--draw-mesh", "12", "drawn from", "pixels", 1.0, "the draw")
    r = run(render, ["--frobnicate"])
    check("unknown option exits 2", r.returncode == 2 and "unknown option" in r.stderr, r.stderr)

    # The default scene, its grid dump and its stats.
    dump = os.path.join(tmp, "grid")
    r = run(render, ["--out", out, "--dump-grid", dump, "--stats", "--res", "16"])
    check("default scene renders", r.returncode == 0 and os.path.getsize(out) > 1000, r.stderr)
    check("--stats prints every pass", all(p in r.stdout for p in ["voxelize", "light", "propagate", "radiance", "shade", "draw"]),
          r.stdout)
    # A single frame's draw clears and rasterizes the whole image (256x256, the default size);
    # later frames only the object's rectangle (renderer_live_test).
    m = re.search(r"draw cleared and rasterized (\d+) of the image's (\d+) pixels", r.stdout)
    check("--stats says how many of the image's pixels the draw covered: a first frame all of them",
          m is not None and int(m.group(2)) == 256 * 256 and int(m.group(1)) == int(m.group(2)), r.stdout)
    with open(os.path.join(dump, "grid.json")) as f:
        grid = json.load(f)
    dims = grid["dims"]
    check("grid.json fields", all(k in grid for k in ["dims", "origin", "voxel_size", "cutoff"]) and max(dims) == 18, str(grid))
    for field in ["solid", "surface", "a", "w", "cost"]:
        shape = read_npy_shape(os.path.join(dump, field + ".npy"))
        check(f"{field}.npy has the grid's shape", shape == (dims[2], dims[1], dims[0]), f"{shape} vs {dims}")
    # An imperfect but usable mesh renders, with one warning that counts what was skipped.
    cube = os.path.join(tmp, "cube.png")
    r = run(render, ["--mesh", os.path.join(ROOT, "tests", "data", "meshes", "cube_with_degenerates.gltf"), "--res", "8",
                     "--stats", "--out", cube])
    warnings = [l for l in r.stderr.splitlines() if "warning:" in l]
    check("zero-area triangles are skipped with a counted warning",
          r.returncode == 0 and os.path.exists(cube) and len(warnings) == 1 and "skipped 2 zero-area triangles" in warnings[0]
          and "2 degenerate triangles skipped" in r.stdout, f"exit {r.returncode}, stderr {r.stderr.strip()!r}")

    # An open mesh renders, with a warning that counts its boundary edges.
    assets = os.environ.get("STEPMAP_ASSETS") or os.path.join(ROOT, "assets")
    bunny_open = os.path.join(assets, "bunny_open.glb")
    r = run(render, ["--mesh", bunny_open, "--res", "16", "--size", "64x64", "--out", out])
    warnings = [l for l in r.stderr.splitlines() if "warning:" in l and "223 boundary edges" in l]
    check("open mesh renders with a boundary-edge warning", r.returncode == 0 and len(warnings) == 1,
          f"{bunny_open}: {r.stderr}")

    res_auto(render, tmp)

    leftovers = [f for f in os.listdir(tmp) if f.startswith(".tmp")]
    check("no temporary files left", not leftovers, str(leftovers))

    return summary()


if __name__ == "__main__":
    sys.exit(main())
