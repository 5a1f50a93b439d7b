#!/usr/bin/env python
"""Atlas wall time: every EPW site (8,760 hours x 2 fresh-air floors, one batch per site)
through the plant, on one pinned core. Writes ``results/benchmarks/atlas.json``.

Target (issue 15): all sites in under 60 s on one core. Includes reading the EPW files with
pvlib; each of TRIALS fresh processes measures once (glibc heap trimming off, as run.sh and
benchmarks/plant.py do); the file reports min / median / max. The published cell values are
used so that the benchmark does not depend on a fit.
Run: .venv/bin/python benchmarks/atlas.py
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

from machine import keep_heap, machine_info

ROOT = Path(__file__).resolve().parents[1]
TRIALS = 3
TARGET_S = 60.0


def main() -> int:
    if "--trial" in sys.argv:
        return trial()
    from ventreserve import ledger

    runs = []
    for k in range(TRIALS):
        res = subprocess.run([sys.executable, __file__, "--trial"], capture_output=True, text=True, check=True)
        runs.append(json.loads(res.stdout.strip().splitlines()[-1]))
        print(f"trial {k + 1}/{TRIALS}: {runs[-1]['total_s']:.2f} s", file=sys.stderr)
    totals = [r["total_s"] for r in runs]
    result = {
        **{k: v for k, v in runs[0].items() if k not in ("total_s", "read_s", "plant_s")},
        "trials": TRIALS,
        "machine_info": machine_info(),
        "total_s_median": statistics.median(totals),
        "total_s_min": min(totals),
        "total_s_max": max(totals),
        "plant_s_median": statistics.median(r["plant_s"] for r in runs),
        "read_s_median": statistics.median(r["read_s"] for r in runs),
        "target_s": TARGET_S,
        "meets_target_median": bool(statistics.median(totals) < TARGET_S),
        "code_version": ledger.code_version(),
        "per_trial": runs,
    }
    ledger.write_json(ROOT / "results" / "benchmarks" / "atlas.json", result)
    print(json.dumps({k: v for k, v in result.items() if k != "per_trial"}, indent=2))
    return 0


def trial() -> int:
    heap_kept = keep_heap()
    cpus = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []
    if cpus:
        os.sched_setaffinity(0, {cpus[-1]})
    import numpy as np

    from ventreserve.atlas import stage, weather
    from ventreserve.config_io import load_config
    from ventreserve.plant import plant_params
    from ventreserve.plant.parameters import read_cell_params
    from ventreserve.plant.scenario import StressCase

    cfg = load_config(ROOT / "config" / "config.yaml")
    plant = plant_params(cfg, cell=read_cell_params(ROOT / "config" / "cell_p42a_published.json"))
    case = StressCase.from_config(cfg["stress_case"])
    t0 = time.perf_counter()
    sites = [weather.read_epw_site(p) for p in weather.epw_files()]
    t1 = time.perf_counter()
    table, _ = stage.run_atlas(plant, case, sites, cfg["atlas"], cfg["mechanism"]["battery_limit_c"])
    t2 = time.perf_counter()
    hours = int(table.hours.sum())
    print(json.dumps({
        "benchmark": "atlas",
        "sites": len(sites),
        "hours": hours,
        "scenarios": 2 * hours,
        "steps_per_scenario": int(round(case.drive_duration_s / plant.dt_s)),
        "read_s": t1 - t0,
        "plant_s": t2 - t1,
        "total_s": t2 - t0,
        "load_average_1min": os.getloadavg()[0],
        "cores_used": 1,
        "pinned_cpu": cpus[-1] if cpus else None,
        "malloc_trim_disabled": heap_kept,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "machine": platform.machine(),
    }))
    return 0


if __name__ == "__main__":
    sys.exit(main())
