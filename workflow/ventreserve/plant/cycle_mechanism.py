"""The Section 5.1 mechanism (shared plant, fresh-air sweep) under real drive cycles.

Each EPA cycle (UDDS, HWFET) is run twice: the cycle alone (a real, milder drive: neither
has a segment near the paper's 150 kW) and the cycle with the paper's event laid over it
(the same stress, the rest of the drive real instead of a flat 20 kW cruise). The synthetic
duty cycle is the reference row. Everything else is the stress case of the mechanism stage.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import ledger
from ..logs import stage_logger
from . import bus
from .cycles import CYCLES, SYNTHETIC, case_with_profile, cycle_profile, with_event_w
from .mechanism import _fkey, crossing_fraction, run_case
from .parameters import plant_params_from_config, read_cell_params
from .scenario import StressCase, duty_cycle_power_w

COLUMNS = ["cycle", "event", "fresh_fraction", "t_b_peak_c", "t_b_rise_k", "co2_peak_ppm", "q_cab_mean_w",
           "q_residual_mean_w", "q_bat_mean_w", "q_gen_mean_w", "traction_energy_kwh", "traction_power_rms_w",
           "traction_power_max_w", "distance_km", "crosses_limit"]


def variants(case: StressCase, dt_s: float, drive_cfg: dict) -> list[dict]:
    """The traction profiles to compare: synthetic, and each cycle alone / with the event."""
    synthetic = duty_cycle_power_w(case, dt_s)
    out = [{"cycle": SYNTHETIC, "event": True, "power_step_w": synthetic,
            "traction_energy_kwh": float(synthetic.sum() * dt_s / 3.6e6), "distance_km": float("nan")}]
    for name in CYCLES:
        prof = cycle_profile(name, case, dt_s, drive_cfg)
        for event in (False, True):
            power = with_event_w(case, dt_s, prof.power_step_w) if event else prof.power_step_w
            # Net energy of the 1 s trace, the event window replaced by the event power.
            t_1s = prof.trace.time_s[:-1]
            in_event = (t_1s >= case.event_start_s) & (t_1s < case.event_start_s + case.event_duration_s)
            p_1s = np.where(in_event, case.event_power_w, prof.power_1s_w) if event else prof.power_1s_w
            energy = float(np.sum(p_1s * np.diff(prof.trace.time_s)) / 3.6e6)
            out.append({"cycle": f"{name}_event" if event else name, "event": event, "power_step_w": power,
                        "traction_energy_kwh": energy, "distance_km": prof.distance_km})
    return out


def run(plant, case: StressCase, fractions, drive_cfg: dict, limit_c: float) -> pd.DataFrame:
    frames = []
    for v in variants(case, plant.dt_s, drive_cfg):
        c = case_with_profile(case, v["power_step_w"])
        out = run_case(plant, c, fractions, bus.SHARED)
        p = np.asarray(v["power_step_w"])
        frames.append(pd.DataFrame({
            "cycle": v["cycle"], "event": v["event"], "fresh_fraction": np.asarray(fractions, dtype=float),
            "t_b_peak_c": out["t_b_c"].max(axis=0), "t_b_rise_k": out["t_b_c"].max(axis=0) - case.t_b0_c,
            "co2_peak_ppm": out["co2_ppm"].max(axis=0), "q_cab_mean_w": out["q_cab_w"].mean(axis=0),
            "q_residual_mean_w": np.maximum(0.0, out["q_bus_w"] - out["q_cab_w"]).mean(axis=0),
            "q_bat_mean_w": out["q_bat_w"].mean(axis=0), "q_gen_mean_w": out["q_gen_w"].mean(axis=0),
            "traction_energy_kwh": v["traction_energy_kwh"], "traction_power_rms_w": float(np.sqrt(np.mean(p ** 2))),
            "traction_power_max_w": float(p.max()), "distance_km": v["distance_km"],
            "crosses_limit": out["t_b_c"].max(axis=0) >= limit_c,
        }))
    return pd.concat(frames, ignore_index=True)[COLUMNS]


def run_stage(params, input, output, log_path, rule="mechanism_cycles"):
    """Snakemake entry point: results/mechanism/cycles.csv and its ledger records."""
    with stage_logger("mechanism_cycles", log_path) as log:
        # the paper's plant: the cabin loop holds the comfort set-point (control.setpoints.t_op_set_c)
        plant = plant_params_from_config(params["plant"], cell=read_cell_params(input.cell),
                                         t_op_set_c=float(params["t_op_set_c"]))
        case = StressCase.from_config(params["stress_case"])
        mech, drive_cfg = params["mechanism"], params["drive_cycles"]
        fractions = list(mech["fresh_fractions"])
        table = run(plant, case, fractions, drive_cfg, mech["battery_limit_c"])
        origin = ledger.combine_origins(plant.cell.get("data_origin", "user"), "model")
        ledger.write_table_csv(output.csv, table, origin)
        log.info("mechanism under drive cycles:\n%s", table.to_string(index=False))
        numbers = []
        for name, rows in table[table.cycle != SYNTHETIC].groupby("cycle", sort=False):
            first = rows.iloc[0]
            numbers += [
                (f"mechanism.cycle.{name}.traction_energy_kwh", float(first.traction_energy_kwh), "kWh",
                 "net battery traction energy over the drive (regen subtracted)"),
                (f"mechanism.cycle.{name}.traction_power_rms_w", float(first.traction_power_rms_w), "W",
                 "root-mean-square plant-step traction power (sets the Joule heat)"),
                (f"mechanism.cycle.{name}.crossing_fresh_fraction",
                 crossing_fraction(rows.fresh_fraction, rows.t_b_peak_c, mech["battery_limit_c"]), "1",
                 "None: the pack stays below the limit over the whole sweep"),
            ]
            for row in rows.itertuples():
                k = _fkey(row.fresh_fraction)
                numbers += [
                    (f"mechanism.cycle.{name}.{k}.t_b_peak_c", float(row.t_b_peak_c), "degC"),
                    (f"mechanism.cycle.{name}.{k}.co2_peak_ppm", float(row.co2_peak_ppm), "ppm"),
                    (f"mechanism.cycle.{name}.{k}.q_bat_mean_w", float(row.q_bat_mean_w), "W"),
                    (f"mechanism.cycle.{name}.{k}.q_cab_mean_w", float(row.q_cab_mean_w), "W"),
                ]
        records = ledger.make_records(
            stage="mechanism_cycles", rule=rule, numbers=numbers, inputs=[input.cell],
            params={"stress_case": params["stress_case"], "mechanism": mech, "drive_cycles": drive_cfg},
            data_origin=origin)
        ledger.write_stage_numbers(output.numbers, records)
        log.info("wrote %d ledger records (data_origin=%s)", len(records), origin)
