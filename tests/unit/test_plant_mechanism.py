"""The Section 5.1 mechanism on the plant with the paper's published cell values.

Targets and tolerances are those of issue 2 ("What it must reach")."""

from __future__ import annotations

import numpy as np
import pytest

from ventreserve.plant import bus
from ventreserve.plant.mechanism import compliance_fraction, crossing_fraction, gain_study, run_case, summarise
from ventreserve.plant.scenario import StressCase

SWEEP = [0.30, 0.43, 0.50, 0.60, 0.70, 0.80]


@pytest.fixture(scope="module")
def sweep(plant, base_config):
    case = StressCase.from_config(base_config["stress_case"])
    shared = summarise(run_case(plant, case, SWEEP, bus.SHARED), SWEEP, "shared").set_index("fresh_fraction")
    decoupled = summarise(run_case(plant, case, SWEEP, bus.DECOUPLED), SWEEP, "decoupled").set_index("fresh_fraction")
    return shared, decoupled, case


@pytest.mark.parametrize("f,published", [(0.30, 39.96), (0.43, 40.02), (0.80, 40.18)])
def test_peak_battery_temperature(sweep, f, published):
    assert sweep[0].loc[f, "t_b_peak_c"] == pytest.approx(published, abs=0.10)


def test_crossing_between_030_and_043(sweep):
    shared = sweep[0]
    assert shared.loc[0.30, "t_b_peak_c"] < 40.0 <= shared.loc[0.43, "t_b_peak_c"]
    f_cross = crossing_fraction(shared.index, shared.t_b_peak_c, 40.0)
    assert 0.30 < f_cross <= 0.43


@pytest.mark.parametrize("f,published", [(0.30, 1219), (0.43, 978), (0.80, 720)])
def test_peak_co2(sweep, f, published):
    assert sweep[0].loc[f, "co2_peak_ppm"] == pytest.approx(published, rel=0.03)


@pytest.mark.parametrize("f,published", [(0.30, 575), (0.43, 529), (0.80, 396)])
def test_mean_battery_bus(sweep, f, published):
    assert sweep[0].loc[f, "q_bat_mean_w"] == pytest.approx(published, rel=0.05)


@pytest.mark.parametrize("col,f,published", [("q_cab_mean_w", 0.30, 1834), ("q_cab_mean_w", 0.80, 2287),
                                             ("q_residual_mean_w", 0.30, 1566), ("q_residual_mean_w", 0.80, 1113)])
def test_cabin_and_residual_bus(sweep, col, f, published):
    assert sweep[0].loc[f, col] == pytest.approx(published, rel=0.05)


def test_shared_plant_is_monotone_in_fresh_fraction(sweep):
    shared = sweep[0]
    assert np.all(np.diff(shared.t_b_peak_c) > 0)
    assert np.all(np.diff(shared.q_bat_mean_w) < 0)
    assert np.all(np.diff(shared.q_cab_mean_w) > 0)
    assert np.all(np.diff(shared.co2_peak_ppm) < 0)


def test_decoupled_reference_is_invariant_in_fresh_fraction(sweep):
    decoupled = sweep[1]
    assert np.ptp(decoupled.t_b_peak_c) < 1e-9
    # ventilation still changes the cabin in the decoupled plant; only the battery is blind to it
    assert np.ptp(decoupled.co2_peak_ppm) > 400
    # and the pack is cooler than on any shared-plant point: it never competes with the cabin
    assert decoupled.t_b_peak_c.max() < sweep[0].t_b_peak_c.min()


def test_decoupled_peak_cannot_reach_published_30_45(sweep):
    """The paper's 30.45 C is below this case's own initial pack temperature; recorded as a deviation."""
    decoupled, case = sweep[1], sweep[2]
    assert decoupled.t_b_peak_c.min() >= case.t_b0_c > 30.45


def test_gain_study_crossing_temperature(plant, base_config):
    case = StressCase.from_config(base_config["stress_case"])
    g = gain_study(plant, case, 0.43, [0.7, 1.0, 1.3])
    assert len(g) == 9
    assert g.t_b_peak_c.min() >= 40.02 - 0.05 and g.t_b_peak_c.max() <= 40.06 + 0.05
    assert (g.t_b_peak_c >= 40.0).all()  # the crossing survives every +-30 % perturbation


def test_compliance_fraction_matches_paper_implied_floor(plant):
    # C_out + K / f = 1000 ppm with K = 240 ppm: f = 0.414 (DESIGN.md)
    assert compliance_fraction(plant.cabin, 1000.0) == pytest.approx(0.414, abs=0.005)


def test_crossing_fraction_interpolates_and_handles_no_crossing():
    assert crossing_fraction([0.3, 0.5], [39.0, 41.0], 40.0) == pytest.approx(0.4)
    assert crossing_fraction([0.3, 0.5], [38.0, 39.0], 40.0) is None
    assert crossing_fraction([0.3, 0.5], [40.5, 41.0], 40.0) == pytest.approx(0.3)
