"""Mechanism experiment (paper Section 5.1): fresh-air sweep on the shared and the
decoupled plant, and the allocator-gain study at the compliant floor."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd

from .. import ledger
from ..logs import stage_logger
from . import bus, cabin, maps
from .cycles import stress_case_from_config
from .model import simulate
from .parameters import plant_params_from_config, read_cell_params
from .scenario import StressCase, disturbances, initial_state

SUMMARY_COLUMNS = ["plant", "fresh_fraction", "t_b_peak_c", "co2_peak_ppm", "q_cab_mean_w", "q_residual_mean_w",
                   "q_bat_mean_w"]


def run_case(params, case: StressCase, fresh_fractions, mode=bus.SHARED):
    """Simulate the stress case for each fresh fraction (one batch). Returns the trajectories."""
    f = np.asarray(fresh_fractions, dtype=float)
    batch = f.size
    t_amb, g_sol, power = disturbances(case, params.dt_s, batch)
    return simulate(params, initial_state(case, batch), case.compressor_command, f[None, :], t_amb, g_sol, power,
                    mode=mode)


def summarise(out, fresh_fractions, plant: str) -> pd.DataFrame:
    """Per-fraction peaks and drive-mean bus accounting [W] (residual = bus - cabin)."""
    return pd.DataFrame({
        "plant": plant,
        "fresh_fraction": np.asarray(fresh_fractions, dtype=float),
        "t_b_peak_c": out["t_b_c"].max(axis=0),
        "co2_peak_ppm": out["co2_ppm"].max(axis=0),
        "q_cab_mean_w": out["q_cab_w"].mean(axis=0),
        "q_residual_mean_w": np.maximum(0.0, out["q_bus_w"] - out["q_cab_w"]).mean(axis=0),
        "q_bat_mean_w": out["q_bat_w"].mean(axis=0),
    })[SUMMARY_COLUMNS]


def gain_study(params, case: StressCase, fresh_fraction: float, scales) -> pd.DataFrame:
    """Peak battery temperature at ``fresh_fraction`` for every (k_cab, k_bat) scale pair (one batch)."""
    pairs = list(itertools.product(scales, scales))
    k_cab = np.array([params.allocation.k_cab_w_per_k * a for a, _ in pairs])
    k_bat = np.array([params.allocation.k_bat_w_per_k * b for _, b in pairs])
    p = params.with_allocation(k_cab_w_per_k=k_cab, k_bat_w_per_k=k_bat)
    out = run_case(p, case, np.full(len(pairs), fresh_fraction))
    return pd.DataFrame({
        "k_cab_scale": [a for a, _ in pairs],
        "k_bat_scale": [b for _, b in pairs],
        "t_b_peak_c": out["t_b_c"].max(axis=0),
    })


def crossing_fraction(fresh_fractions, t_b_peak_c, limit_c: float):
    """Fresh fraction where the peak battery temperature first reaches ``limit_c`` (linear
    interpolation between sweep points), or None when the sweep never crosses."""
    f = np.asarray(fresh_fractions, dtype=float)
    t = np.asarray(t_b_peak_c, dtype=float)
    above = np.nonzero(t >= limit_c)[0]
    if above.size == 0:
        return None
    i = above[0]
    if i == 0:
        return float(f[0])
    return float(f[i - 1] + (limit_c - t[i - 1]) * (f[i] - f[i - 1]) / (t[i] - t[i - 1]))


def compliance_fraction(cabin_params, co2_limit_ppm: float) -> float:
    """Smallest fresh fraction whose steady CO2 is at the limit: ``G / (V_max (C_lim - C_out))``."""
    g = cabin.co2_generation_ppm_m3_per_s(cabin_params)
    return float(g / (cabin_params.fresh_air_max_m3_per_s * (co2_limit_ppm - cabin_params.outdoor_co2_ppm)))


def cooling_needed_for_peak_w(params, case: StressCase, t_b0_c: float, peak_c: float, fresh_fraction: float,
                              capacities_w=np.arange(0.0, 60001.0, 100.0)):
    """Smallest constant battery cooling [W] (chiller flat out for the whole drive, no cabin
    competition) that keeps the pack's peak at or below ``peak_c`` when it starts at
    ``t_b0_c``; None if even the largest capacity cannot. Used to test whether the paper's
    decoupled-reference peak is physically reachable."""
    caps = np.asarray(capacities_w, dtype=float)
    p = params.with_allocation(decoupled_battery_capacity_w=caps, t_bat_set_c=-1.0e6)
    c = StressCase(**{**case.__dict__, "t_b0_c": t_b0_c})
    peaks = run_case(p, c, np.full(caps.size, fresh_fraction), bus.DECOUPLED)["t_b_c"].max(axis=0)
    ok = np.nonzero(peaks <= peak_c)[0]
    return float(caps[ok[0]]) if ok.size else None


def _fkey(f: float) -> str:
    return f"f{int(round(f * 100)):03d}"


def run_stage(params, input, output, log_path, rule="mechanism"):
    """Snakemake entry point: sweep, gain study, traces and ledger records."""
    with stage_logger("mechanism", log_path) as log:
        # The cabin loop holds the controller's comfort set-point (control.setpoints.t_op_set_c).
        plant = plant_params_from_config(params["plant"], cell=read_cell_params(input.cell),
                                         t_op_set_c=float(params["t_op_set_c"]))
        # drive_cycles.duty_cycle: the paper's synthetic profile (default) or a real EPA cycle
        case = stress_case_from_config(params["stress_case"], params.get("drive_cycles") or {},
                                       float(params["plant"]["dt_s"]))
        mech = params["mechanism"]
        fractions = list(mech["fresh_fractions"])
        log.info("pack: C=%.0f J/K hA=%.2f W/K R0=%.4f Ohm (cell file %s, origin %s)",
                 plant.pack.heat_capacity_j_per_k, plant.pack.ha_w_per_k, plant.pack.r0_ohm,
                 plant.cell["path"], plant.cell["data_origin"])
        frames, traces, q_bus_mean_w = [], [], {}
        for mode in bus.MODES:
            out = run_case(plant, case, fractions, mode)
            q_bus_mean_w[mode] = float(np.mean(out["q_bus_w"][:, 0]))
            balance = np.abs(out["q_bus_w"] + (plant.allocation.decoupled_battery_capacity_w if mode == bus.DECOUPLED
                                               else 0.0) - out["q_cab_w"] - out["q_bat_w"] - out["q_unused_w"]).max()
            log.info("%s plant: max bus imbalance %.3e W over %d steps", mode, balance, out["q_bus_w"].shape[0])
            if balance > 1e-6:
                raise RuntimeError(f"{mode} plant: bus does not balance (max {balance} W)")
            frames.append(summarise(out, fractions, mode))
            if mode == bus.SHARED:
                # Comfort under the sweep's maximum cooling, after the pull-down (control.gates.settling_s).
                settle = int(round(float(params["t_op_settling_s"]) / plant.dt_s))
                t_op_settled_c = (float(out["t_op_c"][settle:].min()), float(out["t_op_c"][settle:].max()))
                log.info("shared plant, u_c = %.2f: T_op %.2f-%.2f C after %d s (set-point %.2f C)",
                         case.compressor_command, *t_op_settled_c, settle * plant.dt_s, plant.allocation.t_op_set_c)
            t_s = np.arange(out["t_b_c"].shape[0]) * plant.dt_s
            for j, f in enumerate(fractions):
                traces.append(pd.DataFrame({
                    "plant": mode, "fresh_fraction": f, "time_s": t_s[:-1],
                    "t_b_c": out["t_b_c"][:-1, j], "co2_ppm": out["co2_ppm"][:-1, j], "t_a_c": out["t_a_c"][:-1, j],
                    "t_op_c": out["t_op_c"][:-1, j], "q_bus_w": out["q_bus_w"][:, j], "q_cab_w": out["q_cab_w"][:, j],
                    "q_bat_w": out["q_bat_w"][:, j], "q_fresh_w": out["q_fresh_w"][:, j],
                }))
        summary = pd.concat(frames, ignore_index=True)
        gains = gain_study(plant, case, mech["gain_study_fresh_fraction"], mech["gain_scales"])
        origin = ledger.combine_origins(plant.cell.get("data_origin", "user"), "model")
        ledger.write_table_csv(output.summary, summary, origin)
        ledger.write_table_csv(output.gains, gains, origin)
        ledger.write_table_parquet(output.traces, pd.concat(traces, ignore_index=True), origin)
        log.info("summary:\n%s", summary.to_string(index=False))
        log.info("gain study:\n%s", gains.to_string(index=False))

        shared = summary[summary.plant == bus.SHARED].reset_index(drop=True)
        decoupled = summary[summary.plant == bus.DECOUPLED].reset_index(drop=True)
        numbers = []
        for row in shared.itertuples():
            k = _fkey(row.fresh_fraction)
            numbers += [
                (f"mechanism.shared.{k}.t_b_peak_c", float(row.t_b_peak_c), "degC"),
                (f"mechanism.shared.{k}.co2_peak_ppm", float(row.co2_peak_ppm), "ppm"),
                (f"mechanism.shared.{k}.q_cab_mean_w", float(row.q_cab_mean_w), "W"),
                (f"mechanism.shared.{k}.q_residual_mean_w", float(row.q_residual_mean_w), "W"),
                (f"mechanism.shared.{k}.q_bat_mean_w", float(row.q_bat_mean_w), "W"),
            ]
        spread = float(decoupled.t_b_peak_c.max() - decoupled.t_b_peak_c.min())
        numbers += [
            ("mechanism.decoupled.t_b_peak_c", float(decoupled.t_b_peak_c.mean()), "degC",
             "decoupled reference: battery on a dedicated chiller of "
             f"{plant.allocation.decoupled_battery_capacity_w:.0f} W, independent of the cabin, same initial state "
             f"and thermostat as the shared plant. The paper's 30.45 C is below this case's initial pack temperature "
             f"({case.t_b0_c:.2f} C), so no trajectory of the same case can peak there; see "
             "mechanism.decoupled.cooling_needed_for_published_peak_w for what a different case would need"),
            ("mechanism.decoupled.t_b_peak_spread_c", spread, "K", "max - min over the fresh-fraction sweep"),
            ("mechanism.gain_study.t_b_peak_min_c", float(gains.t_b_peak_c.min()), "degC"),
            ("mechanism.gain_study.t_b_peak_max_c", float(gains.t_b_peak_c.max()), "degC"),
            ("mechanism.gain_study.scale_min", float(min(mech["gain_scales"])), "1"),
            ("mechanism.gain_study.scale_max", float(max(mech["gain_scales"])), "1"),
            ("mechanism.crossing_fresh_fraction",
             crossing_fraction(shared.fresh_fraction, shared.t_b_peak_c, mech["battery_limit_c"]), "1"),
            ("mechanism.co2_compliance_fresh_fraction", compliance_fraction(plant.cabin, mech["co2_limit_ppm"]), "1"),
            ("mechanism.q_bus_w", q_bus_mean_w[bus.SHARED], "W"),
            ("mechanism.shared.t_op_settled_min_c", t_op_settled_c[0], "degC",
             f"lowest operative temperature over the sweep after the first {params['t_op_settling_s']:.0f} s; the cabin "
             f"loop holds T_op at the comfort set-point {plant.allocation.t_op_set_c:.1f} C (load-compensated air)"),
            ("mechanism.shared.t_op_settled_max_c", t_op_settled_c[1], "degC",
             f"highest operative temperature over the sweep after the first {params['t_op_settling_s']:.0f} s"),
        ]
        needed = cooling_needed_for_peak_w(plant, case, mech["decoupled_check_t_b0_c"],
                                           mech["decoupled_published_peak_c"], mech["gain_study_fresh_fraction"])
        numbers.append(("mechanism.decoupled.cooling_needed_for_published_peak_w", needed, "W",
                        f"constant battery cooling that holds the peak at {mech['decoupled_published_peak_c']} C from "
                        f"a {mech['decoupled_check_t_b0_c']} C start; compare the {q_bus_mean_w[bus.SHARED]:.0f} W bus"))
        log.info("decoupled check: %s W of constant battery cooling would hold %.2f C from %.2f C", needed,
                 mech["decoupled_published_peak_c"], mech["decoupled_check_t_b0_c"])
        # The stress case itself (paper Table 3), as the plant sees it.
        numbers += [
            ("stress.t_amb_c", case.t_amb_c, "degC"),
            ("stress.g_sol_w_per_m2", case.g_sol_w_per_m2, "W/m2"),
            ("stress.event_power_w", case.event_power_w, "W"),
            ("stress.event_duration_s", case.event_duration_s, "s"),
            ("stress.drive_duration_s", case.drive_duration_s, "s"),
            ("stress.p_max_w", float(maps.p_max_w(case.t_amb_c, plant.maps.t_amb_c, plant.maps.p_max_w)), "W"),
            ("stress.cop", float(maps.cop(case.t_amb_c, plant.maps.t_amb_c, plant.maps.cop)), "1"),
            ("stress.battery_limit_c", float(mech["battery_limit_c"]), "degC"),
            ("stress.co2_limit_ppm", float(mech["co2_limit_ppm"]), "ppm"),
            ("stress.mechanism_t_b0_c", case.t_b0_c, "degC"),
        ]
        records = ledger.make_records(
            stage="mechanism", rule=rule, numbers=numbers, inputs=[input.cell],
            params={"stress_case": params["stress_case"], "mechanism": mech, "t_op_set_c": params["t_op_set_c"],
                    "t_op_settling_s": params["t_op_settling_s"]}, data_origin=origin,
        )
        ledger.write_stage_numbers(output.numbers, records)
        log.info("wrote %d ledger records (data_origin=%s)", len(records), origin)
