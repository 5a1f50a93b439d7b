"""Every `snakemake` command that the README and docs/ show parses with Snakemake's own
command-line and config parsers: a user who copies one gets a run, not an argument error.

Found by copying them: `snakemake --config 'plant={dt_s: 2.5}' all` stops with "Invalid config
definition ... (Unparsable value: 'all')", because `--config` takes every following word as a
`name=value`; the README, docs/workflow.md and docs/data.md had a target after `--config`."""

from __future__ import annotations

import contextlib
import io
import re
import shlex
from pathlib import Path

import pytest
from snakemake.cli import get_argument_parser, parse_config

REPO = Path(__file__).resolve().parents[2]
DOCS = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
FENCE = re.compile(r"^```[^\n]*\n(.*?)^```", re.M | re.S)
SHELL_OPERATORS = ("|", "||", "&&", ";", "&")


def command_lines(markdown: str) -> list[str]:
    """Shell lines of the fenced blocks (backslash continuations joined) and the inline
    code spans of the prose (which may wrap over a line break)."""
    lines = []
    for block in FENCE.findall(markdown):
        lines += block.replace("\\\n", " ").splitlines()
    lines += re.findall(r"`([^`]+)`", FENCE.sub("", markdown).replace("\n", " "))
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


COMMANDS = documented_commands()


def test_the_docs_show_snakemake_commands_with_config_values():
    assert len(COMMANDS) >= 40
    assert any("--config" in args for _, args in COMMANDS)


@pytest.mark.parametrize("doc,args", COMMANDS, ids=[f"{d}:{' '.join(a)[:60]}" for d, a in COMMANDS])
def test_documented_snakemake_command_parses(doc, args):
    parse_like_snakemake(args)


def test_a_target_after_config_is_refused_as_snakemake_refuses_it():
    with pytest.raises(ValueError, match="Unparsable value: 'all'"):
        parse_like_snakemake(["--config", "plant={dt_s: 2.5}", "all"])
    ns = parse_like_snakemake(["all", "--config", "plant={dt_s: 2.5}"])
    assert ns.targets == ["all"] and parse_config(ns.config) == {"plant": {"dt_s": "2.5"}}
