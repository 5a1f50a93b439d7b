"""The surrogate-seed study (surrogate_seeds): its runs are the workflow's Table 4 and robustness
runs, a row's gates are compared with the paper's row in each controller seed, the summary
counts whole-table matches per controller seed, and the figure is readable."""

from __future__ import annotations

import pandas as pd
import pytest
import yaml

from ventreserve.config_io import load_config
from ventreserve.control import surrogate_seeds as ss
from ventreserve.control.stage import TABLE4_PATTERN
from ventreserve.control.studies import POLICIES, controller_seeds, study_runs
from ventreserve.paper import style


def _params(repo_root):
    cfg = load_config(repo_root / "config" / "config.yaml")
    return {k: cfg[k] for k in ("plant", "stress_case", "control", "seeds")}


def test_runs_are_the_workflows_table4_and_robustness_runs(repo_root):
    params = _params(repo_root)
    runs = ss.study_run_list(params, ["ablation", "robustness"])
    n_seeds = len(controller_seeds(params))
    table4 = [r for r in runs if r["study"] == "ablation"]
    # Table 4's seven rows only: the planning-barrier extension is not a row of the paper's table
    assert {r["policy"] for r in table4} == set(POLICIES) and len(table4) == len(POLICIES) * n_seeds
    assert params["control"]["extensions"], "the config has an extension the study must leave out"
    assert [r for r in runs if r["study"] == "robustness"] == study_runs(params, "robustness")
    assert ss.model_paths("m", 8) == (ss.Path("m/surrogate_seed8.pt"), ss.Path("m/surrogate_seed8.json"))


def _runs(flips, seeds=(1, 2, 3), surrogate_seeds=(7, 8)):
    """Runs whose gates are the paper's Table 4 pattern, except ``flips``: {(surrogate seed,
    policy, controller seed): gate flipped}."""
    rows = []
    for s in surrogate_seeds:
        for p in POLICIES:
            for sd in seeds:
                b, h, c = TABLE4_PATTERN[p]
                gate = flips.get((s, p, sd))
                b, h, c = (not b if gate == "battery" else b, h, not c if gate == "comfort" else c)
                rows.append({"surrogate_seed": s, "study": "ablation", "name": p, "policy": p, "seed": sd,
                             "t_b_max_c": 39.75 if b else 40.1, "co2_peak_ppm": 900.0 if h else 1100.0,
                             "t_op_rmse_c": 0.8 + 0.01 * sd if c else 1.9, "drive_energy_kwh":
                             0.6 if p == "fixed_max_compressor" else 0.45, "battery_ok": b, "health_ok": h,
                             "comfort_ok": c, "feasible": b and h and c, "data_origin": "synthetic"})
    return pd.DataFrame(rows)


METRICS = {7: {"open_loop_rmse": {"prior_residual": {"t_b_c": 0.002, "t_a_c": 0.001}}},
           8: {"open_loop_rmse": {"prior_residual": {"t_b_c": 0.003, "t_a_c": 0.002}}}}


def test_a_row_matches_the_paper_per_seed_and_the_table_only_when_every_row_does():
    runs = _runs({(7, "battery_cbf_only", 2): "comfort", (8, "comfort_cbf_only", 1): "battery",
                  (8, "comfort_cbf_only", 3): "battery", (8, "no_cbf", 3): "comfort"})
    t4 = ss.table4_rows(runs)
    assert list(t4.policy[:7]) == list(POLICIES) and list(t4.surrogate_seed.unique()) == [7, 8]
    match = t4.set_index(["surrogate_seed", "policy"]).paper_gates_n_seeds
    assert match[(7, "battery_cbf_only")] == 2 and match[(8, "comfort_cbf_only")] == 1
    assert match[(8, "no_cbf")] == 2 and match[(7, "proposed")] == 3
    summary = ss.surrogate_rows(runs, t4, METRICS, None, 0).set_index("surrogate_seed")
    # surrogate 7: seed 2 breaks one row; surrogate 8: seed 1 and seed 3 each break a row
    assert summary.table4_pattern_n_seeds.to_dict() == {7: 2, 8: 1}
    assert summary.loc[8, "comfort_cbf_only_paper_gates_n_seeds"] == 1
    assert summary.loc[7, "energy_saving_pct"] == pytest.approx(25.0)
    assert summary.loc[7, "proposed_t_op_rmse_c_seed_max"] == pytest.approx(0.83)
    assert summary.loc[8, "open_loop_rmse_t_b_c"] == 0.003 and set(summary.data_origin) == {"synthetic"}
    assert not any(c.startswith("robustness_") for c in summary.columns)  # none run, none reported


def test_robustness_statistics_are_the_workflows_per_surrogate(repo_root):
    r = _params(repo_root)["control"]["robustness"]
    rob = pd.DataFrame([{"surrogate_seed": s, "study": "robustness", "name": f"case{k}", "policy": "proposed",
                         "seed": sd, "t_b_max_c": 37.0 + 0.1 * k + (s == 8), "co2_peak_ppm": 900.0,
                         "t_op_rmse_c": 0.7, "drive_energy_kwh": 0.4, "battery_ok": True, "health_ok": True,
                         "comfort_ok": not (s == 8 and k == 0), "feasible": not (s == 8 and k == 0),
                         "data_origin": "synthetic"} for s in (7, 8) for k in range(3) for sd in (1, 2)])
    summary = ss.surrogate_rows(rob, pd.DataFrame(), METRICS, r, 23).set_index("surrogate_seed")
    assert summary.robustness_t_b_peak_mean.to_dict() == pytest.approx({7: 37.1, 8: 38.1})
    assert summary.robustness_n_cases_feasible_every_seed.to_dict() == {7: 3, 8: 2}
    assert summary.robustness_feasible_pct[8] == pytest.approx(100 * 4 / 6)
    assert "table4_pattern_n_seeds" not in summary.columns


def test_figure_is_readable_and_marked_synthetic():
    runs = _runs({(8, "comfort_cbf_only", 1): "battery"})
    fig = ss.draw(ss.table4_rows(runs), 40.0, 1.5, pipeline_seed=7)
    assert style.layout_problems(fig, placed_width_pt=style.TEXT_WIDTH_PT) == []
    texts = [t["text"] for t in style.drawn_texts(fig)]
    assert any("SYNTHETIC" in t for t in texts) and "7*" in texts
    assert "comfort_cbf_only" in texts and any(t.startswith("hollow: gates not") for t in texts)
    # the gates are named in the legend, where no seed bar crosses their label
    assert "gates: (a) battery 40 °C, (b) comfort 1.5 °C" in texts
    assert [line.get_ydata()[0] for ax in fig.axes for line in ax.get_lines() if line.get_linestyle() == "--"] == \
        [40.0, 1.5]


def test_figure_is_redrawn_from_the_studys_table4_without_a_run(tmp_path, capsys):
    table = tmp_path / "s_table4.csv"
    ss.table4_rows(_runs({})).to_csv(table, index=False)
    pdf = tmp_path / "s.pdf"
    assert ss.main(["--redraw-from", str(table), "--figure", str(pdf)]) == 0
    assert pdf.stat().st_size > 0 and pdf.with_suffix(".png").stat().st_size > 0
    other = tmp_path / "other.csv"
    pd.DataFrame({"policy": ["proposed"]}).to_csv(other, index=False)
    for argv, message in ((["--redraw-from", str(table)], "takes --figure"),
                          (["--redraw-from", str(table), "--figure", str(pdf), "--seeds", "7"], "takes --figure"),
                          (["--redraw-from", str(tmp_path / "none.csv"), "--figure", str(pdf)], "no such file"),
                          (["--redraw-from", str(other), "--figure", str(pdf)], "not a surrogate-seed Table 4"),
                          (["--redraw-from", str(table), "--figure", str(tmp_path / "s.png")], "name the PDF")):
        with pytest.raises(SystemExit) as err:
            ss.main(argv)
        assert err.value.code == 2 and message in capsys.readouterr().err


def test_command_line_refuses_bad_arguments(capsys, tmp_path, repo_root):
    config = load_config(repo_root / "config" / "config.yaml")
    config["plant"]["battery"]["cell_params_file"] = str(tmp_path / "missing_fit.json")
    missing = tmp_path / "config.yaml"
    missing.write_text(yaml.safe_dump(config))
    base = ["--models", str(tmp_path / "m"), "--out", str(tmp_path / "x.csv")]
    for argv, message in ((["--seeds", "7", "7", *base], "given twice"),
                          (["--seeds", "7", "--processes", "0", *base], "at least 1"),
                          (["--seeds", "7", "--figure", "f.png", *base], "name the PDF"),
                          (["--seeds", "7", "--studies", "robustness", "--figure", "f.pdf", *base], "include ablation"),
                          (["--seeds", "7", "--config", str(missing), *base], "build it first"),
                          (base, "--seeds")):
        with pytest.raises(SystemExit) as err:
            ss.main(argv)
        assert err.value.code == 2 and message in capsys.readouterr().err
    assert not (tmp_path / "m").exists()  # nothing written before the arguments are good


def test_wb_sweep_rows_are_seed_means_per_surrogate_policy_and_price():
    rows = [{"surrogate_seed": s, "study": "wb_sweep", "name": f"{p}@{wb:g}", "policy": p, "seed": sd,
             "battery_per_k2h": wb, "t_b_max_c": 40.1 - wb + 0.01 * sd + (0.05 if s == 8 else 0.0),
             "co2_peak_ppm": 900.0, "t_op_rmse_c": 0.7, "drive_energy_kwh": 0.4 + wb, "battery_ok": wb > 0.2,
             "health_ok": True, "comfort_ok": True, "feasible": wb > 0.2, "data_origin": "synthetic"}
            for s in (7, 8) for p in ("proposed", "comfort_cbf_only") for wb in (0.3, 0.0) for sd in (1, 2, 3)]
    # an ablation run of the same surrogate is not part of the sweep's rows
    rows.append({**rows[0], "study": "ablation", "name": "proposed", "battery_per_k2h": None, "t_b_max_c": 99.0})
    table = ss.wb_sweep_rows(pd.DataFrame(rows))
    assert len(table) == 2 * 2 * 2 and "name" not in table.columns
    assert list(table.battery_per_k2h[:2]) == [0.0, 0.3]  # sorted by price within a policy
    row = table[(table.surrogate_seed == 8) & (table.policy == "comfort_cbf_only") & (table.battery_per_k2h == 0.0)]
    assert row.t_b_max_c.item() == pytest.approx(40.17) and row.battery_ok_n_seeds.item() == 0
    assert row.t_b_max_c_seed_max.item() == pytest.approx(40.18) and row.n_seeds.item() == 3
    assert table[table.battery_per_k2h == 0.3].battery_ok.all() and set(table.data_origin) == {"synthetic"}
