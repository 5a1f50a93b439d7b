"""Snakemake entry points of the control stage (issue 5). One function per rule.

Every closed-loop run (policy, robustness case, compressor-map case) is its own job; the
summary rule gathers their JSON files into the tables, the robustness summary and the
ledger records (results/numbers/control.json).
"""

from __future__ import annotations

import json
import time
from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from .. import ledger
from ..logs import stage_logger
from ..plant import plant_params_from_config
from ..plant.cycles import stress_case_from_config
from . import surrogate as sur
from .controller import (ControllerSettings, Departure, Policy, RunSpec, gates, perturbed_plant, run_batch,
                         run_metrics, t_op_rmse_c)
from .studies import POLICIES, STUDIES, controller_seeds, n_jobs, study_runs  # noqa: F401  (re-exported)

ABLATION_COLUMNS = ["policy", "t_b_max_c", "co2_peak_ppm", "t_op_rmse_c", "drive_energy_kwh", "battery_ok",
                    "health_ok", "comfort_ok", "feasible"]
CLASSES = ("trivially_safe", "restored_by_reserve_aware_control", "unreachable_without_more_capacity")


def _origin(plant) -> str:
    return ledger.combine_origins(plant.cell.get("data_origin", "user"), "model")


def train_stage(params, input, output, log_path):
    """Train the surrogate; write ``models/surrogate.pt`` and its metrics JSON."""
    with stage_logger("control.surrogate", log_path) as log:
        torch.set_num_threads(1)
        plant = plant_params_from_config(params["plant"], t_op_set_c=params["control"]["setpoints"]["t_op_set_c"])
        cfg = params["control"]["surrogate"]
        model, _, metrics = sur.train_surrogate(plant, cfg, int(params["seeds"]["surrogate"]), log)
        metrics.update({"hidden_units": cfg["hidden_units"], "hidden_layers": cfg["hidden_layers"],
                        "data_origin": _origin(plant), "torch_version": torch.__version__,
                        "cell_params": {k: plant.cell.get(k) for k in ("c_j_per_k", "ha_w_per_k", "r0_ohm", "path")}})
        sur.save(model, output.model, metrics)
        ledger.write_json(output.metrics, metrics)
        for which in ("one_step_rmse", "open_loop_rmse"):
            for k in sur.STATE_NAMES:
                log.info("%s %s: prior %.3e  prior+residual %.3e", which, k, metrics[which]["prior"][k],
                         metrics[which]["prior_residual"][k])


# ---------------------------------------------------------------------------------------------
# Studies as batches of runs (the run lists: studies.py)

def _policy(c, name, overrides=None):
    table = {**c["policies"], **(c.get("extensions") or {}), **(c.get("prose_ablations") or {})}
    if name not in table:
        raise ValueError(f"unknown control policy {name!r}")
    return Policy.from_config(name, c["policy_defaults"], {**(table[name] or {}), **(overrides or {})})


# Config sections of ``control`` a run may override (calibration: Eq. 8 weights, barrier decay
# rates, the comfort barrier's limit; the CEM budget).
RUN_OVERRIDES = ("weights", "cbf", "limits", "mpc")


def group_by_settings(c: dict, runs) -> list[tuple[dict, list[int]]]:
    """``[(control config, run indices), ...]``: runs whose overrides of the
    :data:`RUN_OVERRIDES` sections of ``c`` agree share one controller configuration (one
    batch). The reserve price ``weights.battery_per_k2h`` is left out of the key: it is a
    per-run value of a batch (``RunSpec.w_battery_per_k2h``)."""
    groups: dict[str, list[int]] = {}
    for i, r in enumerate(runs):
        over = {section: dict(r.get(section) or {}) for section in RUN_OVERRIDES}
        over["weights"].pop("battery_per_k2h", None)
        unknown = [k for section in RUN_OVERRIDES for k in over[section] if k not in c[section]]
        if unknown:
            raise ValueError(f"run {r.get('run_id')!r} overrides unknown control settings {unknown}")
        groups.setdefault(json.dumps(over, sort_keys=True), []).append(i)
    return [({**c, **{section: {**c[section], **over[section]} for section in RUN_OVERRIDES}}, idx)
            for over, idx in ((json.loads(k), v) for k, v in groups.items())]


def execute_runs(params, model_path, runs, log=None):
    """Run ``runs`` (dicts of :func:`study_runs`) as batched closed loops; returns
    ``[(record, result), ...]`` in order, one batch per :func:`group_by_settings` group (a
    w_B sweep is one batch)."""
    c = params["control"]
    nominal = plant_params_from_config(params["plant"], t_op_set_c=params["control"]["setpoints"]["t_op_set_c"])
    model = sur.load(model_path, nominal)  # the controller's model is trained on the nominal plant
    dep = Departure.from_config(c["departure"])
    g = c["gates"]
    plants = {}
    out = [None] * len(runs)
    for cc, idx in group_by_settings(c, runs):
        settings = ControllerSettings.from_config(cc)
        specs = []
        for i in idx:
            r = runs[i]
            key = json.dumps(r.get("plant_scales") or {}, sort_keys=True)
            if key not in plants:
                plants[key] = perturbed_plant(nominal, r.get("plant_scales"))
            # drive: the stress case with the controller's drive overrides (Table 4), or the stress
            # case itself (base "stress_case": the mechanism's event, the robustness nominal)
            base = {} if r.get("base") == "stress_case" else c["drive"]
            # drive_cycles.duty_cycle: the paper's synthetic profile (default) or a real EPA cycle
            case = stress_case_from_config(params["stress_case"], params.get("drive_cycles") or {},
                                           float(params["plant"]["dt_s"]), **{**base, **(r.get("drive") or {})})
            specs.append(RunSpec(r["run_id"], _policy(c, r["policy"], r.get("policy_overrides")), plants[key], case,
                                 int(r["seed"]), key, (r.get("weights") or {}).get("battery_per_k2h")))
        t0 = time.perf_counter()
        progress = (lambda k, n: log.info("  step %d / %d (%.0f s)", k, n, time.perf_counter() - t0)) if log else None
        results = run_batch(specs, model, settings, dep, nominal.cabin.operative_air_weight, progress)
        wall_s = time.perf_counter() - t0
        if log:
            changed = {f"{sec}.{k}": v for sec in RUN_OVERRIDES for k, v in cc[sec].items() if c[sec][k] != v}
            log.info("batch of %d runs (settings overridden: %s): %.1f s, %.2f drives/s", len(specs),
                     changed or "none", wall_s, len(specs) / wall_s)
            rp = results[0][1]["batch_replans"]  # one figure for the batch
            log.info("re-plans: %d computed for %d asked (the rest shared with an identical run)", rp["computed"],
                     rp["requested"])
        for i, spec, (record, info) in zip(idx, specs, results):
            m = run_metrics(record, g["settling_s"], settings.t_op_set_c, spec.plant.dt_s)
            res = {**{k: v for k, v in runs[i].items()}, **m, **gates(m, g),
                   "precondition_energy_kwh": info["precondition"]["energy_kwh"],
                   "departure_t_b0_c": info["precondition"]["t_b_c"],
                   "departure_t_op0_c": info["precondition"]["t_op_c"], "precondition": info["precondition"],
                   "cbf_status_counts": info["cbf_status_counts"], "batch_wall_time_s": wall_s,
                   "batch_size": len(specs), "data_origin": _origin(spec.plant)}
            out[i] = (record, res)
    return out


def batch_stage(params, input, output, log_path, study: str, job: int):
    """One job of a study: runs ``job * runs_per_job ...``; writes their records (one parquet,
    ``run_id`` column) and results (JSON list)."""
    with stage_logger(f"control.{study}.{job}", log_path) as log:
        torch.set_num_threads(1)
        per = int(params["control"]["batch"]["runs_per_job"])
        runs = study_runs(params, study)[job * per:(job + 1) * per]
        log.info("%s job %d: %d runs", study, job, len(runs))
        done = execute_runs(params, input.model, runs, log)
        frames = [rec.assign(run_id=res["run_id"]) for rec, res in done]
        ledger.write_table_parquet(output.runs, pd.concat(frames, ignore_index=True),
                                   ledger.combine_origins(*(res["data_origin"] for _, res in done)))
        ledger.write_json(output.results, [res for _, res in done])
        for _, res in done:
            log.info("%s %s seed %d: T_b %.3f C, CO2 %.0f ppm, RMSE %.3f C, %.4f kWh, CBF %s", res["name"],
                     res.get("role", ""), res["seed"], res["t_b_max_c"], res["co2_peak_ppm"], res["t_op_rmse_c"],
                     res["drive_energy_kwh"], res["cbf_status_counts"])


def _write_run(record, result, parquet_path, json_path):
    ledger.write_table_parquet(parquet_path, record, result["data_origin"])
    ledger.write_json(json_path, result)


def classify(baseline_feasible: bool, proposed_feasible: bool) -> str:
    """Compressor-map class: the conventional baseline (config: fixed maximum compressor
    without departure reserve) already passes (trivially safe); only the reserve-aware
    controller passes (restored); neither passes (unreachable without more capacity)."""
    if baseline_feasible:
        return CLASSES[0]
    return CLASSES[1] if proposed_feasible else CLASSES[2]

# ---------------------------------------------------------------------------------------------
# Summary: tables, robustness statistics, ledger


def bootstrap_ci(values, n_resamples: int, level: float, seed: int):
    """Percentile bootstrap interval of the mean."""
    v = np.asarray(values, float)
    rng = np.random.default_rng(seed)
    means = v[rng.integers(0, v.size, size=(n_resamples, v.size))].mean(axis=1)
    a = (1.0 - level) / 2.0
    return float(np.quantile(means, a)), float(np.quantile(means, 1.0 - a))


def ablation_tex(table: pd.DataFrame) -> str:
    mark = lambda b: r"\checkmark" if b else r"$\times$"  # noqa: E731
    lines = [r"\begin{tabular}{lrrrrcccc}", r"\toprule",
             r"Policy & $T_b^{\max}$ (\si{\celsius}) & Peak CO$_2$ (ppm) & RMSE (\si{\celsius}) & Energy (kWh) & "
             r"Battery & Health & Comfort & Feasible \\", r"\midrule"]
    for r in table.itertuples():
        lines.append(f"{r.policy.replace('_', ' ')} & {r.t_b_max_c:.2f} & {r.co2_peak_ppm:.0f} & {r.t_op_rmse_c:.2f} & "
                     f"{r.drive_energy_kwh:.4f} & {mark(r.battery_ok)} & {mark(r.health_ok)} & {mark(r.comfort_ok)} & "
                     f"{mark(r.feasible)} \\\\")
    lines += [r"\bottomrule", r"\end{tabular}", ""]
    return "\n".join(lines)


SEED_COLUMNS = ["policy", "seed", "t_b_max_c", "co2_peak_ppm", "t_op_rmse_c", "drive_energy_kwh", "battery_ok",
                "health_ok", "comfort_ok", "feasible"]
METRICS = ["t_b_max_c", "co2_peak_ppm", "t_op_rmse_c", "drive_energy_kwh"]
GATES = ["battery_ok", "health_ok", "comfort_ok", "feasible"]


def _load_results(paths) -> pd.DataFrame:
    rows = []
    for p in paths:
        rows += json.loads(Path(p).read_text())
    return pd.DataFrame(rows)


def seed_means(df: pd.DataFrame, by: str) -> pd.DataFrame:
    """Per ``by`` group: metric means over seeds, gates true when true in EVERY seed, and the
    number of seeds and of seeds that pass."""
    agg = df.groupby(by, sort=False)
    out = agg[METRICS].mean()
    for gte in GATES:
        out[gte] = agg[gte].all()
        out[f"{gte}_n_seeds"] = agg[gte].sum().astype(int)
    out["n_seeds"] = agg.size()
    for m in METRICS:
        out[f"{m}_seed_min"], out[f"{m}_seed_max"] = agg[m].min(), agg[m].max()
    return out.reset_index()


def summary_stage(params, input, output, log_path):
    with stage_logger("control.summary", log_path) as log:
        c = params["control"]
        primary = controller_seeds(params)[0]
        res = _load_results(input.results)
        metrics = json.loads(Path(input.surrogate_metrics).read_text())
        origin = ledger.combine_origins(*res.data_origin.unique(), metrics["data_origin"])
        _write_csv = partial(ledger.write_table_csv, data_origin=origin)  # every table says its origin
        abl = res[res.study == "ablation"].rename(columns={"name": "policy_row"})
        abl = abl.assign(policy=abl.policy_row)
        table4 = abl[abl.policy.isin(POLICIES)]
        _write_csv(output.ablation_seeds, table4[SEED_COLUMNS])
        means = seed_means(table4, "policy").set_index("policy").loc[[p for p in POLICIES if p in set(table4.policy)]]
        means = means.reset_index()
        _write_csv(output.ablation, means[ABLATION_COLUMNS + [col for col in means.columns
                                                              if col not in ABLATION_COLUMNS]])
        ledger.atomic_write_text(output.ablation_tex, ablation_tex(means))
        log.info("ablation (means over %d seeds):\n%s", int(means.n_seeds.min()), means[ABLATION_COLUMNS].to_string())
        _, ext_means = _own_rows(abl, c.get("extensions"), output.extensions, output.extensions_seeds, _write_csv)
        # the paper's prose-only ablations (not Table 4 rows): their own tables, Table 4's ledger form
        prose, _ = _own_rows(abl, c.get("prose_ablations"), output.prose_ablations, output.prose_ablations_seeds,
                             _write_csv)
        pattern = per_seed_pattern(table4)
        log.info("Table 4 gate pattern per seed: %s", pattern)

        # the primary seed's record of every Table 4 policy (FMU replay, figures)
        recs = pd.concat([pd.read_parquet(p) for p in input.ablation_runs], ignore_index=True)
        for p in POLICIES:
            row = abl[(abl.policy == p) & (abl.seed == primary)].iloc[0].to_dict()
            rec = recs[recs.run_id == row["run_id"]].drop(columns="run_id").reset_index(drop=True)
            _write_run(rec, {**{k: v for k, v in row.items() if k != "policy_row"}},
                       getattr(output, f"run_{p}"), getattr(output, f"result_{p}"))
        from_departure = rmse_from_departure(abl, recs, ["proposed", *dict.fromkeys(prose.policy)],
                                             c["setpoints"]["t_op_set_c"])

        rob = res[res.study == "robustness"].rename(columns={"name": "case"})
        _write_csv(output.robustness_seeds, rob[["case", "seed"] + METRICS + GATES])
        rob_cases = seed_means(rob, "case")
        extra = rob.groupby("case", sort=False)[["departure_t_b0_c", "precondition_energy_kwh"]].mean().reset_index()
        rob_cases = rob_cases.merge(extra, on="case")
        rob_cases["feasible_seed_fraction"] = rob_cases.feasible_n_seeds / rob_cases.n_seeds
        _write_csv(output.robustness, rob_cases)
        summ = robustness_summary(rob, c["robustness"], int(params["seeds"]["robustness"]))
        ledger.write_json(output.robustness_summary, summ)
        log.info("robustness: %s", summ)

        comp = res[res.study == "compressor"]
        comp_rows = compressor_table(comp)
        _write_csv(output.compressor, comp_rows)
        log.info("compressor map:\n%s", comp_rows.to_string(index=False))

        wb = res[res.study == "wb_sweep"]
        if len(wb):
            wb = wb.assign(key=wb.policy + "@" + wb.battery_per_k2h.map("{:g}".format))
            first = wb.groupby("key", sort=False)[["policy", "battery_per_k2h"]].first().reset_index()
            wb_rows = seed_means(wb.drop(columns="policy"), "key").merge(first, on="key")
        else:
            wb_rows = pd.DataFrame(columns=["key", "policy", "battery_per_k2h"] + METRICS + GATES)
        _write_csv(output.wb_sweep, wb_rows)

        numbers = _numbers(table4, means, rob, summ, comp_rows, wb_rows, ext_means, metrics, c, pattern, prose)
        for p, values in from_departure.items():
            key = f"control.{p}.t_op_rmse_from_departure_c"
            numbers.append((key, float(np.mean(values)), "K",
                            f"mean over {len(values)} controller seeds; RMSE of T_op against "
                            f"{c['setpoints']['t_op_set_c']} C from departure (the gate leaves out the first "
                            f"{c['gates']['settling_s']} s): what the pull-down of a cabin that was not "
                            "preconditioned adds"))
            numbers += _spread(key, values, "K")
        records = ledger.make_records(stage="control", rule="control_summary", numbers=numbers,
                                      # the run records too: the RMSE from departure is read from them
                                      inputs=[*input.results, *input.ablation_runs, input.surrogate_metrics],
                                      params={"control": c}, data_origin=origin)
        ledger.write_stage_numbers(output.numbers, records)
        log.info("wrote %d ledger records", len(records))


TABLE4_PATTERN = {  # paper Table 4 "Gate result": (battery_ok, health_ok, comfort_ok)
    "proposed": (True, True, True),
    "comfort_cbf_only": (False, True, True),
    "battery_cbf_only": (True, True, False),
    "no_cbf": (False, True, False),
    "low_fresh_floor": (True, False, True),
    "no_departure_reserve": (False, True, True),
    "fixed_max_compressor": (True, True, True),
}


def per_seed_pattern(table4: pd.DataFrame) -> dict:
    """For each seed: does every Table 4 row pass / fail its gates exactly as in the paper?"""
    out = {}
    for sd, g in table4.groupby("seed"):
        ok = all(tuple(bool(v) for v in g[g.policy == p][["battery_ok", "health_ok", "comfort_ok"]].iloc[0])
                 == TABLE4_PATTERN[p] for p in POLICIES if (g.policy == p).any())
        out[int(sd)] = bool(ok)
    return out


def robustness_summary(rob: pd.DataFrame, r: dict, seed: int) -> dict:
    """Section 5.4 statistics: over the case x seed runs; the bootstrap interval over the
    cases' seed means; and each statistic's min / max over seeds (the statistic per seed)."""
    cases = rob.groupby("case", sort=False)
    summ = {"n_cases": int(cases.ngroups), "n_seeds": int(rob.seed.nunique()), "n_runs": int(len(rob)),
            "feasible_pct": float(100 * rob.feasible.mean()), "battery_safe_pct": float(100 * rob.battery_ok.mean()),
            "co2_ok_pct": float(100 * rob.health_ok.mean()), "ci_level": r["ci_level"], "n_bootstrap": r["n_bootstrap"]}
    per_seed = rob.groupby("seed")
    for name, col in (("feasible_pct", "feasible"), ("battery_safe_pct", "battery_ok"), ("co2_ok_pct", "health_ok")):
        v = 100 * per_seed[col].mean()
        summ[f"{name}_seed_min"], summ[f"{name}_seed_max"] = float(v.min()), float(v.max())
    for col, key in (("t_op_rmse_c", "t_op_rmse"), ("t_b_max_c", "t_b_peak"), ("co2_peak_ppm", "co2_peak")):
        case_means = cases[col].mean()
        lo, hi = bootstrap_ci(case_means, int(r["n_bootstrap"]), float(r["ci_level"]), seed)
        summ[f"{key}_mean"], summ[f"{key}_ci_low"], summ[f"{key}_ci_high"] = float(case_means.mean()), lo, hi
        v = per_seed[col].mean()
        summ[f"{key}_mean_seed_min"], summ[f"{key}_mean_seed_max"] = float(v.min()), float(v.max())
    summ["t_b_peak_max"] = float(rob.t_b_max_c.max())
    summ["n_cases_feasible_every_seed"] = int(cases.feasible.all().sum())
    summ["infeasible_cases"] = sorted(cases.feasible.all().index[~cases.feasible.all()].tolist())
    return summ


def compressor_table(comp: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for case, g in comp.groupby("name", sort=False):
        b, p = g[g.role == "baseline"], g[g.role == "proposed"]
        bf, pf = bool(b.feasible.all()), bool(p.feasible.all())
        rows.append({"case": case, "capacity_scale": float(g.capacity_scale.iloc[0]), "class": classify(bf, pf),
                     "baseline_t_b_max_c": float(b.t_b_max_c.mean()), "baseline_feasible": bf,
                     "proposed_t_b_max_c": float(p.t_b_max_c.mean()),
                     "proposed_t_b_max_c_seed_min": float(p.t_b_max_c.min()),
                     "proposed_t_b_max_c_seed_max": float(p.t_b_max_c.max()),
                     "proposed_t_op_rmse_c": float(p.t_op_rmse_c.mean()), "proposed_feasible": pf,
                     "proposed_feasible_n_seeds": int(p.feasible.sum()), "n_seeds": int(len(p))})
    return pd.DataFrame(rows).sort_values("capacity_scale")

# Why a number is not the paper's (docs/control.md "Deviations" has the measurements). Attached
# as the ledger note of that key; nothing is forced toward the paper.
DEVIATION_NOTES: dict[str, str] = {
    "control.battery_cbf_only.t_op_rmse_c": "with w_T calibrated on the proposed row the planner holds comfort "
    "alone and the comfort barrier never binds: this row equals the proposed run (comfort passes; paper 1.97 C "
    "fails); a lower w_T with a tighter comfort barrier ties on the proposed row and gives this row's comfort "
    "failure, but not the rest of Table 4's pattern (docs/control.md, Calibration); over 192 calibrations of w_T, "
    "w_B, T_op,lim and gamma_o the full pattern holds per seed at a rate of 0.82 at best (50 seeds), at a point the "
    "proposed row disfavours (docs/control_studies/pattern_map*.csv)",
    "control.battery_cbf_only.drive_energy_kwh": "about the proposed run's energy (.seed_min / .seed_max): at the "
    "calibrated w_T the comfort barrier hardly acts; in the paper dropping it saves 6.8 % of the proposed energy "
    "(it acts there), as at the tied calibration (docs/control.md, 'What Table 4's energy column says')",
    "control.no_cbf.t_op_rmse_c": "comfort barrier not needed with the calibrated w_T (see "
    "control.battery_cbf_only.t_op_rmse_c): no-CBF fails the battery only (paper: battery and comfort)",
    "control.comfort_cbf_only.t_b_max_c": "fails the battery gate as in Table 4 by tens of mK (the .seed_min / "
    ".seed_max keys) at the committed CEM budget and above; with a smaller budget (64 x 5, 128 x 3) it passes in "
    "some seeds (docs/control.md, CEM budget; docs/control_studies/cem_budget.csv)",
    "control.no_cbf.t_b_max_c": "fails the battery gate by tens of mK at the committed CEM budget; a smaller budget "
    "lets it pass in some seeds (see control.comfort_cbf_only.t_b_max_c)",
    "control.saving_vs_fixed_max_pct": "larger than the paper's 20 %: no reserve price w_B gives the published "
    "energy together with the published peak (results/figures/wb_sweep.pdf, ledger control.wb_sweep.*)",
    "control.proposed.drive_energy_kwh": "below the paper's 0.4835 kWh, see control.saving_vs_fixed_max_pct",
    "control.low_fresh_floor.co2_peak_ppm": "the CEM keeps f above the 0.30 floor (almost no energy gradient "
    "in f); the paper's 1219 ppm is the steady state exactly on the floor",
    "control.fixed_max_compressor.t_op_rmse_c": "on the load-compensated cabin loop maximum cooling holds T_op "
    "at the set-point (paper 0.82 C)",
}


def _own_rows(abl: pd.DataFrame, names, means_path, seeds_path, write_csv) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The ablation runs of the policies ``names`` (a config group reported beside Table 4, not in
    it) and their seed means, each written to its own table (empty tables when the group is)."""
    rows = abl[abl.policy.isin(list(names or {}))]
    means = seed_means(rows, "policy") if len(rows) else pd.DataFrame(columns=ABLATION_COLUMNS)
    write_csv(means_path, means)
    write_csv(seeds_path, rows[SEED_COLUMNS] if len(rows) else pd.DataFrame(columns=SEED_COLUMNS))
    return rows, means


def rmse_from_departure(abl: pd.DataFrame, recs: pd.DataFrame, policies, t_op_set_c: float) -> dict:
    """``{policy: [T_op RMSE from departure of each seed's run]}``: the comfort RMSE with no settling
    window, from the runs' records (``recs``, ``run_id`` column) of the ablation rows ``abl``."""
    out = {p: [t_op_rmse_c(recs[recs.run_id == rid], 0.0, t_op_set_c) for rid in abl[abl.policy == p].run_id]
           for p in policies}
    return {p: v for p, v in out.items() if v}


def _spread(key, values, unit):
    v = np.asarray(values, float)
    return [(f"{key}.seed_min", float(v.min()), unit, f"minimum over {v.size} controller seeds"),
            (f"{key}.seed_max", float(v.max()), unit, f"maximum over {v.size} controller seeds")]


def _numbers(table4, means, rob, summ, comp_rows, wb_rows, ext_means, metrics, c, pattern, prose=None):
    """Ledger records: the paper's keys hold seed means; ``.seed_min`` / ``.seed_max`` the spread.
    The paper's prose-only ablations (``prose``: their runs) get the keys of a Table 4 row."""
    nums = []
    n_seeds = int(table4.seed.nunique())
    units = {"t_b_max_c": "degC", "co2_peak_ppm": "ppm", "t_op_rmse_c": "K", "drive_energy_kwh": "kWh"}
    notes = {"t_op_rmse_c": f"RMSE of T_op against {c['setpoints']['t_op_set_c']} C after {c['gates']['settling_s']} s",
             "drive_energy_kwh": "compressor electrical energy, drive only"}
    groups = [(p, table4[table4.policy == p]) for p in means.policy]
    if prose is not None:
        groups += [(p, prose[prose.policy == p]) for p in dict.fromkeys(prose.policy)]
    for p, g in groups:
        for m, unit in units.items():
            key = f"control.{p}.{m}"
            nums.append((key, float(g[m].mean()), unit, f"mean over {n_seeds} controller seeds"
                         + (f"; {notes[m]}" if m in notes else "")))
            nums += _spread(key, g[m], unit)
        nums.append((f"control.{p}.precondition_energy_kwh", float(g.precondition_energy_kwh.mean()), "kWh",
                     "grid energy of departure preconditioning, reported apart from drive energy"))
        nums.append((f"control.{p}.departure_t_op0_c", float(g.departure_t_op0_c.mean()), "degC",
                     "operative temperature at departure, after the preconditioning (Eq. 9)"))
        nums.append((f"control.{p}.feasible", int(g.feasible.all()), "1", "feasible in every controller seed"))
        nums.append((f"control.{p}.feasible_n_seeds", int(g.feasible.sum()), "1"))
    for p in ext_means.get("policy", []):
        r = ext_means[ext_means.policy == p].iloc[0]
        for m, unit in units.items():
            nums.append((f"control.extension.{p}.{m}", float(r[m]), unit,
                         f"extension, not the paper's controller; mean over {int(r.n_seeds)} seeds"))
        nums.append((f"control.extension.{p}.feasible_n_seeds", int(r.feasible_n_seeds), "1"))
    nums.append(("control.n_seeds", n_seeds, "1", "controller seeds of every stochastic study"))
    nums.append(("control.table4_pattern_n_seeds", int(sum(pattern.values())), "1",
                 "seeds in which every Table 4 row passes / fails its gates exactly as in the paper"))
    if {"proposed", "fixed_max_compressor"} <= set(table4.policy):
        e_p = table4[table4.policy == "proposed"].set_index("seed").drive_energy_kwh
        e_f = table4[table4.policy == "fixed_max_compressor"].set_index("seed").drive_energy_kwh
        saving = 100.0 * (1.0 - e_p / e_f.reindex(e_p.index))
        nums.append(("control.saving_vs_fixed_max_pct", float(saving.mean()), "%", f"mean over {n_seeds} seeds"))
        nums += _spread("control.saving_vs_fixed_max_pct", saving, "%")
    p0 = table4[table4.policy == "proposed"]
    if len(p0):
        nums.append(("control.departure_t_b0_c", float(p0.departure_t_b0_c.mean()), "degC",
                     "pack temperature at departure after preconditioning"))
    nd = table4[table4.policy == "no_departure_reserve"]
    if len(nd):
        nums.append(("control.no_reserve_t_b0_c", float(nd.departure_t_b0_c.mean()), "degC"))
    nums.append(("control.cbf_battery_margin_c", float(c["limits"]["battery_margin_c"]), "K", "config value"))
    nums.append(("control.limits.battery_gate_c", float(c["gates"]["battery_max_c"]), "degC",
                 "battery gate of Table 4: the hard limit (config gates.battery_max_c)"))
    nums.append(("control.limits.battery_barrier_c", float(c["limits"]["battery_c"] - c["limits"]["battery_margin_c"]),
                 "degC", "the battery barrier holds the limit minus the robust margin"))
    nums.append(("control.t_op_set_c", float(c["setpoints"]["t_op_set_c"]), "degC",
                 "operative-temperature set-point T_set of Eq. 8 and the comfort RMSE"))
    rk = "control.robustness"
    nums += [(f"{rk}.n_cases", summ["n_cases"], "1"), (f"{rk}.n_seeds", summ["n_seeds"], "1")]
    for name in ("feasible_pct", "battery_safe_pct", "co2_ok_pct"):
        nums.append((f"{rk}.{name}", summ[name], "%", f"over {summ['n_runs']} case x seed runs"))
        nums += [(f"{rk}.{name}.seed_min", summ[f"{name}_seed_min"], "%", "minimum over seeds"),
                 (f"{rk}.{name}.seed_max", summ[f"{name}_seed_max"], "%", "maximum over seeds")]
    nums.append((f"{rk}.n_cases_feasible_every_seed", summ["n_cases_feasible_every_seed"], "1"))
    nums.append((f"{rk}.t_b_peak_max_c", summ["t_b_peak_max"], "degC", "highest peak over all cases and seeds"))
    for key, unit in (("t_op_rmse", "K"), ("t_b_peak", "degC"), ("co2_peak", "ppm")):
        u = "_c" if unit != "ppm" else "_ppm"
        nums += [(f"{rk}.{key}_mean{u}", summ[f"{key}_mean"], unit, "mean over cases of the seed means"),
                 (f"{rk}.{key}_ci_low{u}", summ[f"{key}_ci_low"], unit, "percentile bootstrap of the mean over cases"),
                 (f"{rk}.{key}_ci_high{u}", summ[f"{key}_ci_high"], unit, "percentile bootstrap of the mean over cases"),
                 (f"{rk}.{key}_mean{u}.seed_min", summ[f"{key}_mean_seed_min"], unit, "the mean per seed: minimum"),
                 (f"{rk}.{key}_mean{u}.seed_max", summ[f"{key}_mean_seed_max"], unit, "the mean per seed: maximum")]
    nums.append((f"{rk}.ci_level_pct", 100.0 * float(summ["ci_level"]), "%", "bootstrap interval level (config)"))
    scales = [float(v) for v in c["compressor_map"]["cases"].values()]
    nums.append(("control.robustness.capacity_perturbation_pct", round(100.0 * max(abs(v - 1.0) for v in scales), 9), "%",
                 "largest compressor-map capacity change of the sensitivity study (config)"))
    for cls in CLASSES:
        nums.append((f"control.compressor_map.n_{cls}", int((comp_rows["class"] == cls).sum()), "1",
                     "class from feasibility in every seed"))
    for r in wb_rows.itertuples() if len(wb_rows) else []:
        wb = f"{r.battery_per_k2h:g}".replace(".", "p")  # w_b_0p06: no dot inside a key segment
        base = f"control.wb_sweep.{r.policy}.w_b_{wb}"
        nums += [(f"{base}.t_b_max_c", float(r.t_b_max_c), "degC", f"mean over {int(r.n_seeds)} seeds"),
                 (f"{base}.drive_energy_kwh", float(r.drive_energy_kwh), "kWh", f"mean over {int(r.n_seeds)} seeds"),
                 (f"{base}.battery_ok_n_seeds", int(r.battery_ok_n_seeds), "1")]
    for which in ("one_step_rmse", "open_loop_rmse"):
        for model in ("prior", "prior_residual"):
            for k in sur.STATE_NAMES:
                unit = "ppm" if k == "co2_ppm" else "K"
                nums.append((f"control.surrogate.{which}.{model}.{k}", metrics[which][model][k], unit))
    nums.append(("control.surrogate.training_time_s", metrics["training_time_s"], "s"))
    out = []
    for n in nums:
        note = DEVIATION_NOTES.get(n[0])
        if note:
            n = (*n[:3], f"{n[3]}; {note}" if len(n) > 3 else note)
        out.append(n)
    return out
