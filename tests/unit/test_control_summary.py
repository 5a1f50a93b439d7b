"""Seed statistics of the control summary: means over seeds, gates that must hold in every
seed, the per-seed Table 4 pattern, the job split and the robustness statistics."""

from __future__ import annotations

import copy

import numpy as np
import pandas as pd
import pytest

from ventreserve.control import stage


def _row(policy, seed, t_b, co2=900.0, rmse=0.8, e=0.4, **gates):
    g = {"battery_ok": t_b <= 40.0, "health_ok": co2 < 1000.0, "comfort_ok": rmse <= 1.5}
    g.update(gates)
    return {"policy": policy, "seed": seed, "t_b_max_c": t_b, "co2_peak_ppm": co2, "t_op_rmse_c": rmse,
            "drive_energy_kwh": e, **g, "feasible": all(g.values())}


def test_seed_means_and_every_seed_gates():
    df = pd.DataFrame([_row("a", 1, 39.7), _row("a", 2, 40.1), _row("b", 1, 39.0), _row("b", 2, 39.2)])
    m = stage.seed_means(df, "policy").set_index("policy")
    assert m.loc["a", "t_b_max_c"] == pytest.approx(39.9)
    assert m.loc["a", "t_b_max_c_seed_min"] == 39.7 and m.loc["a", "t_b_max_c_seed_max"] == 40.1
    assert not m.loc["a", "battery_ok"] and m.loc["a", "battery_ok_n_seeds"] == 1  # fails in one seed
    assert m.loc["b", "feasible"] and m.loc["b", "n_seeds"] == 2


def test_per_seed_pattern_flags_a_seed_that_breaks_table4():
    rows = []
    for sd in (1, 2):
        rows += [_row("proposed", sd, 39.7), _row("comfort_cbf_only", sd, 40.2 if sd == 1 else 39.9),
                 _row("battery_cbf_only", sd, 39.7, rmse=2.0), _row("no_cbf", sd, 40.2, rmse=3.0),
                 _row("low_fresh_floor", sd, 39.6, co2=1200.0), _row("no_departure_reserve", sd, 40.6),
                 _row("fixed_max_compressor", sd, 39.3)]
    assert stage.per_seed_pattern(pd.DataFrame(rows)) == {1: True, 2: False}


def test_robustness_summary_counts_runs_and_seed_spread():
    rng = np.random.default_rng(0)
    rows = []
    for case in ("c1", "c2", "c3"):
        for sd in (1, 2):
            rows.append({**_row("proposed", sd, 37.0 + rng.normal(0, 0.2)), "case": case})
    rows[0]["feasible"] = False
    summ = stage.robustness_summary(pd.DataFrame(rows), {"n_bootstrap": 200, "ci_level": 0.95}, 1)
    assert summ["n_cases"] == 3 and summ["n_seeds"] == 2 and summ["n_runs"] == 6
    assert summ["feasible_pct"] == pytest.approx(100 * 5 / 6)
    assert summ["feasible_pct_seed_min"] == pytest.approx(100 * 2 / 3) and summ["feasible_pct_seed_max"] == 100
    assert summ["infeasible_cases"] == ["c1"] and summ["n_cases_feasible_every_seed"] == 2
    assert summ["t_b_peak_ci_low"] <= summ["t_b_peak_mean"] <= summ["t_b_peak_ci_high"]
    assert summ["t_b_peak_mean_seed_min"] <= summ["t_b_peak_mean"] <= summ["t_b_peak_mean_seed_max"]


def test_study_runs_cover_policies_cases_and_seeds_and_split_into_jobs(base_config):
    params = {k: copy.deepcopy(base_config[k]) for k in ("plant", "stress_case", "control", "seeds")}
    n = params["control"]["batch"]["n_seeds"]
    abl = stage.study_runs(params, "ablation")
    c = params["control"]
    assert len(abl) == (len(stage.POLICIES) + len(c["extensions"]) + len(c["prose_ablations"])) * n
    # Table 4 first, the extensions, then the prose-only ablations (appended: earlier run ids stay)
    assert [r["policy"] for r in abl[::n]] == [*stage.POLICIES, *c["extensions"], *c["prose_ablations"]]
    assert {r["seed"] for r in abl} == set(stage.controller_seeds(params))
    rob = stage.study_runs(params, "robustness")
    assert len(rob) == 21 * n and len({r["name"] for r in rob}) == 21
    assert len({r["run_id"] for r in abl + rob}) == len(abl) + len(rob)
    params["control"]["batch"]["runs_per_job"] = 25
    assert stage.n_jobs(params, "robustness") == -(-21 * n // 25)
    with pytest.raises(ValueError, match="unknown control study"):
        stage.study_runs(params, "nope")


def test_summary_stage_writes_every_output_from_study_results(base_config, tmp_path):
    """The summary on fabricated per-run results (no simulation): every file and the ledger
    keys the paper reads exist, the seed CSV has exactly the issue's columns plus the data origin,
    and every table says the weakest origin of its runs (one synthetic study makes all synthetic)."""
    import json
    from types import SimpleNamespace

    from ventreserve import ledger

    params = {k: copy.deepcopy(base_config[k]) for k in ("plant", "stress_case", "control", "seeds")}
    params["control"]["batch"]["n_seeds"] = 2
    params["control"]["wb_sweep"]["n_seeds"] = 2
    rng = np.random.default_rng(3)
    results, parquets = [], []
    for study in stage.STUDIES:
        rows, recs = [], []
        for r in stage.study_runs(params, study):
            row = {**r, **_row(r["policy"], r["seed"], 39.0 + rng.uniform(0, 1.2)), "precondition_energy_kwh": 0.5,
                   "departure_t_b0_c": 28.5, "departure_t_op0_c": 24.0,
                   "data_origin": "synthetic" if study == "wb_sweep" else "model"}
            rows.append(row)
            recs.append(pd.DataFrame({"time_s": [0.0, 5.0], "t_b_c": [28.5, 28.6], "t_op_c": [27.5, 24.5],
                                      "run_id": r["run_id"]}))
        j, p = tmp_path / f"{study}_0.json", tmp_path / f"{study}_0.parquet"
        j.write_text(json.dumps(rows))
        pd.concat(recs).to_parquet(p)
        results.append(str(j))
        if study == "ablation":
            parquets.append(str(p))
    metrics = {"data_origin": "model", "training_time_s": 1.0,
               **{w: {m: {k: 0.1 for k in ("t_a_c", "t_tr_c", "co2_ppm", "t_b_c")} for m in ("prior", "prior_residual")}
                  for w in ("one_step_rmse", "open_loop_rmse")}}
    (tmp_path / "sur.json").write_text(json.dumps(metrics))
    names = ["ablation", "ablation_seeds", "extensions", "extensions_seeds", "prose_ablations", "prose_ablations_seeds",
             "robustness", "robustness_seeds", "compressor", "wb_sweep"]
    out = {n: str(tmp_path / "out" / f"{n}.csv") for n in names}
    out.update(ablation_tex=str(tmp_path / "out" / "a.tex"), robustness_summary=str(tmp_path / "out" / "rs.json"),
               numbers=str(tmp_path / "out" / "control.json"))
    for p in stage.POLICIES:
        out[f"run_{p}"] = str(tmp_path / "out" / "runs" / f"{p}.parquet")
        out[f"result_{p}"] = str(tmp_path / "out" / "runs" / f"{p}.json")
    stage.summary_stage(params, SimpleNamespace(results=results, ablation_runs=parquets,
                                                surrogate_metrics=str(tmp_path / "sur.json")),
                        SimpleNamespace(**out), str(tmp_path / "log.txt"))
    seeds = pd.read_csv(out["ablation_seeds"])
    # issue 10's columns, then the data origin of every row (the runs' and the surrogate's weakest)
    assert list(seeds.columns) == ["policy", "seed", "t_b_max_c", "co2_peak_ppm", "t_op_rmse_c", "drive_energy_kwh",
                                   "battery_ok", "health_ok", "comfort_ok", "feasible", "data_origin"]
    for name in names:
        assert set(pd.read_csv(out[name]).data_origin) <= {"synthetic"}, name
    assert len(seeds) == 7 * 2 and set(seeds.policy) == set(stage.POLICIES)
    # each group of non-Table 4 rows in its own tables, none in another's
    c = params["control"]
    assert set(pd.read_csv(out["extensions_seeds"]).policy) == set(c["extensions"])
    assert set(pd.read_csv(out["prose_ablations_seeds"]).policy) == set(c["prose_ablations"])
    assert list(pd.read_csv(out["prose_ablations"]).policy) == list(c["prose_ablations"])
    assert len(pd.read_csv(out["robustness"])) == 21
    keys = {r["key"] for r in ledger.read_stage_numbers(out["numbers"])}
    for k in ("control.t_op_set_c", "control.limits.battery_gate_c", "control.proposed.t_b_max_c",
              "control.proposed.t_b_max_c.seed_min", "control.robustness.t_b_peak_mean_c",
              "control.robustness.feasible_pct", "control.saving_vs_fixed_max_pct", "control.table4_pattern_n_seeds",
              # a prose-only ablation has a Table 4 row's keys, and every row its departure state
              "control.no_cabin_preconditioning.t_op_rmse_c", "control.no_cabin_preconditioning.feasible",
              "control.no_cabin_preconditioning.t_op_rmse_c.seed_max", "control.proposed.departure_t_op0_c"):
        assert k in keys, k
    assert not any(k.startswith("control.extension.no_cabin_preconditioning") for k in keys)
    # the comfort RMSE from departure (no settling window), from the runs' records: 3 K then 0 K
    values = {r["key"]: r["value"] for r in ledger.read_stage_numbers(out["numbers"])}
    assert values["control.no_cabin_preconditioning.t_op_rmse_from_departure_c"] == pytest.approx(np.sqrt(4.5))
    assert values["control.proposed.t_op_rmse_from_departure_c.seed_max"] == pytest.approx(np.sqrt(4.5))
    assert len(pd.read_parquet(out["run_proposed"])) == 2
    assert ledger.parquet_data_origin(out["run_proposed"]) == "model"  # the run's own origin (an ablation run)


def test_runs_with_equal_overrides_share_one_batch_and_overrides_reach_the_settings(base_config):
    c = base_config["control"]
    runs = [{"run_id": "a"},
            {"run_id": "b", "weights": {"battery_per_k2h": 0.3}},  # per-run price: same batch as "a"
            {"run_id": "c", "cbf": {"gamma_battery": 0.1}, "limits": {"t_op_c": 25.25}},
            {"run_id": "d", "limits": {"t_op_c": 25.25}, "cbf": {"gamma_battery": 0.1}, "weights": {"battery_per_k2h": 1.0}},
            {"run_id": "e", "weights": {"comfort_per_k2h": 0.01}},
            {"run_id": "f", "mpc": {"population": 64, "elites": 6}}]
    groups = stage.group_by_settings(c, runs)
    assert sorted(idx for _, idx in groups) == [[0, 1], [2, 3], [4], [5]]
    by_first = {idx[0]: cc for cc, idx in groups}
    s0 = stage.ControllerSettings.from_config(by_first[0])
    s2 = stage.ControllerSettings.from_config(by_first[2])
    s4 = stage.ControllerSettings.from_config(by_first[4])
    assert (s0.gamma_battery, s0.t_op_limit_c) == (c["cbf"]["gamma_battery"], c["limits"]["t_op_c"])
    assert (s2.gamma_battery, s2.t_op_limit_c, s2.gamma_comfort) == (0.1, 25.25, c["cbf"]["gamma_comfort"])
    assert s4.w_comfort_per_k2h == 0.01 and s0.w_comfort_per_k2h == c["weights"]["comfort_per_k2h"]
    s5 = stage.ControllerSettings.from_config(by_first[5])
    assert (s5.cem.population, s5.cem.elites, s5.cem.iterations) == (64, 6, c["mpc"]["iterations"])
    assert s0.cem.population == c["mpc"]["population"]
    assert c["cbf"]["gamma_battery"] != 0.1  # the config itself is untouched
    with pytest.raises(ValueError, match="gama_battery"):
        stage.group_by_settings(c, [{"run_id": "x", "cbf": {"gama_battery": 0.1}}])
