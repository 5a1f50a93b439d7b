"""One-time calibration of the controller values the paper does not give (issue 10 item 7).

The paper prints no value for the comfort price w_T, the reserve price w_B of Eq. 8, the
barrier decay rates gamma_b, gamma_o of Eqs. 10-11 or the comfort barrier's limit T_op,lim.
They are calibrated ONCE, on the proposed controller only, against its published numbers
(Table 4 row 1: peak 39.73 C, RMSE 0.82 C, drive energy 0.4835 kWh), then held fixed for
every other row, case and seed. The grid and the seeds are arguments (a value left out stays
at its config value); the table of every grid point (means over seeds) is written so the
choice can be checked:

    .venv/bin/python -m ventreserve.control.calibrate --w-t 0.01 0.03 0.1 --w-b 0.002 0.03 0.3 \
        --gamma-b 0.1 0.5 --gamma-o 0.05 0.2 --t-op-lim 25.5 26 --seeds 3 \
        --out results/control/calibration.csv

The score is the sum of the squared relative misses of RMSE and energy plus the squared
miss of the peak in units of 0.1 K (the issue's tolerance); no other row is looked at.
"""

from __future__ import annotations

import argparse
import datetime
import itertools
import logging
import sys
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import pandas as pd
import torch

from .. import ledger
from ..config_io import load_config
from .stage import controller_seeds, execute_runs

PUBLISHED = {"t_b_max_c": 39.73, "t_op_rmse_c": 0.82, "drive_energy_kwh": 0.4835}


def score(row) -> float:
    return (((row["t_b_max_c"] - PUBLISHED["t_b_max_c"]) / 0.1) ** 2
            + ((row["t_op_rmse_c"] - PUBLISHED["t_op_rmse_c"]) / PUBLISHED["t_op_rmse_c"]) ** 2
            + ((row["drive_energy_kwh"] - PUBLISHED["drive_energy_kwh"]) / PUBLISHED["drive_energy_kwh"]) ** 2)


def write_study_table(out, table: pd.DataFrame, module: str, argv, config_path: str, model_path: str,
                      params: dict, extra_inputs=(), code_version: dict | None = None) -> None:
    """Write a command-line study's table and, beside it, ``<out>.provenance.json``: the command
    (``argv`` None: this process's), the sha256 of its inputs (config, controller model, cell
    parameters, then ``extra_inputs``), the code version and the data origin of the table's
    ``data_origin`` column (synthetic when the cell fit came from a sample). A study that writes
    several tables passes ``code_version`` taken once before its first write: rewriting a table
    tracked in git marks the tree dirty for the tables after it."""
    argv = sys.argv[1:] if argv is None else list(argv)
    out = Path(out)
    # before the write: a table tracked in git would mark the tree dirty
    version = ledger.code_version() if code_version is None else code_version
    ledger.write_table_csv(out, table)
    inputs = [config_path, model_path, params["plant"]["battery"]["cell_params_file"], *map(str, extra_inputs)]
    ledger.write_json(out.with_name(out.name + ".provenance.json"), {
        "table": str(out), "command": ["python", "-m", module, *argv],
        "inputs": ledger.hash_inputs(inputs), "code_version": version,
        "data_origin": ledger.combine_origins(*sorted(set(table["data_origin"]))),
        "written_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")})


def _run_share(job):
    """One worker's share of a study: the ``columns`` of each run's result, in share order
    (module level, so that a spawned worker can unpickle it)."""
    config_path, model_path, runs, columns = job
    done = execute_runs(command_line_params(config_path), model_path, runs, logging.getLogger(__name__))
    return [{k: res[k] for k in columns} for _, res in done]


def run_study(config_path: str, model_path: str, runs: list[dict], shares: list[list[dict]], columns) -> pd.DataFrame:
    """The ``columns`` of every run's result, in ``runs`` order. ``shares`` partition the runs;
    each share runs in its own spawned worker process when there are several (each imports
    torch afresh and uses one thread). A run's result does not depend on its share."""
    jobs = [(config_path, model_path, share, tuple(columns)) for share in shares]
    if len(jobs) == 1:
        parts = [_run_share(jobs[0])]
    else:
        with ProcessPoolExecutor(len(jobs), mp_context=get_context("spawn")) as pool:
            parts = list(pool.map(_run_share, jobs))
    order = {r["run_id"]: i for i, r in enumerate(runs)}
    rows = [None] * len(runs)
    for share, part in zip(shares, parts):
        for run, row in zip(share, part):
            rows[order[run["run_id"]]] = row
    return pd.DataFrame(rows)


def command_line_params(config_path: str) -> dict:
    """The control stage's params (as its rules pass them) for a command-line study: logging to
    stderr, one torch thread (as every closed-loop job)."""
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    torch.set_num_threads(1)
    cfg = load_config(config_path)
    return {k: cfg[k] for k in ("plant", "stress_case", "control", "seeds")}


def grid_parser(doc: str, required: bool = True) -> argparse.ArgumentParser:
    """The arguments every grid study over Eq. 8's prices shares: inputs and the w_T, w_B grid."""
    ap = argparse.ArgumentParser(description=doc.split("\n")[0])
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--model", default="models/surrogate.pt")
    ap.add_argument("--w-t", type=float, nargs="+", required=required, help="comfort prices [1/K^2 h]")
    ap.add_argument("--w-b", type=float, nargs="+", required=required, help="reserve prices [1/K^2 h]")
    return ap


def main(argv=None):
    ap = grid_parser(__doc__)
    ap.add_argument("--gamma-b", type=float, nargs="+", default=[None], help="battery decay rates per step")
    ap.add_argument("--gamma-o", type=float, nargs="+", default=[None], help="comfort decay rates per step")
    ap.add_argument("--t-op-lim", type=float, nargs="+", default=[None], help="comfort barrier limits T_op,lim [C]")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--out", default="results/control/calibration.csv")
    a = ap.parse_args(argv)
    params = command_line_params(a.config)
    cbf = params["control"]["cbf"]
    runs = []
    for wt, wb, gb, go, lim in itertools.product(a.w_t, a.w_b, a.gamma_b, a.gamma_o, a.t_op_lim):
        gb = cbf["gamma_battery"] if gb is None else gb
        go = cbf["gamma_comfort"] if go is None else go
        lim = params["control"]["limits"]["t_op_c"] if lim is None else lim
        for sd in controller_seeds(params, a.seeds):
            runs.append({"study": "calibration", "name": f"{wt:g}/{wb:g}/{gb:g}/{go:g}/{lim:g}", "policy": "proposed",
                         "seed": sd, "run_id": f"cal:{len(runs)}", "w_t": wt, "w_b": wb,
                         "gamma_b": gb, "gamma_o": go, "t_op_lim_c": lim,
                         "weights": {"comfort_per_k2h": wt, "battery_per_k2h": wb},
                         "cbf": {"gamma_battery": gb, "gamma_comfort": go}, "limits": {"t_op_c": lim}})
    done = execute_runs(params, a.model, runs, logging.getLogger("calibrate"))
    df = pd.DataFrame([res for _, res in done])
    grid = ["w_t", "w_b", "gamma_b", "gamma_o", "t_op_lim_c"]
    table = df.groupby(grid)[["t_b_max_c", "co2_peak_ppm", "t_op_rmse_c", "drive_energy_kwh"]].mean()
    table["feasible_n_seeds"] = df.groupby(grid).feasible.sum()
    table = table.reset_index()
    table["score"] = table.apply(score, axis=1)
    table["data_origin"] = ledger.combine_origins(*sorted(set(df.data_origin)))
    write_study_table(a.out, table.sort_values("score"), "ventreserve.control.calibrate", argv, a.config, a.model,
                      params)
    print(table.sort_values("score").to_string(index=False))


if __name__ == "__main__":
    main()
