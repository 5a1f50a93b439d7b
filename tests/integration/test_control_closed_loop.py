"""Closed loop on a short drive: the record contract the FMU replay relies on, the energy
accounting, and the gates of config reproducing Table 4's pattern from Table 4's numbers."""

from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np
import pytest
import torch

from control_helpers import TINY_SURROGATE as TINY
from control_helpers import planned_alone
from ventreserve.control import controller as controller_module
from ventreserve.control import surrogate as sur
from ventreserve.control.controller import (RECORD_COLUMNS, BatchController, ControllerSettings, Departure, Policy,
                                            RunSpec, gates, perturbed_plant, run_batch, run_closed_loop, run_metrics)
from ventreserve.plant import simulate
from ventreserve.plant.model import PlantState
from ventreserve.plant.scenario import StressCase, n_steps


def _short(base_config, plant):
    c = copy.deepcopy(base_config["control"])
    c["mpc"].update(population=16, elites=4, iterations=2, horizon_intervals=3)
    case = StressCase.from_config(base_config["stress_case"], drive_duration_s=300.0, event_start_s=60.0,
                                  event_duration_s=120.0)
    return c, case, ControllerSettings.from_config(c), Departure.from_config(c["departure"])


@pytest.fixture(scope="module")
def tiny_model(plant):
    torch.set_num_threads(1)
    model, _, _ = sur.train_surrogate(plant, TINY, seed=5)
    return model


@pytest.fixture(scope="module")
def short_run(base_config, plant, tiny_model):
    c, case, settings, dep = _short(base_config, plant)
    policy = Policy.from_config("proposed", c["policy_defaults"], c["policies"]["proposed"])
    record, info = run_closed_loop(plant, case, policy, tiny_model, settings, dep, seed=1)
    return record, info, c, case


def test_a_run_gives_the_same_result_alone_or_in_a_batch(base_config, plant, tiny_model):
    """Issue 14: each run's seed fixes its result, whatever else is in its batch (other
    policies, other seeds, a perturbed plant)."""
    c, case, settings, dep = _short(base_config, plant)
    pol = lambda n: Policy.from_config(n, c["policy_defaults"], c["policies"][n])  # noqa: E731
    hot = perturbed_plant(plant, {"pack.r0_ohm": 1.1})
    specs = [RunSpec("a", pol("proposed"), plant, case, 3), RunSpec("b", pol("comfort_cbf_only"), plant, case, 4),
             RunSpec("c", pol("proposed"), hot, case, 5, "hot"), RunSpec("d", pol("proposed"), plant, case, 6),
             RunSpec("e", pol("fixed_max_compressor"), plant, case, 7)]
    batch = run_batch(specs, tiny_model, settings, dep, plant.cabin.operative_air_weight)
    for spec, (rec, info) in zip(specs, batch):
        alone, info1 = run_batch([spec], tiny_model, settings, dep, plant.cabin.operative_air_weight)[0]
        cols = [k for k in rec.columns if k != "cbf_status"]
        np.testing.assert_allclose(rec[cols].to_numpy(), alone[cols].to_numpy(), rtol=0, atol=1e-9,
                                   err_msg=spec.name)
        assert list(rec.cbf_status) == list(alone.cbf_status)
    # and different seeds are different runs
    assert not np.allclose(batch[0][0].u_c.iloc[:-1], batch[3][0].u_c.iloc[:-1])


def test_identical_runs_are_planned_once_with_the_same_result_bit_for_bit(base_config, plant, tiny_model,
                                                                          monkeypatch):
    """Issue 14: runs whose re-plan inputs are identical (Table 4's barrier variants with one seed,
    until a barrier first changes an action) are planned once and share the plan. The records
    equal, bit for bit, those of the same batch with every run planned on its own, and the
    sharing is real (fewer re-plans computed than asked for); runs of another seed, box or
    reserve price are never merged."""
    c, case, settings, dep = _short(base_config, plant)
    pol = lambda n: Policy.from_config(n, c["policy_defaults"], c["policies"][n])  # noqa: E731
    specs = [RunSpec(n, pol(n), plant, case, 3) for n in ("proposed", "comfort_cbf_only", "battery_cbf_only",
                                                            "no_cbf", "low_fresh_floor")]
    specs += [RunSpec("seed4", pol("proposed"), plant, case, 4),
              RunSpec("wb", pol("proposed"), plant, case, 3, w_battery_per_k2h=settings.w_battery_per_k2h * 2)]
    planned = []  # runs planned per re-plan
    cem = controller_module.cem_minimise_batch
    monkeypatch.setattr(controller_module, "cem_minimise_batch",
                        lambda cost, mean, *a: planned.append(len(mean)) or cem(cost, mean, *a))
    shared = run_batch(specs, tiny_model, settings, dep, plant.cabin.operative_air_weight)
    rp = shared[0][1]["batch_replans"]
    replans = -(-n_steps(case, plant.dt_s) // settings.control_interval_steps)
    assert rp["requested"] == len(specs) * replans and rp["computed"] == sum(planned)
    # first re-plan: the four barrier variants are one plan; other floor, seed and price are not
    assert planned[0] == 4
    assert rp["computed"] < rp["requested"]
    monkeypatch.setattr(BatchController, "_plan_key", planned_alone(BatchController._plan_key))
    alone = run_batch(specs, tiny_model, settings, dep, plant.cabin.operative_air_weight)
    assert alone[0][1]["batch_replans"]["computed"] == rp["requested"]
    cols = [k for k in shared[0][0].columns if k != "cbf_status"]
    for spec, (a, _), (b, _) in zip(specs, shared, alone):
        assert np.array_equal(a[cols].to_numpy(), b[cols].to_numpy(), equal_nan=True), spec.name
        assert list(a.cbf_status) == list(b.cbf_status), spec.name


def test_a_per_run_reserve_price_is_the_same_run_as_that_price_in_the_settings(base_config, plant, tiny_model):
    """A w_B sweep runs as one batch (RunSpec.w_battery_per_k2h): each run equals the run alone
    under settings carrying its price, and the price changes the run."""
    c, case, settings, dep = _short(base_config, plant)
    settings = replace(settings, t_res_c=25.0)  # a reserve threshold this short drive's pack is above
    pol = Policy.from_config("proposed", c["policy_defaults"], c["policies"]["proposed"])
    prices = [0.0, 5.0, None]
    specs = [RunSpec(f"w{i}", pol, plant, case, 2, w_battery_per_k2h=w) for i, w in enumerate(prices)]
    batch = run_batch(specs, tiny_model, settings, dep, plant.cabin.operative_air_weight)
    for w, (rec, _) in zip(prices, batch):
        own = settings if w is None else replace(settings, w_battery_per_k2h=w)
        alone, _ = run_batch([RunSpec("x", pol, plant, case, 2)], tiny_model, own, dep,
                             plant.cabin.operative_air_weight)[0]
        cols = [k for k in rec.columns if k != "cbf_status"]
        np.testing.assert_allclose(rec[cols].to_numpy(), alone[cols].to_numpy(), rtol=0, atol=1e-9, err_msg=str(w))
    assert not np.allclose(batch[0][0].u_c.iloc[:-1], batch[1][0].u_c.iloc[:-1])


def test_batch_rejects_runs_of_different_length(base_config, plant, tiny_model):
    c, case, settings, dep = _short(base_config, plant)
    pol = Policy.from_config("proposed", c["policy_defaults"], c["policies"]["proposed"])
    longer = StressCase.from_config(base_config["stress_case"], drive_duration_s=400.0)
    with pytest.raises(ValueError, match="one drive length"):
        run_batch([RunSpec("a", pol, plant, case, 1), RunSpec("b", pol, plant, longer, 1)], tiny_model, settings, dep,
                  plant.cabin.operative_air_weight)


def test_record_columns_and_final_row(short_run, plant):
    record, _, _, case = short_run
    assert list(record.columns[: len(RECORD_COLUMNS)]) == RECORD_COLUMNS
    steps = int(round(case.drive_duration_s / plant.dt_s))
    assert len(record) == steps + 1
    last = record.iloc[-1]
    assert last.cbf_status == "final" and np.isnan(last.u_c) and last.time_s == pytest.approx(steps * plant.dt_s)
    drive = record.iloc[:-1]
    for col in ("u_c", "battery_share"):
        assert drive[col].between(0, 1).all()
    assert (drive.fresh_fraction >= 0.5 - 1e-12).all()  # the proposed policy's health floor


def test_replaying_recorded_actions_reproduces_the_plant_exactly(short_run, plant):
    """The FMU engineer replays these actions: they must be the ones applied to the plant."""
    record, _, _, _ = short_run
    drive = record.iloc[:-1]
    x0 = PlantState.full(1, *(record.iloc[0][k] for k in ("t_a_c", "t_tr_c", "co2_ppm", "t_b_c")))
    col = lambda k: drive[k].to_numpy()[:, None]  # noqa: E731
    out = simulate(plant, x0, col("u_c"), col("fresh_fraction"), col("t_amb_c"), col("g_sol_w_per_m2"),
                   col("power_w"), battery_share=col("battery_share"))
    for k in ("t_a_c", "t_tr_c", "co2_ppm", "t_b_c", "t_op_c"):
        np.testing.assert_array_equal(out[k][:, 0], record[k].to_numpy())


def test_departure_reserve_and_energy_accounting(short_run, plant):
    record, info, c, _ = short_run
    pre = info["precondition"]
    assert pre["targets_met"]
    assert pre["t_b_c"] <= c["policy_defaults"]["departure_t_b_c"] + c["departure"]["target_tolerance_c"]
    assert pre["t_op_c"] <= c["limits"]["t_op_c"] - c["departure"]["comfort_reserve_c"]
    assert record.iloc[0].t_b_c == pytest.approx(pre["t_b_c"])
    m = run_metrics(record, 0.0, c["setpoints"]["t_op_set_c"], plant.dt_s)
    # drive energy is the compressor's electrical energy of the drive only (not preconditioning)
    assert m["drive_energy_kwh"] == pytest.approx((record.u_c.iloc[:-1] * 1000.0 * plant.dt_s).sum() / 3.6e6,
                                                  rel=1e-9)  # P_max(40 C) = 1000 W in the stress case
    assert pre["energy_kwh"] > 0
    assert sum(info["cbf_status_counts"].values()) == len(record) - 1


def test_skipping_cabin_preconditioning_leaves_the_cabin_soaked_and_the_pack_reserve(base_config, plant):
    # the paper's prose ablation (config control.prose_ablations): the pack is preconditioned to the
    # same target, the cabin is not pre-cooled, and only the pack's target ends the preconditioning
    from ventreserve.control.controller import operative_temperature_c, precondition

    c = base_config["control"]
    dep = Departure.from_config(c["departure"])
    target, lim = c["policy_defaults"]["departure_t_b_c"], c["limits"]["t_op_c"]
    full_x, full = precondition(plant, dep, 40.0, target, lim)
    pack_x, pack = precondition(plant, dep, 40.0, target, lim, cabin=False)
    assert full["targets_met"] and pack["targets_met"]
    assert abs(pack["t_b_c"] - target) <= dep.target_tolerance_c
    assert full["t_op_c"] <= lim - dep.comfort_reserve_c
    # the cabin is not cooled below its soak while parked: it is still far above the comfort limit
    assert pack["t_op_c"] > lim + 5.0 and float(pack_x.t_a_c[0]) <= dep.soak_t_a_c + 1e-9
    assert pack["t_op_c"] == pytest.approx(float(operative_temperature_c(plant, pack_x)[0]))
    # the switch is a policy value, from config
    pol = Policy.from_config("no_cabin_preconditioning", c["policy_defaults"],
                             c["prose_ablations"]["no_cabin_preconditioning"])
    assert not pol.cabin_precondition
    assert Policy.from_config("proposed", c["policy_defaults"], c["policies"]["proposed"]).cabin_precondition


TABLE4 = {  # paper Table 4: T_b max [C], peak CO2 [ppm], RMSE [C], published gate result
    "proposed": (39.73, 895, 0.82, (True, True, True)),
    "comfort_cbf_only": (40.17, 895, 0.82, (False, True, True)),
    "battery_cbf_only": (39.68, 895, 1.97, (True, True, False)),
    "no_cbf": (40.19, 895, 3.47, (False, True, False)),
    "low_fresh_floor": (39.59, 1219, 0.82, (True, False, True)),
    "no_departure_reserve": (40.65, 895, 0.82, (False, True, True)),
    "fixed_max_compressor": (39.27, 895, 0.82, (True, True, True)),
}


@pytest.mark.parametrize("policy", sorted(TABLE4))
def test_config_gates_give_table4_pattern_on_table4_numbers(base_config, policy):
    t_b, co2, rmse, expected = TABLE4[policy]
    g = gates({"t_b_max_c": t_b, "co2_peak_ppm": co2, "t_op_rmse_c": rmse}, base_config["control"]["gates"])
    assert (g["battery_ok"], g["health_ok"], g["comfort_ok"]) == expected
    assert g["feasible"] == all(expected)


def test_held_actions_are_the_repeated_samples_bit_for_bit():
    """Issue 14: the planner's step actions, built by torch (cast first, then repeated), are the
    bits of the straightforward numpy repeat, transpose and float32 cast, so no cost changes."""
    from ventreserve.control.controller import held_actions

    samples = np.random.default_rng(5).uniform(0.0, 1.0, (4, 16, 8, 3))
    samples[0, 0, 0] = [1.0 / 3.0, 0.1, np.nextafter(0.5, 1.0)]  # values float32 must round
    u = held_actions(samples, 12)
    ref = np.ascontiguousarray(np.repeat(samples, 12, axis=2).transpose(2, 0, 1, 3), dtype=np.float32)
    assert u.dtype == torch.float32 and u.shape == (96, 4, 16, 3) and u.is_contiguous()
    assert np.array_equal(u.numpy(), ref)
    assert torch.equal(u[11], u[0]) and not torch.equal(u[12], u[11])  # held for 12 steps, then the next


def test_planner_copy_is_the_surrogate_in_float32_with_tanh_as_a_sigmoid(tiny_model):
    """The planner's copy swaps torch's slow float32 tanh for 2 sigmoid(2x) - 1: the same
    function to float32 rounding, and no tanh layer left; the projection's model is untouched."""
    from ventreserve.control.controller import _planner_copy, _SigmoidTanh

    plan = _planner_copy(tiny_model)
    kinds = [type(layer) for layer in plan.residual]
    assert torch.nn.Tanh not in kinds and _SigmoidTanh in kinds
    assert any(isinstance(layer, torch.nn.Tanh) for layer in tiny_model.residual)
    assert all(p.dtype == torch.float32 for p in plan.parameters())
    z = torch.linspace(-12.0, 12.0, 200_001, dtype=torch.float32)
    assert float((_SigmoidTanh()(2.0 * z) - torch.tanh(z)).abs().max()) < 3e-7  # it takes 2z
    g = torch.Generator().manual_seed(3)
    x = torch.stack([torch.full((64,), 35.0), torch.full((64,), 40.0), torch.full((64,), 800.0),
                     torch.rand(64, generator=g) * 10 + 30], 1)
    u, d = torch.rand(64, 3, generator=g), torch.tensor([[40.0, 800.0, 150000.0]]).expand(64, -1)
    with torch.no_grad():
        ref = tiny_model(x.double(), u.double(), d.double())
        assert float((plan(x, u, d).double() - ref).abs().max()) < 1e-3


def test_planner_cost_is_bit_for_bit_the_straightforward_one(base_config, plant):
    """Issue 14: the planner copy's speed-ups (tanh layers in place on doubled weights,
    coefficients computed once) change no bit of the CEM costs (Eq. 8 over 36 steps), so no
    closed-loop result changes. A residual of two tanh layers, as in config; any rounding
    difference fails."""
    from control_helpers import plain_planner, random_cost_inputs
    from ventreserve.control.controller import BatchController, _SigmoidTanh

    torch.manual_seed(11)
    model = sur.Surrogate(plant, hidden_units=16, hidden_layers=2)
    with torch.no_grad():  # a residual that is not zero (a fresh one starts at zero output)
        for p in model.residual.parameters():
            p.copy_(torch.randn_like(p) * 0.3)
        model.prior.log_scale.copy_(torch.randn_like(model.prior.log_scale) * 0.05)
    c = copy.deepcopy(base_config["control"])
    c["mpc"].update(horizon_intervals=3)
    settings = ControllerSettings.from_config(c)
    pols = [Policy.from_config(n, c["policy_defaults"], c["policies"][n]) for n in ("proposed", "comfort_cbf_only",
                                                                                    "low_fresh_floor")]
    ctl = BatchController(model, settings, pols, [1, 2, 3], plant.cabin.operative_air_weight)
    x, d, samples = random_cost_inputs(np.random.default_rng(4), 3, 3 * settings.control_interval_steps, 64, 3)
    pre = ctl.preview(d)
    assert sum(isinstance(layer, _SigmoidTanh) for layer in ctl.plan_model.residual) == 2
    assert ctl.plan_model.prior._frozen is not None
    fast = ctl.cost(np.arange(3), samples, x, pre)
    ctl.plan_model = plain_planner(model)
    plain = ctl.cost(np.arange(3), samples, x, pre)
    assert np.isfinite(plain).all() and np.ptp(plain) > 0
    assert np.array_equal(fast, plain)
