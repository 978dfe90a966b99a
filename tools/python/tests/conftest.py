"""Shared fixtures: the logs of tests/bindings/make-fixture-logs (SEXTANT_FIXTURE_DIR), the build
folder's C++ tools (SEXTANT_BINARY_DIR), a scratch folder (SEXTANT_TEST_OUTPUT_DIR). ctest sets
all three (tests/bindings/CMakeLists.txt)."""
import os
import pathlib

import pytest


def _env(name: str) -> pathlib.Path:
    value = os.environ.get(name)
    if not value:
        if os.environ.get("CI") == "true":
            pytest.fail(f"{name} is not set (run through ctest -R bindings)")
        pytest.skip(f"{name} is not set (run through ctest -R bindings)")
    return pathlib.Path(value)


@pytest.fixture(scope="session")
def fixture_dir():
    return _env("SEXTANT_FIXTURE_DIR")


@pytest.fixture(scope="session")
def logs(fixture_dir):
    listed = (fixture_dir / "logs.txt").read_text().split()
    assert listed, "logs.txt lists no logs"
    return listed


@pytest.fixture(scope="session")
def bindir():
    return _env("SEXTANT_BINARY_DIR")


@pytest.fixture(scope="session")
def outdir():
    d = _env("SEXTANT_TEST_OUTPUT_DIR")
    d.mkdir(parents=True, exist_ok=True)
    return d
