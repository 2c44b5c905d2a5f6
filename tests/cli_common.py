"""What the end-to-end tests of the programs share (cli_test.py, bench_test.py, viewer_test.py,
hostile_test.py): running a program as a user does, reading its error lines and its PNGs, and the
table of bad inputs in tests/data/bad/README.md. The fixtures are in conftest.py.

pytest puts the test files' folder first on sys.path (there is no __init__.py here), so
`import cli_common` works whatever the working directory (CTest runs them from the source root).
"""
import json
import os
import re
import subprocess

import numpy as np
from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BAD = os.path.join(ROOT, "tests", "data", "bad")

# The sanitizer job (scripts/sanitize.sh) preloads libraries into the programs under test only:
# it passes them as $STEPMAP_TEST_PRELOAD so that this interpreter itself runs without them.
child_env = dict(os.environ)
if os.environ.get("STEPMAP_TEST_PRELOAD"):
    child_env["LD_PRELOAD"] = os.environ["STEPMAP_TEST_PRELOAD"]


def run(program, args, env=None, timeout=300, cwd=None, wrap=None):
    """Runs `program args` (after `wrap`, e.g. xvfb-run) with the test environment plus `env`,
    capturing stdout and stderr as text."""
    e = dict(child_env)
    if env:
        e.update(env)
    return subprocess.run((wrap or []) + [program] + list(args), capture_output=True, text=True, timeout=timeout,
                          cwd=cwd, env=e)


class Runs:
    """Runs each distinct command once: the tests that look at one run from different sides (its
    exit status, its output, the files it wrote) share it, and any one of them alone still works.
    `runs(args)` is `run(program, args)`, remembered by the arguments."""

    def __init__(self, program, **run_options):
        self.program, self.run_options, self.done = program, run_options, {}

    def __call__(self, args, **run_options):
        key = (tuple(args), repr(sorted(run_options.items())))
        if key not in self.done:
            self.done[key] = run(self.program, args, **{**self.run_options, **run_options})
        return self.done[key]


def detail(r):
    """A run's exit status and output, for an assertion's message."""
    return f"exit {r.returncode}, stderr {r.stderr.strip()!r}, stdout {r.stdout.strip()[:2000]!r}"


def error_lines(stderr):
    """The lines of a program's stderr that report an error."""
    return [line for line in stderr.splitlines() if "error:" in line]


def read_png(path):
    """A PNG as a numpy array (height, width, channels) of uint8: RGB or RGBA as the file has it."""
    with Image.open(path) as image:
        if image.mode not in ("RGB", "RGBA"):
            image = image.convert("RGBA" if "A" in image.getbands() else "RGB")
        return np.array(image)


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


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
