"""CEM budget study: the Table 4 ablation at several population x iteration budgets.

Every budget runs the seven Table 4 policies over the workflow's controller seeds (one batch
per budget; elites scale with the population, 12 of 128 as in config). The table of every
run is written so the budget's effect on each row can be read per seed:

    .venv/bin/python -m ventreserve.control.cem_budget 128x5 64x5 128x3 256x5 128x8 \\
        --out docs/control_studies/cem_budget.csv

It answers whether the CEM budget is a free compute knob (issue 14) or part of what Table 4
measures (docs/control.md, "CEM budget"). ``--set SECTION.KEY=NUMBER`` runs the same table at
other controller settings (a sensitivity study; the config is not changed).
"""

from __future__ import annotations

import argparse
import logging
import time

import pandas as pd

from .calibrate import command_line_params, write_study_table
from .stage import RUN_OVERRIDES, execute_runs
from .studies import POLICIES, study_runs

COLUMNS = ("name", "policy", "seed", "t_b_max_c", "co2_peak_ppm", "t_op_rmse_c", "drive_energy_kwh",
           "battery_ok", "health_ok", "comfort_ok", "feasible", "data_origin")


def budget(text: str) -> tuple[int, int]:
    pop, sep, it = text.partition("x")
    if not sep or not pop.isdigit() or not it.isdigit() or int(pop) < 2 or int(it) < 1:
        raise argparse.ArgumentTypeError(f"budget {text!r} is not POPULATIONxITERATIONS, e.g. 128x5")
    return int(pop), int(it)


def setting(text: str) -> tuple[str, str, float]:
    """``SECTION.KEY=VALUE`` (a numeric override of a control section a run may override)."""
    name, sep, value = text.partition("=")
    section, dot, key = name.partition(".")
    try:
        number = float(value)
    except ValueError:
        number = None
    if not (sep and dot and key and number is not None) or section not in RUN_OVERRIDES:
        raise argparse.ArgumentTypeError(f"setting {text!r} is not SECTION.KEY=NUMBER with SECTION one of "
                                         f"{', '.join(RUN_OVERRIDES)}")
    return section, key, number


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("budgets", type=budget, nargs="+", help="POPULATIONxITERATIONS, e.g. 128x5")
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--model", default="models/surrogate.pt")
    ap.add_argument("--set", type=setting, action="append", default=[], dest="settings",
                    help="SECTION.KEY=NUMBER, applied to every run (e.g. limits.t_op_c=25.25)")
    ap.add_argument("--out", default="results/control/cem_budget.csv")
    a = ap.parse_args(argv)
    params = command_line_params(a.config)
    mpc = params["control"]["mpc"]
    base = [r for r in study_runs(params, "ablation") if r["policy"] in POLICIES]
    rows = []
    for pop, it in a.budgets:
        elites = max(2, round(pop * mpc["elites"] / mpc["population"]))
        over = {"mpc": {"population": pop, "iterations": it, "elites": elites}}
        for section, key, number in a.settings:
            over.setdefault(section, {})[key] = number
        runs = [{**r, "run_id": f"{pop}x{it}:{i}", **over} for i, r in enumerate(base)]
        t0 = time.perf_counter()
        done = execute_runs(params, a.model, runs)
        wall_s = time.perf_counter() - t0
        logging.info("budget %dx%d (%d elites): %d runs in %.1f s", pop, it, elites, len(runs), wall_s)
        rows += [{"budget": f"{pop}x{it}", "wall_s": wall_s, **{k: res[k] for k in COLUMNS}} for _, res in done]
    df = pd.DataFrame(rows)
    write_study_table(a.out, df, "ventreserve.control.cem_budget", argv, a.config, a.model, params)
    table = df.groupby(["policy", "budget"]).agg(
        peak_c=("t_b_max_c", "mean"), peak_min_c=("t_b_max_c", "min"), peak_max_c=("t_b_max_c", "max"),
        rmse_c=("t_op_rmse_c", "mean"), energy_kwh=("drive_energy_kwh", "mean"),
        battery_ok_seeds=("battery_ok", "sum"), comfort_ok_seeds=("comfort_ok", "sum"), wall_s=("wall_s", "first"))
    print(table.round(4).to_string())


if __name__ == "__main__":
    main()
