#!/usr/bin/env python3
"""Hostile files and outputs (issue 31): stepmap-render given a glTF or scene from anywhere exits
with one short line, within seconds, under a memory bound, reading nothing outside the model's
folder and writing nothing but complete outputs.

- Every case of hostile_files.py (made here, in a temporary folder, large files sparse): the exit
  status, the one `error:` line (at most 300 characters), the time (a hang is killed after 30 s
  and fails), the peak resident memory where the case is about memory, no file changed or added
  anywhere in the case folder, and no output.
- Outputs: a symlink at the target or inside a dump folder is replaced, its target left alone;
  --out X --dump-scene X is a usage error; --out naming a folder, and a folder where --dump-grid
  writes a file, fail before the render; nothing is left behind by a failure; a run that succeeds
  leaves its outputs and nothing else.
Usage: hostile_test.py <path to stepmap-render>
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

from cli_common import check, child_env, error_lines, summary
from hostile_files import Case

TIMEOUT_S = 30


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


def hostile_inputs(render, tmp):
    root = os.path.join(tmp, "cases")
    t0 = time.monotonic()
    made = subprocess.run([sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)), "hostile_files.py"), root],
                          capture_output=True, text=True, check=True)
    cases = {name: Case(**fields) for name, fields in json.loads(made.stdout).items()}
    print(f"made {len(cases)} hostile cases in {time.monotonic() - t0:.1f} s")
    before = snapshot(root)
    # Under relatime the first read of a file written just now moves its atime: secret.bin lies
    # outside the model folder, and a case that read it would show.
    secret = os.path.join(root, "secret.bin")
    secret_atime = os.stat(secret).st_atime_ns
    out_dir = os.path.join(tmp, "out")
    os.makedirs(out_dir)
    for name, c in cases.items():
        out = os.path.join(out_dir, "image.png")
        code, stderr, seconds, rss = run_measured(render, c.args + ["--out", out, "--size", "16x16", "--res", "4"],
                                                  cwd=os.path.join(root, "model"))
        lines = [line for line in stderr.splitlines() if line.strip()]
        errors = error_lines(stderr) if c.exit == 1 else lines
        fine = code == c.exit and seconds < TIMEOUT_S
        if c.exit != 0:
            fine = fine and len(errors) == 1 and c.message in errors[0] and len(errors[0]) <= 300 and len(lines) == 1
        if c.max_rss_mib:
            fine = fine and rss <= c.max_rss_mib
        check(f"{name}: exit {c.exit} in {seconds:.2f} s, {rss:.0f} MiB resident" + (f" (bound {c.max_rss_mib})" if c.max_rss_mib else ""),
              fine, f"exit {code}, {seconds:.1f} s, {rss:.0f} MiB, stderr {stderr[:600]!r}, expected {c.message!r}")
        check(f"{name}: nothing written, nothing outside read",
              os.listdir(out_dir) == [] and snapshot(root) == before and os.stat(secret).st_atime_ns == secret_atime,
              f"out: {os.listdir(out_dir)}, changed: {set(snapshot(root).items()) ^ set(before.items())}")
        for leftover in os.listdir(out_dir):
            os.remove(os.path.join(out_dir, leftover))


def outputs(render, tmp):
    base = os.path.join(tmp, "outputs")
    os.makedirs(base)
    small = ["--size", "16x16", "--res", "4"]
    victim = os.path.join(tmp, "victim.txt")
    with open(victim, "w") as f:
        f.write("keep me")

    # A symlink at the target is replaced by the image; the file it pointed to is untouched.
    out = os.path.join(base, "out.png")
    os.symlink(victim, out)
    grid = os.path.join(base, "grid")
    os.makedirs(grid)
    os.symlink(victim, os.path.join(grid, "grid.json"))
    code, stderr, _, _ = run_measured(render, small + ["--out", out, "--dump-grid", grid], cwd=base)
    check("a symlink at --out and inside --dump-grid is replaced, never written through",
          code == 0 and open(victim).read() == "keep me" and not os.path.islink(out) and os.path.isfile(out)
          and not os.path.islink(os.path.join(grid, "grid.json")) and os.path.isfile(os.path.join(grid, "cost.npy"))
          and sorted(os.listdir(base)) == ["grid", "out.png"], f"exit {code}: {stderr} {os.listdir(base)}")

    # --out X --dump-scene X: a usage error, nothing created.
    same = os.path.join(base, "same")
    code, stderr, _, _ = run_measured(render, small + ["--out", same + ".png", "--dump-scene", same + ".png"], cwd=base)
    check("--out X --dump-scene X is a usage error and creates nothing",
          code == 2 and "writes the same file as" in stderr or "is the folder of" in stderr and code == 2
          and sorted(os.listdir(base)) == ["grid", "out.png"], f"exit {code}: {stderr} {os.listdir(base)}")

    # --out naming a folder: refused before rendering (no Vulkan device is even opened: fast).
    folder = os.path.join(base, "folder.png")
    os.makedirs(folder)
    code, stderr, seconds, _ = run_measured(render, small + ["--out", folder], cwd=base)
    errors = error_lines(stderr)
    check(f"--out naming a folder fails before the render ({seconds:.2f} s)",
          code == 1 and len(errors) == 1 and "--out " + folder + ": is a folder" in errors[0] and os.listdir(folder) == [],
          f"exit {code}: {stderr}")
    os.rmdir(folder)

    # A folder where --dump-grid writes a file: refused before the render; the image is not written either.
    grid2 = os.path.join(base, "grid2")
    os.makedirs(os.path.join(grid2, "solid.npy"))
    out2 = os.path.join(base, "out2.png")
    code, stderr, _, _ = run_measured(render, small + ["--out", out2, "--dump-grid", grid2], cwd=base)
    errors = error_lines(stderr)
    check("a folder where --dump-grid writes a file: one error, no image, nothing left behind",
          code == 1 and len(errors) == 1 and "is a folder, where the run writes a file" in errors[0]
          and sorted(os.listdir(base)) == ["grid", "grid2", "out.png"] and os.listdir(grid2) == ["solid.npy"],
          f"exit {code}: {stderr} {os.listdir(base)}")

    # A failure after the outputs were staged (a bad mesh) leaves no staging folder behind.
    missing = os.path.join(base, "absent.glb")
    code, stderr, _, _ = run_measured(render, small + ["--mesh", missing, "--out", os.path.join(base, "x.png"),
                                                       "--dump-scene", os.path.join(base, "dump")], cwd=base)
    check("a failed run leaves no staging folder and no partial dump",
          code == 1 and sorted(os.listdir(base)) == ["grid", "grid2", "out.png"], f"exit {code}: {stderr} {os.listdir(base)}")


def main():
    render = os.path.abspath(sys.argv[1])
    with tempfile.TemporaryDirectory(prefix="stepmap-hostile-") as tmp:
        hostile_inputs(render, tmp)
        outputs(render, tmp)
    return summary()


if __name__ == "__main__":
    sys.exit(main())
