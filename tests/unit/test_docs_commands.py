"""Every `snakemake` command that the README and docs/ show parses with Snakemake's own
command-line and config parsers: a user who copies one gets a run, not an argument error.

Found by copying them: `snakemake --config 'plant={dt_s: 2.5}' all` stops with "Invalid config
definition ... (Unparsable value: 'all')", because `--config` takes every following word as a
`name=value`; the README, docs/workflow.md and docs/data.md had a target after `--config`."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from snakemake.cli import parse_config

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from docs_helpers import documented_commands, parse_like_snakemake  # noqa: E402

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
