"""The surrogate-seed command end to end on a short drive and a tiny surrogate: each surrogate
it trains, in two spawned worker processes, is the workflow's training with that seed (the same
weights, bit for bit), and its runs are the workflow's own runs with that model (to the 6
significant digits its tables carry)."""

from __future__ import annotations

import json
import types

import pandas as pd
import pytest
import torch
import yaml

from control_helpers import TINY_SURROGATE as TINY
from ventreserve.control import surrogate_seeds as ss
from ventreserve.control.calibrate import command_line_params
from ventreserve.control.stage import execute_runs, train_stage

METRICS = ["t_b_max_c", "co2_peak_ppm", "t_op_rmse_c", "drive_energy_kwh", "feasible"]


@pytest.mark.slow
def test_each_surrogate_and_its_runs_are_the_workflows(tmp_path, repo_root):
    cfg = yaml.safe_load((repo_root / "config" / "config.yaml").read_text())
    cfg["plant"]["battery"]["cell_params_file"] = str(repo_root / "config" / "cell_p42a_published.json")
    c = cfg["control"]
    c["surrogate"] = {**c["surrogate"], **TINY}
    c["mpc"].update(population=16, elites=4, iterations=2, horizon_intervals=3)
    c["batch"]["n_seeds"] = 2
    c["drive"] = {**c["drive"], "drive_duration_s": 300.0, "event_start_s": 60.0, "event_duration_s": 120.0}
    c["robustness"]["cases"] = dict(list(c["robustness"]["cases"].items())[:2])
    c["wb_sweep"].update(battery_per_k2h=[0.0, 0.3], n_seeds=2)
    config_path = tmp_path / "config.yaml"
    config_path.write_text(yaml.safe_dump(cfg, sort_keys=False))

    out = tmp_path / "ss.csv"
    argv = ["--config", str(config_path), "--seeds", "5", "6", "--studies", "ablation", "robustness", "wb_sweep",
            "--processes", "2", "--models", str(tmp_path / "models"), "--out", str(out),
            "--figure", str(tmp_path / "ss.pdf")]
    assert ss.main(argv) == 0
    summary = pd.read_csv(out)
    runs = pd.read_csv(tmp_path / "ss_runs.csv")
    table4 = pd.read_csv(tmp_path / "ss_table4.csv")
    assert list(summary.surrogate_seed) == [5, 6] and (tmp_path / "ss.png").is_file()
    wb = pd.read_csv(tmp_path / "ss_wb_sweep.csv")
    assert len(table4) == 2 * 7 and len(runs) == 2 * (7 + 2 + 2 * 2) * 2 and len(wb) == 2 * 2 * 2
    assert set(summary.data_origin) == {"published"}  # the paper's cell, not a sample's fit
    assert list(summary.robustness_n_cases) == [2, 2]
    provenance = json.loads((tmp_path / "ss.csv.provenance.json").read_text())
    assert provenance["command"][:3] == ["python", "-m", "ventreserve.control.surrogate_seeds"]
    assert len(provenance["inputs"]) == 3 + 1  # config, the two models, the cell file

    params = command_line_params(str(config_path))
    torch.set_num_threads(1)
    for seed in (5, 6):
        # the workflow's own training with this seed, here, in this process
        p = {**params, "seeds": {**params["seeds"], "surrogate": seed}}
        model = tmp_path / f"workflow_{seed}.pt"
        train_stage(p, None, types.SimpleNamespace(model=str(model), metrics=str(tmp_path / f"w{seed}.json")),
                    str(tmp_path / f"w{seed}.log"))
        mine = torch.load(ss.model_paths(tmp_path / "models", seed)[0], weights_only=True)["state_dict"]
        theirs = torch.load(model, weights_only=True)["state_dict"]
        assert mine.keys() == theirs.keys() and all(torch.equal(mine[k], theirs[k]) for k in mine)

        direct = []
        for study in ("ablation", "robustness", "wb_sweep"):
            direct += [res for _, res in execute_runs(params, str(model), ss.study_run_list(params, [study]))]
        direct = pd.DataFrame(direct).set_index(["study", "name", "seed"]).sort_index()[METRICS]
        got = runs[runs.surrogate_seed == seed].set_index(["study", "name", "seed"]).sort_index()[METRICS]
        assert got.index.equals(direct.index)
        for col in METRICS:
            assert list(got[col]) == [float(f"{v:.6g}") for v in direct[col]], (seed, col)
    # two surrogates trained with two seeds differ, else the study would measure nothing
    a, b = (torch.load(ss.model_paths(tmp_path / "models", s)[0], weights_only=True)["state_dict"] for s in (5, 6))
    assert any(not torch.equal(a[k], b[k]) for k in a)
