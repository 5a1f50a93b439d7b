"""A throw-away copy of the workflow for end-to-end checks of the paper stage (used by
tests/integration/test_paper_*.py and .ci/slurm_test.sh): the Snakefile, config, rules,
schemas, profiles and paper/ copied to a directory, with paper.stages set to the stages
asked for and the raw-data mode forced to the embedded samples."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
# A small target of the workflow: the mechanism stage, its figure, the gather, the tables
# and the framework figure (no data download, no training).
SMALL_TARGETS = ["results/paper/claims_report.csv", "results/tables/table4_ablation.csv",
                 "results/figures/framework.pdf", "results/figures/mechanism.pdf"]
# Time stamps, and what they make differ: the git commit of the checkout (identical for two
# runs unless someone commits in between) and the hash of a stage file (it holds its
# own written_utc; its records are compared key by key instead).
TIMESTAMP_KEYS = {"written_utc", "code_version", "sha256"}
_IGNORE = shutil.ignore_patterns("__pycache__", "*.egg-info", ".snakemake")


def make_sandbox(dest, stages=("mechanism",)) -> Path:
    """Copy the workflow to ``dest``; ``stages=None`` keeps config's paper.stages."""
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy2(REPO / "Snakefile", dest / "Snakefile")
    for d in ("config", "workflow", "paper"):
        shutil.copytree(REPO / d, dest / d, ignore=_IGNORE, dirs_exist_ok=True)
    # Edit the text, not a YAML round trip: PyYAML reads e.g. 1.0e5 as a string, Snakemake as a number.
    cfg_path = dest / "config" / "config.yaml"
    text = cfg_path.read_text()
    cfg = yaml.safe_load(text)
    text = _set_line(text, r"^data_source:.*$", "data_source: sample")
    if stages is not None:
        # the flow list may span lines: match up to its closing bracket
        text = _set_line(text, r"^  stages:\s*\[[^\]]*\]", f"  stages: [{', '.join(stages)}]", after="\npaper:")
        if yaml.safe_load(text)["paper"]["stages"] != list(stages):
            raise ValueError(f"sandbox config: paper.stages was not set to {list(stages)}")
    cell = cfg["plant"]["battery"]["cell_params_file"]
    if stages is not None and "battery" not in stages and not (dest / cell).is_file():
        # the fit is made by the battery stage, outside this target: use the published cell
        text = _set_line(text, r"^(\s+cell_params_file:).*$", r"\1 config/cell_p42a_published.json")
    cfg_path.write_text(text)
    return dest


def _set_line(text: str, pattern: str, repl: str, after: str = "") -> str:
    start = text.index(after) if after else 0
    head, tail = text[:start], text[start:]
    tail, n = re.subn(pattern, repl, tail, count=1, flags=re.M)
    if n != 1:
        raise ValueError(f"config line {pattern!r} not found")
    return head + tail


def sandbox_env(workdir) -> dict:
    """Environment that imports the package from the sandbox's own copy (PYTHONPATH wins
    over the editable install), so edits in the checkout during a run do not leak in."""
    return {**os.environ, "PYTHONPATH": str(Path(workdir).resolve() / "workflow")}


def snakemake(workdir, *args, timeout=600) -> subprocess.CompletedProcess:
    return subprocess.run([SNAKEMAKE, *args], cwd=workdir, capture_output=True, text=True, timeout=timeout,
                          env=sandbox_env(workdir))


def dry_run_rules(workdir, targets) -> list[str]:
    """Rules of the jobs a dry run would execute for ``targets``."""
    proc = snakemake(workdir, "-n", "-j1", *targets)
    if proc.returncode != 0:
        raise RuntimeError(f"dry run failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return sorted(set(re.findall(r"^\s*(?:local)?rule (\w+):", proc.stdout + proc.stderr, flags=re.M)))


def strip_timestamps(obj):
    if isinstance(obj, dict):
        return {k: strip_timestamps(v) for k, v in obj.items() if k not in TIMESTAMP_KEYS}
    if isinstance(obj, list):
        return [strip_timestamps(v) for v in obj]
    return obj


def ledger_without_timestamps(workdir) -> dict:
    return strip_timestamps(json.loads((Path(workdir) / "results" / "numbers" / "ledger.json").read_text()))
