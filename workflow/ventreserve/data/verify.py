"""Every raw file re-verified on every workflow invocation, cheaply.

The fetch checkpoints take ``data/raw/<dataset>/.verify/state.json`` as input, written by
:func:`verify_stamp` while Snakemake builds the DAG (also in a dry run). It compares the
files on disk with the dataset's fetch record:

* every listed file must exist with the recorded size and sha256 (the sha256 is recomputed
  only when a file's size or mtime changed: ``.verify/hash_cache.json``);
* no raw-data candidate may be on disk that the record does not list (a file a user added;
  not judged in ``data_source: sample``, which never reads such files).

When they agree the stamp keeps an old mtime and the fetch stays up to date. When they do
not, the stamp is rewritten (new mtime, the problems in its content), so the fetch
checkpoint is newer-input-stale and reruns. Each new disagreement also gets the time it was
found (``detected_ns``): Snakemake 9 does not rerun a job for a newer input whose checksum
equals the one it recorded when the job last ran, and the same change made twice (a file
edited, restored by its fetch, then edited the same way) would otherwise write the same
stamp again and be missed; the fetch then decides per ``data_source``
(``auto`` re-fetches or falls back loudly, ``real`` stops with the place-it-by-hand
message, a valid user-placed file is accepted and labelled ``user``).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import time
from pathlib import Path

from .fetch import RECORD_NAME, SAMPLE_DIR, VERIFY_DIR, candidate_files

STATE_NAME = "state.json"
CACHE_NAME = "hash_cache.json"
OK = "ok"


def _atomic_json(path: Path, obj) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            json.dump(obj, fh, indent=1, sort_keys=True)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


class HashCache:
    """sha256 per file, recomputed only when (size, mtime_ns) changed."""

    def __init__(self, path: Path):
        self.path = path
        try:
            self.entries = json.loads(path.read_text())
        except (OSError, ValueError):
            self.entries = {}
        self.dirty = False

    def sha256(self, file: Path) -> str:
        st = file.stat()
        key = str(file)
        hit = self.entries.get(key)
        if hit and hit[0] == st.st_size and hit[1] == st.st_mtime_ns:
            return hit[2]
        h = hashlib.sha256()
        with open(file, "rb") as fh:
            while block := fh.read(1 << 20):
                h.update(block)
        self.entries[key] = [st.st_size, st.st_mtime_ns, h.hexdigest()]
        self.dirty = True
        return h.hexdigest()

    def save(self) -> None:
        if self.dirty:
            _atomic_json(self.path, self.entries)


def selector(dataset: str, data_cfg: dict):
    """Which raw-folder paths the dataset's fetch would read (the same rule as the fetch), so
    an unrelated file (notes, a README) never makes the fetch stale."""
    from .repositories import matches

    if dataset in ("nasa_power", "nasa_power_grid"):
        return lambda rel: "/" not in rel and rel.lower().endswith(("." + data_cfg["nasa_power"]["format"].lower()))
    cfg = data_cfg[dataset]
    suffixes = {"kuleuven": [".zip"], "gotion": [".xlsx"]}.get(dataset, cfg.get("suffixes"))
    return lambda rel: matches(rel, cfg.get("files") or (), cfg.get("include", ()), cfg.get("exclude", ()), suffixes)


def problems(raw_dir, data_source: str, cache: HashCache | None = None, select=None) -> list[str]:
    """What differs between the raw folder and its fetch record (empty = verified).
    ``select(relpath)``: which unlisted files count as added raw data (default: all)."""
    raw_dir = Path(raw_dir)
    record_path = raw_dir / RECORD_NAME
    if not record_path.exists():
        return ["no fetch record"]
    try:
        files = json.loads(record_path.read_text())["files"]
        listed = {str(Path(f["path"])): f for f in files}
    except (OSError, ValueError, KeyError, TypeError) as exc:
        return [f"unreadable fetch record ({type(exc).__name__})"]
    cache = cache or HashCache(raw_dir / VERIFY_DIR / CACHE_NAME)
    out = []
    for path_s, entry in sorted(listed.items()):
        path = Path(path_s)
        if not path.is_file():
            out.append(f"missing: {path_s}")
            continue
        if entry.get("size_bytes") is not None and path.stat().st_size != entry["size_bytes"]:
            out.append(f"size changed: {path_s} ({entry['size_bytes']} -> {path.stat().st_size} bytes)")
            continue
        if entry.get("sha256") and cache.sha256(path) != entry["sha256"]:
            out.append(f"content changed: {path_s}")
    if data_source != "sample":
        for path in candidate_files(raw_dir, select):
            if str(path) not in listed:
                out.append(f"added: {path}")
    cache.save()
    return out


def verify_stamp(raw_dir, data_source: str, select=None) -> str:
    """Path of the dataset's verification stamp (an input of its fetch checkpoint), rewritten
    with a fresh mtime only when the raw files and the fetch record disagree."""
    raw_dir = Path(raw_dir)
    stamp = raw_dir / VERIFY_DIR / STATE_NAME
    found = problems(raw_dir, data_source, select=select)
    state = OK if not found else "mismatch " + hashlib.sha256("\n".join(found).encode()).hexdigest()[:16]
    try:
        previous = json.loads(stamp.read_text()).get("state")
    except (OSError, ValueError, AttributeError):
        previous = None
    if state == OK:
        if previous != OK:
            _atomic_json(stamp, {"state": OK, "problems": []})
            os.utime(stamp, (0, 0))  # agreeing files never make the fetch stale
    elif previous != state:
        _atomic_json(stamp, {"state": state, "problems": found[:50], "n_problems": len(found),
                             "detected_ns": time.time_ns()})
    return str(stamp)


__all__ = ["verify_stamp", "problems", "HashCache", "SAMPLE_DIR"]
