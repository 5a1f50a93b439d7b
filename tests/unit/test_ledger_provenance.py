"""The ledger keeps provenance once per rule run; content hashes leave time stamps out."""

from __future__ import annotations

import json
import re

import pytest

from ventreserve import ledger
from ventreserve.paper import gather


def _stage(tmp_path, name="demo", n=50, inputs=(), params=None):
    recs = ledger.make_records(name, f"{name}_rule", [(f"{name}.k{i:03d}", float(i), "1") for i in range(n)],
                               inputs=list(inputs), params=params or {"plant": {"dt_s": 5.0}, "seed": 1},
                               data_origin="model")
    path = tmp_path / f"{name}.json"
    ledger.write_stage_numbers(path, recs)
    return path, recs


def test_one_provenance_block_per_rule_run(tmp_path):
    raw = tmp_path / "raw.csv"
    raw.write_text("a\n1\n")
    path, recs = _stage(tmp_path, inputs=[str(raw)])
    doc = json.loads(path.read_text())
    assert len(doc["provenance"]) == 1
    (pid, block), = doc["provenance"].items()
    assert block["inputs"] == {str(raw): ledger.sha256_file(raw)} and block["params"]["seed"] == 1
    assert all(r["provenance"] == pid and "params" not in r and "inputs" not in r for r in doc["records"])
    # read back: the full records, as written
    back = ledger.read_stage_numbers(path)
    assert [ledger.NumberRecord(**r) for r in back] == recs


def test_compact_file_is_much_smaller_than_one_block_per_record(tmp_path):
    big = {"plant": {f"p{i}": float(i) for i in range(200)}}
    path, recs = _stage(tmp_path, n=80, params=big)
    from dataclasses import asdict

    repeated = len(json.dumps({"records": [asdict(r) for r in recs]}, indent=2))
    assert path.stat().st_size < repeated / 10  # measured: 22 kB against 414 kB


def test_gather_keeps_blocks_of_every_stage_and_reads_old_files(tmp_path):
    a, _ = _stage(tmp_path, "alpha", n=3)
    b, _ = _stage(tmp_path, "beta", n=2, params={"other": 2})
    # an older stage file (one block per record) is still read
    old = tmp_path / "gamma.json"
    old.write_text(json.dumps({"records": [{"key": "gamma.x", "value": 1, "unit": "1", "stage": "gamma",
                                            "rule": "g", "inputs": {}, "params": {"q": 3}, "code_version": {},
                                            "data_origin": "model", "note": ""}]}))
    claims = tmp_path / "claims.yaml"
    claims.write_text("tolerances: {t: {abs: 0.1, reason: r}}\nclaims: []\n")
    doc, *_ = gather.gather([a, b, old], claims, {}, None)
    assert len(doc["provenance"]) == 3
    full = {r["key"]: r for r in ledger.expand_records(doc)}
    assert full["beta.k001"]["params"] == {"other": 2} and full["gamma.x"]["params"] == {"q": 3}
    assert full["alpha.k000"]["rule"] == "alpha_rule"


def test_content_hash_leaves_time_stamps_and_timings_out(tmp_path):
    p, q = tmp_path / "a.json", tmp_path / "b.json"
    p.write_text(json.dumps({"written_utc": "2026-01-01T00:00:00+00:00", "files": [
        {"path": "x", "sha256": "ab", "retrieved_utc": "2026-01-01"}], "wall_time_s": 1.5, "value": 3}))
    q.write_text(json.dumps({"value": 3, "files": [{"sha256": "ab", "path": "x", "retrieved_utc": "2027-02-02"}],
                             "wall_time_s": 9.0, "written_utc": "2027-01-01T00:00:00+00:00"}, indent=1))
    assert ledger.sha256_file(p) != ledger.sha256_file(q)
    assert ledger.content_sha256(p) == ledger.content_sha256(q)
    q.write_text(json.dumps({"value": 4, "files": [{"sha256": "ab", "path": "x"}]}))
    assert ledger.content_sha256(p) != ledger.content_sha256(q)
    assert ledger.is_timing_key("control.surrogate.training_time_s") and not ledger.is_timing_key("plant.dt_s")


@pytest.mark.parametrize("text, message", [
    ("", "is empty"),
    ('{"records": [{"key": "a", "val', "not valid JSON (truncated?)"),
    ("[1, 2]", "is not a ledger"),
    ('{"records": {"a": 1}}', "is not a ledger"),
    ('{"records": [{"key": "a", "provenance": "0123"}]}', "names provenance '0123', which the file lacks"),
])
def test_bad_ledger_files_raise_one_line_errors(tmp_path, text, message):
    p = tmp_path / "ledger.json"
    p.write_text(text)
    with pytest.raises(ledger.LedgerError, match=re.escape(message)) as err:
        ledger.expand_records(ledger.load_ledger_doc(p), p)
    assert "\n" not in str(err.value)


def test_content_hash_leaves_the_control_batch_wall_time_out(tmp_path):
    """Each run's record in a control batch JSON carries its job's wall time; two clean builds
    differ only there (measured: 213 ledger keys flagged before), so it is not content."""
    run = {"run_id": "ablation/proposed/seed0", "t_b_max_c": 39.75, "batch_size": 80}
    p, q = tmp_path / "a.json", tmp_path / "b.json"
    p.write_text(json.dumps([{**run, "batch_wall_time_s": 114.4}]))
    q.write_text(json.dumps([{**run, "batch_wall_time_s": 289.1}]))
    assert ledger.content_sha256(p) == ledger.content_sha256(q)
    q.write_text(json.dumps([{**run, "t_b_max_c": 39.76, "batch_wall_time_s": 289.1}]))
    assert ledger.content_sha256(p) != ledger.content_sha256(q)


def test_result_table_carries_its_data_origin_on_every_row(tmp_path):
    """Data honesty: a result CSV made from an embedded sample says so in the file itself."""
    import pandas as pd

    table = pd.DataFrame({"fresh_fraction": [0.3, 0.43], "t_b_peak_c": [39.96, 40.02]})
    out = tmp_path / "results" / "summary.csv"
    ledger.write_table_csv(out, table, "synthetic")
    back = pd.read_csv(out)
    assert list(back.columns) == ["fresh_fraction", "t_b_peak_c", "data_origin"]
    assert (back.data_origin == "synthetic").all()
    assert back.drop(columns="data_origin").equals(table)
    # a table with one origin per row (the atlas: per site) keeps them
    per_site = table.assign(data_origin=["real", "synthetic"])
    ledger.write_table_csv(out, per_site)
    assert pd.read_csv(out).data_origin.tolist() == ["real", "synthetic"]


@pytest.mark.parametrize("origin, column, message", [
    ("sample", None, "unknown data_origin"),
    (None, None, "no data_origin given"),
    (None, ["real", "made-up"], "unknown data_origin"),
    ("real", ["real", "synthetic"], "is not 'real'"),
])
def test_result_table_with_a_wrong_origin_is_refused_and_not_written(tmp_path, origin, column, message):
    import pandas as pd

    table = pd.DataFrame({"t_b_peak_c": [39.96, 40.02]})
    if column is not None:
        table = table.assign(data_origin=column)
    out = tmp_path / "summary.csv"
    with pytest.raises(ValueError, match=message):
        ledger.write_table_csv(out, table, origin)
    assert list(tmp_path.iterdir()) == []


def test_parquet_table_records_its_data_origin_in_the_schema(tmp_path):
    import pandas as pd
    import pyarrow.parquet as pq

    table = pd.DataFrame({"time_s": [0.0, 5.0], "t_b_c": [32.6, 32.7]})
    out = tmp_path / "results" / "traces.parquet"
    ledger.write_table_parquet(out, table, "synthetic", {"source": "stress case"})
    assert pd.read_parquet(out).equals(table)  # readers of the columns see no change
    assert ledger.parquet_data_origin(out) == "synthetic"
    assert pq.read_schema(out).metadata[b"source"] == b"stress case"
    plain = tmp_path / "plain.parquet"
    table.to_parquet(plain, index=False)
    assert ledger.parquet_data_origin(plain) is None and ledger.parquet_data_origin(plain, "model") == "model"
    with pytest.raises(ValueError, match="unknown data_origin"):
        ledger.write_table_parquet(tmp_path / "bad.parquet", table, "sample")
    assert not (tmp_path / "bad.parquet").exists() and not list(tmp_path.glob(".*.tmp"))
