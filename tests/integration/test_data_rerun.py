"""A changed raw file shows in a dry run and reruns only its own dataset (snakemake job list), on the samples."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from data_helpers import copy_checkout, dry_run_jobs  # noqa: E402

SNAKEMAKE = Path(sys.executable).with_name("snakemake")
TARGETS = ["results/numbers/nasa.json", "data/raw/p42a/manifest.json"]


def _snakemake(workdir, *args):
    cmd = [str(SNAKEMAKE), "-j2", "--config", "data_source=sample", *args, "--", *TARGETS]
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc.stdout + proc.stderr


@pytest.mark.slow
def test_changed_raw_file_reruns_its_fetch_and_only_its_dependants(tmp_path):
    if not SNAKEMAKE.exists():
        pytest.skip(f"snakemake not found next to {sys.executable}")
    work = tmp_path / "wf"
    copy_checkout(work)
    _snakemake(work)
    assert dry_run_jobs(_snakemake(work, "-n")) == {}, "a finished run must be up to date"

    manifest = json.loads((work / "data/raw/nasa_power/manifest.json").read_text())
    assert manifest["data_origin"] == "synthetic"
    phoenix = work / next(f["path"] for f in manifest["files"] if "phoenix" in f["path"])
    original = phoenix.read_bytes()
    phoenix.write_text(phoenix.read_text() + "\n")  # new bytes, new size, still a valid response

    # Every invocation re-verifies the raw files: the dry run already shows the fetch.
    jobs = dry_run_jobs(_snakemake(work, "-n"))
    assert jobs == {"fetch_nasa_power": 1, "raw_manifest": 1, "nasa_hot_sites": 1}, jobs
    out = _snakemake(work)
    # data_source=sample: the fetch rewrites the embedded sample, so the file is verified again.
    assert phoenix.read_bytes() == original
    new = json.loads((work / "data/raw/nasa_power/manifest.json").read_text())
    assert new["data_origin"] == "synthetic" and all(f["origin"] == "synthetic" for f in new["files"])
    assert "manifest_p42a" not in out and dry_run_jobs(_snakemake(work, "-n")) == {}

    # The same change once more reads as the same problem, but it is a new event: Snakemake 9
    # skips a newer input whose checksum equals the one recorded at the job's last run, so the
    # stamp must differ (data.verify: detected_ns), or the fetch would be skipped and the
    # manifest would take the changed file unverified.
    phoenix.write_text(phoenix.read_text() + "\n")
    jobs = dry_run_jobs(_snakemake(work, "-n"))
    assert jobs == {"fetch_nasa_power": 1, "raw_manifest": 1, "nasa_hot_sites": 1}, jobs
    _snakemake(work)
    assert phoenix.read_bytes() == original and dry_run_jobs(_snakemake(work, "-n")) == {}

    # A deleted sample file is noticed too.
    p42a = json.loads((work / "data/raw/p42a/manifest.json").read_text())
    Path(work / p42a["files"][0]["path"]).unlink()
    assert dry_run_jobs(_snakemake(work, "-n")).get("fetch_p42a") == 1
    # ... and so is a deleted fetch record.
    (work / "data/raw/nasa_power/fetch_record.json").unlink()
    assert dry_run_jobs(_snakemake(work, "-n")).get("fetch_nasa_power") == 1
