"""Controller benchmark (issue 14): closed-loop throughput for batches of 1, 10 and 100 runs.

Each batch is a slice of the real studies (Table 4 policies x seeds, then robustness cases)
run by the workflow's own batched closed loop with the config's MPC and CBF settings, on
one torch thread. A batch plans the identical re-plans of its runs once, which a batch of 1
cannot (``replans_batch<n>`` says how many it computed). A batch drives the first ``--steps``
plant steps of the stress drive (default 120 of 435: departure, approach and the high-power
event, where the projection works hardest); drives per second = runs x steps / wall / steps
per drive. Then the whole study of the issue (Table 4 and robustness, 10 seeds: 280
full-length drives) runs split over one process per core, and its wall time is the
``study_280_drives_wall_s`` the 120 s target is held to (``--no-study`` skips it). Writes
results/benchmarks/controller.json.

    ./run.sh python benchmarks/controller.py   (run.sh's environment, heap settings included;
    needs models/surrogate.pt: ./run.sh snakemake -j1 models/surrogate.pt)
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace
from pathlib import Path

import torch

from machine import machine_info
from ventreserve import ledger
from ventreserve.config_io import load_config
from ventreserve.control import stage
from ventreserve.control import surrogate as sur
from ventreserve.control.controller import ControllerSettings, Departure, RunSpec, perturbed_plant, run_batch
from ventreserve.plant import plant_params_from_config
from ventreserve.plant.scenario import StressCase, n_steps

ROOT = Path(__file__).resolve().parents[1]
STUDY_DRIVES = 7 * 10 + 21 * 10  # issue 14: Table 4 and robustness with 10 seeds
TARGET_STUDY_S = 120.0


def specs_for(params, n):
    c = params["control"]
    nominal = plant_params_from_config(params["plant"], t_op_set_c=c["setpoints"]["t_op_set_c"])
    runs = [r for r in stage.study_runs(params, "ablation") if r["policy"] in stage.POLICIES]
    runs += stage.study_runs(params, "robustness")
    out = []
    for r in runs[:n]:
        plant = perturbed_plant(nominal, r.get("plant_scales"))
        base = {} if r.get("base") == "stress_case" else c["drive"]
        case = StressCase.from_config(params["stress_case"], **{**base, **(r.get("drive") or {})})
        out.append(RunSpec(r["run_id"], stage._policy(c, r["policy"]), plant, case, int(r["seed"]),
                           str(sorted((r.get("plant_scales") or {}).items()))))
    return nominal, out


def _setup():
    """One torch thread; the config's params, controller settings and departure."""
    torch.set_num_threads(1)
    cfg = load_config(ROOT / "config" / "config.yaml")
    params = {k: cfg[k] for k in ("plant", "stress_case", "control", "seeds")}
    c = params["control"]
    return params, ControllerSettings.from_config(c), Departure.from_config(c["departure"])


def _study_worker(part: int, n_parts: int) -> dict:
    """One of ``n_parts`` processes of the full-length 280-drive study: its share of each of
    the two studies (every ``n_parts``-th run), one batch per study, one torch thread."""
    params, settings, dep = _setup()
    nominal, specs = specs_for(params, STUDY_DRIVES)
    model = sur.load(ROOT / "models" / "surrogate.pt", nominal)
    t0 = time.perf_counter()
    n = 0
    for study in (specs[:70], specs[70:]):  # Table 4 (controller drive), robustness (stress case)
        mine = study[part::n_parts]
        run_batch(mine, model, settings, dep, nominal.cabin.operative_air_weight)
        n += len(mine)
    return {"part": part, "drives": n, "wall_s": time.perf_counter() - t0}


def study_wall_s(n_parts: int) -> dict:
    """Wall time of all 280 closed-loop drives (Table 4 and robustness, 10 seeds, full length)
    split over ``n_parts`` processes started together (this machine's cores)."""
    import multiprocessing as mp

    t0 = time.perf_counter()
    with mp.get_context("spawn").Pool(n_parts) as pool:
        parts = pool.starmap(_study_worker, [(i, n_parts) for i in range(n_parts)])
    return {"study_280_drives_wall_s": time.perf_counter() - t0, "study_processes": n_parts, "study_parts": parts}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=120)
    ap.add_argument("--batches", type=int, nargs="+", default=[1, 10, 100])
    ap.add_argument("--no-study", action="store_true",
                    help="skip the full-length 280-drive study on all cores (~1-3 min)")
    a = ap.parse_args()
    params, settings, dep = _setup()
    # glibc heap settings of this process (run.sh exports them for the workflow; without
    # MALLOC_MMAP_THRESHOLD_ the other two make the planner ~3.3x slower, see run.sh)
    malloc_env = {k: os.environ.get(k) for k in ("MALLOC_TRIM_THRESHOLD_", "MALLOC_TOP_PAD_", "MALLOC_MMAP_THRESHOLD_")}
    out = {"steps_measured": a.steps, "torch_threads": 1, "cpu_count": os.cpu_count(), "malloc_env": malloc_env,
           "load_average_1min_at_start": os.getloadavg()[0], "machine_info": machine_info(),
           "code_version": ledger.code_version()}
    for b in a.batches:
        nominal, specs = specs_for(params, b)
        model = sur.load(ROOT / "models" / "surrogate.pt", nominal)
        steps_drive = n_steps(specs[0].case, nominal.dt_s)
        short = [replace(s, case=replace(s.case, drive_duration_s=a.steps * nominal.dt_s)) for s in specs]
        t0 = time.perf_counter()
        done = run_batch(short, model, settings, dep, nominal.cabin.operative_air_weight)
        wall = time.perf_counter() - t0
        # runs with identical re-plan inputs share one plan (BatchController.replan): part of a
        # batch's speed-up over a batch of 1 is this sharing, not faster arithmetic
        out[f"replans_batch{b}"] = done[0][1]["batch_replans"]
        rate = len(short) * a.steps / wall / steps_drive
        out[f"drives_per_s_batch{b}"] = rate
        out[f"wall_s_batch{b}"] = wall
        print(f"batch {b:4d}: {wall:7.1f} s for {a.steps} steps -> {rate:.3f} drives/s", flush=True)
    if "drives_per_s_batch1" in out and "drives_per_s_batch100" in out:
        out["speedup_batch100_vs_batch1"] = out["drives_per_s_batch100"] / out["drives_per_s_batch1"]
        out["study_280_drives_one_process_estimate_s"] = STUDY_DRIVES / out["drives_per_s_batch100"]
    if not a.no_study:
        out.update(study_wall_s(max(1, os.cpu_count() or 1)))
        print(f"study: 280 full-length drives in {out['study_280_drives_wall_s']:.1f} s wall "
              f"({out['study_processes']} processes)", flush=True)
    if "study_280_drives_wall_s" in out:
        out["study_target_s"] = TARGET_STUDY_S
        out["meets_study_target"] = out["study_280_drives_wall_s"] < TARGET_STUDY_S
    out["load_average_1min_at_end"] = os.getloadavg()[0]
    out["machine_info_at_end"] = machine_info()  # the machine's speed can drift during a run
    ledger.write_json(ROOT / "results" / "benchmarks" / "controller.json", out)
    print(out)


if __name__ == "__main__":
    main()
