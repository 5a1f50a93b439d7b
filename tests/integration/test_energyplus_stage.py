"""The energyplus_crosscheck stage end to end (short engine runs) and its figure."""

from __future__ import annotations

import copy
import json
from types import SimpleNamespace

import pandas as pd
import pytest

from ventreserve import ledger
from ventreserve.crosscheck import energyplus as ep
from ventreserve.crosscheck import energyplus_engine as engine
from ventreserve.crosscheck import energyplus_figure

ISSUE_KEYS = {"energyplus_version", "warnings", "severe", "fatal", "precondition_time_s",
              "compact_precondition_time_s"}
CANONICAL = {"energyplus.version", "energyplus.warnings", "energyplus.severe", "energyplus.fatal",
             "energyplus.hot_soak_c", "energyplus.precondition_time_s", "energyplus.compact_precondition_time_s",
             "energyplus.precondition_time_ratio"}


def _params(base_config):
    cfg = copy.deepcopy(base_config)
    cfg["energyplus"].update({"timesteps_per_hour": 12, "minimum_warmup_days": 1})
    return {"plant": cfg["plant"], "stress_case": cfg["stress_case"], "energyplus": cfg["energyplus"]}


def _io(tmp_path, repo_root, base_config):
    out = SimpleNamespace(json=str(tmp_path / "energyplus.json"), traces=str(tmp_path / "traces.csv"),
                          run_dir=str(tmp_path / "run"), numbers=str(tmp_path / "numbers.json"))
    return SimpleNamespace(cell=str(repo_root / "config" / "cell_p42a_published.json")), out


@pytest.fixture(scope="module")
def stage(tmp_path_factory, repo_root, base_config, monkeypatch_module):
    tmp = tmp_path_factory.mktemp("stage")
    monkeypatch_module.chdir(repo_root)
    inp, out = _io(tmp, repo_root, base_config)
    summary = ep.run_stage(_params(base_config), inp, out, str(tmp / "log.txt"))
    return summary, out, tmp


@pytest.fixture(scope="module")
def monkeypatch_module():
    mp = pytest.MonkeyPatch()
    yield mp
    mp.undo()


def test_stage_writes_the_issue_keys_and_the_canonical_ledger(stage):
    summary, out, _ = stage
    written = json.loads(open(out.json).read())
    assert ISSUE_KEYS <= set(written)
    assert written["energyplus_version"] == "25.2.0"
    assert (written["warnings"], written["severe"], written["fatal"]) == (0, 0, 0)
    records = {r["key"]: r for r in ledger.read_stage_numbers(out.numbers)}
    assert CANONICAL <= set(records)
    assert records["energyplus.hot_soak_c"]["value"] == 45.0
    assert records["energyplus.precondition_time_s"]["value"] == written["precondition_time_s"]
    assert records["energyplus.precondition_time_ratio"]["value"] == pytest.approx(
        written["precondition_time_s"] / written["compact_precondition_time_s"])
    assert all(r["data_origin"] == "model" and r["inputs"] for r in records.values())


def test_records_hash_what_determines_the_run_not_the_err_with_its_run_date(stage):
    """eplusout.err carries the run date and elapsed time: hashing it would make two identical
    runs differ in every record (issue 11 item 5). The records hash the cell file, IDF and EPW;
    the engine's identity is in the params, its warning counts are records of their own."""
    summary, out, _ = stage
    records = ledger.read_stage_numbers(out.numbers)
    for r in records:
        names = sorted(str(p).rsplit("/", 1)[-1] for p in r["inputs"])
        assert engine.ERR_FILE not in names, r["key"]
        assert any(n.endswith(".idf") for n in names) and any(n.endswith(".epw") for n in names), names
        assert r["params"]["engine"] == {"version": summary["energyplus_version"], "build": summary["engine_build"]}


def test_both_models_precondition_in_minutes_and_agree_in_order(stage):
    summary, out, _ = stage
    for key in ("precondition_time_s", "compact_precondition_time_s"):
        assert 60.0 < summary[key] < summary["cooling_capacity_w"]  # minutes, not seconds or hours
    assert 0.5 < summary["precondition_time_ratio"] < 2.0
    # the sun alone keeps the soaked cabin at 45 C: no heating, the bus-limited cooling holds it
    assert summary["soak_hvac"]["heating_max_w"] == 0.0
    assert 0.0 < summary["soak_hvac"]["cooling_mean_w"] < summary["cooling_capacity_w"]
    # without the fast interior mass the engine's bare air cools much faster
    assert summary["bare_air"]["precondition_time_s"] < 0.6 * summary["precondition_time_s"]
    traces = pd.read_csv(out.traces)
    assert set(traces.case) == {"energyplus", "energyplus_bare_air", "compact"}
    assert set(traces.data_origin) == {"model"}  # engine and compact model runs, no measured data
    for case, tr in traces.groupby("case"):
        target_time = ep.precondition_time_s(tr.time_s, tr.t_air_c, summary["comfort_target_c"])
        expected = {"energyplus": summary["precondition_time_s"], "compact": summary["compact_precondition_time_s"],
                    "energyplus_bare_air": summary["bare_air"]["precondition_time_s"]}[case]
        assert target_time == pytest.approx(expected, rel=1e-4)


def test_figure_is_written(stage):
    _, out, tmp = stage
    fig = SimpleNamespace(pdf=str(tmp / "fig.pdf"), png=str(tmp / "fig.png"))
    energyplus_figure.run_stage({}, SimpleNamespace(json=out.json, traces=out.traces, numbers=out.numbers), fig,
                                str(tmp / "figlog.txt"))
    assert (tmp / "fig.pdf").stat().st_size > 5000 and (tmp / "fig.png").stat().st_size > 5000


def test_a_severe_engine_run_stops_the_stage_with_its_err_lines(tmp_path, repo_root, base_config, monkeypatch):
    monkeypatch.chdir(repo_root)
    real_build = ep.idf.build_idf
    monkeypatch.setattr(ep.idf, "build_idf", lambda *a, **k: real_build(*a, **k).replace(
        "Single Heating Or Cooling,\n  Control Type,\n  3;", "Single Heating Or Cooling,\n  Control Type,\n  4;"))
    inp, out = _io(tmp_path, repo_root, base_config)
    with pytest.raises(engine.EnergyPlusRunError, match="Control Type Schedule=SINGLE HEATING OR COOLING"):
        ep.run_stage(_params(base_config), inp, out, str(tmp_path / "log.txt"))
    assert not (tmp_path / "energyplus.json").exists()
    assert "Severe" in (tmp_path / "log.txt").read_text()
