# Reserve-aware controller (issues 5, 10, 14): surrogate, CEM-MPC with dual CBF, ablations,
# robustness, compressor map, w_B sweep; every stochastic study over control.batch.n_seeds seeds.

CONTROL = config["control"]
CONTROL_POLICIES = list(CONTROL["policies"])
CONTROL_PARAMS = dict(plant=config["plant"], stress_case=config["stress_case"], control=CONTROL, seeds=config["seeds"])


wildcard_constraints:
    policy="|".join(CONTROL_POLICIES),


rule control_surrogate:
    input:
        code=package_code("ventreserve.control.stage"),
        cell=CELL_PARAMS,
    output:
        model="models/surrogate.pt",
        metrics="models/surrogate.json",
    log:
        "logs/control/surrogate.log",
    # Between-workflow caching (`snakemake --cache`, SNAKEMAKE_OUTPUT_CACHE=DIR): training is
    # deterministic in its params, cell file and code (all hashed by Snakemake); no
    # benchmark: (a cached result has no run time; models/surrogate.json keeps the training time).
    cache: True
    threads: 1
    resources:
        mem_mb=1500,
        runtime=15,
    params:
        **CONTROL_PARAMS,
        # the trained weights depend on torch's numerics: a new torch is a new cache entry
        torch_version=TORCH_VERSION,
    run:
        from ventreserve.control.stage import train_stage

        train_stage(params, input, output, log[0])


# Every study (Table 4 ablation, robustness, compressor map, w_B sweep) is a list of closed-loop
# runs (policies x cases x seeds) that advance as one batch; control.batch.runs_per_job cuts a
# study into jobs (one job per study on a laptop, many on a cluster).
from ventreserve.control.studies import STUDIES as CONTROL_STUDIES, n_jobs as _control_n_jobs

CONTROL_JOBS = [f"{s}_{j}" for s in CONTROL_STUDIES for j in range(_control_n_jobs(CONTROL_PARAMS, s))]


# (input function of control_summary: workflow/rules/common.smk)


rule control_batch:
    input:
        code=package_code("ventreserve.control.stage"),
        model="models/surrogate.pt",
        cell=CELL_PARAMS,
    output:
        runs="results/control/batches/{study}_{job}.parquet",
        results="results/control/batches/{study}_{job}.json",
    log:
        "logs/control/batch_{study}_{job}.log",
    benchmark:
        "results/benchmarks/rules/control_batch_{study}_{job}.tsv"
    wildcard_constraints:
        study="|".join(CONTROL_STUDIES),
        job=r"\d+",
    # one job = up to control.batch.runs_per_job runs of a study (105): 1.5-3 min each on
    # the slower 2-core machine of 2026-12-21, more on a loaded one (docs/control.md)
    threads: 1
    resources:
        mem_mb=2000,
        runtime=90,
    params:
        **CONTROL_PARAMS,
        # the traction profile of every run's drive (drive_cycles.duty_cycle, default synthetic)
        drive_cycles=config["drive_cycles"],
    run:
        from ventreserve.control.stage import batch_stage

        batch_stage(params, input, output, log[0], wildcards.study, int(wildcards.job))


rule control_summary:
    input:
        code=package_code("ventreserve.control.stage"),
        results=expand("results/control/batches/{job}.json", job=CONTROL_JOBS),
        ablation_runs=expand("results/control/batches/{job}.parquet", job=_control_jobs("ablation")),
        surrogate_metrics="models/surrogate.json",
    output:
        **{f"run_{p}": f"results/control/runs/{p}.parquet" for p in CONTROL_POLICIES},
        **{f"result_{p}": f"results/control/runs/{p}.json" for p in CONTROL_POLICIES},
        ablation="results/control/ablation.csv",
        ablation_seeds="results/control/ablation_seeds.csv",
        ablation_tex="results/control/ablation.tex",
        extensions="results/control/extensions.csv",
        extensions_seeds="results/control/extensions_seeds.csv",
        prose_ablations="results/control/prose_ablations.csv",
        prose_ablations_seeds="results/control/prose_ablations_seeds.csv",
        robustness="results/control/robustness.csv",
        robustness_seeds="results/control/robustness_seeds.csv",
        robustness_summary="results/control/robustness_summary.json",
        compressor="results/control/compressor_map.csv",
        wb_sweep="results/control/wb_sweep.csv",
        numbers="results/numbers/control.json",
    log:
        "logs/control/summary.log",
    benchmark:
        "results/benchmarks/rules/control_summary.tsv"
    params:
        **CONTROL_PARAMS,
    run:
        from ventreserve.control.stage import summary_stage

        summary_stage(params, input, output, log[0])


rule control_sota_figure:
    input:
        code=package_code("ventreserve.paper.fig_sota"),
        ablation="results/control/ablation.csv",
        seeds="results/control/ablation_seeds.csv",
        results=expand("results/control/runs/{policy}.json", policy=CONTROL_POLICIES),
    output:
        pdf="results/figures/sota.pdf",
        png=report(
            "results/figures/sota.png", caption="../../paper/report/sota.rst", category="Paper", subcategory="Figures"
        ),
    log:
        "logs/control/sota_figure.log",
    benchmark:
        "results/benchmarks/rules/control_sota_figure.tsv"
    params:
        **CONTROL_PARAMS,
    run:
        from ventreserve.paper.fig_sota import run_stage

        run_stage(params, input, output, log[0])


rule control_wb_sweep_figure:
    input:
        code=package_code("ventreserve.paper.fig_wb_sweep"),
        sweep="results/control/wb_sweep.csv",
        ablation="results/control/ablation.csv",
        result="results/control/runs/proposed.json",
    output:
        pdf="results/figures/wb_sweep.pdf",
        png="results/figures/wb_sweep.png",
    log:
        "logs/control/wb_sweep_figure.log",
    benchmark:
        "results/benchmarks/rules/control_wb_sweep_figure.tsv"
    params:
        **CONTROL_PARAMS,
    run:
        from ventreserve.paper.fig_wb_sweep import run_stage

        run_stage(params, input, output, log[0])


ALL_TARGETS += [
    "models/surrogate.pt",
    "results/control/ablation.csv",
    "results/control/ablation.tex",
    "results/control/robustness.csv",
    "results/control/robustness_summary.json",
    "results/control/ablation_seeds.csv",
    "results/control/wb_sweep.csv",
    "results/control/compressor_map.csv",
    "results/numbers/control.json",
    "results/figures/sota.pdf",
    "results/figures/wb_sweep.pdf",
]
