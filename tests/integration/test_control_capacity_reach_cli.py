"""The capacity-reach command end to end on a short drive and a tiny surrogate: its runs, dealt
to two spawned worker processes, are the workflow's own compressor-map runs (to the 6
significant digits its tables carry)."""

from __future__ import annotations

import json

import pandas as pd
import pytest
import torch
import yaml

from control_helpers import TINY_SURROGATE as TINY
from ventreserve.control import capacity_reach as cr
from ventreserve.control import surrogate as sur
from ventreserve.control.calibrate import command_line_params
from ventreserve.control.stage import execute_runs
from ventreserve.control.studies import study_runs

METRICS = ["t_b_max_c", "co2_peak_ppm", "t_op_rmse_c", "drive_energy_kwh", "feasible"]


@pytest.mark.slow
def test_study_in_worker_processes_equals_the_workflows_own_runs(tmp_path, repo_root, plant):
    cfg = yaml.safe_load((repo_root / "config" / "config.yaml").read_text())
    cfg["plant"]["battery"]["cell_params_file"] = str(repo_root / "config" / "cell_p42a_published.json")
    c = cfg["control"]
    c["mpc"].update(population=16, elites=4, iterations=2, horizon_intervals=3)
    c["batch"]["n_seeds"] = 2
    c["drive"] = {**c["drive"], "drive_duration_s": 300.0, "event_start_s": 60.0, "event_duration_s": 120.0}
    config_path = tmp_path / "config.yaml"
    config_path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    torch.set_num_threads(1)
    model, _, _ = sur.train_surrogate(plant, TINY, seed=5)
    model_path = tmp_path / "surrogate.pt"
    sur.save(model, model_path, TINY)

    out = tmp_path / "reach.csv"
    argv = ["--config", str(config_path), "--model", str(model_path), "--scales", "1.2", "0.8", "--processes", "2",
            "--out", str(out), "--figure", str(tmp_path / "reach.pdf")]
    assert cr.main(argv) == 0
    runs = pd.read_csv(out.with_name("reach_runs.csv"))
    summary = pd.read_csv(out)
    # the paper's published cell, not a fit from a sample
    assert list(summary.case) == ["cap080", "cap120"] and set(summary.data_origin) == {"published"}
    assert len(runs) == 2 * 2 * 2 and (tmp_path / "reach.png").is_file()
    provenance = json.loads(out.with_name("reach.csv.provenance.json").read_text())
    assert provenance["command"][:3] == ["python", "-m", "ventreserve.control.capacity_reach"]

    # the workflow's own path: the compressor map's runs at these scales, one batch, this process
    params = command_line_params(str(config_path))
    params["control"]["compressor_map"]["cases"] = {"cap080": 0.8, "cap120": 1.2}
    direct = pd.DataFrame([res for _, res in execute_runs(params, str(model_path),
                                                          study_runs(params, "compressor"))])
    key = ["name", "role", "seed"]
    mine = runs.set_index(key).sort_index()[METRICS]
    theirs = direct.set_index(key).sort_index()[METRICS]
    assert mine.index.equals(theirs.index)
    # the study's tables carry 6 significant digits (ledger.write_table_csv): equal to those
    for col in METRICS:
        assert list(mine[col]) == [float(f"{v:.6g}") for v in theirs[col]], col
