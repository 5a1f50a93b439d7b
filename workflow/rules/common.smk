# Helper functions shared by the rule files, kept apart from them (`snakemake --lint`).
# Included first by the Snakefile, so every rule file can use them.

import importlib.metadata
import json as _json
from pathlib import Path
from pathlib import Path as _Path

from ventreserve.code_inputs import code_inputs as _code_inputs
from ventreserve.data.verify import selector as _selector, verify_stamp as _verify_stamp


def package_code(*entries, extra=()):
    """The package source files a rule's results depend on, listed as its ``code`` input so
    that a code change reruns it (Snakemake tracks the run block's own code, not what it
    imports): the entry modules its run block imports and every ventreserve module they
    import, transitively, found by ventreserve.code_inputs; ``extra`` names files or folders
    under workflow/ventreserve that are read as data, not imported (the FMU's C source).
    Paths are relative to the workflow directory. The fetch checkpoints and raw_manifest
    list no code: their trigger is the raw files' verification (data.smk), and a code edit
    must not re-download data or rewrite the manifest that every stage reads."""
    return _code_inputs(entries, "workflow", extra)


# Final targets: each rule file appends its stage's to ALL_TARGETS; the Snakefile files
# them under their stage name (STAGE_TARGETS) after each include (workflow/rules/targets.smk).
ALL_TARGETS = []
STAGE_TARGETS = {}
_STAGE_MARK = [0]


def file_stage_targets(stage):
    """Append the targets added to ALL_TARGETS since the last call to STAGE_TARGETS[stage]."""
    new = ALL_TARGETS[_STAGE_MARK[0] :]
    _STAGE_MARK[0] = len(ALL_TARGETS)
    STAGE_TARGETS.setdefault(stage, []).extend(new)


# The torch release the surrogate is trained with (a param of control_surrogate, so that the
# between-workflow cache keeps models of different torch versions apart).
TORCH_VERSION = importlib.metadata.version("torch")

# Files the plant's numbers depend on besides config values (the cell parameter file).
CELL_PARAMS = config["plant"]["battery"]["cell_params_file"]


# data.smk
def _raw_manifest_inputs(wildcards):
    record = getattr(checkpoints, FETCH_CHECKPOINT[wildcards.dataset]).get().output.record
    with open(record) as fh:
        files = [f["path"] for f in _json.load(fh)["files"]]
    # A listed file that is gone makes the fetch rerun (see _verified); once it has, the
    # checkpoint re-evaluates this list, so a missing file must not stop the DAG here.
    return {"record": record, "files": [f for f in files if _Path(f).exists()]}


def _verified(dataset):
    return lambda wildcards: _verify_stamp(
        f"data/raw/{dataset}", config["data_source"], _selector(dataset, config["data"])
    )


def _data_params(*sections):
    return {"http": config["data"]["http"], **{s: config["data"][s] for s in sections}}


# atlas.smk
def _atlas_nasa_inputs(wildcards):
    if not config["atlas"]["include_nasa_power_sites"]:
        return {}
    return {
        "nasa_table": "data/processed/nasa_power/hot_sites.parquet",
        "nasa_stats": "data/processed/nasa_power/hot_sites_stats.json",
    }


# control.smk
def _control_jobs(study):
    return [j for j in CONTROL_JOBS if j.rsplit("_", 1)[0] == study]


# paper.smk
def _paper_config_inputs():
    """Configured values that paper/claims.yaml prints (claims with a `config:` path)."""
    from ventreserve.paper.claims import config_value, load_claims

    claims = load_claims(PAPER["claims_file"])
    paths = [c.config for c in claims.claims if c.config] + list(claims.statement_inputs.values())
    return {p: config_value(config, p) for p in paths}


def _paper_manifests():
    # Raw-data manifests name which datasets came from a synthetic sample (report banner).
    return [f"data/raw/{d}/manifest.json" for d, stage in PAPER["datasets"].items() if stage in PAPER_STAGES]


def _anchor_inputs(wildcards):
    names = {"nasa_stats": "nasa", "gotion_fade": "gotion"}
    return {names[k]: a["file"] for k, a in PAPER["anchors"].items() if a["stage"] in PAPER_STAGES}
