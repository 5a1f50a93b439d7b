"""Shared test fixtures: the repository root, the validated config and the plant."""

from __future__ import annotations

import copy
import importlib.util
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
SHARED_DIR = REPO_ROOT.parent / "shared"


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO_ROOT


@pytest.fixture(scope="session")
def repo_script():
    """Load a script of the repository that is not part of the package (benchmarks/,
    scripts/) as a module, by its path from the repository root."""

    def load(relative_path: str):
        path = REPO_ROOT / relative_path
        spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module

    return load


@pytest.fixture(scope="session")
def base_config() -> dict:
    from ventreserve.config_io import load_config

    return load_config(REPO_ROOT / "config" / "config.yaml")


@pytest.fixture()
def config(base_config) -> dict:
    """A deep copy of the config a test may change freely."""
    return copy.deepcopy(base_config)


@pytest.fixture(scope="session")
def published_cell() -> dict:
    """The paper's published P42A cell values (the plant's reference parameters)."""
    from ventreserve.plant.parameters import read_cell_params

    return read_cell_params(REPO_ROOT / "config" / "cell_p42a_published.json")


@pytest.fixture(scope="session")
def plant(base_config, published_cell):
    """The paper's plant: cabin loop holding the comfort set-point control.setpoints.t_op_set_c."""
    from ventreserve.plant import plant_params

    return plant_params(base_config, cell=published_cell)
