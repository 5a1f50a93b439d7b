"""EnergyPlus cabin cross-check (paper Section 5.3, Table 2 row "EnergyPlus 25.2").

A car-cabin zone is hot-soaked at 45 C under 40 C ambient and 800 W/m2 solar, then
cooled by a capacity-limited ideal supply equal to the plant's cooling bus at that
ambient. The same protocol is run on the compact cabin of the plant (the equations of
:mod:`ventreserve.plant.cabin`, through :func:`ventreserve.plant.simulate` with the
battery idle). Both report the preconditioning time: from the start of the cool-down
until the cabin air first reaches the comfort target.

IDF / EPW generation lives in :mod:`.energyplus_idf`, the engine and its outputs in
:mod:`.energyplus_engine`, the figure in :mod:`.energyplus_figure`.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from .. import ledger
from ..logs import stage_logger
from ..plant import cabin, maps, plant_params_from_config, simulate
from ..plant.model import PlantState
from ..plant.parameters import read_cell_params
from . import energyplus_engine as engine
from . import energyplus_idf as idf

STAGE = "energyplus"
TRACE_COLUMNS = ["model", "case", "time_s", "t_air_c", "t_op_c", "t_mrt_c", "q_cool_w"]
# Tolerance on the engine's cabin air temperature at the end of the soak [K].
SOAK_TOLERANCE_K = 0.2


# ------------------------------------------------------------------- protocol
def bus_capacity_w(plant, t_amb_c: float, u_c: float = 1.0) -> float:
    """Thermal capacity of the plant's cooling bus [W] at ambient ``t_amb_c`` (paper Eq. 1)."""
    m = plant.maps
    return float(maps.bus_capacity_w(u_c, maps.cop(t_amb_c, m.t_amb_c, m.cop), maps.p_max_w(t_amb_c, m.t_amb_c,
                                                                                             m.p_max_w)))


def comfort_target_c(plant, ep_cfg: dict) -> float:
    """Cabin air temperature [C] that ends preconditioning: set-point plus the comfort band."""
    return float(plant.allocation.t_cab_set_c) + float(ep_cfg["comfort_band_k"])


def air_capacity_multiplier(plant, ep_cfg: dict) -> float:
    """EnergyPlus zone-air capacity multiplier that gives its air node the compact air node's
    heat capacity (``plant.cabin.heat_capacity_j_per_k`` over the bare air ``rho c_p V``), or
    the configured number."""
    value = ep_cfg["air_capacity_multiplier"]
    if value == "compact":
        c = plant.cabin
        return float(c.heat_capacity_j_per_k / (c.air_density_kg_per_m3 * c.air_cp_j_per_kg_k * c.volume_m3))
    return float(value)


def protocol_from_config(plant, ep_cfg: dict, stress_cfg: dict, multiplier: float | None = None) -> idf.Protocol:
    t_amb_c = float(stress_cfg["t_amb_c"])
    return idf.Protocol(
        month=int(ep_cfg["month"]), day=int(ep_cfg["day"]),
        soak_start_s=float(ep_cfg["soak_start_hour"]) * 3600.0,
        cooldown_start_s=float(ep_cfg["cooldown_start_hour"]) * 3600.0,
        cooldown_duration_s=float(ep_cfg["cooldown_duration_s"]),
        soak_c=float(ep_cfg["hot_soak_c"]),
        setpoint_c=float(plant.allocation.t_cab_set_c),
        t_amb_c=t_amb_c, g_sol_w_per_m2=float(stress_cfg["g_sol_w_per_m2"]),
        capacity_w=bus_capacity_w(plant, t_amb_c),
        fresh_air_m3_per_s=float(ep_cfg["fresh_fraction"]) * float(plant.cabin.fresh_air_max_m3_per_s),
        timesteps_per_hour=int(ep_cfg["timesteps_per_hour"]),
        air_capacity_multiplier=air_capacity_multiplier(plant, ep_cfg) if multiplier is None else float(multiplier),
    )


def cabin_geometry(plant, ep_cfg: dict) -> idf.CabinGeometry:
    return idf.CabinGeometry.for_volume(float(plant.cabin.volume_m3), **{k: float(v) for k, v in
                                                                         ep_cfg["geometry"].items()})


# ------------------------------------------------------------- time to target
def precondition_time_s(time_s, temp_c, target_c: float):
    """First time [s] the falling trace ``temp_c`` reaches ``target_c`` (linear interpolation
    between samples), or None when it never does. ``time_s`` must increase."""
    t = np.asarray(time_s, dtype=float)
    y = np.asarray(temp_c, dtype=float)
    if t.size == 0:
        return None
    if y[0] <= target_c:
        return float(t[0])
    below = np.nonzero(y <= target_c)[0]
    if below.size == 0:
        return None
    i = below[0]
    return float(t[i - 1] + (y[i - 1] - target_c) * (t[i] - t[i - 1]) / (y[i - 1] - y[i]))


# ------------------------------------------------------------- compact model
def trim_soak_equilibrium_c(plant, t_air_c: float, t_amb_c: float, g_sol_w_per_m2: float) -> float:
    """Trim temperature [C] at which the plant's trim node is steady with the air held at
    ``t_air_c`` (its derivative is linear in T_tr, so one secant step is exact)."""
    c = plant.cabin
    f0 = float(cabin.trim_derivative_c_per_s(c, t_air_c, t_air_c, t_amb_c, g_sol_w_per_m2))
    f1 = float(cabin.trim_derivative_c_per_s(c, t_air_c + 1.0, t_air_c, t_amb_c, g_sol_w_per_m2))
    return t_air_c - f0 / (f1 - f0)


def compact_cooldown(plant, proto: idf.Protocol, fresh_fraction: float, t_b0_c: float) -> pd.DataFrame:
    """The compact cabin through the same soak and cool-down: air starts at the soak
    temperature, trim at its soak equilibrium; compressor flat out (the bus of the protocol),
    battery idle (no traction power), no occupants (parked preconditioning)."""
    p = plant.with_cabin(occupants=0.0)
    steps = int(round(proto.cooldown_duration_s / p.dt_s))
    t_tr0 = trim_soak_equilibrium_c(p, proto.soak_c, proto.t_amb_c, proto.g_sol_w_per_m2)
    x0 = PlantState.full(1, proto.soak_c, t_tr0, p.cabin.outdoor_co2_ppm, t_b0_c)
    shape = (steps, 1)
    out = simulate(p, x0, np.ones(shape), np.full(shape, fresh_fraction), np.full(shape, proto.t_amb_c),
                   np.full(shape, proto.g_sol_w_per_m2), np.zeros(shape))
    q_bus = float(out["q_bus_w"][0, 0])
    if abs(q_bus - proto.capacity_w) > 1e-6 * max(1.0, proto.capacity_w):
        raise RuntimeError(f"compact bus {q_bus} W differs from the protocol capacity {proto.capacity_w} W")
    q_cab = np.append(out["q_cab_w"][:, 0], np.nan)  # flows are per step; states have one more sample
    return pd.DataFrame({
        "model": "compact", "case": "compact", "time_s": np.arange(steps + 1) * p.dt_s,
        "t_air_c": out["t_a_c"][:, 0], "t_op_c": out["t_op_c"][:, 0], "t_mrt_c": out["t_tr_c"][:, 0],
        "q_cool_w": q_cab,
    })[TRACE_COLUMNS]


# ------------------------------------------------------------- EnergyPlus side
def energyplus_cooldown(sql_path, proto: idf.Protocol, case: str = "energyplus") -> pd.DataFrame:
    """The engine's zone temperatures over the cool-down window, time from its start [s]."""
    df = engine.read_variables(sql_path)
    z, h = idf.ZONE.upper(), idf.IDEAL_LOADS.upper()
    need = [f"{z}:Zone Mean Air Temperature", f"{z}:Zone Operative Temperature", f"{z}:Zone Mean Radiant Temperature",
            f"{h}:Zone Ideal Loads Supply Air Total Cooling Rate"]
    missing = [c for c in need if c not in df.columns]
    if missing:
        raise ValueError(f"{sql_path}: engine output lacks {missing}; has {list(df.columns)}")
    w = df[(df.index >= proto.cooldown_start_s - 1e-6) & (df.index <= proto.cooldown_end_s + 1e-6)]
    if w.empty or abs(w.index[0] - proto.cooldown_start_s) > 1e-6:
        raise ValueError(f"{sql_path}: no timestep ending at the cool-down start ({proto.cooldown_start_s} s)")
    q = w[need[3]].to_numpy(dtype=float, copy=True)
    q[0] = np.nan  # the sample at t = 0 is the end of the last soak step, not cool-down cooling
    return pd.DataFrame({
        "model": "energyplus", "case": case, "time_s": w.index.to_numpy(dtype=float) - proto.cooldown_start_s,
        "t_air_c": w[need[0]].to_numpy(dtype=float), "t_op_c": w[need[1]].to_numpy(dtype=float),
        "t_mrt_c": w[need[2]].to_numpy(dtype=float), "q_cool_w": q,
    })[TRACE_COLUMNS]


def site_forcing(sql_path, proto: idf.Protocol) -> dict:
    """Mean ambient [C] and global horizontal irradiance [W/m2] the engine applied during the cool-down."""
    df = engine.read_variables(sql_path)
    w = df[(df.index > proto.cooldown_start_s) & (df.index <= proto.cooldown_end_s + 1e-6)]
    alt = np.radians(w["SITE:Site Solar Altitude Angle"].to_numpy(dtype=float))
    ghi = (w["SITE:Site Direct Solar Radiation Rate per Area"].to_numpy(dtype=float) * np.sin(alt)
           + w["SITE:Site Diffuse Solar Radiation Rate per Area"].to_numpy(dtype=float))
    return {"t_amb_mean_c": float(w["SITE:Site Outdoor Air Drybulb Temperature"].mean()),
            "g_sol_mean_w_per_m2": float(ghi.mean()), "g_sol_min_w_per_m2": float(ghi.min()),
            "g_sol_max_w_per_m2": float(ghi.max())}


def soak_hvac(sql_path, proto: idf.Protocol) -> dict:
    """Ideal-loads heating and cooling [W] while the scaled sun soaks the cabin at the soak
    temperature (from the soak start to the cool-down start): heating 0 means the sun alone
    keeps the cabin at or above the soak temperature and the cooling holds it there."""
    df = engine.read_variables(sql_path)
    w = df[(df.index > proto.soak_start_s) & (df.index <= proto.cooldown_start_s + 1e-6)]
    h = idf.IDEAL_LOADS.upper()
    return {"heating_max_w": float(w[f"{h}:Zone Ideal Loads Supply Air Sensible Heating Rate"].max()),
            "cooling_mean_w": float(w[f"{h}:Zone Ideal Loads Supply Air Total Cooling Rate"].mean())}


def write_inputs(run_dir, plant, ep_cfg: dict, proto: idf.Protocol) -> dict:
    """Write ``in.idf`` and ``in.epw`` into ``run_dir``; return their paths and the weather changes."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    idf_path, epw_path = run_dir / "in.idf", run_dir / "in.epw"
    ledger.atomic_write_text(idf_path, idf.build_idf(cabin_geometry(plant, ep_cfg), ep_cfg, proto))
    weather = idf.write_epw(idf.bundled_weather_file(ep_cfg["weather_file"]), epw_path, proto)
    return {"idf": idf_path, "epw": epw_path, "weather": weather}


def run_case(run_dir, plant, ep_cfg: dict, proto: idf.Protocol, case: str = "energyplus"):
    """Generate the inputs, run the engine, check it and return ``(run, trace, inputs)``."""
    inputs = write_inputs(run_dir, plant, ep_cfg, proto)
    run = engine.run_energyplus(inputs["idf"], inputs["epw"], Path(run_dir) / "output")
    engine.check_run(run, max_warnings=int(ep_cfg["max_warnings"]))
    trace = energyplus_cooldown(run.sql_path, proto, case)
    t0 = float(trace.t_air_c.iloc[0])
    if abs(t0 - proto.soak_c) > SOAK_TOLERANCE_K:
        raise RuntimeError(f"EnergyPlus ({case}) cabin air is {t0:.2f} C at the end of the soak, not the hot-soak "
                           f"{proto.soak_c} C (the soak thermostat could not hold it; see {run.out_dir})")
    return run, trace, inputs


def compare(ep_trace: pd.DataFrame, compact_trace: pd.DataFrame, target_c: float) -> dict:
    """Preconditioning times [s] of both models and their ratio (EnergyPlus over compact)."""
    t_ep = precondition_time_s(ep_trace.time_s, ep_trace.t_air_c, target_c)
    t_cm = precondition_time_s(compact_trace.time_s, compact_trace.t_air_c, target_c)
    ratio = t_ep / t_cm if (t_ep is not None and t_cm) else None
    return {"precondition_time_s": t_ep, "compact_precondition_time_s": t_cm, "precondition_time_ratio": ratio}


# ------------------------------------------------------------------ the stage
def run_stage(params, input, output, log_path, rule="energyplus_crosscheck"):
    """Snakemake entry point: both models, the comparison, traces, JSON and ledger records."""
    with stage_logger(STAGE, log_path) as log:
        ep_cfg, stress_cfg = params["energyplus"], params["stress_case"]
        # The cell file is the rule's input (the P42A fit in the workflow), not re-read from config.
        plant = plant_params_from_config(params["plant"], cell=read_cell_params(input.cell))
        proto = protocol_from_config(plant, ep_cfg, stress_cfg)
        target_c = comfort_target_c(plant, ep_cfg)
        geom = cabin_geometry(plant, ep_cfg)
        envelope = idf.envelope_summary(geom, ep_cfg)
        log.info("cabin: %.3f m3, width %.3f m, glazing %.2f m2, nominal UA %.1f W/K; bus %.0f W at %.1f C; "
                 "air capacity multiplier %.2f", envelope["volume_m3"], geom.width_m, envelope["glazing_area_m2"],
                 envelope["ua_total_w_per_k"], proto.capacity_w, proto.t_amb_c, proto.air_capacity_multiplier)

        run_root = Path(output.run_dir)
        run, ep_trace, inputs = run_case(run_root / "paper_case", plant, ep_cfg, proto)
        err = run.err
        log.info("EnergyPlus %s (%s): %d warnings, %d severe, %d fatal", err.version, err.build, err.warnings,
                 err.severe, err.fatal)
        traces = [ep_trace]
        bare = None
        if ep_cfg["bare_air_sensitivity"] and proto.air_capacity_multiplier != 1.0:
            bare_proto = protocol_from_config(plant, ep_cfg, stress_cfg, multiplier=1.0)
            bare_run, bare_trace, _ = run_case(run_root / "bare_air", plant, ep_cfg, bare_proto, case="energyplus_bare_air")
            traces.append(bare_trace)
            bare = {"precondition_time_s": precondition_time_s(bare_trace.time_s, bare_trace.t_air_c, target_c),
                    "warnings": bare_run.err.warnings, "severe": bare_run.err.severe, "fatal": bare_run.err.fatal}
        compact = compact_cooldown(plant, proto, float(ep_cfg["fresh_fraction"]), float(stress_cfg["t_b0_c"]))
        traces.append(compact)
        result = compare(ep_trace, compact, target_c)
        if result["precondition_time_s"] is None or result["compact_precondition_time_s"] is None:
            raise RuntimeError(
                f"comfort target {target_c} C not reached within {proto.cooldown_duration_s:.0f} s: EnergyPlus min "
                f"{ep_trace.t_air_c.min():.2f} C, compact min {compact.t_air_c.min():.2f} C "
                f"(bus {proto.capacity_w:.0f} W); lengthen energyplus.cooldown_duration_s or check the capacity")
        forcing = site_forcing(run.sql_path, proto)
        engine_geom = engine.read_zone_geometry(run.sql_path, idf.ZONE)
        engine_ua = engine.read_envelope_ua(run.sql_path)
        sql_version = engine.read_sql_version(run.sql_path)
        if sql_version != err.version:
            raise RuntimeError(f"EnergyPlus version differs between the .err ({err.version}) and SQLite ({sql_version})")
        log.info("preconditioning to %.1f C: EnergyPlus %.0f s, compact %.0f s, ratio %.3f; applied forcing %s",
                 target_c, result["precondition_time_s"], result["compact_precondition_time_s"],
                 result["precondition_time_ratio"], forcing)

        summary = {
            "energyplus_version": err.version,
            "warnings": err.warnings, "severe": err.severe, "fatal": err.fatal,
            **result,
            "comfort_target_c": target_c, "hot_soak_c": proto.soak_c,
            "t_amb_c": proto.t_amb_c, "g_sol_w_per_m2": proto.g_sol_w_per_m2,
            "cooling_capacity_w": proto.capacity_w, "air_capacity_multiplier": proto.air_capacity_multiplier,
            "fresh_fraction": float(ep_cfg["fresh_fraction"]),
            "engine_build": err.build,
            "engine_zone": engine_geom, "engine_envelope": engine_ua, "generated_envelope": envelope,
            "compact_ua_w_per_k": float(plant.cabin.ua_w_per_k + plant.cabin.h_trim_amb_w_per_k),
            "applied_forcing": forcing,
            "soak_hvac": soak_hvac(run.sql_path, proto),
            "end_of_cooldown": {
                "energyplus_t_op_c": float(ep_trace.t_op_c.iloc[-1]),
                "compact_t_op_c": float(compact.t_op_c.iloc[-1]),
                "energyplus_q_cool_w": float(ep_trace.q_cool_w.iloc[-1]),
                "compact_q_cool_w": float(compact.q_cool_w.iloc[-2]),
            },
            "energyplus_q_cool_max_w": float(np.nanmax(ep_trace.q_cool_w)),
            "bare_air": bare,
            "weather": {k: v for k, v in inputs["weather"].items()},
            "run_dir": str(run.out_dir),
        }
        ledger.write_json(output.json, summary)
        ledger.write_table_csv(output.traces, pd.concat(traces, ignore_index=True), "model")

        note_ratio = "EnergyPlus preconditioning time over the compact cabin model's, same soak, forcing and bus"
        numbers = [
            ("energyplus.version", err.version, "", "engine version from the run's own .err (and SQLite)"),
            ("energyplus.warnings", err.warnings, "count", "paper case .err, incl. end-of-run warnings"),
            ("energyplus.severe", err.severe, "count"),
            ("energyplus.fatal", err.fatal, "count"),
            ("energyplus.hot_soak_c", proto.soak_c, "degC", "cabin air held at this temperature until cool-down"),
            ("energyplus.precondition_time_s", result["precondition_time_s"], "s",
             f"cool-down start to cabin air <= {target_c:.1f} C in EnergyPlus"),
            ("energyplus.compact_precondition_time_s", result["compact_precondition_time_s"], "s",
             f"cool-down start to cabin air <= {target_c:.1f} C in the compact cabin model"),
            ("energyplus.precondition_time_ratio", result["precondition_time_ratio"], "1", note_ratio),
            ("energyplus.comfort_target_c", target_c, "degC"),
            ("energyplus.cooling_capacity_w", proto.capacity_w, "W", "plant bus at the stress ambient, u_c = 1"),
            ("energyplus.t_amb_c", forcing["t_amb_mean_c"], "degC", "engine's applied ambient, cool-down mean"),
            ("energyplus.g_sol_mean_w_per_m2", forcing["g_sol_mean_w_per_m2"], "W/m2",
             "engine's applied global horizontal irradiance, cool-down mean"),
            ("energyplus.zone_volume_m3", engine_geom["volume_m3"], "m3", "engine's computed zone volume"),
            ("energyplus.envelope_ua_w_per_k", engine_ua["ua_total_w_per_k"], "W/K",
             "engine's Envelope Summary: U-factor with film times area, opaque + glass"),
            ("energyplus.glazing_area_m2", engine_ua["glazing_area_m2"], "m2"),
        ]
        if bare is not None:
            numbers.append(("energyplus.bare_air.precondition_time_s", bare["precondition_time_s"], "s",
                            "sensitivity: zone air without the fast interior mass multiplier"))
        # Hashed inputs: what determines the run (cell file, generated IDF and EPW). The engine's
        # eplusout.err is an output: its bytes carry the run date and elapsed time, so hashing it
        # would change every record's provenance on each run. What it holds that matters is in
        # records of its own (version, warning, severe and fatal counts) and, for the engine's
        # identity, its build in the params below.
        inputs_for_hash = [input.cell, inputs["idf"], inputs["epw"]]
        record_params = {"energyplus": ep_cfg, "stress_case": {k: stress_cfg[k] for k in ("t_amb_c", "g_sol_w_per_m2")},
                         "cabin": json.loads(json.dumps(plant.cabin.__dict__, default=float)),
                         "t_cab_set_c": plant.allocation.t_cab_set_c,
                         "engine": {"version": err.version, "build": err.build}}
        records = ledger.make_records(STAGE, rule, numbers, inputs=inputs_for_hash, params=record_params,
                                      data_origin="model")
        ledger.write_stage_numbers(output.numbers, records)
        return summary
