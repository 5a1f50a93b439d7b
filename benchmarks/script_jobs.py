"""A copy of the workflow whose rules are ``script:`` jobs instead of ``run:`` jobs (issue 14).

With local execution, Snakemake runs every job with a ``run:`` directive as a new Snakemake
process. That process imports Snakemake and parses all rule files again, about 2.5 s per job.
A ``script:`` job runs only the Python interpreter on a small script. This tool measures what
that change would give, without changing the workflow. It exports the committed tree
(``git archive HEAD``) into DEST and turns each rule's ``run:`` block into
``workflow/scripts/<rule>.py``: the same lines, with ``input, output, params, log, wildcards``
taken from Snakemake's ``snakemake`` object. It then links the checkout's ``.venv`` into DEST.
Run the pipeline benchmark there:

    .venv/bin/python benchmarks/script_jobs.py /tmp/ventreserve-script-jobs
    bash /tmp/ventreserve-script-jobs/benchmarks/pipeline.sh  # -> its results/benchmarks/pipeline.json

The change is not made in the workflow itself. `snakemake --lint` asks every non-``run:`` rule
for a conda environment or a container (38 lints), and the workflow is lint-clean. Neither can be
built or tested on this machine (docs/control.md, Speed).
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
RULE_HEADER = re.compile(r"^(?:local)?(?:rule|checkpoint) (\w+):")
RUN_LINE = "    run:"
BODY_INDENT = " " * 8
PRELUDE = ("input, output, params, log, wildcards = (snakemake.input, snakemake.output, snakemake.params, "
           "snakemake.log, snakemake.wildcards)\n")


def convert_rule_file(text: str) -> tuple[str, dict[str, str]]:
    """The rule file with every ``run:`` block replaced by ``script: "../scripts/<rule>.py"``,
    and the scripts' text by rule name. A ``run:`` block is the lines indented by eight
    spaces (or blank) after ``    run:``; trailing blank lines stay in the rule file."""
    lines = text.splitlines(keepends=True)
    out, scripts, rule, i = [], {}, None, 0
    while i < len(lines):
        header = RULE_HEADER.match(lines[i])
        if header:
            rule = header.group(1)
        if lines[i].rstrip() != RUN_LINE:
            out.append(lines[i])
            i += 1
            continue
        if rule is None or rule in scripts:
            raise ValueError(f"line {i + 1}: a run: block outside a rule, or a second one in rule {rule}")
        j = i + 1
        while j < len(lines) and (lines[j].startswith(BODY_INDENT) or not lines[j].strip()):
            j += 1
        while j > i + 1 and not lines[j - 1].strip():
            j -= 1
        body = [ln[len(BODY_INDENT):] if ln.strip() else "\n" for ln in lines[i + 1:j]]
        if not any(ln.strip() for ln in body):
            raise ValueError(f"rule {rule}: empty run: block")
        scripts[rule] = PRELUDE + "".join(body)
        out += ["    script:\n", f'        "../scripts/{rule}.py"\n']
        i = j
    return "".join(out), scripts


def convert_workflow(dest: Path) -> int:
    """Convert every rule file under ``dest/workflow/rules``; returns the number of rules."""
    scripts_dir = dest / "workflow" / "scripts"
    scripts_dir.mkdir(exist_ok=True)
    n = 0
    for smk in sorted((dest / "workflow" / "rules").glob("*.smk")):
        text, scripts = convert_rule_file(smk.read_text())
        for rule, body in scripts.items():
            (scripts_dir / f"{rule}.py").write_text(body)
        smk.write_text(text)
        n += len(scripts)
    return n


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dest", type=Path, help="a new or empty folder")
    a = ap.parse_args(argv)
    dest = a.dest.resolve()
    if dest.exists() and any(dest.iterdir()):
        raise SystemExit(f"{dest} is not empty")
    dest.mkdir(parents=True, exist_ok=True)
    archive = subprocess.run(["git", "archive", "HEAD"], cwd=REPO, capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)
    n = convert_workflow(dest)
    (dest / ".venv").symlink_to(REPO / ".venv")
    print(f"{dest}: {n} rules as script: jobs; now run: bash {dest}/benchmarks/pipeline.sh")
    return 0


if __name__ == "__main__":
    sys.exit(main())
