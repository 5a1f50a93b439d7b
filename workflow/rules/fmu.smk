# FMU (FMI 2.0, C sources) build, validation and replay through fmpy (issue 6).
# The FMU is generated from config["plant"] (params) and the cell file, so a plant change
# rebuilds it; the C model and its generators are inputs so a code change rebuilds it too.

FMU_DIR = "results/crosscheck/fmu"
FMU_PKG = "workflow/ventreserve/crosscheck/fmu"


rule fmu_build:
    input:
        code=package_code("ventreserve.crosscheck.fmu.build", extra=["crosscheck/fmu/c"]),
        cell=CELL_PARAMS,
        c_source=f"{FMU_PKG}/c/ventplant.c",
        generators=[f"{FMU_PKG}/variables.py", f"{FMU_PKG}/model_description.py", f"{FMU_PKG}/build.py"],
    output:
        fmu=f"{FMU_DIR}/VentReservePlant.fmu",
        report=f"{FMU_DIR}/build.json",
    log:
        "logs/fmu_build.log",
    benchmark:
        "results/benchmarks/rules/fmu_build.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        plant=config["plant"],
        stress_case=config["stress_case"],
        fmu=config["fmu"],
        # The paper's plant: the cabin loop holds this operative temperature (load-compensated
        # air set-point), the same key the controller and plant_params(config) read.
        t_op_set_c=config["control"]["setpoints"]["t_op_set_c"],
    run:
        from ventreserve.crosscheck.fmu.build import run_stage

        run_stage(params, input, output, log[0], rule="fmu_build")


# An open-loop recorded run of the stress case, for replaying without the controller
# (set fmu.replay_run to its path).
rule fmu_mechanism_run:
    input:
        code=package_code("ventreserve.crosscheck.fmu.replay"),
        cell=CELL_PARAMS,
    output:
        run=f"{FMU_DIR}/mechanism_run.parquet",
    log:
        "logs/fmu_mechanism_run.log",
    benchmark:
        "results/benchmarks/rules/fmu_mechanism_run.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        plant=config["plant"],
        stress_case=config["stress_case"],
        fmu=config["fmu"],
        # The paper's plant: the cabin loop holds this operative temperature (load-compensated
        # air set-point), the same key the controller and plant_params(config) read.
        t_op_set_c=config["control"]["setpoints"]["t_op_set_c"],
    run:
        from ventreserve.crosscheck.fmu.replay import run_mechanism_run_stage

        run_mechanism_run_stage(params, input, output, log[0])


rule fmu_replay:
    input:
        code=package_code("ventreserve.crosscheck.fmu.replay"),
        fmu=f"{FMU_DIR}/VentReservePlant.fmu",
        build_report=f"{FMU_DIR}/build.json",
        run=config["fmu"]["replay_run"],
        cell=CELL_PARAMS,
    output:
        json="results/crosscheck/fmi.json",
        trajectories=f"{FMU_DIR}/replay.parquet",
        numbers="results/numbers/fmu.json",
    log:
        "logs/fmu_replay.log",
    benchmark:
        "results/benchmarks/rules/fmu_replay.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        plant=config["plant"],
        fmu=config["fmu"],
        # Comfort RMSE as the controller scores it, so the two are the same quantity.
        comfort={
            "t_op_set_c": config["control"]["setpoints"]["t_op_set_c"],
            "settling_s": config["control"]["gates"]["settling_s"],
        },
    run:
        from ventreserve.crosscheck.fmu.replay import run_stage

        run_stage(params, input, output, log[0], rule="fmu_replay")


ALL_TARGETS += [
    "results/crosscheck/fmi.json",
    "results/numbers/fmu.json",
]
