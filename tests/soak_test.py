"""The CI soaks (issue 28): stepmap-viewer driven through a few hundred live changes
(tools/soak/soak.py: every model, N 16 to 128, propagation, calibration, density, lights,
deformers, rgb, the device count) at a 96x64 image, and the window under Xvfb through the same
changes on the procedural models with resizes, vsync off and on and a minimise each cycle; with
the bounds soak.py states and checks: the live Vulkan objects, kind by kind (the window's
swapchain and frames among them), and the engine's device memory back to the same figures on the
first scene every cycle after the warm-up; open file descriptors constant; resident memory within
32 MiB plus 16 KiB a frame rendered (docs/testing.md says where it goes); no validation
message; the first scene's frame time within 3x of its start (a gross-slowdown check, not a speed
test). The long run is the same tool with more cycles (docs/testing.md).

    python3 -m pytest -q tests/soak_test.py --viewer build/samples/stepmap-viewer
"""
import json
import os
import shutil
import subprocess
import sys

import pytest

SOAK = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools", "soak", "soak.py")


def test_soak_nothing_grows(viewer, tmp_path):
    summary = tmp_path / "summary.json"
    run = subprocess.run([sys.executable, SOAK, "--viewer", viewer, "--cycles", "3", "--frames-between", "1",
                          "--summary", str(summary)], capture_output=True, text=True)
    print(run.stdout)
    assert run.returncode == 0, run.stdout + run.stderr
    figures = json.loads(summary.read_text())
    assert figures["changes"] >= 200, figures["changes"]
    ends = figures["cycle_ends"]
    assert all(e["objects"] == ends[1]["objects"] for e in ends[1:])


def test_windowed_soak_nothing_grows(viewer, tmp_path):
    # The window under Xvfb, on the procedural models (the headless soak above has the assets'
    # meshes): each cycle resizes the window three times, turns vsync off and on, hides and shows
    # the panel and minimises the window for 0.3 s, besides the scene changes. The same bounds, and
    # the swapchain, its images, views, framebuffers and semaphores, the render pass and the frame's
    # command buffer, fence and semaphore are among the objects counted, and what the driver holds
    # for Dear ImGui's own objects (its font image, pipeline, vertex and index buffers) is counted
    # through the allocation callbacks the viewer gives it.
    if not shutil.which("xvfb-run"):
        pytest.skip("xvfb-run is not installed (Debian: apt-get install xvfb xauth)")
    summary = tmp_path / "summary.json"
    run = subprocess.run([sys.executable, SOAK, "--viewer", viewer, "--windowed", "--procedural-only", "--cycles", "3",
                          "--frames-between", "2", "--summary", str(summary)], capture_output=True, text=True)
    print(run.stdout)
    assert run.returncode == 0, run.stdout + run.stderr
    figures = json.loads(summary.read_text())
    ends = figures["cycle_ends"]
    assert figures["windowed"] and all(e["objects"] == ends[1]["objects"] for e in ends[1:])
    assert all(ends[0]["objects"][k] > 0 for k in ("swapchain", "swapchain_image", "framebuffer", "render_pass"))
    assert ends[1]["imgui_driver_allocations"] > 0
    assert all(e["imgui_driver_allocations"] == ends[1]["imgui_driver_allocations"] for e in ends[1:])


def test_rgb_on_with_grey_coefficients_then_unequal_channels_renders(viewer, tmp_path):
    # Found by the soak: "rgb on" with grey coefficients makes a grey renderer, so the first
    # unequal channel needs a new one (Session::sync), not a setMaterial that refuses it; and back.
    run = subprocess.run([viewer, "--headless", "--model", "sphere", "--res", "8", "--size", "32x32",
                          "--frames", "5", "--out", str(tmp_path / "frames"), "--validation",
                          "--script", "1:rgb on;2:sigma_s 120 140 160;3:sigma_s 140;4:rgb off"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr


def test_devices_changed_live_writes_the_frames_one_device_writes(viewer, tmp_path):
    # "devices N" in a script: the frames before it written, new contexts and renderers for the
    # same scene, and the frames after it the ones a run on one device draws, bit for bit.
    runs = {}
    for name, script in (("one", "3:res 24"), ("live", "2:devices 2;3:res 24;5:devices 3;7:devices 1")):
        out = tmp_path / name
        run = subprocess.run([viewer, "--headless", "--model", "sphere", "--res", "8", "--size", "32x32",
                              "--frames", "9", "--out", str(out), "--validation", "--script", script],
                             capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        runs[name] = [(out / f"frame_{i:04d}.png").read_bytes() for i in range(9)]
    assert runs["live"] == runs["one"]



def test_windowed_devices_changed_live_goes_on_with_the_same_scene(viewer, tmp_path):
    # "devices N" in the window (the script's or the panel's): the window's context, swapchain and
    # Dear ImGui backend made again beside N new devices, every frame presented once, the script's
    # later changes applied, and back on one device the same objects alive as in a run that never
    # left it.
    xvfb = shutil.which("xvfb-run")
    if not xvfb:
        pytest.skip("xvfb-run is not installed (Debian: apt-get install xvfb xauth)")
    samples = {}
    for name, script in (("one", "5:res 24"), ("live", "2:devices 2;5:res 24;8:devices 1")):
        report = tmp_path / f"{name}.jsonl"
        run = subprocess.run([xvfb, "-a", "-s", "-screen 0 1280x800x24", viewer, "--model", "sphere", "--res", "16",
                              "--size", "320x240", "--frames", "12", "--validation", "--script", script,
                              "--soak-report", str(report), "--screenshot", str(tmp_path / f"{name}.png")],
                             capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        assert (tmp_path / f"{name}.png").exists()
        samples[name] = [json.loads(line) for line in report.read_text().splitlines()]
        assert [s["frame"] for s in samples[name]] == list(range(12)), run.stderr
    one, live = samples["one"], samples["live"]
    # Frames 2 to 7 on two devices: a second renderer's objects alive beside the window's.
    assert all(live[f]["usage"]["objects"]["pipeline"] > one[f]["usage"]["objects"]["pipeline"] for f in (4, 7))
    assert live[-1]["n"] == 24
    assert live[-1]["usage"]["objects"] == one[-1]["usage"]["objects"]
    assert live[-1]["window"]["imgui_driver_allocations"] == one[-1]["window"]["imgui_driver_allocations"]
