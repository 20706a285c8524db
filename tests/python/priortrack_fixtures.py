"""Fixtures shared by the Python and viewer tests: the CLI, the bundled data, the test fixtures.

Run through CTest (label `python`), which sets PYTHONPATH to the build's package folder and
PRIORTRACK_CLI to the CLI. Missing bundled data skips a test on a developer's machine and
fails it under CI (CI set and not "false"/"0") or when PRIORTRACK_DATA is set explicitly,
as the C++ tests do (tests/support/test_support.h).
"""
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def must_not_skip() -> bool:
    ci = os.environ.get("CI", "")
    return (ci not in ("", "false", "0")) or bool(os.environ.get("PRIORTRACK_DATA"))


def data_root() -> pathlib.Path:
    env = os.environ.get("PRIORTRACK_DATA")
    return pathlib.Path(env) if env else REPO.parent / "shared" / "data"


@pytest.fixture(scope="session")
def cmu07() -> pathlib.Path:
    d = data_root() / "cmu" / "07"
    if not (d / "07_01.amc").is_file():
        message = f"bundled mocap {d}/07_01.amc not found: set PRIORTRACK_DATA to the folder holding cmu/"
        if must_not_skip():
            pytest.fail(message)
        pytest.skip(message)
    return d


@pytest.fixture(scope="session")
def cli() -> str:
    path = os.environ.get("PRIORTRACK_CLI")
    if not path or not os.access(path, os.X_OK):
        pytest.fail(f"PRIORTRACK_CLI={path!r} is not an executable priortrack CLI (run the tests through CTest)")
    return path


@pytest.fixture
def run_cli(cli):
    def run(*args, check=True):
        r = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"priortrack {' '.join(map(str, args))} exited {r.returncode}:\n{r.stderr}")
        return r
    return run


@pytest.fixture(scope="session")
def fixtures() -> pathlib.Path:
    return REPO / "tests" / "fixtures"
