# Plant (paper Section 2) and the mechanism experiment (Section 5.1).


rule mechanism:
    input:
        cell=CELL_PARAMS,
        code=package_code("ventreserve.plant.mechanism"),
    output:
        summary="results/mechanism/summary.csv",
        gains="results/mechanism/gain_sensitivity.csv",
        traces="results/mechanism/traces.parquet",
        numbers="results/numbers/mechanism.json",
    log:
        "logs/mechanism.log",
    benchmark:
        "results/benchmarks/rules/mechanism.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        plant=config["plant"],
        t_op_set_c=config["control"]["setpoints"]["t_op_set_c"],
        t_op_settling_s=config["control"]["gates"]["settling_s"],
        stress_case=config["stress_case"],
        drive_cycles=config["drive_cycles"],
        mechanism=config["mechanism"],
    run:
        from ventreserve.plant.mechanism import run_stage

        run_stage(params, input, output, log[0], rule="mechanism")


rule mechanism_figure:
    input:
        summary="results/mechanism/summary.csv",
        numbers="results/numbers/mechanism.json",
        bands="results/mechanism/uncertainty.csv",
        code=package_code("ventreserve.paper.fig_mechanism"),
    output:
        pdf="results/figures/mechanism.pdf",
        png=report(
            "results/figures/mechanism.png",
            caption="../../paper/report/mechanism.rst",
            category="Paper",
            subcategory="Figures",
        ),
    log:
        "logs/mechanism_figure.log",
    benchmark:
        "results/benchmarks/rules/mechanism_figure.tsv"
    params:
        mechanism=config["mechanism"],
    run:
        from ventreserve.paper.fig_mechanism import run_stage

        run_stage(params, input, output, log[0])


# The Discussion's claim that vehicle variants move the boundary but not the causal chain
# (paper Sec. 6): the fresh-air sweep on plant variants (config mechanism_variants).
rule mechanism_variants:
    input:
        cell=CELL_PARAMS,
        code=package_code("ventreserve.plant.variants"),
    output:
        summary="results/mechanism/variants.csv",
        sweep="results/mechanism/variants_sweep.csv",
        numbers="results/numbers/mechanism_variants.json",
    log:
        "logs/mechanism_variants.log",
    benchmark:
        "results/benchmarks/rules/mechanism_variants.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        plant=config["plant"],
        t_op_set_c=config["control"]["setpoints"]["t_op_set_c"],
        stress_case=config["stress_case"],
        drive_cycles=config["drive_cycles"],
        mechanism=config["mechanism"],
        mechanism_variants=config["mechanism_variants"],
    run:
        from ventreserve.plant.variants import run_stage

        run_stage(params, input, output, log[0], rule="mechanism_variants")


rule mechanism_variants_figure:
    input:
        summary="results/mechanism/variants.csv",
        sweep="results/mechanism/variants_sweep.csv",
        code=package_code("ventreserve.paper.fig_variants"),
    output:
        pdf="results/figures/mechanism_variants.pdf",
        png=report(
            "results/figures/mechanism_variants.png",
            caption="../../paper/report/mechanism_variants.rst",
            category="Beyond the paper",
            subcategory="Figures",
        ),
    log:
        "logs/mechanism_variants_figure.log",
    benchmark:
        "results/benchmarks/rules/mechanism_variants_figure.tsv"
    params:
        mechanism=config["mechanism"],
    run:
        from ventreserve.paper.fig_variants import run_stage

        run_stage(params, input, output, log[0])


ALL_TARGETS += [
    "results/mechanism/summary.csv",
    "results/mechanism/gain_sensitivity.csv",
    "results/figures/mechanism.pdf",
    "results/mechanism/variants.csv",
    "results/figures/mechanism_variants.pdf",
]
