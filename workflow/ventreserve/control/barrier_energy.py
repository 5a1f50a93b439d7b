"""What Table 4's energy column says about which barrier binds (issue 10: who holds comfort).

A barrier that acts in the proposed run costs drive energy: without it the planner cools
less. Table 4 prints the drive energy of the proposed controller and of the three barrier
ablations, so each ablation's energy relative to the proposed one is what that barrier costs
in the paper's controller (e.g. battery-CBF-only 0.4508 against 0.4835 kWh: the comfort
barrier costs 6.8 %, it binds). This compares those shares with seed tables of the rebuild,
seed by seed (an ablation and the proposed run of the same controller seed), and counts the
seeds in which the paper's energy order holds (proposed > comfort-CBF-only >
battery-CBF-only > no CBF). It measures and compares; it chooses no value.

    python -m ventreserve.control.barrier_energy \\
        committed=results/control/ablation_seeds.csv \\
        "tied point=docs/control_studies/table4_at_tied_calibration.csv" \\
        --out docs/control_studies/barrier_energy.csv --figure docs/control_studies/barrier_energy.pdf

Each table needs the columns ``policy, seed, drive_energy_kwh, data_origin`` (the build's
``results/control/ablation_seeds.csv`` and every ``docs/control_studies`` table have them).
The paper's energies are read from ``paper/claims.yaml`` (keys
``control.<policy>.drive_energy_kwh``), not typed here.
"""

from __future__ import annotations

import argparse
import datetime
import sys
from pathlib import Path

import pandas as pd

from .. import ledger
from ..paper.claims import load_claims

ABLATIONS = ("comfort_cbf_only", "battery_cbf_only", "no_cbf")
PAPER_ORDER = ("proposed",) + ABLATIONS  # Table 4's drive energies fall in this order
COLUMNS = ("source", "policy", "energy_vs_proposed_pct", "energy_vs_proposed_pct_seed_min",
           "energy_vs_proposed_pct_seed_max", "n_seeds", "paper_order_n_seeds", "data_origin")


def paper_energies(claims_path) -> dict:
    """Table 4's drive energies [kWh] of the proposed run and the three barrier ablations."""
    published = {c.key: c.published for c in load_claims(claims_path).claims}
    missing = [p for p in PAPER_ORDER if f"control.{p}.drive_energy_kwh" not in published]
    if missing:
        raise ValueError(f"{claims_path}: no published drive energy for {missing}")
    return {p: float(published[f"control.{p}.drive_energy_kwh"]) for p in PAPER_ORDER}


def seed_energies(table: pd.DataFrame, name: str) -> pd.DataFrame:
    """Drive energy per controller seed (rows) and policy (columns) of one seed table."""
    need = {"policy", "seed", "drive_energy_kwh", "data_origin"}
    if need - set(table.columns):
        raise ValueError(f"{name}: lacks column(s) {sorted(need - set(table.columns))}")
    rows = table[table.policy.isin(PAPER_ORDER)]
    if rows.duplicated(["policy", "seed"]).any():
        raise ValueError(f"{name}: more than one row for a policy and seed (one budget per table)")
    wide = rows.pivot(index="seed", columns="policy", values="drive_energy_kwh")
    missing = [p for p in PAPER_ORDER if p not in wide.columns]
    if missing:
        raise ValueError(f"{name}: no runs of {missing}")
    if wide.isna().any().any():
        raise ValueError(f"{name}: seeds {sorted(wide.index[wide.isna().any(axis=1)])} lack a policy")
    return wide[list(PAPER_ORDER)]


def compare(tables: dict, paper: dict) -> pd.DataFrame:
    """One row per source (the paper, then each table) and barrier ablation: its drive energy
    relative to the proposed run's [%] (per seed: mean, min, max), and the seeds in which all
    four energies fall in the paper's order."""
    rows = []
    for p in ABLATIONS:
        rows.append({"source": "paper", "policy": p, "energy_vs_proposed_pct": 100 * (paper[p] / paper["proposed"] - 1),
                     "energy_vs_proposed_pct_seed_min": None, "energy_vs_proposed_pct_seed_max": None,
                     "n_seeds": None, "paper_order_n_seeds": None, "data_origin": "published"})
    for name, table in tables.items():
        wide = seed_energies(table, name)
        in_order = pd.Series(True, index=wide.index)
        for hi, lo in zip(PAPER_ORDER, PAPER_ORDER[1:]):
            in_order &= wide[hi] > wide[lo]
        origin = ledger.combine_origins(*table.data_origin.unique())
        for p in ABLATIONS:
            rel = 100 * (wide[p] / wide["proposed"] - 1)
            rows.append({"source": name, "policy": p, "energy_vs_proposed_pct": float(rel.mean()),
                         "energy_vs_proposed_pct_seed_min": float(rel.min()),
                         "energy_vs_proposed_pct_seed_max": float(rel.max()), "n_seeds": int(len(wide)),
                         "paper_order_n_seeds": int(in_order.sum()), "data_origin": origin})
    return pd.DataFrame(rows, columns=list(COLUMNS))


def draw(result: pd.DataFrame):
    """Energy of each barrier ablation relative to the proposed run: the paper's value and each
    source's seed mean with its min-max over seeds."""
    from ..paper import style

    style.apply()
    fig, ax = style.figure(2.4)
    sources = list(dict.fromkeys(result.source))
    colours = [style.BATTERY_BLUE, style.AMBER, style.HEALTH_GREEN, style.NEUTRAL_GREY]
    width = 0.7 / max(1, len(sources))
    for i, src in enumerate(sources):
        g = result[result.source == src].set_index("policy").loc[list(ABLATIONS)]
        x = [j - 0.35 + width * (i + 0.5) for j in range(len(ABLATIONS))]
        if src == "paper":
            ax.plot(x, g.energy_vs_proposed_pct, "D", color="black", ms=5, label="paper (Table 4)")
            continue
        lo = g.energy_vs_proposed_pct - g.energy_vs_proposed_pct_seed_min
        hi = g.energy_vs_proposed_pct_seed_max - g.energy_vs_proposed_pct
        n, k = int(g.n_seeds.iloc[0]), int(g.paper_order_n_seeds.iloc[0])
        ax.errorbar(x, g.energy_vs_proposed_pct, yerr=[lo, hi], fmt="o", ms=4, capsize=2,
                    color=colours[(i - 1) % len(colours)], label=f"{src} (paper's order in {k}/{n} seeds)")
    ax.axhline(0.0, color=style.NEUTRAL_GREY, lw=0.8)
    ax.set_xticks(range(len(ABLATIONS)), [p.replace("_", " ").replace("cbf", "CBF") for p in ABLATIONS])
    ax.set_ylabel(style.label("drive energy vs proposed", "%"))
    ax.legend(fontsize=7, loc="lower left", framealpha=0.9)
    origins = set(result.data_origin)
    style.mark_synthetic(fig, "synthetic" if "synthetic" in origins else "real")
    return fig


def _named_table(text: str) -> tuple[str, Path]:
    name, sep, path = text.partition("=")
    if not sep or not name or not path:
        raise argparse.ArgumentTypeError(f"{text!r} is not NAME=PATH "
                                         "(e.g. committed=results/control/ablation_seeds.csv)")
    if name == "paper":
        raise argparse.ArgumentTypeError("'paper' names the published values; call the table something else")
    return name, Path(path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("tables", type=_named_table, nargs="+", help="NAME=PATH of a seed table")
    ap.add_argument("--claims", default="paper/claims.yaml")
    ap.add_argument("--out", required=True, help="comparison table (CSV)")
    ap.add_argument("--figure", help="figure PDF (the PNG is written next to it)")
    a = ap.parse_args(argv)
    names = [n for n, _ in a.tables]
    if len(set(names)) != len(names):
        ap.error(f"table names repeat: {names}")
    if a.figure and not a.figure.endswith(".pdf"):
        ap.error(f"--figure {a.figure}: name the PDF (the PNG goes next to it)")
    tables = {}
    for name, path in a.tables:
        if not path.is_file():
            ap.error(f"{name}: no file {path}")
        tables[name] = pd.read_csv(path)
    try:
        result = compare(tables, paper_energies(a.claims))
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    version = ledger.code_version()  # before the write: a table tracked in git would mark the tree dirty
    ledger.write_table_csv(a.out, result)
    ledger.write_json(Path(a.out).with_name(Path(a.out).name + ".provenance.json"), {
        "table": str(a.out), "command": ["python", "-m", "ventreserve.control.barrier_energy",
                                         *(sys.argv[1:] if argv is None else argv)],
        "inputs": ledger.hash_inputs([str(path) for _, path in a.tables] + [a.claims]),
        "code_version": version, "data_origin": ledger.combine_origins(*result.data_origin),
        "written_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")})
    print(result.round(2).to_string(index=False))
    if a.figure:
        from ..paper import style

        style.save(draw(result), a.figure)
    return 0


if __name__ == "__main__":
    sys.exit(main())
