"""The plant's batched step against the benchmark's bare numpy kernel of the same equations,
and the step's in-place Euler update leaving its input state alone."""

from __future__ import annotations

import numpy as np

from ventreserve.plant import Action, Disturbance, PlantState, simulate, step
from ventreserve.plant.scenario import StressCase, duty_cycle_power_w, initial_state


def test_bare_kernel_is_the_same_model_as_the_plant(repo_script, plant, base_config):
    """benchmarks/plant.py's ratio compares equal work only if its kernel is the plant."""
    case = StressCase.from_config(base_config["stress_case"])
    power = duty_cycle_power_w(case, plant.dt_s)
    f = np.linspace(0.2, 1.0, 17)
    out = simulate(plant, initial_state(case, f.size), case.compressor_command, f[None, :], case.t_amb_c,
                   case.g_sol_w_per_m2, power[:, None], outputs=("t_b_c",))
    bare = repo_script("benchmarks/plant.py").bare_kernel(
        plant, case.t_a0_c, case.t_tr0_c, case.co2_0_ppm, np.full(f.size, case.t_b0_c),
        case.compressor_command, f, case.t_amb_c, case.g_sol_w_per_m2, power)
    np.testing.assert_allclose(out["t_b_c"], bare, rtol=0, atol=1e-9)
    assert np.ptp(out["t_b_c"][-1]) > 0.1  # the fresh fraction matters: a real comparison


def test_step_leaves_its_input_state_alone_and_matches_simulate(plant):
    rng = np.random.default_rng(3)
    n = 64
    x = PlantState(rng.uniform(20, 35, n), rng.uniform(20, 45, n), rng.uniform(420, 1500, n), rng.uniform(25, 42, n))
    before = [v.copy() for v in (x.t_a_c, x.t_tr_c, x.co2_ppm, x.t_b_c)]
    u = Action(rng.uniform(0, 1, n), rng.uniform(0.1, 1, n), rng.uniform(0, 1, n))
    d = Disturbance(np.full(n, 40.0), np.full(n, 800.0), rng.uniform(0, 150e3, n))
    x1, _ = step(plant, x, u, d)
    for a, b in zip(before, (x.t_a_c, x.t_tr_c, x.co2_ppm, x.t_b_c)):
        np.testing.assert_array_equal(a, b)
    sim = simulate(plant, x, u.u_c[None, :], u.fresh_fraction[None, :], d.t_amb_c[None, :], d.g_sol_w_per_m2[None, :],
                   d.power_w[None, :], battery_share=u.battery_share[None, :])
    for k in ("t_a_c", "t_tr_c", "co2_ppm", "t_b_c"):
        np.testing.assert_array_equal(sim[k][1], getattr(x1, k))


def test_kept_outputs_are_the_full_runs_arrays(plant):
    """``outputs`` only chooses what to keep (the step then builds only those flows): each kept
    array is bit-identical to the same array of a run that keeps everything, in both bus modes
    with and without a reserved battery share (a run that keeps no ``q_unused_w`` asks
    ``bus.allocate_w`` for no unused bus)."""
    rng = np.random.default_rng(5)
    steps, n = 40, 9
    x0 = PlantState(rng.uniform(24, 32, n), rng.uniform(28, 40, n), rng.uniform(500, 1200, n), rng.uniform(30, 39, n))
    u_c, f, shares = rng.uniform(0, 1, (steps, n)), rng.uniform(0.1, 1, (1, n)), (rng.uniform(0, 1, (steps, n)), 0.0)
    power = rng.uniform(0, 120e3, (steps, 1))
    for mode, share in ((mode, share) for mode in ("shared", "decoupled") for share in shares):
        full = simulate(plant, x0, u_c, f, 40.0, 800.0, power, battery_share=share, mode=mode)
        assert {"q_cab_req_w", "q_unused_w", "q_fresh_w", "q_gen_w", "p_comp_w", "t_op_c"} <= set(full)
        for keep in (("q_gen_w",), ("q_unused_w", "t_b_c"), ("q_cab_req_w", "q_fresh_w", "t_op_c"), ("p_comp_w",)):
            part = simulate(plant, x0, u_c, f, 40.0, 800.0, power, battery_share=share, mode=mode, outputs=keep)
            assert set(part) == set(keep)
            for k in keep:
                np.testing.assert_array_equal(part[k], full[k])
                assert part[k].shape == full[k].shape
