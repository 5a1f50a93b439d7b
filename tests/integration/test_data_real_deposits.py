"""The real deposit layouts through the workflow in ``real`` mode, from a local server.

Built here from the documented facts (issue 11, docs/data.md), nothing downloaded:

* a Dataverse listing of ``BEV energy dynamic data_V2.zip`` whose download redirects to a
  signed URL; the zip nests the archive in a zip, with the real mode folder names, BEVn_ file
  names, missing signals, SNA codes and the non-session members;
* an OSF node shaped like P42A (9ceav): phase folders, 5/25/40 C Arbin exports, two
  same-named files in different folders, a ``phase_2/EIS`` folder of Gamry workbooks;
* NASA POWER answering every grid point.

Then the faults of issue 11 item 3/4 driven through ``snakemake``: an HTML page served as
the zip, a bad CRC, a zip bomb, a changed raw file and a user-placed file.
"""

from __future__ import annotations

import hashlib
import io
import json
import subprocess
import sys
import urllib.parse
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from data_helpers import REPO, Reply, ScriptedServer, copy_checkout, dry_run_jobs  # noqa: E402

from ventreserve.data import p42a, samples  # noqa: E402

SNAKEMAKE = Path(sys.executable).with_name("snakemake")
ZIP_NAME = "BEV energy dynamic data_V2.zip"
CLIMATE = {"t2m_mean_c": 21.0, "t2m_amplitude_c": 5.5, "cloudiness": 1.0}
pytestmark = pytest.mark.slow


def _kuleuven_zip(tmp: Path) -> bytes:
    """The real layout: outer zip -> nested zip -> top-level folder -> the four mode folders."""
    cfg = yaml.safe_load((REPO / "config/config.yaml").read_text())["data"]["kuleuven"]
    sample = {**cfg["sample"], "sessions_per_mode": 2, "root": "BEV energy dynamic data_V2"}
    inner = samples.kuleuven_zip(tmp / "inner.zip", sample, cfg["modes"], CLIMATE, seed=11)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr(f"BEV energy dynamic data_V2/{ZIP_NAME}", inner.read_bytes())
        zf.writestr("BEV energy dynamic data_V2/readme.txt", "BEV energy dynamics dataset (test copy)\n")
    return buf.getvalue()


def _arbin_csv(seed: int, t_amb_c: float, schedule) -> bytes:
    frame = p42a.simulate_test(schedule, p42a.SAMPLE_TRUTH, t_amb_c, np.random.default_rng(seed))
    return frame.to_csv(index=False).encode()


def _gamry_xlsx() -> bytes:
    import openpyxl

    wb = openpyxl.Workbook()
    ws = wb.active
    ws.append(["Pt", "Time", "Freq", "Zreal", "Zimag", "Zsig", "Zmod", "Zphz"])
    for k in range(5):
        ws.append([k, k, 1000.0 / (k + 1), 0.02, -0.001, 1, 0.02, -3.0])
    out = io.BytesIO()
    wb.save(out)
    return out.getvalue()


class Deposits:
    """Routes of the local server: Dataverse, OSF, NASA POWER."""

    def __init__(self, tmp: Path):
        self.zip_bytes = _kuleuven_zip(tmp)
        self.zip_reply = Reply(200, self.zip_bytes)
        hi = p42a.HIGH_RATE_SCHEDULE
        lo = p42a.LOW_RATE_SCHEDULE
        self.osf_files = {  # OSF path -> bytes
            "phase_1/40C/P42A_HCGT_40C_Channel_1.csv": _arbin_csv(1, 40.0, hi),
            "phase_2/40C/P42A_HCGT_40C_Channel_1.csv": _arbin_csv(2, 40.0, hi),   # same name, other folder
            "phase_1/25C/P42A_CDT_25C_Channel_1.csv": _arbin_csv(3, 25.0, lo),
            "phase_1/5C/P42A_CDT_5C_Channel_1.csv": _arbin_csv(4, 5.0, lo),
            "phase_2/EIS/P42A_EIS_40C_Cell01_SOC50.xlsx": _gamry_xlsx(),
            "phase_2/EIS/P42A_EIS_25C_Cell01_SOC50.xlsx": _gamry_xlsx(),
        }

    def routes(self, url_of):
        listing = {"status": "OK", "data": {"latestVersion": {"files": [
            {"label": ZIP_NAME, "dataFile": {"id": 7, "filename": ZIP_NAME, "filesize": len(self.zip_bytes),
                                             "md5": hashlib.md5(self.zip_bytes).hexdigest()}}]}}}
        routes = {
            "/api/datasets/:persistentId/": [Reply(200, json.dumps(listing))],
            # Dataverse answers the stable API URL with a redirect to a signed, expiring URL.
            "/api/access/datafile/7": [Reply(303, b"", {"Location": "/s3/bucket/abc?X-Amz-Signature=deadbeef"})],
            "/s3/bucket/abc": lambda path: self.zip_reply,
            "/api/temporal/hourly/point": self._power,
        }
        folders = sorted({str(Path(p).parent) for p in self.osf_files} | {"phase_1", "phase_2"})

        def listing_of(prefix):
            items = []
            for f in folders:
                if str(Path(f).parent) == (prefix or "."):
                    items.append({"attributes": {"kind": "folder", "name": Path(f).name},
                                  "relationships": {"files": {"links": {"related": {
                                      "href": url_of(f"/v2/nodes/9ceav/files/osfstorage/{f}/")}}}}})
            for path, data in self.osf_files.items():
                if str(Path(path).parent) == (prefix or "."):
                    items.append({"attributes": {"kind": "file", "name": Path(path).name, "size": len(data),
                                                 "extra": {"hashes": {"md5": hashlib.md5(data).hexdigest(),
                                                                      "sha256": hashlib.sha256(data).hexdigest()}}},
                                  "links": {"download": url_of(f"/download/{path}")}})
            return {"data": items, "links": {"next": None}}

        routes["/v2/nodes/9ceav/files/osfstorage/"] = [Reply(200, json.dumps(listing_of("")))]
        for f in folders:
            routes[f"/v2/nodes/9ceav/files/osfstorage/{f}/"] = [Reply(200, json.dumps(listing_of(f)))]
        for path, data in self.osf_files.items():
            routes[f"/download/{path}"] = [Reply(200, data)]
        return routes

    @staticmethod
    def _power(path):
        q = dict(urllib.parse.parse_qsl(urllib.parse.urlsplit(path).query))
        day = lambda s: f"{s[:4]}-{s[4:6]}-{s[6:]}"  # noqa: E731
        return Reply(200, samples.power_json(float(q["latitude"]), float(q["longitude"]), day(q["start"]),
                                             day(q["end"]), CLIMATE, 5, q["parameters"].split(",")))


def _workdir(tmp_path, url) -> Path:
    work = tmp_path / "wf"
    copy_checkout(work)
    cfg_path = work / "config/config.yaml"
    cfg = yaml.safe_load(cfg_path.read_text())
    d = cfg["data"]
    d["http"].update(connect_timeout_s=2.0, read_timeout_s=5.0, max_retries=1, backoff_s=0.01, min_interval_s=0.0)
    d["nasa_power"]["url"] = f"{url}/api/temporal/hourly/point"
    d["kuleuven"]["dataverse_url"] = url
    d["p42a"]["osf_api_url"] = url
    d["gotion"]["mendeley_url"] = url
    cfg_path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return work


def _snakemake(work, mode, targets, *args, ok=True):
    cmd = [str(SNAKEMAKE), "-j1", "--config", f"data_source={mode}", *args, "--", *targets]
    proc = subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=600)
    text = proc.stdout + proc.stderr
    if ok:
        assert proc.returncode == 0, text[-4000:]
    else:
        assert proc.returncode != 0, text[-4000:]
    return text


def _bad_files_outside_rejected(raw: Path) -> list:
    return [p for p in raw.rglob("*") if p.is_file() and "rejected" not in p.parts and ".verify" not in p.parts
            and p.name not in ("fetch_record.json", "manifest.json")]


@pytest.fixture
def env(tmp_path):
    if not SNAKEMAKE.exists():
        pytest.skip(f"snakemake not found next to {sys.executable}")
    dep = Deposits(tmp_path)
    srv = ScriptedServer({})
    srv.routes.update(dep.routes(lambda p: f"{srv.url}{p}"))
    with srv:
        yield _workdir(tmp_path, srv.url), srv, dep


def test_real_layouts_fetch_parse_merge_fit_in_real_mode(env):
    work, srv, dep = env
    targets = ["results/numbers/kuleuven.json", "results/numbers/p42a.json"]
    _snakemake(work, "real", targets)
    # KU Leuven: the nested zip with the real names parsed; the manifest keeps the stable URL.
    man = json.loads((work / "data/raw/kuleuven/manifest.json").read_text())
    [entry] = man["files"]
    assert man["data_origin"] == "real" and entry["origin"] == "real"
    assert entry["path"].endswith(ZIP_NAME) and entry["url"] == f"{srv.url}/api/access/datafile/7"
    merged = json.loads((work / "data/processed/kuleuven/manifest.json").read_text())
    rep = merged["archive_report"][ZIP_NAME]
    assert rep["nested_zips"] == 1 and rep["session_files"] == 8
    assert rep["sessions_per_mode"] == {"driving": 2, "charging_ac": 2, "charging_dc": 2, "parked": 2}
    assert rep["skipped_members"] == 7 and rep["files_lacking_signal"]["DI_uiSpeed"] == 6
    assert merged["sessions"] == 8 and merged["coverage_min"] == 1.0 and merged["unresolved_rows"] == 0
    numbers = {r["key"]: r for r in json.loads((work / "results/numbers/kuleuven.json").read_text())["records"]}
    assert {"kuleuven.sessions_driving", "kuleuven.sessions_charging_ac", "kuleuven.sessions_charging_dc",
            "kuleuven.sessions_parked"} <= set(numbers)
    # P42A: only the two selected 40 C Arbin files were downloaded, each at its OSF folder path.
    downloads = sorted(r for r in srv.requests if r.startswith("/download/"))
    assert downloads == ["/download/phase_1/40C/P42A_HCGT_40C_Channel_1.csv",
                         "/download/phase_2/40C/P42A_HCGT_40C_Channel_1.csv"]
    pman = json.loads((work / "data/raw/p42a/manifest.json").read_text())
    assert sorted(f["path"] for f in pman["files"]) == [
        "data/raw/p42a/phase_1/40C/P42A_HCGT_40C_Channel_1.csv", "data/raw/p42a/phase_2/40C/P42A_HCGT_40C_Channel_1.csv"]
    fit = {r["key"]: r for r in json.loads((work / "results/numbers/p42a.json").read_text())["records"]}
    assert fit["p42a.n_tests"]["value"] == 2
    # Nothing reruns on an unchanged tree, and nothing is downloaded again.
    n_req = len(srv.requests)
    assert dry_run_jobs(_snakemake(work, "real", targets, "-n")) == {}
    # A changed raw file shows in a dry run: the fetch reruns, accepts it as 'user', and the fit follows.
    f = work / "data/raw/p42a/phase_2/40C/P42A_HCGT_40C_Channel_1.csv"
    f.write_bytes(dep.osf_files["phase_1/40C/P42A_HCGT_40C_Channel_1.csv"])
    jobs = dry_run_jobs(_snakemake(work, "real", targets, "-n"))
    assert jobs.get("fetch_p42a") == 1 and jobs.get("p42a_fit") == 1 and "fetch_kuleuven" not in jobs
    _snakemake(work, "real", targets)
    pman = json.loads((work / "data/raw/p42a/manifest.json").read_text())
    assert {f["path"].split("/")[3]: f["origin"] for f in pman["files"]} == {"phase_1": "real", "phase_2": "user"}
    assert len(srv.requests) == n_req and dry_run_jobs(_snakemake(work, "real", targets, "-n")) == {}


@pytest.mark.parametrize("fault", ["html", "bad_crc", "zip_bomb"])
def test_bad_archive_is_quarantined_and_the_run_goes_on_as_data_source_says(env, fault):
    work, srv, dep = env
    raw = work / "data/raw/kuleuven"
    if fault == "html":
        bad = b"<!DOCTYPE html><html><head><title>Sign in</title></head><body>Log in</body></html>"
    elif fault == "bad_crc":
        data = bytearray(dep.zip_bytes)
        data[len(data) // 3] ^= 0xFF     # one flipped byte inside the nested zip's compressed data
        bad = bytes(data)
    else:
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            zf.writestr("BEV energy dynamic data_V2/driving sessions/BEV1_x.csv", b"0" * (64 << 20))
        bad = buf.getvalue()
    # A user (or an earlier run) left the bad file where the zip belongs.
    raw.mkdir(parents=True)
    (raw / ZIP_NAME).write_bytes(bad)
    # real: the bad file goes to rejected/ with its reason; the download replaces it.
    _snakemake(work, "real", ["data/raw/kuleuven/manifest.json"])
    rejected = sorted((raw / "rejected").iterdir())
    assert len(rejected) == 2 and rejected[1].name.endswith(".reason.txt")
    reason = rejected[1].read_text()
    assert {"html": "an HTML page", "bad_crc": "corrupt", "zip_bomb": "zip bomb"}[fault] in reason
    man = json.loads((raw / "manifest.json").read_text())
    assert [f["origin"] for f in man["files"]] == ["real"]
    assert (raw / ZIP_NAME).read_bytes() == dep.zip_bytes
    # The server now serves the bad bytes: real stops with the place-it-by-hand message, auto falls back.
    (raw / ZIP_NAME).write_bytes(bad)
    dep.zip_reply = Reply(200, bad)
    text = _snakemake(work, "real", ["data/raw/kuleuven/manifest.json"], ok=False)
    assert "DataSourceError" in text and "by hand" in text and str(raw.resolve()) in text
    assert "MemoryError" not in text
    assert _bad_files_outside_rejected(raw) == []
    _snakemake(work, "auto", ["data/raw/kuleuven/manifest.json"])
    man = json.loads((raw / "manifest.json").read_text())
    assert man["data_origin"] == "synthetic" and "fell back" in man["note"]
    assert [p for p in _bad_files_outside_rejected(raw) if "synthetic" not in p.parts] == []
    assert len(list((raw / "rejected").glob("*.reason.txt"))) == 2  # the re-placed bad copy joined the first
