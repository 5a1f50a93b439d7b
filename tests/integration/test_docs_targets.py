"""What the documented `snakemake` commands name exists in the workflow: every target is a rule
or a file some rule makes, every `--forcerun` entry a rule or file that does work (not one of
the collectors: forcing `all` does nothing, so `--forcerun X all` was meant as a target), and
every `--profile` a folder of this checkout. Upper-case words (`ARGS`) are placeholders."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from docs_helpers import REPO, documented_commands, parse_like_snakemake  # noqa: E402
from paper_helpers import make_sandbox, sandbox_env, snakemake  # noqa: E402

# The workflow's rules and its collectors (no output, no run), from Snakemake's own parse of
# the Snakefile, in a process of its own (the Snakefile edits sys.path and the environment).
RULES_SCRIPT = """
import json
from pathlib import Path
from snakemake.api import SnakemakeApi
from snakemake.settings.types import OutputSettings, ResourceSettings
with SnakemakeApi(OutputSettings(quiet=set())) as api:
    wf = api.workflow(resource_settings=ResourceSettings(cores=1), snakefile=Path("Snakefile"),
                      workdir=Path("."))._workflow
    print(json.dumps({"rules": sorted(r.name for r in wf.rules),
                      "collectors": sorted(r.name for r in wf.rules if not r.output and r.norun)}))
"""


def _named():
    targets, forced, profiles = {}, {}, {}
    for doc, args in documented_commands():
        ns = parse_like_snakemake(args)
        if ns is None:
            continue
        for t in ns.targets:
            targets.setdefault(t, doc)
        for t in ns.forcerun or []:
            forced.setdefault(t, doc)
        for p in ns.profile or []:
            profiles.setdefault(p, doc)
    return targets, forced, profiles


def test_documented_targets_forceruns_and_profiles_exist(tmp_path):
    work = make_sandbox(tmp_path / "wf", stages=None)
    proc = subprocess.run([sys.executable, "-c", RULES_SCRIPT], cwd=work, capture_output=True, text=True,
                          env=sandbox_env(work), timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    found = json.loads(proc.stdout.strip().splitlines()[-1])
    rules, collectors = set(found["rules"]), set(found["collectors"])
    assert {"all", "mechanism", "control_batch"} <= rules and "all" in collectors

    targets, forced, profiles = _named()
    assert "all" in targets and profiles
    named = {**targets, **forced}
    names = {t: d for t, d in named.items() if not t.isupper()}
    not_rules = {t: d for t, d in names.items() if "/" not in t and t not in rules}
    assert not not_rules, f"documented targets that are no rule: {not_rules}"
    forced_collectors = {t: d for t, d in forced.items() if t in collectors}
    assert not forced_collectors, f"--forcerun of a collector (meant as a target?): {forced_collectors}"
    missing_profiles = {p: d for p, d in profiles.items() if not (REPO / p / "config.yaml").is_file()}
    assert not missing_profiles, missing_profiles

    files = sorted(t for t in names if "/" in t)
    assert len(files) >= 10
    plan = snakemake(work, "-n", "--forceall", "-j1", *files)
    assert plan.returncode == 0, f"a documented file target has no rule:\n{plan.stdout[-1500:]}{plan.stderr[-1500:]}"
