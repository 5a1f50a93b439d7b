"""A scripted HTTP server on 127.0.0.1 for the data-layer tests (no network), and a copy of
the checkout for the tests that run the workflow."""

from __future__ import annotations

import re
import shutil
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
_IGNORE_ANYWHERE = shutil.ignore_patterns(".git", ".venv", ".snakemake", "*.egg-info", "__pycache__", ".pytest_cache")
# run outputs, at the top level only: the package has its own ``data`` sub-package, which the
# copy's workflow imports (the Snakefile uses its own checkout's package)
_TOP_LEVEL_OUTPUTS = {"data", "results", "logs", "models"}


def _ignore(directory, names):
    ignored = set(_IGNORE_ANYWHERE(directory, names))
    if Path(directory).resolve() == REPO.resolve():
        ignored |= _TOP_LEVEL_OUTPUTS & set(names)
    return ignored


def copy_checkout(work: Path) -> Path:
    """Copy this checkout to ``work`` without its environment and run outputs."""
    shutil.copytree(REPO, work, ignore=_ignore)
    return work


class Reply:
    """One scripted answer: status, headers, body; ``truncate_to`` sends fewer bytes than
    Content-Length announces; ``delay_s`` sleeps before the body."""

    def __init__(self, status=200, body=b"", headers=None, truncate_to=None, delay_s=0.0):
        self.status, self.body = status, body if isinstance(body, bytes) else body.encode()
        self.headers = dict(headers or {})
        self.truncate_to, self.delay_s = truncate_to, delay_s


class ScriptedServer:
    """``routes[path]`` is a list of :class:`Reply` (the last one repeats) or a callable
    ``f(path_with_query) -> Reply``. Records requests."""

    def __init__(self, routes: dict):
        self.routes = {k: v if callable(v) else list(v) for k, v in routes.items()}
        self.requests = []
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args):  # keep pytest output clean
                pass

            def do_GET(self):
                path = self.path.split("?", 1)[0]
                server.requests.append(self.path)
                replies = server.routes.get(path)
                if callable(replies):
                    reply = replies(self.path)
                elif not replies:
                    reply = Reply(404, b'{"message": "not found"}')
                else:
                    reply = replies.pop(0) if len(replies) > 1 else replies[0]
                self.send_response(reply.status)
                for k, v in reply.headers.items():
                    self.send_header(k, v)
                self.send_header("Content-Length", str(len(reply.body)))
                self.end_headers()
                if reply.delay_s:
                    time.sleep(reply.delay_s)
                try:
                    self.wfile.write(reply.body[: reply.truncate_to] if reply.truncate_to is not None else reply.body)
                    self.wfile.flush()
                except (BrokenPipeError, ConnectionResetError):
                    pass
                if reply.truncate_to is not None:
                    self.close_connection = True

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.httpd.server_address[1]}"

    def hits(self, path: str) -> int:
        return sum(1 for r in self.requests if r.split("?", 1)[0] == path)

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.httpd.shutdown()
        self.httpd.server_close()


def fast_http(**overrides):
    """An Http client with short timeouts and recorded (not slept) backoff waits."""
    from ventreserve.data.download import Http, HttpSettings

    waits = []
    settings = HttpSettings(**{"connect_timeout_s": 2.0, "read_timeout_s": 2.0, "max_retries": 2, "backoff_s": 0.01,
                               "backoff_max_s": 5.0, "min_interval_s": 0.0, **overrides})
    http = Http(settings, sleep=waits.append)
    return http, waits


def dry_run_jobs(text) -> dict:
    """Rule -> job count from the 'Job stats' table of a Snakemake dry run's output ({} when
    there is nothing to be done)."""
    if "Nothing to be done" in text:
        return {}
    table = text.split("Job stats:", 1)[1]
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)\s*$", table, re.M)
            if m.group(1) != "total"}
