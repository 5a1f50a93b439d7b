"""Compiled-planner benchmark (issue 14): would ``torch.compile`` of the planner copy shorten the
closed-loop jobs? Each job of ``--jobs`` runs as the workflow runs it (``stage.execute_runs``, one
torch thread, a fresh process as a Snakemake job is), once with the eager planner copy (the
workflow's) and once with the copy wrapped in ``torch.compile`` (inductor; ``--dynamic``: one
graph for every re-plan batch size, the default, or ``--static``: a graph per size), alternated
over ``--pairs``. Each process's records are compared bit for bit with the job's records in
``results/control/batches/`` (the workflow's build). The compiled form's time includes its
compilation, as a job's would (inductor's on-disk cache, ``/tmp/torchinductor_$USER``, is kept
between processes, as it would be between jobs). Writes results/benchmarks/compiled_planner.json.

    ./run.sh python benchmarks/compiled_planner.py [--jobs ablation_0] [--pairs 2] [--static]
    (needs the workflow's build: ./run.sh all)
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def one(form: str, name: str) -> dict:
    """One job in this process with the planner ``form`` (eager / dynamic / static)."""
    import pandas as pd
    import torch

    from ventreserve.config_io import load_config
    from ventreserve.control import controller, stage

    torch.set_num_threads(1)
    if form != "eager":
        eager_copy = controller._planner_copy
        controller._planner_copy = lambda model: torch.compile(eager_copy(model), dynamic=form == "dynamic")
    cfg = load_config(ROOT / "config" / "config.yaml")
    params = {k: cfg[k] for k in ("plant", "stress_case", "control", "seeds", "drive_cycles")}
    study, job = name.rsplit("_", 1)
    per = int(params["control"]["batch"]["runs_per_job"])
    runs = stage.study_runs(params, study)[int(job) * per:(int(job) + 1) * per]
    t0 = time.perf_counter()
    done = stage.execute_runs(params, ROOT / "models" / "surrogate.pt", runs)
    wall = time.perf_counter() - t0
    rec = pd.concat([r.assign(run_id=res["run_id"]) for r, res in done], ignore_index=True)
    ref = pd.read_parquet(ROOT / "results" / "control" / "batches" / f"{name}.parquet")
    cols = [c for c in ref.columns if c != "data_origin"]
    return {"form": form, "job": name, "runs": len(runs), "wall_s": wall,
            "records_equal_to_build": bool(rec[cols].reset_index(drop=True).equals(ref[cols].reset_index(drop=True)))}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--jobs", nargs="+", default=["ablation_0"], help="study_job names (default: ablation_0)")
    ap.add_argument("--pairs", type=int, default=2)
    ap.add_argument("--static", action="store_true", help="a graph per re-plan batch size instead of one dynamic")
    ap.add_argument("--one", nargs=2, metavar=("FORM", "JOB"), help=argparse.SUPPRESS)  # a worker process
    a = ap.parse_args()
    if a.one:
        print(json.dumps(one(*a.one)))
        return
    from machine import machine_info

    from ventreserve import ledger

    compiled = "static" if a.static else "dynamic"
    out = {"pairs": a.pairs, "compiled_form": compiled, "machine_info": machine_info(),
           "code_version": ledger.code_version(), "jobs": {}}
    for name in a.jobs:
        rows = []
        for i in range(a.pairs):
            for form in (("eager", compiled) if i % 2 == 0 else (compiled, "eager")):
                proc = subprocess.run([sys.executable, __file__, "--one", form, name], capture_output=True,
                                      text=True, check=True)
                rows.append(json.loads(proc.stdout.strip().splitlines()[-1]))
                print(f"{name}: {form:8s} {rows[-1]['wall_s']:6.1f} s, records equal to the build's "
                      f"{rows[-1]['records_equal_to_build']}", flush=True)
        walls = {f: [r["wall_s"] for r in rows if r["form"] == f] for f in ("eager", compiled)}
        out["jobs"][name] = {"runs": rows[0]["runs"], "eager_wall_s": walls["eager"],
                             f"{compiled}_wall_s": walls[compiled],
                             "ratio_compiled_to_eager": float(np.median(np.array(walls[compiled])
                                                                        / np.array(walls["eager"]))),
                             "records_equal_to_build": all(r["records_equal_to_build"] for r in rows)}
    out["machine_info_at_end"] = machine_info()
    ledger.write_json(ROOT / "results" / "benchmarks" / "compiled_planner.json", out)


if __name__ == "__main__":
    main()
