#!/usr/bin/env python
"""Calibrate the plant's free parameters to the paper's Section 5.1 mechanism numbers.

The paper does not publish its cabin solar split, the trim node's film, the battery
thermostat, the event timing or the initial pack / trim temperatures of the mechanism case.
The plant is the paper's (the cabin loop holds operative temperature at
control.setpoints.t_op_set_c, see docs/plant.md). This script finds values for them, inside
physically plausible bounds, that make the shared plant reproduce the published peaks
(39.96 / 40.02 / 40.18 C), battery bus (575 / 529 / 396 W) and cabin bus (1834 -> 2287 W)
at f = 0.30 / 0.43 / 0.80, with scipy least_squares. It prints the values; a person copies
them (rounded, with the reason) into config/config.yaml. It is not part of `all`: the
calibration is a modelling decision, recorded in config, not a result.

Run (scipy's trust-region fit from the config's own values; the same end point on one machine,
not across machines, whose last-bit differences send the fit along another path: docs/plant.md):
    ./run.sh snakemake --version >/dev/null   # the environment, once
    .venv/bin/python scripts/calibrate_mechanism.py            # fit, print values and numbers
    .venv/bin/python scripts/calibrate_mechanism.py --json results/calibration/mechanism_fit.json
    .venv/bin/python scripts/calibrate_mechanism.py --check    # config as it is vs the paper
    .venv/bin/python scripts/calibrate_mechanism.py --starts 8 --json results/calibration/multistart.json
                                         # 8 seeded starts in the bounds: how many calibrations meet the paper
    .venv/bin/python scripts/calibrate_mechanism.py --peak-scale-k 0.03 0.02 0.01 \
        --recheck-cell results/battery/p42a_fit.json
                                         # the peaks weighed as the config's fit did, and more; each end
                                         # point checked also with the workflow's fitted cell
The fit stops where it starts once the event timing sits on the 5 s step grid (the objective
is flat in it there); the values in config were fitted from the earlier calibration, and
docs/plant.md gives that command (--start NAME=VALUE for each value) so it can be rerun.
--check runs no fit: it simulates the config's values and compares every Section 5.1 number
with the published value and the tolerance of issue 2 (exit status 1 if any misses); it also
shows each number against the claims report's stricter tolerance (paper/claims.yaml), which
does not change the exit status.
"""

from __future__ import annotations

import argparse
import copy
import functools
import json
import math
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import qmc

from ventreserve import ledger
from ventreserve.config_io import load_config
from ventreserve.paper.claims import load_claims
from ventreserve.plant import bus, plant_params
from ventreserve.plant.mechanism import crossing_fraction, gain_study, run_case, summarise
from ventreserve.plant.parameters import read_cell_params
from ventreserve.plant.scenario import StressCase

ROOT = Path(__file__).resolve().parents[1]
FRACTIONS = [0.30, 0.43, 0.80]
# Published values (paper Section 5.1; the f = 0.43 cabin bus is interpolated on the
# fresh-air enthalpy slope, the paper gives only the f = 0.30 and 0.80 ends).
T_B_PEAK_C = np.array([39.96, 40.02, 40.18])
Q_BAT_MEAN_W = np.array([575.0, 529.0, 396.0])
Q_CAB_MEAN_W = np.array([1834.0, 1834.0 + 0.13 * (2287.0 - 1834.0) / 0.5, 2287.0])

# name, where in config, lower bound, upper bound (plausibility limits)
FREE = [
    ("solar_air_area_m2", ("plant", "cabin"), 0.2, 1.5),
    ("t_b0_c", ("stress_case",), 25.0, 39.0),
    ("t_bat_set_c", ("plant", "allocation"), 25.0, 39.0),
    ("event_start_s", ("stress_case",), 300.0, 1900.0),
    ("event_duration_s", ("stress_case",), 60.0, 900.0),
    ("t_tr0_c", ("stress_case",), 24.0, 45.0),
    ("solar_trim_area_m2", ("plant", "cabin"), 0.2, 1.5),
    ("h_trim_air_w_per_k", ("plant", "cabin"), 20.0, 120.0),
]


def with_values(cfg: dict, x) -> dict:
    c = copy.deepcopy(cfg)
    for (name, where, _, _), v in zip(FREE, x):
        node = c
        for k in where:
            node = node[k]
        node[name] = float(v)
    return c


def evaluate(cfg: dict, cell: dict, x):
    c = with_values(cfg, x)
    out = run_case(plant_params(c, cell=cell), StressCase.from_config(c["stress_case"]),
                   FRACTIONS)
    return out["t_b_c"].max(axis=0), out["q_bat_w"].mean(axis=0), out["q_cab_w"].mean(axis=0)


# The fit weighs a peak-temperature miss of PEAK_SCALE_K as much as 1.5 % of the battery or the
# cabin bus (the config's values were fitted so). --peak-scale-k changes it: 0.01 K weighs the
# peaks three times as much, as the claims report's +-0.02 K (paper/claims.yaml mech_t_b) asks.
PEAK_SCALE_K = 0.03
BUS_SCALE = 0.015


def residuals(cfg, cell, x, peak_scale_k: float = PEAK_SCALE_K):
    t_b, q_bat, q_cab = evaluate(cfg, cell, x)
    return np.concatenate([(t_b - T_B_PEAK_C) / peak_scale_k, (q_bat / Q_BAT_MEAN_W - 1) / BUS_SCALE,
                           (q_cab / Q_CAB_MEAN_W - 1) / BUS_SCALE])


# The check: published value, tolerance (issue 2, "What it must reach"), as (kind, value).
CHECK_FRACTIONS = [0.30, 0.43, 0.80]
CHECKS = [
    *[(f"t_b_peak_c f={f:.2f}", "t_b_peak_c", f, v, ("abs", 0.10)) for f, v in zip(CHECK_FRACTIONS, T_B_PEAK_C)],
    *[(f"co2_peak_ppm f={f:.2f}", "co2_peak_ppm", f, v, ("rel", 0.03)) for f, v in zip(CHECK_FRACTIONS, [1219, 978, 720])],
    *[(f"q_bat_mean_w f={f:.2f}", "q_bat_mean_w", f, v, ("rel", 0.05)) for f, v in zip(CHECK_FRACTIONS, Q_BAT_MEAN_W)],
    ("q_cab_mean_w f=0.30", "q_cab_mean_w", 0.30, 1834.0, ("rel", 0.05)),
    ("q_cab_mean_w f=0.80", "q_cab_mean_w", 0.80, 2287.0, ("rel", 0.05)),
    ("q_residual_mean_w f=0.30", "q_residual_mean_w", 0.30, 1566.0, ("rel", 0.05)),
    ("q_residual_mean_w f=0.80", "q_residual_mean_w", 0.80, 1113.0, ("rel", 0.05)),
]


@functools.lru_cache(maxsize=None)  # check() asks for them on every end point of a fit
def claims_tolerances(claims_path: Path = ROOT / "paper" / "claims.yaml") -> dict:
    """The claims report's tolerance of each checked Section 5.1 number, keyed ``(column,
    fresh fraction)``: the claim ``mechanism.shared.fXXX.<column>`` of paper/claims.yaml (stricter
    than issue 2's: 0.02 K on a peak, to resolve the 0.06 K crossing, and 2 % on a bus)."""
    by_key = {c.key: c.tolerance for c in load_claims(claims_path).claims}
    return {(col, f): by_key[f"mechanism.shared.f{round(f * 100):03d}.{col}"] for _, col, f, _, _ in CHECKS}


def check(cfg: dict, cell: dict) -> list[dict]:
    """Every Section 5.1 number of the config as it is: published, rebuilt, tolerance, ok (issue 2's
    tolerance), and each number of the paper also against the claims report's (``claims_ok``)."""
    plant = plant_params(cfg, cell=cell)
    case = StressCase.from_config(cfg["stress_case"])
    fractions = list(cfg["mechanism"]["fresh_fractions"])
    s = summarise(run_case(plant, case, fractions, bus.SHARED), fractions, "shared").set_index("fresh_fraction")
    rows = []
    claims_tol = claims_tolerances()
    for name, col, f, published, (kind, tol) in CHECKS:
        value = float(s.loc[f, col])
        err = abs(value - published) if kind == "abs" else abs(value / published - 1.0)
        rows.append({"quantity": name, "published": float(published), "rebuilt": value,
                     "tolerance": f"+-{tol}{'' if kind == 'abs' else ' rel'}",
                     "ok": bool(err <= tol)})
        rows[-1].update(claims_tolerance=claims_tol[col, f].describe().replace("±", "+-"),
                        claims_ok=bool(claims_tol[col, f].within(published, value)))
    f_cross = crossing_fraction(s.index, s.t_b_peak_c, 40.0)
    rows.append({"quantity": "40 C crossing fraction", "published": "0.30-0.43", "rebuilt": f_cross,
                 "tolerance": "in (0.30, 0.43]", "ok": f_cross is not None and 0.30 < f_cross <= 0.43})
    g = gain_study(plant, case, cfg["mechanism"]["gain_study_fresh_fraction"], cfg["mechanism"]["gain_scales"])
    lo, hi = float(g.t_b_peak_c.min()), float(g.t_b_peak_c.max())
    rows.append({"quantity": "gain study T_b peak range", "published": "40.02-40.06", "rebuilt": f"{lo:.3f}-{hi:.3f}",
                 "tolerance": "+-0.05, all >= 40", "ok": lo >= 40.02 - 0.05 and hi <= 40.06 + 0.05 and lo >= 40.0})
    return rows


def on_step_grid(values: dict, dt_s: float) -> dict:
    """``values`` (keyed like :func:`fit`'s) with the event start and duration moved to the plant's
    step grid without changing which steps are in the event: the plant steps at t = k dt and
    counts a step in the event when start <= t < start + duration (scenario.py), so the first event
    step is the start rounded up and the first step after it the end rounded up. A fit ends between
    grid points (the objective is flat there); these are the values to copy into the config."""
    start_key, dur_key = "stress_case.event_start_s", "stress_case.event_duration_s"
    first = math.ceil(values[start_key] / dt_s - 1e-9) * dt_s
    after = math.ceil((values[start_key] + values[dur_key]) / dt_s - 1e-9) * dt_s
    return {**values, start_key: float(first), dur_key: float(after - first)}


def fit(cfg: dict, cell: dict, start: dict | None = None, peak_scale_k: float = PEAK_SCALE_K):
    """Least-squares fit of FREE from the config's values (or ``start``, keyed like the
    printed names, e.g. ``plant.cabin.solar_air_area_m2``), a peak miss of ``peak_scale_k``
    weighing as much as a relative bus miss of ``BUS_SCALE``. Returns (values, numbers, result)."""
    start = dict(start or {})
    x0 = []
    for name, where, _, _ in FREE:
        node = cfg
        for k in where:
            node = node[k]
        x0.append(float(start.pop(f"{'.'.join(where)}.{name}", node[name])))
    if start:
        raise SystemExit(f"--start names no free value: {', '.join(start)}; free: "
                         + ", ".join(f"{'.'.join(w)}.{n}" for n, w, _, _ in FREE))
    lo = [f[2] for f in FREE]
    hi = [f[3] for f in FREE]
    res = least_squares(lambda x: residuals(cfg, cell, x, peak_scale_k), np.clip(x0, lo, hi), bounds=(lo, hi),
                        diff_step=1e-3)
    t_b, q_bat, q_cab = evaluate(cfg, cell, res.x)
    values = {f"{'.'.join(where)}.{name}": float(v) for (name, where, _, _), v in zip(FREE, res.x)}
    at_bound = [k for k, v, (_, _, a, b) in zip(values, res.x, FREE) if min(v - a, b - v) < 1e-6 * (b - a)]
    numbers = {"fractions": FRACTIONS, "t_b_peak_c": t_b.tolist(), "q_bat_mean_w": q_bat.tolist(),
               "q_cab_mean_w": q_cab.tolist(), "at_bound": at_bound, "cost": float(res.cost)}
    return values, numbers, res


def starts(n: int, seed: int) -> list[dict]:
    """``n`` Latin-hypercube starts inside the plausibility bounds (scipy.stats.qmc, seeded),
    keyed like ``--start``."""
    x = qmc.scale(qmc.LatinHypercube(d=len(FREE), seed=seed).random(n), [f[2] for f in FREE], [f[3] for f in FREE])
    return [{f"{'.'.join(w)}.{name}": float(v) for (name, w, _, _), v in zip(FREE, row)} for row in x]


def multi_start(cfg: dict, cell: dict, n: int, seed: int, log=print, peak_scale_k: float = PEAK_SCALE_K) -> list[dict]:
    """The fit from each of :func:`starts`: where it ends, its cost, and whether the end point
    meets every Section 5.1 tolerance (:func:`check`). Shows how well the nine published numbers
    pin the eight free values (docs/plant.md, "Calibration")."""
    rows = []
    for i, start in enumerate(starts(n, seed)):
        values, numbers, _ = fit(cfg, cell, start, peak_scale_k)
        checked = check(with_values(cfg, list(values.values())), cell)
        rows.append({"start_index": i, "start": start, "values": values, "cost": numbers["cost"],
                     "t_b_peak_c": numbers["t_b_peak_c"], "at_bound": numbers["at_bound"],
                     "meets_paper": all(r["ok"] for r in checked),
                     "missed": [r["quantity"] for r in checked if not r["ok"]]})
        log(f"start {i + 1}/{n}: cost {numbers['cost']:.3g}, "
            f"{'meets every tolerance' if rows[-1]['meets_paper'] else 'misses ' + ', '.join(rows[-1]['missed'])}")
    return rows


def fit_and_check(cfg: dict, cell: dict, start: dict, peak_scale_k: float, recheck_cell: dict | None = None,
                  log=print) -> dict:
    """One fit (:func:`fit`), printed, and the check of its end point moved to the step grid
    (:func:`on_step_grid`): issue 2's tolerances and the claims report's, with ``cell`` and, if
    given, with ``recheck_cell`` as well (the claims report reads the plant with the fitted cell)."""
    values, numbers, _ = fit(cfg, cell, start, peak_scale_k)
    log(f"peak scale {peak_scale_k:g} K:")
    for k, v in values.items():
        log(f"  {k}: {v:.4f}")
    log(f"  t_b_peak_c {np.round(numbers['t_b_peak_c'], 3)} q_bat_mean_w {np.round(numbers['q_bat_mean_w'], 1)} "
        f"q_cab_mean_w {np.round(numbers['q_cab_mean_w'], 1)}")
    if numbers["at_bound"]:
        log("  at a plausibility bound (the fit wants a value outside it): " + ", ".join(numbers["at_bound"]))
    gridded = on_step_grid(values, float(cfg["plant"]["dt_s"]))
    fitted_cfg = with_values(cfg, list(gridded.values()))
    checked = check(fitted_cfg, cell)
    misses = [r["quantity"] for r in checked if not r["ok"]]
    claims_misses = [r["quantity"] for r in checked if r.get("claims_ok") is False]
    log(f"  on the {cfg['plant']['dt_s']:g} s step grid (event_start_s {gridded['stress_case.event_start_s']:g}, "
        f"event_duration_s {gridded['stress_case.event_duration_s']:g}): issue 2's tolerances "
        f"{'all met' if not misses else 'missed: ' + ', '.join(misses)}; the claims report's "
        f"{'all met' if not claims_misses else 'missed: ' + ', '.join(claims_misses)}")
    out = {"peak_scale_k": peak_scale_k, "values": values, **numbers, "values_on_grid": gridded, "check": checked,
           "meets_paper": not misses, "claims_misses": claims_misses}
    if recheck_cell is not None:
        rechecked = check(fitted_cfg, recheck_cell)
        out["recheck"] = rechecked
        out["recheck_claims_misses"] = [r["quantity"] for r in rechecked if r.get("claims_ok") is False]
        log("  with the recheck cell, the claims report's tolerances "
            + ("all met" if not out["recheck_claims_misses"] else "missed: " + ", ".join(out["recheck_claims_misses"])))
    return out


def _miss(rows: list[dict], quantity: str) -> float:
    """A checked number's miss: kelvin for a peak, relative for the rest."""
    (r,) = [r for r in rows if r["quantity"] == quantity]
    return r["rebuilt"] - r["published"] if quantity.startswith("t_b_peak_c") else r["rebuilt"] / r["published"] - 1


def draw_trade(sweeps: dict):
    """The f = 0.80 peak's miss against the f = 0.80 residual bus's miss, one point per fit of
    each ``{name: peak-scale sweep result}`` (filled: the fit's cell; open: the recheck cell), with
    the claims report's tolerance box: these two are the numbers the fits trade against each other."""
    from matplotlib.patches import Rectangle

    from ventreserve.paper import style

    fig, ax = style.figure(3.2)
    colours = [style.BATTERY_BLUE, style.AMBER, style.HEALTH_GREEN]
    tol = claims_tolerances()
    peak_tol_mk = 1e3 * tol["t_b_peak_c", 0.80].abs
    res_tol_pct = 100 * tol["q_residual_mean_w", 0.80].rel
    ax.add_patch(Rectangle(
        (-res_tol_pct, -peak_tol_mk), 2 * res_tol_pct, 2 * peak_tol_mk, fc="#E8F2EC", ec=style.HEALTH_GREEN, lw=0.8,
        label=f"claims report's tolerances (±{peak_tol_mk:g} mK, ±{res_tol_pct:g} %)"))
    origins = set()
    for i, ((name, sweep), colour) in enumerate(zip(sweeps.items(), colours)):
        rows = sweep["rows"]
        for key, fill, cell in (("check", colour, sweep["cell"]), ("recheck", "none", sweep.get("recheck_cell"))):
            if key not in rows[0]:
                continue
            origins.add(json.loads(Path(cell).read_text()).get("data_origin", "real"))
            x = [100 * _miss(r[key], "q_residual_mean_w f=0.80") for r in rows]
            y = [1e3 * _miss(r[key], "t_b_peak_c f=0.80") for r in rows]
            ax.plot(x, y, "o" if key == "check" else "s", ms=4.5, mfc=fill, mec=colour, ls="none",
                    label=f"{name}, {Path(cell).name}")
            if key == "check":
                # fits that end at one point (the config's values are a fixed point) share one label
                labels = {}
                for xi, yi, r in zip(x, y, rows):
                    labels.setdefault((round(xi, 2), round(yi, 1)), []).append(f"{r['peak_scale_k']:g}")
                for (xi, yi), ks in labels.items():
                    # the first sweep's labels right of its points, the next one's left
                    right = i % 2 == 0
                    ax.annotate(", ".join(ks), (xi, yi), textcoords="offset points", xytext=(5 if right else -5, 2),
                                ha="left" if right else "right", fontsize=style.SMALL_FONT_PT, color=colour)
    ax.set_xlabel(style.label("residual bus miss at f = 0.80", "%"))
    ax.set_ylabel(style.label("pack peak miss at f = 0.80", "mK"))
    ax.set_title(f"labels: peak scale K of the fit (a peak miss of K weighs as much as {100 * BUS_SCALE:g} % of a bus)",
                 fontsize=style.SMALL_FONT_PT, loc="left")
    fig.legend(fontsize=style.SMALL_FONT_PT, loc="outside lower center", ncol=2, frameon=False)
    style.mark_synthetic(fig, "synthetic" if "synthetic" in origins else "real")
    return fig


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", default=str(ROOT / "config" / "config.yaml"))
    ap.add_argument("--cell", default=str(ROOT / "config" / "cell_p42a_published.json"),
                    help="cell parameter file (default: the paper's published P42A values)")
    ap.add_argument("--check", action="store_true", help="no fit: compare the config's values with the paper")
    ap.add_argument("--json", help="also write the result to this JSON file (atomically)")
    ap.add_argument("--start", action="append", default=[], metavar="NAME=VALUE",
                    help="start the fit here instead of at the config's value (repeatable)")
    ap.add_argument("--starts", type=int, metavar="N",
                    help="fit from N Latin-hypercube starts inside the bounds and report every end point")
    ap.add_argument("--starts-seed", type=int, default=0, help="seed of the --starts sample (default 0)")
    ap.add_argument("--peak-scale-k", type=float, nargs="+", default=[PEAK_SCALE_K], metavar="K",
                    help=f"the fit weighs a peak miss of K kelvin as much as {100 * BUS_SCALE:g} %% of a bus "
                         f"(default {PEAK_SCALE_K}: how the config was fitted); several: one fit each")
    ap.add_argument("--recheck-cell", metavar="FILE",
                    help="also check each fitted end point with this cell file (e.g. results/battery/p42a_fit.json, "
                         "the cell the workflow's plant uses)")
    ap.add_argument("--figure", metavar="PDF",
                    help="draw the peak-scale sweeps of --from-json (NAME=FILE ...) as the trade between the "
                         "f = 0.80 peak and residual bus (PDF and PNG); no fit")
    ap.add_argument("--from-json", nargs="+", default=[], metavar="NAME=FILE")
    args = ap.parse_args(argv)
    if args.figure or args.from_json:
        if not (args.figure and args.from_json):
            ap.error("--figure and --from-json go together")
        sweeps = {}
        for item in args.from_json:
            name, sep, path = item.partition("=")
            if not sep or not Path(path).is_file():
                ap.error(f"--from-json takes NAME=FILE with an existing file: {item!r}")
            sweeps[name] = json.loads(Path(path).read_text())
            if sweeps[name].get("mode") != "peak_scale_sweep":
                ap.error(f"{path} is not a peak-scale sweep (--peak-scale-k with several values)")
        from ventreserve.paper import style

        style.save(draw_trade(sweeps), args.figure)
        return 0
    if not all(k > 0 for k in args.peak_scale_k):
        ap.error("--peak-scale-k takes positive numbers of kelvin")
    if args.check and args.peak_scale_k != [PEAK_SCALE_K]:
        ap.error("--peak-scale-k weighs the fit; --check runs no fit")
    if args.starts is not None and (args.check or args.start or args.starts < 1 or len(args.peak_scale_k) > 1):
        ap.error("--starts N takes N >= 1 and one --peak-scale-k, and goes without --check and --start")
    if args.recheck_cell and (args.check or args.starts is not None):
        ap.error("--recheck-cell goes with a fit (not with --check or --starts)")
    cfg = load_config(args.config)
    cell = read_cell_params(args.cell)
    if args.starts is not None:
        rows = multi_start(cfg, cell, args.starts, args.starts_seed, peak_scale_k=args.peak_scale_k[0])
        names = list(rows[0]["values"])
        print("start  cost    meets  " + "  ".join(n.rsplit(".", 1)[1] for n in names))
        for r in rows:
            print(f"{r['start_index']:5d}  {r['cost']:6.3g}  {'yes' if r['meets_paper'] else 'no ':5s}  "
                  + "  ".join(f"{r['values'][n]:.4g}" for n in names))
        ok = [r for r in rows if r["meets_paper"]]
        print(f"{len(ok)} of {len(rows)} end points meet every Section 5.1 tolerance")
        for n in names:
            v = [r["values"][n] for r in ok]
            if v:
                print(f"  {n}: {min(v):.4g} .. {max(v):.4g} over those")
        result = {"mode": "multi_start", "config": args.config, "cell": args.cell, "n_starts": args.starts,
                  "starts_seed": args.starts_seed, "peak_scale_k": args.peak_scale_k[0], "rows": rows,
                  "n_meet_paper": len(ok), "all_ok": True}
    elif args.check:
        rows = check(cfg, cell)
        for r in rows:
            rebuilt = f"{r['rebuilt']:.4g}" if isinstance(r["rebuilt"], float) else r["rebuilt"]
            claims = ("" if "claims_ok" not in r else
                      f"; claims report {r['claims_tolerance']}: {'ok' if r['claims_ok'] else 'MISS'}")
            print(f"{'ok  ' if r['ok'] else 'MISS'} {r['quantity']:28s} paper {r['published']!s:>10s}  "
                  f"rebuilt {rebuilt!s:>12s}  ({r['tolerance']}{claims})")
        result = {"mode": "check", "config": args.config, "cell": args.cell, "rows": rows,
                  "all_ok": all(r["ok"] for r in rows)}
    else:
        try:
            start = {k: float(v) for k, v in (item.split("=", 1) for item in args.start)}
        except ValueError as exc:
            raise SystemExit(f"--start takes NAME=VALUE with a number: {exc}") from exc
        recheck = read_cell_params(args.recheck_cell) if args.recheck_cell else None
        fits = [fit_and_check(cfg, cell, start, k, recheck) for k in args.peak_scale_k]
        print("Copy a fit's values, with the event start and duration on the step grid, into config/config.yaml\n"
              "with the reason, then run with --check.")
        result = {"mode": "fit", "config": args.config, "cell": args.cell, "recheck_cell": args.recheck_cell,
                  "start": start, **fits[0], "all_ok": True} if len(fits) == 1 else \
            {"mode": "peak_scale_sweep", "config": args.config, "cell": args.cell, "recheck_cell": args.recheck_cell,
             "start": start, "rows": fits, "all_ok": True}
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        ledger.atomic_write_text(args.json, json.dumps(result, indent=2) + "\n")
    return 0 if result["all_ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
