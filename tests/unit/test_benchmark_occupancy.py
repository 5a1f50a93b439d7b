"""benchmarks/occupancy.py: core occupancy of a Snakemake run, from the run's log.

The log below is cut from a real `snakemake -j2 all` of this workflow (Snakemake 9.27.1,
2026-12-22), its lines as Snakemake wrote them: two checkpoints in parallel, a rule that
starts when one of them ends, and the target rule ``all``. Only the inputs/outputs lines
between were dropped."""

import pytest

LOG = """\
Select jobs to execute...
Execute 2 jobs...
[Tue Dec 22 07:40:18 2026]
localcheckpoint fetch_kuleuven:
    input: data/raw/kuleuven/.verify/state.json
    output: data/raw/kuleuven/fetch_record.json
    log: logs/data/fetch_kuleuven.log
    jobid: 7
    benchmark: results/benchmarks/rules/fetch_kuleuven.tsv
    reason: Missing output files: data/raw/kuleuven/fetch_record.json
    resources: tmpdir=/tmp
Shell command: None
DAG of jobs will be updated after completion.
[Tue Dec 22 07:40:18 2026]
localcheckpoint fetch_gotion:
    input: data/raw/gotion/.verify/state.json
    output: data/raw/gotion/fetch_record.json
    log: logs/data/fetch_gotion.log
    jobid: 12
    benchmark: results/benchmarks/rules/fetch_gotion.tsv
    reason: Missing output files: data/raw/gotion/fetch_record.json
    resources: tmpdir=/tmp
Shell command: None
DAG of jobs will be updated after completion.
Select jobs to execute...
[Tue Dec 22 07:40:23 2026]
Finished jobid: 7 (Rule: fetch_kuleuven)
1 of 47 steps (2%) done
Updating checkpoint dependencies.
Execute 1 jobs...
[Tue Dec 22 07:40:23 2026]
localcheckpoint fetch_p42a:
    input: data/raw/p42a/.verify/state.json
    output: data/raw/p42a/fetch_record.json
    log: logs/data/fetch_p42a.log
    jobid: 14
    benchmark: results/benchmarks/rules/fetch_p42a.tsv
    reason: Missing output files: data/raw/p42a/fetch_record.json
    resources: tmpdir=/tmp
Shell command: None
DAG of jobs will be updated after completion.
Select jobs to execute...
[Tue Dec 22 07:40:25 2026]
Finished jobid: 12 (Rule: fetch_gotion)
2 of 47 steps (4%) done
[Tue Dec 22 07:40:27 2026]
Finished jobid: 14 (Rule: fetch_p42a)
3 of 47 steps (6%) done
Select jobs to execute...
Execute 1 jobs...
[Tue Dec 22 07:40:27 2026]
localrule all:
    jobid: 0
    resources: tmpdir=/tmp
Shell command: None
[Tue Dec 22 07:40:27 2026]
Finished jobid: 0 (Rule: all)
47 of 47 steps (100%) done
"""


@pytest.fixture(scope="module")
def occupancy(repo_script):
    return repo_script("benchmarks/occupancy.py")


def test_job_spans_pair_each_start_with_its_own_end_and_skip_all(occupancy):
    spans = occupancy.job_spans(LOG)
    assert [(s["rule"], s["jobid"], s["start_s"], s["end_s"]) for s in spans] == [
        ("fetch_kuleuven", 7, 0.0, 5.0),  # by start, then jobid
        ("fetch_gotion", 12, 0.0, 7.0),
        ("fetch_p42a", 14, 5.0, 9.0),
    ]


def test_core_occupancy_counts_idle_core_seconds(occupancy):
    occ = occupancy.core_occupancy(LOG, cores=2)
    assert occ["jobs"] == 3
    assert occ["wall_s"] == 9.0
    assert occ["job_s"] == 7.0 + 5.0 + 4.0
    assert occ["idle_core_s"] == 2 * 9.0 - 16.0  # seconds 7 and 8: only fetch_p42a runs
    assert occ["all_cores_busy_share"] == round(7 / 9, 3)
    assert occ["job_s_by_rule"] == {"fetch_gotion": 7.0, "fetch_kuleuven": 5.0, "fetch_p42a": 4.0}
    # on one core the same jobs would have kept it busy all the time
    assert occupancy.core_occupancy(LOG, cores=1)["all_cores_busy_share"] == 1.0


def test_core_occupancy_refuses_a_log_without_finished_jobs(occupancy):
    unfinished = LOG.split("Select jobs to execute...\n[Tue Dec 22 07:40:25 2026]")[0]
    assert "Finished jobid: 12" not in unfinished
    with pytest.raises(ValueError, match="no finished job"):
        occupancy.core_occupancy("Building DAG of jobs...\n", cores=2)
    with pytest.raises(ValueError, match="cores"):
        occupancy.core_occupancy(LOG, cores=0)
    # a job that never finished is not counted
    assert [s["rule"] for s in occupancy.job_spans(unfinished)] == ["fetch_kuleuven"]


def test_core_lanes_never_overlap_and_use_no_more_lanes_than_jobs_at_once(occupancy):
    spans = occupancy.job_spans(LOG)
    lanes = occupancy.core_lanes(spans)
    assert len(lanes) == len(spans) and max(lanes) + 1 == 2  # two jobs at once at most in this log
    for lane in set(lanes):
        mine = sorted((s["start_s"], s["end_s"]) for s, k in zip(spans, lanes) if k == lane)
        assert all(end <= nxt for (_, end), (nxt, _) in zip(mine, mine[1:]))
    # fetch_p42a starts (5 s) when fetch_kuleuven's lane frees: it takes that lane, not a third
    p42a = next(k for s, k in zip(spans, lanes) if s["rule"] == "fetch_p42a")
    assert p42a == lanes[[s["rule"] for s in spans].index("fetch_kuleuven")]


def test_timeline_figure_is_a_png_with_a_panel_per_run(occupancy, tmp_path):
    spans = occupancy.job_spans(LOG)
    path = tmp_path / "timeline.png"
    occupancy.draw_timeline({"clean": spans, "rerun": spans[:1]}, path, cores=2)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 5000


# Two closed-loop batch jobs as this workflow's `snakemake -j2 all` logged them (Snakemake
# 9.27.1, 2026-12-24; the input lists shortened): the wildcards line follows jobid.
BATCH_LOG = """\
Execute 1 jobs...
[Thu Dec 24 20:18:43 2026]
localrule control_batch:
    input: models/surrogate.pt, results/battery/p42a_fit.json
    output: results/control/batches/robustness_1.parquet, results/control/batches/robustness_1.json
    log: logs/control/batch_robustness_1.log
    jobid: 27
    benchmark: results/benchmarks/rules/control_batch_robustness_1.tsv
    reason: Missing output files: results/control/batches/robustness_1.json
    wildcards: study=robustness, job=1
    resources: tmpdir=/tmp, runtime=90, mem_mb=2000, mem=2 GB, mem_mib=1908
Shell command: None
Select jobs to execute...
[Thu Dec 24 20:18:49 2026]
localrule paper_fig_framework:
    input: workflow/ventreserve/paper/fig_framework.py
    output: results/figures/framework.pdf
    log: logs/paper/fig_framework.log
    jobid: 44
    benchmark: results/benchmarks/rules/paper_fig_framework.tsv
    reason: Missing output files: results/figures/framework.pdf
    resources: tmpdir=/tmp
Shell command: None
[Thu Dec 24 20:18:53 2026]
Finished jobid: 44 (Rule: paper_fig_framework)
[Thu Dec 24 20:20:40 2026]
Finished jobid: 27 (Rule: control_batch)
"""


def test_job_spans_keep_each_jobs_own_wildcards(occupancy):
    spans = {s["rule"]: s for s in occupancy.job_spans(BATCH_LOG)}
    assert spans["control_batch"]["wildcards"] == "study=robustness, job=1"
    assert spans["paper_fig_framework"]["wildcards"] == ""  # not the batch's, logged before it
    assert (spans["control_batch"]["start_s"], spans["control_batch"]["end_s"]) == (0.0, 117.0)
