"""The planner written the plain way (the planner copy as it was until 2026-12-22): the reference
the planner copy's speed-ups are checked against (tests/integration/test_control_closed_loop.py,
bit for bit) and timed against (benchmarks/planner.py), and the random inputs both feed it."""

from __future__ import annotations

import copy

import numpy as np
import torch


# A surrogate small enough to train in a second or two (the closed-loop tests need a model, not
# a good one): the control.surrogate section's keys at toy sizes.
TINY_SURROGATE = dict(n_train_trajectories=8, n_test_trajectories=2, trajectory_steps=60, action_hold_steps=6,
                      power_hold_steps=24, hidden_units=8, hidden_layers=1, epochs_prior=5, epochs_residual=5,
                      lr_prior=0.02, lr_residual=0.005, batch_size=256, open_loop_steps=30,
                      ranges=dict(t_amb_c=[30, 46], g_sol_w_per_m2=[0, 1000], power_w=[0, 160000],
                                  t_a0_c=[20, 45], t_tr0_c=[20, 45], co2_0_ppm=[420, 1400], t_b0_c=[25, 42]))


class PlainSigmoidTanh(torch.nn.Module):
    """tanh(z) as sigmoid(2z) * 2 - 1 on the pre-activation z itself, with new tensors for 2z
    and the sigmoid (the planner copy's activation until 2026-12-22)."""

    def forward(self, z):
        return torch.sigmoid(z * 2.0).mul_(2.0).sub_(1.0)


def plain_planner(model):
    """The surrogate cast to float32 with each tanh as :class:`PlainSigmoidTanh`: no doubled
    weights, no in-place activation, the prior's coefficients recomputed at every step."""
    m = copy.deepcopy(model).to(torch.float32)
    for i, layer in enumerate(m.residual):
        if isinstance(layer, torch.nn.Tanh):
            m.residual[i] = PlainSigmoidTanh()
    return m


def random_cost_inputs(rng, runs: int, steps: int, population: int, horizon_intervals: int):
    """Inputs of one CEM cost evaluation: states ``x`` (runs, 4) around the stress case, a
    40 C / 800 W/m2 preview ``d`` (runs, steps, 3) with random traction power, and uniform
    samples (runs, population, horizon_intervals, 3), drawn from ``rng`` in that order."""
    x = np.column_stack([rng.uniform(24, 34, runs), rng.uniform(28, 40, runs), rng.uniform(500, 1100, runs),
                         rng.uniform(28, 39.9, runs)])
    d = np.stack([np.full((runs, steps), 40.0), np.full((runs, steps), 800.0), rng.uniform(0, 1.5e5, (runs, steps))],
                 axis=2)
    samples = rng.uniform(0.0, 1.0, (runs, population, horizon_intervals, 3))
    return x, d, samples


def planned_alone(plan_key):
    """``BatchController._plan_key`` made unique per run (the run's index first), so that no two
    runs share a re-plan: the closed loop without re-plan sharing, for the sharing test
    (tests/integration/test_control_closed_loop.py) and benchmarks/replan_sharing.py."""
    return lambda self, i, *args: (i,) + plan_key(self, i, *args)
