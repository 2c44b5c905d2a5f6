"""The exit statuses of stepmap-render, stepmap-bench and stepmap-viewer (CTest: exit_codes), the rule
--help states: 0 on success, 1 on a runtime error (a file that cannot be read, no usable device),
2 on a usage error (an unknown option, a bad value, a missing value, options that conflict). Each
error is one line on stderr, "<program>: error: ...", and a usage error's ends "(see --help)".
Every case fails before a frame is rendered, so the file runs in seconds.
Usage: python3 -m pytest -q tests/exit_codes_test.py --render PATH --bench PATH [--viewer PATH]
"""
import pytest

from cli_common import detail, run

# (program, test id, arguments, exit status, text the one line holds). "{tmp}" is the test's own
# temporary folder.
CASES = [
    ("render", "unknown option", ["--frobnicate"], 2, "unknown option --frobnicate"),
    ("render", "bad value", ["--size", "10x"], 2, "--size: expected WxH"),
    ("render", "value out of range", ["--multi", "9"], 2, "--multi: expected a cluster count from 1 to 8"),
    ("render", "missing value", ["--out"], 2, "--out needs a value"),
    ("render", "conflicting options", ["--propagation", "exact", "--softmin", "0.1"], 2, "cannot be combined"),
    ("render", "two scene files", ["a.json", "b.json"], 2, "more than one scene file given (a.json, b.json)"),
    ("render", "missing scene file", ["{tmp}/absent.json", "--out", "{tmp}/out.png"], 1, "absent.json"),
    ("render", "no such device", ["--device", "no-such-gpu", "--out", "{tmp}/out.png"], 1, "no usable Vulkan device"),
    ("bench", "unknown option", ["--frobnicate"], 2, "unknown option --frobnicate"),
    ("bench", "bad value", ["--res", "8,fine"], 2, '--res: expected an integer N >= 2 or "auto", got "fine"'),
    ("bench", "value out of range", ["--devices", "9"], 2, "--devices: expected a device count from 1 to 8"),
    ("bench", "missing value", ["--models"], 2, "--models needs a value"),
    ("bench", "conflicting options", ["--scene", "x.json", "--models", "torus"], 2, "--scene and --models cannot be combined"),
    ("bench", "unexpected argument", ["torus"], 2, "unexpected argument torus"),
    ("bench", "missing scene file", ["--scene", "{tmp}/absent.json"], 1, "absent.json"),
    ("bench", "missing mesh", ["--models", "{tmp}/absent.glb"], 1, "no such file"),
    ("viewer", "unknown option", ["--headless", "--frobnicate"], 2, "unknown option --frobnicate"),
    ("viewer", "bad value", ["--headless", "--tonemap", "filmic"], 2, "--tonemap: expected none, neutral or aces"),
    ("viewer", "unknown technique", ["--headless", "--technique", "raytraced"], 2,
     "--technique: expected voxel, thickness or screen-space"),
    ("viewer", "value out of range", ["--headless", "--frames", "0"], 2, "--frames: expected an integer >= 1"),
    ("viewer", "missing value", ["--headless", "--exposure"], 2, "--exposure needs a value"),
    ("viewer", "conflicting options", ["--headless", "--screenshot", "{tmp}/shot.png"], 2, "--screenshot is for the window"),
    ("viewer", "missing scene file", ["--headless", "--out", "{tmp}/d", "{tmp}/absent.json"], 1, "absent.json"),
    ("viewer", "unreadable script file", ["--headless", "--out", "{tmp}/d", "--script", "@{tmp}/absent.txt"], 1,
     "cannot read the file"),
]


@pytest.mark.parametrize("program, args, code, text", [(c[0],) + c[2:] for c in CASES], ids=[f"{c[0]}: {c[1]}" for c in CASES])
def test_exit_status_and_one_error_line(request, tmp_path, program, args, code, text):
    path = request.getfixturevalue(program)
    r = run(path, [a.format(tmp=tmp_path) for a in args], timeout=120)
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert r.returncode == code and len(lines) == 1, f"{detail(r)}; expected exit {code} and one line"
    assert lines[0].startswith(f"stepmap-{program}: error: ") and text in lines[0], f"{detail(r)}; expected {text!r}"
    assert lines[0].endswith("(see --help)") == (code == 2), detail(r)


@pytest.mark.parametrize("program", ["render", "bench", "viewer"])
def test_help_states_the_exit_statuses(request, program):
    r = run(request.getfixturevalue(program), ["--help"], timeout=60)
    assert r.returncode == 0 and r.stderr == "", detail(r)
    assert r.stdout.startswith(f"usage: stepmap-{program} ") and "exit status: 0 on success; 1 on a runtime error" in r.stdout \
        and "2 on a usage error" in r.stdout, r.stdout[-600:]
