"""Every evidence table under docs/control_studies (the command-line studies docs/control.md
quotes) carries its provenance: the command that wrote it, the hashes of its inputs and the
commit, and a data origin that agrees with the table's own data_origin column."""

from __future__ import annotations

import importlib
import json
from pathlib import Path

import pandas as pd
import pytest

from ventreserve import ledger

STUDIES = "docs/control_studies"
TABLES = sorted(p.name for p in (Path(__file__).resolve().parents[2] / STUDIES).glob("*.csv"))


def test_there_are_study_tables():
    assert len(TABLES) >= 10  # a moved folder would otherwise parametrize nothing


@pytest.mark.parametrize("name", TABLES)
def test_study_table_has_its_provenance(repo_root, name):
    table_path = repo_root / STUDIES / name
    prov_path = table_path.with_name(name + ".provenance.json")
    assert prov_path.is_file(), f"{name}: no {prov_path.name}"
    prov = json.loads(prov_path.read_text())
    assert prov["table"] == f"{STUDIES}/{name}"
    python, flag, module = prov["command"][:3]
    assert (python, flag) == ("python", "-m") and module.startswith("ventreserve.control.")
    assert hasattr(importlib.import_module(module), "main"), f"{name}: {module} has no main()"
    assert prov["inputs"] and all(len(h) == 64 for h in prov["inputs"].values())
    assert len(prov["code_version"]["commit"]) == 40 and prov["code_version"]["dirty"] is False
    table = pd.read_csv(table_path)
    assert table.columns[-1] == "data_origin"
    assert prov["data_origin"] == ledger.combine_origins(*table.data_origin.unique())
