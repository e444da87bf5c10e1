"""What the tests share: the command line to compare with."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _cli_path():
    given = os.environ.get("SLIPSEARCH_CLI")
    if given:
        return pathlib.Path(given)
    for profile in ("release", "debug"):
        path = ROOT / "target" / profile / "slipsearch"
        if path.is_file():
            return path
    return None


@pytest.fixture(scope="session")
def cli():
    """Runs the command line: ``cli(*args)`` -> CompletedProcess (text).
    The binary is $SLIPSEARCH_CLI, else target/{release,debug}/slipsearch."""
    path = _cli_path()
    if path is None or not path.is_file():
        if os.environ.get("CI"):
            pytest.fail("no slipsearch binary: set SLIPSEARCH_CLI or build the crate")
        pytest.skip("no slipsearch binary: set SLIPSEARCH_CLI or run cargo build")

    def run(*args, check=True):
        done = subprocess.run(
            [str(path), *map(str, args)], capture_output=True, text=True, timeout=300
        )
        if check and done.returncode != 0:
            raise AssertionError(f"slipsearch {' '.join(map(str, args))}: {done.stderr}")
        return done

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    """The JSON a command prints with --json."""

    def run(*args):
        return json.loads(cli(*args, "--json").stdout)

    return run
