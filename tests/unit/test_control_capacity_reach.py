"""Compressor capacity below the paper's +-20 % (capacity_reach): the runs are the compressor
map's at other scales, the summary classes each scale as the map does, the figure is readable."""

from __future__ import annotations

import pandas as pd
import pytest

from ventreserve.config_io import load_config
from ventreserve.control import capacity_reach as cr
from ventreserve.control.stage import CLASSES
from ventreserve.control.studies import controller_seeds, study_runs
from ventreserve.paper import style


def _params(repo_root):
    cfg = load_config(repo_root / "config" / "config.yaml")
    return {k: cfg[k] for k in ("plant", "stress_case", "control", "seeds")}


def test_runs_are_the_compressor_maps_at_the_scales_given(repo_root):
    params = _params(repo_root)
    runs = cr.reach_runs(params, [0.6, 0.725, 0.8])
    seeds = controller_seeds(params)
    assert len(runs) == 3 * 2 * len(seeds) and len({r["run_id"] for r in runs}) == len(runs)
    assert [r["name"] for r in runs[:: len(seeds) * 2]] == ["cap060", "cap072", "cap080"]
    for r in runs:
        assert r["plant_scales"] == {"maps.cop": r["capacity_scale"]}
    # at a scale the workflow's map has, the runs are the map's runs (the config is not changed)
    mine = [{k: v for k, v in r.items() if k != "run_id"} for r in runs if r["name"] == "cap080"]
    theirs = [{k: v for k, v in r.items() if k != "run_id"} for r in study_runs(params, "compressor")
              if r["name"] == "cap080"]
    assert mine == theirs and len(mine) == 2 * len(seeds)
    assert params["control"]["compressor_map"]["cases"]["cap120"] == 1.2  # untouched
    with pytest.raises(ValueError, match="name a case twice"):
        cr.reach_runs(params, [0.8, 0.801])


def _runs(spec, seeds=(1, 2, 3)):
    """spec: {scale: (baseline feasible seeds, proposed feasible seeds)}."""
    rows = []
    for scale, (n_base, n_prop) in spec.items():
        for role, n_ok in (("baseline", n_base), ("proposed", n_prop)):
            for i, sd in enumerate(seeds):
                ok = i < n_ok
                rows.append({"name": cr.case_name(scale), "role": role, "policy": role, "seed": sd,
                             "capacity_scale": scale, "t_b_max_c": 39.75 if ok else 40.3, "co2_peak_ppm": 900.0,
                             "t_op_rmse_c": 0.8 + 0.1 * i if ok else 1.8, "drive_energy_kwh": 0.4,
                             "battery_ok": ok, "health_ok": True, "comfort_ok": ok, "feasible": ok,
                             "data_origin": "synthetic"})
    return pd.DataFrame(rows)


def test_summary_classes_each_scale_as_the_map_does():
    table = cr.summarise(_runs({0.6: (0, 0), 0.7: (0, 2), 0.8: (0, 3), 1.2: (3, 3)}))
    assert list(table.capacity_scale) == [0.6, 0.7, 0.8, 1.2]
    # a class holds in every seed: one failing seed of the proposed controller is not "restored"
    assert list(table["class"]) == [CLASSES[2], CLASSES[2], CLASSES[1], CLASSES[0]]
    assert list(table.proposed_feasible_n_seeds) == [0, 2, 3, 3]
    assert list(table.baseline_feasible_n_seeds) == [0, 0, 0, 3]
    assert table.proposed_t_op_rmse_c_seed_min.iloc[2] == pytest.approx(0.8)
    assert table.proposed_t_op_rmse_c_seed_max.iloc[2] == pytest.approx(1.0)
    assert set(table.data_origin) == {"synthetic"}


def test_figure_is_readable_and_marked_synthetic():
    table = cr.summarise(_runs({0.6: (0, 0), 0.7: (0, 2), 0.8: (0, 3), 1.2: (3, 3)}))
    # seed ranges of equal values whose mean rounds an ulp past them draw as zero-length bars
    table.loc[0, "proposed_t_b_max_c"] = table.loc[0, "proposed_t_b_max_c_seed_max"] + 1e-14
    fig = cr.draw(table, 40.0, 1.5)
    assert style.layout_problems(fig, placed_width_pt=style.TEXT_WIDTH_PT) == []
    texts = [t["text"] for t in style.drawn_texts(fig)]
    assert any("SYNTHETIC" in t for t in texts) and any("20 %" in t for t in texts)


def test_command_line_refuses_bad_arguments(capsys):
    for argv, message in ((["--scales", "0", "--out", "x.csv"], "positive"),
                          (["--scales", "0.8", "--out", "x.csv", "--processes", "0"], "at least 1"),
                          (["--scales", "0.8", "--out", "x.csv", "--figure", "f.png"], "name the PDF"),
                          (["--scales", "0.8", "0.8", "--out", "x.csv"], "name a case twice"),
                          (["--out", "x.csv"], "--scales")):
        with pytest.raises(SystemExit) as err:
            cr.main(argv)
        assert err.value.code == 2 and message in capsys.readouterr().err
