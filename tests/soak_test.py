"""The CI soak (issue 28): stepmap-viewer driven headless through a few hundred live changes
(tools/soak/soak.py: every model, N, propagation, calibration, density, lights, deformers, rgb)
at N = 16-64 and a 96x64 image, with the bounds soak.py states and checks: the live Vulkan
objects, kind by kind, and the engine's device memory back to the same figures on the first scene
every cycle after the warm-up; open file descriptors constant; resident memory within 32 MiB; no
validation message; the first scene's frame time within 3x of its start (a gross-slowdown check,
not a speed test). The long run is the same tool with more cycles (docs/testing.md).

    python3 -m pytest -q tests/soak_test.py --viewer build/samples/stepmap-viewer
"""
import json
import os
import subprocess
import sys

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


def test_rgb_on_with_grey_coefficients_then_unequal_channels_renders(viewer, tmp_path):
    # Found by the soak: "rgb on" with grey coefficients makes a grey renderer, so the first
    # unequal channel needs a new one (Session::sync), not a setMaterial that refuses it; and back.
    run = subprocess.run([viewer, "--headless", "--model", "sphere", "--res", "8", "--size", "32x32",
                          "--frames", "5", "--out", str(tmp_path / "frames"), "--validation",
                          "--script", "1:rgb on;2:sigma_s 120 140 160;3:sigma_s 140;4:rgb off"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
