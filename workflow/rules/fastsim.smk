# Real drive cycles (EPA UDDS / HWFET from FASTSim-3's resources) through the plant, and
# FASTSim-3 as a third engine on the same cycles (issue 15 items 2 and 3). Config:
# `drive_cycles:` and `fastsim:`; docs/fastsim.md.


rule mechanism_cycles:
    input:
        cell=CELL_PARAMS,
        code=package_code("ventreserve.plant.cycle_mechanism"),
    output:
        csv="results/mechanism/cycles.csv",
        numbers="results/numbers/mechanism_cycles.json",
    log:
        "logs/mechanism_cycles.log",
    benchmark:
        "results/benchmarks/rules/mechanism_cycles.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        plant=config["plant"],
        t_op_set_c=config["control"]["setpoints"]["t_op_set_c"],
        stress_case=config["stress_case"],
        mechanism=config["mechanism"],
        drive_cycles=config["drive_cycles"],
    run:
        from ventreserve.plant.cycle_mechanism import run_stage

        run_stage(params, input, output, log[0], rule="mechanism_cycles")


rule fastsim_crosscheck:
    input:
        cell=CELL_PARAMS,
        code=package_code("ventreserve.crosscheck.fastsim"),
    output:
        json="results/crosscheck/fastsim.json",
        traces="results/crosscheck/fastsim_traces.parquet",
        numbers="results/numbers/fastsim.json",
    log:
        "logs/fastsim_crosscheck.log",
    benchmark:
        "results/benchmarks/rules/fastsim_crosscheck.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        plant=config["plant"],
        stress_case=config["stress_case"],
        mechanism=config["mechanism"],
        drive_cycles=config["drive_cycles"],
        fastsim=config["fastsim"],
    run:
        from ventreserve.crosscheck.fastsim import run_stage

        run_stage(params, input, output, log[0], rule="fastsim_crosscheck")


ALL_TARGETS += [
    "results/mechanism/cycles.csv",
    "results/numbers/mechanism_cycles.json",
    "results/crosscheck/fastsim.json",
    "results/numbers/fastsim.json",
]
