"""pytest fixtures of the end-to-end tests of the programs (cli_test.py, bench_test.py, viewer_test.py,
hostile_test.py): the programs under test, given on the command line as CTest does
(tests/cli.cmake and the others):

    python3 -m pytest -q tests/cli_test.py --render build/tools/render/stepmap-render

and a temporary folder each test file shares.
"""
import os

import pytest

from cli_common import Runs

PROGRAMS = {"render": "stepmap-render", "bench": "stepmap-bench", "viewer": "stepmap-viewer"}


def pytest_addoption(parser):
    for option, program in PROGRAMS.items():
        parser.addoption(f"--{option}", metavar="PATH", help=f"the {program} to test")


def program(request, option):
    path = request.config.getoption(option)
    if not path:
        pytest.fail(f"--{option} PATH is required: the {PROGRAMS[option]} to test", pytrace=False)
    path = os.path.abspath(path)
    if not os.access(path, os.X_OK):
        pytest.fail(f"--{option} {path}: not an executable file", pytrace=False)
    return path


@pytest.fixture(scope="session")
def render(request):
    """The stepmap-render under test (--render PATH)."""
    return program(request, "render")


@pytest.fixture(scope="session")
def bench(request):
    """The stepmap-bench under test (--bench PATH)."""
    return program(request, "bench")


@pytest.fixture(scope="session")
def viewer(request):
    """The stepmap-viewer under test (--viewer PATH)."""
    return program(request, "viewer")


@pytest.fixture(scope="module")
def tmp(tmp_path_factory, request):
    """A temporary folder the tests of one file share (the outputs several tests look at)."""
    return str(tmp_path_factory.mktemp(request.module.__name__))


@pytest.fixture(scope="module")
def render_once(render):
    """stepmap-render, each distinct command run once for the test file (Runs)."""
    return Runs(render)
