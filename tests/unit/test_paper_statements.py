"""Executable prose claims: the predicate language, their evaluation over a ledger, and
their traceability to the paper (every statement quotes a sentence of the source and is
placed in the manuscript template)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from ventreserve.paper import claims as claims_mod
from ventreserve.paper import statements as st

REPO = Path(__file__).resolve().parents[2]
SPEC = REPO.parent / "shared" / "spec" / "paper.tex"


def test_dotted_keys_and_chained_comparison():
    values = {"mechanism.crossing_fresh_fraction": 0.39, "mechanism.fresh_fraction_low": 0.30}
    truth, detail = st.evaluate("mechanism.fresh_fraction_low < mechanism.crossing_fresh_fraction <= 0.43", values)
    assert truth is True and "mechanism.crossing_fresh_fraction = 0.39" in detail
    assert st.evaluate("0.30 < mechanism.crossing_fresh_fraction <= 0.35", values)[0] is False


def test_boolean_logic_functions_and_backtick_keys():
    values = {"a.x": 1, "a.y": 0, "m.band.k.p2_5": 2.0, "b.1st": 3}
    assert st.evaluate("implies(a.y == 1, a.x == 0) and not a.y", values)[0] is True
    assert st.evaluate("implies(a.x == 1, a.y == 1)", values)[0] is False
    assert st.evaluate("max([a.x, a.y]) == 1 and abs(-2) == 2 and all([a.x, 1])", values)[0] is True
    assert st.evaluate("`b.1st` - m.band.k.p2_5 == 1", values)[0] is True


def test_missing_key_is_not_evaluable_and_names_it():
    truth, detail = st.evaluate("a.x > 0 or a.gone > 1", {"a.x": 1})
    assert truth == st.NOT_EVALUABLE and "a.gone" in detail


def test_text_value_and_division_by_zero_are_not_evaluable():
    assert st.evaluate("a.v > 1", {"a.v": "6.2.0"})[0] == st.NOT_EVALUABLE
    assert st.evaluate("a.x / a.y > 1", {"a.x": 1, "a.y": 0})[0] == st.NOT_EVALUABLE


@pytest.mark.parametrize("bad", [
    "__import__('os').system('true')", "a.x.__class__", "open('f')", "a.x if a.y else 1", "[x for x in a]",
    "lambda: 1", "a.x ** 2", "'text' == a.x", "a[0]", "max(a.x, key=abs)", "",
])
def test_anything_outside_the_language_is_rejected(bad):
    with pytest.raises(st.StatementError):
        st.parse(bad)


def _statement_rows(tmp_path, records):
    doc = """
tolerances:
  t: {abs: 1, reason: test}
claims:
  - {key: a.x, quantity: q, locations: [here], unit: "1", published: 1, tolerance: t}
statements:
  - key: statement.a_ok
    section: "S1"
    quote: "a holds"
    predicate: a.x >= 1
  - key: statement.b_missing
    section: "S2"
    quote: "b holds"
    predicate: b.gone == 1
  - key: statement.a_false
    section: "S3"
    quote: "a is large"
    predicate: a.x > 10
"""
    path = tmp_path / "claims.yaml"
    path.write_text(doc)
    claims = claims_mod.load_claims(path)
    recs = {k: {"value": v, "data_origin": "synthetic" if k == "a.x" else "model"} for k, v in records.items()}
    return claims, claims_mod.compare_statements(claims, recs)


def test_statement_rows_carry_truth_trace_and_origin(tmp_path):
    claims, rows = _statement_rows(tmp_path, {"a.x": 2})
    by = {r["key"]: r for r in rows}
    assert {r["kind"] for r in rows} == {"statement"}
    assert by["statement.a_ok"]["within"] == "yes" and by["statement.a_ok"]["rebuilt"] == "true"
    assert by["statement.a_false"]["within"] == "no" and by["statement.a_false"]["rebuilt"] == "false"
    assert by["statement.b_missing"]["within"] == st.NOT_EVALUABLE and "b.gone" in by["statement.b_missing"]["note"]
    assert by["statement.a_ok"]["quantity"] == "a holds" and by["statement.a_ok"]["location"] == "S1"
    assert "synthetic" in by["statement.a_ok"]["data_origin"]
    assert claims_mod.statement_counts(rows) == {"yes": 1, "no": 1, st.NOT_EVALUABLE: 1}


def test_malformed_statement_is_a_claims_error_naming_it(tmp_path):
    path = tmp_path / "claims.yaml"
    path.write_text("tolerances: {}\nclaims: []\nstatements:\n  - {key: statement.z, section: s, quote: q, "
                    "predicate: 'exec(1)'}\n")
    with pytest.raises(claims_mod.ClaimsError, match="statement.z"):
        claims_mod.load_claims(path)


@pytest.fixture(scope="module")
def claims():
    return claims_mod.load_claims(REPO / "paper" / "claims.yaml")


def test_at_least_fifteen_statements(claims):
    assert len(claims.statements) >= 15


def _words(tex: str) -> str:
    tex = re.sub(r"\\[A-Za-z@]+|CO2", " ", tex)  # commands (\\COtwo, \\degC) and their plain spelling
    return " ".join(w.lower() for w in re.findall(r"[A-Za-z][A-Za-z-]+", tex))


def test_every_statement_quotes_a_sentence_of_the_paper(claims):
    if not SPEC.exists():
        pytest.skip(f"the source paper {SPEC} is not present")
    paper = _words(SPEC.read_text())
    for s in claims.statements:
        for fragment in re.split(r"\.\.\.|\[[^\]]*\]", s.quote):
            words = _words(fragment)
            if len(words.split()) >= 2:
                assert words in paper, f"{s.key}: {fragment!r} is not in the paper"


def test_every_statement_is_placed_in_the_template_and_only_those(claims):
    template = (REPO / "paper" / "paper.tex").read_text()
    used = set(re.findall(r"\\vrStatement\{([^}]+)\}", template))
    keys = {s.key for s in claims.statements}
    assert used == keys, f"not placed: {sorted(keys - used)}; unknown: {sorted(used - keys)}"


def test_every_predicate_reads_only_keys_a_stage_or_the_config_writes(claims):
    prefixes = set(claims.stage_of_prefix) | {k.split(".")[0] for k in claims.statement_inputs}
    for s in claims.statements:
        for key in s.keys:
            assert key.split(".")[0] in prefixes, f"{s.key}: {key} has no producing stage"


def _marked_numbers_tex(tmp_path):
    from ventreserve.paper import gather

    claims, srows = _statement_rows(tmp_path, {"a.x": 2})
    records = {"a.x": {"value": 2, "unit": "1", "data_origin": "model", "stage": "a"}}
    rows = claims_mod.compare(claims, records, {"a"}) + srows
    rows[0]["within"] = "no"  # a.x outside its tolerance (published 1, rebuilt 2, abs 1 -> force a deviation)
    return gather.numbers_tex(records, claims, "", claims_mod.counts(rows), rows)


def test_deviation_and_false_statement_are_marked_with_their_keys(tmp_path):
    tex = _marked_numbers_tex(tmp_path)
    assert r"\newcommand{\vrAX}{\vrDeviation{2}{1}{claims-report key \texttt{a.x}" in tex
    assert r"\csname vrS@statement.a_false\endcsname#1{\vrStatementFalse{#1}{" in tex
    assert r"\csname vrS@statement.a_ok\endcsname#1{#1}" in tex
    assert r"\item[D1] claims-report key \texttt{a.x}" in tex


@pytest.mark.skipif(__import__("shutil").which("pdflatex") is None, reason="TeX is not installed")
def test_marks_compile_and_print_the_key_in_a_footnote(tmp_path):
    import subprocess

    (tmp_path / "numbers.tex").write_text(_marked_numbers_tex(tmp_path))
    (tmp_path / "doc.tex").write_text(
        "\\documentclass{article}\\usepackage{xcolor}\\usepackage[hyperfootnotes=false]{hyperref}"
        "\\input{numbers.tex}\\begin{document}\\vrBodytrue Value $\\vrAX$ and text \\vrAX. "
        "\\vrStatement{statement.a_false}{A is large.} \\vrStatement{statement.a_ok}{A holds.}"
        "\\vrRebuildNotes\\end{document}\n")
    proc = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "doc.tex"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout[-2000:]
    from pypdf import PdfReader

    text = "\n".join(page.extract_text() for page in PdfReader(tmp_path / "doc.pdf").pages)
    assert "D1" in text and "S1" in text and "claims-report key" in text and "Rebuild notes" in text


def test_discussion_statements_turn_false_when_a_mild_hour_loses_reserve(claims):
    by_key = {s.key: s for s in claims.statements}
    mild = by_key["statement.discussion.mild_conditions_hide_the_coupling"].predicate
    hot = by_key["statement.discussion.hot_conditions_let_the_floor_decide"].predicate
    values = {"atlas.mild.hours": 110133, "atlas.mild.reserve_lost_k_max": 0.0, "atlas.mild.battery_short_w_max": 0.0,
              "atlas.hours_reserve_lost_without_rationing": 0, "atlas.onset.rationing_t_amb_min_c": 28.3,
              "atlas.mild.t_amb_max_c": 24.5, "atlas.hours_erosion_decides_total": 59,
              "atlas.erosion_decides.t_amb_min_c": 39.4}
    assert st.evaluate(mild, values)[0] is True and st.evaluate(hot, values)[0] is True
    for key, bad in (("atlas.mild.reserve_lost_k_max", 1e-6), ("atlas.mild.battery_short_w_max", 3.0),
                     ("atlas.hours_reserve_lost_without_rationing", 1), ("atlas.onset.rationing_t_amb_min_c", 22.0)):
        assert st.evaluate(mild, {**values, key: bad})[0] is False, key
    assert st.evaluate(hot, {**values, "atlas.hours_erosion_decides_total": 0})[0] is False
    # No rationed hour at all: the coupling never appears, so it is not "hidden" either.
    gone = {k: v for k, v in values.items() if k != "atlas.onset.rationing_t_amb_min_c"}
    assert st.evaluate(mild, gone)[0] == st.NOT_EVALUABLE


def test_variants_statement_needs_the_chain_everywhere_and_a_boundary_that_moves(claims):
    predicate = {s.key: s for s in claims.statements}["statement.discussion.variants_shift_boundary_not_chain"].predicate
    values = {"variants.n": 13, "variants.n_chain_holds": 13, "variants.n_over_limit_at_compliance": 6}
    assert st.evaluate(predicate, values)[0] is True
    assert st.evaluate(predicate, {**values, "variants.n_chain_holds": 12})[0] is False  # one variant breaks it
    assert st.evaluate(predicate, {**values, "variants.n_over_limit_at_compliance": 13})[0] is False  # no shift
    assert st.evaluate(predicate, {**values, "variants.n_over_limit_at_compliance": 0})[0] is False
