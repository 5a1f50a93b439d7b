"""The controller drives a real cycle when the case carries one (drive_cycles.duty_cycle)."""

from __future__ import annotations

import copy

import numpy as np
import torch

from control_helpers import TINY_SURROGATE as TINY
from ventreserve.control import surrogate as sur
from ventreserve.control.controller import ControllerSettings, Departure, Policy, run_closed_loop
from ventreserve.plant import cycles, scenario


def test_closed_loop_applies_the_udds_traction(base_config, plant):
    torch.set_num_threads(1)
    c = copy.deepcopy(base_config["control"])
    c["mpc"].update(population=16, elites=4, iterations=2, horizon_intervals=3)
    model, _, _ = sur.train_surrogate(plant, TINY, seed=5)
    case = cycles.stress_case_from_config(base_config["stress_case"], base_config["drive_cycles"], plant.dt_s,
                                          duty_cycle="udds", drive_duration_s=300.0)
    settings = ControllerSettings.from_config(c)
    policy = Policy.from_config("proposed", c["policy_defaults"], c["policies"]["proposed"])
    record, _ = run_closed_loop(plant, case, policy, model, settings, Departure.from_config(c["departure"]), seed=1)
    drive = record.iloc[:-1]
    expected = scenario.duty_cycle_power_w(case, plant.dt_s)
    np.testing.assert_array_equal(drive.power_w.to_numpy(), expected)
    # UDDS starts from standstill and has stops: zero and negative (regen) steps, never the synthetic 20 kW.
    assert (expected <= 0).any() and not np.any(expected == base_config["stress_case"]["base_power_w"])
