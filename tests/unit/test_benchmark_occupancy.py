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
