"""The mechanism (shared plant, fresh-air sweep) under the EPA cycles: rule mechanism_cycles."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from ventreserve import ledger
from ventreserve.plant import bus
from ventreserve.plant.cycle_mechanism import COLUMNS, run_stage
from ventreserve.plant.mechanism import run_case, summarise
from ventreserve.plant.scenario import StressCase


@pytest.fixture(scope="module")
def stage(base_config, repo_root, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cycles")
    params = {k: base_config[k] for k in ("plant", "stress_case", "mechanism", "drive_cycles")}
    params["t_op_set_c"] = base_config["control"]["setpoints"]["t_op_set_c"]
    inp = SimpleNamespace(cell=str(repo_root / "config" / "cell_p42a_published.json"))
    out = SimpleNamespace(csv=str(tmp / "cycles.csv"), numbers=str(tmp / "mechanism_cycles.json"))
    run_stage(params, inp, out, tmp / "log.txt")
    return pd.read_csv(out.csv), {r["key"]: r for r in ledger.read_stage_numbers(out.numbers)}


def test_table_layout(stage, base_config):
    table, _ = stage
    assert list(table.columns) == COLUMNS + ["data_origin"]
    assert (table.data_origin == "published").all()  # the published cell values run through the model
    assert set(table.cycle) == {"synthetic", "udds", "udds_event", "hwfet", "hwfet_event"}
    for _, rows in table.groupby("cycle"):
        assert list(rows.fresh_fraction) == base_config["mechanism"]["fresh_fractions"]


def test_synthetic_rows_are_the_mechanism_stage(stage, plant, base_config):
    table, _ = stage
    fractions = base_config["mechanism"]["fresh_fractions"]
    case = StressCase.from_config(base_config["stress_case"])
    ref = summarise(run_case(plant, case, fractions, bus.SHARED), fractions, "shared")
    syn = table[table.cycle == "synthetic"].reset_index(drop=True)
    for col in ("t_b_peak_c", "co2_peak_ppm", "q_bat_mean_w", "q_cab_mean_w"):
        np.testing.assert_allclose(syn[col], ref[col], rtol=1e-5)


def test_cycle_alone_heats_less_than_with_the_event(stage):
    table, _ = stage
    by = table.set_index(["cycle", "fresh_fraction"])
    for name in ("udds", "hwfet"):
        alone, evented = by.loc[name], by.loc[f"{name}_event"]
        assert (alone.traction_power_rms_w < evented.traction_power_rms_w).all()
        assert (alone.t_b_peak_c < evented.t_b_peak_c).all()
        # CO2 and the cabin do not depend on traction.
        np.testing.assert_allclose(alone.co2_peak_ppm, evented.co2_peak_ppm, rtol=1e-12)
        np.testing.assert_allclose(alone.q_cab_mean_w, evented.q_cab_mean_w, rtol=1e-12)


def test_ledger_records_per_cycle_and_fraction(stage, base_config):
    table, records = stage
    row = table[(table.cycle == "hwfet_event") & (table.fresh_fraction == 0.43)].iloc[0]
    assert records["mechanism.cycle.hwfet_event.f043.t_b_peak_c"]["value"] == pytest.approx(row.t_b_peak_c,
                                                                                             rel=1e-5)
    for name in ("udds", "udds_event", "hwfet", "hwfet_event"):
        for f in base_config["mechanism"]["fresh_fractions"]:
            k = f"mechanism.cycle.{name}.f{int(round(f * 100)):03d}"
            assert {f"{k}.t_b_peak_c", f"{k}.co2_peak_ppm", f"{k}.q_bat_mean_w"} <= set(records)
        assert f"mechanism.cycle.{name}.crossing_fresh_fraction" in records
    assert all(r["stage"] == "mechanism_cycles" for r in records.values())
