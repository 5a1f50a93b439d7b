# Reserve-erosion atlas (issue 15 item 1) and the Monte Carlo uncertainty bands of the
# Section 5.1 numbers (issue 15 item 4).


# (input function of the atlas rule: workflow/rules/common.smk)
rule atlas:
    input:
        unpack(_atlas_nasa_inputs),
        cell=CELL_PARAMS,
        code=package_code("ventreserve.atlas.stage"),
    output:
        summary="results/atlas/summary.csv",
        hourly="results/atlas/hourly.parquet",
        table_tex="results/tables/atlas.tex",
        table_csv="results/tables/atlas.csv",
        numbers="results/numbers/atlas.json",
    log:
        "logs/atlas.log",
    benchmark:
        "results/benchmarks/rules/atlas.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    params:
        plant=config["plant"],
        t_op_set_c=config["control"]["setpoints"]["t_op_set_c"],
        stress_case=config["stress_case"],
        mechanism=config["mechanism"],
        atlas=config["atlas"],
    run:
        from ventreserve.atlas.stage import run_stage

        run_stage(params, input, output, log[0], rule="atlas")


rule atlas_figure:
    input:
        summary="results/atlas/summary.csv",
        hourly="results/atlas/hourly.parquet",
        numbers="results/numbers/atlas.json",
        code=package_code("ventreserve.paper.fig_atlas"),
    output:
        pdf="results/figures/atlas.pdf",
        png=report(
            "results/figures/atlas.png",
            caption="../../paper/report/atlas.rst",
            category="Beyond the paper",
            subcategory="Figures",
        ),
        ambient_pdf="results/figures/atlas_ambient.pdf",
        ambient_png=report(
            "results/figures/atlas_ambient.png",
            caption="../../paper/report/atlas_ambient.rst",
            category="Beyond the paper",
            subcategory="Figures",
        ),
    log:
        "logs/atlas_figure.log",
    benchmark:
        "results/benchmarks/rules/atlas_figure.tsv"
    params:
        atlas=config["atlas"],
        mechanism=config["mechanism"],
    run:
        from ventreserve.paper.fig_atlas import run_stage

        run_stage(params, input, output, log[0])


rule uncertainty:
    input:
        cell=CELL_PARAMS,
        code=package_code("ventreserve.plant.uncertainty"),
    output:
        table="results/mechanism/uncertainty.csv",
        bands="results/mechanism/uncertainty_bands.csv",
        numbers="results/numbers/uncertainty.json",
    log:
        "logs/uncertainty.log",
    benchmark:
        "results/benchmarks/rules/uncertainty.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=20,
    params:
        plant=config["plant"],
        t_op_set_c=config["control"]["setpoints"]["t_op_set_c"],
        stress_case=config["stress_case"],
        mechanism=config["mechanism"],
        uncertainty=config["uncertainty"],
        seed=config["seeds"]["uncertainty"],
        t_op_settling_s=config["control"]["gates"]["settling_s"],
    run:
        from ventreserve.plant.uncertainty import run_stage

        run_stage(params, input, output, log[0], rule="uncertainty")


ALL_TARGETS += [
    "results/atlas/summary.csv",
    "results/tables/atlas.tex",
    "results/figures/atlas.pdf",
    "results/figures/atlas_ambient.pdf",
    "results/mechanism/uncertainty.csv",
]
