#!/usr/bin/env python
"""Batched plant throughput (scenario-steps per second) against a bare numpy kernel and a
per-scenario loop.

Runs the stress case (435 steps of 5 s) for a batch of 10,000 scenarios with random
fresh-air fractions through ``ventreserve.plant.simulate`` (the paper's plant: cabin loop
holding operative temperature) on one core, keeping the battery trajectory, and compares
with (a) ``bare_kernel``: the same equations written as one plain numpy loop over the steps
(parameters as Python floats, state-independent terms hoisted, no dataclasses, no flow
bookkeeping), timed in the same process on the same batch, interleaved with the plant, and
(b) a plain Python loop that simulates one scenario at a time with the plant's code.
Writes ``results/benchmarks/plant.json`` (``ratio_to_bare_numpy`` = plant throughput / bare
kernel throughput, median over trials).

Targets: >= 3e7 scenario-steps/s and >= 100x the loop (issue 2); ratio_to_bare_numpy >= 0.9
(issue 14 item 3). Each of TRIALS fresh processes measures once; the file reports min /
median / max over them.
Run: .venv/bin/python benchmarks/plant.py
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from pathlib import Path


import numpy as np  # noqa: E402

from ventreserve import ledger  # noqa: E402
from ventreserve.config_io import load_config  # noqa: E402
from ventreserve.plant import plant_params, simulate  # noqa: E402
from ventreserve.plant.parameters import read_cell_params  # noqa: E402
from ventreserve.plant.scenario import StressCase, duty_cycle_power_w, initial_state  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BATCH = 10_000
LOOP_SCENARIOS = 40  # the loop is timed on a subset and expressed per scenario-step
REPEATS = 5


TRIALS = 5  # fresh processes, each measuring once
TARGET_RATIO = 0.9  # issue 14 item 3: plant step within 10 % of the bare kernel


def bare_kernel(plant, t_a0_c, t_tr0_c, co2_0_ppm, t_b0_c, u_c, fresh_fraction, t_amb_c, g_sol_w_per_m2, power_w):
    """The plant's equations (Eqs. 1-7, shared bus without reserved share, compensated cabin
    air set-point) as one bare numpy loop over the steps, for a batch with scalar ambient,
    sun and compressor command and a per-step traction power (steps,). Returns T_b of shape
    (steps + 1, batch). Written independently of ventreserve.plant (only its parameters are
    read), as a numpy programmer would write the model directly."""
    c, a, pk, m = plant.cabin, plant.allocation, plant.pack, plant.maps
    dt = float(plant.dt_s)
    ua, solar_air, occ = float(c.ua_w_per_k), float(c.solar_air_area_m2), float(c.occupant_sensible_w * c.occupants)
    h_air, h_amb, solar_trim = float(c.h_trim_air_w_per_k), float(c.h_trim_amb_w_per_k), float(c.solar_trim_area_m2)
    c_air, c_trim, c_pack = float(c.heat_capacity_j_per_k), float(c.trim_heat_capacity_j_per_k), float(pk.heat_capacity_j_per_k)
    w = float(c.operative_air_weight)
    t_op_set, t_min, t_max = float(a.t_op_set_c), float(a.t_cab_air_min_c), float(a.t_cab_air_max_c)
    k_cab, k_bat, t_bat_set = float(a.k_cab_w_per_k), float(a.k_bat_w_per_k), float(a.t_bat_set_c)
    r0, r0_coeff, r0_ref, ha = float(pk.r0_ohm), float(pk.r0_temp_coeff_per_k), float(pk.r0_reference_c), float(pk.ha_w_per_k)
    co2_gen = c.co2_generation_m3_per_s_per_person * c.occupants * 1.0e6
    q_bus = np.interp(t_amb_c, m.t_amb_c, m.cop) * u_c * np.interp(t_amb_c, m.t_amb_c, m.p_max_w)
    m_cp = fresh_fraction * c.fresh_air_max_m3_per_s * c.air_density_kg_per_m3 * c.air_cp_j_per_kg_k
    v_fresh = fresh_fraction * c.fresh_air_max_m3_per_s
    current = power_w / pk.voltage_v
    t_a, t_tr, co2, t_b = (np.array(v, dtype=float) for v in (t_a0_c, t_tr0_c, co2_0_ppm, t_b0_c))
    out = np.empty((power_w.shape[0] + 1, t_b.shape[0]))
    out[0] = t_b
    for i in range(power_w.shape[0]):
        q_load = (ua * (t_amb_c - t_a) + solar_air * g_sol_w_per_m2 + occ + m_cp * (t_amb_c - t_a)
                  + h_air * (t_tr - t_a))
        t_a_set = np.clip((t_op_set - (1.0 - w) * t_tr) / w, t_min, t_max)
        q_cab = np.minimum(np.maximum(0.0, q_load + k_cab * (t_a - t_a_set)), q_bus)
        q_bat = np.minimum(np.maximum(0.0, k_bat * (t_b - t_bat_set)), q_bus - q_cab)
        q_gen = current[i] * current[i] * r0 * np.maximum(0.3, 1.0 + r0_coeff * (t_b - r0_ref))
        t_a_next = t_a + dt * (q_load - q_cab) / c_air
        t_tr = t_tr + dt * (solar_trim * g_sol_w_per_m2 + h_amb * (t_amb_c - t_tr) - h_air * (t_tr - t_a)) / c_trim
        co2 = co2 + dt * (co2_gen + v_fresh * (c.outdoor_co2_ppm - co2)) / c.volume_m3
        t_b = t_b + dt * (q_gen - ha * (t_b - t_amb_c) - q_bat) / c_pack
        t_a = t_a_next
        out[i + 1] = t_b
    return out


def main() -> int:
    """Run TRIALS fresh measuring processes and report min / median / max over them."""
    if "--trial" in sys.argv:
        return trial()
    import statistics
    import subprocess

    from machine import machine_info  # here, not at the top: tests load this file alone

    runs = []
    for _ in range(TRIALS):
        res = subprocess.run([sys.executable, __file__, "--trial"], capture_output=True, text=True, check=True)
        runs.append(json.loads(res.stdout.strip().splitlines()[-1]))
    rates = [r["batched_scenario_steps_per_s"] for r in runs]
    ratios = [r["ratio_to_bare_numpy"] for r in runs]
    loops = [r["loop_scenario_steps_per_s"] for r in runs]
    med, med_loop = statistics.median(rates), statistics.median(loops)
    result = {
        **{k: v for k, v in runs[0].items() if k not in ("batched_best_s", "batched_scenario_steps_per_s",
                                                         "loop_scenario_steps_per_s", "speedup", "meets_targets",
                                                         "bare_best_s", "bare_scenario_steps_per_s",
                                                         "ratio_to_bare_numpy", "bare_max_abs_diff_c")},
        "trials": TRIALS,
        "machine_info": machine_info(),
        "batched_scenario_steps_per_s_median": med,
        "batched_scenario_steps_per_s_min": min(rates),
        "batched_scenario_steps_per_s_max": max(rates),
        "loop_scenario_steps_per_s_median": med_loop,
        "speedup_median": med / med_loop,
        "meets_targets_median": bool(med >= 3e7 and med / med_loop >= 100),
        "ratio_to_bare_numpy": statistics.median(ratios),
        "ratio_to_bare_numpy_min": min(ratios),
        "ratio_to_bare_numpy_max": max(ratios),
        "bare_scenario_steps_per_s_median": statistics.median(r["bare_scenario_steps_per_s"] for r in runs),
        "bare_max_abs_diff_c": max(r["bare_max_abs_diff_c"] for r in runs),
        "target_ratio_to_bare_numpy": TARGET_RATIO,
        "meets_ratio_target_median": bool(statistics.median(ratios) >= TARGET_RATIO),
        "code_version": ledger.code_version(),
        "note": "each trial is a fresh process with glibc heap trimming off (see machine.keep_heap); with the "
                "default trimming the same code measures ~2.7e7 or ~4.5e7 scenario-steps/s depending on the process",
        "per_trial": runs,
    }
    out = ROOT / "results" / "benchmarks" / "plant.json"
    ledger.write_json(out, result)
    print(json.dumps({k: v for k, v in result.items() if k != "per_trial"}, indent=2))
    return 0


def trial() -> int:
    from machine import keep_heap  # here, not at the top: tests load this file alone

    heap_kept = keep_heap()
    # One core: the process is pinned to a single CPU (numpy's element-wise kernels are
    # single-threaded anyway; the plant uses no BLAS). Thread-count variables are left
    # alone on purpose: on this machine OMP_NUM_THREADS=1 together with
    # OPENBLAS_NUM_THREADS=1 was one trigger of the slow case that keep_heap() removes.
    cpus = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []
    if cpus:
        os.sched_setaffinity(0, {cpus[-1]})
    cfg = load_config(ROOT / "config" / "config.yaml")
    plant = plant_params(cfg, cell=read_cell_params(ROOT / "config" / "cell_p42a_published.json"))
    case = StressCase.from_config(cfg["stress_case"])
    power = duty_cycle_power_w(case, plant.dt_s)[:, None]
    steps = power.shape[0]
    f = np.random.default_rng(0).uniform(0.2, 1.0, BATCH)[None, :]

    def batched():
        return simulate(plant, initial_state(case, BATCH), case.compressor_command, f, case.t_amb_c,
                        case.g_sol_w_per_m2, power, outputs=("t_b_c",))

    def bare():
        return bare_kernel(plant, case.t_a0_c, case.t_tr0_c, case.co2_0_ppm, np.full(BATCH, case.t_b0_c),
                           case.compressor_command, f[0], case.t_amb_c, case.g_sol_w_per_m2, power[:, 0])

    # Same equations: the bare kernel must reproduce the plant (to round-off of its own
    # operation order), else the ratio would compare different work.
    diff_c = float(np.abs(batched()["t_b_c"] - bare()).max())
    if not diff_c < 1e-9:
        raise SystemExit(f"bare kernel and plant disagree by {diff_c} K: not the same equations")
    times, bare_times = [], []
    for _ in range(REPEATS):  # interleaved, so both see the same machine load
        t0 = time.perf_counter()
        batched()
        times.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        bare()
        bare_times.append(time.perf_counter() - t0)
    batched_rate = BATCH * steps / min(times)
    bare_rate = BATCH * steps / min(bare_times)

    def loop():
        for j in range(LOOP_SCENARIOS):
            simulate(plant, initial_state(case, 1), case.compressor_command, f[:, j:j + 1], case.t_amb_c,
                     case.g_sol_w_per_m2, power, outputs=("t_b_c",))

    loop()
    loop_times = []
    for _ in range(3):
        t0 = time.perf_counter()
        loop()
        loop_times.append(time.perf_counter() - t0)
    loop_rate = LOOP_SCENARIOS * steps / min(loop_times)

    result = {
        "benchmark": "plant",
        "batch": BATCH,
        "steps": steps,
        "batched_best_s": min(times),
        "batched_scenario_steps_per_s": batched_rate,
        "bare_best_s": min(bare_times),
        "bare_scenario_steps_per_s": bare_rate,
        "ratio_to_bare_numpy": batched_rate / bare_rate,
        "bare_max_abs_diff_c": diff_c,
        "loop_scenarios_timed": LOOP_SCENARIOS,
        "loop_scenario_steps_per_s": loop_rate,
        "speedup": batched_rate / loop_rate,
        "target_scenario_steps_per_s": 3e7,
        "target_speedup": 100.0,
        "meets_targets": bool(batched_rate >= 3e7 and batched_rate / loop_rate >= 100),
        "cores_used": 1,
        "pinned_cpu": cpus[-1] if cpus else None,
        "malloc_trim_disabled": heap_kept,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "machine": platform.machine(),
    }
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
