"""Replay a recorded closed-loop run through the FMU (fmpy) and through the Python plant.

A recorded run (``results/control/runs/<policy>.parquet``) has one row per plant step with
the actions and disturbances applied over that step and the state at its start
(``RUN_COLUMNS``); the first row's state is the initial state. Both engines are driven open
loop with the recorded inputs for all rows, so each returns ``n_rows + 1`` states (the last
one is the state after the final step).

Co-simulation set-up: fmpy's fixed communication step equals ``plant.dt_s`` and the FMU's
inputs are ``discrete`` (held over the step), so the FMU performs exactly one explicit-Euler
step per communication step with the same inputs the Python plant uses. The two should then
agree to round-off; ``fmu.agreement_tolerance`` turns any larger difference into an error.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from ... import ledger
from ...logs import stage_logger
from ...plant import bus, scenario
from ...plant.model import PlantState, simulate
from ...plant.parameters import plant_params_from_config, read_cell_params
from .variables import FLOW_KEYS, INPUT_KEYS, STATE_KEYS

RUN_COLUMNS = ("time_s",) + INPUT_KEYS + STATE_KEYS + ("t_op_c",)
TRAJECTORY_KEYS = STATE_KEYS + ("t_op_c",)
# Quantities whose FMU-vs-Python difference is reported (states over n+1 points, flows over n steps).
COMPARED_STATES = TRAJECTORY_KEYS
COMPARED_FLOWS = ("q_bus_w", "q_cab_w", "q_bat_w", "q_unused_w", "q_gen_w", "p_comp_w")


class ReplayError(RuntimeError):
    """The recorded run is unusable or the engines disagree beyond tolerance."""


def read_recorded_run(path, dt_s: float) -> pd.DataFrame:
    """Read and check a recorded run: required columns, finite values, uniform step ``dt_s``.

    A last row whose inputs are all NaN is the run's final state (the control stage appends
    one); it is not a step. It is removed and kept in ``run.attrs["final_state"]``.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(
            f"recorded run {path} does not exist: it is written by the control stage "
            "(results/control/runs/<policy>.parquet); set fmu.replay_run to another recorded run, e.g. "
            "results/crosscheck/fmu/mechanism_run.parquet (rule fmu_mechanism_run)")
    run = pd.read_parquet(path)
    missing = [c for c in RUN_COLUMNS if c not in run.columns]
    if missing:
        raise ReplayError(f"recorded run {path} lacks columns {', '.join(missing)}")
    run = run[list(RUN_COLUMNS)].astype(float).reset_index(drop=True)
    final_state = None
    if len(run) > 1 and run[list(INPUT_KEYS)].iloc[-1].isna().all():
        final_state = {k: float(run[k].iloc[-1]) for k in TRAJECTORY_KEYS}
        final_time_s = float(run["time_s"].iloc[-1])
        run = run.iloc[:-1].reset_index(drop=True)
    if len(run) < 1:
        raise ReplayError(f"recorded run {path} has no steps")
    bad = [c for c in RUN_COLUMNS if not np.isfinite(run[c].to_numpy()).all()]
    if bad:
        raise ReplayError(f"recorded run {path} has non-finite values in {', '.join(bad)}")
    times = run["time_s"].to_numpy()
    if final_state is not None:
        times = np.r_[times, final_time_s]
    steps = np.diff(times)
    if steps.size and not np.allclose(steps, dt_s, rtol=0, atol=1e-6 * dt_s):
        raise ReplayError(f"recorded run {path} is not on the plant step: time_s steps {steps.min():g}..{steps.max():g} s, "
                          f"plant.dt_s = {dt_s:g} s")
    run.attrs["final_state"] = final_state
    return run


def input_signals(run: pd.DataFrame, dt_s: float) -> np.ndarray:
    """fmpy input table: one row per step at ``k * dt_s`` (relative to the run's first row)."""
    n = len(run)
    table = np.zeros(n, dtype=[("time", np.float64)] + [(k, np.float64) for k in INPUT_KEYS])
    table["time"] = np.arange(n) * dt_s
    for k in INPUT_KEYS:
        table[k] = run[k].to_numpy(dtype=float)
    return table


def simulate_run_fmu(fmu_path, run: pd.DataFrame, dt_s: float, start_values: dict | None = None) -> dict:
    """Replay ``run`` through the FMU with ``fmpy.simulate_fmu``.

    Returns states ``t_a_c, t_tr_c, co2_ppm, t_b_c, t_op_c`` of shape (n + 1,) and flows of
    shape (n,) (flow ``k`` is the FMU output at communication point ``k + 1``: the step that
    ended there), plus ``e_comp_kwh`` (n + 1,).
    """
    from fmpy import simulate_fmu

    n = len(run)
    starts = {f"initial.{k}": float(run[k].iloc[0]) for k in STATE_KEYS}
    starts.update(start_values or {})
    outputs = list(TRAJECTORY_KEYS) + list(FLOW_KEYS) + ["e_comp_kwh"]
    res = simulate_fmu(str(fmu_path), start_time=0.0, stop_time=n * dt_s, output_interval=dt_s,
                       input=input_signals(run, dt_s), output=outputs, start_values=starts, validate=True,
                       fmi_type="CoSimulation")
    if len(res) != n + 1 or not np.allclose(res["time"], np.arange(n + 1) * dt_s, rtol=0, atol=1e-9 * dt_s):
        raise ReplayError(f"fmpy returned {len(res)} communication points for {n} steps of {dt_s} s")
    out = {k: np.asarray(res[k], dtype=float) for k in TRAJECTORY_KEYS + ("e_comp_kwh",)}
    out.update({k: np.asarray(res[k][1:], dtype=float) for k in FLOW_KEYS})
    return out


def simulate_run_python(plant, run: pd.DataFrame, mode: str = bus.SHARED) -> dict:
    """Replay ``run`` open loop through ``ventreserve.plant.simulate`` (batch of one, squeezed)."""
    x0 = PlantState.full(1, *(float(run[k].iloc[0]) for k in STATE_KEYS))
    col = {k: run[k].to_numpy(dtype=float)[:, None] for k in INPUT_KEYS}
    out = simulate(plant, x0, col["u_c"], col["fresh_fraction"], col["t_amb_c"], col["g_sol_w_per_m2"],
                   col["power_w"], battery_share=col["battery_share"], mode=mode)
    return {k: np.asarray(v)[:, 0] for k, v in out.items()}


def max_abs_differences(a: dict, b: dict) -> dict:
    """``{name: max |a - b|}`` over the compared states and flows."""
    return {k: float(np.max(np.abs(np.asarray(a[k]) - np.asarray(b[k])))) for k in COMPARED_STATES + COMPARED_FLOWS}


def case_metrics(traj: dict, dt_s: float, t_set_c: float, settling_s: float) -> dict:
    """Peak pack temperature, peak CO2 (over all n + 1 states) and the comfort RMSE: operative
    temperature against the cabin set-point for ``time >= settling_s``."""
    t_op = np.asarray(traj["t_op_c"], dtype=float)
    time_s = np.arange(t_op.size) * dt_s
    keep = time_s >= settling_s
    if not keep.any():
        raise ReplayError(f"comfort settling window (control.gates.settling_s) = {settling_s} s leaves no samples "
                          f"in a {time_s[-1]} s run")
    return {
        "t_b_peak_c": float(np.max(traj["t_b_c"])),
        "co2_peak_ppm": float(np.max(traj["co2_ppm"])),
        "t_op_rmse_c": float(np.sqrt(np.mean((t_op[keep] - t_set_c) ** 2))),
    }


def recorded_differences(run: pd.DataFrame, py: dict) -> dict:
    """Max |recorded - Python replay| of the recorded states (step rows and, if recorded, the
    final state): ~0 when the run was recorded on the same plant and config, larger when it
    was not (e.g. a perturbed plant of a robustness case)."""
    n = len(run)
    final = run.attrs.get("final_state")
    out = {}
    for k in TRAJECTORY_KEYS:
        rec, rep = run[k].to_numpy(dtype=float), py[k][:n]
        if final is not None:
            rec, rep = np.r_[rec, final[k]], py[k][: n + 1]
        out[k] = float(np.max(np.abs(rec - rep)))
    return out


def record_scenario_run(plant, case: scenario.StressCase, fresh_fraction: float) -> pd.DataFrame:
    """An open-loop "recorded run" of the stress case (constant compressor command and fresh
    fraction, cabin-priority rule) in the run format of the control stage."""
    t_amb, g_sol, power = (v[:, 0] for v in scenario.disturbances(case, plant.dt_s, 1))
    n = t_amb.size
    run = pd.DataFrame({
        "time_s": scenario.time_grid_s(case, plant.dt_s), "u_c": np.full(n, case.compressor_command),
        "fresh_fraction": np.full(n, float(fresh_fraction)), "battery_share": np.zeros(n),
        "t_amb_c": t_amb, "g_sol_w_per_m2": g_sol, "power_w": power,
    })
    for k in STATE_KEYS:
        run[k] = float(getattr(case, {"t_a_c": "t_a0_c", "t_tr_c": "t_tr0_c", "co2_ppm": "co2_0_ppm",
                                      "t_b_c": "t_b0_c"}[k]))
    out = simulate_run_python(plant, run)
    for k in TRAJECTORY_KEYS:
        run[k] = out[k][:n]
    return run[list(RUN_COLUMNS)]


def run_mechanism_run_stage(params, input, output, log_path):
    """Snakemake entry point: the stress case at ``fmu.mechanism_run_fresh_fraction`` as a recorded run
    on the paper's plant (cabin loop holding ``params["t_op_set_c"]``, as the FMU)."""
    with stage_logger("fmu_mechanism_run", log_path) as log:
        cell = read_cell_params(input.cell)
        plant = plant_params_from_config(params["plant"], cell=cell, t_op_set_c=params["t_op_set_c"])
        case = scenario.StressCase.from_config(params["stress_case"])
        f = float(params["fmu"]["mechanism_run_fresh_fraction"])
        run = record_scenario_run(plant, case, f)
        origin = ledger.combine_origins(cell.get("data_origin", "user"), "model")
        ledger.write_table_parquet(output.run, run, origin, {"source": f"stress case, open loop, f = {f}"})
        log.info("wrote %s: %d steps of %g s at f = %g (data_origin %s)", output.run, len(run), plant.dt_s, f, origin)


def replay(fmu_path, run_path, plant_cfg: dict, cell: dict, fmu_cfg: dict, comfort: dict) -> tuple[dict, pd.DataFrame]:
    """Replay ``run_path`` through both engines. Returns the summary dict and the trajectories.

    ``comfort`` = ``{"t_op_set_c": ..., "settling_s": ...}``: the comfort RMSE is scored as the
    control stage scores it (``control.setpoints.t_op_set_c`` after ``control.gates.settling_s``),
    so the FMU's RMSE and the controller's are the same quantity. The Python plant holds the
    same cabin target as the FMU's defaults (``allocation.operative_target``: operative
    temperature at ``allocation.t_op_set_c``, or the fixed air set-point), read from its
    modelDescription.xml."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu_path))
    plant = plant_params_from_config(plant_cfg, cell=cell, t_op_set_c=fmu_operative_target_c(md))
    run = read_recorded_run(run_path, plant.dt_s)
    fmu = simulate_run_fmu(fmu_path, run, plant.dt_s)
    py = simulate_run_python(plant, run)
    diffs = max_abs_differences(fmu, py)
    t_set = float(comfort["t_op_set_c"])
    settling = float(comfort["settling_s"])
    metrics_fmu = case_metrics(fmu, plant.dt_s, t_set, settling)
    metrics_py = case_metrics(py, plant.dt_s, t_set, settling)
    summary = {
        "n_variables": len(md.modelVariables),
        "max_abs_diff_t_b_c": diffs["t_b_c"],
        "max_abs_diff_co2_ppm": diffs["co2_ppm"],
        "max_abs_diff_t_op_c": diffs["t_op_c"],
        **metrics_fmu,
        "python": metrics_py,
        "max_abs_diff": diffs,
        "recorded_vs_python_max_abs_diff": recorded_differences(run, py),
        "replay_run": str(run_path),
        "replay_run_sha256": ledger.sha256_file(run_path),
        "n_steps": len(run),
        "dt_s": plant.dt_s,
        "communication_step_s": plant.dt_s,
        "comfort_settling_s": settling,
        "t_op_set_c": t_set,
        "cabin_target": "fixed_air" if plant.allocation.t_op_set_c is None else "operative",
        "fmu_t_op_set_c": plant.allocation.t_op_set_c,
        "fmu_guid": md.guid,
        "fmi_version": md.fmiVersion,
        "e_comp_kwh": float(fmu["e_comp_kwh"][-1]),
    }
    t_s = float(run["time_s"].iloc[0]) + np.arange(len(run) + 1) * plant.dt_s
    traj = pd.DataFrame({"time_s": t_s, **{f"fmu_{k}": fmu[k] for k in TRAJECTORY_KEYS},
                         **{f"python_{k}": py[k] for k in TRAJECTORY_KEYS}})
    return summary, traj


def fmu_operative_target_c(md) -> float | None:
    """The operative target [degC] an FMU holds by default (its ``allocation.t_op_set_c``
    start value when ``allocation.operative_target`` starts at 1), else None (fixed air)."""
    starts = {v.name: v.start for v in md.modelVariables}
    if "allocation.operative_target" not in starts:
        raise ReplayError("the FMU has no allocation.operative_target parameter: rebuild it (rule fmu_build)")
    if int(starts["allocation.operative_target"]) == 0:
        return None
    return float(starts["allocation.t_op_set_c"])


def check_agreement(summary: dict, tolerance: dict) -> None:
    """Raise :class:`ReplayError` when a state differs by more than ``fmu.agreement_tolerance``."""
    bad = {k: v for k, v in summary["max_abs_diff"].items() if k in tolerance and v > float(tolerance[k])}
    if bad:
        raise ReplayError("FMU and Python plant disagree beyond fmu.agreement_tolerance: "
                          + ", ".join(f"{k} {v:.3g} > {tolerance[k]}" for k, v in bad.items()))


def run_stage(params, input, output, log_path, rule="fmu_replay"):
    """Snakemake entry point: replay, compare, write ``fmi.json``, trajectories and ledger records."""
    with stage_logger("fmu_replay", log_path) as log:
        cell = read_cell_params(input.cell)
        fmu_cfg = params["fmu"]
        summary, traj = replay(input.fmu, input.run, params["plant"], cell, fmu_cfg, params["comfort"])
        log.info("replayed %s (%d steps) through %s", input.run, summary["n_steps"], input.fmu)
        log.info("max |FMU - Python|: %s", json.dumps(summary["max_abs_diff"]))
        log.info("recorded vs Python replay: %s", json.dumps(summary["recorded_vs_python_max_abs_diff"]))
        log.info("FMU case: T_b peak %.4f C, CO2 peak %.2f ppm, T_op RMSE %.4f C; Python: %s", summary["t_b_peak_c"],
                 summary["co2_peak_ppm"], summary["t_op_rmse_c"], json.dumps(summary["python"]))
        check_agreement(summary, fmu_cfg["agreement_tolerance"])
        run_origin = ledger.parquet_data_origin(input.run, "model")
        origin = ledger.combine_origins(cell.get("data_origin", "user"), run_origin, "model")
        summary["data_origin"] = origin
        build = json.loads(Path(input.build_report).read_text())
        summary["compiler"] = build.get("compiler")
        ledger.write_table_parquet(output.trajectories, traj, origin)
        ledger.write_json(output.json, summary)
        py = summary["python"]
        numbers = [
            ("fmu.n_variables", summary["n_variables"], "1",
             f"scalar variables in the FMU's modelDescription.xml ({json.dumps(build.get('variables_by_causality'))})"),
            ("fmu.t_b_peak_c", summary["t_b_peak_c"], "degC", f"FMU replay of {input.run}"),
            ("fmu.co2_peak_ppm", summary["co2_peak_ppm"], "ppm", f"FMU replay of {input.run}"),
            ("fmu.t_op_rmse_c", summary["t_op_rmse_c"], "K",
             f"operative temperature vs the {summary['t_op_set_c']} C set-point after {summary['comfort_settling_s']} s "
             "(the control stage's comfort definition)"),
            ("fmu.max_abs_diff_t_b_c", summary["max_abs_diff_t_b_c"], "K", "max |FMU - Python plant| over the replay"),
            ("fmu.max_abs_diff_co2_ppm", summary["max_abs_diff_co2_ppm"], "ppm",
             "max |FMU - Python plant| over the replay"),
            ("fmu.max_abs_diff_t_op_c", summary["max_abs_diff_t_op_c"], "K", "max |FMU - Python plant| over the replay"),
            ("fmu.python.t_b_peak_c", py["t_b_peak_c"], "degC", "Python plant, same replay"),
            ("fmu.python.co2_peak_ppm", py["co2_peak_ppm"], "ppm", "Python plant, same replay"),
            ("fmu.python.t_op_rmse_c", py["t_op_rmse_c"], "K", "Python plant, same replay"),
            ("fmu.n_steps", summary["n_steps"], "1", f"plant steps of {summary['dt_s']} s replayed"),
        ]
        records = ledger.make_records(
            stage="fmu", rule=rule, numbers=numbers, inputs=[input.fmu, input.run, input.cell],
            params={"fmu": fmu_cfg, "plant_dt_s": params["plant"]["dt_s"]}, data_origin=origin)
        ledger.write_stage_numbers(output.numbers, records)
        log.info("wrote %s and %d ledger records (data_origin=%s)", output.json, len(records), origin)
