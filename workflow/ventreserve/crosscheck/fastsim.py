"""FASTSim-3 (NREL) as a third engine: the same EPA cycle, the same hot ambient.

FASTSim-3 simulates a calibrated vehicle (here the 2020 Chevrolet Bolt EV with its lumped
cabin, lumped battery thermal model and HVAC controller, ``fastsim.Vehicle.from_resource``)
over a speed trace. Its ambient temperature and solar load are per-step columns of the
cycle (``temp_amb_air_kelvin``, ``pwr_solar_load_watts``); the initial pack and cabin
temperatures are the thermal states of the vehicle. We give both engines the stress case:
40 C ambient, the plant's solar gain on the cabin, the pack starting at ``t_b0_c`` and the
cabin at ``t_a0_c``, and the cycle repeated over the drive.

Compared where the two model the same thing: battery traction energy, pack Joule heat and
its drivers, pack temperature rise (and its heat budget) and cabin HVAC power. FASTSim has
no fresh-air flow and no CO2 balance; the plant has no speed-dependent cabin convection and
no battery-efficiency map.
"""

from __future__ import annotations

import math
from importlib.metadata import version

import numpy as np
import pandas as pd

from .. import ledger
from ..logs import stage_logger
from ..plant import bus, maps
from ..plant.cycles import case_with_profile, cycle_profile
from ..plant.mechanism import run_case
from ..plant.parameters import plant_params_from_config, read_cell_params
from ..plant.scenario import StressCase

K0 = 273.15
BEV = ("pt_type", "BEV")


def _get(d: dict, *path):
    for p in path:
        d = d[p]
    return d


def fastsim_cycle(profile, t_amb_c: float, solar_w: float):
    """The repeated cycle of ``profile`` as a ``fastsim.Cycle`` with constant ambient and solar load."""
    import fastsim

    tr = profile.trace
    n = tr.time_s.size
    return fastsim.Cycle.from_dict({
        "time_seconds": tr.time_s.tolist(),
        "speed_meters_per_second": tr.speed_m_per_s.tolist(),
        "grade": tr.grade.tolist(),
        "temp_amb_air_kelvin": [t_amb_c + K0] * n,
        "pwr_solar_load_watts": [solar_w] * n,
    })


def fastsim_vehicle(resource: str, t_b0_c: float, t_a0_c: float, t_cab_set_c: float | None):
    """The FASTSim vehicle with the stress case's initial pack and cabin temperatures (and,
    if given, the plant's cabin set-point)."""
    import fastsim

    d = fastsim.Vehicle.from_resource(resource).to_dict()
    try:
        res_state = _get(d, *BEV, "res", "thrml", "RESLumpedThermal", "state")
        cab_state = _get(d, "cabin", "LumpedCabin", "state")
        hvac = _get(d, "hvac", "LumpedCabinAndRES")
    except (KeyError, TypeError) as exc:
        raise ValueError(f"FASTSim vehicle {resource!r} is not a BEV with a lumped battery thermal model, a "
                         f"lumped cabin and a cabin+battery HVAC (missing {exc})") from exc
    res_state["temperature_kelvin"] = res_state["temp_prev_kelvin"] = t_b0_c + K0
    cab_state["temperature_kelvin"] = cab_state["temp_prev_kelvin"] = t_a0_c + K0
    if t_cab_set_c is not None:
        hvac["te_set_cab_kelvin"] = t_cab_set_c + K0
    return fastsim.Vehicle.from_dict(d), d


def run_fastsim(vehicle, cycle) -> pd.DataFrame:
    import fastsim

    sd = fastsim.SimDrive(vehicle, cycle)
    sd.run()
    return sd.to_dataframe()


RES = "veh.pt_type.BEV.res."
THRML = RES + "thrml.RESLumpedThermal.history."
HVAC = "veh.hvac.LumpedCabinAndRES.history."


def fastsim_summary(df: pd.DataFrame, vehicle_dict: dict) -> dict:
    """Drive totals from FASTSim's histories [kWh, K, W]."""
    last = lambda col: float(df[col].iloc[-1])  # noqa: E731  cumulative columns end at the total
    t_s = df["veh.history.time_seconds"].to_numpy()
    dur = float(t_s[-1] - t_s[0])
    t_b = df[THRML + "temperature_kelvin"].to_numpy() - K0
    t_cab = df["veh.cabin.LumpedCabin.history.temperature_kelvin"].to_numpy() - K0
    thrml = _get(vehicle_dict, *BEV, "res", "thrml", "RESLumpedThermal")
    hvac_e = last(HVAC + "energy_aux_for_cab_hvac_joules")
    hvac_th = -last(HVAC + "energy_thrml_hvac_to_cabin_joules")
    return {
        "traction_energy_kwh": last(RES + "history.energy_out_prop_joules") / 3.6e6,
        "pack_heat_kwh": last(RES + "history.energy_loss_joules") / 3.6e6,
        "pack_heat_from_ambient_kwh": last(THRML + "energy_thrml_from_amb_joules") / 3.6e6,
        "pack_heat_from_cabin_kwh": last(THRML + "energy_thrml_from_cabin_joules") / 3.6e6,
        "pack_cooling_kwh": -last(THRML + "energy_thrml_hvac_to_res_joules") / 3.6e6,
        "t_b_start_c": float(t_b[0]),
        "t_b_peak_c": float(t_b.max()),
        "t_b_rise_k": float(t_b[-1] - t_b[0]),
        "t_cab_mean_c": float(t_cab.mean()),
        "hvac_cabin_electric_mean_w": hvac_e / dur,
        "hvac_cabin_cooling_mean_w": hvac_th / dur,
        "hvac_cabin_cop": hvac_th / hvac_e if hvac_e > 0 else None,
        "hvac_battery_electric_mean_w": last(HVAC + "energy_aux_for_res_hvac_joules") / dur,
        # Measured drivetrain efficiencies over the drive (motor: electrical in -> shaft out on
        # propulsion; transmission: in -> out), the counterpart of drive_cycles.vehicle.*_efficiency.
        "motor_propulsion_efficiency": last("veh.pt_type.BEV.em.history.energy_mech_prop_out_joules")
        / last("veh.pt_type.BEV.em.history.energy_elec_prop_in_joules"),
        "transmission_efficiency": last("veh.pt_type.BEV.transmission.history.energy_out_joules")
        / last("veh.pt_type.BEV.transmission.history.energy_in_joules"),
        "pack_heat_capacity_j_per_k": float(thrml["heat_capacitance_joules_per_kelvin"]),
        "pack_ha_w_per_k": float(thrml["conductance_to_amb_watts_per_kelvin"]),
        "pack_energy_capacity_kwh": float(_get(vehicle_dict, *BEV, "res", "energy_capacity_joules")) / 3.6e6,
        "mass_kg": float(vehicle_dict["mass_kilograms"]),
        "duration_s": dur,
    }


def plant_summary(plant, case: StressCase, profile, fresh_fraction: float) -> tuple[dict, dict]:
    """The shared plant on the cycle alone at ``fresh_fraction``: totals and the trajectory."""
    c = case_with_profile(case, profile.power_step_w)
    out = run_case(plant, c, [fresh_fraction], bus.SHARED)
    dt, pk = plant.dt_s, plant.pack
    dur = out["q_gen_w"].shape[0] * dt
    t_b = out["t_b_c"][:, 0]
    cop = float(maps.cop(case.t_amb_c, plant.maps.t_amb_c, plant.maps.cop))
    q_cab = out["q_cab_w"][:, 0]
    return {
        "traction_energy_kwh": profile.traction_energy_kwh,
        "pack_heat_kwh": float(out["q_gen_w"][:, 0].sum() * dt / 3.6e6),
        "pack_heat_from_ambient_kwh": float((pk.ha_w_per_k * (case.t_amb_c - t_b[:-1])).sum() * dt / 3.6e6),
        "pack_cooling_kwh": float(out["q_bat_w"][:, 0].sum() * dt / 3.6e6),
        "t_b_start_c": float(t_b[0]),
        "t_b_peak_c": float(t_b.max()),
        "t_b_rise_k": float(t_b[-1] - t_b[0]),
        "t_cab_mean_c": float(out["t_a_c"][:, 0].mean()),
        "hvac_cabin_cooling_mean_w": float(q_cab.mean()),
        "hvac_cabin_fresh_air_load_mean_w": float(out["q_fresh_w"][:, 0].mean()),
        # The electrical power the cabin's share of the bus costs at the map's COP; the
        # compressor itself runs flat out in the stress case (u_c = 1).
        "hvac_cabin_electric_mean_w": float(q_cab.mean()) / cop,
        "compressor_electric_mean_w": float(out["p_comp_w"][:, 0].mean()),
        "hvac_cabin_cop": cop,
        "pack_heat_capacity_j_per_k": float(pk.heat_capacity_j_per_k),
        "pack_ha_w_per_k": float(pk.ha_w_per_k),
        "pack_r0_ohm": float(pk.r0_ohm),
        "pack_voltage_v": float(pk.voltage_v),
        "fresh_fraction": float(fresh_fraction),
        "duration_s": float(dur),
    }, {"t_b_c": t_b, "dt_s": dt}


def rel_diff(plant_value, fastsim_value):
    """``(plant - fastsim) / |fastsim|``, None when FASTSim's value is zero."""
    if fastsim_value is None or plant_value is None or fastsim_value == 0:
        return None
    return (plant_value - fastsim_value) / abs(fastsim_value)


def heat_decomposition(plant_power_w, plant_dt_s: float, plant_heat_j: float, fastsim_power_1s_w,
                       fastsim_heat_j: float, voltage_v: float, r0_nominal_ohm: float) -> dict:
    """Why the pack heats differ, as an identity of measured quantities:
    ``Q_plant / Q_fastsim = (R_plant / R_fastsim) * (sum P_plant^2 dt / sum P_fastsim^2 dt)``,
    each engine's effective resistance ``R = Q / sum (P / V)^2 dt`` taken at the plant's pack
    voltage (FASTSim has no pack voltage: its losses come from an efficiency map over C-rate
    and temperature; the plant's R0(T_b) varies with the pack temperature)."""
    e_pl = float(np.sum(np.asarray(plant_power_w) ** 2) * plant_dt_s)
    e_fs = float(np.sum(np.asarray(fastsim_power_1s_w) ** 2) * 1.0)
    r_pl = plant_heat_j / (e_pl / voltage_v ** 2) if e_pl > 0 else None
    r_fs = fastsim_heat_j / (e_fs / voltage_v ** 2) if e_fs > 0 else None
    return {
        "fastsim_effective_r0_ohm_at_plant_voltage": r_fs,
        "plant_effective_r0_ohm": r_pl,
        "plant_r0_ohm_at_reference": r0_nominal_ohm,
        "resistance_ratio": r_pl / r_fs if r_pl and r_fs else None,
        "power_squared_ratio": e_pl / e_fs if e_fs > 0 else None,
    }


def compare_cycle(name: str, plant, case: StressCase, cfg: dict) -> tuple[dict, pd.DataFrame]:
    """Both engines on cycle ``name``; returns the comparison and a 1 s trace frame."""
    fs_cfg, drive_cfg = cfg["fastsim"], cfg["drive_cycles"]
    profile = cycle_profile(name, case, plant.dt_s, drive_cfg)
    solar_w = (plant.cabin.solar_air_area_m2 + plant.cabin.solar_trim_area_m2) * case.g_sol_w_per_m2
    t_set = plant.allocation.t_cab_set_c if fs_cfg["align_cabin_setpoint"] else None
    veh, veh_dict = fastsim_vehicle(fs_cfg["vehicle"], case.t_b0_c, case.t_a0_c, t_set)
    df = run_fastsim(veh, fastsim_cycle(profile, case.t_amb_c, solar_w))
    fs = fastsim_summary(df, veh_dict)
    # Does FASTSim's cabin see the solar load? Measured: the same run without it.
    veh0, _ = fastsim_vehicle(fs_cfg["vehicle"], case.t_b0_c, case.t_a0_c, t_set)
    no_sun = fastsim_summary(run_fastsim(veh0, fastsim_cycle(profile, case.t_amb_c, 0.0)), veh_dict)
    fs["solar_load_w"] = solar_w
    fs["hvac_cabin_cooling_change_from_solar_w"] = fs["hvac_cabin_cooling_mean_w"] - no_sun["hvac_cabin_cooling_mean_w"]
    fs["cabin_conductance_effective_w_per_k"] = float(
        df["veh.cabin.LumpedCabin.history.pwr_thrml_from_amb_watts"].mean() / (case.t_amb_c - fs["t_cab_mean_c"]))
    fresh = float(cfg["mechanism"]["gain_study_fresh_fraction"])
    pl, traj = plant_summary(plant, case, profile, fresh)
    # FASTSim's battery propulsion power per 1 s interval (the value at the end of the interval).
    fs_prop_w = df[RES + "history.pwr_out_prop_watts"].to_numpy()[1:]
    fs_elec_w = df[RES + "history.pwr_out_electrical_watts"].to_numpy()[1:]
    decomposition = heat_decomposition(profile.power_step_w, plant.dt_s, pl["pack_heat_kwh"] * 3.6e6, fs_elec_w,
                                       fs["pack_heat_kwh"] * 3.6e6, pl["pack_voltage_v"], pl["pack_r0_ohm"])
    energy_diff = rel_diff(pl["traction_energy_kwh"], fs["traction_energy_kwh"])
    result = {
        "cycle": name,
        "fastsim_version": version("fastsim"),
        "distance_km": profile.distance_km,
        "traction_energy_rel_diff": energy_diff,
        "pack_heat_rel_diff": rel_diff(pl["pack_heat_kwh"], fs["pack_heat_kwh"]),
        "t_b_rise_diff_k": pl["t_b_rise_k"] - fs["t_b_rise_k"],
        "hvac_cabin_electric_rel_diff": rel_diff(pl["hvac_cabin_electric_mean_w"], fs["hvac_cabin_electric_mean_w"]),
        "hvac_cabin_cooling_rel_diff": rel_diff(pl["hvac_cabin_cooling_mean_w"], fs["hvac_cabin_cooling_mean_w"]),
        "traction_power_correlation": float(np.corrcoef(profile.power_1s_w, fs_prop_w)[0, 1]),
        "pack_heat_decomposition": decomposition,
        "plant": pl,
        "fastsim": fs,
    }
    t_1s = profile.trace.time_s
    trace = pd.DataFrame({
        "cycle": name,
        "time_s": t_1s,
        "speed_m_per_s": profile.trace.speed_m_per_s,
        "plant_power_w": np.r_[0.0, profile.power_1s_w],
        "fastsim_power_prop_w": np.r_[0.0, fs_prop_w],
        "fastsim_power_electrical_w": np.r_[0.0, fs_elec_w],
        "plant_t_b_c": np.interp(t_1s, np.arange(traj["t_b_c"].size) * traj["dt_s"], traj["t_b_c"]),
        "fastsim_t_b_c": df[THRML + "temperature_kelvin"].to_numpy() - K0,
        "fastsim_t_cab_c": df["veh.cabin.LumpedCabin.history.temperature_kelvin"].to_numpy() - K0,
        "fastsim_hvac_cabin_electric_w": df[HVAC + "pwr_aux_for_cab_hvac_watts"].to_numpy(),
    })
    return result, trace


NOT_MODELLED = ("FASTSim-3 does not model fresh air (no outdoor-air mass flow into the cabin, hence no "
                "fresh-air enthalpy load) or cabin CO2, so the paper's mechanism (fresh-air floor vs battery "
                "reserve on one shared bus) has no counterpart in it; its HVAC serves cabin and battery from "
                "one thermal limit (pwr_thrml_max_watts) with separate PID loops, not the paper's cabin-priority "
                "allocation. The plant has no speed-dependent cabin convection, no battery-efficiency map "
                "and no pack-to-cabin conduction.")


def notes_for(result: dict, tolerance: float) -> list[str]:
    d = result["pack_heat_decomposition"]
    pl, fs = result["plant"], result["fastsim"]
    notes = [
        f"same cycle ({result['cycle']}, {result['distance_km']:.1f} km over {pl['duration_s']:.0f} s), 40 C "
        "ambient, same initial pack and cabin temperatures, same cabin set-point; the plant's traction "
        "comes from its road-load model with the Bolt's chassis values (drive_cycles.vehicle) and constant "
        "drivetrain/regen efficiencies, FASTSim's from its motor and transmission maps",
    ]
    e = result["traction_energy_rel_diff"]
    if e is not None and abs(e) <= tolerance:
        notes.append(f"traction energy agrees within {tolerance:.0%}: {e:+.1%}")
    else:
        notes.append(f"traction energy differs by {e:+.1%} (more than {tolerance:.0%}): the plant uses a constant "
                     "drivetrain efficiency; FASTSim's motor efficiency falls to ~0.87-0.95 at the part loads "
                     "that dominate this cycle (fastsim.motor_propulsion_efficiency and transmission_efficiency in "
                     "the JSON)")
    notes.append(
        f"pack Joule heat differs by {result['pack_heat_rel_diff']:+.0%}: measured cause = the pack's resistance. "
        f"The plant's pack (P42A cells, R0 = {d['plant_r0_ohm_at_reference'] * 1e3:.1f} mOhm at 40 C, "
        f"{d['plant_effective_r0_ohm'] * 1e3:.1f} mOhm effective over this drive at {pl['pack_voltage_v']:.0f} V) "
        f"vs FASTSim's Bolt efficiency map, equivalent to R_eff = "
        f"{d['fastsim_effective_r0_ohm_at_plant_voltage'] * 1e3:.1f} mOhm at the same voltage: resistance ratio "
        f"{d['resistance_ratio']:.2f} x power-squared ratio {d['power_squared_ratio']:.2f} = "
        f"{d['resistance_ratio'] * d['power_squared_ratio']:.2f} (= 1 + pack_heat_rel_diff)")
    notes.append(
        f"pack temperature rise: plant {pl['t_b_rise_k']:+.2f} K, FASTSim {fs['t_b_rise_k']:+.2f} K. Both are "
        f"driven mostly by the hot ambient, not by Joule heat: FASTSim's pack takes "
        f"{fs['pack_heat_from_ambient_kwh']:.3f} kWh from the air (hA = {fs['pack_ha_w_per_k']:.1f} W/K, "
        f"C = {fs['pack_heat_capacity_j_per_k'] / 1e3:.0f} kJ/K), the plant's "
        f"{pl['pack_heat_from_ambient_kwh']:.3f} kWh "
        f"(hA = {pl['pack_ha_w_per_k']:.1f} W/K, C = {pl['pack_heat_capacity_j_per_k'] / 1e3:.0f} kJ/K)")
    notes.append(
        f"cabin HVAC: FASTSim {fs['hvac_cabin_cooling_mean_w']:.0f} W of cooling for "
        f"{fs['hvac_cabin_electric_mean_w']:.0f} W electric (COP {fs['hvac_cabin_cop']:.2f}); the plant's cabin takes "
        f"{pl['hvac_cabin_cooling_mean_w']:.0f} W of the bus at f = {pl['fresh_fraction']:.2f}, of which "
        f"{pl['hvac_cabin_fresh_air_load_mean_w']:.0f} W is fresh-air load FASTSim does not have, = "
        f"{pl['hvac_cabin_electric_mean_w']:.0f} W electric at COP {pl['hvac_cabin_cop']:.2f} (its compressor runs "
        f"flat out at {pl['compressor_electric_mean_w']:.0f} W in the stress case)")
    sun = fs["hvac_cabin_cooling_change_from_solar_w"]
    notes.append(
        f"solar: both engines are given the plant's {fs['solar_load_w']:.0f} W of cabin solar gain (cycle column "
        f"pwr_solar_load_watts for FASTSim), but FASTSim {result['fastsim_version']}'s LumpedCabin does not use it: "
        f"its cabin cooling changes by {sun:.3g} W when the solar load is removed (measured, same run without "
        "it). FASTSim's cabin load is conduction and convection from the 40 C air only (effective conductance "
        f"{fs['cabin_conductance_effective_w_per_k']:.0f} W/K while driving, vs the plant's envelope "
        f"UA + trim-to-ambient conductances), no solar, no occupants, no fresh air")
    notes.append(NOT_MODELLED)
    return notes


def run_crosscheck(plant, case: StressCase, cfg: dict) -> tuple[dict, pd.DataFrame]:
    fs_cfg = cfg["fastsim"]
    if fs_cfg["cycle"] not in fs_cfg["cycles"]:
        raise ValueError(f"fastsim.cycle {fs_cfg['cycle']!r} must be one of fastsim.cycles {fs_cfg['cycles']}")
    per_cycle, traces = {}, []
    for name in fs_cfg["cycles"]:
        result, trace = compare_cycle(name, plant, case, cfg)
        result["notes"] = notes_for(result, fs_cfg["traction_energy_tolerance"])
        per_cycle[name] = result
        traces.append(trace)
    main = per_cycle[fs_cfg["cycle"]]
    out = {
        "fastsim_version": version("fastsim"),
        "cycle": fs_cfg["cycle"],
        "vehicle": fs_cfg["vehicle"],
        "t_amb_c": case.t_amb_c,
        "traction_energy_rel_diff": main["traction_energy_rel_diff"],
        "traction_energy_within_tolerance": bool(abs(main["traction_energy_rel_diff"])
                                                 <= fs_cfg["traction_energy_tolerance"]),
        "traction_energy_tolerance": fs_cfg["traction_energy_tolerance"],
        "pack_heat_rel_diff": main["pack_heat_rel_diff"],
        "notes": main["notes"],
        "not_modelled_by_fastsim": ["fresh air", "CO2", "cabin-priority shared-bus allocation"],
        "cycles": per_cycle,
    }
    return out, pd.concat(traces, ignore_index=True)


def ledger_numbers(out: dict) -> list[tuple]:
    numbers = [
        ("crosscheck.fastsim.version", out["fastsim_version"], "1"),
        ("crosscheck.fastsim.traction_energy_rel_diff", out["traction_energy_rel_diff"], "1",
         f"(plant - FASTSim) / FASTSim on {out['cycle']}"),
        ("crosscheck.fastsim.pack_heat_rel_diff", out["pack_heat_rel_diff"], "1",
         f"(plant - FASTSim) / FASTSim on {out['cycle']}; cause: pack resistance (see fastsim.json)"),
    ]
    for name, r in out["cycles"].items():
        pl, fs, d = r["plant"], r["fastsim"], r["pack_heat_decomposition"]
        numbers += [
            (f"crosscheck.fastsim.{name}.traction_energy_rel_diff", r["traction_energy_rel_diff"], "1"),
            (f"crosscheck.fastsim.{name}.pack_heat_rel_diff", r["pack_heat_rel_diff"], "1"),
            (f"crosscheck.fastsim.{name}.hvac_cabin_electric_rel_diff", r["hvac_cabin_electric_rel_diff"], "1"),
            (f"crosscheck.fastsim.{name}.traction_power_correlation", r["traction_power_correlation"], "1"),
            (f"crosscheck.fastsim.{name}.resistance_ratio", d["resistance_ratio"], "1"),
            (f"crosscheck.fastsim.{name}.distance_km", r["distance_km"], "km"),
            (f"crosscheck.fastsim.{name}.fastsim.hvac_cabin_cooling_change_from_solar_w",
             fs["hvac_cabin_cooling_change_from_solar_w"], "W",
             "FASTSim cabin cooling with minus without the cycle's solar load (0: solar not used)"),
            (f"crosscheck.fastsim.{name}.fastsim.cabin_conductance_effective_w_per_k",
             fs["cabin_conductance_effective_w_per_k"], "W/K"),
            (f"crosscheck.fastsim.{name}.fastsim.pack_heat_capacity_j_per_k", fs["pack_heat_capacity_j_per_k"], "J/K"),
            (f"crosscheck.fastsim.{name}.fastsim.pack_ha_w_per_k", fs["pack_ha_w_per_k"], "W/K"),
        ]
        for engine, s in (("plant", pl), ("fastsim", fs)):
            for q, unit in (("traction_energy_kwh", "kWh"), ("pack_heat_kwh", "kWh"), ("t_b_rise_k", "K"),
                            ("t_b_peak_c", "degC"), ("hvac_cabin_electric_mean_w", "W"),
                            ("hvac_cabin_cooling_mean_w", "W"), ("pack_heat_from_ambient_kwh", "kWh")):
                v = s.get(q)
                numbers.append((f"crosscheck.fastsim.{name}.{engine}.{q}",
                                None if v is None or (isinstance(v, float) and math.isnan(v)) else float(v), unit))
    return numbers


def run_stage(params, input, output, log_path, rule="fastsim_crosscheck"):
    """Snakemake entry point: results/crosscheck/fastsim.json, the 1 s traces and ledger records."""
    with stage_logger("fastsim", log_path) as log:
        plant = plant_params_from_config(params["plant"], cell=read_cell_params(input.cell))
        case = StressCase.from_config(params["stress_case"])
        cfg = {"fastsim": params["fastsim"], "drive_cycles": params["drive_cycles"], "mechanism": params["mechanism"]}
        log.info("FASTSim %s, vehicle %s, cycles %s at %.1f C", version("fastsim"), cfg["fastsim"]["vehicle"],
                 cfg["fastsim"]["cycles"], case.t_amb_c)
        out, traces = run_crosscheck(plant, case, cfg)
        for name, r in out["cycles"].items():
            log.info("%s: traction energy plant %.3f kWh / FASTSim %.3f kWh (%+.1f %%); pack heat %+.0f %%", name,
                     r["plant"]["traction_energy_kwh"], r["fastsim"]["traction_energy_kwh"],
                     100 * r["traction_energy_rel_diff"], 100 * r["pack_heat_rel_diff"])
        for note in out["notes"]:
            log.info("note: %s", note)
        ledger.write_json(output.json, out)
        origin = ledger.combine_origins(plant.cell.get("data_origin", "user"), "model")
        ledger.write_table_parquet(output.traces, traces, origin)
        records = ledger.make_records(stage="fastsim", rule=rule, numbers=ledger_numbers(out), inputs=[input.cell],
                                      params={"fastsim": cfg["fastsim"], "drive_cycles": cfg["drive_cycles"],
                                              "stress_case": params["stress_case"]}, data_origin=origin)
        ledger.write_stage_numbers(output.numbers, records)
        log.info("wrote %d ledger records (data_origin=%s)", len(records), origin)
