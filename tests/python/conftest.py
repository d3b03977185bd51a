"""Shared fixtures: the CLI next to the package, the real data (missing data fails, never skips)."""
import os
import pathlib
import subprocess

import pytest


def _env_path(name: str) -> pathlib.Path:
    value = os.environ.get(name)
    if not value:
        raise RuntimeError(f"{name} is not set: run the Python tests through ctest (make test)")
    return pathlib.Path(value)


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    return _env_path("LANDSCAPE_CLI")


@pytest.fixture(scope="session")
def source_dir() -> pathlib.Path:
    return _env_path("LANDSCAPE_SOURCE_DIR")


@pytest.fixture(scope="session")
def data() -> pathlib.Path:
    path = _env_path("LANDSCAPE_SHARED_DATA")
    if not (path / "cmu16833" / "robotdata1.log").is_file():
        raise RuntimeError(f"the real data is missing: {path} (see ../shared/data/README.md)")
    return path


@pytest.fixture(scope="session")
def run_cli(cli):
    def run(*args):
        return subprocess.run([str(cli), *map(str, args)], check=True, capture_output=True, text=True)
    return run
