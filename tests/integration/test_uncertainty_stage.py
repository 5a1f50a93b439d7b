"""The uncertainty stage end to end (a small draw count), and the bands on the mechanism figure."""

from __future__ import annotations

import copy
import json
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from ventreserve import ledger
from ventreserve.plant import uncertainty


@pytest.fixture(scope="module")
def unc_run(tmp_path_factory, base_config, published_cell):
    d = tmp_path_factory.mktemp("uncertainty")
    cell = {k: v for k, v in published_cell.items() if k != "path"}
    cell["covariance"] = np.diag([5.0, 0.01, 0.0005]) ** 2
    cell["covariance"] = cell["covariance"].tolist()
    (d / "cell.json").write_text(json.dumps(cell))
    unc = copy.deepcopy(base_config["uncertainty"])
    unc["draws"] = 300  # the stage's >= 10,000 is the config schema's; a test needs the pipeline only
    params = {"plant": base_config["plant"], "stress_case": base_config["stress_case"],
              "mechanism": base_config["mechanism"], "uncertainty": unc, "seed": 31,
              "t_op_set_c": base_config["control"]["setpoints"]["t_op_set_c"],
              "t_op_settling_s": base_config["control"]["gates"]["settling_s"]}
    out = SimpleNamespace(table=d / "uncertainty.csv", bands=d / "bands.csv", numbers=d / "uncertainty.json")
    uncertainty.run_stage(params, SimpleNamespace(cell=str(d / "cell.json")), out, d / "unc.log")
    return out, params


def test_table_columns_fractions_and_ordering(unc_run):
    out, params = unc_run
    table = pd.read_csv(out.table)
    assert list(table.columns) == ["fresh_fraction", "quantity", "p2_5", "p50", "p97_5", "prob_over_40c",
                                   "data_origin"]
    assert sorted(table.fresh_fraction.unique()) == [0.3, 0.43, 0.8]
    assert (table.p2_5 <= table.p50).all() and (table.p50 <= table.p97_5).all()
    assert table.prob_over_40c.between(0, 1).all()
    t = table[table.quantity == "t_b_peak_c"]
    assert (t.p97_5 - t.p2_5 > 0.1).all()  # the unknowns move the peak visibly


def test_every_mechanism_number_has_a_band_record(unc_run, tmp_path, base_config, repo_root):
    out, _ = unc_run
    records = {r["key"]: r for r in ledger.read_stage_numbers(out.numbers)}
    # The mechanism stage's own keys (published cell): every one of its mechanism.* results has a band,
    # except the configured gain-study scales and the decoupled cooling search.
    from ventreserve.plant.mechanism import run_stage as mechanism_stage

    mo = SimpleNamespace(summary=tmp_path / "s.csv", gains=tmp_path / "g.csv", traces=tmp_path / "t.parquet",
                         numbers=tmp_path / "m.json")
    cell = repo_root / "config" / "cell_p42a_published.json"
    mechanism_stage({**{k: base_config[k] for k in ("plant", "stress_case", "mechanism")},
                     "t_op_set_c": base_config["control"]["setpoints"]["t_op_set_c"],
                     "t_op_settling_s": base_config["control"]["gates"]["settling_s"]},
                    SimpleNamespace(cell=str(cell)), mo, tmp_path / "m.log")
    keys = [r["key"] for r in ledger.read_stage_numbers(mo.numbers) if r["key"].startswith("mechanism.")]
    skipped = {"mechanism.gain_study.scale_min", "mechanism.gain_study.scale_max",
               "mechanism.decoupled.cooling_needed_for_published_peak_w"}
    for key in set(keys) - skipped:
        x = key[len("mechanism."):]
        assert f"mechanism.band.{x}.p2_5" in records, key
        assert f"mechanism.band.{x}.p97_5" in records, key
    for f in ("f030", "f043", "f080"):
        prob = records[f"mechanism.band.{f}.prob_over_40c"]
        assert 0.0 <= prob["value"] <= 1.0 and prob["unit"] == "1"
    assert records["mechanism.band.shared.f043.t_b_peak_c.p2_5"]["unit"] == "degC"
    assert records["mechanism.band.shared.f043.t_b_peak_c.p2_5"]["data_origin"] == "published"


def test_bands_are_drawn_on_the_mechanism_axes(unc_run):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ventreserve.paper.fig_mechanism_bands import draw_bands

    table = pd.read_csv(unc_run[0].table)
    fig, (ax_t, ax_b) = plt.subplots(1, 2)
    draw_bands((ax_t, ax_b), table)
    t = table[table.quantity == "t_b_peak_c"]
    lo, hi = ax_t.get_ylim()
    assert lo <= t.p2_5.min() and hi >= t.p97_5.max()
    assert len(ax_t.containers) == 1 and len(ax_b.containers) == 3
    assert sum("%" in x.get_text() for x in ax_t.texts) == len(t) + 1
    with pytest.raises(ValueError, match="lacks column"):
        draw_bands((ax_t, None), table.drop(columns="prob_over_40c"))
    plt.close(fig)
