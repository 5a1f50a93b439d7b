"""`snakemake` with no target builds `all`, as a Snakemake user expects and as the rule says
(`default_target: True`). Snakemake ignores that directive in an included rule file
(snakemake/snakemake#2056): with `rule all` in workflow/rules/targets.smk a bare `snakemake`
planned nothing and `snakemake --report FILE` failed on the empty DAG."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from paper_helpers import dry_run_rules, make_sandbox  # noqa: E402


def test_no_target_plans_the_same_jobs_as_all(tmp_path):
    work = make_sandbox(tmp_path / "wf", stages=None)
    with_all = dry_run_rules(work, ["all"])
    assert "all" in with_all and "control_batch" in with_all and "paper_gather" in with_all
    assert dry_run_rules(work, []) == with_all
