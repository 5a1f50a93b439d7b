"""The surrogate's training seed: do Table 4 and Section 5.4 hold for another trained surrogate?

The controller plans on a surrogate trained once (config ``seeds.surrogate``). That seed draws
the training trajectories, the initial weights and the minibatch order, so the trained
surrogate is itself a stochastic result, and the values calibrated on the proposed controller
(w_T, w_B, the barrier rates, T_op,lim; docs/control.md) were calibrated with that one
surrogate. This study trains the surrogate again with other seeds (the workflow's own
training, ``stage.train_stage``, with the same config and cell file) and runs the Table 4
ablation, and optionally the 21 robustness cases and the w_B sweep, with each, over the
config's controller seeds. Run it in a built checkout (it reads the cell fit the config names):

    python -m ventreserve.control.surrogate_seeds --seeds 7 8 9 10 11 12 13 14 15 16 \\
        --studies ablation robustness wb_sweep --processes 2 --models results/control/surrogate_seeds \\
        --out docs/control_studies/surrogate_seeds.csv --figure docs/control_studies/surrogate_seeds.pdf

It writes, beside ``--out`` (one row per surrogate seed: training error, Table 4 pattern
seeds, the proposed row, robustness statistics), ``<stem>_table4.csv`` (one row per surrogate
seed and policy: seed means and spread, gates per seed, seeds whose gates are the paper's) and
``<stem>_wb_sweep.csv`` (one row per surrogate seed, policy and w_B) and ``<stem>_runs.csv``
(every run). It measures; the config is not changed.
"""

from __future__ import annotations

import argparse
import copy
import json
import logging
import sys
import time
import types
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import pandas as pd

from .. import ledger
from .calibrate import command_line_params, write_study_table
from .stage import (GATES, METRICS, TABLE4_PATTERN, execute_runs, per_seed_pattern, robustness_summary, seed_means,
                    train_stage)
from .studies import POLICIES, study_runs

MODULE = "ventreserve.control.surrogate_seeds"
STUDIES = ("ablation", "robustness", "wb_sweep")
RUN_COLUMNS = ("study", "name", "policy", "seed", "battery_per_k2h", *METRICS, *GATES, "data_origin")


def model_paths(models_dir, seed: int) -> tuple[Path, Path]:
    """Where the surrogate trained with ``seed`` is written: ``surrogate_seed<seed>.pt`` and its
    metrics JSON."""
    d = Path(models_dir)
    return d / f"surrogate_seed{seed}.pt", d / f"surrogate_seed{seed}.json"


def study_run_list(params: dict, studies) -> list[dict]:
    """The runs of ``studies`` as the workflow defines them (Table 4: its seven policies only;
    the planning-barrier extension is not a Table 4 row)."""
    runs = []
    for study in studies:
        runs += [r for r in study_runs(params, study) if study != "ablation" or r["policy"] in POLICIES]
    return runs


def _train_and_run(job):
    """One worker's surrogate seeds, one after another: train (the workflow's training with
    ``seeds.surrogate`` set), then every run with that model. Module level, so that a spawned
    worker can unpickle it."""
    config_path, models_dir, seeds, runs = job
    params = command_line_params(config_path)
    # the training's stage logger writes to stderr and its log file itself: not again through the root
    logging.getLogger("ventreserve.control.surrogate").propagate = False
    out = []
    for seed in seeds:
        p = copy.deepcopy(params)
        p["seeds"]["surrogate"] = int(seed)
        model, metrics = model_paths(models_dir, seed)
        t0 = time.perf_counter()
        train_stage(p, None, types.SimpleNamespace(model=str(model), metrics=str(metrics)),
                    str(Path(models_dir) / f"surrogate_seed{seed}.log"))
        train_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        done = []
        for study in dict.fromkeys(r["study"] for r in runs):  # one batch per study, as the workflow's jobs
            done += execute_runs(params, str(model), [r for r in runs if r["study"] == study],
                                 logging.getLogger(__name__))
        logging.info("surrogate seed %d: trained in %.1f s, %d runs in %.1f s", seed, train_s, len(runs),
                     time.perf_counter() - t0)
        out.append((seed, str(metrics), [{"surrogate_seed": int(seed), **{k: res.get(k) for k in RUN_COLUMNS}}
                                         for _, res in done]))
    return out


def run_all(config_path: str, models_dir, seeds, runs: list[dict], processes: int):
    """``(runs table, {seed: metrics file})``: each surrogate seed trained and run in one of at
    most ``processes`` spawned workers (seeds dealt in turn; a result does not depend on the
    worker)."""
    shares = [list(seeds[i::processes]) for i in range(min(processes, len(seeds)))]
    jobs = [(config_path, str(models_dir), share, runs) for share in shares]
    if len(jobs) == 1:
        parts = [_train_and_run(jobs[0])]
    else:
        with ProcessPoolExecutor(len(jobs), mp_context=get_context("spawn")) as pool:
            parts = list(pool.map(_train_and_run, jobs))
    done = {seed: (metrics, rows) for part in parts for seed, metrics, rows in part}
    table = pd.DataFrame([row for seed in seeds for row in done[seed][1]])
    return table, {seed: done[seed][0] for seed in seeds}


def table4_rows(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per surrogate seed and Table 4 policy: seed means, spread and gate counts
    (:func:`.stage.seed_means`), and ``paper_gates_n_seeds``, the controller seeds in which the
    row passes and fails its gates exactly as the paper's row does."""
    frames = []
    abl = runs[runs.study == "ablation"]
    for seed, g in abl.groupby("surrogate_seed", sort=False):
        means = seed_means(g, "policy")
        match = {p: int(sum(tuple(bool(r[k]) for k in ("battery_ok", "health_ok", "comfort_ok")) == TABLE4_PATTERN[p]
                            for _, r in g[g.policy == p].iterrows())) for p in means.policy}
        frames.append(means.assign(surrogate_seed=int(seed), paper_gates_n_seeds=means.policy.map(match),
                                   data_origin=ledger.combine_origins(*sorted(set(g.data_origin)))))
    table = pd.concat(frames, ignore_index=True)
    order = {p: i for i, p in enumerate(POLICIES)}
    table = table.sort_values(["surrogate_seed", "policy"], key=lambda s: s.map(order) if s.name == "policy" else s)
    cols = ["surrogate_seed", "policy", *METRICS, *GATES, "paper_gates_n_seeds"]
    return table[cols + [c for c in table.columns if c not in cols]].reset_index(drop=True)


def wb_sweep_rows(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per surrogate seed, policy and reserve price w_B of the w_B sweep: seed means,
    spread and gate counts (:func:`.stage.seed_means`)."""
    wb = runs[runs.study == "wb_sweep"]
    frames = [seed_means(g, "name").merge(g.groupby("name", sort=False)[["policy", "battery_per_k2h"]].first()
                                          .reset_index(), on="name")
              .assign(surrogate_seed=int(seed), data_origin=ledger.combine_origins(*sorted(set(g.data_origin))))
              for seed, g in wb.groupby("surrogate_seed", sort=False)]
    table = pd.concat(frames, ignore_index=True).sort_values(["surrogate_seed", "policy", "battery_per_k2h"])
    cols = ["surrogate_seed", "policy", "battery_per_k2h", *METRICS, *GATES]
    return table[cols + [c for c in table.columns if c not in cols + ["name"]]].reset_index(drop=True)


def surrogate_rows(runs: pd.DataFrame, table4: pd.DataFrame, metrics: dict, robustness: dict | None,
                   bootstrap_seed: int) -> pd.DataFrame:
    """One row per surrogate seed: its held-out 60-step open-loop RMSE (battery, cabin air),
    the controller seeds in which all of Table 4 matches the paper, the proposed row (seed
    means and spread), the drive-energy saving against fixed maximum cooling, and (if run) the
    Section 5.4 statistics (:func:`.stage.robustness_summary`)."""
    rows = []
    for seed, g in runs.groupby("surrogate_seed", sort=False):
        m = json.loads(Path(metrics[seed]).read_text()) if isinstance(metrics[seed], (str, Path)) else metrics[seed]
        row = {"surrogate_seed": int(seed),
               "open_loop_rmse_t_b_c": m["open_loop_rmse"]["prior_residual"]["t_b_c"],
               "open_loop_rmse_t_a_c": m["open_loop_rmse"]["prior_residual"]["t_a_c"]}
        abl = g[g.study == "ablation"]
        if len(abl):
            pattern = per_seed_pattern(abl)
            t4 = table4[table4.surrogate_seed == seed].set_index("policy")
            row.update({"n_controller_seeds": len(pattern), "table4_pattern_n_seeds": sum(pattern.values())})
            for p in POLICIES:
                if p in t4.index:
                    row[f"{p}_paper_gates_n_seeds"] = int(t4.loc[p, "paper_gates_n_seeds"])
            if "proposed" in t4.index:
                prop = t4.loc["proposed"]
                for k in METRICS:
                    row.update({f"proposed_{k}": prop[k], f"proposed_{k}_seed_min": prop[f"{k}_seed_min"],
                                f"proposed_{k}_seed_max": prop[f"{k}_seed_max"]})
                row["proposed_feasible_n_seeds"] = int(prop["feasible_n_seeds"])
                if "fixed_max_compressor" in t4.index:
                    fixed = t4.loc["fixed_max_compressor", "drive_energy_kwh"]
                    row["energy_saving_pct"] = 100.0 * (1.0 - prop["drive_energy_kwh"] / fixed)
        rob = g[g.study == "robustness"].rename(columns={"name": "case"})
        if len(rob) and robustness is not None:
            s = robustness_summary(rob, robustness, bootstrap_seed)
            row.update({f"robustness_{k}": s[k] for k in (
                "n_cases", "feasible_pct", "battery_safe_pct", "n_cases_feasible_every_seed", "t_b_peak_mean",
                "t_b_peak_ci_low", "t_b_peak_ci_high", "t_b_peak_max", "t_op_rmse_mean", "co2_peak_mean")})
        row["data_origin"] = ledger.combine_origins(*sorted(set(g.data_origin)))
        rows.append(row)
    return pd.DataFrame(rows)


def draw(table4: pd.DataFrame, battery_gate_c: float, rmse_gate_c: float, pipeline_seed: int):
    """(a) peak pack temperature, (b) comfort RMSE of the Table 4 rows whose gate each barrier
    decides, against the surrogate's training seed: seed means with min-max bars over the
    controller seeds, a hollow marker where the row's gates differ from the paper's in some
    controller seed, the gates, and the workflow's own surrogate marked."""
    from ..paper import style

    from matplotlib.lines import Line2D

    fig, (ax, bx) = style.figure(3.0, ncols=2)
    series = (("proposed", style.BATTERY_BLUE, "o"), ("comfort_cbf_only", style.RISK_RED, "s"),
              ("battery_cbf_only", style.HEALTH_GREEN, "^"), ("no_cbf", style.NEUTRAL_GREY, "D"))
    seeds = sorted(table4.surrogate_seed.unique())
    pos = {s: i for i, s in enumerate(seeds)}
    handles = []
    for k, (policy, colour, marker) in enumerate(series):
        t = table4[table4.policy == policy]
        if not len(t):
            continue
        handles.append(Line2D([], [], ls="none", marker=marker, ms=3.5, color=colour, label=policy))
        x = t.surrogate_seed.map(pos) + (k - 1.5) * 0.12
        paper_like = t.paper_gates_n_seeds == t.n_seeds
        for axis, metric in ((ax, "t_b_max_c"), (bx, "t_op_rmse_c")):
            mean = t[metric]
            err = [(mean - t[f"{metric}_seed_min"]).clip(lower=0), (t[f"{metric}_seed_max"] - mean).clip(lower=0)]
            axis.errorbar(x, mean, yerr=err, fmt="none", lw=0.8, capsize=1.5, color=colour)
            for mask, fill in ((paper_like, colour), (~paper_like, "white")):
                axis.plot(x[mask], mean[mask], marker, ms=3.5, color=colour, mfc=fill)
    handles.append(Line2D([], [], ls="none", marker="o", ms=3.5, color=style.NEUTRAL_GREY, mfc="white",
                          label="hollow: gates not as the paper's in every seed"))
    # the gates' labels go in the legend: on panel (a) the seed bars cross the gate line everywhere
    for axis, value in ((ax, battery_gate_c), (bx, rmse_gate_c)):
        axis.axhline(value, color=style.RISK_RED, lw=1.0, ls="--")
    handles.append(Line2D([], [], ls="--", lw=1.0, color=style.RISK_RED,
                          label=f"gates: (a) battery {battery_gate_c:g} °C, (b) comfort {rmse_gate_c:g} °C"))
    for axis in (ax, bx):
        axis.set_xticks(range(len(seeds)), [f"{s}*" if s == pipeline_seed else str(s) for s in seeds])
        axis.set_xlabel("training seed (* the workflow's)")
    ax.set_ylabel(style.label("peak battery temperature", "°C"))
    bx.set_ylabel(style.label("operative-temperature RMSE", "°C"))
    fig.legend(handles=handles, fontsize=style.MIN_FONT_PT, loc="outside lower center", ncols=3,
               frameon=False)
    style.panel_label(ax, "a")
    style.panel_label(bx, "b")
    style.mark_synthetic(fig, "synthetic" if "synthetic" in set(table4.data_origin) else "real")
    return fig


def _save_figure(table4: pd.DataFrame, params: dict, figure) -> None:
    from ..paper import style

    g = params["control"]["gates"]
    style.save(draw(table4, float(g["battery_max_c"]), float(g["t_op_rmse_max_c"]), int(params["seeds"]["surrogate"])),
               figure)


def redraw(table4_csv, figure, config, ap) -> int:
    """The figure again from a ``<stem>_table4.csv`` of this study, without a run (its gates and
    the workflow's surrogate seed from ``config``)."""
    path = Path(table4_csv)
    if not path.is_file():
        ap.error(f"--redraw-from {table4_csv}: no such file")
    table4 = pd.read_csv(path)
    missing = {"surrogate_seed", "policy", "paper_gates_n_seeds", "n_seeds", "data_origin"} - set(table4.columns)
    if missing:
        ap.error(f"--redraw-from {table4_csv}: not a surrogate-seed Table 4 table (no {', '.join(sorted(missing))})")
    _save_figure(table4, command_line_params(config), figure)
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--seeds", type=int, nargs="+", help="surrogate training seeds")
    ap.add_argument("--studies", nargs="+", choices=STUDIES, default=["ablation"])
    ap.add_argument("--processes", type=int, default=1, help="worker processes (one core each)")
    ap.add_argument("--models", help="folder for the trained surrogates (surrogate_seed<N>.pt|json)")
    ap.add_argument("--out",
                    help="one row per surrogate seed (CSV); <stem>_table4.csv, <stem>_wb_sweep.csv, <stem>_runs.csv")
    ap.add_argument("--figure", help="figure PDF (the PNG is written next to it); needs the ablation study")
    ap.add_argument("--redraw-from", metavar="TABLE4_CSV",
                    help="no runs: draw --figure from a <stem>_table4.csv this study wrote")
    a = ap.parse_args(argv)
    logging.getLogger("fontTools").setLevel(logging.WARNING)  # its PDF font subsetting logs every glyph
    if a.figure and not a.figure.endswith(".pdf"):
        ap.error(f"--figure {a.figure}: name the PDF (the PNG goes next to it)")
    if a.redraw_from:
        if not a.figure or a.seeds or a.out or a.models:
            ap.error("--redraw-from takes --figure (and --config) only")
        return redraw(a.redraw_from, a.figure, a.config, ap)
    for name in ("seeds", "models", "out"):
        if not getattr(a, name):
            ap.error(f"the following arguments are required: --{name}")
    if len(set(a.seeds)) != len(a.seeds):
        ap.error(f"--seeds {a.seeds}: a seed is given twice")
    if a.processes < 1:
        ap.error("--processes must be at least 1")
    if a.figure and "ablation" not in a.studies:
        ap.error("--figure draws Table 4's rows: --studies must include ablation")
    params = command_line_params(a.config)
    cell = Path(params["plant"]["battery"]["cell_params_file"])
    if not cell.is_file():
        ap.error(f"the config's cell parameter file {cell} is missing: build it first (./run.sh snakemake -j2 "
                 f"{cell}) or run from the checkout that has it")
    runs = study_run_list(params, a.studies)
    version = ledger.code_version()  # the code that runs, before any table (some may be tracked) is rewritten
    Path(a.models).mkdir(parents=True, exist_ok=True)
    logging.info("%d surrogate seeds x %d runs = %d closed-loop runs on %d process(es)", len(a.seeds), len(runs),
                 len(a.seeds) * len(runs), a.processes)
    t0 = time.perf_counter()
    table, metrics = run_all(a.config, a.models, list(a.seeds), runs, a.processes)
    logging.info("all surrogates and runs in %.1f s", time.perf_counter() - t0)
    out = Path(a.out)
    model_files = [model_paths(a.models, s)[0] for s in a.seeds]
    write_study_table(out.with_name(out.stem + "_runs.csv"), table, MODULE, argv, a.config, str(model_files[0]),
                      params, model_files[1:], version)
    t4 = table4_rows(table) if "ablation" in a.studies else pd.DataFrame()
    if len(t4):
        write_study_table(out.with_name(out.stem + "_table4.csv"), t4, MODULE, argv, a.config, str(model_files[0]),
                          params, model_files[1:], version)
    if "wb_sweep" in a.studies:
        write_study_table(out.with_name(out.stem + "_wb_sweep.csv"), wb_sweep_rows(table), MODULE, argv, a.config,
                          str(model_files[0]), params, model_files[1:], version)
    summary = surrogate_rows(table, t4, metrics, params["control"]["robustness"], int(params["seeds"]["robustness"]))
    write_study_table(out, summary, MODULE, argv, a.config, str(model_files[0]), params, model_files[1:], version)
    print(summary.drop(columns="data_origin").round(3).T.to_string())
    if a.figure:
        _save_figure(t4, params, a.figure)
    return 0


if __name__ == "__main__":
    sys.exit(main())
