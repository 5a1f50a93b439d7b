"""The CEM budget study's command line reads budgets as POPULATIONxITERATIONS and refuses anything else."""

from __future__ import annotations

import argparse

import pytest

from ventreserve.control import cem_budget


def test_budget_reads_population_by_iterations():
    assert cem_budget.budget("128x5") == (128, 5)
    assert cem_budget.budget("64x3") == (64, 3)


@pytest.mark.parametrize("text", ["128", "x5", "128x", "128x0", "1x5", "12.5x3", "-4x2", "axb"])
def test_budget_refuses_what_is_not_a_budget(text):
    with pytest.raises(argparse.ArgumentTypeError, match="POPULATIONxITERATIONS"):
        cem_budget.budget(text)


def test_command_line_rejects_a_bad_budget_before_any_run(capsys):
    with pytest.raises(SystemExit) as err:
        cem_budget.main(["128x5", "64"])
    assert err.value.code == 2
    assert "is not POPULATIONxITERATIONS" in capsys.readouterr().err


def test_study_table_carries_its_provenance_and_data_origin(tmp_path):
    import json

    import pandas as pd

    from ventreserve import ledger
    from ventreserve.control.calibrate import write_study_table

    cfg, model, cell = (tmp_path / n for n in ("config.yaml", "model.pt", "cell.json"))
    for i, f in enumerate((cfg, model, cell)):
        f.write_text(f"content {i}\n")
    table = pd.DataFrame({"budget": ["8x1"], "t_b_max_c": [39.5], "data_origin": ["synthetic"]})
    out = tmp_path / "studies" / "t.csv"
    write_study_table(out, table, "ventreserve.control.cem_budget", ["8x1"], str(cfg), str(model),
                      {"plant": {"battery": {"cell_params_file": str(cell)}}})
    assert pd.read_csv(out).equals(table)
    prov = json.loads((tmp_path / "studies" / "t.csv.provenance.json").read_text())
    assert prov["command"] == ["python", "-m", "ventreserve.control.cem_budget", "8x1"]
    assert prov["inputs"] == {str(f): ledger.sha256_file(f) for f in (cfg, model, cell)}
    assert prov["data_origin"] == "synthetic"
    assert prov["code_version"] == ledger.code_version()  # taken at the write when none is given
    # a study writing several tables records the version it took before its first write (a
    # rewritten tracked table would otherwise mark the tree dirty for the tables after it)
    taken = {"commit": "0" * 40, "dirty": False}
    write_study_table(out, table, "ventreserve.control.cem_budget", ["8x1"], str(cfg), str(model),
                      {"plant": {"battery": {"cell_params_file": str(cell)}}}, code_version=taken)
    assert json.loads((tmp_path / "studies" / "t.csv.provenance.json").read_text())["code_version"] == taken


def test_setting_reads_a_numeric_override_of_a_control_section():
    assert cem_budget.setting("limits.t_op_c=25.25") == ("limits", "t_op_c", 25.25)
    assert cem_budget.setting("weights.comfort_per_k2h=0.01") == ("weights", "comfort_per_k2h", 0.01)
    for bad in ("limits.t_op_c", "t_op_c=25", "plant.ua=1", "limits.t_op_c=warm"):
        with pytest.raises(argparse.ArgumentTypeError, match="SECTION.KEY=NUMBER"):
            cem_budget.setting(bad)
