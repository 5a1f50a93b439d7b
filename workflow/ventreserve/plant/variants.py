"""Mechanism variants (paper Sec. 6, Discussion): the Section 5.1 fresh-air sweep re-run on
plant variants, to check "vehicle-specific compressor maps, loop architectures, cell
chemistries, cabin volumes, and occupancy schedules shift the numerical boundary but not the
causal chain from fresh-air load to battery reserve loss".

Each variant scales one family of plant parameters (``PlantParams.scaled``, the form the
robustness cases use); config ``mechanism_variants``. For each variant the stress case is
swept over a fine fresh-fraction grid on the shared plant, and two things are read:

* the **causal chain**: more fresh air gives a larger cabin bus, a smaller battery bus and a
  higher battery peak, at every step of the grid (exact comparisons: the plant is
  deterministic, and the smallest step measured is millikelvins, far above round-off);
* the **numerical boundary**: the variant's own air-quality-compliant floor (its CO2
  generation and fresh-air capacity), the peak there, and the fraction at which the peak
  crosses the limit.
"""

from __future__ import annotations

import json
import time

import numpy as np
import pandas as pd

from .. import ledger
from ..logs import stage_logger
from .cycles import stress_case_from_config
from .mechanism import compliance_fraction, crossing_fraction, run_case, summarise
from .parameters import plant_params_from_config, read_cell_params
from .scenario import StressCase

SWEEP_COLUMNS = ["case", "fresh_fraction", "t_b_peak_c", "co2_peak_ppm", "q_cab_mean_w", "q_residual_mean_w",
                 "q_bat_mean_w"]
SUMMARY_COLUMNS = ["case", "scales", "compliance_fresh_fraction", "t_b_peak_at_compliance_c",
                   "over_limit_at_compliance", "crossing", "crossing_fresh_fraction", "t_b_peak_at_min_f_c",
                   "t_b_peak_at_max_f_c", "q_bat_mean_at_min_f_w", "q_bat_mean_at_max_f_w", "chain_holds"]
WITHIN, BELOW, NEVER = "within sweep", "below sweep", "never"


def fresh_fraction_grid(cfg: dict) -> np.ndarray:
    """``fresh_fraction_min`` .. ``fresh_fraction_max`` in ``fresh_fraction_step`` (both ends included
    when the step divides the range; else the last point is the nearest whole number of steps)."""
    lo, hi, step = (float(cfg[k]) for k in ("fresh_fraction_min", "fresh_fraction_max", "fresh_fraction_step"))
    if not 0.0 <= lo < hi <= 1.0 or step <= 0.0:
        raise ValueError(f"mechanism_variants: need 0 <= fresh_fraction_min < fresh_fraction_max <= 1 and a positive "
                         f"step, got {lo}, {hi}, {step}")
    n = int(round((hi - lo) / step))
    return np.round(lo + step * np.arange(n + 1), 10)


def chain_holds(sweep: pd.DataFrame) -> bool:
    """More fresh air -> larger cabin bus, smaller battery bus, higher peak, at every grid step
    (non-strict per step), with the peak strictly higher at the top of the grid than at its foot."""
    s = sweep.sort_values("fresh_fraction")
    peak, q_cab, q_bat = (s[c].to_numpy() for c in ("t_b_peak_c", "q_cab_mean_w", "q_bat_mean_w"))
    return bool(np.all(np.diff(peak) >= 0.0) and np.all(np.diff(q_cab) >= 0.0) and np.all(np.diff(q_bat) <= 0.0)
                and peak[-1] > peak[0])


def classify_crossing(fresh_fractions, t_b_peak_c, limit_c: float) -> tuple[str, float | None]:
    """Where the peak crosses ``limit_c`` on the grid: (``within sweep``, fraction), (``below
    sweep``, None) when it is over the limit already at the grid's foot, or (``never``, None)."""
    t = np.asarray(t_b_peak_c, dtype=float)
    if t[0] >= limit_c:
        return BELOW, None
    f = crossing_fraction(fresh_fractions, t, limit_c)
    return (WITHIN, f) if f is not None else (NEVER, None)


def run_variants(plant, case: StressCase, fresh_fractions, cases: dict, co2_limit_ppm: float, limit_c: float,
                 log=None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(sweep, summary): every variant's sweep on the shared plant, and one summary row per variant."""
    f = np.asarray(fresh_fractions, dtype=float)
    sweeps, rows = [], []
    for name, scales in cases.items():
        t0 = time.perf_counter()
        p = plant.scaled(scales)
        sweep = summarise(run_case(p, case, f), f, "shared").drop(columns="plant").assign(case=name)[SWEEP_COLUMNS]
        compliance = compliance_fraction(p.cabin, co2_limit_ppm)
        inside = f[0] <= compliance <= f[-1]
        peak_at = float(np.interp(compliance, f, sweep.t_b_peak_c)) if inside else None
        kind, crossing = classify_crossing(f, sweep.t_b_peak_c, limit_c)
        holds = chain_holds(sweep)
        rows.append({"case": name, "scales": json.dumps(scales or {}, sort_keys=True),
                     "compliance_fresh_fraction": compliance, "t_b_peak_at_compliance_c": peak_at,
                     "over_limit_at_compliance": None if peak_at is None else bool(peak_at > limit_c),
                     "crossing": kind, "crossing_fresh_fraction": crossing,
                     "t_b_peak_at_min_f_c": float(sweep.t_b_peak_c.iloc[0]),
                     "t_b_peak_at_max_f_c": float(sweep.t_b_peak_c.iloc[-1]),
                     "q_bat_mean_at_min_f_w": float(sweep.q_bat_mean_w.iloc[0]),
                     "q_bat_mean_at_max_f_w": float(sweep.q_bat_mean_w.iloc[-1]), "chain_holds": holds})
        sweeps.append(sweep)
        if log:
            log.info("%s %s: chain %s, compliant floor %.3f (peak %s C), crossing %s%s (%.2f s)", name, scales or "{}",
                     "holds" if holds else "BROKEN", compliance, "n/a" if peak_at is None else f"{peak_at:.3f}", kind,
                     "" if crossing is None else f" at f = {crossing:.3f}", time.perf_counter() - t0)
    return pd.concat(sweeps, ignore_index=True), pd.DataFrame(rows)[SUMMARY_COLUMNS]


def summary_numbers(summary: pd.DataFrame, limit_c: float) -> list:
    """Ledger numbers (``variants.*``): the counts the statement reads, the spread of the boundary,
    and per variant its chain, compliant floor, peak there and crossing. An entry no variant
    has (e.g. no crossing inside the grid) is left out."""
    within = summary[summary.crossing == WITHIN]
    at = summary.dropna(subset=["t_b_peak_at_compliance_c"])
    nums = [
        ("variants.n", int(len(summary)), "1", "plant variants swept (nominal included)"),
        ("variants.n_chain_holds", int(summary.chain_holds.sum()), "1",
         "variants in which more fresh air raises the cabin bus and the peak and lowers the battery bus at every step"),
        ("variants.n_over_limit_at_compliance", int(at.over_limit_at_compliance.astype(bool).sum()), "1",
         f"variants whose own compliant floor carries the pack over {limit_c} C"),
        ("variants.n_cross_within_sweep", int(len(within)), "1",
         "variants whose peak crosses the limit inside the grid"),
        ("variants.n_over_limit_below_sweep", int((summary.crossing == BELOW).sum()), "1",
         "variants over the limit already at the grid's lowest fresh fraction"),
        ("variants.n_never_cross", int((summary.crossing == NEVER).sum()), "1",
         "variants that stay under the limit over the whole grid"),
        ("variants.compliance_fresh_fraction_min", float(summary.compliance_fresh_fraction.min()), "1"),
        ("variants.compliance_fresh_fraction_max", float(summary.compliance_fresh_fraction.max()), "1"),
    ]
    if len(at):
        nums += [("variants.t_b_peak_at_compliance_min_c", float(at.t_b_peak_at_compliance_c.min()), "degC"),
                 ("variants.t_b_peak_at_compliance_max_c", float(at.t_b_peak_at_compliance_c.max()), "degC")]
    if len(within):
        nums += [("variants.crossing_fresh_fraction_min", float(within.crossing_fresh_fraction.min()), "1"),
                 ("variants.crossing_fresh_fraction_max", float(within.crossing_fresh_fraction.max()), "1")]
    for r in summary.itertuples():
        key = f"variants.{r.case}"
        nums += [(f"{key}.chain_holds", bool(r.chain_holds), "", f"scales {r.scales}"),
                 (f"{key}.compliance_fresh_fraction", float(r.compliance_fresh_fraction), "1"),
                 (f"{key}.crossing", r.crossing, "")]
        if pd.notna(r.t_b_peak_at_compliance_c):
            nums.append((f"{key}.t_b_peak_at_compliance_c", float(r.t_b_peak_at_compliance_c), "degC"))
        if pd.notna(r.crossing_fresh_fraction):
            nums.append((f"{key}.crossing_fresh_fraction", float(r.crossing_fresh_fraction), "1"))
    return nums


def run_stage(params, input, output, log_path, rule="mechanism_variants"):
    with stage_logger("mechanism_variants", log_path) as log:
        cfg = params["mechanism_variants"]
        cell = read_cell_params(input.cell)
        # The mechanism's plant: the cabin loop holds the comfort set-point control.setpoints.t_op_set_c.
        plant = plant_params_from_config(params["plant"], cell=cell, t_op_set_c=float(params["t_op_set_c"]))
        # the mechanism stage's case (drive_cycles.duty_cycle: the paper's synthetic profile by default)
        case = stress_case_from_config(params["stress_case"], params.get("drive_cycles") or {},
                                       float(params["plant"]["dt_s"]))
        mech = params["mechanism"]
        limit_c, co2_limit = float(mech["battery_limit_c"]), float(mech["co2_limit_ppm"])
        f = fresh_fraction_grid(cfg)
        t0 = time.perf_counter()
        sweep, summary = run_variants(plant, case, f, cfg["cases"], co2_limit, limit_c, log)
        log.info("%d variants x %d fresh fractions in %.1f s; chain holds in %d", len(summary), f.size,
                 time.perf_counter() - t0, int(summary.chain_holds.sum()))
        origin = ledger.combine_origins(cell.get("data_origin", "user"), "model")
        ledger.write_table_csv(output.summary, summary, origin)
        ledger.write_table_csv(output.sweep, sweep, origin)
        log.info("summary:\n%s", summary.drop(columns=["scales"]).to_string(index=False))
        records = ledger.make_records("mechanism_variants", rule, summary_numbers(summary, limit_c), [input.cell],
                                      {"mechanism_variants": cfg, "stress_case": params["stress_case"],
                                       "mechanism": mech, "t_op_set_c": params["t_op_set_c"]}, origin)
        ledger.write_stage_numbers(output.numbers, records)
        log.info("wrote %d ledger records (data_origin=%s)", len(records), origin)
