"""The pattern map (issue 10: can Table 4's per-seed pattern hold at a calibration the proposed
row accepts?): grid runs, how batches are dealt to processes, and the per-point summary."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from ventreserve import ledger

from ventreserve.config_io import load_config
from ventreserve.control import calibrate
from ventreserve.control import pattern_map as pm
from ventreserve.control.stage import TABLE4_PATTERN
from ventreserve.control.studies import POLICIES, controller_seeds
from ventreserve.paper import style

# gate values of a run that passes / fails as Table 4 says, per policy
PEAK = {True: 39.75, False: 40.2}
CO2 = {True: 900.0, False: 1200.0}
RMSE = {True: 0.8, False: 2.0}


def _runs(point, seeds, broken=None, proposed=(39.75, 0.80, 0.41), origin="synthetic"):
    """Runs of one grid point whose gates are the paper's, except ``broken[seed] = policy``, whose
    gates are all flipped in that seed; the proposed runs have ``proposed`` (peak, RMSE, energy)
    plus a small per-seed spread."""
    rows = []
    for sd in seeds:
        for p in POLICIES:
            b, h, c = TABLE4_PATTERN[p]
            if (broken or {}).get(sd) == p:
                b, h, c = not b, not h, not c
            peak, rmse, energy = PEAK[b], RMSE[c], 0.40
            if p == "proposed":
                peak, rmse, energy = (proposed[0] + 0.001 * sd, proposed[1] + 0.01 * sd, proposed[2] + 0.001 * sd)
            rows.append({**dict(zip(pm.GRID, point)), "policy": p, "seed": sd, "t_b_max_c": peak,
                         "co2_peak_ppm": CO2[h], "t_op_rmse_c": rmse, "drive_energy_kwh": energy,
                         "battery_ok": b, "health_ok": h, "comfort_ok": c, "feasible": b and h and c,
                         "data_origin": origin})
    return pd.DataFrame(rows)


def test_grid_runs_are_table4_at_every_point_with_the_point_as_overrides(repo_root):
    cfg = load_config(repo_root / "config" / "config.yaml")
    params = {k: cfg[k] for k in ("plant", "stress_case", "control", "seeds")}
    runs = pm.grid_runs(params, [0.01, 0.04], [0.06], [25.25, 26.0])
    seeds = controller_seeds(params)
    assert len(runs) == 4 * len(POLICIES) * len(seeds) and len({r["run_id"] for r in runs}) == len(runs)
    cbf = params["control"]["cbf"]
    for r in runs:
        assert r["weights"] == {"comfort_per_k2h": r["w_t"], "battery_per_k2h": r["w_b"]}
        assert r["limits"] == {"t_op_c": r["t_op_lim_c"]}
        assert r["cbf"] == {"gamma_battery": cbf["gamma_battery"], "gamma_comfort": cbf["gamma_comfort"]}
    swept = pm.grid_runs(params, [0.01], [0.06], [25.25], gamma_o=[0.05, 0.1])
    assert sorted({r["cbf"]["gamma_comfort"] for r in swept}) == [0.05, 0.1] == sorted({r["gamma_o"] for r in swept})
    assert len(pm.deal_batches(swept, 4)) == 2  # one batch per comfort decay rate
    at = [r for r in runs if (r["w_t"], r["t_op_lim_c"]) == (0.01, 25.25)]
    assert sorted({(r["policy"], r["seed"]) for r in at}) == sorted((p, s) for p in POLICIES for s in seeds)
    assert "proposed_planning_barriers" not in {r["policy"] for r in runs}  # extensions are not Table 4


def test_batches_are_dealt_whole_and_every_run_once():
    runs = [{"run_id": f"r{i}", "w_t": wt, "t_op_lim_c": lim, "w_b": wb}
            for i, (wt, lim, wb) in enumerate((wt, lim, wb) for wt in (0.01, 0.04) for lim in (25, 26, 27)
                                              for wb in (0.03, 0.06))]
    for processes in (1, 2, 4, 10):
        shares = pm.deal_batches(runs, processes)
        assert len(shares) == min(processes, 6)
        assert sorted(r["run_id"] for s in shares for r in s) == sorted(r["run_id"] for r in runs)
        owner = {}
        for k, share in enumerate(shares):
            for r in share:
                assert owner.setdefault((r["w_t"], r["t_op_lim_c"]), k) == k  # a batch in one share
    assert max(len(s) for s in pm.deal_batches(runs, 2)) == 6  # three batches of two runs each


def test_summary_counts_the_pattern_per_seed_and_per_row():
    seeds = [11, 12, 13, 14]
    good = _runs((0.01, 0.06, 25.25), seeds, broken={13: "comfort_cbf_only"})
    bad = _runs((0.04, 0.06, 26.0), seeds, broken={s: "battery_cbf_only" for s in seeds}, proposed=(39.2, 1.5, 0.3))
    table = pm.summarise(pd.concat([bad, good]), n_resamples=200).set_index(["w_t", "w_b", "t_op_lim_c"])
    g, b = table.loc[(0.01, 0.06, 25.25)], table.loc[(0.04, 0.06, 26.0)]
    assert g.pattern_n_seeds == 3 and g.comfort_cbf_only_as_paper_n_seeds == 3 and g.proposed_as_paper_n_seeds == 4
    assert b.pattern_n_seeds == 0 and b.battery_cbf_only_as_paper_n_seeds == 0 and b.no_cbf_as_paper_n_seeds == 4
    assert g.n_seeds == 4 and set(table.data_origin) == {"synthetic"}
    means = good[good.policy == "proposed"][["t_b_max_c", "t_op_rmse_c", "drive_energy_kwh"]].mean()
    assert g.score == pytest.approx(calibrate.score(means))
    assert g.score_ci_low <= g.score <= g.score_ci_high
    # the better-scoring point comes first and is the best; the far worse one does not tie it
    assert list(table.index)[0] == (0.01, 0.06, 25.25) and bool(g.ties_best) and not bool(b.ties_best)
    assert g.comfort_cbf_only_t_b_max_c == pytest.approx((3 * PEAK[False] + PEAK[True]) / 4)


def test_points_within_seed_noise_of_the_best_tie_it():
    seeds = list(range(10))
    a = _runs((0.04, 0.06, 26.0), seeds, proposed=(39.75, 0.80, 0.41))
    b = _runs((0.01, 0.06, 25.25), seeds, proposed=(39.752, 0.80, 0.41))  # 2 mK apart: noise here
    for sd in seeds:  # a per-seed spread wider than the difference of the means
        for t in (a, b):
            t.loc[(t.policy == "proposed") & (t.seed == sd), "t_b_max_c"] += 0.05 * (-1) ** sd
    table = pm.summarise(pd.concat([a, b]), n_resamples=500)
    assert table.ties_best.all()


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.drop(columns="comfort_ok"), "lacks column"),
    (lambda t: t[t.policy != "no_cbf"], "no runs of"),
    (lambda t: pd.concat([t, t.iloc[:1]]), "more than one run"),
    (lambda t: t[~((t.policy == "no_cbf") & (t.seed == 2))], "not run with the same seeds"),
])
def test_tables_that_cannot_be_read_seed_by_seed_are_refused(edit, message):
    with pytest.raises(ValueError, match=message):
        pm.summarise(edit(_runs((0.01, 0.06, 25.25), [1, 2])), n_resamples=50)


def test_figure_is_readable_and_marked_synthetic():
    seeds = [1, 2, 3]
    table = pm.summarise(pd.concat([_runs((0.01, 0.06, 25.25), seeds, broken={2: "comfort_cbf_only"}),
                                    _runs((0.04, 0.06, 26.0), seeds, proposed=(39.6, 0.7, 0.45))]), n_resamples=50)
    fig = pm.draw(table, {"w_t": 0.04, "w_b": 0.06, "t_op_lim_c": 26.0}, 9)
    assert style.layout_problems(fig, placed_width_pt=style.TEXT_WIDTH_PT) == []
    assert any("SYNTHETIC" in t["text"] for t in style.drawn_texts(fig))


def test_command_line_refuses_bad_arguments(tmp_path, capsys):
    grid = ["--w-t", "0.01", "--w-b", "0.06", "--t-op-lim", "26"]
    for argv, message in ((["--w-t", "0.01", "--w-b", "0.06", "--out", "x.csv"], "needs --t-op-lim"),
                          (["--w-t", "-1", "--w-b", "0.06", "--t-op-lim", "26", "--out", "x.csv"], "not negative"),
                          ([*grid, "--out", "x.csv", "--processes", "0"], "at least 1"),
                          ([*grid, "--out", "x.csv", "--figure", "f.png"], "name the PDF"),
                          ([*grid, "--from-runs", str(tmp_path / "r.csv"), "--out", "x.csv"], "leave out"),
                          (["--from-runs", str(tmp_path / "missing.csv"), "--out", "x.csv"], "no file"),
                          ([*grid, "--gamma-o", "1.5", "--out", "x.csv"], "lie in (0, 1)"),
                          (["--from-runs", str(tmp_path / "r.csv"), "--first-seed", "5", "--out", "x.csv"],
                           "leave out"),
                          ([*grid, "--n-seeds", "1", "--out", "x.csv"], "at least 2")):
        with pytest.raises(SystemExit) as err:
            pm.main(argv)
        assert err.value.code == 2 and message in capsys.readouterr().err


def test_a_run_table_is_summarised_again_with_its_hash_in_the_provenance(tmp_path, repo_root):
    runs_csv = tmp_path / "map_runs.csv"
    pd.concat([_runs((0.01, 0.06, 25.25), [1, 2, 3], broken={2: "comfort_cbf_only"}),
               _runs((0.04, 0.06, 26.0), [1, 2, 3])]).to_csv(runs_csv, index=False)
    out, fig = tmp_path / "map.csv", tmp_path / "map.pdf"
    config = str(repo_root / "config" / "config.yaml")
    assert pm.main(["--config", config, "--from-runs", str(runs_csv), "--out", str(out), "--figure", str(fig)]) == 0
    table = pd.read_csv(out).set_index(["w_t", "w_b", "t_op_lim_c"])
    assert table.loc[(0.01, 0.06, 25.25)].pattern_n_seeds == 2 and table.loc[(0.04, 0.06, 26.0)].pattern_n_seeds == 3
    assert fig.is_file() and fig.with_suffix(".png").is_file()
    prov = json.loads((tmp_path / "map.csv.provenance.json").read_text())
    assert prov["inputs"][str(runs_csv)] == ledger.sha256_file(runs_csv) and prov["data_origin"] == "synthetic"
    pd.read_csv(runs_csv).drop(columns="seed").to_csv(runs_csv, index=False)
    assert pm.main(["--config", config, "--from-runs", str(runs_csv), "--out", str(out)]) == 1


def test_decay_rates_are_axes_of_a_table_that_has_them():
    seeds = [1, 2]
    a = _runs((0.01, 0.06, 25.25), seeds).assign(gamma_b=0.5, gamma_o=0.2)
    b = _runs((0.01, 0.06, 25.25), seeds, broken={1: "comfort_cbf_only"}).assign(gamma_b=0.5, gamma_o=0.05)
    table = pm.summarise(pd.concat([a, b]), n_resamples=50).set_index(["gamma_o"])
    assert len(table) == 2 and table.loc[0.2].pattern_n_seeds == 2 and table.loc[0.05].pattern_n_seeds == 1
    with pytest.raises(ValueError, match="more than one run"):  # without the axis the two points collide
        pm.summarise(pd.concat([a, b]).drop(columns=["gamma_b", "gamma_o"]), n_resamples=50)


def test_run_tables_of_other_seeds_pool_and_the_rate_has_an_interval(tmp_path, repo_root):
    first, more = tmp_path / "a_runs.csv", tmp_path / "b_runs.csv"
    _runs((0.01, 0.06, 25.25), [1, 2], broken={2: "comfort_cbf_only"}).to_csv(first, index=False)
    _runs((0.01, 0.06, 25.25), [3, 4, 5]).to_csv(more, index=False)
    out = tmp_path / "pooled.csv"
    config = str(repo_root / "config" / "config.yaml")
    assert pm.main(["--config", config, "--from-runs", str(first), str(more), "--out", str(out)]) == 0
    row = pd.read_csv(out).iloc[0]
    assert row.n_seeds == 5 and row.pattern_n_seeds == 4
    assert row.pattern_rate_ci_low < 0.8 < row.pattern_rate_ci_high <= 1.0
    prov = json.loads((tmp_path / "pooled.csv.provenance.json").read_text())
    assert {str(first), str(more)} <= set(prov["inputs"])
    assert pm.main(["--config", config, "--from-runs", str(first), str(first), "--out", str(out)]) == 1  # seeds twice
