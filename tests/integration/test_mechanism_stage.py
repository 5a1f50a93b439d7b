"""The mechanism stage end to end: outputs, ledger records with hashes, and the
Snakefile's start-up config validation."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pandas as pd
import pytest

from ventreserve import ledger
from ventreserve.plant.mechanism import SUMMARY_COLUMNS, run_stage


def test_stage_writes_outputs_and_ledger(tmp_path, repo_root, base_config):
    out = SimpleNamespace(summary=tmp_path / "summary.csv", gains=tmp_path / "gains.csv",
                          traces=tmp_path / "traces.parquet", numbers=tmp_path / "numbers" / "mechanism.json")
    cell = repo_root / "config" / "cell_p42a_published.json"
    plant_cfg = json.loads(json.dumps(base_config["plant"]))
    plant_cfg["battery"]["cell_params_file"] = str(cell)
    params = {"plant": plant_cfg, "t_op_set_c": base_config["control"]["setpoints"]["t_op_set_c"],
              "t_op_settling_s": base_config["control"]["gates"]["settling_s"],
              "stress_case": base_config["stress_case"], "mechanism": base_config["mechanism"],
              "drive_cycles": base_config["drive_cycles"]}
    run_stage(params, SimpleNamespace(cell=str(cell)), out, tmp_path / "mechanism.log")

    summary = pd.read_csv(out.summary)
    assert list(summary.columns) == SUMMARY_COLUMNS + ["data_origin"]
    assert set(summary.plant) == {"shared", "decoupled"}
    assert len(summary) == 2 * len(base_config["mechanism"]["fresh_fractions"])
    gains = pd.read_csv(out.gains)
    assert list(gains.columns) == ["k_cab_scale", "k_bat_scale", "t_b_peak_c", "data_origin"] and len(gains) == 9
    # the published cell values run through the model: both tables say so on every row
    assert set(summary.data_origin) == set(gains.data_origin) == {"published"}
    assert ledger.parquet_data_origin(out.traces) == "published"
    records = {r["key"]: r for r in ledger.read_stage_numbers(out.numbers)}
    rec = records["mechanism.shared.f043.t_b_peak_c"]
    assert rec["value"] == pytest.approx(summary.query("plant == 'shared' and fresh_fraction == 0.43").t_b_peak_c.item(), rel=1e-5)
    assert rec["unit"] == "degC" and rec["stage"] == "mechanism" and rec["rule"] == "mechanism"
    assert rec["inputs"] == {str(cell): ledger.sha256_file(cell)}
    assert rec["data_origin"] == "published"  # the published cell values, no sample involved
    assert rec["code_version"]["commit"]
    for key in ("stress.t_amb_c", "stress.p_max_w", "mechanism.decoupled.t_b_peak_c",
                "mechanism.gain_study.t_b_peak_max_c", "mechanism.crossing_fresh_fraction",
                "mechanism.shared.t_op_settled_max_c"):
        assert key in records, key
    # maximum cooling holds the comfort set-point (the cabin loop is load-compensated)
    t_set = base_config["control"]["setpoints"]["t_op_set_c"]
    assert t_set - 0.25 <= records["mechanism.shared.t_op_settled_min_c"]["value"]
    assert records["mechanism.shared.t_op_settled_max_c"]["value"] <= t_set + 0.25
    assert "wrote" in (tmp_path / "mechanism.log").read_text()


def _snakemake(repo_root, *args, cwd):
    exe = Path(sys.executable).with_name("snakemake")
    return subprocess.run([str(exe), "-s", str(repo_root / "Snakefile"), "-n", "--directory", str(cwd), *args],
                          capture_output=True, text=True, timeout=120)


def test_snakefile_rejects_bad_config_with_its_name(tmp_path, repo_root):
    shutil.copytree(repo_root / "config", tmp_path / "config")
    res = _snakemake(repo_root, "--config", "data_source=internet", cwd=tmp_path)
    assert res.returncode != 0
    assert "config data_source: 'internet' is not one of" in res.stdout + res.stderr
