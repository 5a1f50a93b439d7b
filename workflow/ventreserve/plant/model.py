"""The shared-cooling plant: one explicit step and batched open-loop simulation.

State ``x = (T_a, T_tr, C_CO2, T_b)``, action ``u = (u_c, f, battery_share)``,
disturbance ``d = (T_amb, G_sol, P_traction)``. Everything is a numpy array of shape
(batch,) (or broadcastable to it). The step is explicit Euler at ``params.dt_s``; every
step satisfies ``q_bus = q_cab + q_bat + q_unused`` to round-off.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import battery, bus, cabin, maps
from .parameters import PlantParams


@dataclass
class PlantState:
    t_a_c: np.ndarray
    t_tr_c: np.ndarray
    co2_ppm: np.ndarray
    t_b_c: np.ndarray

    @classmethod
    def full(cls, batch: int, t_a_c, t_tr_c, co2_ppm, t_b_c) -> "PlantState":
        b = lambda v: np.array(np.broadcast_to(np.asarray(v, dtype=float), (batch,)))  # noqa: E731
        return cls(b(t_a_c), b(t_tr_c), b(co2_ppm), b(t_b_c))


@dataclass
class Action:
    u_c: np.ndarray
    fresh_fraction: np.ndarray
    battery_share: np.ndarray | float = 0.0


@dataclass
class Disturbance:
    t_amb_c: np.ndarray
    g_sol_w_per_m2: np.ndarray
    power_w: np.ndarray


def _bus_inputs(params: PlantParams, u_c, t_amb_c):
    m = params.maps
    cop_value = maps.cop(t_amb_c, m.t_amb_c, m.cop)
    p_max_value_w = maps.p_max_w(t_amb_c, m.t_amb_c, m.p_max_w)
    return maps.bus_capacity_w(u_c, cop_value, p_max_value_w), maps.compressor_power_w(u_c, p_max_value_w)


def _fresh_air(params: PlantParams, fresh_fraction):
    """State-independent fresh-air flows ``(m_f c_p [W/K], v_fresh [m3/s])`` of fraction ``f``."""
    c = params.cabin
    m_fresh = cabin.fresh_air_mass_flow_kg_per_s(fresh_fraction, c.fresh_air_max_m3_per_s, c.air_density_kg_per_m3)
    return (cabin.fresh_air_capacity_flow_w_per_k(m_fresh, c.air_cp_j_per_kg_k),
            cabin.fresh_air_volume_flow_m3_per_s(fresh_fraction, c.fresh_air_max_m3_per_s))


def _advance(x_c, dt, rate):
    """Explicit Euler ``x + dt * rate``. ``rate`` is a temporary of this step: when it has the
    state's shape its buffer becomes the next state (in place; ``dt * r + x`` is the same
    IEEE arithmetic as ``x + dt * r``), which saves two batch-sized allocations per state.
    ``dt == 1.0`` means the rate is already an increment."""
    if type(rate) is np.ndarray and type(x_c) is np.ndarray and rate.shape == x_c.shape and rate.dtype == x_c.dtype:
        if dt != 1.0:
            rate *= dt
        rate += x_c
        return rate
    return x_c + dt * rate


def _core(params: PlantParams, x: PlantState, q_bus_w, g_fresh, v_fresh, battery_share, t_amb_c, g_sol_w_per_m2,
          current_a, mode, flow_names=None):
    """One Euler step given the precomputed bus capacity, fresh-air flows and pack current.

    Returns ``(x_next, flows)`` with the flows named in ``flow_names`` (``None``: all of
    :data:`FLOW_NAMES`). Every other batch-sized term is let go at its last use: holding all
    of them to the end of the step outgrew the core's cache (ratio to the bare kernel 0.85
    against 0.91 at a batch of 10,000; docs/plant.md, "Benchmark")."""
    c, a, pk = params.cabin, params.allocation, params.pack
    q_env, q_sol, q_occ, q_fresh, q_trim = cabin.cabin_gains_w(c, x.t_a_c, x.t_tr_c, t_amb_c, g_sol_w_per_m2, g_fresh)
    q_load_w = q_env + q_sol  # the sum of paper Eq. 2, accumulated in place (same order, same result)
    q_load_w += q_occ
    q_load_w += q_fresh
    q_load_w += q_trim
    del q_env, q_trim
    q_cab_req_w = cabin.cabin_request_w(q_load_w, x.t_a_c, cabin_air_target_c(params, x), a.k_cab_w_per_k)
    q_bat_req_w = battery.battery_request_w(x.t_b_c, a.t_bat_set_c, a.k_bat_w_per_k)
    q_cab_w, q_bat_w, q_unused_w = bus.allocate_w(
        q_bus_w, q_cab_req_w, q_bat_req_w, battery_share, mode, a.decoupled_battery_capacity_w,
        unused=flow_names is None or "q_unused_w" in flow_names,
    )
    flows = {"q_bus_w": q_bus_w, "q_cab_req_w": q_cab_req_w, "q_bat_req_w": q_bat_req_w, "q_cab_w": q_cab_w,
             "q_bat_w": q_bat_w, "q_unused_w": q_unused_w, "q_fresh_w": q_fresh}
    if flow_names is not None:
        flows = {k: v for k, v in flows.items() if k in flow_names}
    del q_cab_req_w, q_bat_req_w, q_unused_w, q_fresh
    r0_ohm = battery.r0_at_temperature_ohm(pk.r0_ohm, x.t_b_c, pk.r0_temp_coeff_per_k, pk.r0_reference_c)
    q_gen_w = battery.heat_generation_w(current_a, r0_ohm)
    del r0_ohm
    if flow_names is None or "q_gen_w" in flow_names:
        flows["q_gen_w"] = q_gen_w
    dt = params.dt_s
    d_t_a = q_load_w - q_cab_w
    if type(d_t_a) is np.ndarray:
        d_t_a *= dt
        d_t_a /= c.heat_capacity_j_per_k
    else:
        d_t_a = dt * d_t_a / c.heat_capacity_j_per_k
    x_next = PlantState(
        t_a_c=_advance(x.t_a_c, 1.0, d_t_a),
        t_tr_c=_advance(x.t_tr_c, dt, cabin.trim_derivative_c_per_s(c, x.t_tr_c, x.t_a_c, t_amb_c, g_sol_w_per_m2)),
        co2_ppm=_advance(x.co2_ppm, dt, cabin.co2_flow_derivative_ppm_per_s(c, x.co2_ppm, v_fresh)),
        t_b_c=_advance(x.t_b_c, dt, battery.battery_derivative_c_per_s(
            q_gen_w, pk.ha_w_per_k, x.t_b_c, t_amb_c, q_bat_w, pk.heat_capacity_j_per_k
        )),
    )
    return x_next, flows


def step(params: PlantParams, x: PlantState, u: Action, d: Disturbance, mode: str = bus.SHARED):
    """Advance the plant one step of ``params.dt_s``. Returns ``(x_next, flows)``.

    ``flows`` holds the step's bus accounting [W] and the electrical compressor power
    ``p_comp_w`` [W]; ``t_op_c`` is the operative temperature of ``x`` [C].
    """
    q_bus_w, p_comp_w = _bus_inputs(params, u.u_c, d.t_amb_c)
    current_a = battery.pack_current_a(d.power_w, params.pack.voltage_v)
    x_next, flows = _core(params, x, q_bus_w, *_fresh_air(params, u.fresh_fraction), u.battery_share, d.t_amb_c,
                          d.g_sol_w_per_m2, current_a, mode)
    flows["p_comp_w"] = p_comp_w
    flows["t_op_c"] = operative_temperature_c(params, x)
    return x_next, flows


def cabin_air_target_c(params: PlantParams, x: PlantState):
    """Air set-point [C] the cabin loop pulls to: load-compensated on the trim node when the
    plant has an operative target (``allocation.t_op_set_c``), else the fixed ``t_cab_set_c``."""
    a = params.allocation
    if a.t_op_set_c is None:
        return a.t_cab_set_c
    return cabin.air_target_c(x.t_tr_c, a.t_op_set_c, params.cabin.operative_air_weight, a.t_cab_air_min_c,
                              a.t_cab_air_max_c)


def operative_temperature_c(params: PlantParams, x: PlantState):
    """Operative temperature [C] of state ``x``; the trim node is the mean radiant temperature."""
    return cabin.operative_temperature_c(x.t_a_c, x.t_tr_c, params.cabin.operative_air_weight)


STATE_NAMES = ("t_a_c", "t_tr_c", "co2_ppm", "t_b_c")
FLOW_NAMES = ("q_bus_w", "q_cab_req_w", "q_bat_req_w", "q_cab_w", "q_bat_w", "q_unused_w", "q_fresh_w", "q_gen_w")


def simulate(params: PlantParams, x0: PlantState, u_c, fresh_fraction, t_amb_c, g_sol_w_per_m2, power_w,
             battery_share=0.0, mode: str = bus.SHARED, outputs=None) -> dict:
    """Open-loop batched simulation.

    Inputs are arrays of shape (steps, batch) or broadcastable to it (a scalar, a (steps, 1)
    column or a (1, batch) row are cheap: maps are evaluated before broadcasting). Returns
    a dict of state trajectories of shape (steps + 1, batch) (``t_a_c``, ``t_tr_c``,
    ``co2_ppm``, ``t_b_c``, ``t_op_c``) and flows of shape (steps, batch) (the keys of
    :func:`step`). ``outputs`` names the arrays to keep (default: all); keeping fewer saves
    memory traffic on large batches. Everything that does not depend on the state is
    computed once, outside the loop.
    """
    batch = x0.t_b_c.shape[0]
    raw = [np.asarray(v, dtype=float) for v in (u_c, fresh_fraction, t_amb_c, g_sol_w_per_m2, power_w, battery_share)]
    raw = [v.reshape(1, -1) if v.ndim == 1 else (v.reshape(1, 1) if v.ndim == 0 else v) for v in raw]
    u_c, fresh_fraction, t_amb_c, g_sol_w_per_m2, power_w, battery_share = raw
    n_steps = max(v.shape[0] for v in raw)
    shape = (n_steps, batch)
    # State-independent terms, on the inputs' own (small) shapes, then broadcast.
    q_bus_w, p_comp_w = _bus_inputs(params, u_c, t_amb_c)
    current_a = battery.pack_current_a(power_w, params.pack.voltage_v)
    g_fresh, v_fresh = _fresh_air(params, fresh_fraction)
    # Rows keep their own batch width (1 or batch): a value shared by the whole batch stays a
    # length-1 array, which numpy broadcasts for free.
    rows = [v if v.shape[0] == n_steps else np.broadcast_to(v, (n_steps, v.shape[1]))
            for v in (q_bus_w, g_fresh, v_fresh, battery_share, t_amb_c, g_sol_w_per_m2, current_a)]
    # A row shared by the whole batch (width 1) is stepped as a Python float: the same IEEE
    # double arithmetic, but scalar-scalar terms cost no numpy call and array-scalar ones take
    # numpy's scalar operand loops instead of broadcasting a length-1 array.
    rows = [r[:, 0].tolist() if r.shape[1] == 1 else r for r in rows]
    if not np.any(battery_share):
        rows[3] = [0.0] * n_steps  # a scalar zero share per step: the plain cabin-priority rule

    keep = None if outputs is None else set(outputs)
    want = (lambda k: True) if keep is None else (lambda k: k in keep or (k in ("t_a_c", "t_tr_c") and "t_op_c" in keep))
    states = {k: np.empty((n_steps + 1, batch)) for k in STATE_NAMES if want(k)}
    flows = {}
    x = x0
    for k, arr in states.items():
        arr[0] = getattr(x, k)
    flows = {k: np.empty(shape) for k in FLOW_NAMES if want(k)}
    kept_flows = list(flows.items())
    kept_states = list(states.items())
    flow_names = frozenset(flows)
    for i, step_inputs in enumerate(zip(*rows)):
        x, f = _core(params, x, *step_inputs, mode, flow_names)
        for k, arr in kept_flows:
            arr[i] = f[k]  # broadcasts a batch-shared flow
        for k, arr in kept_states:
            arr[i + 1] = getattr(x, k)
        f = None  # this step's flows go before the next step allocates its own
    out = dict(states)
    out.update(flows)
    if want("p_comp_w"):
        out["p_comp_w"] = np.array(np.broadcast_to(p_comp_w, shape))
    if want("t_op_c"):
        out["t_op_c"] = cabin.operative_temperature_c(states["t_a_c"], states["t_tr_c"],
                                                      params.cabin.operative_air_weight)
    if keep is not None:
        out = {k: v for k, v in out.items() if k in keep}
    return out
