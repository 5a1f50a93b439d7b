"""GOTION 45 °C LFP capacity fade (paper Section 4, Table 2, Fig. 5b).

From the Q(V) charge curves of ``Dataset#5.xlsx``: the capacity of each cycle (cumulative
charge at the top of the voltage grid), state of health relative to the first cycles, fade
per cell at the end of the test, the mean fade, and one pooled linear fade rate per 100
cycles: a fixed-effects least-squares slope of SOH against cycle with a separate intercept
per cell, whose confidence interval uses a Newey-West (Bartlett) standard error because the
residuals about a line are correlated over many cycles.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from .. import ledger
from ..logs import stage_logger
from . import raw

STAGE = "battery"


def capacity_per_cycle(frame: pd.DataFrame, cycles_per_row: float = 1.0) -> pd.DataFrame:
    """Capacity [Ah] per cycle of one cell: the largest cumulative charge of each Q(V) row
    (the top of the grid; the maximum is robust to tiny non-monotone interpolation steps)."""
    q = frame.drop(columns="sample").to_numpy(dtype=float)
    sample = frame["sample"].to_numpy()
    cycle = (sample - sample[0]) * cycles_per_row + 1
    return pd.DataFrame({"cycle": cycle, "capacity_ah": q.max(axis=1)})


def state_of_health_pct(capacity_ah, window: int):
    """SOH [%] relative to the mean capacity of the first ``window`` cycles."""
    capacity_ah = np.asarray(capacity_ah, dtype=float)
    return 100.0 * capacity_ah / capacity_ah[:window].mean()


def end_fade_pct(soh_pct, window: int) -> float:
    """Fade at the end of the test [%]: 100 - mean SOH of the last ``window`` cycles."""
    return float(100.0 - np.mean(np.asarray(soh_pct)[-window:]))


def pooled_rate(cells: dict, hac_lag: int, level: float) -> dict:
    """Pooled linear fade rate [% per 100 cycles] with a Newey-West CI.

    ``cells``: name -> (cycle, soh_pct). Model SOH_{c,n} = a_c + beta n + e; rate = -100 beta.
    """
    xs, sxx, sxy = [], 0.0, 0.0
    per_cell = {}
    for name, (cycle, soh) in cells.items():
        x = np.asarray(cycle, float) - np.mean(cycle)
        y = np.asarray(soh, float) - np.mean(soh)
        sxx += float(x @ x)
        sxy += float(x @ y)
        per_cell[name] = -100.0 * float(x @ y / (x @ x))
        xs.append((x, y))
    beta = sxy / sxx
    meat, n_obs, rss = 0.0, 0, 0.0
    for x, y in xs:
        e = y - beta * x
        rss += float(e @ e)
        n_obs += x.size
        u = x * e
        meat += float(u @ u)
        for lag in range(1, min(hac_lag, u.size - 1) + 1):
            meat += 2.0 * (1.0 - lag / (hac_lag + 1.0)) * float(u[lag:] @ u[:-lag])
    se_hac = np.sqrt(meat) / sxx
    dof = n_obs - len(cells) - 1
    se_ols = np.sqrt(rss / dof / sxx)
    z = float(stats.norm.ppf(0.5 + level / 2.0))
    rate = -100.0 * beta
    return {"rate_pct_per_100_cycles": rate, "se_hac_pct_per_100_cycles": 100.0 * se_hac,
            "se_ols_pct_per_100_cycles": 100.0 * se_ols,
            "ci": (rate - z * 100.0 * se_hac, rate + z * 100.0 * se_hac),
            "per_cell_rate_pct_per_100_cycles": per_cell, "n_obs": n_obs, "hac_lag_cycles": hac_lag,
            "confidence_level": level}


def analyse(workbook: dict, cfg: dict) -> dict:
    """Fade analysis of ``read_gotion`` output under the ``battery.gotion`` config."""
    window = int(cfg["endpoint_window_cycles"])
    cells, series = {}, {}
    for name, frame in workbook.items():
        cap = capacity_per_cycle(frame, cfg["cycles_per_row"])
        soh = state_of_health_pct(cap["capacity_ah"], window)
        series[name] = (cap["cycle"].to_numpy(), soh)
        cells[name] = {
            "cycles": int(cap["cycle"].iloc[-1]),
            "rows": int(len(cap)),
            "initial_capacity_ah": float(cap["capacity_ah"].iloc[:window].mean()),
            "final_capacity_ah": float(cap["capacity_ah"].iloc[-window:].mean()),
            "fade_pct": end_fade_pct(soh, window),
            "negative_qv_steps": int(frame.attrs.get("negative_steps", 0)),
            "cycle": cap["cycle"].tolist(),
            "capacity_ah": cap["capacity_ah"].round(5).tolist(),
            "soh_pct": np.round(soh, 4).tolist(),
        }
    pooled = pooled_rate(series, int(cfg["hac_lag_cycles"]), float(cfg["confidence_level"]))
    for name, rate in pooled["per_cell_rate_pct_per_100_cycles"].items():
        cells[name]["rate_pct_per_100_cycles"] = rate
    fades = [c["fade_pct"] for c in cells.values()]
    return {
        "n_cells": len(cells),
        "cycles": float(np.median([c["cycles"] for c in cells.values()])),
        "mean_fade_pct": float(np.mean(fades)),
        "fade_min_pct": float(np.min(fades)),
        "fade_max_pct": float(np.max(fades)),
        "pooled_rate_pct_per_100_cycles": pooled["rate_pct_per_100_cycles"],
        "pooled_rate_ci": list(pooled["ci"]),
        "pooled": {k: v for k, v in pooled.items() if k not in ("ci",)},
        "cells": cells,
    }


def _workbook_path(files) -> raw.RawFile:
    xlsx = [f for f in files if f.path.suffix.lower() == ".xlsx"]
    named = [f for f in xlsx if f.path.name == "Dataset#5.xlsx"]
    if named:
        return named[0]
    if len(xlsx) == 1:
        return xlsx[0]
    raise ValueError(f"GOTION manifest: expected Dataset#5.xlsx among {[str(f.path) for f in files]}")


def run_stage(params, input, output, log_path, rule="gotion_fade"):
    """Snakemake entry point: fade JSON, per-cycle table, ledger records."""
    from ..data.gotion import read_gotion

    with stage_logger("gotion_fade", log_path) as log:
        cfg = params["battery"]["gotion"]
        files, _, manifest = raw.read_manifest(input.manifest, "gotion")
        book = _workbook_path(files)
        if book.origin == "synthetic":
            log.warning("GOTION data are the EMBEDDED SYNTHETIC SAMPLE (%s): not the paper's data",
                        manifest.get("note", ""))
        workbook = read_gotion(book.path, sheets=cfg["sheets"], capacity_range_ah=cfg["capacity_range_ah"])
        for name, frame in workbook.items():
            log.info("%s: %d rows, grid %s..%s V, %d negative Q(V) steps, consecutive samples %s", name,
                     len(frame), frame.attrs["voltage_grid_v"][0], frame.attrs["voltage_grid_v"][-1],
                     frame.attrs["negative_steps"], frame.attrs["sample_numbers_consecutive"])
        result = analyse(workbook, cfg)
        result.update({"data_origin": book.origin,
                       "file": {"path": str(book.path), "sha256": book.sha256, "origin": book.origin},
                       "settings": cfg})
        log.info("mean fade %.2f %% (%.2f..%.2f) over ~%d cycles; pooled %.3f %%/100 cycles (CI %.3f..%.3f)",
                 result["mean_fade_pct"], result["fade_min_pct"], result["fade_max_pct"], result["cycles"],
                 result["pooled_rate_pct_per_100_cycles"], *result["pooled_rate_ci"])
        table = pd.concat([pd.DataFrame({"cell": name, "cycle": c["cycle"], "capacity_ah": c["capacity_ah"],
                                         "soh_pct": c["soh_pct"]}) for name, c in result["cells"].items()],
                          ignore_index=True)
        ledger.write_table_csv(output.table, table, book.origin)
        ledger.write_json(output.fade, result)

        level = int(round(float(cfg["confidence_level"]) * 100))
        numbers = [
            ("gotion.n_cells", result["n_cells"], "1"),
            ("gotion.cycles", result["cycles"], "cycles", "median over cells of the last cycle number"),
            ("gotion.mean_fade_pct", result["mean_fade_pct"], "%"),
            ("gotion.fade_min_pct", result["fade_min_pct"], "%"),
            ("gotion.fade_max_pct", result["fade_max_pct"], "%"),
            ("gotion.pooled_rate_pct_per_100_cycles", result["pooled_rate_pct_per_100_cycles"], "%/100 cycles",
             "fixed-effects linear slope of SOH vs cycle"),
            ("gotion.pooled_rate_ci_low_pct_per_100_cycles", result["pooled_rate_ci"][0], "%/100 cycles",
             f"{level}% Newey-West interval, lag {cfg['hac_lag_cycles']} cycles"),
            ("gotion.pooled_rate_ci_high_pct_per_100_cycles", result["pooled_rate_ci"][1], "%/100 cycles",
             f"{level}% Newey-West interval, lag {cfg['hac_lag_cycles']} cycles"),
        ]
        for name, c in result["cells"].items():
            key = name.lower()
            numbers += [(f"gotion.{key}.fade_pct", c["fade_pct"], "%"),
                        (f"gotion.{key}.cycles", c["cycles"], "cycles"),
                        (f"gotion.{key}.rate_pct_per_100_cycles", c["rate_pct_per_100_cycles"], "%/100 cycles"),
                        (f"gotion.{key}.initial_capacity_ah", c["initial_capacity_ah"], "Ah")]
        records = ledger.make_records(STAGE, rule, numbers, inputs=[input.manifest, book.path],
                                      params={"gotion": cfg}, data_origin=book.origin)
        # Descriptors of the deposit that the workbook does not contain (no temperature or
        # nominal-capacity column): from config, recorded as published metadata.
        records += ledger.make_records(STAGE, rule, [
            ("gotion.temperature_c", cfg["cycling_temperature_c"], "degC", "deposit description (config)"),
            ("gotion.capacity_ah", cfg["nominal_capacity_ah"], "Ah", "nominal capacity, deposit description (config)"),
        ], inputs=[], params={"gotion": cfg}, data_origin="published")
        ledger.write_stage_numbers(output.numbers, records)
        log.info("wrote %s, %s, %s (data_origin=%s)", output.fade, output.table, output.numbers, book.origin)


def load_fade(path) -> dict:
    import json

    return json.loads(Path(path).read_text())
