"""Out of memory (issue 28), made by the engine's fault hook: $STEPMAP_FAULT_OOM=N makes the Nth
allocation of the process fail with VK_ERROR_OUT_OF_DEVICE_MEMORY (gpu/allocation.h:
injectOutOfMemory). tests/out_of_memory_test.cpp fails every allocation site of the engine; this
file checks what the three programs make of one failure.

stepmap-render and stepmap-bench exit 1 with one error line naming what could not be allocated
and leave no output file; stepmap-viewer --headless exits 1 the same way when its first renderer
cannot be made, and when a scripted change (a larger N, more lights) fails it says so in one line,
keeps the scene it had and writes every frame.

    python3 -m pytest -q tests/out_of_memory_test.py --render build/tools/render/stepmap-render \
        --bench build/tools/bench/stepmap-bench --viewer build/samples/stepmap-viewer
"""
import json
import os
import subprocess

import pytest

# The Nth allocation: the first (the context's command pool), the second (the first renderer's
# first buffer) and one among the pipelines of the programs' scenes below (about 300 allocations
# make their first renderer).
FIRST_RENDERER = [1, 2, 200]


def run(cmd, fail_at=None):
    env = dict(os.environ, STEPMAP_VALIDATION="1")
    env.pop("STEPMAP_FAULT_OOM", None)
    if fail_at is not None:
        env["STEPMAP_FAULT_OOM"] = str(fail_at)
    return subprocess.run(cmd, capture_output=True, text=True, env=env)


def oom_lines(stderr):
    return [line for line in stderr.splitlines() if "out of GPU memory" in line]


def assert_one_error_line(r):
    errors = [line for line in r.stderr.splitlines() if "error" in line]
    assert r.returncode == 1, r.stderr
    assert len(errors) == 1 and ": error: " in errors[0], r.stderr
    assert "out of GPU memory: cannot allocate " in errors[0], errors[0]
    assert "VK_ERROR_OUT_OF_DEVICE_MEMORY" in errors[0], errors[0]


@pytest.mark.parametrize("fail_at", FIRST_RENDERER)
def test_render_exits_1_with_one_line_and_no_output(render, tmp_path, fail_at):
    out = tmp_path / "image.png"
    r = run([render, "--res", "16", "--size", "64x48", "--out", str(out)], fail_at)
    assert_one_error_line(r)
    assert os.listdir(tmp_path) == []


# stepmap-bench makes a second context for alternate-frame rendering first (its command pool is
# allocation 2; test_bench_times_one_device_when_the_second_cannot_be_made).
@pytest.mark.parametrize("fail_at", [1, 200])
def test_bench_exits_1_with_one_line_and_no_output(bench, tmp_path, fail_at):
    json_out, csv_out = tmp_path / "rows.json", tmp_path / "rows.csv"
    r = run([bench, "--models", "sphere", "--res", "16", "--frames", "2", "--warmup", "1",
             "--json", str(json_out), "--csv", str(csv_out)], fail_at)
    assert_one_error_line(r)
    assert os.listdir(tmp_path) == []


def test_bench_times_one_device_when_the_second_cannot_be_made(bench, tmp_path):
    # The second context is optional: its failure is a warning naming it, and the rows are timed on one device.
    json_out = tmp_path / "rows.json"
    r = run([bench, "--models", "sphere", "--res", "16", "--frames", "2", "--warmup", "1", "--json", str(json_out)], 2)
    assert r.returncode == 0, r.stderr
    warnings = [line for line in r.stderr.splitlines() if "warning" in line]
    assert len(warnings) == 1 and "no second device" in warnings[0], r.stderr
    assert "out of GPU memory: cannot allocate command pool" in warnings[0], warnings[0]
    with open(json_out) as f:
        rows = json.load(f)
    assert len(rows) == 1 and rows[0]["afr_devices"] == 1 and rows[0]["afr_fps"] is None, rows


VIEWER = ["--headless", "--model", "sphere", "--res", "16", "--size", "48x32", "--frames", "6"]


@pytest.mark.parametrize("fail_at", [1, 2], ids=["context", "renderer"])
def test_viewer_exits_1_when_its_context_or_first_renderer_cannot_be_made(viewer, tmp_path, fail_at):
    r = run([viewer, *VIEWER, "--out", str(tmp_path / "frames")], fail_at)
    assert_one_error_line(r)
    assert os.listdir(tmp_path) == []


def allocations_by_frame(viewer, tmp_path, script):
    """The allocations made by the end of each frame of a run without a fault."""
    report = tmp_path / "clean.jsonl"
    r = run([viewer, *VIEWER, "--out", str(tmp_path / "clean"), "--script", script, "--soak-report", str(report)])
    assert r.returncode == 0, r.stderr
    with open(report) as f:
        return [json.loads(line)["allocations"] for line in f]


def frames_of(folder):
    names = sorted(os.listdir(folder))
    return names, [open(folder / n, "rb").read() for n in names]


def test_viewer_keeps_its_scene_when_a_larger_grid_cannot_be_made(viewer, tmp_path):
    # Frame 3 makes a renderer for N = 24 beside the one for N = 16: fail its first, a middle and
    # its last allocation.
    made = allocations_by_frame(viewer, tmp_path, "3:res 24")
    first, last = made[2] + 1, made[3]
    assert last > first, made
    r = run([viewer, *VIEWER, "--out", str(tmp_path / "unchanged")])
    assert r.returncode == 0, r.stderr
    unchanged = frames_of(tmp_path / "unchanged")
    for fail_at in (first, (first + last) // 2, last):
        out, report = tmp_path / f"frames_{fail_at}", tmp_path / f"soak_{fail_at}.jsonl"
        r = run([viewer, *VIEWER, "--out", str(out), "--script", "3:res 24", "--soak-report", str(report)], fail_at)
        assert r.returncode == 0, r.stderr
        lines = oom_lines(r.stderr)
        assert len(lines) == 1 and lines[0].startswith("stepmap-viewer: frame 3: out of GPU memory: cannot allocate "), r.stderr
        assert lines[0].endswith("; keeping the previous scene"), lines[0]
        with open(report) as f:
            assert [json.loads(line)["n"] for line in f] == [16] * 6
        # The scene it kept draws what a run without the change draws, frame for frame.
        assert frames_of(out) == unchanged, f"allocation {fail_at}: the frames differ from a run without the change"


def test_viewer_keeps_its_lights_when_a_new_lights_pipeline_cannot_be_made(viewer, tmp_path):
    # Frame 3's new light needs new pipelines (the light pass's and the draw's), made by its frame.
    made = allocations_by_frame(viewer, tmp_path, "3:light add point")
    first, last = made[2] + 1, made[3]
    assert last > first, made
    for fail_at in (first, last):
        out, report = tmp_path / f"frames_{fail_at}", tmp_path / f"soak_{fail_at}.jsonl"
        r = run([viewer, *VIEWER, "--out", str(out), "--script", "3:light add point", "--soak-report", str(report)],
                fail_at)
        assert r.returncode == 0, r.stderr
        lines = oom_lines(r.stderr)
        assert len(lines) == 1 and lines[0].startswith("stepmap-viewer: frame 3: out of GPU memory: cannot allocate "), r.stderr
        assert "pipeline" in lines[0] or "shader module" in lines[0] or "layout" in lines[0], lines[0]
        assert sorted(os.listdir(out)) == [f"frame_{i:04d}.png" for i in range(6)]
        with open(report) as f:
            assert [json.loads(line)["lights"] for line in f] == [1] * 6
