"""Atlas: the real EPW files, the per-hour batch against the mechanism stage, the reduction."""

from __future__ import annotations

import numpy as np
import pytest

from ventreserve.atlas import erosion, weather
from ventreserve.plant.mechanism import run_case
from ventreserve.plant.scenario import StressCase


@pytest.fixture(scope="module")
def case(base_config):
    return StressCase.from_config(base_config["stress_case"])


def test_pyenergyplus_ships_the_16_tmy3_sites():
    files = weather.epw_files()
    assert len(files) == 16
    names = " ".join(f.name for f in files)
    for place in ("Phoenix", "Las.Vegas", "San.Francisco", "Chicago", "Miami"):
        assert place in names


def test_epw_reader_gives_a_plausible_real_year():
    path = next(f for f in weather.epw_files() if "Phoenix" in f.name)
    site = weather.read_epw_site(path)
    assert site.origin == "real" and site.source == weather.EPW_SOURCE
    assert site.hours == 8760
    assert site.label == "Phoenix (AZ)"
    # Phoenix: hot summers (TMY3 maximum above 40 C), mild winters; no sun at night.
    assert 40.0 < site.t_amb_c.max() < 50.0 and site.t_amb_c.min() < 5.0
    assert 900.0 < site.ghi_w_per_m2.max() < 1200.0
    assert (site.ghi_w_per_m2 == 0).mean() > 0.4


def test_epw_with_a_missing_value_code_is_a_clear_error(tmp_path):
    src = next(f for f in weather.epw_files() if "Chicago" in f.name)
    lines = src.read_text().splitlines()
    fields = lines[8 + 100].split(",")
    fields[6] = "99.9"  # EPW's missing dry-bulb code
    lines[8 + 100] = ",".join(fields)
    bad = tmp_path / "USA_IL_Bad.725300_TMY3.epw"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match="dry-bulb temperature .* outside"):
        weather.read_epw_site(bad)


def test_hour_batch_equals_the_mechanism_stage_at_the_stress_case(plant, case):
    # An hour with the stress case's own weather must give the mechanism stage's peaks.
    peaks = erosion.hourly_peaks_c(plant, case, np.array([case.t_amb_c, 20.0]),
                                   np.array([case.g_sol_w_per_m2, 0.0]), [0.43, 0.30])
    ref = run_case(plant, case, [0.43, 0.30])["t_b_c"].max(axis=0)
    np.testing.assert_allclose(peaks[:, 0], ref, rtol=0, atol=1e-10)


def test_hotter_and_sunnier_hours_erode_more(plant, case):
    t = np.array([30.0, 35.0, 40.0, 45.0])
    peaks = erosion.hourly_peaks_c(plant, case, t, np.full(4, 800.0), [0.43, 0.30])
    assert np.all(np.diff(peaks[0]) > 0)
    lost = peaks[0] - peaks[1]
    assert np.all(lost >= -1e-12) and lost[-1] > lost[0]


def test_site_summary_counts_the_hours_the_floor_decides():
    hi = np.array([39.0, 40.1, 40.3, 40.05, 39.9])
    lo = np.array([39.0, 39.95, 40.2, 40.0, 39.9])
    s = erosion.site_summary(hi, lo, 40.0)
    assert s["hours"] == 5
    assert s["hours_over_limit_compliant"] == 3
    assert s["hours_over_limit_low_floor"] == 1
    assert s["hours_erosion_decides"] == 2
    assert s["reserve_lost_k_p50"] == pytest.approx(0.05)
    assert s["reserve_lost_k_p95"] == pytest.approx(np.quantile(hi - lo, 0.95))


def test_transposition_factor_scales_ghi():
    np.testing.assert_allclose(erosion.cabin_irradiance_w_per_m2([0.0, 500.0], 1.2), [0.0, 600.0])


def test_hourly_event_rations_the_battery_only_where_the_floor_costs_reserve(plant, case):
    # A mild hour (20 C), a warm one at the onset region and two hot ones, at the stress case's sun.
    t = np.array([20.0, 24.5, 40.0, 44.0])
    g = np.full(4, 800.0)
    event = erosion.hourly_event(plant, case, t, g, [0.43, 0.30])
    np.testing.assert_array_equal(event["t_b_peak_c"], erosion.hourly_peaks_c(plant, case, t, g, [0.43, 0.30]))
    short = event["battery_short_w_max"]
    assert short.shape == (2, 4) and np.all(short >= 0.0)
    # Mild: the bus never rations the battery, so the floor leaves the pack's peak unchanged, bit for bit.
    assert np.all(short[:, :2] == 0.0)
    np.testing.assert_array_equal(event["t_b_peak_c"][0, :2], event["t_b_peak_c"][1, :2])
    # Hot: the compliant floor's extra cabin load is taken from the battery, more than at the low floor.
    assert np.all(short[0, 2:] > short[1, 2:]) and np.all(short[1, 2:] > 0.0)
    assert np.all(event["t_b_peak_c"][0, 2:] > event["t_b_peak_c"][1, 2:])


def test_ambient_onset_counts_mild_hours_rationing_and_reserve_lost_without_it():
    t = np.array([10.0, 24.5, 26.0, 30.0, 41.0, 42.0])
    g = np.array([0.0, 500.0, 600.0, 700.0, 800.0, 50.0])
    hi = np.array([38.0, 38.2, 38.5, 39.0, 40.1, 40.3])
    lo = np.array([38.0, 38.2, 38.4, 39.0, 39.9, 40.3])
    short_hi = np.array([0.0, 0.0, 0.0, 50.0, 900.0, 1000.0])
    short_lo = np.array([0.0, 0.0, 0.0, 0.0, 600.0, 1000.0])
    o = erosion.ambient_onset(t, g, hi, lo, short_hi, short_lo, mild_t_amb_max_c=24.5, limit_c=40.0)
    assert o["hours"] == 6 and o["mild_hours"] == 2  # the threshold itself is mild
    assert o["mild_reserve_lost_k_max"] == 0.0 and o["mild_battery_short_w_max"] == 0.0
    # 26 C loses 0.1 K without any rationing: the Discussion's "because" would not hold for it.
    assert o["hours_reserve_lost"] == 2 and o["hours_reserve_lost_without_rationing"] == 1
    assert o["hours_rationed"] == 3 and o["rationing_t_amb_min_c"] == 30.0
    assert o["reserve_lost_t_amb_min_c"] == 26.0
    assert o["hours_erosion_decides"] == 1
    assert o["erosion_decides_t_amb_min_c"] == 41.0 and o["erosion_decides_g_cab_min_w_per_m2"] == 800.0
    # A mild hour that is rationed and loses reserve shows in the mild maxima.
    o = erosion.ambient_onset(t, g, hi + [0.0, 0.02, 0, 0, 0, 0], lo, short_hi + [0, 5.0, 0, 0, 0, 0], short_lo,
                              24.5, 40.0)
    assert o["mild_reserve_lost_k_max"] == pytest.approx(0.02) and o["mild_battery_short_w_max"] == 5.0
    # No hour rationed or decided: the lowest-ambient entries are None, never a made-up number.
    o = erosion.ambient_onset(t[:2], g[:2], hi[:2], lo[:2], short_hi[:2], short_lo[:2], 24.5, 40.0)
    assert o["rationing_t_amb_min_c"] is None and o["erosion_decides_t_amb_min_c"] is None
    assert o["erosion_decides_g_cab_min_w_per_m2"] is None and o["reserve_lost_t_amb_min_c"] is None


def test_onset_ledger_numbers_leave_out_what_no_hour_has():
    from ventreserve.atlas import stage

    t = np.array([10.0, 20.0])
    o = erosion.ambient_onset(t, t * 0, t + 20, t + 20, t * 0, t * 0, 24.5, 40.0)
    keys = {k for k, *_ in stage.onset_numbers(o, 24.5, 0.43, 0.30, 40.0)}
    assert {"atlas.mild.t_amb_max_c", "atlas.mild.hours", "atlas.mild.reserve_lost_k_max",
            "atlas.mild.battery_short_w_max", "atlas.hours_reserve_lost_without_rationing",
            "atlas.hours_erosion_decides_total"} <= keys
    assert not any(k.startswith(("atlas.onset.", "atlas.erosion_decides.")) for k in keys)


def _hourly_frame():
    import pandas as pd

    t = np.array([10.0, 24.0, 28.4, 28.6, 40.2, 40.7])
    return pd.DataFrame({
        "t_amb_c": t, "g_cab_w_per_m2": np.full(6, 500.0),
        "t_b_peak_compliant_c": [38.0, 38.2, 38.5, 38.6, 40.1, 39.9],
        "t_b_peak_low_floor_c": [38.0, 38.2, 38.5, 38.6, 39.9, 39.8],
        "reserve_lost_k": [0.0, 0.0, 0.0, 0.0, 0.2, 0.1],
        "battery_short_w_max_compliant": [0.0, 0.0, 0.0, 10.0, 800.0, 700.0],
        "battery_short_w_max_low_floor": [0.0, 0.0, 0.0, 0.0, 500.0, 400.0],
    })


def test_ambient_shares_per_kelvin_of_ambient():
    from ventreserve.paper import fig_atlas

    shares = fig_atlas.ambient_shares(_hourly_frame(), limit_c=40.0).set_index("t_amb_c")
    assert list(shares.index) == [10.0, 24.0, 28.0, 40.0]
    assert shares.loc[28.0, "hours"] == 2 and shares.loc[28.0, "rationed_compliant"] == 0.5
    assert shares.loc[28.0, "rationed_low_floor"] == 0.0
    assert shares.loc[40.0, "floor_decides"] == 0.5 and shares.loc[10.0, "rationed_compliant"] == 0.0


@pytest.mark.parametrize("origin", ["synthetic", "real"])
def test_ambient_figure_marks_the_mild_band_and_the_onset_and_says_synthetic(origin):
    from ventreserve.paper import fig_atlas, style

    fig = fig_atlas.draw_ambient(_hourly_frame(), 0.43, 0.30, 40.0, 24.5, 28.6, origin)
    texts = [t["text"] for t in style.drawn_texts(fig)]
    assert any("24.5" in t and "mild" in t for t in texts)
    assert any("28.6" in t for t in texts)
    assert any("SYNTHETIC" in t for t in texts) == (origin == "synthetic")
    assert style.layout_problems(fig, placed_width_pt=style.TEXT_WIDTH_PT) == []
    # With no rationed hour there is no onset line to draw, and nothing made up.
    fig = fig_atlas.draw_ambient(_hourly_frame(), 0.43, 0.30, 40.0, 24.5, None, origin)
    assert not any("first rationed" in t["text"] for t in style.drawn_texts(fig))
