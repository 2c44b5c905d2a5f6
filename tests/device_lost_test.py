"""A lost device (issue 28), made by the engine's fault hook: $STEPMAP_FAULT_DEVICE_LOST=N makes
the Nth fence wait report VK_ERROR_DEVICE_LOST (gpu/context.h: injectDeviceLost).

stepmap-render and stepmap-bench exit 1 with one line that says so and leave no output file;
stepmap-viewer, headless and in its window (under Xvfb), says so in one line, makes a new
context and renderer for the same scene and goes on, every frame written or presented.

    python3 -m pytest -q tests/device_lost_test.py --render build/tools/render/stepmap-render \
        --bench build/tools/bench/stepmap-bench --viewer build/samples/stepmap-viewer
"""
import json
import os
import shutil
import subprocess

import pytest


def run(cmd, lost_at):
    env = dict(os.environ, STEPMAP_FAULT_DEVICE_LOST=str(lost_at), STEPMAP_VALIDATION="1")
    return subprocess.run(cmd, capture_output=True, text=True, env=env)


def error_lines(stderr):
    return [line for line in stderr.splitlines() if "error" in line or "lost" in line]


# stepmap-render waits once, for its frame (uploads go to mapped memory on lavapipe).
def test_render_exits_1_with_one_line_and_no_output(render, tmp_path):
    out = tmp_path / "image.png"
    r = run([render, "--res", "16", "--size", "64x48", "--out", str(out)], 1)
    assert r.returncode == 1, r.stderr
    lines = error_lines(r.stderr)
    assert len(lines) == 1 and "device was lost" in lines[0], r.stderr
    assert os.listdir(tmp_path) == []


def test_bench_exits_1_with_one_line_and_no_output(bench, tmp_path):
    json_out, csv_out = tmp_path / "rows.json", tmp_path / "rows.csv"
    r = run([bench, "--models", "sphere", "--res", "16", "--frames", "2", "--warmup", "1",
             "--json", str(json_out), "--csv", str(csv_out)], 5)
    assert r.returncode == 1, r.stdout + r.stderr
    lines = error_lines(r.stderr)
    assert len(lines) == 1 and "device was lost" in lines[0], r.stderr
    assert os.listdir(tmp_path) == []


def test_viewer_recreates_the_context_and_goes_on(viewer, tmp_path):
    out = tmp_path / "frames"
    r = run([viewer, "--headless", "--model", "sphere", "--res", "16", "--size", "48x32",
             "--frames", "12", "--out", str(out), "--validation", "--script", "2:light add point;8:rgb on"], 6)
    assert r.returncode == 0, r.stderr
    lost = [line for line in r.stderr.splitlines() if "lost" in line]
    assert len(lost) == 1 and "recreating the Vulkan context and the renderer" in lost[0], r.stderr
    assert "frame 5:" in lost[0], lost[0]  # one wait a frame: the sixth is frame 5's
    assert sorted(os.listdir(out)) == [f"frame_{i:04d}.png" for i in range(12)]


def test_windowed_viewer_recreates_the_context_and_goes_on(viewer, tmp_path):
    # The window under Xvfb: the window's context (its surface and swapchain, Dear ImGui's Vulkan
    # backend) and the session's made again, the same window and scene, every frame presented once
    # and the screenshot at the last; afterwards the same objects alive as in a run with no loss.
    # The 8th wait is frame 3's (the font upload waits once, then a frame waits for its render and
    # for the window's draw).
    xvfb = shutil.which("xvfb-run")
    if not xvfb:
        pytest.skip("xvfb-run is not installed (Debian: apt-get install xvfb xauth)")
    samples = {}
    for name, lost_at in (("healthy", 0), ("lost", 8)):
        report, shot = tmp_path / f"{name}.jsonl", tmp_path / f"{name}.png"
        r = run([xvfb, "-a", "-s", "-screen 0 1280x800x24", viewer, "--model", "sphere", "--res", "16",
                 "--size", "320x240", "--frames", "12", "--validation", "--script", "2:light add point;8:rgb on",
                 "--soak-report", str(report), "--screenshot", str(shot)], lost_at)
        assert r.returncode == 0, r.stderr
        lost = [line for line in r.stderr.splitlines() if "device was lost" in line]
        if lost_at:
            assert len(lost) == 1 and "recreating the Vulkan context and the renderer" in lost[0], r.stderr
            assert "frame 3:" in lost[0], lost[0]
        else:
            assert lost == [], r.stderr
        assert shot.exists()
        samples[name] = [json.loads(line) for line in report.read_text().splitlines()]
        assert [s["frame"] for s in samples[name]] == list(range(12))
    healthy, lost = samples["healthy"][-1], samples["lost"][-1]
    assert (lost["lights"], lost["rgb"]) == (2, True)  # the script's changes before and after the loss
    assert lost["usage"]["objects"] == healthy["usage"]["objects"]
    assert lost["window"]["imgui_driver_allocations"] == healthy["window"]["imgui_driver_allocations"]
