"""End-to-end tests of stepmap-bench (the timing harness), run by CTest as `bench_cli`:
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
  --budget-ms with a fixed N is a usage error, a budget nothing fits a runtime error;
- the full frames are also timed on two devices in turn (alternate-frame rendering: afr_devices,
  afr_frame_ms, afr_fps, in the JSON and the CSV); --devices 1 turns that off, 3 uses three, 0, 9 or
  a word is a usage error;
- bad input (a missing or broken mesh, an output folder that does not exist) gives exit status 1
  and one `error:` line, and writes no output file; a bad option (N below 2, a bad size or mode)
  exit status 2 and one line.
Timings are never asserted: speed stays out of the test suite.
Usage: python3 -m pytest -q tests/bench_test.py --bench PATH/stepmap-bench
"""
import csv
import json
import os
import re

import pytest

import cli_common
from cli_common import ROOT, detail, error_lines

PASSES = ["deform", "voxelize", "light", "propagate", "fluence", "radiance", "shade", "draw"]
ROWS = [("sphere", 8), ("sphere", 12), ("torus", 8), ("torus", 12)]
ROW_IDS = [f"{model}-N{res}" for model, res in ROWS]


@pytest.fixture(scope="module")
def bench_once(bench):
    """stepmap-bench, each distinct command run once for the file."""
    return cli_common.Runs(bench, timeout=600)


def run(bench, args):
    return cli_common.run(bench, args, timeout=600)


def json_rows(r, path):
    """The rows a run wrote to `path`, or [] when it failed."""
    if r.returncode != 0 or not os.path.exists(path):
        return []
    with open(path) as f:
        return json.load(f)


@pytest.fixture(scope="module")
def small_run(bench_once, tmp):
    """(run, JSON rows, CSV rows) of sphere and torus at N = 8 and 12."""
    js, cs = os.path.join(tmp, "rows.json"), os.path.join(tmp, "rows.csv")
    r = bench_once(["--models", "sphere,torus", "--res", "8,12", "--frames", "2", "--warmup", "1", "--size", "64x48",
                    "--json", js, "--csv", cs])
    csv_rows = []
    if os.path.exists(cs):
        with open(cs) as f:
            csv_rows = list(csv.DictReader(f))
    return r, json_rows(r, js), csv_rows


def test_a_small_run_succeeds(small_run):
    assert small_run[0].returncode == 0, detail(small_run[0])


def test_progress_lines_on_stderr(small_run):
    r = small_run[0]
    assert r.stderr.count("sphere N=") >= 2 and "torus N=12" in r.stderr, r.stderr


def test_one_json_row_per_model_and_n(small_run):
    rows = small_run[1]
    assert [(x["model"], x["res"]) for x in rows] == ROWS, str([(x.get("model"), x.get("res")) for x in rows])


@pytest.fixture(params=ROWS, ids=ROW_IDS)
def row(request, small_run):
    """One row of the small run's JSON."""
    model, res = request.param
    found = [x for x in small_run[1] if x.get("model") == model and x.get("res") == res]
    assert len(found) == 1, f"no single row {model} N={res} in {[(x.get('model'), x.get('res')) for x in small_run[1]]}"
    return found[0]


def test_row_has_every_field(row):
    missing = [k for k in ["model", "res", "dims", "fps", "frame_ms", "dijkstra_ms", "ratio"] + [p + "_ms" for p in PASSES]
               if k not in row]
    assert not missing, f"missing {missing}"


def test_row_dims_are_3_positive_integers(row):
    assert len(row["dims"]) == 3 and all(int(d) > 2 for d in row["dims"]), row["dims"]


def test_row_ratio_is_propagate_over_dijkstra(row):
    assert row["dijkstra_ms"] > 0 and abs(row["ratio"] - row["propagate_ms"] / row["dijkstra_ms"]) <= 1e-6 * row["ratio"], \
        f'{row["ratio"]} vs {row["propagate_ms"]} / {row["dijkstra_ms"]}'


def test_row_fps_is_1000_over_frame_ms(row):
    assert abs(row["fps"] * row["frame_ms"] - 1000.0) < 1e-3, f'{row["fps"]} {row["frame_ms"]}'


def test_row_timed_frame_ms_holds_every_pass(row):
    # frame_ms from untimed frames; timed_frame_ms from the frames between them that time their
    # passes: each of those frames holds each of its passes, so their medians do too.
    timed, outside = row.get("timed_frame_ms", "missing"), row.get("outside_passes_ms")
    longest = max(row[p + "_ms"] or 0 for p in PASSES)
    assert isinstance(timed, float) and outside is not None and 0 < longest <= timed, \
        f"timed {timed}, longest pass {longest}, outside {outside}"


@pytest.mark.parametrize("p", PASSES)
def test_row_pass_ms_min_is_the_fastest_frame_at_most_the_median(row, p):
    med, low = row[p + "_ms"], row.get(p + "_ms_min", "missing")
    assert (med is None and low is None) or (med is not None and low is not None and 0 <= low <= med), f"{low} vs {med}"


def test_row_no_deform_pass_for_a_static_mesh(row):
    assert row["deform_ms"] is None, row["deform_ms"]


def test_row_the_step_map_equals_dijkstra(row):
    assert row.get("w_max_rel_diff", 1) <= 1e-4, row.get("w_max_rel_diff")


def test_row_static_frames_run_only_the_readback(row):
    assert row.get("steady_passes") == "readback", row.get("steady_passes")


def test_row_camera_only_frames_run_no_voxelize_or_propagate(row):
    view = row.get("view_passes", "").split("+")
    assert "draw" in view and "voxelize" not in view and "propagate" not in view, row.get("view_passes")


def test_row_light_only_frames_propagate_again_but_do_not_voxelize(row):
    light = row.get("light_passes", "").split("+")
    assert "propagate" in light and "voxelize" not in light, row.get("light_passes")


def test_row_full_frames_are_timed_on_two_devices_in_turn_by_default(row):
    # Alternate-frame rendering (--devices, 2 by default): the same full frames on two devices in
    # turn, as ms per frame and FPS.
    afr_ms, afr_fps = row.get("afr_frame_ms"), row.get("afr_fps")
    assert row.get("afr_devices") == 2 and isinstance(afr_ms, float) and afr_ms > 0 and \
        abs(afr_fps * afr_ms - 1000.0) < 1e-3, f"{afr_ms} {afr_fps}"


def test_csv_has_the_same_rows(small_run):
    _, rows, csv_rows = small_run
    assert rows and [(x["model"], int(x["res"])) for x in csv_rows] == [(x["model"], x["res"]) for x in rows], \
        f"{csv_rows} vs {rows}"


def test_csv_has_the_alternate_frame_columns(small_run):
    csv_rows = small_run[2]
    assert csv_rows and all(float(x["afr_frame_ms"]) > 0 and float(x["afr_fps"]) > 0 for x in csv_rows), \
        str([(x.get("afr_frame_ms"), x.get("afr_fps")) for x in csv_rows])


@pytest.mark.parametrize("devices", [1, 3])
def test_devices_n_times_the_frames_on_n_devices(bench, tmp_path, devices):
    # --devices 1 times one device only; 3 takes the frames on three.
    js = str(tmp_path / "rows.json")
    r = run(bench, ["--models", "torus", "--res", "8", "--frames", "3", "--warmup", "1", "--size", "64x48", "--deform",
                    "--devices", str(devices), "--json", js])
    rows = json_rows(r, js)
    if devices == 1:
        timed = rows and rows[0].get("afr_frame_ms") is None and rows[0].get("afr_fps") is None
    else:
        timed = rows and (rows[0].get("afr_frame_ms") or 0) > 0
    assert len(rows) == 1 and rows[0].get("afr_devices") == devices and timed, detail(r) + str(rows)


@pytest.mark.parametrize("devices", ["0", "9", "two"])
def test_devices_out_of_range_is_a_usage_error_and_no_output(bench, tmp_path, devices):
    out = str(tmp_path / "devices.json")
    r = run(bench, ["--models", "torus", "--devices", devices, "--json", out])
    assert r.returncode == 2 and len(error_lines(r.stderr)) == 1 and \
        f'--devices: expected a device count from 1 to 8, got "{devices}"' in r.stderr, detail(r)
    assert not os.path.exists(out), f"{out} was written"


@pytest.fixture(scope="module")
def deform_run(bench_once, tmp):
    js = os.path.join(tmp, "deform.json")
    r = bench_once(["--models", "sphere", "--res", "8", "--frames", "2", "--warmup", "1", "--size", "64x48", "--deform",
                    "--json", js])
    return r, json_rows(r, js)


def test_deform_runs_the_deform_pass_every_full_frame(deform_run):
    r, rows = deform_run
    assert len(rows) == 1 and (rows[0]["deform_ms"] or 0) > 0, detail(r)


def test_the_default_draw_is_lit_per_pixel(deform_run):
    rows = deform_run[1]
    assert len(rows) == 1 and rows[0].get("draw_lighting") == "pixel", str(rows[0].get("draw_lighting")) if rows else "no row"


def one_frame(bench_once, tmp, name, options):
    """(run, rows) of one frame of the sphere at N = 8 with `options`."""
    js = os.path.join(tmp, name + ".json")
    r = bench_once(["--models", "sphere", "--res", "8", "--frames", "1", "--warmup", "0", "--size", "64x48"] + options +
                   ["--json", js])
    return r, json_rows(r, js)


def test_vertex_lighting_on_gives_a_vertex_lit_row(bench_once, tmp):
    r, rows = one_frame(bench_once, tmp, "vertex", ["--vertex-lighting", "on"])
    assert len(rows) == 1 and rows[0]["model"] == "sphere/vertex-lit" and rows[0].get("draw_lighting") == "vertex", \
        detail(r) + str(rows)


# (test id, arguments, the text stderr must hold): exit 2.
USAGE_ERRORS = [("--vertex-lighting with a bad mode", ["--vertex-lighting", "maybe"], "expected off, on or auto"),
                ("--lit-mesh with a bad mode", ["--lit-mesh", "half"], "expected full, simplified or auto"),
                ("--draw-mesh with a bad mode", ["--draw-mesh", "half"], "expected full, simplified or auto"),
                ("--budget-ms with a fixed N", ["--res", "16", "--budget-ms", "10"], "--budget-ms chooses N itself"),
                ("--propagation with an unknown method", ["--propagation", "dijkstra"],
                 "--propagation: expected exact, softmin, multi or fluence"),
                ("--budget-ms not a number", ["--budget-ms", "fast"], "--budget-ms: expected a frame time"),
                ("N below 2", ["--res", "1"], '--res: expected an integer N >= 2 or "auto", got "1"'),
                ("zero image size", ["--size", "0x5"], "--size: expected WxH with width and height in 16..16384"),
                ("--frames 0", ["--frames", "0"], "--frames: expected an integer >= 1"),
                ("--fluence-terms with the step map", ["--fluence-terms", "none"],
                 "--fluence-terms is only for the fluence method")]


@pytest.mark.parametrize("args, text", [c[1:] for c in USAGE_ERRORS], ids=[c[0] for c in USAGE_ERRORS])
def test_usage_error_exits_2(bench, tmp_path, args, text):
    out = str(tmp_path / "rows.json")
    r = run(bench, ["--models", "sphere", "--json", out] + args)
    errors = error_lines(r.stderr)
    assert r.returncode == 2 and len(errors) == 1 and text in errors[0], detail(r)
    assert not os.path.exists(out), f"{out} was written"


def test_by_default_voxelize_and_light_read_every_triangle(bench_once, tmp):
    r, rows = one_frame(bench_once, tmp, "default", [])
    assert len(rows) == 1 and rows[0].get("lit_triangles") == rows[0]["triangles"], detail(r) + str(rows)


def test_draw_pixels_some_of_the_image_at_most_all(bench_once, tmp):
    r, rows = one_frame(bench_once, tmp, "default", [])
    assert len(rows) == 1 and 0 < rows[0].get("draw_pixels", 0) <= 64 * 48, detail(r) + str(rows)


def test_by_default_the_draw_rasterizes_every_triangle(bench_once, tmp):
    r, rows = one_frame(bench_once, tmp, "default", [])
    assert len(rows) == 1 and rows[0].get("draw_triangles") == rows[0]["triangles"], detail(r) + str(rows)


# Simplified, fewer: --lit-mesh (lit_triangles, rows model/simplified) and --draw-mesh
# (draw_triangles, rows model/draw-simplified).
@pytest.mark.parametrize("option, suffix, field", [("--lit-mesh", "simplified", "lit_triangles"),
                                                   ("--draw-mesh", "draw-simplified", "draw_triangles")],
                         ids=["lit-mesh", "draw-mesh"])
def test_simplified_mesh_row_takes_fewer_triangles(bench_once, tmp, option, suffix, field):
    r, rows = one_frame(bench_once, tmp, option[2:], [option, "simplified"])
    assert len(rows) == 1 and rows[0]["model"] == f"sphere/{suffix}" and 0 < rows[0].get(field, 0) < rows[0]["triangles"], \
        detail(r) + str(rows)


def test_res_auto_takes_the_table_n_and_says_why(bench, tmp_path):
    js = str(tmp_path / "auto.json")
    r = run(bench, ["--models", "sphere", "--res", "auto,8", "--frames", "1", "--warmup", "0", "--size", "64x48", "--json", js])
    rows = json_rows(r, js)
    m = re.search(r"for a (\w+)-lit, (\w+), (\w+) scene \(method (\w+)", rows[0].get("res_choice") or "") if rows else None
    with open(os.path.join(ROOT, "docs", "accuracy", "auto_res.json")) as f:
        table = json.load(f)
    row = next((x for x in table["rows"] if m and x["method"] == m.group(4) and x["kind"] == "/".join(m.groups()[:3])), None)
    assert len(rows) == 2 and row is not None and rows[0]["res"] == row["chosen_res"], detail(r) + str(rows)
    assert rows[1]["res"] == 8 and rows[1]["res_choice"] is None and "accuracy: N=" in r.stderr, detail(r) + str(rows)


def test_budget_ms_nothing_fits_is_one_error(bench):
    r = run(bench, ["--models", "sphere", "--budget-ms", "0.001", "--size", "64x48"])
    errors = error_lines(r.stderr)
    assert r.returncode == 1 and len(errors) == 1 and "no resolution fits" in errors[0], detail(r)


def test_propagation_fluence_times_the_fluence_pass_instead_of_the_step_map(bench, tmp_path):
    fl = str(tmp_path / "fluence.json")
    r = run(bench, ["--models", "sphere", "--res", "12", "--frames", "2", "--warmup", "1", "--size", "64x48", "--devices", "1",
                    "--propagation", "fluence", "--json", fl])
    rows = json_rows(r, fl)
    row = rows[0] if rows else {}
    assert r.returncode == 0 and row.get("model") == "sphere/fluence" and (row.get("fluence_ms") or 0) > 0, detail(r) + str(row)
    assert all(row.get(p + "_ms") is None for p in ["light", "propagate", "radiance"]) and "propagation_rounds" in row, str(row)


def test_technique_thickness_times_a_frame_without_voxel_passes(bench, tmp_path):
    out = str(tmp_path / "thickness.json")
    r = run(bench, ["--models", "sphere", "--res", "12", "--frames", "2", "--warmup", "1", "--size", "64x48", "--devices", "1",
                    "--technique", "thickness", "--json", out])
    rows = json_rows(r, out)
    row = rows[0] if rows else {}
    assert r.returncode == 0 and (row.get("frame_ms") or 0) > 0, detail(r) + str(row)
    assert all(row.get(p + "_ms") is None for p in ["voxelize", "light", "propagate", "radiance", "shade"]), str(row)


def test_technique_unknown_is_a_usage_error(bench):
    r = run(bench, ["--models", "sphere", "--technique", "raytraced"])
    assert r.returncode == 2 and "--technique: expected voxel, thickness or screen-space" in r.stderr, detail(r)


# (test id, arguments, the error line's text): exit 1, one error line, no output written.
# "{tmp}" in an argument is the test's own temporary folder.
BAD = [
    ("missing mesh", ["--models", "{tmp}/absent.glb"], "no such file"),
    ("broken mesh", ["--models", os.path.join(ROOT, "tests", "data", "bad", "nan_position.gltf")], "is not finite"),
    ("missing output folder", ["--models", "sphere", "--res", "8", "--json", "{tmp}/no/x.json"], "does not exist"),
]


@pytest.mark.parametrize("args, text", [c[1:] for c in BAD], ids=[c[0] for c in BAD])
def test_bad_input(bench, tmp_path, args, text):
    args = [a.format(tmp=tmp_path) for a in args]
    target = args[-1] if args[-2] == "--json" else str(tmp_path / "bad.json")
    r = run(bench, args + ["--frames", "1", "--warmup", "0"] + ([] if "--json" in args else ["--json", target]))
    errors = error_lines(r.stderr)
    assert r.returncode == 1 and len(errors) == 1 and text in errors[0], detail(r)
    assert not os.path.exists(target), f"{target} was written"
