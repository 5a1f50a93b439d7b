#!/usr/bin/env bash
# Pipeline benchmark (issue 7): wall time and peak memory of
#   (1) a clean `snakemake -j2 all` on the embedded samples (data_source: sample), and
#   (2) the rerun after one raw file read by a single stage changes (GOTION), and
#   (3) the rerun after the P42A raw file changes (it feeds the plant: most of the DAG reruns),
# in a fresh copy of the workflow (the checkout's results/ are not touched).
# Writes results/benchmarks/pipeline.json with the top-level keys the issue-14 check reads:
#   clean_s       wall time of the clean `snakemake -j2 all` [s]           (target < 180 s)
#   rerun_p42a_s  wall time of the rerun after the P42A raw file changes [s] (target < 150 s)
#   peak_rss_mb   largest max_rss of any job over all three runs [MB], from the jobs'
#                 Snakemake benchmark files (results/benchmarks/rules/*.tsv)       (target < 1024 MB)
# plus the details of each run (the single-stage rerun keeps issue 7's 60 s target) and:
#   clean_all.job_time  where the clean build's time goes: every job's wall seconds from its
#                       benchmark file and the closed-loop batches' share of their sum;
#   <run>.occupancy     how busy the two cores were (benchmarks/occupancy.py, from Snakemake's
#                       job stamps): all_cores_busy_share near 1 means the run is work-bound,
#                       so no scheduling change can shorten it;
#   <run>.spans         every job's rule, start and end second (the same stamps), drawn as
#                       results/benchmarks/pipeline_timeline.png (one panel per run).
# Takes minutes: run it once, on an otherwise idle machine.
#   benchmarks/pipeline.sh [RAW_FILE]   RAW_FILE (relative to the workflow) for (2) defaults to
#   the first file of data/raw/gotion/manifest.json.
set -euo pipefail
cd "$(dirname "$0")/.."
exec .venv/bin/python - "$@" <<'PY'
import csv, datetime, json, os, platform, re, resource, subprocess, sys, tempfile, time
from pathlib import Path

sys.path.insert(0, "tests")
sys.path.insert(0, "benchmarks")
import paper_helpers as h
from machine import machine_info
from occupancy import core_occupancy, draw_timeline, job_spans

sys.path.insert(0, "workflow")
from ventreserve.ledger import code_version

SNAKEMAKE = str(Path(".venv/bin/snakemake").resolve())
CORES = 2  # the issue's machine; every run below is `snakemake -j2`
CLEAN_TARGET_S, RERUN_TARGET_S, RERUN_P42A_TARGET_S, PEAK_RSS_TARGET_MB = 180.0, 60.0, 150.0, 1024.0


def job_column(wd: Path, column: str) -> dict:
    """The largest value of one column over the rows of every job benchmark file the workflow
    wrote (Snakemake's ``benchmark:``), keyed by file; a rerun overwrites its jobs' files, so
    read after every run. ``max_rss`` [MB] is the job's memory peak, ``s`` its wall time [s]."""
    values_by_file = {}
    for tsv in sorted((wd / "results" / "benchmarks" / "rules").rglob("*.tsv")):
        with tsv.open(newline="") as fh:
            values = []
            for row in csv.DictReader(fh, delimiter="\t"):
                try:
                    values.append(float(row.get(column, "")))
                except ValueError:
                    pass  # "NA" / "-": the job ended before a sample was taken
        if values:
            values_by_file[str(tsv.relative_to(wd))] = max(values)
    return values_by_file


def job_peak_rss_mb(wd: Path) -> dict:
    return job_column(wd, "max_rss")


def where_the_time_goes(job_s: dict) -> dict:
    """The clean build's job seconds (core-seconds: each job is one single-threaded process),
    the closed-loop batches' share of them, and the jobs by wall time."""
    closed_loop = sum(v for k, v in job_s.items() if Path(k).name.startswith("control_batch_"))
    total = sum(job_s.values())
    return {"jobs_s_total": round(total, 1), "closed_loop_jobs_s": round(closed_loop, 1),
            "closed_loop_share": round(closed_loop / total, 3) if total else None,
            "job_s": {k: round(v, 1) for k, v in sorted(job_s.items(), key=lambda kv: -kv[1])}}


def timed(cmd, cwd):
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env=h.sandbox_env(cwd))
    wall = time.perf_counter() - t0
    peak_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout[-3000:] + proc.stderr[-3000:])
        raise SystemExit(f"benchmark command failed: {' '.join(cmd)}")
    jobs = proc.stdout.count("Finished jobid") + proc.stderr.count("Finished jobid")
    # how busy the cores were, from Snakemake's own job stamps (work-bound or schedule-bound)
    occupancy = core_occupancy(proc.stdout + "\n" + proc.stderr, CORES)
    # ru_maxrss of children is the largest single process (snakemake or one job) so far
    return {"wall_s": round(wall, 2), "peak_rss_mb": round(max(peak_kb, before) / 1024, 1), "jobs": jobs,
            "occupancy": occupancy, "spans": job_spans(proc.stdout + "\n" + proc.stderr)}


def first_raw_file(wd: Path, dataset: str, fallback: str) -> str:
    manifest = wd / f"data/raw/{dataset}/manifest.json"
    if manifest.exists():
        files = [f["path"] for f in json.loads(manifest.read_text()).get("files", [])
                 if not f["path"].endswith("manifest.json")]
        if files:
            return files[0]
    return fallback


def rerun_after_change(wd: Path, raw: str) -> dict:
    path = wd / raw
    path.write_bytes(path.read_bytes() + b"\n")  # a change of content (trailing newline)
    dry = subprocess.run([SNAKEMAKE, "-n", f"-j{CORES}", "all"], cwd=wd, capture_output=True, text=True,
                         env=h.sandbox_env(wd))
    # checkpoints too: the dry run prints a fetch as "localcheckpoint fetch_p42a:"
    started = re.findall(r"^\s*(?:local)?(?:rule|checkpoint) (\w+):", dry.stdout + dry.stderr, flags=re.M)
    rules = sorted(set(started))
    return {**timed([SNAKEMAKE, f"-j{CORES}", "all"], wd), "changed_file": raw, "rules": rules}


MACHINE = machine_info()  # before the runs: the load average of an idle machine
CODE = code_version()  # the checkout the copy is made from, before the runs
with tempfile.TemporaryDirectory(prefix="ventreserve-bench-") as tmp:
    wd = h.make_sandbox(Path(tmp) / "wf", stages=None)
    clean = timed([SNAKEMAKE, f"-j{CORES}", "all"], wd)
    job_rss = job_peak_rss_mb(wd)
    clean_jobs = where_the_time_goes(job_column(wd, "s"))
    # (a) a raw file read by one stage only (GOTION: fade -> battery numbers -> paper), unless given
    single = rerun_after_change(wd, sys.argv[1] if len(sys.argv) > 1 else first_raw_file(
        wd, "gotion", "config/cell_p42a_published.json"))
    for k, v in job_peak_rss_mb(wd).items():
        job_rss[k] = max(v, job_rss.get(k, 0.0))
    # (b) the P42A raw file: the cell fit feeds the plant, so nearly everything downstream reruns
    wide = rerun_after_change(wd, first_raw_file(wd, "p42a", "config/cell_p42a_published.json"))
    for k, v in job_peak_rss_mb(wd).items():
        job_rss[k] = max(v, job_rss.get(k, 0.0))

if not job_rss:
    raise SystemExit("no job benchmark file with a max_rss value: cannot report peak_rss_mb")
peak_job = max(job_rss, key=job_rss.get)

out = {
    "clean_s": clean["wall_s"],
    "rerun_p42a_s": wide["wall_s"],
    "peak_rss_mb": round(job_rss[peak_job], 1),
    "peak_rss_job": peak_job,
    "targets": {"clean_s": CLEAN_TARGET_S, "rerun_p42a_s": RERUN_P42A_TARGET_S, "peak_rss_mb": PEAK_RSS_TARGET_MB},
    "within_targets": {"clean_s": clean["wall_s"] < CLEAN_TARGET_S,
                       "rerun_p42a_s": wide["wall_s"] < RERUN_P42A_TARGET_S,
                       "peak_rss_mb": job_rss[peak_job] < PEAK_RSS_TARGET_MB},
    "job_peak_rss_mb": job_rss,
    "written_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    "host": platform.node(), "cpus": os.cpu_count(), "data_source": "sample",
    "code_version": CODE,
    # the speed of this kind of machine can drift during a run (2x seen on 2026-12-21)
    "machine_info": MACHINE, "machine_info_at_end": machine_info(),
    "load_avg_at_end": os.getloadavg(),
    "clean_all": {**clean, "target_s": CLEAN_TARGET_S, "within_target": clean["wall_s"] < CLEAN_TARGET_S,
                  "job_time": clean_jobs},
    "rerun_after_raw_change": {**single, "target_s": RERUN_TARGET_S, "within_target": single["wall_s"] < RERUN_TARGET_S},
    "rerun_after_p42a_change": {**wide, "target_s": RERUN_P42A_TARGET_S,
                                "within_target": wide["wall_s"] < RERUN_P42A_TARGET_S},
    "max_child_ru_maxrss_mb": max(clean["peak_rss_mb"], single["peak_rss_mb"], wide["peak_rss_mb"]),
    "note": "peak_rss_mb (top level) is the largest max_rss of any job in its Snakemake benchmark file "
            "(Snakemake samples it every 0.5 s for a job's first 30 s, then every 30 s, so a short spike late "
            "in a long job can be missed; max_child_ru_maxrss_mb is the exact peak of the largest process); "
            "the per-run peak_rss_mb is ru_maxrss of the largest child process (snakemake itself or a job); "
            "the 1-minute target applies to a single-stage rerun (rerun_after_raw_change)",
}
Path("results/benchmarks").mkdir(parents=True, exist_ok=True)
# where a person would rather look than read: every job of the three runs on its core lane
draw_timeline({"clean snakemake -j2 all": clean["spans"],
               f"rerun after a change of {single['changed_file']}": single["spans"],
               f"rerun after a change of {wide['changed_file']}": wide["spans"]},
              "results/benchmarks/pipeline_timeline.png", CORES,
              title=f"benchmarks/pipeline.sh, {CODE['commit'][:7]}{' (dirty)' if CODE['dirty'] else ''}, "
                    f"{out['written_utc']}, reference kernel {MACHINE.get('reference_kernel_ms')} ms")
tmp = Path("results/benchmarks/.pipeline.json.tmp")
tmp.write_text(json.dumps(out, indent=2) + "\n")
tmp.replace("results/benchmarks/pipeline.json")
print(json.dumps(out, indent=2))
PY
