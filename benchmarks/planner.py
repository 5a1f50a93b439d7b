"""Planner benchmark (issue 14): one CEM iteration's Eq. 8 costs (the surrogate rolled 96 steps
for every sample of every run) with the controller's planner copy against the plain float32 copy
(tests/control_helpers.py: the copy as it was before, tanh as sigmoid(2z) * 2 - 1 with new
tensors for 2z and the sigmoid, coefficients recomputed at every step), the two alternated in
one process so that both see the same machine. The costs of the two are bit-for-bit equal
(checked here and by the tests). Writes results/benchmarks/planner.json: per batch, both
medians and the median of the paired ratios planner / plain (below 1: the planner copy is
faster).

``--against compiled`` times the planner copy against ``torch.compile`` of it instead (inductor,
static shapes, compiled once before the pairs; its compile time is reported), to see what kernel
fusion would give the closed loop: the keys are then ``compiled_median_s`` and
``ratio_planner_to_compiled``, with ``results/benchmarks/planner_compiled.json``.

    ./run.sh python benchmarks/planner.py [--batches 10 100] [--pairs 30] [--against plain|compiled]
    (needs models/surrogate.pt: ./run.sh snakemake -j1 models/surrogate.pt)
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

from control_helpers import plain_planner, random_cost_inputs  # noqa: E402
from controller import _setup, specs_for  # noqa: E402
from machine import machine_info  # noqa: E402

from ventreserve import ledger  # noqa: E402
from ventreserve.control import surrogate as sur  # noqa: E402
from ventreserve.control.controller import BatchController  # noqa: E402


def paired(n_runs: int, pairs: int, against: str = "plain") -> dict:
    params, settings, _ = _setup()
    nominal, specs = specs_for(params, n_runs)
    model = sur.load(ROOT / "models" / "surrogate.pt", nominal)
    ctl = BatchController(model, settings, [s.policy for s in specs], [s.seed for s in specs],
                          nominal.cabin.operative_air_weight)
    other = plain_planner(model) if against == "plain" else torch.compile(ctl.plan_model, dynamic=False)
    models = {"planner": ctl.plan_model, against: other}
    r, h = len(specs), settings.horizon_intervals
    steps = h * settings.control_interval_steps
    x, d, samples = random_cost_inputs(np.random.default_rng(0), r, steps, settings.cem.population, h)
    pre, rows = ctl.preview(d), np.arange(r)
    extra = {}
    if against == "compiled":  # compile (and warm) before the pairs; its time is not a pair's
        ctl.plan_model = other
        t0 = time.perf_counter()
        ctl.cost(rows, samples, x, pre)
        extra["compile_s"] = time.perf_counter() - t0
    times, costs = {k: [] for k in models}, {}
    for i in range(pairs):
        for name in (("planner", against) if i % 2 else (against, "planner")):
            ctl.plan_model = models[name]
            t0 = time.perf_counter()
            costs[name] = ctl.cost(rows, samples, x, pre)
            times[name].append(time.perf_counter() - t0)
    ratio = np.array(times["planner"]) / np.array(times[against])
    diff = np.abs(costs["planner"] - costs[against])
    return {"runs": r, "rollout_rows": r * settings.cem.population, "steps": steps, "pairs": pairs,
            "planner_median_s": float(np.median(times["planner"])),
            f"{against}_median_s": float(np.median(times[against])),
            f"ratio_planner_to_{against}": float(np.median(ratio)), "ratio_min": float(ratio.min()),
            "ratio_max": float(ratio.max()),
            "costs_bit_identical": bool(np.array_equal(costs["planner"], costs[against])),
            "costs_max_rel_diff": float((diff / np.abs(costs["planner"])).max()), **extra}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--batches", type=int, nargs="+", default=[10, 100])
    ap.add_argument("--pairs", type=int, default=30)
    ap.add_argument("--against", choices=("plain", "compiled"), default="plain",
                    help="the plain float32 copy (default) or torch.compile of the planner copy")
    a = ap.parse_args()
    out = {"machine_info": machine_info(), "against": a.against}
    for b in a.batches:
        res = paired(b, a.pairs, a.against)
        out[f"batch{b}"] = res
        print(f"batch {b:4d} ({res['rollout_rows']} rows): planner {res['planner_median_s']:.3f} s, {a.against} "
              f"{res[f'{a.against}_median_s']:.3f} s, paired ratio {res[f'ratio_planner_to_{a.against}']:.3f} "
              f"[{res['ratio_min']:.3f}-{res['ratio_max']:.3f}], bit-identical {res['costs_bit_identical']}"
              + (f", compiled in {res['compile_s']:.1f} s" if "compile_s" in res else ""), flush=True)
    out["machine_info_at_end"] = machine_info()
    name = "planner.json" if a.against == "plain" else "planner_compiled.json"
    ledger.write_json(ROOT / "results" / "benchmarks" / name, out)


if __name__ == "__main__":
    main()
