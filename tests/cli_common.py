"""What the end-to-end tests of the programs share (cli_test.py, bench_test.py, viewer_test.py):
running a program as a user does, counting checks, reading its error lines, and the table of bad
inputs in tests/data/bad/README.md.

The test scripts import it from their own folder: Python puts a script's folder first on sys.path,
so `import cli_common` works whatever the working directory (CTest runs them from the source root).
"""
import json
import os
import re
import subprocess

from png_read import read_png  # noqa: F401  (re-exported for the scripts that read PNGs)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BAD = os.path.join(ROOT, "tests", "data", "bad")

# The sanitizer job (scripts/sanitize.sh) preloads libraries into the programs under test only:
# it passes them as $STEPMAP_TEST_PRELOAD so that this interpreter itself runs without them.
child_env = dict(os.environ)
if os.environ.get("STEPMAP_TEST_PRELOAD"):
    child_env["LD_PRELOAD"] = os.environ["STEPMAP_TEST_PRELOAD"]

failures = []  # the names of the checks that failed
_counts = {"passed": 0}


def run(program, args, env=None, timeout=300, cwd=None, wrap=None):
    """Runs `program args` (after `wrap`, e.g. xvfb-run) with the test environment plus `env`,
    capturing stdout and stderr as text."""
    e = dict(child_env)
    if env:
        e.update(env)
    return subprocess.run((wrap or []) + [program] + args, capture_output=True, text=True, timeout=timeout, cwd=cwd,
                          env=e)


def check(name, ok, detail=""):
    """One check: prints `ok   name` or `FAIL name: detail` and counts it."""
    if ok:
        _counts["passed"] += 1
        print(f"ok   {name}")
    else:
        failures.append(name)
        print(f"FAIL {name}: {detail}")


def passed():
    return _counts["passed"]


def summary():
    """Prints the counts; the exit status for the script: 1 if any check failed."""
    print(f"{passed()} passed, {len(failures)} failed")
    return 1 if failures else 0


def error_lines(stderr):
    """The lines of a program's stderr that report an error."""
    return [line for line in stderr.splitlines() if "error:" in line]


def bad_input_cases(folder=BAD):
    """(file name, the message it must produce) for every row of the bad-input table in folder/README.md."""
    rows = []
    with open(os.path.join(folder, "README.md")) as f:
        for line in f:
            m = re.match(r"\|\s*`([^`]+)`\s*\|\s*`([^`]+)`\s*\|", line)
            if m:
                rows.append((m.group(1), m.group(2)))
    return rows


def bad_input_args(fname, tmp, folder=BAD):
    """The arguments that give a program the bad input `fname`: a scene file as it is, a .npy density
    volume through a scene (written into `tmp`) that names it, anything else as --mesh."""
    path = os.path.join(folder, fname)
    if fname.endswith(".npy"):
        scene = os.path.join(tmp, "uses_" + fname + ".json")
        with open(scene, "w") as f:
            json.dump({"mesh": "procedural:sphere", "material": {"density": {"kind": "npy", "file": path}}}, f)
        return [scene]
    return [path] if fname.endswith(".json") else ["--mesh", path]
