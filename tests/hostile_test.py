"""Hostile files and outputs (issue 31): stepmap-render given a glTF or scene from anywhere exits
with one short line, within seconds, under a memory bound, reading nothing outside the model's
folder and writing nothing but complete outputs (CTest: hostile_files).

- Every case of hostile_files.py (made once per run, in a temporary folder, large files sparse): the
  exit status, the one `error:` line (at most 300 characters), the time (a hang is killed after
  30 s and fails), the peak resident memory where the case is about memory (not in a sanitizer
  build: ASan's shadow memory, redzones and quarantine say nothing about the program's own peak, so
  the regular build's run of this file asserts it); and no file changed or
  added anywhere in the case folder, and no output.
- Outputs: a symlink at the target or inside a dump folder is replaced, its target left alone;
  --out X --dump-scene X is a usage error; --out naming a folder, and a folder where --dump-grid
  writes a file, fail before the render; nothing is left behind by a failure; a run that succeeds
  leaves its outputs and nothing else.
Usage: python3 -m pytest -q tests/hostile_test.py --render PATH/stepmap-render
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

import pytest

from cli_common import child_env, error_lines
from hostile_files import Case

TIMEOUT_S = 30
SMALL = ["--size", "16x16", "--res", "4"]
CASES_KEY = pytest.StashKey()
# The sanitizer build hands its programs the ASan runtime to preload (cmake/StepmapHelpers.cmake).
SANITIZED = bool(os.environ.get("STEPMAP_TEST_PRELOAD"))


def run_measured(program, args, cwd):
    """Runs the program; (exit status, stderr, seconds, peak resident MiB). Killed after TIMEOUT_S (status -9)."""
    start = time.monotonic()
    p = subprocess.Popen([program] + args, cwd=cwd, env=child_env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         text=True)
    killer = threading.Timer(TIMEOUT_S, lambda: p.send_signal(signal.SIGKILL))
    killer.start()
    stderr = p.stderr.read()
    _, status, usage = os.wait4(p.pid, 0)
    p.returncode = 0  # reaped by wait4
    killer.cancel()
    seconds = time.monotonic() - start
    code = os.waitstatus_to_exitcode(status)
    return code, stderr, seconds, usage.ru_maxrss / 1024.0


def snapshot(folder):
    """{path: (size, mtime)} of everything under folder (folders: their names only), symlinks not followed."""
    seen = {}
    for dirpath, dirnames, filenames in os.walk(folder):
        for name in dirnames:
            seen[os.path.join(dirpath, name)] = "folder"
        for name in filenames:
            path = os.path.join(dirpath, name)
            st = os.lstat(path)
            seen[path] = (st.st_size, st.st_mtime_ns)
    return seen


def made_cases(config):
    """(folder, {name: Case}): every case of hostile_files.py, made once per run. A child process makes
    them, to keep this one's memory small: a child's peak resident memory counts the parent's at the fork."""
    if CASES_KEY not in config.stash:
        tmp = tempfile.mkdtemp(prefix="stepmap-hostile-")
        config.add_cleanup(lambda: shutil.rmtree(tmp, ignore_errors=True))
        root = os.path.join(tmp, "cases")
        made = subprocess.run([sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)), "hostile_files.py"), root],
                              capture_output=True, text=True, check=True)
        config.stash[CASES_KEY] = (root, {name: Case(**fields) for name, fields in json.loads(made.stdout).items()})
    return config.stash[CASES_KEY]


def pytest_generate_tests(metafunc):
    # The cases are named by hostile_files.py, so they are made before the tests are collected.
    if "case_name" in metafunc.fixturenames:
        metafunc.parametrize("case_name", list(made_cases(metafunc.config)[1]))


@pytest.fixture(scope="module")
def hostile_runs(render, request, tmp_path_factory):
    """run(name) -> what running case `name` did, run once: exit status, stderr, seconds, peak MiB,
    what it left in the output folder and what changed in the case folder or outside it."""
    root, cases = made_cases(request.config)
    before = snapshot(root)
    # Under relatime the first read of a file written just now moves its atime: secret.bin lies
    # outside the model folder, and a case that read it would show.
    secret = os.path.join(root, "secret.bin")
    secret_atime = os.stat(secret).st_atime_ns
    out_dir = str(tmp_path_factory.mktemp("out"))
    done = {}

    def run(name):
        if name not in done:
            c = cases[name]
            code, stderr, seconds, rss = run_measured(render, c.args + ["--out", os.path.join(out_dir, "image.png")] + SMALL,
                                                      cwd=os.path.join(root, "model"))
            after = snapshot(root)
            done[name] = {"case": c, "code": code, "stderr": stderr, "seconds": seconds, "rss": rss,
                          "written": os.listdir(out_dir), "changed": set(after.items()) ^ set(before.items()),
                          "secret_read": os.stat(secret).st_atime_ns != secret_atime}
            for leftover in os.listdir(out_dir):
                os.remove(os.path.join(out_dir, leftover))
        return done[name]

    return run


def test_hostile_input_exit_status_error_line_time_and_memory(hostile_runs, case_name):
    d = hostile_runs(case_name)
    c, stderr = d["case"], d["stderr"]
    lines = [line for line in stderr.splitlines() if line.strip()]
    errors = error_lines(stderr) if c.exit == 1 else lines
    what = f"exit {d['code']} in {d['seconds']:.1f} s, {d['rss']:.0f} MiB, stderr {stderr[:600]!r}"
    assert d["code"] == c.exit and d["seconds"] < TIMEOUT_S, f"{what}; expected exit {c.exit} within {TIMEOUT_S} s"
    if c.exit != 0:
        assert len(errors) == 1 and c.message in errors[0] and len(errors[0]) <= 300 and len(lines) == 1, \
            f"{what}; expected one line of at most 300 characters with {c.message!r}"
    if c.max_rss_mib and not SANITIZED:
        assert d["rss"] <= c.max_rss_mib, f"{what}; bound {c.max_rss_mib} MiB"


def test_hostile_input_writes_nothing_and_reads_nothing_outside(hostile_runs, case_name):
    d = hostile_runs(case_name)
    assert d["written"] == [], f"written: {d['written']}"
    assert not d["changed"], f"changed in the case folder: {d['changed']}"
    assert not d["secret_read"], "secret.bin, outside the model's folder, was read"


@pytest.fixture
def victim(tmp_path):
    """A file that symlinks at outputs point to: it must keep its contents."""
    path = str(tmp_path / "victim.txt")
    with open(path, "w") as f:
        f.write("keep me")
    return path


@pytest.fixture
def base(tmp_path):
    """The folder the outputs of an outputs test go into (empty)."""
    folder = tmp_path / "outputs"
    folder.mkdir()
    return str(folder)


def test_a_symlink_at_out_and_inside_dump_grid_is_replaced_never_written_through(render, base, victim):
    out = os.path.join(base, "out.png")
    os.symlink(victim, out)
    grid = os.path.join(base, "grid")
    os.makedirs(grid)
    os.symlink(victim, os.path.join(grid, "grid.json"))
    code, stderr, _, _ = run_measured(render, SMALL + ["--out", out, "--dump-grid", grid], cwd=base)
    assert code == 0, f"exit {code}: {stderr}"
    with open(victim) as f:
        assert f.read() == "keep me", "the symlinks' target was written"
    assert not os.path.islink(out) and os.path.isfile(out), "--out is still a symlink"
    assert not os.path.islink(os.path.join(grid, "grid.json")) and os.path.isfile(os.path.join(grid, "cost.npy")), \
        os.listdir(grid)
    assert sorted(os.listdir(base)) == ["grid", "out.png"], os.listdir(base)


def test_out_and_dump_scene_naming_one_file_is_a_usage_error_and_creates_nothing(render, base):
    same = os.path.join(base, "same.png")
    code, stderr, _, _ = run_measured(render, SMALL + ["--out", same, "--dump-scene", same], cwd=base)
    assert code == 2 and ("writes the same file as" in stderr or "is the folder of" in stderr), f"exit {code}: {stderr}"
    assert os.listdir(base) == [], os.listdir(base)


def test_out_naming_a_folder_fails_before_the_render(render, base):
    # Refused before rendering (no Vulkan device is even opened: fast).
    folder = os.path.join(base, "folder.png")
    os.makedirs(folder)
    code, stderr, seconds, _ = run_measured(render, SMALL + ["--out", folder], cwd=base)
    errors = error_lines(stderr)
    assert code == 1 and len(errors) == 1 and "--out " + folder + ": is a folder" in errors[0], \
        f"exit {code} in {seconds:.2f} s: {stderr}"
    assert os.listdir(folder) == [], os.listdir(folder)


def test_a_folder_where_dump_grid_writes_a_file_is_one_error_and_nothing_is_written(render, base):
    grid = os.path.join(base, "grid")
    os.makedirs(os.path.join(grid, "solid.npy"))
    out = os.path.join(base, "out.png")
    code, stderr, _, _ = run_measured(render, SMALL + ["--out", out, "--dump-grid", grid], cwd=base)
    errors = error_lines(stderr)
    assert code == 1 and len(errors) == 1 and "is a folder, where the run writes a file" in errors[0], f"exit {code}: {stderr}"
    assert sorted(os.listdir(base)) == ["grid"] and os.listdir(grid) == ["solid.npy"], os.listdir(base)


def test_a_failed_run_leaves_no_staging_folder_and_no_partial_dump(render, base):
    # The outputs are staged before the mesh is read; the bad mesh fails after that.
    missing = os.path.join(base, "absent.glb")
    code, stderr, _, _ = run_measured(render, SMALL + ["--mesh", missing, "--out", os.path.join(base, "x.png"),
                                                       "--dump-scene", os.path.join(base, "dump")], cwd=base)
    assert code == 1 and os.listdir(base) == [], f"exit {code}: {stderr} {os.listdir(base)}"
