"""Physics-structured torch surrogate of the shared-cooling plant (paper Section 3.1).

The surrogate is the controller's model of the plant: a one-step map
``x_{k+1} = f_prior(x_k, u_k, d_k; theta) + r_phi(x_k, u_k, d_k)`` where

* ``f_prior`` is the balance structure of paper Eqs. 1-7 (bus, cabin request with the
  fresh-air enthalpy term, cabin-priority allocation with a reserved battery share, lumped
  battery, CO2 mass balance) written in torch, with its uncertain coefficients as
  learnable log-multipliers ``theta`` around the nominal values of the ``plant`` config;
* the prior deliberately holds the pack resistance at its fit-temperature value
  (``Q_gen = I^2 R0``): the controller designer's equation, whereas the plant applies
  the temperature coefficient of R0. That structural gap (and whatever else differs) is
  what the small residual network ``r_phi`` learns;
* ``r_phi`` is an MLP on normalised (x, u, d) that corrects the one-step increments; its
  last layer starts at zero, so an untrained residual is exactly the prior.

State ``x = (T_a [C], T_tr [C], C_CO2 [ppm], T_b [C])``, action
``u = (u_c, f, battery_share)`` in [0, 1]^3, disturbance
``d = (T_amb [C], G_sol [W/m2], P_traction [W])``. Everything is batched over the first axis.
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from ..plant import simulate
from ..plant.model import STATE_NAMES, PlantState  # noqa: F401  (STATE_NAMES re-exported for the controller)
from ..plant.parameters import PlantParams

ACTION_NAMES = ("u_c", "fresh_fraction", "battery_share")
DISTURBANCE_NAMES = ("t_amb_c", "g_sol_w_per_m2", "power_w")

# Learnable coefficients of the prior (log-multipliers of the nominal plant values).
COEFFICIENTS = ("cabin_heat_capacity", "ua", "solar_air_area", "fresh_air_max", "trim_heat_capacity",
                "solar_trim_area", "h_trim_air", "h_trim_amb", "pack_heat_capacity", "pack_ha", "pack_r0",
                "cop", "co2_generation")


def _interp(x: torch.Tensor, xp: torch.Tensor, fp: torch.Tensor) -> torch.Tensor:
    """Piecewise-linear interpolation held constant outside ``xp`` (torch ``np.interp``)."""
    x_c = x.clamp(float(xp[0]), float(xp[-1]))
    idx = torch.searchsorted(xp, x_c.detach().contiguous()).clamp(1, xp.numel() - 1)
    x0, x1, y0, y1 = xp[idx - 1], xp[idx], fp[idx - 1], fp[idx]
    return y0 + (y1 - y0) * (x_c - x0) / (x1 - x0)


class PhysicsPrior(nn.Module):
    """Paper Eqs. 1-7 in torch with learnable coefficient multipliers (see module doc)."""

    def __init__(self, plant: PlantParams):
        super().__init__()
        c, a, pk, m = plant.cabin, plant.allocation, plant.pack, plant.maps
        self.dt_s = float(plant.dt_s)
        nominal = {
            "cabin_heat_capacity": c.heat_capacity_j_per_k, "ua": c.ua_w_per_k, "solar_air_area": c.solar_air_area_m2,
            "fresh_air_max": c.fresh_air_max_m3_per_s, "trim_heat_capacity": c.trim_heat_capacity_j_per_k,
            "solar_trim_area": c.solar_trim_area_m2, "h_trim_air": c.h_trim_air_w_per_k,
            "h_trim_amb": c.h_trim_amb_w_per_k, "pack_heat_capacity": pk.heat_capacity_j_per_k,
            "pack_ha": pk.ha_w_per_k, "pack_r0": pk.r0_ohm, "cop": 1.0,
            "co2_generation": c.co2_generation_m3_per_s_per_person * c.occupants * 1.0e6,
        }
        self.register_buffer("nominal", torch.tensor([float(nominal[k]) for k in COEFFICIENTS], dtype=torch.float64))
        self.log_scale = nn.Parameter(torch.zeros(len(COEFFICIENTS), dtype=torch.float64))
        self.register_buffer("map_t_c", torch.tensor(m.t_amb_c, dtype=torch.float64))
        self.register_buffer("map_cop", torch.tensor(m.cop, dtype=torch.float64))
        self.register_buffer("map_p_max_w", torch.tensor(m.p_max_w, dtype=torch.float64))
        self.fixed = {
            "occupant_w": float(c.occupant_sensible_w * c.occupants), "rho": float(c.air_density_kg_per_m3),
            "cp": float(c.air_cp_j_per_kg_k), "c_out_ppm": float(c.outdoor_co2_ppm), "volume_m3": float(c.volume_m3),
            "k_cab": float(a.k_cab_w_per_k), "k_bat": float(a.k_bat_w_per_k), "t_cab_set_c": float(a.t_cab_set_c),
            "t_bat_set_c": float(a.t_bat_set_c), "voltage_v": float(pk.voltage_v),
            # cabin loop: load-compensated air set-point on the trim node when the plant holds an
            # operative target (plant.cabin.air_target_c), else the fixed air set-point
            "t_op_set_c": None if a.t_op_set_c is None else float(a.t_op_set_c),
            "w_air": float(c.operative_air_weight), "t_air_min_c": float(a.t_cab_air_min_c),
            "t_air_max_c": float(a.t_cab_air_max_c),
        }
        self._frozen = None  # coefficients held by freeze()

    def coefficients(self) -> dict:
        if self._frozen is not None:
            return self._frozen
        values = self.nominal * torch.exp(self.log_scale)
        return {k: values[i] for i, k in enumerate(COEFFICIENTS)}

    def freeze(self) -> None:
        """Compute the coefficients once and reuse them in every later step: for an inference
        copy that is never trained again (the planner's); the same values as recomputing them."""
        with torch.no_grad():
            self._frozen = None
            self._frozen = self.coefficients()

    def p_max_w(self, t_amb_c: torch.Tensor) -> torch.Tensor:
        return _interp(t_amb_c, self.map_t_c, self.map_p_max_w)

    def bus_gain_w(self, t_amb_c: torch.Tensor) -> torch.Tensor:
        """Bus capacity per unit compressor command [W]: COP(T_amb) * P_max(T_amb)."""
        return self.coefficients()["cop"] * _interp(t_amb_c, self.map_t_c, self.map_cop) * self.p_max_w(t_amb_c)

    def forward(self, x: torch.Tensor, u: torch.Tensor, d: torch.Tensor, bus_gain_w=None) -> torch.Tensor:
        """One step; ``bus_gain_w`` (:meth:`bus_gain_w` of ``d``'s ambient) may be passed when
        it is already known (rollouts at one ambient), to skip the map interpolation."""
        k, fx = self.coefficients(), self.fixed
        t_a, t_tr, co2, t_b = x.unbind(-1)
        u_c, f, share = u.unbind(-1)
        t_amb, g_sol, power = d.unbind(-1)
        v_fresh = f * k["fresh_air_max"]
        q_load = (k["ua"] * (t_amb - t_a) + k["solar_air_area"] * g_sol + fx["occupant_w"]
                  + v_fresh * fx["rho"] * fx["cp"] * (t_amb - t_a) + k["h_trim_air"] * (t_tr - t_a))
        if fx["t_op_set_c"] is None:
            t_air_set = fx["t_cab_set_c"]
        else:
            t_air_set = ((fx["t_op_set_c"] - (1.0 - fx["w_air"]) * t_tr) / fx["w_air"]).clamp(fx["t_air_min_c"],
                                                                                           fx["t_air_max_c"])
        q_cab_req = torch.relu(q_load + fx["k_cab"] * (t_a - t_air_set))
        q_bat_req = torch.relu(fx["k_bat"] * (t_b - fx["t_bat_set_c"]))
        q_bus = u_c * (self.bus_gain_w(t_amb) if bus_gain_w is None else bus_gain_w)
        q_bat_res = torch.minimum(q_bat_req, share * q_bus)
        q_cab = torch.minimum(q_cab_req, q_bus - q_bat_res)
        q_bat = q_bat_res + torch.minimum(q_bat_req - q_bat_res, q_bus - q_cab - q_bat_res)
        current = power / fx["voltage_v"]
        q_gen = current * current * k["pack_r0"]
        dt = self.dt_s
        d_trim = (k["solar_trim_area"] * g_sol + k["h_trim_amb"] * (t_amb - t_tr) - k["h_trim_air"] * (t_tr - t_a))
        return torch.stack([
            t_a + dt * (q_load - q_cab) / k["cabin_heat_capacity"],
            t_tr + dt * d_trim / k["trim_heat_capacity"],
            co2 + dt * (k["co2_generation"] + v_fresh * (fx["c_out_ppm"] - co2)) / fx["volume_m3"],
            t_b + dt * (q_gen - k["pack_ha"] * (t_b - t_amb) - q_bat) / k["pack_heat_capacity"],
        ], dim=-1)


class Surrogate(nn.Module):
    """Physics prior plus a learned residual on the one-step increments."""

    def __init__(self, plant: PlantParams, hidden_units: int = 64, hidden_layers: int = 2, use_residual: bool = True):
        super().__init__()
        self.prior = PhysicsPrior(plant)
        self.use_residual = use_residual
        layers, width = [], 10
        for _ in range(hidden_layers):
            layers += [nn.Linear(width, hidden_units, dtype=torch.float64), nn.Tanh()]
            width = hidden_units
        last = nn.Linear(width, 4, dtype=torch.float64)
        nn.init.zeros_(last.weight)
        nn.init.zeros_(last.bias)
        self.residual = nn.Sequential(*layers, last)
        # Input normalisation and increment scales (set from the training data).
        self.register_buffer("in_mean", torch.zeros(10, dtype=torch.float64))
        self.register_buffer("in_std", torch.ones(10, dtype=torch.float64))
        self.register_buffer("delta_std", torch.ones(4, dtype=torch.float64))

    @property
    def dt_s(self) -> float:
        return self.prior.dt_s

    def forward(self, x, u, d, bus_gain_w=None):
        x_next = self.prior(x, u, d, bus_gain_w)
        if not self.use_residual:
            return x_next
        z = (torch.cat([x, u, d], dim=-1) - self.in_mean) / self.in_std
        return x_next + self.residual(z) * self.delta_std

    @torch.no_grad()
    def rollout(self, x0: torch.Tensor, u_seq: torch.Tensor, d_seq: torch.Tensor) -> torch.Tensor:
        """Open-loop rollout. ``x0`` (B, 4), ``u_seq`` (T, B, 3), ``d_seq`` (T, B, 3) or (T, 1, 3).
        Returns states (T + 1, B, 4)."""
        xs = [x0]
        x = x0
        for i in range(u_seq.shape[0]):
            x = self(x, u_seq[i], d_seq[i].expand(x.shape[0], -1))
            xs.append(x)
        return torch.stack(xs)


# ---------------------------------------------------------------------------------------------
# Training data from the plant


@dataclass
class Dataset:
    x: np.ndarray   # (T + 1, B, 4)
    u: np.ndarray   # (T, B, 3)
    d: np.ndarray   # (T, B, 3)

    def transitions(self):
        """Flattened one-step pairs ``(x_k, u_k, d_k, x_{k+1})``."""
        t, b = self.u.shape[:2]
        return (self.x[:-1].reshape(t * b, 4), self.u.reshape(t * b, 3), self.d.reshape(t * b, 3),
                self.x[1:].reshape(t * b, 4))

    def sha256(self) -> str:
        h = hashlib.sha256()
        for a in (self.x, self.u, self.d):
            h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
        return h.hexdigest()


def _held(rng, low, high, steps, batch, hold):
    n = -(-steps // hold)
    v = rng.uniform(low, high, size=(n, batch))
    return np.repeat(v, hold, axis=0)[:steps]


def generate_dataset(plant: PlantParams, cfg: dict, n_trajectories: int, seed: int) -> Dataset:
    """Plant trajectories over randomised scenarios, initial states and piecewise-constant
    actions and traction power (ranges in ``cfg['ranges']``, hold lengths in steps)."""
    rng = np.random.default_rng(seed)
    r, steps, b = cfg["ranges"], int(cfg["trajectory_steps"]), int(n_trajectories)
    t_amb = np.repeat(rng.uniform(*r["t_amb_c"], size=(1, b)), steps, axis=0)
    g_sol = np.repeat(rng.uniform(*r["g_sol_w_per_m2"], size=(1, b)), steps, axis=0)
    power = _held(rng, *r["power_w"], steps, b, int(cfg["power_hold_steps"]))
    hold = int(cfg["action_hold_steps"])
    u = np.stack([_held(rng, 0.0, 1.0, steps, b, hold) for _ in range(3)], axis=-1)
    x0 = PlantState(*(rng.uniform(*r[k], size=b) for k in ("t_a0_c", "t_tr0_c", "co2_0_ppm", "t_b0_c")))
    out = simulate(plant, x0, u[..., 0], u[..., 1], t_amb, g_sol, power, battery_share=u[..., 2])
    x = np.stack([out[k] for k in STATE_NAMES], axis=-1)
    return Dataset(x=x, u=u, d=np.stack([t_amb, g_sol, power], axis=-1))


# ---------------------------------------------------------------------------------------------
# Training and metrics


def _t(a):
    return torch.as_tensor(np.asarray(a), dtype=torch.float64)


def _train(model: Surrogate, params, data: Dataset, epochs: int, lr: float, batch_size: int, seed: int):
    x, u, d, y = (_t(a) for a in data.transitions())
    target = (y - x) / model.delta_std
    gen = torch.Generator().manual_seed(seed)
    opt = torch.optim.Adam(params, lr=lr)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=max(1, epochs))
    n = x.shape[0]
    for _ in range(epochs):
        perm = torch.randperm(n, generator=gen)
        for s in range(0, n, batch_size):
            idx = perm[s:s + batch_size]
            pred = (model(x[idx], u[idx], d[idx]) - x[idx]) / model.delta_std
            loss = torch.mean((pred - target[idx]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
        sched.step()
    with torch.no_grad():
        return float(torch.mean(((model(x, u, d) - x) / model.delta_std - target) ** 2))


def one_step_rmse(model: Surrogate, data: Dataset) -> dict:
    x, u, d, y = (_t(a) for a in data.transitions())
    with torch.no_grad():
        err = (model(x, u, d) - y).numpy()
    return {k: float(np.sqrt(np.mean(err[:, i] ** 2))) for i, k in enumerate(STATE_NAMES)}


def open_loop_rmse(model: Surrogate, data: Dataset, horizon: int) -> dict:
    """RMSE over steps 1..horizon of open-loop rollouts started at every ``horizon``-th step of
    each held-out trajectory with the recorded actions and disturbances."""
    steps = data.u.shape[0]
    starts = list(range(0, steps - horizon + 1, horizon))
    errs = []
    for s in starts:
        pred = model.rollout(_t(data.x[s]), _t(data.u[s:s + horizon]), _t(data.d[s:s + horizon])).numpy()
        errs.append(pred[1:] - data.x[s + 1:s + horizon + 1])
    e = np.concatenate(errs, axis=0)
    return {k: float(np.sqrt(np.mean(e[..., i] ** 2))) for i, k in enumerate(STATE_NAMES)}


def train_surrogate(plant: PlantParams, cfg: dict, seed: int, log=None):
    """Train the prior alone and prior + residual; returns ``(model, prior_only, metrics)``."""
    torch.manual_seed(seed)
    t0 = time.perf_counter()
    train = generate_dataset(plant, cfg, cfg["n_train_trajectories"], seed)
    test = generate_dataset(plant, cfg, cfg["n_test_trajectories"], seed + 1)
    x, u, d, y = train.transitions()
    feats = np.concatenate([x, u, d], axis=1)

    def fresh(use_residual):
        m = Surrogate(plant, cfg["hidden_units"], cfg["hidden_layers"], use_residual=use_residual)
        m.in_mean.copy_(_t(feats.mean(0)))
        m.in_std.copy_(_t(feats.std(0) + 1e-9))
        m.delta_std.copy_(_t((y - x).std(0) + 1e-9))
        return m

    prior_only = fresh(False)
    loss_prior = _train(prior_only, [prior_only.prior.log_scale], train, cfg["epochs_prior"], cfg["lr_prior"],
                        cfg["batch_size"], seed)
    model = fresh(True)
    model.prior.load_state_dict(prior_only.prior.state_dict())
    loss_full = _train(model, [{"params": [model.prior.log_scale], "lr": cfg["lr_prior"] * 0.1},
                               {"params": model.residual.parameters()}], train, cfg["epochs_residual"],
                       cfg["lr_residual"], cfg["batch_size"], seed + 2)
    train_time_s = time.perf_counter() - t0
    horizon = int(cfg["open_loop_steps"])
    metrics = {
        "seed": seed,
        "train_data_sha256": train.sha256(),
        "test_data_sha256": test.sha256(),
        "n_train_transitions": int(train.u.shape[0] * train.u.shape[1]),
        "n_test_transitions": int(test.u.shape[0] * test.u.shape[1]),
        "training_time_s": train_time_s,
        "train_loss_prior": loss_prior,
        "train_loss_prior_residual": loss_full,
        "open_loop_steps": horizon,
        "one_step_rmse": {"prior": one_step_rmse(prior_only, test), "prior_residual": one_step_rmse(model, test)},
        "open_loop_rmse": {"prior": open_loop_rmse(prior_only, test, horizon),
                           "prior_residual": open_loop_rmse(model, test, horizon)},
        "coefficient_scales": {k: float(v) for k, v in zip(COEFFICIENTS, torch.exp(model.prior.log_scale.detach()))},
    }
    if log:
        log.info("surrogate trained in %.1f s; 60-step RMSE prior %s, prior+residual %s", train_time_s,
                 metrics["open_loop_rmse"]["prior"], metrics["open_loop_rmse"]["prior_residual"])
    return model, prior_only, metrics


def save(model: Surrogate, path, meta: dict) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    torch.save({"state_dict": model.state_dict(), "hidden_units": meta["hidden_units"],
                "hidden_layers": meta["hidden_layers"]}, tmp)
    tmp.replace(path)


def load(path, plant: PlantParams) -> Surrogate:
    blob = torch.load(path, map_location="cpu", weights_only=True)
    model = Surrogate(plant, blob["hidden_units"], blob["hidden_layers"], use_residual=True)
    model.load_state_dict(blob["state_dict"])
    model.eval()
    return model


def metrics_json(metrics: dict) -> str:
    return json.dumps(metrics, indent=2)
