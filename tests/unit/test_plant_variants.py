"""Mechanism variants (paper Sec. 6): the sweep on scaled plants, the chain and boundary reads,
the ledger numbers, the figure."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ventreserve.plant import variants
from ventreserve.plant.mechanism import compliance_fraction, run_case
from ventreserve.plant.scenario import StressCase


@pytest.fixture(scope="module")
def case(base_config):
    return StressCase.from_config(base_config["stress_case"])


def test_scaled_plant_scales_each_group_and_refuses_an_unknown_one(plant):
    p = plant.scaled({"maps.cop": 0.8, "pack.r0_ohm": 1.1, "cabin.occupants": 2.0, "allocation.k_cab_w_per_k": 0.7})
    np.testing.assert_allclose(p.maps.cop, np.asarray(plant.maps.cop) * 0.8)
    assert p.pack.r0_ohm == pytest.approx(plant.pack.r0_ohm * 1.1)
    assert p.cabin.occupants == plant.cabin.occupants * 2.0
    assert p.allocation.k_cab_w_per_k == pytest.approx(plant.allocation.k_cab_w_per_k * 0.7)
    assert plant.scaled({}) == plant and plant.scaled(None) == plant
    with pytest.raises(ValueError, match="unknown plant parameter group 'weather'"):
        plant.scaled({"weather.t_amb_c": 1.1})


def test_fresh_fraction_grid_includes_both_ends_and_refuses_a_bad_range():
    f = variants.fresh_fraction_grid({"fresh_fraction_min": 0.2, "fresh_fraction_max": 0.9,
                                      "fresh_fraction_step": 0.02})
    assert f[0] == 0.2 and f[-1] == 0.9 and f.size == 36
    np.testing.assert_allclose(np.diff(f), 0.02)
    with pytest.raises(ValueError, match="fresh_fraction_min < fresh_fraction_max"):
        variants.fresh_fraction_grid({"fresh_fraction_min": 0.5, "fresh_fraction_max": 0.4, "fresh_fraction_step": 0.1})


def _sweep(peak, q_cab, q_bat):
    n = len(peak)
    return pd.DataFrame({"fresh_fraction": np.linspace(0.2, 0.9, n), "t_b_peak_c": peak, "q_cab_mean_w": q_cab,
                         "q_bat_mean_w": q_bat})


def test_chain_holds_only_when_every_step_goes_the_mechanism_s_way():
    assert variants.chain_holds(_sweep([39.9, 40.0, 40.1], [1000, 1100, 1200], [900, 800, 700]))
    assert not variants.chain_holds(_sweep([39.9, 39.95, 39.94], [1000, 1100, 1200], [900, 800, 700]))  # peak dips
    assert not variants.chain_holds(_sweep([39.9, 40.0, 40.1], [1000, 1100, 1200], [900, 910, 700]))  # bus rises
    assert not variants.chain_holds(_sweep([39.9, 40.0, 40.1], [1000, 990, 1200], [900, 800, 700]))  # cabin falls
    assert not variants.chain_holds(_sweep([39.9, 39.9, 39.9], [1000, 1100, 1200], [900, 900, 900]))  # no effect


def test_crossing_is_within_below_or_never():
    f = [0.2, 0.3, 0.4]
    kind, x = variants.classify_crossing(f, [39.8, 39.9, 40.1], 40.0)
    assert kind == variants.WITHIN and x == pytest.approx(0.35)
    assert variants.classify_crossing(f, [40.0, 40.1, 40.2], 40.0) == (variants.BELOW, None)
    assert variants.classify_crossing(f, [39.0, 39.1, 39.2], 40.0) == (variants.NEVER, None)


def test_variants_are_the_mechanism_s_own_sweep_on_the_scaled_plant(plant, case):
    f = np.array([0.30, 0.43, 0.60, 0.80])
    cases = {"nominal": {}, "compressor_map_m20": {"maps.cop": 0.8}, "occupants_4": {"cabin.occupants": 2.0}}
    sweep, summary = variants.run_variants(plant, case, f, cases, 1000.0, 40.0)
    assert list(summary.columns) == variants.SUMMARY_COLUMNS and list(summary.case) == list(cases)
    nominal = sweep[sweep.case == "nominal"]
    np.testing.assert_array_equal(nominal.t_b_peak_c, run_case(plant, case, f)["t_b_c"].max(axis=0))
    # A weaker compressor leaves less for the battery at every floor.
    weak = sweep[sweep.case == "compressor_map_m20"]
    assert np.all(weak.t_b_peak_c.to_numpy() > nominal.t_b_peak_c.to_numpy())
    # Twice the occupants need twice the fresh air for the same CO2: the boundary moves.
    s = summary.set_index("case")
    assert s.loc["occupants_4", "compliance_fresh_fraction"] == pytest.approx(
        2 * s.loc["nominal", "compliance_fresh_fraction"])
    assert s.loc["nominal", "compliance_fresh_fraction"] == pytest.approx(compliance_fraction(plant.cabin, 1000.0))
    assert summary.chain_holds.all()
    assert s.loc["nominal", "t_b_peak_at_compliance_c"] == pytest.approx(
        np.interp(s.loc["nominal", "compliance_fresh_fraction"], f, nominal.t_b_peak_c))


def _summary():
    return pd.DataFrame({
        "case": ["nominal", "a_m20", "b_p20"], "scales": ["{}", "{}", "{}"],
        "compliance_fresh_fraction": [0.41, 0.41, 0.83], "t_b_peak_at_compliance_c": [40.02, 39.8, np.nan],
        "over_limit_at_compliance": [True, False, None], "crossing": [variants.WITHIN, variants.NEVER, variants.BELOW],
        "crossing_fresh_fraction": [0.37, np.nan, np.nan], "t_b_peak_at_min_f_c": [39.9, 39.5, 40.1],
        "t_b_peak_at_max_f_c": [40.2, 39.9, 40.4], "q_bat_mean_at_min_f_w": [900.0] * 3,
        "q_bat_mean_at_max_f_w": [700.0] * 3, "chain_holds": [True, True, False]})


def test_summary_numbers_count_and_leave_out_what_no_variant_has():
    nums = {k: v for k, v, *_ in variants.summary_numbers(_summary(), 40.0)}
    assert nums["variants.n"] == 3 and nums["variants.n_chain_holds"] == 2
    assert nums["variants.n_over_limit_at_compliance"] == 1
    assert (nums["variants.n_cross_within_sweep"], nums["variants.n_over_limit_below_sweep"],
            nums["variants.n_never_cross"]) == (1, 1, 1)
    assert nums["variants.crossing_fresh_fraction_min"] == nums["variants.crossing_fresh_fraction_max"] == 0.37
    assert nums["variants.compliance_fresh_fraction_max"] == 0.83
    assert nums["variants.b_p20.chain_holds"] is False and "variants.b_p20.t_b_peak_at_compliance_c" not in nums
    assert "variants.a_m20.crossing_fresh_fraction" not in nums and nums["variants.a_m20.crossing"] == "never"


@pytest.mark.parametrize("origin", ["synthetic", "real"])
def test_figure_names_every_variant_and_says_synthetic(origin):
    from ventreserve.paper import fig_variants, style

    summary = _summary()
    f = np.linspace(0.2, 0.9, 5)
    sweep = pd.concat([pd.DataFrame({"case": c, "fresh_fraction": f, "t_b_peak_c": 39.5 + f + i * 0.1,
                                     "q_bat_mean_w": 900 - 100 * f}) for i, c in enumerate(summary.case)])
    fig = fig_variants.draw(summary, sweep, 40.0, origin)
    texts = [t["text"] for t in style.drawn_texts(fig)]
    for name in ("nominal", "a m20", "b p20 (chain broken)"):
        assert name in texts, name
    assert any("SYNTHETIC" in t for t in texts) == (origin == "synthetic")
    assert style.layout_problems(fig, placed_width_pt=style.TEXT_WIDTH_PT) == []
