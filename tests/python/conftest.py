"""Fixtures of the Python binding tests (tests/python, registered in ctest by
tests/python/CMakeLists.txt, which sets PYTHONPATH to build/python and
OMNIMAPPER_CLI to the built CLI). Data: the committed fixtures under
configs/data (unit tests) and ../shared/data (label dataset: OMNIMAPPER_DATA,
else the folder configured at build time in OMNIMAPPER_DATA_DEFAULT)."""

import json
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]


def _cli_path():
    cli = os.environ.get("OMNIMAPPER_CLI")
    if not cli:
        pytest.fail("OMNIMAPPER_CLI is not set (run the tests through ctest)")
    return cli


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE_DIR


@pytest.fixture(scope="session")
def cli():
    """cli(*args) -> CompletedProcess of the omnimapper program (checked)."""
    path = _cli_path()

    def run(*args, check=True):
        proc = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
        if check and proc.returncode != 0:
            pytest.fail(f"omnimapper {' '.join(map(str, args))} failed ({proc.returncode}):\n"
                        f"{proc.stderr}")
        return proc

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    """cli_json(*args) -> the one JSON object the command prints on stdout."""
    return lambda *args: json.loads(cli(*args).stdout)


@pytest.fixture(scope="session")
def data_dir():
    root = os.environ.get("OMNIMAPPER_DATA") or os.environ.get("OMNIMAPPER_DATA_DEFAULT")
    if not root or not pathlib.Path(root).is_dir():
        pytest.skip(f"shared data folder not found ({root!r}); set OMNIMAPPER_DATA")
    return pathlib.Path(root)
