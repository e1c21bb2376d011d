"""Shared fixtures: the built FMU, its unpacked directory and a logging host."""
from __future__ import annotations

from pathlib import Path

from fmpy import extract, read_model_description

import pytest

from helpers.paths import FMU3_PATH, FMU_PATH


@pytest.fixture(scope="session")
def fmu_path() -> Path:
    if not FMU_PATH.exists():
        pytest.fail(f"{FMU_PATH} is missing: run ./build.sh first")
    return FMU_PATH


@pytest.fixture(scope="session")
def unzipped(fmu_path: Path, tmp_path_factory) -> str:

    return extract(str(fmu_path), unzipdir=str(tmp_path_factory.mktemp("fmu")))


@pytest.fixture(scope="session")
def model_description(fmu_path: Path):

    return read_model_description(str(fmu_path))


@pytest.fixture(scope="session")
def fmu3_path() -> Path:
    if not FMU3_PATH.exists():
        pytest.fail(f"{FMU3_PATH} is missing: run ./build.sh first")
    return FMU3_PATH


@pytest.fixture(scope="session")
def md3(fmu3_path):
    return read_model_description(str(fmu3_path))


@pytest.fixture(scope="session")
def unzipped3(fmu3_path, tmp_path_factory) -> str:
    return extract(str(fmu3_path), unzipdir=str(tmp_path_factory.mktemp("fmu3")))
