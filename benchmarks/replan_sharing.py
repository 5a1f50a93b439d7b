"""Re-plan sharing benchmark (issue 14): every closed-loop job of the workflow, with identical
re-plans planned once (``BatchController.replan``, the workflow's form) and with every run
planned on its own, the two alternated in one process so that both see the same machine.

A job is the slice of a study that ``control_batch`` runs (``control.batch.runs_per_job``),
run here by the same ``stage.execute_runs`` on one torch thread, full length. For each job:
wall time of both forms, re-plans computed and asked for, and whether every record column of
every run is bit-for-bit the same in both. Writes results/benchmarks/replan_sharing.json.

    ./run.sh python benchmarks/replan_sharing.py [--pairs 1] [--jobs ablation_0 wb_sweep_0 ...]
    (needs models/surrogate.pt: ./run.sh snakemake -j1 models/surrogate.pt; a pair of every job
    takes ~2 x 3-5 min on the 2-core machine)
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from control_helpers import planned_alone  # noqa: E402
from machine import machine_info  # noqa: E402

from ventreserve import ledger  # noqa: E402
from ventreserve.config_io import load_config  # noqa: E402
from ventreserve.control import stage  # noqa: E402
from ventreserve.control.controller import BatchController, run_batch  # noqa: E402
from ventreserve.control.studies import STUDIES, n_jobs, study_runs  # noqa: E402

SHARED_KEY = BatchController._plan_key
OWN_KEY = planned_alone(SHARED_KEY)  # every run planned on its own


def run_job(params, runs, shared: bool):
    """``(wall_s, [(record, result), ...], [re-plan counts of each batch])`` of one job."""
    counts = []

    def counted_run_batch(*args, **kwargs):
        done = run_batch(*args, **kwargs)
        counts.append(done[0][1]["batch_replans"])
        return done

    BatchController._plan_key = SHARED_KEY if shared else OWN_KEY
    stage.run_batch = counted_run_batch
    try:
        t0 = time.perf_counter()
        done = stage.execute_runs(params, ROOT / "models" / "surrogate.pt", runs)
        return time.perf_counter() - t0, done, counts
    finally:
        BatchController._plan_key = SHARED_KEY
        stage.run_batch = run_batch


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pairs", type=int, default=1)
    ap.add_argument("--jobs", nargs="+", default=None, help="study_job names (default: every job of the workflow)")
    a = ap.parse_args()
    torch.set_num_threads(1)
    cfg = load_config(ROOT / "config" / "config.yaml")
    params = {k: cfg[k] for k in ("plant", "stress_case", "control", "seeds")}
    per = int(params["control"]["batch"]["runs_per_job"])
    jobs = a.jobs or [f"{s}_{j}" for s in STUDIES for j in range(n_jobs(params, s))]
    out = {"pairs": a.pairs, "torch_threads": 1, "machine_info": machine_info(), "code_version": ledger.code_version(),
           "jobs": {}}
    for name in jobs:
        study, job = name.rsplit("_", 1)
        runs = study_runs(params, study)[int(job) * per:(int(job) + 1) * per]
        walls = {"shared": [], "own": []}
        for i in range(a.pairs):
            for form in (("shared", "own") if i % 2 == 0 else ("own", "shared")):
                wall, done, counts = run_job(params, runs, form == "shared")
                walls[form].append(wall)
                if form == "shared":
                    shared_done, shared_counts = done, counts
                else:
                    own_done = done
        cols = [k for k in shared_done[0][0].columns if k != "cbf_status"]
        identical = all(np.array_equal(s[cols].to_numpy(), o[cols].to_numpy(), equal_nan=True)
                        and list(s.cbf_status) == list(o.cbf_status)
                        for (s, _), (o, _) in zip(shared_done, own_done))
        computed = sum(b["computed"] for b in shared_counts)
        asked = sum(b["requested"] for b in shared_counts)
        res = {"runs": len(runs), "shared_wall_s": walls["shared"], "own_wall_s": walls["own"],
               "ratio_shared_to_own": float(np.median(np.array(walls["shared"]) / np.array(walls["own"]))),
               "replans_computed": computed, "replans_asked": asked, "records_bit_identical": bool(identical)}
        out["jobs"][name] = res
        print(f"{name:14s} {len(runs):4d} runs: shared {np.median(walls['shared']):6.1f} s, own "
              f"{np.median(walls['own']):6.1f} s (ratio {res['ratio_shared_to_own']:.3f}), re-plans {computed} of "
              f"{asked}, bit-identical {identical}", flush=True)
    shared_s = sum(np.median(j["shared_wall_s"]) for j in out["jobs"].values())
    own_s = sum(np.median(j["own_wall_s"]) for j in out["jobs"].values())
    out["total_shared_s"], out["total_own_s"] = float(shared_s), float(own_s)
    out["machine_info_at_end"] = machine_info()
    ledger.write_json(ROOT / "results" / "benchmarks" / "replan_sharing.json", out)
    print(f"all jobs: shared {shared_s:.1f} s, own {own_s:.1f} s (one process, one core)")


if __name__ == "__main__":
    main()
