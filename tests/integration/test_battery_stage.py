"""Battery stage end to end on the embedded samples: manifest -> fit / fade -> JSON, ledger, figures."""

from __future__ import annotations

import json
import types

import pandas as pd
import pytest

from battery_helpers import load_battery_config, ns
from ventreserve import ledger
from ventreserve.battery import gotion_fade, p42a_fit, raw
from ventreserve.data import gotion, p42a
from ventreserve.paper import fig_gotion, fig_nmcfit
from ventreserve.plant.parameters import read_cell_params

BATTERY, SEED = load_battery_config()
PARAMS = {"battery": BATTERY}


@pytest.fixture(scope="module")
def p42a_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("p42a_stage")
    paths = p42a.write_sample(root / "data" / "raw" / "p42a", SEED)
    manifest = root / "data" / "raw" / "p42a" / "manifest.json"
    raw.write_manifest(manifest, "p42a", paths, "synthetic", note="embedded sample (test)")
    out = ns(fit=root / "results/battery/p42a_fit.json", trace=root / "results/battery/p42a_fit_trace.parquet",
             numbers=root / "results/numbers/p42a.json")
    p42a_fit.run_stage(PARAMS, ns(manifest=manifest), out, root / "logs/p42a_fit.log")
    return root, out, paths


@pytest.mark.slow
def test_p42a_fit_json_feeds_the_plant(p42a_run, base_config):
    root, out, paths = p42a_run
    cell = read_cell_params(out.fit)
    assert cell["data_origin"] == "synthetic"
    for key in ("c_j_per_k", "ha_w_per_k", "r0_ohm"):
        assert cell[key] == pytest.approx(p42a.SAMPLE_TRUTH[key], rel=0.03)
    doc = json.loads(open(out.fit).read())
    assert doc["rmse_c"] == pytest.approx(0.2, abs=0.02)
    assert doc["c_j_per_k_ci95"][0] < doc["c_j_per_k"] < doc["c_j_per_k_ci95"][1]
    used = doc["files_used"]
    assert len(used) == 1 and used[0]["sha256"] == ledger.sha256_file(paths[0])
    assert doc["files_rejected"][0]["path"].endswith("CDT_25C_Cell01_Channel_1.csv")

    from ventreserve.plant import plant_params_from_config

    plant = plant_params_from_config(base_config["plant"], cell=cell)
    bat = base_config["plant"]["battery"]
    n_cells = bat["n_series"] * bat["n_parallel"]
    assert plant.pack.heat_capacity_j_per_k == pytest.approx(cell["c_j_per_k"] * n_cells * bat["thermal_mass_factor"])


@pytest.mark.slow
def test_p42a_ledger_records_trace_to_raw_hashes(p42a_run):
    root, out, paths = p42a_run
    records = {r["key"]: r for r in ledger.read_stage_numbers(out.numbers)}
    for key, unit in (("p42a.c_j_per_k", "J/K"), ("p42a.ha_w_per_k", "W/K"), ("p42a.r0_mohm", "mOhm"),
                      ("p42a.rmse_c", "K")):
        assert records[key]["unit"] == unit
        assert records[key]["data_origin"] == "synthetic"
        assert ledger.sha256_file(paths[0]) in records[key]["inputs"].values()
    assert records["p42a.r0_mohm"]["value"] == pytest.approx(21.1, rel=0.03)
    assert ledger.parquet_data_origin(out.trace) == "synthetic"  # the fit trace says so itself


@pytest.mark.slow
def test_nmcfit_figure(p42a_run):
    root, out, _ = p42a_run
    fig_out = ns(pdf=root / "results/figures/nmcfit.pdf", png=root / "results/figures/nmcfit.png")
    fig_nmcfit.run_stage({}, ns(fit=out.fit, trace=out.trace), fig_out, root / "logs/nmcfit.log")
    assert (root / "results/figures/nmcfit.pdf").stat().st_size > 10_000
    assert (root / "results/figures/nmcfit.png").stat().st_size > 10_000


@pytest.fixture(scope="module")
def gotion_run(tmp_path_factory):
    tmp_path = tmp_path_factory.mktemp("gotion_stage")
    paths = gotion.write_sample(tmp_path / "data/raw/gotion", SEED)
    manifest = tmp_path / "data/raw/gotion/manifest.json"
    raw.write_manifest(manifest, "gotion", paths, "synthetic")
    out = ns(fade=tmp_path / "gotion_fade.json", table=tmp_path / "gotion_capacity.csv",
             numbers=tmp_path / "gotion_numbers.json")
    gotion_fade.run_stage(PARAMS, ns(manifest=manifest), out, tmp_path / "gotion.log")
    return tmp_path, out, paths


@pytest.mark.slow
def test_gotion_stage_on_the_full_sample(gotion_run):
    tmp_path, out, paths = gotion_run
    fade = json.loads(open(out.fade).read())
    assert fade["n_cells"] == 3 and fade["cycles"] == 1420 and fade["data_origin"] == "synthetic"
    assert set(pd.read_csv(out.table).data_origin) == {"synthetic"}  # the capacity table says so itself
    truth = [c["fade_pct"] for c in gotion.SAMPLE_CELLS.values()]
    assert fade["fade_min_pct"] == pytest.approx(min(truth), abs=0.3)
    assert fade["fade_max_pct"] == pytest.approx(max(truth), abs=0.3)
    records = {r["key"]: r for r in ledger.read_stage_numbers(out.numbers)}
    for key in ("gotion.n_cells", "gotion.cycles", "gotion.mean_fade_pct", "gotion.fade_min_pct",
                "gotion.fade_max_pct", "gotion.pooled_rate_pct_per_100_cycles"):
        assert records[key]["data_origin"] == "synthetic"
        assert ledger.sha256_file(paths[0]) in records[key]["inputs"].values()
    fig_out = ns(pdf=tmp_path / "gotion_soh.pdf", png=tmp_path / "gotion_soh.png")
    fig_gotion.run_stage({}, ns(fade=out.fade), fig_out, tmp_path / "fig.log")
    assert (tmp_path / "gotion_soh.pdf").stat().st_size > 5_000


def test_draw_soh_is_reusable_on_any_axes():
    import matplotlib.pyplot as plt

    fade = {"cells": {"Cell01": {"cycle": [1, 2, 3], "soh_pct": [100, 99.9, 99.8], "fade_pct": 0.2}},
            "pooled_rate_ci": [9.0, 11.0], "mean_fade_pct": 0.2, "cycles": 3, "pooled_rate_pct_per_100_cycles": 10.0}
    fig, (a, b) = plt.subplots(1, 2)
    fig_gotion.draw_soh(b, fade)
    assert len(b.get_lines()) == 1 and not a.get_lines()
    assert "Cell01" in b.get_legend().get_texts()[0].get_text()
    plt.close(fig)


def test_changed_raw_file_is_caught_by_the_manifest(tmp_path):
    paths = p42a.write_sample(tmp_path, 1)
    manifest = tmp_path / "manifest.json"
    raw.write_manifest(manifest, "p42a", paths, "synthetic")
    with open(paths[0], "a") as fh:
        fh.write("99999,x\n")
    with pytest.raises(raw.ManifestError, match=r"changed since the manifest was written"):
        raw.read_manifest(manifest, "p42a")
    with pytest.raises(raw.ManifestError, match=r"for dataset 'p42a', expected 'gotion'"):
        raw.read_manifest(manifest, "gotion")


@pytest.mark.slow
def test_stage_ledger_merges_both_rules(p42a_run, gotion_run, tmp_path):
    from ventreserve.battery import numbers

    out = ns(numbers=tmp_path / "battery.json")
    both = types.SimpleNamespace(numbers=[p42a_run[1].numbers, gotion_run[1].numbers])  # the rule's named input
    numbers.run_stage({}, both, out, tmp_path / "n.log")
    records = {r["key"]: r for r in ledger.read_stage_numbers(out.numbers)}
    assert {"p42a.c_j_per_k", "p42a.rmse_c", "gotion.mean_fade_pct", "gotion.pooled_rate_pct_per_100_cycles"} <= set(records)
    assert all(r["stage"] == "battery" for r in records.values())
    assert records["p42a.temperature_c"]["value"] == pytest.approx(40.0, abs=0.1)
    assert records["p42a.temperature_c"]["data_origin"] == "synthetic"
    assert records["gotion.temperature_c"]["data_origin"] == "published"
    with pytest.raises(ValueError, match="duplicate ledger keys"):
        twice = types.SimpleNamespace(numbers=[p42a_run[1].numbers, p42a_run[1].numbers])
        numbers.run_stage({}, twice, ns(numbers=tmp_path / "dup.json"), tmp_path / "d.log")
