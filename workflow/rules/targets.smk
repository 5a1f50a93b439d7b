# Targets that only collect, one per stage,
#   snakemake data battery mechanism control crosscheck paper
# (each builds its stage's final outputs and what they need). `rule all`, the default
# target, is in the main Snakefile: Snakemake ignores `default_target` in an included file.
#
# Where jobs run on a cluster (workflow/profiles/slurm): the compute rules declare
# `threads: 1` (every stage is single-threaded; torch is set to one thread) and
# `resources: mem_mb, runtime` (about 2-4x the peak RSS and >= 5x the wall time measured
# on the embedded samples, docs/workflow.md). These rules run on the submitting host
# instead: collectors, figures, tables, ledgers (seconds each; a batch job would wait
# longer in the queue than it runs) and the fetch steps (compute nodes often have no route
# to the data repositories).


localrules:
    all,
    data,
    battery,
    mechanism_stage,
    control,
    crosscheck,
    paper,
    fetch_nasa_power,
    fetch_kuleuven,
    fetch_gotion,
    fetch_p42a,
    fetch_kuleuven_weather,
    raw_manifest,
    fig_weather,
    nmcfit_figure,
    gotion_figure,
    battery_numbers,
    mechanism_figure,
    mechanism_variants_figure,
    control_summary,
    control_sota_figure,
    control_wb_sweep_figure,
    energyplus_figure,
    atlas_figure,
    atlas_stage,
    paper_gather,
    paper_tables,
    paper_fig_framework,
    paper_fig_anchors,
    paper_manuscript,
    paper_pdf,


rule data:
    input:
        STAGE_TARGETS["data"],


rule battery:
    input:
        STAGE_TARGETS["battery"],


# `snakemake mechanism` already names the mechanism rule (plant.smk), which makes the
# stage's numbers; this collects its figure too.
rule mechanism_stage:
    input:
        STAGE_TARGETS["mechanism"],


rule control:
    input:
        STAGE_TARGETS["control"],


rule crosscheck:
    input:
        STAGE_TARGETS["crosscheck"],


# `snakemake atlas` names the atlas rule (atlas.smk); this collects the atlas, its table
# and figure and the Monte Carlo bands (beyond the paper, issue 15).
rule atlas_stage:
    input:
        STAGE_TARGETS["atlas"],


rule paper:
    input:
        STAGE_TARGETS["paper"],
