"""Compressor capacity below the paper's +-20 %: where does a case become unreachable?

Paper Section 5.4: under +-20 % compressor-map capacity "some cases are trivially safe, some
are physically unreachable without more capacity, and a central region is restored
specifically by reserve-aware control". The workflow's compressor map (config
``control.compressor_map``, 0.80-1.20) finds no unreachable case: the proposed controller
passes every gate in every seed down to 0.80. This study runs the same two policies
(the conventional baseline and the proposed controller, the controller seeds of the config)
at the capacity scales given, with the map's own classes (:func:`.stage.classify`), to
measure how far below the paper's range the unreachable class begins:

    python -m ventreserve.control.capacity_reach --scales 0.5 0.55 0.6 0.65 0.7 0.75 0.8 \\
        --processes 2 --out docs/control_studies/capacity_reach.csv \\
        --figure docs/control_studies/capacity_reach.pdf

Every run is also written (``<out stem>_runs.csv``). It measures; the config is not changed.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

import pandas as pd

from .. import ledger
from .calibrate import command_line_params, run_study, write_study_table
from .stage import compressor_table
from .studies import study_runs

MODULE = "ventreserve.control.capacity_reach"
RUN_COLUMNS = ("name", "role", "policy", "seed", "capacity_scale", "t_b_max_c", "co2_peak_ppm", "t_op_rmse_c",
               "drive_energy_kwh", "battery_ok", "health_ok", "comfort_ok", "feasible", "data_origin")


def case_name(scale: float) -> str:
    """``0.55`` -> ``cap055`` (the compressor map's case names, in percent)."""
    return f"cap{round(scale * 100):03d}"


def reach_runs(params: dict, scales) -> list[dict]:
    """The compressor-map runs (baseline and proposed x controller seeds) at ``scales``."""
    cases = {case_name(s): float(s) for s in scales}
    if len(cases) != len(scales):
        raise ValueError(f"capacity scales {list(scales)} name a case twice (they differ by less than 0.005)")
    cm = {**params["control"]["compressor_map"], "cases": cases}
    return study_runs({**params, "control": {**params["control"], "compressor_map": cm}}, "compressor")


def run_all(config_path: str, model_path: str, runs: list[dict], processes: int) -> pd.DataFrame:
    """Every run's result columns in ``runs`` order. The runs are dealt to at most ``processes``
    spawned workers, by whole case: all runs share one controller configuration, and a run's
    result does not depend on the batch it is in."""
    cases = list(dict.fromkeys(r["name"] for r in runs))
    shares = [[r for r in runs if cases.index(r["name"]) % processes == i] for i in range(min(processes, len(cases)))]
    return run_study(config_path, model_path, runs, shares, RUN_COLUMNS)


def summarise(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per capacity scale: the compressor map's columns, the seed range of the baseline's
    peak and of the proposed comfort RMSE, the baseline's feasible seeds and the data origin."""
    table = compressor_table(runs)
    by_role = {role: runs[runs.role == role].groupby("name") for role in ("baseline", "proposed")}
    extra = by_role["baseline"].agg(
        baseline_feasible_n_seeds=("feasible", "sum"), baseline_t_b_max_c_seed_min=("t_b_max_c", "min"),
        baseline_t_b_max_c_seed_max=("t_b_max_c", "max")).join(by_role["proposed"].agg(
            proposed_t_op_rmse_c_seed_min=("t_op_rmse_c", "min"), proposed_t_op_rmse_c_seed_max=("t_op_rmse_c", "max"),
            proposed_battery_ok_n_seeds=("battery_ok", "sum"), proposed_comfort_ok_n_seeds=("comfort_ok", "sum")))
    table = table.join(extra, on="case")
    origin = runs.groupby("name").data_origin.agg(lambda s: "synthetic" if "synthetic" in set(s) else s.iloc[0])
    return table.assign(data_origin=table.case.map(origin)).reset_index(drop=True)


def draw(table: pd.DataFrame, battery_gate_c: float, rmse_gate_c: float, paper_range=(0.8, 1.2)):
    """(a) peak pack temperature of both policies against capacity, (b) the proposed controller's
    comfort RMSE: seed means with min-max bars, the gates, the paper's +-20 % range. A hollow
    marker: the policy fails a gate in some seed at that scale (the proposed one hollow where the
    baseline is too: unreachable). Baseline: fixed maximum compressor without departure reserve."""
    from ..paper import style

    fig, (ax, bx) = style.figure(3.0, ncols=2)
    lo, hi = paper_range
    x = table.capacity_scale
    feasible = {"baseline": table.baseline_feasible.astype(bool), "proposed": table.proposed_feasible.astype(bool)}
    series = ((ax, "baseline", "t_b_max_c", style.RISK_RED, "s", "baseline"),
              (ax, "proposed", "t_b_max_c", style.BATTERY_BLUE, "o", "proposed"),
              (bx, "proposed", "t_op_rmse_c", style.BATTERY_BLUE, "o", None))
    for axis, role, metric, colour, marker, name in series:
        mean = table[f"{role}_{metric}"]
        # clipped: the mean of equal values can round past them by an ulp
        err = [(mean - table[f"{role}_{metric}_seed_min"]).clip(lower=0),
               (table[f"{role}_{metric}_seed_max"] - mean).clip(lower=0)]
        axis.errorbar(x, mean, yerr=err, fmt="-", lw=1.0, capsize=2, color=colour)
        ok = feasible[role]
        axis.plot(x[ok], mean[ok], marker, ms=4, color=colour, label=name and f"{name}: passes every gate")
        axis.plot(x[~ok], mean[~ok], marker, ms=4, color=colour, mfc="white",
                  label=name and f"{name}: fails a gate")
    # each gate's label on the side of its line that no series crosses at the right
    for axis, gate, text, va in ((ax, battery_gate_c, f"battery gate {battery_gate_c:g} °C", "top"),
                                 (bx, rmse_gate_c, f"comfort gate {rmse_gate_c:g} °C", "bottom")):
        axis.axvspan(lo, hi, color=style.NEUTRAL_GREY, alpha=0.12, lw=0)
        axis.text((lo + hi) / 2, 0.97, "paper's ±20 %", transform=axis.get_xaxis_transform(), ha="center",
                  va="top", color=style.NEUTRAL_GREY, fontsize=style.SMALL_FONT_PT)
        style.limit_line(axis, gate, text, va=va)
        axis.set_xlabel("compressor capacity scale (COP map x)")
    ax.set_ylabel(style.label("peak battery temperature", "°C"))
    bx.set_ylabel(style.label("proposed: operative RMSE", "°C"))
    fig.legend(*ax.get_legend_handles_labels(), fontsize=style.MIN_FONT_PT, loc="outside lower center", ncols=2,
               frameon=False)
    style.panel_label(ax, "a")
    style.panel_label(bx, "b")
    style.mark_synthetic(fig, "synthetic" if "synthetic" in set(table.data_origin) else "real")
    return fig


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--model", default="models/surrogate.pt")
    ap.add_argument("--scales", type=float, nargs="+", required=True, help="COP-map capacity scales (1 = nominal)")
    ap.add_argument("--processes", type=int, default=1, help="worker processes (one core each)")
    ap.add_argument("--out", required=True, help="one row per scale (CSV); the runs go to <stem>_runs.csv")
    ap.add_argument("--figure", help="figure PDF (the PNG is written next to it)")
    a = ap.parse_args(argv)
    if min(a.scales) <= 0:
        ap.error("--scales: a capacity scale is positive")
    if a.processes < 1:
        ap.error("--processes must be at least 1")
    if a.figure and not a.figure.endswith(".pdf"):
        ap.error(f"--figure {a.figure}: name the PDF (the PNG goes next to it)")
    params = command_line_params(a.config)
    logging.getLogger("fontTools").setLevel(logging.WARNING)
    try:
        runs = reach_runs(params, sorted(a.scales))
    except ValueError as err:
        ap.error(str(err))
    logging.info("%d capacity scales x %d runs = %d closed-loop runs on %d process(es)", len(a.scales),
                 len(runs) // len(a.scales), len(runs), a.processes)
    version = ledger.code_version()  # the code that runs, before any table (some may be tracked) is rewritten
    t0 = time.perf_counter()
    table = run_all(a.config, a.model, runs, a.processes)
    logging.info("all runs in %.1f s", time.perf_counter() - t0)
    out = Path(a.out)
    write_study_table(out.with_name(out.stem + "_runs.csv"), table, MODULE, argv, a.config, a.model, params,
                      code_version=version)
    summary = summarise(table)
    write_study_table(out, summary, MODULE, argv, a.config, a.model, params, code_version=version)
    print(summary.drop(columns="data_origin").round(3).to_string(index=False))
    if a.figure:
        from ..paper import style

        g = params["control"]["gates"]
        style.save(draw(summary, float(g["battery_max_c"]), float(g["t_op_rmse_max_c"])), a.figure)
    return 0


if __name__ == "__main__":
    sys.exit(main())
