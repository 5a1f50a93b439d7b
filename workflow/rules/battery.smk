# Battery identification (issue 4): P42A electrothermal fit, GOTION fade rates.
# Inputs are the data stage's raw-data manifests (workflow/rules/data.smk); the manifest
# carries every raw file's sha256, so a new raw file reruns the fit and everything after it.
# results/battery/p42a_fit.json is the cell-parameter file the plant reads
# (config plant.battery.cell_params_file).


rule p42a_fit:
    input:
        code=package_code("ventreserve.battery.p42a_fit"),
        manifest="data/raw/p42a/manifest.json",
    output:
        fit="results/battery/p42a_fit.json",
        trace="results/battery/p42a_fit_trace.parquet",
        numbers="results/numbers/p42a.json",
    log:
        "logs/p42a_fit.log",
    benchmark:
        "results/benchmarks/rules/p42a_fit.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        battery=config["battery"],
    run:
        from ventreserve.battery.p42a_fit import run_stage

        run_stage(params, input, output, log[0], rule="p42a_fit")


rule nmcfit_figure:
    input:
        code=package_code("ventreserve.paper.fig_nmcfit"),
        fit="results/battery/p42a_fit.json",
        trace="results/battery/p42a_fit_trace.parquet",
    output:
        pdf="results/figures/nmcfit.pdf",
        png=report(
            "results/figures/nmcfit.png",
            caption="../../paper/report/nmcfit.rst",
            category="Battery",
            subcategory="Figures",
        ),
    log:
        "logs/nmcfit_figure.log",
    benchmark:
        "results/benchmarks/rules/nmcfit_figure.tsv"
    run:
        from ventreserve.paper.fig_nmcfit import run_stage

        run_stage(params, input, output, log[0])


rule gotion_fade:
    input:
        code=package_code("ventreserve.battery.gotion_fade"),
        manifest="data/raw/gotion/manifest.json",
    output:
        fade="results/battery/gotion_fade.json",
        table="results/battery/gotion_capacity.csv",
        numbers="results/numbers/gotion.json",
    log:
        "logs/gotion_fade.log",
    benchmark:
        "results/benchmarks/rules/gotion_fade.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        battery=config["battery"],
    run:
        from ventreserve.battery.gotion_fade import run_stage

        run_stage(params, input, output, log[0], rule="gotion_fade")


rule gotion_figure:
    input:
        code=package_code("ventreserve.paper.fig_gotion"),
        fade="results/battery/gotion_fade.json",
    output:
        pdf="results/figures/gotion_soh.pdf",
        png=report(
            "results/figures/gotion_soh.png",
            caption="../../paper/report/gotion_soh.rst",
            category="Battery",
            subcategory="Figures",
        ),
    log:
        "logs/gotion_figure.log",
    benchmark:
        "results/benchmarks/rules/gotion_figure.tsv"
    run:
        from ventreserve.paper.fig_gotion import run_stage

        run_stage(params, input, output, log[0])


rule battery_numbers:
    input:
        code=package_code("ventreserve.battery.numbers"),
        numbers=["results/numbers/p42a.json", "results/numbers/gotion.json"],
    output:
        numbers="results/numbers/battery.json",
    log:
        "logs/battery_numbers.log",
    benchmark:
        "results/benchmarks/rules/battery_numbers.tsv"
    run:
        from ventreserve.battery.numbers import run_stage

        run_stage(params, input, output, log[0])


ALL_TARGETS += [
    "results/numbers/battery.json",
    "results/battery/p42a_fit.json",
    "results/figures/nmcfit.pdf",
    "results/battery/gotion_fade.json",
    "results/figures/gotion_soh.pdf",
]
