"""The control stage's studies as lists of runs (issue 14), with no torch import: the
Snakefile reads them at parse time (``n_jobs``), and every job Snakemake spawns parses the
Snakefile again, so importing the controller there cost ~2 s per job."""

from __future__ import annotations

POLICIES = ("proposed", "comfort_cbf_only", "battery_cbf_only", "no_cbf", "low_fresh_floor", "no_departure_reserve",
            "fixed_max_compressor")
STUDIES = ("ablation", "robustness", "compressor", "wb_sweep")


def controller_seeds(params, n=None) -> list[int]:
    """The controller seeds of every stochastic study: ``seeds.controller + i``."""
    n = int(params["control"]["batch"]["n_seeds"] if n is None else n)
    return [int(params["seeds"]["controller"]) + i for i in range(n)]


def study_runs(params, study: str) -> list[dict]:
    """Every run of ``study`` in a fixed order (the job split cuts this list)."""
    c = params["control"]
    seeds = controller_seeds(params)
    runs = []
    if study == "ablation":
        # Table 4, the extensions, then the prose-only ablations (appended: earlier run ids stay)
        for name in list(POLICIES) + list(c.get("extensions") or {}) + list(c.get("prose_ablations") or {}):
            for sd in seeds:
                runs.append({"study": study, "name": name, "policy": name, "seed": sd})
    elif study == "robustness":
        r = c["robustness"]
        for case, spec in r["cases"].items():
            spec = spec or {}
            for sd in seeds:
                runs.append({"study": study, "name": case, "policy": r["policy"], "seed": sd, "base": r["nominal"],
                             "drive": spec.get("drive") or {}, "plant_scales": spec.get("plant") or {}})
    elif study == "compressor":
        cm = c["compressor_map"]
        for case, scale in cm["cases"].items():
            for role, pol, over in (("baseline", cm["baseline_policy"], cm.get("baseline_overrides") or {}),
                                    ("proposed", cm["policy"], {})):
                for sd in seeds:
                    runs.append({"study": study, "name": case, "role": role, "policy": pol, "seed": sd,
                                 "policy_overrides": over, "plant_scales": {"maps.cop": float(scale)},
                                 "capacity_scale": float(scale)})
    elif study == "wb_sweep":
        w = c["wb_sweep"]
        for wb in w["battery_per_k2h"]:
            for pol in w["policies"]:
                for sd in controller_seeds(params, w["n_seeds"]):
                    runs.append({"study": study, "name": f"{pol}@{wb:g}", "policy": pol, "seed": sd,
                                 "battery_per_k2h": float(wb), "weights": {"battery_per_k2h": float(wb)}})
    else:
        raise ValueError(f"unknown control study {study!r} (known: {', '.join(STUDIES)})")
    for i, r in enumerate(runs):
        r["run_id"] = f"{study}:{i:04d}"
    return runs


def n_jobs(params, study: str) -> int:
    """How many jobs a study is split into (config ``control.batch.runs_per_job``)."""
    per = int(params["control"]["batch"]["runs_per_job"])
    return max(1, -(-len(study_runs(params, study)) // per))
