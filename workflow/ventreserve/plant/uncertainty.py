"""Monte Carlo uncertainty bands of the Section 5.1 numbers (issue 15 item 4).

Draws: the P42A cell values (C, hA, R0) from a multivariate normal with the fit's covariance
(``covariance`` in the fit file; a fit file with only standard errors gives a diagonal
covariance, one with neither holds the cell fixed; either is said in the log and the ledger), and the calibrated plant unknowns uniformly
within the ranges of config ``uncertainty.unknowns``. Every draw runs the whole Section 5.1
experiment: the shared plant over the mechanism sweep and the allocator-gain study (one batch
of ``draws x (sweep + 9)`` scenarios) and the decoupled reference over the sweep (a second
batch: the allocation mode is one per plant call). The physics is the plant's own
(:func:`ventreserve.plant.model.step`); this module only draws parameters and reduces.
"""

from __future__ import annotations

import itertools
import time

import numpy as np
import pandas as pd

from .. import ledger
from ..logs import stage_logger
from . import battery, bus, scenario
from .mechanism import compliance_fraction
from .model import Action, Disturbance, PlantState, operative_temperature_c, step
from .parameters import plant_params_from_config, read_cell_params

CELL_NAMES = ("c_j_per_k", "ha_w_per_k", "r0_ohm")
QUANTITIES = ("t_b_peak_c", "co2_peak_ppm", "q_cab_mean_w", "q_residual_mean_w", "q_bat_mean_w")
TABLE_COLUMNS = ["fresh_fraction", "quantity", "p2_5", "p50", "p97_5", "prob_over_40c"]
QUANTILES = (0.025, 0.50, 0.975)


# ----------------------------------------------------------------------------- draws


def cell_covariance(cell: dict) -> tuple[np.ndarray, str]:
    """The (C, hA, R0) covariance [SI units] of the cell file and how it was obtained."""
    if "covariance" in cell:
        order = cell.get("covariance_order", list(CELL_NAMES))
        if list(order) != list(CELL_NAMES):
            raise ValueError(f"cell file {cell.get('path')}: covariance_order {order} is not {list(CELL_NAMES)}")
        cov = np.asarray(cell["covariance"], dtype=float)
        if cov.shape != (3, 3):
            raise ValueError(f"cell file {cell.get('path')}: covariance must be 3x3 (C, hA, R0), got {cov.shape}")
        if not np.allclose(cov, cov.T, rtol=1e-8, atol=0.0):
            raise ValueError(f"cell file {cell.get('path')}: covariance is not symmetric")
        if np.linalg.eigvalsh(cov).min() < -1e-12 * max(1.0, np.abs(cov).max()):
            raise ValueError(f"cell file {cell.get('path')}: covariance is not positive semi-definite")
        return cov, "fit covariance"
    stderr = cell.get("stderr")
    if isinstance(stderr, dict) and all(k in stderr for k in CELL_NAMES):
        return np.diag([float(stderr[k]) ** 2 for k in CELL_NAMES]), "diagonal from the fit's standard errors"
    # A cell file with no uncertainty (e.g. config/cell_p42a_published.json: the paper publishes
    # none) holds the cell at its values; only the plant unknowns are drawn, and that is recorded.
    return np.zeros((3, 3)), "none (the cell file records no covariance or standard errors: cell held fixed)"


def draw_cell(cell: dict, n: int, rng: np.random.Generator) -> tuple[dict, int, str]:
    """``n`` draws of (C, hA, R0); non-positive draws are redrawn. Returns (draws, redrawn, kind)."""
    mean = np.array([float(cell[k]) for k in CELL_NAMES])
    cov, kind = cell_covariance(cell)
    out = rng.multivariate_normal(mean, cov, size=n, method="eigh")
    redrawn = 0
    for _ in range(100):
        bad = ~(out > 0).all(axis=1)
        if not bad.any():
            break
        redrawn += int(bad.sum())
        out[bad] = rng.multivariate_normal(mean, cov, size=int(bad.sum()), method="eigh")
    else:
        raise ValueError("the cell covariance puts most of its mass at non-positive C, hA or R0")
    return {k: out[:, j] for j, k in enumerate(CELL_NAMES)}, redrawn, kind


def _config_value(cfg: dict, path):
    node = cfg
    for key in path:
        if not isinstance(node, dict) or key not in node:
            raise KeyError(f"uncertainty unknown path {'.'.join(path)} is not a config value")
        node = node[key]
    return float(node)


def draw_unknowns(unknowns: dict, cfg: dict, n: int, rng: np.random.Generator) -> dict:
    """Uniform draws of every unknown within its range around its config value.

    ``cfg`` holds the ``plant`` and ``stress_case`` sections. Returns
    ``{name: (path, values)}``.
    """
    out = {}
    for name, spec in unknowns.items():
        path = tuple(spec["path"])
        value = _config_value(cfg, path)
        if "offset" in spec:
            lo, hi = value + spec["offset"][0], value + spec["offset"][1]
        else:
            lo, hi = value * spec["scale"][0], value * spec["scale"][1]
        if hi < lo:
            raise ValueError(f"uncertainty.unknowns.{name}: range [{lo}, {hi}] is empty")
        out[name] = (path, rng.uniform(lo, hi, size=n))
    return out


# ----------------------------------------------------------------------------- plant batch


def apply_draws(plant, case_cfg: dict, plant_cfg: dict, cell_draws: dict, unknown_draws: dict, tile: int):
    """Plant parameters and per-scenario stress-case values for ``tile`` copies of the draws.

    Scenario ``b * n + j`` is block ``b`` of draw ``j``. Returns (plant, case_arrays) where
    ``case_arrays`` maps every :class:`StressCase` field to a scalar or a (tile * n,) array.
    """
    t = lambda v: np.tile(np.asarray(v, dtype=float), tile)  # noqa: E731
    bat = plant_cfg["battery"]
    n_cells = bat["n_series"] * bat["n_parallel"]
    plant = plant.with_pack(
        heat_capacity_j_per_k=t(battery.pack_heat_capacity_j_per_k(cell_draws["c_j_per_k"], n_cells,
                                                                    bat["thermal_mass_factor"])),
        ha_w_per_k=t(battery.pack_ha_w_per_k(cell_draws["ha_w_per_k"], n_cells, bat["exposed_ha_fraction"])),
        r0_ohm=t(battery.pack_r0_ohm(cell_draws["r0_ohm"], bat["n_series"], bat["n_parallel"])),
    )
    case = {k: float(case_cfg[k]) for k in scenario.scalar_fields()}
    for name, (path, values) in unknown_draws.items():
        if path[0] == "stress_case" and len(path) == 2 and path[1] in case:
            case[path[1]] = t(values)
        elif path[0] == "plant" and len(path) == 3 and path[1] == "cabin":
            plant = plant.with_cabin(**{path[2]: t(values)})
        elif path[0] == "plant" and len(path) == 3 and path[1] == "allocation":
            plant = plant.with_allocation(**{path[2]: t(values)})
        else:
            raise ValueError(f"uncertainty.unknowns.{name}: path {'.'.join(path)} is not a stress_case, "
                             "plant.cabin or plant.allocation value")
    return plant, case


def run_reduced(plant, case: dict, fresh_fraction, batch: int, mode: str = bus.SHARED, settle_steps=None) -> dict:
    """The stress-case drive for a batch whose parameters and case values may vary per
    scenario; returns per-scenario peaks and drive means (the quantities of
    :func:`ventreserve.plant.mechanism.summarise`) without storing trajectories. With
    ``settle_steps`` also the lowest / highest operative temperature of the states from that
    step on (``t_op_settled_min_c`` / ``t_op_settled_max_c``, as the mechanism stage records)."""
    dt = plant.dt_s
    if np.ndim(case["drive_duration_s"]) != 0:
        raise ValueError("the drive duration must be the same for every draw")
    steps = int(round(float(case["drive_duration_s"]) / dt))
    x = PlantState.full(batch, case["t_a0_c"], case["t_tr0_c"], case["co2_0_ppm"], case["t_b0_c"])
    u = Action(u_c=np.asarray(case["compressor_command"], dtype=float),
               fresh_fraction=np.asarray(fresh_fraction, dtype=float), battery_share=0.0)
    t_amb = np.asarray(case["t_amb_c"], dtype=float)
    g_sol = np.asarray(case["g_sol_w_per_m2"], dtype=float)
    start = np.asarray(case["event_start_s"], dtype=float)
    end = start + np.asarray(case["event_duration_s"], dtype=float)
    t_b_max, co2_max = x.t_b_c.copy(), x.co2_ppm.copy()
    sums = {k: np.zeros(batch) for k in ("q_cab_w", "q_residual_w", "q_bat_w", "q_bus_w")}
    t_op_lo, t_op_hi = np.full(batch, np.inf), np.full(batch, -np.inf)

    def track_t_op(state_index, state):
        if settle_steps is not None and state_index >= settle_steps:
            t_op = operative_temperature_c(plant, state)
            np.minimum(t_op_lo, t_op, out=t_op_lo)
            np.maximum(t_op_hi, t_op, out=t_op_hi)

    track_t_op(0, x)
    for i in range(steps):
        t_s = i * dt
        power_w = np.where((t_s >= start) & (t_s < end), case["event_power_w"], case["base_power_w"])
        x, flows = step(plant, x, u, Disturbance(t_amb, g_sol, power_w), mode)
        np.maximum(t_b_max, x.t_b_c, out=t_b_max)
        np.maximum(co2_max, x.co2_ppm, out=co2_max)
        sums["q_cab_w"] += flows["q_cab_w"]
        sums["q_bat_w"] += flows["q_bat_w"]
        sums["q_bus_w"] += flows["q_bus_w"]
        sums["q_residual_w"] += np.maximum(0.0, flows["q_bus_w"] - flows["q_cab_w"])
        track_t_op(i + 1, x)
    extra = {} if settle_steps is None else {"t_op_settled_min_c": t_op_lo, "t_op_settled_max_c": t_op_hi}
    return {**extra,"t_b_peak_c": t_b_max, "co2_peak_ppm": co2_max, "q_cab_mean_w": sums["q_cab_w"] / steps,
            "q_residual_mean_w": sums["q_residual_w"] / steps, "q_bat_mean_w": sums["q_bat_w"] / steps,
            "q_bus_mean_w": sums["q_bus_w"] / steps}


def crossing_fractions(fresh_fractions, t_b_peak_c, limit_c: float) -> np.ndarray:
    """Per draw (rows of ``t_b_peak_c``, shape (draws, sweep)) the fresh fraction where the
    peak first reaches ``limit_c`` (linear interpolation, as
    :func:`ventreserve.plant.mechanism.crossing_fraction`); NaN when the sweep never crosses."""
    f = np.asarray(fresh_fractions, dtype=float)
    t = np.asarray(t_b_peak_c, dtype=float)
    above = t >= limit_c
    any_above = above.any(axis=1)
    i = np.argmax(above, axis=1)
    prev = np.maximum(i - 1, 0)
    rows = np.arange(t.shape[0])
    t0, t1 = t[rows, prev], t[rows, i]
    with np.errstate(divide="ignore", invalid="ignore"):
        interp = f[prev] + (limit_c - t0) * (f[i] - f[prev]) / (t1 - t0)
    out = np.where(i == 0, f[0], interp)
    return np.where(any_above, out, np.nan)


def monte_carlo(plant, plant_cfg: dict, case_cfg: dict, mech: dict, unc: dict, cell: dict, seed: int, log=None,
                t_op_settling_s=None):
    """All draws of the Section 5.1 experiment. Returns (per-draw frame, info dict)."""
    rng = np.random.default_rng(seed)
    n = int(unc["draws"])
    cell_draws, redrawn, cov_kind = draw_cell(cell, n, rng)
    unknown_draws = draw_unknowns(unc["unknowns"], {"plant": plant_cfg, "stress_case": case_cfg}, n, rng)
    sweep = sorted(set(float(f) for f in mech["fresh_fractions"]) | set(float(f) for f in unc["fresh_fractions"]))
    pairs = list(itertools.product(mech["gain_scales"], mech["gain_scales"]))
    n_shared = len(sweep) + len(pairs)

    # Shared plant: sweep blocks, then the gain-study blocks (k_cab, k_bat scaled) at the gain fraction.
    p_sh, case_sh = apply_draws(plant, case_cfg, plant_cfg, cell_draws, unknown_draws, n_shared)
    f_sh = np.repeat(np.array(sweep + [float(mech["gain_study_fresh_fraction"])] * len(pairs)), n)
    k_cab = np.repeat([1.0] * len(sweep) + [a for a, _ in pairs], n) * plant.allocation.k_cab_w_per_k
    k_bat = np.repeat([1.0] * len(sweep) + [b for _, b in pairs], n) * plant.allocation.k_bat_w_per_k
    p_sh = p_sh.with_allocation(k_cab_w_per_k=k_cab, k_bat_w_per_k=k_bat)
    t0 = time.perf_counter()
    settle = None if t_op_settling_s is None else int(round(float(t_op_settling_s) / plant.dt_s))
    shared = run_reduced(p_sh, case_sh, f_sh, n * n_shared, bus.SHARED, settle_steps=settle)
    if log:
        log.info("shared plant: %d draws x %d scenarios = %d in one batch, %.1f s", n, n_shared, n * n_shared,
                 time.perf_counter() - t0)
    p_de, case_de = apply_draws(plant, case_cfg, plant_cfg, cell_draws, unknown_draws, len(sweep))
    t0 = time.perf_counter()
    decoupled = run_reduced(p_de, case_de, np.repeat(np.array(sweep), n), n * len(sweep), bus.DECOUPLED)
    if log:
        log.info("decoupled reference: %d draws x %d fractions in one batch, %.1f s", n, len(sweep),
                 time.perf_counter() - t0)

    block = lambda arr, b: arr[b * n:(b + 1) * n]  # noqa: E731
    cols = {}
    for b, f in enumerate(sweep):
        for q in QUANTITIES:
            cols[f"shared.{_fkey(f)}.{q}"] = block(shared[q], b)
    sweep_peaks = np.stack([block(shared["t_b_peak_c"], b) for b in range(len(sweep))], axis=1)
    mech_sweep = [sweep.index(float(f)) for f in sorted(float(v) for v in mech["fresh_fractions"])]
    gain_peaks = np.stack([block(shared["t_b_peak_c"], len(sweep) + g) for g in range(len(pairs))], axis=1)
    dec_peaks = np.stack([block(decoupled["t_b_peak_c"], b) for b in range(len(sweep))], axis=1)
    cols["decoupled.t_b_peak_c"] = dec_peaks[:, mech_sweep].mean(axis=1)
    cols["decoupled.t_b_peak_spread_c"] = dec_peaks[:, mech_sweep].max(axis=1) - dec_peaks[:, mech_sweep].min(axis=1)
    cols["gain_study.t_b_peak_min_c"] = gain_peaks.min(axis=1)
    cols["gain_study.t_b_peak_max_c"] = gain_peaks.max(axis=1)
    cols["crossing_fresh_fraction"] = crossing_fractions(np.array(sweep)[mech_sweep], sweep_peaks[:, mech_sweep],
                                                         float(mech["battery_limit_c"]))
    # Paired differences (same draw): the reserve the fresh-air floor costs, which the draws
    # share much more tightly than the absolute peaks.
    low = float(min(unc["fresh_fractions"]))
    for f in unc["fresh_fractions"]:
        if float(f) != low:
            cols[f"reserve_lost.{_fkey(float(f))}_minus_{_fkey(low)}_k"] = (
                cols[f"shared.{_fkey(float(f))}.t_b_peak_c"] - cols[f"shared.{_fkey(low)}.t_b_peak_c"])
    cols["q_bus_w"] = block(shared["q_bus_mean_w"], 0)
    if settle is not None:  # over the mechanism sweep, as the mechanism stage records it
        cols["shared.t_op_settled_min_c"] = np.min([block(shared["t_op_settled_min_c"], b) for b in mech_sweep], axis=0)
        cols["shared.t_op_settled_max_c"] = np.max([block(shared["t_op_settled_max_c"], b) for b in mech_sweep], axis=0)
    cols["co2_compliance_fresh_fraction"] = np.full(
        n, compliance_fraction(p_sh.cabin, float(mech["co2_limit_ppm"])))
    draws = pd.DataFrame(cols)
    for k in CELL_NAMES:
        draws[f"cell.{k}"] = cell_draws[k]
    for name, (_, values) in unknown_draws.items():
        draws[f"unknown.{name}"] = values
    info = {"draws": n, "cell_redrawn": redrawn, "covariance": cov_kind, "sweep": sweep, "gain_pairs": len(pairs),
            "scenarios_shared": n * n_shared, "scenarios_decoupled": n * len(sweep)}
    return draws, info


def _fkey(f: float) -> str:
    return f"f{int(round(f * 100)):03d}"


def sensitivity(draws: pd.DataFrame, output: str) -> pd.Series:
    """Spearman rank correlation of every drawn input with ``output`` (which inputs set the band)."""
    if output not in draws:
        return pd.Series(dtype=float)
    inputs = [c for c in draws.columns if c.startswith(("cell.", "unknown."))]
    ranks = draws[inputs + [output]].rank()
    return ranks[inputs].corrwith(ranks[output]).sort_values(key=np.abs, ascending=False)


def unit_of(key: str) -> str:
    """Unit of a mechanism quantity from its name (units are in the names)."""
    for suffix, unit in (("_ppm", "ppm"), ("spread_c", "K"), ("_k", "K"), ("_c", "degC"), ("_w", "W")):
        if key.endswith(suffix):
            return unit
    return "1"


def band_table(draws: pd.DataFrame, fractions, limit_c: float) -> pd.DataFrame:
    """The ``uncertainty.csv`` table: per fraction and quantity the 2.5/50/97.5 % quantiles and
    the probability that the pack's peak exceeds ``limit_c`` (per fraction, on every row)."""
    rows = []
    for f in fractions:
        k = _fkey(float(f))
        prob = float((draws[f"shared.{k}.t_b_peak_c"] > limit_c).mean())
        for q in QUANTITIES:
            p = np.quantile(draws[f"shared.{k}.{q}"], QUANTILES)
            rows.append({"fresh_fraction": float(f), "quantity": q, "p2_5": p[0], "p50": p[1], "p97_5": p[2],
                         "prob_over_40c": prob})
    return pd.DataFrame(rows)[TABLE_COLUMNS]


def all_bands(draws: pd.DataFrame) -> pd.DataFrame:
    """Every mechanism quantity's band (``key`` without the ``mechanism.`` prefix); NaN draws
    (no crossing inside the sweep) are left out and counted."""
    rows = []
    for col in draws.columns:
        if col.startswith(("cell.", "unknown.")):
            continue
        v = draws[col].to_numpy(dtype=float)
        ok = np.isfinite(v)
        p = np.quantile(v[ok], QUANTILES) if ok.any() else [np.nan] * 3
        rows.append({"key": col, "p2_5": p[0], "p50": p[1], "p97_5": p[2], "share_defined": float(ok.mean())})
    return pd.DataFrame(rows)


def run_stage(params, input, output, log_path, rule="uncertainty"):
    with stage_logger("uncertainty", log_path) as log:
        cell = read_cell_params(input.cell)
        plant_cfg = params["plant"]
        # The mechanism's plant: the cabin loop holds the comfort set-point control.setpoints.t_op_set_c.
        plant = plant_params_from_config(plant_cfg, cell=cell, t_op_set_c=float(params["t_op_set_c"]))
        case_cfg, mech, unc = params["stress_case"], params["mechanism"], params["uncertainty"]
        limit_c = float(mech["battery_limit_c"])
        t0 = time.perf_counter()
        draws, info = monte_carlo(plant, plant_cfg, case_cfg, mech, unc, cell, int(params["seed"]), log,
                                  t_op_settling_s=params.get("t_op_settling_s"))
        log.info("%d draws in %.1f s; cell covariance: %s; %d cell draws redrawn (non-positive)", info["draws"],
                 time.perf_counter() - t0, info["covariance"], info["cell_redrawn"])
        if info["covariance"].startswith("none"):
            log.warning("cell file %s records no uncertainty: the bands cover the plant unknowns only", input.cell)
        log.info("Spearman rank correlation of the inputs with the f = 0.43 peak pack temperature:\n%s",
                 sensitivity(draws, "shared.f043.t_b_peak_c").to_string())
        table = band_table(draws, unc["fresh_fractions"], limit_c)
        bands = all_bands(draws)
        origin = ledger.combine_origins(cell.get("data_origin", "user"), "model")
        ledger.write_table_csv(output.table, table, origin)
        ledger.write_table_csv(output.bands, bands, origin)
        log.info("bands:\n%s", table.to_string(index=False))

        note = (f"95 % Monte Carlo band, {info['draws']} draws (seed {params['seed']}): cell (C, hA, R0) "
                f"~ normal({info['covariance']}), calibrated unknowns uniform in uncertainty.unknowns")
        numbers = []
        for r in bands.itertuples():
            extra = "" if r.share_defined == 1.0 else f"; defined in {r.share_defined:.1%} of the draws"
            numbers += [(f"mechanism.band.{r.key}.p2_5", None if np.isnan(r.p2_5) else float(r.p2_5), "", note + extra),
                        (f"mechanism.band.{r.key}.p97_5", None if np.isnan(r.p97_5) else float(r.p97_5), "",
                         note + extra)]
        numbers = [(k, v, unit_of(k.rsplit(".", 1)[0]), n_) for k, v, _, n_ in numbers]
        for f in unc["fresh_fractions"]:
            k = _fkey(float(f))
            numbers.append((f"mechanism.band.{k}.prob_over_40c",
                            float((draws[f"shared.{k}.t_b_peak_c"] > limit_c).mean()), "1",
                            f"share of {info['draws']} draws whose peak pack temperature exceeds {limit_c} C"))
        peaks = np.stack([draws[f"shared.{_fkey(float(f))}.t_b_peak_c"] for f in sorted(unc["fresh_fractions"])])
        numbers.append(("mechanism.band.share_draws_peak_increasing_in_f", float(np.all(np.diff(peaks, axis=0) > 0,
                                                                                     axis=0).mean()), "1",
                        f"share of draws whose peak rises strictly over f = {sorted(unc['fresh_fractions'])}"))
        numbers += [("mechanism.band.draws", info["draws"], "1"),
                    ("mechanism.band.cell_redrawn", info["cell_redrawn"], "1",
                     "cell draws with a non-positive C, hA or R0, redrawn"),
                    ("mechanism.band.cell_covariance_kind", info["covariance"], "")]
        records = ledger.make_records("uncertainty", rule, numbers, [input.cell],
                                      {"uncertainty": unc, "seed": params["seed"], "stress_case": case_cfg,
                                       "t_op_set_c": params["t_op_set_c"]},
                                      origin)
        ledger.write_stage_numbers(output.numbers, records)
        log.info("wrote %d ledger records (data_origin=%s)", len(records), origin)
