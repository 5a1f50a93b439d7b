# ventreserve: rebuild of the shared-cooling EV ventilation / battery-reserve paper.
#   snakemake -j2 all                                the whole paper
#   snakemake -j2 data battery mechanism control crosscheck paper   one or more stages
#   snakemake -j2 results/mechanism/summary.csv      one file (and what it needs)
# Rules are thin: inputs, outputs, params from config, log:, benchmark:. The work is
# done by one entry point of the ventreserve package per rule. Helper functions live in
# workflow/rules/common.smk; settings (cores, rerun-incomplete, ...) in the workflow
# profile profiles/default/config.yaml, which Snakemake loads by itself (docs/workflow.md).

import os
import sys
from pathlib import Path

from snakemake.utils import min_version

min_version("9.0")


configfile: "config/config.yaml"


# This checkout's package, whatever else is installed (an editable install of another
# checkout, a PYTHONPATH): its workflow/ goes first on sys.path, and on PYTHONPATH for
# every process a job starts; ventreserve.__file__ is verified to lie inside it.
VR_PACKAGE_ROOT = Path(workflow.basedir).resolve() / "workflow"
sys.path.insert(0, str(VR_PACKAGE_ROOT))
_pythonpath = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
os.environ.update(PYTHONPATH=os.pathsep.join([str(VR_PACKAGE_ROOT), *_pythonpath]))
import ventreserve

if not Path(ventreserve.__file__).resolve().is_relative_to(VR_PACKAGE_ROOT):
    raise WorkflowError(
        f"ventreserve was imported from {ventreserve.__file__}, not from this checkout's "
        f"{VR_PACKAGE_ROOT}: start Snakemake in a fresh process from this checkout"
    )
from ventreserve.config_io import ConfigError, coerce_config_strings, validate_config

try:
    coerce_config_strings(config)
    validate_config(config)
except ConfigError as err:
    raise WorkflowError(str(err))

from ventreserve.preflight import missing_tools

for _problem in missing_tools(config):
    logger.warning(f"ventreserve start-up check: {_problem}")


include: "workflow/rules/common.smk"
# Each rule file appends its final targets to ALL_TARGETS; file_stage_targets() files them
# under the stage target named here (`snakemake data`, ...; workflow/rules/targets.smk).
include: "workflow/rules/data.smk"


file_stage_targets("data")


include: "workflow/rules/battery.smk"


file_stage_targets("battery")


include: "workflow/rules/plant.smk"


file_stage_targets("mechanism")


include: "workflow/rules/control.smk"


file_stage_targets("control")


include: "workflow/rules/energyplus.smk"
include: "workflow/rules/fmu.smk"
include: "workflow/rules/fastsim.smk"


file_stage_targets("crosscheck")


include: "workflow/rules/atlas.smk"


file_stage_targets("atlas")


include: "workflow/rules/paper.smk"


file_stage_targets("paper")


include: "workflow/rules/targets.smk"


# The default target (`snakemake` with no target, `snakemake --report FILE`) must be defined
# here: Snakemake ignores `default_target: True` in an included file and restores the main
# Snakefile's default after each include (snakemake/snakemake#2056, #2773), so with `all` in
# targets.smk a bare `snakemake` had nothing to do and `--report` failed on an empty DAG.
rule all:
    default_target: True
    input:
        ALL_TARGETS,


# The run ends by saying where things stand (ventreserve/paper/summary.py).
onsuccess:
    from ventreserve.paper.summary import final_summary

    final_summary(True, log)


onerror:
    from ventreserve.paper.summary import final_summary

    final_summary(False, log)
