"""Gather: merge of stage ledgers, configured inputs, macros, claims report, banner."""

from __future__ import annotations

import csv
import io
import json
import re
from pathlib import Path

import pytest

from ventreserve import ledger
from ventreserve.paper import claims as claims_mod
from ventreserve.paper import gather, manuscript, tables

REPO = Path(__file__).resolve().parents[2]
CLAIMS = REPO / "paper" / "claims.yaml"


def write_stage(path: Path, stage: str, numbers, origin="real", inputs=()):
    recs = ledger.make_records(stage, f"{stage}_rule", numbers, inputs=list(inputs), params={"p": 1}, data_origin=origin)
    ledger.write_stage_numbers(path, recs)
    return path


@pytest.fixture()
def stage_files(tmp_path):
    mech = write_stage(tmp_path / "mechanism.json", "mechanism", [
        ("mechanism.shared.f043.t_b_peak_c", 40.016, "degC"), ("mechanism.shared.f030.t_b_peak_c", 39.5, "degC"),
        ("stress.t_amb_c", 40.0, "degC"), ("stress.battery_limit_c", 40.0, "degC"),
        ("stress.co2_limit_ppm", 1000.0, "ppm")])
    battery = write_stage(tmp_path / "battery.json", "battery", [
        ("p42a.c_j_per_k", 208.64, "J/K"), ("gotion.n_cells", 3, "1")], origin="synthetic")
    return [mech, battery]


def config_inputs():
    from ventreserve.config_io import load_config

    cfg = load_config(REPO / "config" / "config.yaml")
    claims = claims_mod.load_claims(CLAIMS)
    return {c.config: claims_mod.config_value(cfg, c.config) for c in claims.claims if c.config}


def test_gather_merges_reports_and_defines_every_macro(stage_files, tmp_path):
    manifest = tmp_path / "manifest.json"
    manifest.write_text(json.dumps({"dataset": "p42a", "data_origin": "synthetic", "files": []}))
    doc, tex, rows, md, csv_text = gather.gather(stage_files, CLAIMS, config_inputs(), REPO / "config" / "config.yaml",
                                                 [manifest])
    keys = [r["key"] for r in doc["records"]]
    assert keys == sorted(keys) and "p42a.c_j_per_k" in keys
    # configured input filled from config (stage did not write it); stage values win over config
    fresh = next(r for r in doc["records"] if r["key"] == "mechanism.fresh_fraction_compliant")
    assert fresh["stage"] == "config" and fresh["value"] == 0.43
    assert next(r for r in doc["records"] if r["key"] == "stress.t_amb_c")["stage"] == "mechanism"
    # one macro per ledger key, formatted as the paper prints it
    defined = dict(re.findall(r"\\newcommand\{\\(vr[A-Za-z]+)\}\{(.*)\}", tex))
    assert defined["vrMechanismSharedFZeroFourThreeTBPeakC"] == "40.02"
    assert defined["vrPFourTwoaCJPerK"] == "208.6" and defined["vrPFourTwoaCJPerKRounded"] == "209"
    assert defined["vrGotionNCellsCap"] == "Three"
    assert defined["vrNasaSamplesTotal"] == r"\vrNotRebuilt{672}"
    assert defined["vrTextFadeRateBasisCycles"] == "100"
    for key in keys:
        from ventreserve.paper.macros import macro_name
        assert macro_name(key) in defined, key
    # report: exact columns, counts, banner naming the synthetic dataset and stage
    reader = list(csv.DictReader(io.StringIO(csv_text)))
    assert list(reader[0]) == claims_mod.REPORT_COLUMNS
    loaded = claims_mod.load_claims(CLAIMS)
    assert len([r for r in reader if r["kind"] == "number"]) == len(loaded.claims)
    assert len([r for r in reader if r["kind"] == "statement"]) == len(loaded.statements) >= 15
    n = doc["claims_counts"]
    assert f"{n['yes']} rebuilt within tolerance, {n['no']} rebuilt outside tolerance, {n['not rebuilt']} not rebuilt" in md
    assert "SYNTHETIC DATA" in md.split("|")[0] and "p42a" in md.split("|")[0] and "battery" in md.split("|")[0]
    f030 = next(r for r in reader if r["key"] == "mechanism.shared.f030.t_b_peak_c")
    assert f030["within"] == "no" and "outside tolerance" in f030["note"]
    nasa = next(r for r in reader if r["key"] == "nasa.samples_total")
    assert nasa["within"] == "not rebuilt" and "stage 'nasa' has not written it" in nasa["note"]
    # the people's report writes a count without its unit "1" and a temperature with its unit; the CSV keeps both
    md_rows = {line.split(" | ")[0].strip("| `"): line.split(" | ")
               for line in md.splitlines() if line.startswith("| `")}
    assert md_rows["gotion.n_cells"][3] == "3" and md_rows["mechanism.shared.f030.t_b_peak_c"][3].endswith(" degC")
    assert next(r for r in reader if r["key"] == "gotion.n_cells")["unit"] == "1"


def test_a_key_written_by_two_stages_is_an_error(tmp_path):
    a = write_stage(tmp_path / "a.json", "a", [("x.y", 1.0, "W")])
    b = write_stage(tmp_path / "b.json", "b", [("x.y", 2.0, "W")])
    with pytest.raises(gather.GatherError, match="x.y.*a.json.*b.json"):
        gather.merge_stage_files([a, b])


def test_tables_are_filled_from_the_ledger_and_gate_results_follow_the_paper(tmp_path):
    published = {  # Table 4 of the paper
        "proposed": (39.73, 895, 0.82, 0.4835), "comfort_cbf_only": (40.17, 895, 0.82, 0.4542),
        "battery_cbf_only": (39.68, 895, 1.97, 0.4508), "no_cbf": (40.19, 895, 3.47, 0.3958),
        "low_fresh_floor": (39.59, 1219, 0.82, 0.4835), "no_departure_reserve": (40.65, 895, 0.82, 0.4835),
        "fixed_max_compressor": (39.27, 895, 0.82, 0.6042)}
    nums = [(f"control.{p}.{m}", v, u) for p, vals in published.items()
            for (m, u), v in zip(tables.ABLATION_METRICS, vals)]
    nums += [("control.cbf_battery_margin_c", 0.25, "degC")]
    ctrl = write_stage(tmp_path / "control.json", "control", nums, origin="model")
    mech = write_stage(tmp_path / "mechanism.json", "mechanism", [("stress.battery_limit_c", 40.0, "degC"),
                                                                 ("stress.co2_limit_ppm", 1000.0, "ppm")])
    doc, *_ = gather.gather([ctrl, mech], CLAIMS, config_inputs(), None)
    built = tables.build_tables(doc, claims_mod.load_claims(CLAIMS), comfort_gate_c=1.5)
    rows = {r["policy"]: r for r in csv.DictReader(io.StringIO(built["table4_ablation"][1]))}
    assert rows["proposed"]["gate_result"] == "All pass; min feasible energy."
    assert rows["comfort_cbf_only"]["gate_result"] == "Battery fails."
    assert rows["battery_cbf_only"]["gate_result"] == "Comfort fails."
    assert rows["no_cbf"]["gate_result"] == "Battery and comfort fail."
    assert rows["low_fresh_floor"]["gate_result"] == "Health fails."
    assert rows["no_departure_reserve"]["gate_result"] == "Battery fails."
    assert rows["fixed_max_compressor"]["gate_result"] == "Feasible; 25.0% more energy."
    assert rows["proposed"]["t_b_max_c"] == "39.73" and rows["proposed"]["drive_energy_kwh"] == "0.4835"
    # cells print through the numbers.tex macros, so a table marks deviations as the text does
    assert r"\textbf{\vrControlProposedTBMaxC{}}" in built["table4_ablation"][0]
    evidence_tex = built["table2_evidence"][0]
    assert r"\vrNasaSamplesTotal{}" in evidence_tex  # its macro prints \vrNotRebuilt{672}: no data stage here


def test_manuscript_assembly(tmp_path):
    figures = {"framework": {"file": "results/figures/framework.pdf", "stage": "paper", "label": "fig:framework"},
               "sota": {"file": "results/figures/sota.pdf", "stage": "control", "label": "fig:sota"}}
    table = tmp_path / "tables" / "table4_ablation.tex"
    table.parent.mkdir()
    table.write_text(r"\vrA & 1 \\")
    out_dir = tmp_path / "paper"
    template = (r"\input{numbers.tex} \vrFigure[width=0.5\linewidth]{framework} \vrFigure[width=1\linewidth]{sota}"
                r" \vrTable{table4_ablation} $\vrA$ \citep{a2020,b2021} \citet{a2020}")
    macros_tex = r"\newcommand{\vrA}{1.00}"
    text = manuscript.assemble(template, macros_tex, figures, {"framework": str(tmp_path / "figures/framework.pdf")},
                               {"table4_ablation": str(table)}, out_dir)
    assert r"\includegraphics[width=0.5\linewidth]{../figures/framework.pdf}" in text
    assert "Figure 'sota' not built: its stage 'control'" in text
    assert r"\input{../tables/table4_ablation.tex}" in text
    assert manuscript.cited_keys(text) == ["a2020", "b2021"]
    bib = manuscript.placeholder_bib(["a2020"])
    # the citation prints its key (the key is the entry's author), never "[placeholder]"
    assert "@misc{a2020," in bib and "author = {{a2020}}" in bib and "[placeholder]" not in bib
    with pytest.raises(manuscript.ManuscriptError, match="vrB"):
        manuscript.assemble(template + r" \vrB", macros_tex, figures, {}, {"table4_ablation": str(table)}, out_dir)
    with pytest.raises(manuscript.ManuscriptError, match="nmcfit"):
        manuscript.assemble(r"\vrFigure[w]{nmcfit}", macros_tex, figures, {}, {}, out_dir)


@pytest.mark.parametrize("unit, shown", [("degC", "40.18 degC"), ("%", "40.18 %"), ("1", "40.18"), ("", "40.18"),
                                         (None, "40.18"), ("label", "40.18"), ("version", "40.18")])
def test_with_unit_writes_every_unit_but_the_unit_one_and_kind_markers(unit, shown):
    assert ledger.with_unit("40.18", unit) == shown
