"""The `snakemake` commands that README.md and docs/*.md show a user, and Snakemake's own
parsing of them (tests/unit/test_docs_commands.py, tests/integration/test_docs_targets.py)."""

from __future__ import annotations

import contextlib
import io
import re
import shlex
from pathlib import Path

from snakemake.cli import get_argument_parser, parse_config

REPO = Path(__file__).resolve().parents[1]
DOCS = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
FENCE = re.compile(r"^```[^\n]*\n(.*?)^```", re.M | re.S)
# An indented code block: lines indented by 4 or more spaces after a blank line (a list
# item's continuation lines follow their item without one).
INDENTED = re.compile(r"(?:\A|\n\n)((?: {4,}\S[^\n]*(?:\n|\Z))+)")
SHELL_OPERATORS = ("|", "||", "&&", ";", "&")


def command_lines(markdown: str) -> list[str]:
    """Shell lines of the fenced and of the indented code blocks (backslash continuations
    joined) and the inline code spans of the prose (which may wrap over a line break)."""
    lines = []
    for block in FENCE.findall(markdown):
        lines += block.replace("\\\n", " ").splitlines()
    prose = FENCE.sub("", markdown)
    for block in INDENTED.findall(prose):
        lines += [line.strip() for line in block.replace("\\\n", " ").splitlines()]
    lines += re.findall(r"`([^`]+)`", INDENTED.sub("\n", prose).replace("\n", " "))
    return lines


def snakemake_arguments(line: str) -> list[str] | None:
    """The words after `snakemake` (or `.../snakemake`) up to the first shell operator or
    redirection; None when the line runs no Snakemake or is not shell."""
    try:
        words = shlex.split(line, comments=True)
    except ValueError:
        return None
    starts = [i for i, w in enumerate(words) if w == "snakemake" or w.endswith("/snakemake")]
    if not starts:
        return None
    args = []
    for word in words[starts[0] + 1:]:
        if word in SHELL_OPERATORS or word.startswith((">", "2>", "<")):
            break
        args.append(word)
    return args


def documented_commands() -> list[tuple[str, list[str]]]:
    found = []
    for md in DOCS:
        for line in command_lines(md.read_text()):
            args = snakemake_arguments(line)
            if args is not None:
                found.append((md.relative_to(REPO).as_posix(), args))
    return found


def parse_like_snakemake(args: list[str]):
    """Snakemake's argument parser, then its --config parser; SystemExit(0) (--help,
    --version) counts as parsed."""
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()) as err:
        try:
            ns = get_argument_parser().parse_args(args)
        except SystemExit as exit_:
            if exit_.code not in (0, None):
                raise AssertionError(f"snakemake {shlex.join(args)}: {err.getvalue().strip()[-300:]}")
            return None
    if ns.config:
        parse_config(ns.config)
    return ns
