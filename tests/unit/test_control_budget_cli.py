"""The CEM budget study's command line reads budgets as POPULATIONxITERATIONS and refuses anything else."""

from __future__ import annotations

import argparse

import pytest

from ventreserve.control import cem_budget


def test_budget_reads_population_by_iterations():
    assert cem_budget.budget("128x5") == (128, 5)
    assert cem_budget.budget("64x3") == (64, 3)


@pytest.mark.parametrize("text", ["128", "x5", "128x", "128x0", "1x5", "12.5x3", "-4x2", "axb"])
def test_budget_refuses_what_is_not_a_budget(text):
    with pytest.raises(argparse.ArgumentTypeError, match="POPULATIONxITERATIONS"):
        cem_budget.budget(text)


def test_command_line_rejects_a_bad_budget_before_any_run(capsys):
    with pytest.raises(SystemExit) as err:
        cem_budget.main(["128x5", "64"])
    assert err.value.code == 2
    assert "is not POPULATIONxITERATIONS" in capsys.readouterr().err
