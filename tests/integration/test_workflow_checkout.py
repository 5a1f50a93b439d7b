"""The workflow runs the package of its own checkout and records that checkout's commit,
whatever else is importable; ./run.sh in a copied checkout (venv copied along) runs the copy."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
# the published cell file: the mechanism stage without the battery fit (no data fetch)
PUBLISHED_CELL = "plant={battery: {cell_params_file: config/cell_p42a_published.json}}"

pytestmark = pytest.mark.slow


def _git(cwd, *args) -> str:
    env = {**os.environ, "GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t", "GIT_COMMITTER_NAME": "t",
           "GIT_COMMITTER_EMAIL": "t@t"}
    return subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True, text=True, env=env).stdout.strip()


def _checkout(dest: Path) -> Path:
    """A new git checkout holding this repository's committed tree (HEAD)."""
    dest.mkdir(parents=True)
    archive = subprocess.run(["git", "archive", "HEAD"], cwd=REPO, check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)
    _git(dest, "init", "-q")
    _git(dest, "add", "-A")
    _git(dest, "commit", "-q", "-m", f"checkout {dest.name}")
    return dest


@pytest.fixture(scope="module")
def two_checkouts(tmp_path_factory):
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    base = tmp_path_factory.mktemp("checkouts")
    a, b = _checkout(base / "a"), _checkout(base / "b")
    # checkout b: an edited package (its ledger records a made-up code version), committed
    ledger_b = b / "workflow" / "ventreserve" / "ledger.py"
    text = ledger_b.read_text()
    ledger_b.write_text(text.replace('def code_version() -> dict:\n',
                                     'def code_version() -> dict:\n    return {"commit": "edited-in-b", "dirty": True}\n'))
    _git(b, "commit", "-q", "-am", "b: edited ledger")
    return a, b


def test_run_uses_its_own_checkout_and_records_its_commit(two_checkouts):
    a, b = two_checkouts
    assert _git(a, "rev-parse", "HEAD") != _git(b, "rev-parse", "HEAD")
    # b's package is what a plain `import ventreserve` finds (as an editable install of another
    # checkout would be); a's run must still use a's code
    env = {**os.environ, "PYTHONPATH": str(b / "workflow")}
    probe = subprocess.run([sys.executable, "-c", "import ventreserve; print(ventreserve.__file__)"], env=env,
                           capture_output=True, text=True, check=True, cwd=a)
    assert probe.stdout.strip().startswith(str(b))
    proc = subprocess.run([*SNAKEMAKE, "results/numbers/mechanism.json", "-j1", "--config", PUBLISHED_CELL],
                          cwd=a, env=env, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    doc = json.loads((a / "results" / "numbers" / "mechanism.json").read_text())
    versions = [blk["code_version"] for blk in doc["provenance"].values()]
    assert versions and all(v["commit"] == _git(a, "rev-parse", "HEAD") for v in versions), versions
    # the same checkout b, run in b, records b's edited code
    proc = subprocess.run([*SNAKEMAKE, "results/numbers/mechanism.json", "-j1", "--config", PUBLISHED_CELL],
                          cwd=b, env={**os.environ, "PYTHONPATH": str(a / "workflow")}, capture_output=True,
                          text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    doc = json.loads((b / "results" / "numbers" / "mechanism.json").read_text())
    assert {blk["code_version"]["commit"] for blk in doc["provenance"].values()} == {"edited-in-b"}


def test_snakefile_directory_decides_the_package(two_checkouts, tmp_path):
    """Snakemake started with -s pointing at a's Snakefile from inside b's tree imports a's
    package (the Snakefile's directory decides, not the working directory)."""
    a, b = two_checkouts
    proc = subprocess.run([*SNAKEMAKE, "results/numbers/mechanism.json", "-s", str(a / "Snakefile"), "-d", str(a), "-n",
                           "-j1", "--config", PUBLISHED_CELL], cwd=b,
                          env={**os.environ, "PYTHONPATH": str(b / "workflow")}, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "not from this checkout" not in proc.stderr


def test_run_sh_in_a_copied_checkout_runs_the_copy(tmp_path):
    venv = REPO / ".venv"
    if not (venv / "bin" / "python").exists() or Path(sys.prefix).resolve() != venv.resolve():
        pytest.skip("needs the checkout's own .venv (made by ./run.sh)")
    copy = _checkout(tmp_path / "copy")
    # the venv copied along (hard links: quick, no disk; pip replaces files, never edits them)
    subprocess.run(["cp", "-al", str(venv), str(copy / ".venv")], check=True)
    for call in ("first", "second"):
        proc = subprocess.run(["./run.sh", "python", "-c",
                               "import ventreserve, ventreserve.ledger as l; print(ventreserve.__file__); "
                               "print(l.code_version()['commit'])"],
                              cwd=copy, capture_output=True, text=True, timeout=600,
                              env={k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")})
        assert proc.returncode == 0, proc.stderr[-3000:]
        where, commit = proc.stdout.split()
        assert where == str(copy / "workflow" / "ventreserve" / "__init__.py")
        assert commit == _git(copy, "rev-parse", "HEAD")
        # re-pointed once; the second call finds it done (.venv/.editable_checkout)
        assert ("re-pointing its editable install" in proc.stderr) == (call == "first"), proc.stderr[-3000:]
    # the original's venv still imports the original (the copy's pip did not edit shared files)
    orig = subprocess.run([str(venv / "bin" / "python"), "-c", "import ventreserve; print(ventreserve.__file__)"],
                          cwd="/", capture_output=True, text=True, check=True,
                          env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"})
    assert orig.stdout.strip() == str(REPO / "workflow" / "ventreserve" / "__init__.py")
