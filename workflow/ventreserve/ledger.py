"""The numbers ledger: provenance records for every number a stage produces.

A record, in memory (docs/workflow.md "Numbers ledger")::

    {key, value, unit, stage, rule, inputs: {path: sha256}, params, code_version,
     data_origin: real | synthetic | user | published | model, note}

``data_origin`` of a derived number is the "weakest" origin among its inputs:
anything touched by a synthetic sample is ``synthetic``.
Stages write ``results/numbers/<stage>.json`` with :func:`write_stage_numbers`.

On disk the provenance is kept once per rule run: a ledger file holds ``provenance``,
``{id: {rule, inputs, input_content, params, code_version}}``, and every record names its
block by ``provenance: id`` (the id is a hash of the block, so merging files never
collides). :func:`read_stage_numbers` and :func:`expand_records` give full records back.
``input_content`` holds, for JSON inputs, the sha256 of their content without time stamps
and timings (``VOLATILE_KEYS``): two identical runs give the same content hashes, while
the file hashes (which Snakemake and ``audit --verify`` check) differ by their time stamps.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
import subprocess
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path

# Order of "weakness": a number inherits the first of these found among its inputs.
ORIGIN_ORDER = ("synthetic", "user", "published", "real", "model")
ORIGINS = set(ORIGIN_ORDER)


def sha256_file(path, chunk_bytes: int = 1 << 20) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(chunk_bytes), b""):
            h.update(block)
    return h.hexdigest()


def hash_inputs(paths) -> dict:
    """``{path: sha256}`` for every existing input file (directories hashed file by file)."""
    out = {}
    for p in paths:
        p = Path(p)
        if p.is_dir():
            for f in sorted(q for q in p.rglob("*") if q.is_file()):
                out[str(f)] = sha256_file(f)
        elif p.exists():
            out[str(p)] = sha256_file(p)
    return out


# Keys of JSON outputs that hold a time stamp or a timing of the run, not a result: left
# out of content hashes (and a ledger key whose last part is one is a timing, not compared
# by ``audit --diff``). A stage that writes another such key adds it here.
VOLATILE_KEYS = frozenset({"written_utc", "retrieved_utc", "wall_time_s", "training_time_s", "elapsed_s",
                           "batch_wall_time_s"})  # the last: each run's record of a control batch job


def is_timing_key(key: str) -> bool:
    """A ledger key that records how long something took (not compared between runs)."""
    return key.rsplit(".", 1)[-1] in VOLATILE_KEYS


def _strip_volatile(obj):
    if isinstance(obj, dict):
        return {k: _strip_volatile(v) for k, v in obj.items() if k not in VOLATILE_KEYS}
    if isinstance(obj, list):
        return [_strip_volatile(v) for v in obj]
    return obj


def content_sha256(path) -> str:
    """sha256 of a JSON file's content without ``VOLATILE_KEYS`` (canonical form); the
    file's sha256 for any other file or a JSON file that does not parse."""
    path = Path(path)
    if path.suffix == ".json":
        try:
            doc = json.loads(path.read_text())
        except (OSError, ValueError):
            return sha256_file(path)
        text = json.dumps(_strip_volatile(doc), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()
    return sha256_file(path)


def content_hashes(paths) -> dict:
    """``{path: content_sha256}`` for the JSON files among ``paths`` (see :func:`hash_inputs`)."""
    return {p: content_sha256(p) for p in paths if p.endswith(".json") and Path(p).is_file()}


_REPO_ROOT = Path(__file__).resolve().parents[2]


def code_version() -> dict:
    """Git commit of the checkout and whether the tree is dirty (``unknown`` outside git)."""
    env = {**os.environ, "GIT_OPTIONAL_LOCKS": "0"}
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=_REPO_ROOT, capture_output=True, text=True,
                                check=True, env=env).stdout.strip()
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=_REPO_ROOT,
                                capture_output=True, text=True, check=True, env=env).stdout
        return {"commit": commit, "dirty": bool(status.strip())}
    except (OSError, subprocess.CalledProcessError):
        return {"commit": "unknown", "dirty": None}


def combine_origins(*origins: str) -> str:
    """The weakest of several data origins (see ``ORIGIN_ORDER``)."""
    present = [o for o in origins if o]
    for o in present:
        if o not in ORIGINS:
            raise ValueError(f"unknown data_origin {o!r}; expected one of {sorted(ORIGINS)}")
    for o in ORIGIN_ORDER:
        if o in present:
            return o
    return "model"


# Units a value is written without in text meant for people (claims report, audit, the
# manuscript's rebuild notes): "1" is the unit one of a count or ratio, which the SI does
# not write after a number; "label" and "version" name what kind of text a value is. The
# files meant for programs (ledger, claims_report.csv) keep the unit as recorded.
UNITS_NOT_WRITTEN = frozenset({"1", "", "label", "version"})


def with_unit(value_text: str, unit: str | None) -> str:
    """``value_text`` followed by its unit, as a person reads it: ``40.18 degC``, ``2310``."""
    return value_text if (unit or "") in UNITS_NOT_WRITTEN else f"{value_text} {unit}"


@dataclass
class NumberRecord:
    key: str
    value: float | int | str | None
    unit: str
    stage: str
    rule: str
    inputs: dict = field(default_factory=dict)
    params: dict = field(default_factory=dict)
    code_version: dict = field(default_factory=dict)
    data_origin: str = "model"
    note: str = ""
    # sha256 of the JSON inputs' content without time stamps (see content_sha256)
    input_content: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.data_origin not in ORIGINS:
            raise ValueError(f"record {self.key}: unknown data_origin {self.data_origin!r}")


def _atomic_write(path, write) -> None:
    """Make ``path`` by ``write(tmp)`` on a temporary file beside it, then an atomic rename;
    nothing half-written is left behind if ``write`` fails."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o644)  # mkstemp makes 0600; results are meant to be read by others
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and an atomic rename."""
    _atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def write_table_csv(path, table, data_origin: str | None = None, float_format: str | None = "%.6g") -> None:
    """Write a result table as CSV (atomically) with a last column ``data_origin`` on every row,
    so that a table made from an embedded sample says ``synthetic`` wherever it is opened, not
    only in the ledger. ``data_origin`` None: the table carries the column already (one origin
    per row, e.g. per site); a table that has it and is given one must agree with it."""
    present = set(table["data_origin"]) if "data_origin" in table.columns else None
    if data_origin is None and present is None:
        raise ValueError(f"{path}: no data_origin given and the table has no data_origin column")
    if data_origin is not None and present is not None and present - {data_origin}:
        raise ValueError(f"{path}: the table's data_origin {sorted(present)} is not {data_origin!r}")
    unknown = sorted((present if data_origin is None else {data_origin}) - ORIGINS)
    if unknown:
        raise ValueError(f"{path}: unknown data_origin {unknown}; expected one of {sorted(ORIGINS)}")
    origins = table["data_origin"] if data_origin is None else data_origin
    out = table.drop(columns="data_origin", errors="ignore").assign(data_origin=origins)
    atomic_write_text(path, out.to_csv(index=False, float_format=float_format))


def write_table_parquet(path, table, data_origin: str, metadata: dict | None = None) -> None:
    """Write a result table as Parquet (atomically) with ``data_origin`` (and any further string
    ``metadata``) in the file's schema metadata: the Parquet counterpart of
    :func:`write_table_csv`'s column, read back by :func:`parquet_data_origin` (readers of the
    columns see no change)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    if data_origin not in ORIGINS:
        raise ValueError(f"{path}: unknown data_origin {data_origin!r}; expected one of {sorted(ORIGINS)}")
    arrow = pa.Table.from_pandas(table, preserve_index=False)
    extra = {**(metadata or {}), "data_origin": data_origin}
    arrow = arrow.replace_schema_metadata({**(arrow.schema.metadata or {}),
                                           **{k.encode(): str(v).encode() for k, v in extra.items()}})
    _atomic_write(path, lambda tmp: pq.write_table(arrow, tmp))


def parquet_data_origin(path, default: str | None = None) -> str | None:
    """The ``data_origin`` a Parquet file's schema metadata records (:func:`write_table_parquet`),
    else ``default``."""
    import pyarrow.parquet as pq

    origin = (pq.read_schema(path).metadata or {}).get(b"data_origin")
    if origin is None:
        return default
    origin = origin.decode()
    if origin not in ORIGINS:
        raise ValueError(f"{path}: unknown data_origin {origin!r} in its Parquet metadata")
    return origin


def write_json(path, obj) -> None:
    atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=False, default=_json_default) + "\n")


def _json_default(o):
    try:
        import numpy as np

        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def make_records(stage: str, rule: str, numbers: list[tuple], inputs, params: dict, data_origin: str) -> list:
    """Records for ``numbers`` = [(key, value, unit[, note]), ...] sharing inputs and params."""
    hashes = hash_inputs(inputs)
    content = content_hashes(list(hashes))
    version = code_version()
    out = []
    for item in numbers:
        key, value, unit = item[:3]
        note = item[3] if len(item) > 3 else ""
        out.append(NumberRecord(key=key, value=value, unit=unit, stage=stage, rule=rule, inputs=hashes,
                                params=params, code_version=version, data_origin=data_origin, note=note,
                                input_content=content))
    return out


PROVENANCE_FIELDS = ("rule", "inputs", "input_content", "params", "code_version")


def provenance_id(block: dict) -> str:
    """Content id of a provenance block (its canonical JSON's sha256, 16 hex digits)."""
    text = json.dumps(block, sort_keys=True, separators=(",", ":"), default=_json_default)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def compact_records(records) -> tuple[list[dict], dict]:
    """``(records, provenance)``: each record's ``rule, inputs, params, code_version`` moved
    to a shared block named by ``provenance: id`` (one block per rule run)."""
    out, blocks = [], {}
    for r in records:
        r = asdict(r) if isinstance(r, NumberRecord) else dict(r)
        r.pop("provenance", None)
        inputs = r.pop("inputs", {}) or {}
        content = r.pop("input_content", None) or content_hashes(list(inputs))
        block = {"rule": r["rule"], "inputs": inputs, "input_content": content,
                 "params": r.pop("params", {}) or {}, "code_version": r.pop("code_version", {}) or {}}
        pid = provenance_id(block)
        blocks.setdefault(pid, block)
        out.append({**r, "provenance": pid})
    return out, blocks


def expand_records(doc: dict, path="ledger") -> list[dict]:
    """Full records of a ledger document (compact or the older one-block-per-record form)."""
    if not isinstance(doc, dict) or not isinstance(doc.get("records"), list):
        raise LedgerError(f"{path} is not a ledger: expected a JSON object with a 'records' list")
    blocks = doc.get("provenance") or {}
    out = []
    for i, r in enumerate(doc["records"]):
        if not isinstance(r, dict) or "key" not in r:
            raise LedgerError(f"{path}: record {i} is not an object with a 'key'")
        pid = r.get("provenance")
        if pid is None:
            out.append(dict(r))
            continue
        if pid not in blocks:
            raise LedgerError(f"{path}: record {r['key']!r} names provenance {pid!r}, which the file lacks")
        block = blocks[pid]
        out.append({**{k: v for k, v in r.items() if k != "provenance"},
                    **{f: block.get(f, {}) for f in PROVENANCE_FIELDS if f != "rule"}, "provenance": pid})
    return out


class LedgerError(ValueError):
    """A ledger file cannot be read (empty, truncated, wrong shape); the message names it."""


def load_ledger_doc(path) -> dict:
    """The JSON document of a ledger file, with a one-line :class:`LedgerError` if the file
    is empty, truncated or not a ledger (``FileNotFoundError`` if it does not exist)."""
    path = Path(path)
    text = path.read_text()
    if not text.strip():
        raise LedgerError(f"ledger {path} is empty")
    try:
        doc = json.loads(text)
    except ValueError as exc:
        raise LedgerError(f"ledger {path} is not valid JSON (truncated?): {exc}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("records"), list):
        raise LedgerError(f"ledger {path} is not a ledger: expected a JSON object with a 'records' list")
    return doc


def write_stage_numbers(path, records: list[NumberRecord]) -> None:
    """Write a stage's records to ``results/numbers/<stage>.json`` (atomically), with the
    provenance of each rule run once (:func:`compact_records`)."""
    keys = [r.key for r in records]
    dupes = sorted({k for k in keys if keys.count(k) > 1})
    if dupes:
        raise ValueError(f"duplicate ledger keys: {', '.join(dupes)}")
    compact, blocks = compact_records(records)
    write_json(path, {
        "written_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "provenance": blocks,
        "records": compact,
    })


def read_stage_numbers(path) -> list[dict]:
    """Full records (``NumberRecord`` fields) of a stage ledger file."""
    fields = set(NumberRecord.__dataclass_fields__)
    return [{k: v for k, v in r.items() if k in fields} for r in expand_records(load_ledger_doc(path), path)]
