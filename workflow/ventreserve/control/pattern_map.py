"""Table 4's per-seed gate pattern over the calibration grid (issue 10: can 9 of 10 seeds hold?).

The paper gives no comfort price w_T, reserve price w_B or comfort-barrier limit T_op,lim;
the rebuild calibrates them once, on the proposed row alone (:mod:`.calibrate`). This study
runs the whole Table 4 ablation (seven policies x the workflow's controller seeds) at every
point of a grid of those three values (and, if asked, of the barrier decay rates gamma_b,
gamma_o of Eqs. 10-11, which the paper does not give either) and reports, per point,

- the proposed row and its calibration score (:func:`.calibrate.score`, over all seeds), with
  a seed-bootstrap interval of the score, and whether that interval overlaps the best point's
  (``ties_best``: the published proposed row cannot tell the two points apart);
- in how many seeds every Table 4 row passes and fails its gates exactly as in the paper
  (``pattern_n_seeds``, the issue's "9 of 10"), and for each row the seeds in which that row
  does (``<policy>_as_paper_n_seeds``).

It measures; it chooses nothing, and the config is not changed. The question it answers:
is there a calibration the proposed row accepts at which the paper's pattern holds?

    python -m ventreserve.control.pattern_map --w-t 0 0.003 0.01 0.02 0.04 0.1 \\
        --w-b 0 0.03 0.06 0.1 0.15 --t-op-lim 25 25.25 25.5 26 --processes 2 \\
        --out docs/control_studies/pattern_map.csv --figure docs/control_studies/pattern_map.pdf

Every run is also written (``<out stem>_runs.csv``), so any point can be read seed by seed;
``--from-runs RUNS_CSV ...`` summarises and draws such tables again without running the grid,
pooling several (e.g. a point replicated on more seeds with ``--first-seed`` / ``--n-seeds``).
Runs of one (w_T, T_op,lim, gamma_b, gamma_o) point share a batch (w_B is a per-run value of
a batch); each run's result does not depend on its batch, so a point here gives the numbers
``cem_budget --set`` gives for it.
"""

from __future__ import annotations

import itertools
import logging
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.patches import Rectangle
from matplotlib.ticker import FuncFormatter, NullFormatter
from scipy import stats

from .. import ledger
from .calibrate import command_line_params, grid_parser, run_study, score, write_study_table
from .stage import TABLE4_PATTERN, per_seed_pattern
from .studies import POLICIES, study_runs

GRID = ("w_t", "w_b", "t_op_lim_c")  # the axes every run table has
DECAY_AXES = ("gamma_b", "gamma_o")   # barrier decay rates: axes of newer tables (config values if not swept)
GATES = ("battery_ok", "health_ok", "comfort_ok")
RUN_COLUMNS = (GRID + DECAY_AXES + ("policy", "seed", "t_b_max_c", "co2_peak_ppm", "t_op_rmse_c", "drive_energy_kwh")
               + GATES + ("feasible", "data_origin"))


def grid_runs(params: dict, w_t, w_b, t_op_lim, gamma_b=None, gamma_o=None) -> list[dict]:
    """The Table 4 runs (seven policies x the controller seeds) at every grid point, with the
    point's values as run overrides; decay rates not given stay at their config values."""
    cbf = params["control"]["cbf"]
    gamma_b = [cbf["gamma_battery"]] if gamma_b is None else gamma_b
    gamma_o = [cbf["gamma_comfort"]] if gamma_o is None else gamma_o
    base = [r for r in study_runs(params, "ablation") if r["policy"] in POLICIES]
    runs = []
    for wt, wb, lim, gb, go in itertools.product(w_t, w_b, t_op_lim, gamma_b, gamma_o):
        for r in base:
            runs.append({**r, "run_id": f"map:{len(runs):05d}", "w_t": float(wt), "w_b": float(wb),
                         "t_op_lim_c": float(lim), "gamma_b": float(gb), "gamma_o": float(go),
                         "weights": {"comfort_per_k2h": float(wt), "battery_per_k2h": float(wb)},
                         "limits": {"t_op_c": float(lim)},
                         "cbf": {"gamma_battery": float(gb), "gamma_comfort": float(go)}})
    return runs


def deal_batches(runs: list[dict], processes: int) -> list[list[dict]]:
    """The runs dealt to at most ``processes`` shares, a batch (one controller configuration:
    every axis but the per-run w_B, :func:`.stage.group_by_settings`) never split."""
    batches: dict[tuple, list[dict]] = {}
    for r in runs:
        batches.setdefault(tuple(r.get(k) for k in ("w_t", "t_op_lim_c") + DECAY_AXES), []).append(r)
    shares = [[] for _ in range(max(1, min(processes, len(batches))))]
    for i, batch in enumerate(batches.values()):
        shares[i % len(shares)].extend(batch)
    return shares


def run_grid(config_path: str, model_path: str, runs: list[dict], processes: int) -> pd.DataFrame:
    """Every run's result columns, in ``runs`` order; the shares of :func:`deal_batches` run
    in spawned worker processes (:func:`.calibrate.run_study`)."""
    return run_study(config_path, model_path, runs, deal_batches(runs, processes), RUN_COLUMNS)


def score_interval(proposed: pd.DataFrame, n_resamples: int, confidence: float, seed: int) -> tuple[float, float]:
    """Seed-bootstrap interval of the calibration score of one point's proposed runs (the seeds
    resampled together: peak, RMSE and energy of a seed stay paired)."""
    def statistic(peak, rmse, energy, axis=-1):
        return score({"t_b_max_c": np.mean(peak, axis=axis), "t_op_rmse_c": np.mean(rmse, axis=axis),
                      "drive_energy_kwh": np.mean(energy, axis=axis)})
    data = tuple(proposed[c].to_numpy(float) for c in ("t_b_max_c", "t_op_rmse_c", "drive_energy_kwh"))
    res = stats.bootstrap(data, statistic, paired=True, vectorized=True, n_resamples=n_resamples,
                          confidence_level=confidence, method="percentile", random_state=seed)
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def summarise(runs: pd.DataFrame, n_resamples: int = 2000, confidence: float = 0.95, seed: int = 0) -> pd.DataFrame:
    """One row per grid point: the proposed row (seed means), its score and score interval,
    ``ties_best``, the per-seed pattern count and, per policy, the seeds in which that row's
    gates are the paper's. Sorted by score."""
    need = set(RUN_COLUMNS) - set(DECAY_AXES)
    if need - set(runs.columns):
        raise ValueError(f"run table lacks column(s) {sorted(need - set(runs.columns))}")
    axes = list(GRID) + [a for a in DECAY_AXES if a in runs.columns]  # a table of 2026-12-22 has no decay axes
    rows = []
    for point, g in runs.groupby(axes, sort=True):
        missing = [p for p in POLICIES if not (g.policy == p).any()]
        if missing:
            raise ValueError(f"grid point {dict(zip(axes, point))}: no runs of {missing}")
        if g.duplicated(["policy", "seed"]).any():
            raise ValueError(f"grid point {dict(zip(axes, point))}: more than one run of a policy and seed")
        seeds = sorted(g.seed.unique())
        if any(set(g[g.policy == p].seed) != set(seeds) for p in POLICIES):
            raise ValueError(f"grid point {dict(zip(axes, point))}: the policies were not run with the same seeds")
        prop = g[g.policy == "proposed"]
        means = prop[["t_b_max_c", "co2_peak_ppm", "t_op_rmse_c", "drive_energy_kwh"]].mean()
        lo, hi = score_interval(prop, n_resamples, confidence, seed)
        row = {**dict(zip(axes, point)), **{f"proposed_{k}": float(v) for k, v in means.items()},
               "score": float(score(means)), "score_ci_low": lo, "score_ci_high": hi, "n_seeds": len(seeds),
               "pattern_n_seeds": int(sum(per_seed_pattern(g).values()))}
        # the per-seed pattern as a rate with its Wilson interval: a count of 10 seeds is coarse
        rate = stats.binomtest(row["pattern_n_seeds"], len(seeds)).proportion_ci(confidence, method="wilson")
        row["pattern_rate_ci_low"], row["pattern_rate_ci_high"] = float(rate.low), float(rate.high)
        for p in POLICIES:
            rp = g[g.policy == p]
            as_paper = (rp[list(GATES)].astype(bool) == list(TABLE4_PATTERN[p])).all(axis=1)
            row[f"{p}_as_paper_n_seeds"] = int(as_paper.sum())
        for p, col in (("comfort_cbf_only", "t_b_max_c"), ("battery_cbf_only", "t_op_rmse_c"),
                       ("no_cbf", "t_b_max_c"), ("no_cbf", "t_op_rmse_c")):
            row[f"{p}_{col}"] = float(g[g.policy == p][col].mean())
        row["data_origin"] = ledger.combine_origins(*sorted(set(g.data_origin)))
        rows.append(row)
    table = pd.DataFrame(rows).sort_values("score", kind="stable").reset_index(drop=True)
    best_high = float(table.loc[0, "score_ci_high"])
    table.insert(table.columns.get_loc("n_seeds"), "ties_best", table.score_ci_low <= best_high)
    return table


def draw(table: pd.DataFrame, committed: dict, target_n_seeds: int):
    """(a) per-seed pattern count against the calibration score of every grid point; (b) the
    two rows the pattern turns on, as the seeds in which each fails as in the paper (bubble
    area: grid points at that count); the paper's Table 4 is the top right corner."""
    from ..paper import style

    fig, (ax, bx) = style.figure(2.9, ncols=2)
    n = int(table.n_seeds.max())
    tie = table.ties_best.astype(bool)
    series = ((tie, style.BATTERY_BLUE, None, -0.15, "ties the best proposed row"),
              (~tie, style.NEUTRAL_GREY, "none", 0.15, "other grid points"))
    for mask, colour, face, dx, name in series:
        g = table[mask]
        ax.plot(g.score, g.pattern_n_seeds, "o", ms=4, color=colour, mfc=face, label=name)
        counts = g.groupby(["battery_cbf_only_as_paper_n_seeds", "comfort_cbf_only_as_paper_n_seeds"]).size()
        for (xb, yc), k in counts.items():
            bx.plot(xb + dx, yc, "o", ms=3 + 2.2 * np.sqrt(k), color=colour, mfc=face, alpha=0.8)
    at = pd.Series(True, index=table.index)
    for axis, value in committed.items():
        if axis in table.columns:
            at &= table[axis] == value
    here = table[at]
    if len(here):
        ax.plot(here.score, here.pattern_n_seeds, "*", ms=10, color=style.AMBER, label="committed calibration")
        bx.plot(here.battery_cbf_only_as_paper_n_seeds, here.comfort_cbf_only_as_paper_n_seeds, "*", ms=10,
                color=style.AMBER)
    ax.set_xscale("log")
    # plain tick labels: matplotlib's 10^k labels draw the exponent in a small script font
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    top = max(n, target_n_seeds)
    ax.set_ylim(-0.5, top + 3.5)
    style.limit_line(ax, target_n_seeds, f"issue: {target_n_seeds} of {n}", colour=style.RISK_RED)
    ax.set_xlabel("calibration score of the proposed row")
    ax.set_ylabel(f"seeds with Table 4's pattern (of {n})")
    ax.legend(fontsize=style.MIN_FONT_PT, loc="upper left", framealpha=0.9)
    style.panel_label(ax, "a")
    bx.add_patch(Rectangle((target_n_seeds - 0.5, target_n_seeds - 0.5), top - target_n_seeds + 1.5,
                           top - target_n_seeds + 1.5, color=style.RISK_RED, alpha=0.12, lw=0))
    bx.text(top + 0.8, target_n_seeds - 0.7, "paper's rows", ha="right", va="top", color=style.RISK_RED,
            fontsize=style.SMALL_FONT_PT)
    bx.set_xlim(-1.0, top + 1.0)
    bx.set_ylim(-1.0, top + 1.0)
    bx.set_xlabel(style.label("battery-CBF-only: comfort fails", "seeds"))
    bx.set_ylabel(style.label("comfort-CBF-only: battery fails", "seeds"))
    style.panel_label(bx, "b")
    style.mark_synthetic(fig, "synthetic" if "synthetic" in set(table.data_origin) else "real")
    return fig


def main(argv=None):
    ap = grid_parser(__doc__, required=False)
    ap.add_argument("--t-op-lim", type=float, nargs="+", help="comfort barrier limits T_op,lim [C]")
    ap.add_argument("--gamma-b", type=float, nargs="+", help="battery barrier decay rates per step (default: config)")
    ap.add_argument("--gamma-o", type=float, nargs="+", help="comfort barrier decay rates per step (default: config)")
    ap.add_argument("--processes", type=int, default=1, help="worker processes (one core each)")
    ap.add_argument("--first-seed", type=int, help="controller seeds FIRST .. FIRST + n_seeds - 1 instead of the "
                    "config's (to replicate chosen points on fresh seeds)")
    ap.add_argument("--n-seeds", type=int, help="controller seeds per policy and point (default: config)")
    ap.add_argument("--from-runs", type=Path, nargs="+", metavar="RUNS_CSV",
                    help="summarise (and draw) run tables this tool wrote, instead of running the grid; several "
                         "tables are pooled (a point's seeds add up; a seed run twice is refused)")
    ap.add_argument("--out", required=True, help="one row per grid point (CSV); the runs go to <stem>_runs.csv")
    ap.add_argument("--figure", help="figure PDF (the PNG is written next to it)")
    ap.add_argument("--target-seeds", type=int, default=9, help="the line drawn in (a): issue 10 asks for 9 of 10")
    a = ap.parse_args(argv)
    grid = {"--w-t": a.w_t, "--w-b": a.w_b, "--t-op-lim": a.t_op_lim}
    if a.from_runs is None and any(v is None for v in grid.values()):
        ap.error(f"the grid needs {', '.join(k for k, v in grid.items() if v is None)} (or --from-runs)")
    if a.from_runs is not None and any(v is not None for v in [*grid.values(), a.gamma_b, a.gamma_o, a.first_seed,
                                                               a.n_seeds]):
        ap.error("--from-runs reads its grid and seeds from the run table; leave out --w-t, --w-b, --t-op-lim, "
                 "--gamma-*, --first-seed, --n-seeds")
    if a.n_seeds is not None and a.n_seeds < 2:
        ap.error("--n-seeds must be at least 2 (the score interval resamples seeds)")
    for path in a.from_runs or []:
        if not path.is_file():
            ap.error(f"--from-runs: no file {path}")
    if a.processes < 1:
        ap.error("--processes must be at least 1")
    if a.figure and not a.figure.endswith(".pdf"):
        ap.error(f"--figure {a.figure}: name the PDF (the PNG goes next to it)")
    if a.from_runs is None and min(a.w_t + a.w_b) < 0:
        ap.error("--w-t, --w-b: prices are not negative")
    if any(not 0 < g < 1 for g in (a.gamma_b or []) + (a.gamma_o or [])):
        ap.error("--gamma-b, --gamma-o: decay rates lie in (0, 1) (paper Eqs. 10-11)")
    params = command_line_params(a.config)
    logging.getLogger("fontTools").setLevel(logging.WARNING)  # its font subsetting logs every table at INFO
    out = Path(a.out)
    if a.first_seed is not None:
        params["seeds"]["controller"] = a.first_seed
    if a.n_seeds is not None:
        params["control"]["batch"]["n_seeds"] = a.n_seeds
    version = ledger.code_version()  # the code that runs, before any table (some may be tracked) is rewritten
    if a.from_runs is None:
        runs = grid_runs(params, a.w_t, a.w_b, a.t_op_lim, a.gamma_b, a.gamma_o)
        n_points = len({tuple(r[k] for k in GRID + DECAY_AXES) for r in runs})
        logging.info("%d grid points x %d runs = %d closed-loop runs on %d process(es)", n_points,
                     len(runs) // n_points, len(runs), a.processes)
        t0 = time.perf_counter()
        table = run_grid(a.config, a.model, runs, a.processes)
        logging.info("all runs in %.1f s", time.perf_counter() - t0)
        write_study_table(out.with_name(out.stem + "_runs.csv"), table, "ventreserve.control.pattern_map", argv,
                          a.config, a.model, params, code_version=version)
        extra = ()
    else:
        table, extra = pd.concat([pd.read_csv(p) for p in a.from_runs], ignore_index=True), tuple(a.from_runs)
    r = params["control"]["robustness"]
    try:
        summary = summarise(table, int(r["n_bootstrap"]), float(r["ci_level"]), int(params["seeds"]["robustness"]))
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    write_study_table(out, summary, "ventreserve.control.pattern_map", argv, a.config, a.model, params, extra,
                      version)
    shown = [k for k in GRID + DECAY_AXES if k in summary.columns] + [
        "proposed_t_b_max_c", "proposed_t_op_rmse_c", "proposed_drive_energy_kwh", "score", "ties_best",
        "pattern_n_seeds"]
    print(summary[shown].round(4).to_string(index=False))
    if a.figure:
        from ..paper import style

        c = params["control"]
        committed = {"w_t": c["weights"]["comfort_per_k2h"], "w_b": c["weights"]["battery_per_k2h"],
                     "t_op_lim_c": c["limits"]["t_op_c"], "gamma_b": c["cbf"]["gamma_battery"],
                     "gamma_o": c["cbf"]["gamma_comfort"]}
        style.save(draw(summary, committed, a.target_seeds), a.figure)
    return 0


if __name__ == "__main__":
    sys.exit(main())
