"""The reserve-aware controller (paper Section 3): one controller, many configurations.

A policy is a :class:`Policy` (which barriers are on, the fresh-air floor, the departure
reserve, MPC or a fixed action). :class:`BatchController` applies many policies at once:
cross-entropy MPC over the surrogate (Eq. 8, exactly the paper's four terms) proposes, the
dual CBF projection (Eqs. 10-12) corrects; the barriers act only there. The closed loop
(:func:`run_batch`) preconditions every vehicle at the charger (Eq. 9, :func:`precondition`),
then drives all runs (policies x cases x seeds) step by step as one array computation.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
import pandas as pd
import torch
from torch import nn

from ..plant import step
from ..plant.model import Action, Disturbance, PlantState, operative_temperature_c
from ..plant.parameters import PlantParams
from ..plant.scenario import StressCase, duty_cycle_power_w, n_steps
from . import cbf
from .cem import CEMSettings, cem_minimise_batch
from .surrogate import STATE_NAMES, Surrogate

RECORD_COLUMNS = ["time_s", "u_c", "fresh_fraction", "battery_share", "t_amb_c", "g_sol_w_per_m2", "power_w",
                  "t_a_c", "t_tr_c", "co2_ppm", "t_b_c", "t_op_c"]


@dataclass(frozen=True)
class Policy:
    """One configuration of the controller (a row of paper Table 4)."""

    name: str
    mode: str                      # "mpc" or "fixed"
    battery_cbf: bool
    comfort_cbf: bool
    fresh_floor: float
    departure_t_b_c: float         # preconditioning target of the pack [C]
    fixed_action: tuple | None = None  # (u_c, f, battery_share) for mode "fixed"
    # Extension, not the paper's controller: planning-side barrier tightening in the MPC cost.
    planning_barriers: bool = False
    cabin_precondition: bool = True  # Eq. 9's cabin reserve: pre-cool the cabin while parked

    @classmethod
    def from_config(cls, name: str, defaults: dict, overrides: dict) -> "Policy":
        v = {**defaults, **(overrides or {})}
        fa = v.get("fixed_action")
        return cls(name=name, mode=v["mode"], battery_cbf=bool(v["battery_cbf"]), comfort_cbf=bool(v["comfort_cbf"]),
                   fresh_floor=float(v["fresh_floor"]), departure_t_b_c=float(v["departure_t_b_c"]),
                   fixed_action=tuple(float(a) for a in fa) if fa is not None else None,
                   planning_barriers=bool(v.get("planning_barriers", False)),
                   cabin_precondition=bool(v.get("cabin_precondition", True)))


@dataclass(frozen=True)
class ControllerSettings:
    t_op_set_c: float
    t_res_c: float
    co2_ref_ppm: float
    w_energy_per_kwh: float
    w_comfort_per_k2h: float
    w_battery_per_k2h: float
    w_co2_per_ppm2h: float
    w_barrier_per_k2h: float
    battery_limit_c: float
    battery_margin_c: float
    planning_backoff_c: float
    t_op_limit_c: float
    gamma_battery: float
    gamma_comfort: float
    control_interval_steps: int
    horizon_intervals: int
    cem: CEMSettings
    projection: cbf.ProjectionSettings

    @classmethod
    def from_config(cls, c: dict) -> "ControllerSettings":
        m, w, s, lim, b = c["mpc"], c["weights"], c["setpoints"], c["limits"], c["cbf"]
        return cls(
            t_op_set_c=s["t_op_set_c"], t_res_c=s["t_res_c"], co2_ref_ppm=s["co2_ref_ppm"],
            w_energy_per_kwh=w["energy_per_kwh"], w_comfort_per_k2h=w["comfort_per_k2h"],
            w_battery_per_k2h=w["battery_per_k2h"], w_co2_per_ppm2h=w["co2_per_ppm2h"],
            w_barrier_per_k2h=float(w["barrier_per_k2h"]),
            battery_limit_c=lim["battery_c"], battery_margin_c=lim["battery_margin_c"], t_op_limit_c=lim["t_op_c"],
            planning_backoff_c=float(lim["planning_backoff_c"]),
            gamma_battery=b["gamma_battery"], gamma_comfort=b["gamma_comfort"],
            control_interval_steps=int(m["control_interval_steps"]), horizon_intervals=int(m["horizon_intervals"]),
            cem=CEMSettings(population=int(m["population"]), elites=int(m["elites"]), iterations=int(m["iterations"]),
                            init_std=np.asarray(m["init_std"], float), min_std=float(m["min_std"]),
                            smoothing=float(m["smoothing"])),
            projection=cbf.ProjectionSettings(sqp_iterations=int(b["sqp_iterations"]),
                                              slack_weight_battery_per_k2=float(b["slack_weight_battery_per_k2"]),
                                              slack_weight_comfort_per_k2=float(b["slack_weight_comfort_per_k2"])),
        )


class _SigmoidTanh(nn.Module):
    """``tanh(z) = 2 sigmoid(2z) - 1``, the same function to float32 rounding (max deviation
    ~1e-7), taking ``x = 2z``: :func:`_planner_copy` doubles the preceding layer's weights and
    bias, which is exact (a power-of-two scale), so that layer's output is exactly ``2z``. torch's
    float32 tanh (Sleef, 1-ULP) runs ~3.7x slower than its sigmoid on this machine's AVX2 CPU
    (1.42 vs 0.38 ms for 12,800 x 32 values, one thread) and was 45 % of a planner rollout; the
    planner's copy only, the projection keeps the float64 model. Works in place on ``x`` (the
    preceding layer's fresh output): one pass less and no new tensor per layer and step."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.sigmoid_(x).mul_(2.0).sub_(1.0)


def _planner_copy(model: Surrogate) -> Surrogate:
    """The planner's float32 copy of the surrogate (twice the throughput of the float64 model on
    CPU; the CEM ranking needs no more), with its tanh layers as :class:`_SigmoidTanh` (the layer
    before each one doubled) and the prior's coefficients computed once (it is never trained)."""
    plan = copy.deepcopy(model).to(torch.float32)
    for i, layer in enumerate(plan.residual):
        if isinstance(layer, nn.Tanh):
            before = plan.residual[i - 1]
            if not isinstance(before, nn.Linear):
                raise TypeError(f"residual layer {i} (tanh) follows {type(before).__name__}, not a Linear layer")
            plan.residual[i] = _SigmoidTanh()
            with torch.no_grad():
                before.weight.mul_(2.0)
                before.bias.mul_(2.0)
    plan.prior.freeze()
    return plan


def held_actions(samples: np.ndarray, hold: int) -> torch.Tensor:
    """CEM samples (R', P, H, 3) as float32 plant-step actions (H * hold, R', P, 3), each
    interval's action repeated over its ``hold`` steps: the values of
    ``np.repeat(samples, hold, axis=2).transpose(2, 0, 1, 3)`` cast to float32, cast first and
    repeated by torch (3 ms instead of 38 ms at 100 runs x 128 samples; the same bits, tested)."""
    h_first = np.ascontiguousarray(samples.transpose(2, 0, 1, 3), dtype=np.float32)
    return torch.from_numpy(h_first).repeat_interleave(hold, dim=0)


class BatchController:
    """CEM-MPC proposal (Eq. 8) + dual CBF projection (Eqs. 10-12) for a batch of runs.

    Every run has its own :class:`Policy` and seed; all runs advance together: one CEM
    population per run, all populations rolled out through the surrogate in one torch call,
    one batched projection. Each run draws its CEM samples from its own generator
    (``numpy.random.default_rng(seed)``), so a run's result does not depend on the batch
    it is in.
    """

    def __init__(self, model: Surrogate, settings: ControllerSettings, policies, seeds, operative_air_weight: float,
                 w_battery_per_k2h=None):
        self.model, self.s = model, settings
        # Eq. 8 reserve price per run (a w_B sweep batches its prices together); None: settings'
        wb = [None] * len(policies) if w_battery_per_k2h is None else list(w_battery_per_k2h)
        self.w_battery = np.array([settings.w_battery_per_k2h if w is None else float(w) for w in wb], np.float32)
        self.plan_model = _planner_copy(model)  # float32 planner; the projection uses float64
        self.policies = list(policies)
        r = len(self.policies)
        self.w = float(operative_air_weight)
        self.low = np.array([[0.0, p.fresh_floor, 0.0] for p in self.policies])
        self.high = np.ones((r, 3))
        self.active = np.array([[p.battery_cbf, p.comfort_cbf] for p in self.policies], bool)
        self.limits_c = np.array([settings.battery_limit_c - settings.battery_margin_c, settings.t_op_limit_c])
        self.projector = cbf.BatchProjector(model, self.active, self.limits_c,
                                            [settings.gamma_battery, settings.gamma_comfort], self.low, self.high,
                                            self.w, settings.projection)
        self.rngs = [np.random.default_rng(int(sd)) for sd in seeds]
        self.mpc = np.array([p.mode == "mpc" for p in self.policies])
        self.planning_barriers = np.array([p.planning_barriers for p in self.policies])
        h = settings.horizon_intervals
        self.plan = np.repeat((0.5 * (self.low + self.high))[:, None, :], h, axis=1)
        self.plan[:, :, 1] = self.low[:, None, 1]
        fixed = np.array([np.clip(np.asarray(p.fixed_action if p.mode == "fixed" else (0, 0, 0), float), lo, hi)
                          for p, lo, hi in zip(self.policies, self.low, self.high)])
        self.proposal = np.where(self.mpc[:, None], self.plan[:, 0], fixed)
        self.n_planned = self.n_plan_requests = 0  # re-plans computed / asked for (replan)

    # -- Eq. 8 -----------------------------------------------------------------------------
    def preview(self, d_preview: np.ndarray) -> dict:
        """Planner inputs that depend on the disturbance preview only (R', H * hold, 3), computed
        once per re-plan and shared by every CEM iteration: the preview as (T, R', 1, 3) and the
        maps at its ambient, bus gain and P_max (T, R', 1)."""
        d = torch.from_numpy(np.ascontiguousarray(d_preview.transpose(1, 0, 2), dtype=np.float32))[:, :, None, :]
        with torch.no_grad():
            prior = self.plan_model.prior
            return {"d": d, "gain_w": prior.bus_gain_w(d[..., 0]), "p_max_w": prior.p_max_w(d[..., 0])}

    def cost(self, rows: np.ndarray, samples: np.ndarray, x: np.ndarray, pre: dict) -> np.ndarray:
        """Objective of Eq. 8 for CEM samples (R', P, H, 3) of the runs ``rows`` from their
        states ``x`` (R', 4) with the disturbance preview ``pre`` (:meth:`preview`). Integrals
        in kWh, K^2 h and ppm^2 h. Returns (R', P)."""
        s, hold = self.s, self.s.control_interval_steps
        rr, pop = samples.shape[:2]
        f32 = np.float32
        u = held_actions(samples, hold)
        d = pre["d"].expand(-1, -1, pop, -1)
        gains = pre["gain_w"].expand(-1, -1, pop)
        xk = torch.from_numpy(np.ascontiguousarray(x, dtype=f32))[:, None, :].expand(-1, pop, -1)
        m = self.plan_model
        xs = []
        with torch.no_grad():
            for t in range(u.shape[0]):
                xk = m(xk, u[t], d[t], gains[t])
                xs.append(xk)
            xs = torch.stack(xs)  # (T, R', P, 4)
            dt_h = m.dt_s / 3600.0
            energy = (u[..., 0] * pre["p_max_w"]).sum(0) * dt_h / 1000.0
            t_op = self.w * xs[..., 0] + (1 - self.w) * xs[..., 1]
            comfort = ((t_op - s.t_op_set_c) ** 2).sum(0) * dt_h
            battery = (torch.relu(xs[..., 3] - s.t_res_c) ** 2).sum(0) * dt_h
            co2 = (torch.relu(xs[..., 2] - s.co2_ref_ppm) ** 2).sum(0) * dt_h
            w_b = torch.from_numpy(self.w_battery[rows])[:, None]
            j = (s.w_energy_per_kwh * energy + s.w_comfort_per_k2h * comfort + w_b * battery
                 + s.w_co2_per_ppm2h * co2)
            # Extension (not the paper's controller, own rows): planning-side tightening, the
            # squared predicted excursion beyond each projected barrier's limit (the pack's
            # limit backed off by planning_backoff_c).
            ext = self.planning_barriers[rows]
            if ext.any():
                act = torch.from_numpy((self.active[rows] & ext[:, None]).astype(f32))  # (R', 2)
                over_b = torch.relu(xs[..., 3] - (self.limits_c[0] - s.planning_backoff_c)) ** 2
                over_o = torch.relu(t_op - self.limits_c[1]) ** 2
                j = j + s.w_barrier_per_k2h * dt_h * (act[:, None, 0] * over_b.sum(0) + act[:, None, 1] * over_o.sum(0))
        return j.numpy().astype(float)

    def _plan_key(self, i: int, x: np.ndarray, warm: np.ndarray, d_preview: np.ndarray) -> tuple:
        """Everything the re-plan of run ``i`` depends on, as bytes: its state, warm start,
        preview, action box, Eq. 8 reserve price, planning-barrier terms and the state of its
        random generator. Two runs with equal keys get the same plan and leave their
        generators in the same state (the CEM is a deterministic function of these)."""
        ext = bool(self.planning_barriers[i])
        return (x.tobytes(), warm.tobytes(), d_preview.tobytes(), self.low[i].tobytes(), self.high[i].tobytes(),
                self.w_battery[i].tobytes(), ext, self.active[i].tobytes() if ext else b"",
                repr(self.rngs[i].bit_generator.state))

    def replan(self, rows: np.ndarray, x: np.ndarray, d_preview: np.ndarray) -> None:
        """New plans for the runs ``rows``. Runs whose re-plan inputs are identical
        (:meth:`_plan_key`: e.g. Table 4's policies that differ only in their barriers, with one
        seed, until a barrier first changes an action) are planned once: the first of them is
        planned and the others take its plan and its generator state, which is what planning
        them again would give, bit for bit, at a fraction of the cost."""
        warm = np.concatenate([self.plan[rows, 1:], self.plan[rows, -1:]], axis=1)  # shift by one interval
        first: dict = {}
        rep = np.array([first.setdefault(self._plan_key(i, x[j], warm[j], d_preview[j]), j)
                        for j, i in enumerate(rows)])
        planned = rep == np.arange(len(rows))  # the first run of each key is planned
        uniq = np.flatnonzero(planned)
        u_rows = rows[uniq]
        h = self.s.horizon_intervals
        low = np.repeat(self.low[u_rows, None, :], h, axis=1)
        high = np.repeat(self.high[u_rows, None, :], h, axis=1)
        pre = self.preview(d_preview[uniq])
        best = cem_minimise_batch(lambda smp: self.cost(u_rows, smp, x[uniq], pre), warm[uniq], low, high,
                                  self.s.cem, [self.rngs[i] for i in u_rows])
        best = best[np.searchsorted(uniq, rep)]
        for j in np.flatnonzero(~planned):
            self.rngs[rows[j]].bit_generator.state = self.rngs[rows[rep[j]]].bit_generator.state
        self.n_planned += len(uniq)
        self.n_plan_requests += len(rows)
        self.plan[rows] = best
        self.proposal[rows] = best[:, 0]

    def act(self, k: int, x: np.ndarray, d_now: np.ndarray, d_preview):
        """Actions for plant step ``k`` of every run: ``(u_applied, u_proposed, statuses)``."""
        if k % self.s.control_interval_steps == 0 and self.mpc.any():
            rows = np.flatnonzero(self.mpc)
            self.replan(rows, x[rows], d_preview(rows))
        u_prop = self.proposal.copy()
        u, status, _ = self.projector.project(x, u_prop, d_now)
        return u, u_prop, status

# ---------------------------------------------------------------------------------------------
# Departure reserve (Eq. 9) and the closed loop


@dataclass(frozen=True)
class Departure:
    soak_t_a_c: float
    soak_t_tr_c: float
    soak_co2_ppm: float
    soak_t_b_c: float
    g_sol_w_per_m2: float
    u_c: float
    fresh_fraction: float
    battery_share: float
    cabin_set_c: float
    chiller_offset_c: float
    comfort_reserve_c: float
    target_tolerance_c: float
    max_duration_s: float

    @classmethod
    def from_config(cls, c: dict) -> "Departure":
        return cls(**{k: float(c[k]) for k in cls.__dataclass_fields__})


def precondition(plant: PlantParams, dep: Departure, t_amb_c: float, t_b_target_c: float, t_op_limit_c: float,
                 cabin: bool = True):
    """Grid-connected preconditioning at the charger (parked, no traction power).

    The chiller thermostat is set ``chiller_offset_c`` below the pack target and the cabin
    pulled to ``cabin_set_c`` (operative on the load-compensated loop) with the compressor at ``u_c``; it stops at the first step
    where ``T_b <= target`` and ``T_op <= T_op,lim - r_o`` (Eq. 9), or at ``max_duration_s``.
    ``cabin=False`` skips the cabin reserve: the cabin loop's set-point is the soak temperature
    (so it does not cool the cabin below it) and only ``T_b <= target`` ends the preconditioning.
    Returns ``(state, info)``; ``info`` holds the duration, grid energy [kWh] and whether
    the targets were met.
    """
    # The BMS cools toward (target - offset) until the pack reaches the target, then holds it
    # there: the hold thermostat sits below the target by the request that balances the
    # pack's ambient gain, hA (T_amb - target) / k_bat.
    a = plant.allocation
    hold_c = t_b_target_c - plant.pack.ha_w_per_k * max(0.0, t_amb_c - t_b_target_c) / a.k_bat_w_per_k
    # The cabin loop pre-cools to dep.cabin_set_c: operative temperature when the plant's loop
    # holds an operative target (load-compensated air set-point), else air temperature.
    cabin_set_c = dep.cabin_set_c if cabin else dep.soak_t_a_c
    cab = {"t_cab_set_c": cabin_set_c} if a.t_op_set_c is None else {"t_op_set_c": cabin_set_c}
    p_cool = plant.with_allocation(t_bat_set_c=t_b_target_c - dep.chiller_offset_c, **cab)
    p_hold = plant.with_allocation(t_bat_set_c=hold_c, **cab)
    reached = False
    x = PlantState.full(1, dep.soak_t_a_c, dep.soak_t_tr_c, dep.soak_co2_ppm, dep.soak_t_b_c)
    u = Action(np.array([dep.u_c]), np.array([dep.fresh_fraction]), np.array([dep.battery_share]))
    d = Disturbance(np.array([t_amb_c]), np.array([dep.g_sol_w_per_m2]), np.array([0.0]))
    energy_j, n = 0.0, int(round(dep.max_duration_s / plant.dt_s))
    met = False
    for i in range(n + 1):
        t_op = float(operative_temperature_c(plant, x)[0])
        if float(x.t_b_c[0]) <= t_b_target_c + dep.target_tolerance_c and (
                not cabin or t_op <= t_op_limit_c - dep.comfort_reserve_c):
            met = True
            break
        if i == n:
            break
        reached = reached or float(x.t_b_c[0]) <= t_b_target_c
        x, flows = step(p_hold if reached else p_cool, x, u, d)
        energy_j += float(flows["p_comp_w"][0]) * plant.dt_s
    return x, {"duration_s": i * plant.dt_s, "energy_kwh": energy_j / 3.6e6, "targets_met": met,
               "t_b_c": float(x.t_b_c[0]), "t_op_c": float(operative_temperature_c(plant, x)[0])}


@dataclass(frozen=True)
class RunSpec:
    """One closed-loop run of a batch: a policy on a (possibly perturbed) plant and drive."""

    name: str
    policy: Policy
    plant: PlantParams
    case: StressCase
    seed: int
    plant_key: str = "nominal"  # runs with the same key share one plant object (one batched step)
    w_battery_per_k2h: float | None = None  # the run's Eq. 8 reserve price (None: the settings')


def _group_state(x: np.ndarray) -> PlantState:
    return PlantState(*(np.ascontiguousarray(x[:, i]) for i in range(4)))


def run_batch(runs, model: Surrogate, settings: ControllerSettings, departure: Departure, operative_air_weight: float,
              progress=None):
    """Precondition, then drive every run of ``runs`` (a list of :class:`RunSpec` with equal
    drive lengths) in one batched closed loop. Returns ``[(record, info), ...]`` in order.

    ``record`` has one row per plant step (the state at the start of the step and the action
    applied during it) plus a last row with the final state and NaN actions; ``info`` holds
    the preconditioning summary, the CBF status counts and the batch's re-plan counts (runs
    re-planned, and runs that took an identical run's plan: :meth:`BatchController.replan`).
    """
    runs = list(runs)
    if not runs:
        return []
    dt = runs[0].plant.dt_s
    steps_all = {n_steps(r.case, r.plant.dt_s) for r in runs}
    if len(steps_all) != 1 or len({r.plant.dt_s for r in runs}) != 1:
        raise ValueError(f"run_batch needs one drive length and plant step for all runs, got steps {sorted(steps_all)}")
    steps = steps_all.pop()
    ctl = BatchController(model, settings, [r.policy for r in runs], [r.seed for r in runs], operative_air_weight,
                          [r.w_battery_per_k2h for r in runs])
    # Departure (Eq. 9): deterministic, so computed once per distinct (plant, ambient, target).
    cache, pre = {}, []
    for r in runs:
        key = (r.plant_key, r.case.t_amb_c, r.policy.departure_t_b_c, r.policy.cabin_precondition)
        if key not in cache:
            cache[key] = precondition(r.plant, departure, r.case.t_amb_c, r.policy.departure_t_b_c,
                                      settings.t_op_limit_c, r.policy.cabin_precondition)
        pre.append(cache[key])
    x = np.array([[float(getattr(p[0], k)[0]) for k in STATE_NAMES] for p in pre])
    d_all = np.stack([np.stack([np.full(steps, r.case.t_amb_c), np.full(steps, r.case.g_sol_w_per_m2),
                                duty_cycle_power_w(r.case, dt)], axis=1) for r in runs])  # (R, steps, 3)
    groups = {}
    for i, r in enumerate(runs):
        groups.setdefault(r.plant_key, (r.plant, []))[1].append(i)
    groups = [(p, np.array(idx)) for p, idx in groups.values()]
    horizon = settings.horizon_intervals * settings.control_interval_steps
    n_cols = 4 + 3 + 3 + 4 + 1 + 3 + 4
    rec = np.full((len(runs), steps + 1, n_cols), np.nan)
    status_rec = np.empty((len(runs), steps + 1), dtype=object)
    for k in range(steps):
        idx = np.minimum(np.arange(k, k + horizon), steps - 1)  # route preview, held at the end
        u, u_prop, status = ctl.act(k, x, d_all[:, k], lambda rows: d_all[rows][:, idx])
        x_next = np.empty_like(x)
        for plant, g in groups:
            xs = _group_state(x[g])
            xn, flows = step(plant, xs, Action(u[g, 0], u[g, 1], u[g, 2]),
                             Disturbance(d_all[g, k, 0], d_all[g, k, 1], d_all[g, k, 2]))
            x_next[g] = np.stack([getattr(xn, n) for n in STATE_NAMES], axis=1)
            rec[g, k, 14] = operative_temperature_c(plant, xs)
            rec[g, k, 18:22] = np.stack([flows[n] for n in ("q_bus_w", "q_cab_w", "q_bat_w", "p_comp_w")], axis=1)
        rec[:, k, 0] = k * dt
        rec[:, k, 1:4], rec[:, k, 4:7], rec[:, k, 7:11] = u, d_all[:, k], x
        rec[:, k, 15:18] = u_prop
        status_rec[:, k] = status
        x = x_next
        if progress and (k + 1) % 60 == 0:
            progress(k + 1, steps)
    rec[:, steps, 0] = steps * dt
    rec[:, steps, 7:11] = x
    for plant, g in groups:
        rec[g, steps, 14] = operative_temperature_c(plant, _group_state(x[g]))
    status_rec[:, steps] = "final"
    out = []
    for i in range(len(runs)):
        r = rec[i]
        record = pd.DataFrame({"time_s": r[:, 0], "u_c": r[:, 1], "fresh_fraction": r[:, 2], "battery_share": r[:, 3],
                               "t_amb_c": r[:, 4], "g_sol_w_per_m2": r[:, 5], "power_w": r[:, 6],
                               "t_a_c": r[:, 7], "t_tr_c": r[:, 8], "co2_ppm": r[:, 9], "t_b_c": r[:, 10],
                               "t_op_c": r[:, 14], "u_c_proposed": r[:, 15], "fresh_fraction_proposed": r[:, 16],
                               "battery_share_proposed": r[:, 17], "cbf_status": status_rec[i].astype(str),
                               "q_bus_w": r[:, 18], "q_cab_w": r[:, 19], "q_bat_w": r[:, 20], "p_comp_w": r[:, 21]})
        counts = {s: int((status_rec[i, :steps] == s).sum()) for s in cbf.STATUSES}
        out.append((record, {"precondition": pre[i][1], "cbf_status_counts": counts,
                             "batch_replans": {"computed": ctl.n_planned, "requested": ctl.n_plan_requests}}))
    return out


def run_closed_loop(plant: PlantParams, case: StressCase, policy: Policy, model: Surrogate,
                    settings: ControllerSettings, departure: Departure, seed: int):
    """One closed-loop run (a batch of one). Returns ``(record, info)``."""
    return run_batch([RunSpec("run", policy, plant, case, seed)], model, settings, departure,
                     plant.cabin.operative_air_weight)[0]

def t_op_rmse_c(record: pd.DataFrame, settling_s: float, t_op_set_c: float) -> float:
    """Comfort RMSE of a run record: T_op against the set-point over the state rows from
    ``settling_s`` on (the final state included)."""
    settled = record[record.time_s >= settling_s]
    return float(np.sqrt(np.mean((settled.t_op_c - t_op_set_c) ** 2)))


def run_metrics(record: pd.DataFrame, settling_s: float, t_op_set_c: float, dt_s: float) -> dict:
    """Table 4 columns from a run record (all state rows, including the final one)."""
    drive = record[record.cbf_status != "final"]
    return {
        "t_b_max_c": float(record.t_b_c.max()),
        "co2_peak_ppm": float(record.co2_ppm.max()),
        "t_op_rmse_c": t_op_rmse_c(record, settling_s, t_op_set_c),
        "drive_energy_kwh": float((drive.p_comp_w * dt_s).sum() / 3.6e6),
        "mean_u_c": float(drive.u_c.mean()),
        "mean_fresh_fraction": float(drive.fresh_fraction.mean()),
        "mean_battery_share": float(drive.battery_share.mean()),
    }


def gates(metrics: dict, gate_cfg: dict) -> dict:
    battery_ok = metrics["t_b_max_c"] <= gate_cfg["battery_max_c"]
    health_ok = metrics["co2_peak_ppm"] < gate_cfg["co2_max_ppm"]
    comfort_ok = metrics["t_op_rmse_c"] <= gate_cfg["t_op_rmse_max_c"]
    return {"battery_ok": bool(battery_ok), "health_ok": bool(health_ok), "comfort_ok": bool(comfort_ok),
            "feasible": bool(battery_ok and health_ok and comfort_ok)}


def perturbed_plant(plant: PlantParams, scales: dict | None) -> PlantParams:
    """Scale plant parameters: ``{"pack.r0_ohm": 1.1, "maps.cop": 0.8, ...}`` (:meth:`PlantParams.scaled`)."""
    return plant.scaled(scales)
