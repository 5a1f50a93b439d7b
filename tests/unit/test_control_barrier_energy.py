"""The barrier-energy comparison (issue 10, who holds comfort): each barrier ablation's drive
energy relative to the proposed run of the same seed, against Table 4's, and the seeds in which
the paper's energy order holds."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from ventreserve import ledger
from ventreserve.control import barrier_energy as be
from ventreserve.paper import style


def _table(energies_by_seed: dict, origin="synthetic") -> pd.DataFrame:
    rows = [{"policy": p, "seed": seed, "drive_energy_kwh": e, "data_origin": origin}
            for seed, row in energies_by_seed.items() for p, e in zip(be.PAPER_ORDER, row)]
    rows.append({"policy": "fixed_max_compressor", "seed": 1, "drive_energy_kwh": 0.6, "data_origin": origin})
    return pd.DataFrame(rows)


def test_paper_energies_come_from_the_claims_file(repo_root):
    paper = be.paper_energies(repo_root / "paper" / "claims.yaml")
    assert paper == {"proposed": 0.4835, "comfort_cbf_only": 0.4542, "battery_cbf_only": 0.4508, "no_cbf": 0.3958}


def test_shares_are_per_seed_and_the_order_is_counted_per_seed():
    paper = dict(zip(be.PAPER_ORDER, (0.5, 0.45, 0.4, 0.3)))
    # seed 1 in the paper's order; seed 2 with the comfort barrier idle (battery-only = proposed)
    table = _table({1: (0.40, 0.38, 0.36, 0.34), 2: (0.50, 0.45, 0.50, 0.44)})
    out = be.compare({"rebuild": table}, paper).set_index(["source", "policy"])
    assert out.loc[("paper", "battery_cbf_only"), "energy_vs_proposed_pct"] == pytest.approx(-20.0)
    bat = out.loc[("rebuild", "battery_cbf_only")]
    assert bat.energy_vs_proposed_pct == pytest.approx((-10.0 + 0.0) / 2)
    assert (bat.energy_vs_proposed_pct_seed_min, bat.energy_vs_proposed_pct_seed_max) == pytest.approx((-10.0, 0.0))
    assert bat.n_seeds == 2 and bat.paper_order_n_seeds == 1
    assert set(out.loc["rebuild"].data_origin) == {"synthetic"} and set(out.loc["paper"].data_origin) == {"published"}


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.drop(columns="data_origin"), "lacks column"),
    (lambda t: t[t.policy != "no_cbf"], "no runs of"),
    (lambda t: t[~((t.policy == "no_cbf") & (t.seed == 2))], "seeds \\[2\\] lack a policy"),
    (lambda t: pd.concat([t, t.iloc[:1]]), "more than one row"),
])
def test_tables_that_cannot_be_compared_seed_by_seed_are_refused(edit, message):
    table = edit(_table({1: (0.40, 0.38, 0.36, 0.34), 2: (0.41, 0.39, 0.37, 0.35)}))
    with pytest.raises(ValueError, match=message):
        be.compare({"rebuild": table}, dict(zip(be.PAPER_ORDER, (0.5, 0.45, 0.4, 0.3))))


def test_command_line_writes_table_and_a_readable_figure(tmp_path, repo_root, capsys):
    src = tmp_path / "seeds.csv"
    _table({1: (0.40, 0.38, 0.36, 0.34), 2: (0.41, 0.40, 0.41, 0.39)}).to_csv(src, index=False)
    out, fig = tmp_path / "be.csv", tmp_path / "be.pdf"
    assert be.main([f"rebuild={src}", "--claims", str(repo_root / "paper" / "claims.yaml"), "--out", str(out),
                    "--figure", str(fig)]) == 0
    table = pd.read_csv(out)
    assert len(table) == 2 * len(be.ABLATIONS) and fig.is_file() and fig.with_suffix(".png").is_file()
    prov = json.loads((tmp_path / "be.csv.provenance.json").read_text())
    assert prov["inputs"][str(src)] == ledger.sha256_file(src) and prov["data_origin"] == "synthetic"
    drawn = be.draw(table)
    assert style.layout_problems(drawn, placed_width_pt=style.TEXT_WIDTH_PT) == []
    assert any("SYNTHETIC" in t["text"] for t in style.drawn_texts(drawn))


def test_command_line_refuses_bad_arguments_before_reading(tmp_path, capsys):
    for argv, message in ((["just-a-path.csv", "--out", "x.csv"], "is not NAME=PATH"),
                          ([f"paper={tmp_path}/a.csv", "--out", "x.csv"], "names the published values"),
                          ([f"a={tmp_path}/missing.csv", "--out", "x.csv"], "no file"),
                          ([f"a={tmp_path}/m.csv", f"a={tmp_path}/m.csv", "--out", "x.csv"], "table names repeat"),
                          ([f"a={tmp_path}/m.csv", "--out", "x.csv", "--figure", "f.png"], "name the PDF")):
        with pytest.raises(SystemExit) as err:
            be.main(argv)
        assert err.value.code == 2 and message in capsys.readouterr().err
