"""benchmarks/script_jobs.py: the workflow's run: blocks as script: jobs, for the pipeline benchmark."""

import re
import sys

import pytest

RULES = '''\
checkpoint fetch_x:
    output:
        "a.json",
    run:
        from ventreserve.data.stages import run_fetch_x

        run_fetch_x(params, input, output, log[0])


rule fig_y:
    input:
        "a.json",
    output:
        "b.pdf",
    run:
        from ventreserve.paper.fig_y import run_stage
        run_stage(params, input, output, log[0], wildcards.job)


rule all:
    input:
        "b.pdf",
'''


@pytest.fixture(scope="module")
def script_jobs(repo_script):
    return repo_script("benchmarks/script_jobs.py")


def test_each_run_block_becomes_a_script_with_the_same_lines(script_jobs):
    text, scripts = script_jobs.convert_rule_file(RULES)
    assert sorted(scripts) == ["fetch_x", "fig_y"]
    assert "run:" not in text
    assert text.count('    script:\n        "../scripts/fetch_x.py"\n') == 1
    assert text.count('    script:\n        "../scripts/fig_y.py"\n\n\nrule all:') == 1
    assert scripts["fetch_x"] == script_jobs.PRELUDE + (
        "from ventreserve.data.stages import run_fetch_x\n\nrun_fetch_x(params, input, output, log[0])\n")
    assert scripts["fig_y"].endswith("run_stage(params, input, output, log[0], wildcards.job)\n")
    compile(scripts["fig_y"], "fig_y.py", "exec")


def test_a_run_block_outside_a_rule_is_refused(script_jobs):
    with pytest.raises(ValueError, match="outside a rule"):
        script_jobs.convert_rule_file("    run:\n        pass\n")


def test_the_converted_workflow_plans_the_same_jobs(script_jobs, tmp_path):
    """Every rule of the real workflow converts, and Snakemake plans the same jobs for the
    copy (a dry run of `all` on the embedded samples)."""
    sys.path.insert(0, str(script_jobs.REPO / "tests"))
    import paper_helpers as h

    plain = h.make_sandbox(tmp_path / "plain", stages=None)
    converted = h.make_sandbox(tmp_path / "converted", stages=None)
    n = script_jobs.convert_workflow(converted)
    n_run_blocks = sum(p.read_text().count("\n    run:\n") for p in (plain / "workflow" / "rules").glob("*.smk"))
    assert n == n_run_blocks > 30
    scripts = sorted((converted / "workflow" / "scripts").glob("*.py"))
    assert len(scripts) == n
    for script in scripts:
        compile(script.read_text(), str(script), "exec")
    named = [m for p in (converted / "workflow" / "rules").glob("*.smk")
             for m in re.findall(r'^    script:\n        "\.\./scripts/(\w+)\.py"$', p.read_text(), flags=re.M)]
    assert sorted(named) == sorted(s.stem for s in scripts)

    def planned(wd):
        dry = h.snakemake(wd, "-n", "-j2", "all")
        assert dry.returncode == 0, dry.stderr[-2000:]
        stats = dry.stdout.split("Job stats:", 1)[1]  # "rule  count" rows, then "total  N"
        return sorted((w[0], int(w[1])) for w in map(str.split, stats.splitlines())
                      if len(w) == 2 and w[0].isidentifier() and w[1].isdigit())

    assert planned(converted) == planned(plain) != []
