# Data layer (issue 3): NASA POWER hot sites, KU Leuven BEV x NASA POWER merge, GOTION and P42A raw files.
#
# Per dataset: a checkpoint `fetch_<dataset>` obtains the raw files (auto | real | sample,
# config data_source) and writes data/raw/<dataset>/fetch_record.json; the rule `raw_manifest`
# takes every file that record lists as input and writes data/raw/<dataset>/manifest.json
# (sha256 + origin per file: the raw-data contract).
#
# Every invocation (a dry run too) re-verifies each dataset's raw files against its fetch
# record (size, sha256 via a size+mtime cache): the input function `_verified(dataset)` writes
# data/raw/<dataset>/.verify/state.json with a fresh mtime only when they disagree (a changed,
# added, missing or corrupt file), so the fetch checkpoint reruns and handles it per
# data_source; agreeing files leave the stamp old and nothing reruns.

DATA_SAMPLE_SEED = config["seeds"]["samples"]
# (input functions of these rules: workflow/rules/common.smk)
FETCH_CHECKPOINT = {
    "nasa_power": "fetch_nasa_power",
    "nasa_power_grid": "fetch_kuleuven_weather",
    "kuleuven": "fetch_kuleuven",
    "gotion": "fetch_gotion",
    "p42a": "fetch_p42a",
}


checkpoint fetch_nasa_power:
    input:
        verified=_verified("nasa_power"),
    output:
        record="data/raw/nasa_power/fetch_record.json",
    log:
        "logs/data/fetch_nasa_power.log",
    benchmark:
        "results/benchmarks/rules/fetch_nasa_power.tsv"
    params:
        data=_data_params("nasa_power"),
        data_source=config["data_source"],
        seed=DATA_SAMPLE_SEED,
    run:
        from ventreserve.data.stages import run_fetch_nasa_power

        run_fetch_nasa_power(params, input, output, log[0])


checkpoint fetch_kuleuven:
    input:
        verified=_verified("kuleuven"),
    output:
        record="data/raw/kuleuven/fetch_record.json",
    log:
        "logs/data/fetch_kuleuven.log",
    benchmark:
        "results/benchmarks/rules/fetch_kuleuven.tsv"
    params:
        data=_data_params("kuleuven"),
        data_source=config["data_source"],
        seed=DATA_SAMPLE_SEED,
    run:
        from ventreserve.data.stages import run_fetch_kuleuven

        run_fetch_kuleuven(params, input, output, log[0])


checkpoint fetch_gotion:
    input:
        verified=_verified("gotion"),
    output:
        record="data/raw/gotion/fetch_record.json",
    log:
        "logs/data/fetch_gotion.log",
    benchmark:
        "results/benchmarks/rules/fetch_gotion.tsv"
    params:
        data=_data_params("gotion"),
        data_source=config["data_source"],
        seed=DATA_SAMPLE_SEED,
    run:
        from ventreserve.data.stages import run_fetch_gotion

        run_fetch_gotion(params, input, output, log[0])


checkpoint fetch_p42a:
    input:
        verified=_verified("p42a"),
    output:
        record="data/raw/p42a/fetch_record.json",
    log:
        "logs/data/fetch_p42a.log",
    benchmark:
        "results/benchmarks/rules/fetch_p42a.tsv"
    params:
        data=_data_params("p42a"),
        data_source=config["data_source"],
        seed=DATA_SAMPLE_SEED,
    run:
        from ventreserve.data.stages import run_fetch_p42a

        run_fetch_p42a(params, input, output, log[0])


rule raw_manifest:
    input:
        unpack(_raw_manifest_inputs),
    output:
        manifest="data/raw/{dataset}/manifest.json",
    log:
        "logs/data/manifest_{dataset}.log",
    benchmark:
        "results/benchmarks/rules/manifest_{dataset}.tsv"
    wildcard_constraints:
        dataset="|".join(FETCH_CHECKPOINT),
    run:
        from ventreserve.data.stages import run_manifest

        run_manifest(params, input, output, log[0], dataset=wildcards.dataset)


rule nasa_hot_sites:
    input:
        code=package_code("ventreserve.data.stages"),
        manifest="data/raw/nasa_power/manifest.json",
    output:
        table="data/processed/nasa_power/hot_sites.parquet",
        stats="data/processed/nasa_power/hot_sites_stats.json",
        numbers="results/numbers/nasa.json",
    log:
        "logs/data/nasa_hot_sites.log",
    benchmark:
        "results/benchmarks/rules/nasa_hot_sites.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=15,
    params:
        data=_data_params("nasa_power"),
    run:
        from ventreserve.data.stages import run_nasa_hot_sites

        run_nasa_hot_sites(params, input, output, log[0])


rule fig_weather:
    input:
        code=package_code("ventreserve.paper.fig_weather"),
        stats="data/processed/nasa_power/hot_sites_stats.json",
    output:
        pdf="results/figures/nasa_hot_hours.pdf",
        png=report(
            "results/figures/nasa_hot_hours.png",
            caption="../../paper/report/nasa_hot_hours.rst",
            category="Data",
            subcategory="Figures",
        ),
    log:
        "logs/data/fig_weather.log",
    benchmark:
        "results/benchmarks/rules/fig_weather.tsv"
    run:
        from ventreserve.paper.fig_weather import run_stage

        run_stage(params, input, output, log[0])


rule prepare_kuleuven:
    input:
        code=package_code("ventreserve.data.stages"),
        manifest="data/raw/kuleuven/manifest.json",
    output:
        table="data/processed/kuleuven/resampled_60s.parquet",
        requests="data/processed/kuleuven/grid_requests.json",
    log:
        "logs/data/prepare_kuleuven.log",
    benchmark:
        "results/benchmarks/rules/prepare_kuleuven.tsv"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=30,
    params:
        data=_data_params("kuleuven"),
    run:
        from ventreserve.data.stages import run_prepare_kuleuven

        run_prepare_kuleuven(params, input, output, log[0])


checkpoint fetch_kuleuven_weather:
    input:
        requests="data/processed/kuleuven/grid_requests.json",
        verified=_verified("nasa_power_grid"),
    output:
        record="data/raw/nasa_power_grid/fetch_record.json",
    log:
        "logs/data/fetch_kuleuven_weather.log",
    benchmark:
        "results/benchmarks/rules/fetch_kuleuven_weather.tsv"
    params:
        data=_data_params("nasa_power", "kuleuven"),
        data_source=config["data_source"],
        seed=DATA_SAMPLE_SEED,
    run:
        from ventreserve.data.stages import run_fetch_kuleuven_weather

        run_fetch_kuleuven_weather(params, input, output, log[0])


rule merge_kuleuven:
    input:
        code=package_code("ventreserve.data.stages"),
        kuleuven_manifest="data/raw/kuleuven/manifest.json",
        weather_manifest="data/raw/nasa_power_grid/manifest.json",
        table="data/processed/kuleuven/resampled_60s.parquet",
        requests="data/processed/kuleuven/grid_requests.json",
    output:
        merged="data/processed/kuleuven/merged.parquet",
        manifest="data/processed/kuleuven/manifest.json",
        numbers="results/numbers/kuleuven.json",
    log:
        "logs/data/merge_kuleuven.log",
    benchmark:
        "results/benchmarks/rules/merge_kuleuven.tsv"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=30,
    params:
        data=_data_params("nasa_power", "kuleuven"),
    run:
        from ventreserve.data.stages import run_merge_kuleuven

        run_merge_kuleuven(params, input, output, log[0])


ALL_TARGETS += [
    "data/processed/nasa_power/hot_sites.parquet",
    "data/processed/nasa_power/hot_sites_stats.json",
    "results/numbers/nasa.json",
    "results/figures/nasa_hot_hours.pdf",
    "data/processed/kuleuven/merged.parquet",
    "data/processed/kuleuven/manifest.json",
    "results/numbers/kuleuven.json",
    "data/raw/gotion/manifest.json",
    "data/raw/p42a/manifest.json",
]
