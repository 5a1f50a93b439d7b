"""How busy the cores were during a Snakemake run, read from the run's own log.

A clean `snakemake -j2 all` can be slow for two different reasons: the jobs are too much
work for two cores (work-bound: every core busy almost all the time, and only less work
helps), or the scheduler leaves a core idle while a long job finishes (schedule-bound:
splitting jobs or job priorities help). The job benchmark files cannot tell the two apart,
because they time a job from inside, without the ~2 s each `run:` job spends starting
Snakemake again. Snakemake's log (stderr, or the file under ``.snakemake/log/``) stamps every
job's start and the second its "Finished jobid" line appears, so it can:

    [Tue Dec 22 07:40:51 2026]
    localrule control_batch:
        ...
        jobid: 31
    ...
    [Tue Dec 22 07:41:30 2026]
    Finished jobid: 31 (Rule: control_batch)

(a checkpoint's start line reads ``localcheckpoint fetch_gotion:``; on a cluster ``rule``).

The stamps have one-second resolution; a job shorter than a second counts as zero.
"""

from __future__ import annotations

import datetime as _dt
import re

_STAMP = re.compile(r"^\[(\w{3} \w{3} +\d{1,2} \d\d:\d\d:\d\d \d{4})\]\s*$")
_RULE = re.compile(r"^(?:local)?(?:rule|checkpoint) (\w+):\s*$")
_JOBID = re.compile(r"^\s+jobid: (\d+)\s*$")
_FINISHED = re.compile(r"^Finished jobid: (\d+) \(Rule: (\w+)\)")
_WILDCARDS = re.compile(r"^\s+wildcards: (.+?)\s*$")


def job_spans(log_text: str) -> list[dict]:
    """Every job of the log that started and finished: rule, jobid, its wildcards as logged
    (``"study=robustness, job=1"``; ``""`` for a rule without), start and end seconds after the
    first job started (the target rule ``all`` excluded: it does no work)."""
    stamp = rule = last = None
    starts, ends, wildcards = {}, {}, {}
    for line in log_text.splitlines():
        if m := _STAMP.match(line):
            stamp = _dt.datetime.strptime(m.group(1), "%a %b %d %H:%M:%S %Y")
            last = None  # a job's wildcards line belongs to the block its stamp opens
        elif m := _RULE.match(line):
            rule = m.group(1)
        elif (m := _JOBID.match(line)) and rule is not None:
            last = (m.group(1), rule)
            starts[last] = stamp
            rule = None
        elif (m := _WILDCARDS.match(line)) and last is not None:
            wildcards[last] = m.group(1)
        elif m := _FINISHED.match(line):
            ends[(m.group(1), m.group(2))] = stamp
    # keyed by (jobid, rule): a checkpoint's DAG update must not pair one job's start with
    # another job's end
    done = {k: s for k, s in starts.items() if k in ends and s is not None and k[1] != "all"}
    if not done:
        return []
    t0 = min(done.values())
    return sorted(({"rule": r, "jobid": int(j), "wildcards": wildcards.get((j, r), ""),
                    "start_s": (s - t0).total_seconds(),
                    "end_s": (ends[(j, r)] - t0).total_seconds()} for (j, r), s in done.items()),
                  key=lambda span: (span["start_s"], span["jobid"]))


def core_occupancy(log_text: str, cores: int) -> dict:
    """Wall seconds from the first job's start to the last job's end, the job seconds in it
    (Snakemake's start of each job included), the idle core-seconds (``cores`` x wall minus
    the job seconds) and the share of the wall seconds in which all ``cores`` cores ran a job.
    A share near 1 means the run is work-bound."""
    if cores < 1:
        raise ValueError(f"cores must be >= 1, got {cores}")
    spans = job_spans(log_text)
    if not spans:
        raise ValueError("no finished job in the Snakemake log: cannot measure core occupancy")
    wall_s = max(s["end_s"] for s in spans)
    job_s = sum(s["end_s"] - s["start_s"] for s in spans)
    busy_by_second = [sum(1 for s in spans if s["start_s"] <= t < s["end_s"]) for t in range(int(wall_s))]
    all_busy = sum(1 for n in busy_by_second if n >= cores)
    by_rule: dict[str, float] = {}
    for s in spans:
        by_rule[s["rule"]] = by_rule.get(s["rule"], 0.0) + s["end_s"] - s["start_s"]
    return {
        "cores": cores,
        "jobs": len(spans),
        "wall_s": wall_s,
        "job_s": job_s,
        "idle_core_s": cores * wall_s - job_s,
        "all_cores_busy_share": round(all_busy / wall_s, 3) if wall_s else None,
        "job_s_by_rule": dict(sorted(by_rule.items(), key=lambda kv: -kv[1])),
    }


def core_lanes(spans: list[dict]) -> list[int]:
    """A core lane for each span of :func:`job_spans` (same order): each job goes to the
    lowest-numbered lane that is free at its start (a lane frees at its job's end second), so
    no two jobs of a lane overlap and a run that never had more jobs at once than cores uses
    at most that many lanes. Snakemake does not log which core ran a job; this is a drawing."""
    lane_end: list[float] = []
    lanes = []
    for s in spans:
        free = [i for i, end in enumerate(lane_end) if end <= s["start_s"]]
        lane = free[0] if free else len(lane_end)
        if lane == len(lane_end):
            lane_end.append(s["end_s"])
        else:
            lane_end[lane] = s["end_s"]
        lanes.append(lane)
    return lanes


def draw_timeline(runs: dict[str, list[dict]], path, cores: int, title: str = "") -> None:
    """One panel per run (``name -> spans``): each job a bar on its core lane, the closed-loop
    batches (rule ``control_batch``) in their own colour, every other job labelled when its
    bar is wide enough. Written to ``path`` (PNG); matplotlib is imported here, not at the top."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(runs), 1, figsize=(11, 1.1 + 1.0 * cores * len(runs)), squeeze=False)
    for ax, (name, spans) in zip(axes[:, 0], runs.items()):
        wall_s = max((s["end_s"] for s in spans), default=0.0)
        for s, lane in zip(spans, core_lanes(spans)):
            width = max(s["end_s"] - s["start_s"], 0.5)
            batch = s["rule"] == "control_batch"
            ax.barh(lane, width, left=s["start_s"], height=0.8, color="#c0504d" if batch else "#4f81bd",
                    edgecolor="white", linewidth=0.5)
            if width >= 0.04 * wall_s:
                label = "_".join(v.split("=", 1)[-1] for v in s.get("wildcards", "").split(", ")) if batch else ""
                ax.text(s["start_s"] + width / 2, lane, label or s["rule"].replace("control_", ""), ha="center",
                        va="center", fontsize=6, color="white", clip_on=True)
        ax.set_yticks(range(cores), [f"core {i + 1}" for i in range(cores)])
        ax.set_ylim(cores - 0.5, -0.5)
        ax.set_xlim(0, wall_s * 1.01 if wall_s else 1)
        batch_s = sum(s["end_s"] - s["start_s"] for s in spans if s["rule"] == "control_batch")
        other_s = sum(s["end_s"] - s["start_s"] for s in spans) - batch_s
        ax.set_title(f"{name}: {wall_s:.0f} s wall; closed-loop batches (red) {batch_s:.0f} job-s, "
                     f"{len(spans)} jobs in all, the others {other_s:.0f} job-s", fontsize=8, loc="left")
    axes[-1, 0].set_xlabel("seconds after the first job started (Snakemake's job stamps, 1 s resolution)")
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
