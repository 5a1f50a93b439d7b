"""Gather step (docs/workflow.md "Numbers ledger"): merge every stage ledger into
``results/numbers/ledger.json``, write ``results/paper/numbers.tex`` (one macro per key)
and compare with ``paper/claims.yaml`` (``results/paper/claims_report.{md,csv}``)."""

from __future__ import annotations

import csv
import datetime as _dt
import io
import json
from dataclasses import asdict
from pathlib import Path

from .. import ledger
from ..logs import stage_logger
from . import claims as claims_mod
from . import macros

CONFIG_STAGE = "config"
# Claims whose key starts with this are conventions of the prose (a unit basis, a label).
TEXT_PREFIX = "text."


class GatherError(ValueError):
    """Stage ledgers cannot be merged (duplicate key, malformed file); names the files."""


def merge_stage_files(paths) -> tuple[dict, list]:
    """``({key: record}, [stage file summaries])``; a key written by two stages is an error."""
    records, stages, owner = {}, [], {}
    for path in sorted(str(p) for p in paths):
        try:
            doc = json.loads(Path(path).read_text())
            recs = ledger.expand_records(doc, path)  # full records (stage files keep provenance once per run)
        except (OSError, ValueError, KeyError) as exc:
            raise GatherError(f"stage ledger {path} cannot be read: {exc}") from exc
        for r in recs:
            for f in ("key", "value", "unit", "stage", "rule", "data_origin"):
                if f not in r:
                    raise GatherError(f"stage ledger {path}: record {r.get('key', '?')!r} lacks {f!r}")
            if r["key"] in owner:
                raise GatherError(f"ledger key {r['key']!r} is written by both {owner[r['key']]} and {path}")
            owner[r["key"]] = path
            records[r["key"]] = dict(r, source_file=path)
        stages.append({"file": path, "sha256": ledger.sha256_file(path), "written_utc": doc.get("written_utc"),
                       "stages": sorted({r["stage"] for r in recs}), "n_records": len(recs)})
    return records, stages


def config_records(claims, records: dict, config_inputs: dict, config_file) -> dict:
    """Records for configured inputs the paper prints (claims with ``config:``) that no
    stage writes: the value comes from config, marked ``stage: config`` and ``published``
    origin (the config copies them from the paper's Table 3 and text)."""
    out = {}
    hashes = ledger.hash_inputs([config_file]) if config_file else {}
    version = ledger.code_version()
    for c in claims.claims:
        if not c.config or c.key in records or c.key in out:
            continue
        if c.config not in config_inputs:
            raise GatherError(f"claim {c.key}: config path {c.config!r} not passed to the gather rule")
        value = config_inputs[c.config]
        rec = ledger.NumberRecord(key=c.key, value=value, unit=c.unit if c.scale == 1.0 else _unscaled_unit(c),
                                  stage=CONFIG_STAGE, rule="paper_gather", inputs=hashes,
                                  params={"config_path": c.config}, code_version=version, data_origin="published",
                                  note=f"configured input taken from config {c.config}")
        out[c.key] = dict(asdict(rec), source_file=str(config_file))
    for key, path in claims.statement_inputs.items():
        if key in records or key in out:
            continue
        if path not in config_inputs:
            continue  # the statements reading it are reported "not evaluable" (missing key)
        rec = ledger.NumberRecord(key=key, value=config_inputs[path], unit="", stage=CONFIG_STAGE, rule="paper_gather",
                                  inputs=hashes, params={"config_path": path}, code_version=version,
                                  data_origin="published", note=f"configured value a statement reads (config {path})")
        out[key] = dict(asdict(rec), source_file=str(config_file))
    return out


def _unscaled_unit(c) -> str:
    return f"{c.unit} / {c.scale:g}"


def synthetic_sources(records: dict, manifests) -> dict:
    """``{"datasets": [...], "stages": [...]}`` that came from embedded synthetic samples."""
    datasets = []
    for m in manifests:
        try:
            doc = json.loads(Path(m).read_text())
        except (OSError, ValueError):
            continue
        if doc.get("data_origin") == "synthetic" or any(f.get("origin") == "synthetic" for f in doc.get("files", [])):
            datasets.append(doc.get("dataset", Path(m).parent.name))
    stages = sorted({r["stage"] for r in records.values() if r.get("data_origin") == "synthetic"})
    return {"datasets": sorted(set(datasets)), "stages": stages}


def banner_text(synth: dict) -> str:
    if not synth["datasets"] and not synth["stages"]:
        return ""
    parts = []
    if synth["datasets"]:
        parts.append("datasets from embedded synthetic samples: " + ", ".join(synth["datasets"]))
    if synth["stages"]:
        parts.append("stages with synthetic-derived numbers: " + ", ".join(synth["stages"]))
    return "SYNTHETIC DATA -- " + "; ".join(parts) + ". These numbers are not the paper's data."


# Colours and marks of the rebuilt manuscript (defined in numbers.tex, used by the template).
TEX_PREAMBLE = r"""
\definecolor{vrdev}{RGB}{204,0,122}
\definecolor{vrrebuild}{RGB}{0,102,153}
\definecolor{vrgrey}{RGB}{110,110,110}
\makeatletter
% \vrBodytrue (set by the template at the first section): marks in running text get a real
% footnote; in the frontmatter, floats (tables, captions) and math they get the mark only,
% and every note is listed again under "Rebuild notes" at the end.
\newif\ifvrBody \vrBodyfalse
\newcommand{\vrSup}[2]{\ensuremath{^{\textcolor{#1}{\mathrm{#2}}}}}
\newcommand{\vrFootnote}[3]{\begingroup\renewcommand{\thefootnote}{\textcolor{#1}{#2}}\footnote{#3}%
  \addtocounter{footnote}{-1}\endgroup}
\DeclareRobustCommand{\vrMark}[3]{\ifvrBody\ifmmode\vrSup{#1}{#2}\else\ifx\@captype\@undefined
  \vrFootnote{#1}{#2}{#3}\else\vrSup{#1}{#2}\fi\fi\else\vrSup{#1}{#2}\fi}
\makeatother
% a number outside its tolerance: coloured, mark D<n>, footnote naming its claims-report key
\DeclareRobustCommand{\vrDeviation}[3]{\textcolor{vrdev}{#1}\vrMark{vrdev}{D#2}{#3}}
% a published number not rebuilt here (red, dagger)
\DeclareRobustCommand{\vrNotRebuilt}[1]{\textcolor{red}{#1}\ensuremath{^{\textcolor{red}{\dag}}}}
% a sentence of the source rewritten to say what the rebuild did
\DeclareRobustCommand{\vrRebuildText}[1]{\textcolor{vrrebuild}{\textsf{[rebuild]}~#1}}
% a prose statement decided by a predicate (paper/claims.yaml statements:)
\DeclareRobustCommand{\vrStatement}[2]{\ifcsname vrS@#1\endcsname\csname vrS@#1\endcsname{#2}%
  \else\textcolor{red}{#2 [statement #1 is not in claims.yaml]}\fi}
\DeclareRobustCommand{\vrStatementFalse}[3]{\textcolor{vrdev}{#1}\vrMark{vrdev}{S#2}{#3}}
\DeclareRobustCommand{\vrStatementOpen}[3]{\textcolor{vrgrey}{#1}\vrMark{vrgrey}{S#2}{#3}}
\providecommand{\vrSyntheticMark}{}
"""


def deviation_notes(rows) -> dict:
    """``{key: n}`` for numeric rows outside tolerance and ``{key: n}`` for statements not true,
    numbered in claims.yaml order (D<n> / S<n> marks in the manuscript)."""
    dev = [r for r in rows if r.get("kind") == claims_mod.KIND_NUMBER and r["within"] == claims_mod.WITHIN_NO]
    st = [r for r in rows if r.get("kind") == claims_mod.KIND_STATEMENT and r["within"] != claims_mod.WITHIN_YES]
    return {r["key"]: i + 1 for i, r in enumerate(dev)}, {r["key"]: i + 1 for i, r in enumerate(st)}


def _notes_tex(rows, dev: dict, st: dict) -> str:
    """The list of D<n> / S<n> notes printed at the end of the manuscript (``\\vrRebuildNotes``)."""
    esc = macros.latex_escape
    items = []
    for r in rows:
        if r.get("kind") == claims_mod.KIND_NUMBER and r["key"] in dev:
            items.append(rf"\item[D{dev[r['key']]}] claims-report key \texttt{{{esc(r['key'])}}} ({esc(r['location'])}): "
                         rf"published {esc(ledger.with_unit(str(r['published']), r['unit']))}, "
                         rf"rebuilt {esc(str(r['rebuilt']))}, "
                         rf"tolerance {esc(r['tolerance'])}.")
    for r in rows:
        if r.get("kind") == claims_mod.KIND_STATEMENT and r["key"] in st:
            verdict = "FALSE" if r["within"] == claims_mod.WITHIN_NO else "not evaluable"
            items.append(rf"\item[S{st[r['key']]}] statement \texttt{{{esc(r['key'])}}} ({esc(r['location'])}) is "
                         rf"{verdict}: \texttt{{{esc(r['tolerance'])}}}; {esc(r['note'])}.")
    if not items:
        return r"\section*{Rebuild notes}No printed number is outside its tolerance and every checked statement holds."
    return ("\\section*{Rebuild notes}\n\\begingroup\\footnotesize\\raggedright\n"
            r"Each mark D\textit{n} (a number outside its tolerance) and S\textit{n} (a statement whose predicate "
            r"is false or cannot be evaluated) refers to a row of results/paper/claims\_report.csv." "\n"
            "\\begin{description}\n" + "\n".join(items) + "\n\\end{description}\n\\endgroup")


def numbers_tex(records: dict, claims, banner: str, counts: dict | None = None, rows=None) -> str:
    """One ``\\newcommand`` per ledger key (and per claimed variant); claimed keys without
    a record print the published value through ``\\vrNotRebuilt`` (red, dagger), claimed
    keys outside tolerance through ``\\vrDeviation`` (coloured, note D<n>); one
    ``vrS@<key>`` per statement (false or not evaluable: coloured, note S<n>)."""
    rows = rows or []
    dev, st = deviation_notes(rows)
    claimed = {(c.key, c.variant): c for c in claims.claims}
    macros.check_unique(set(records) | {c.key for c in claims.claims})
    lines = [
        "% Generated by the ventreserve paper_gather rule from results/numbers/ledger.json. Do not edit.",
        "% Macro names: 'vr' + key parts (split at . and _) capitalised, digits spelled as words;",
        "% a claim printing a key in a second format adds its variant (see ventreserve/paper/macros.py).",
        TEX_PREAMBLE.strip(),
    ]
    names = sorted({(k, "") for k in records} | set(claimed))
    by_row = {r["key"]: r for r in rows if r.get("kind") == claims_mod.KIND_NUMBER}
    for key, variant in names:
        c = claimed.get((key, variant))
        rec = records.get(key)
        name = macros.macro_name(key, variant)
        if rec is None and key.startswith(TEXT_PREFIX):
            text = macros.format_value(c.published, c.fmt)
            lines.append(f"% {key}: a convention of the prose, printed as published")
        elif rec is None:
            text = r"\vrNotRebuilt{" + macros.format_value(c.published, c.fmt) + "}"
            lines.append(f"% {key}: not rebuilt (published {ledger.with_unit(str(c.published), c.unit)})")
        else:
            fmt = c.fmt if c else macros.default_fmt(rec["value"], rec["unit"])
            scale, offset = (c.scale, c.offset) if c else (1.0, 0.0)
            text = macros.format_value(rec["value"], fmt, scale, offset)
            if c and key in dev:
                esc = macros.latex_escape
                note = (rf"claims-report key \texttt{{{esc(key)}}}: published {esc(str(c.published))}, rebuilt "
                        rf"{esc(str(by_row[key]['rebuilt']))} (tolerance {esc(c.tolerance.describe())})")
                text = r"\vrDeviation{" + text + "}{" + str(dev[key]) + "}{" + note + "}"
            shown = "" if (scale, offset) == (1.0, 0.0) else f" (printed x{scale:g} {offset:+g})"
            lines.append(f"% {key} = {ledger.with_unit(repr(rec['value']), rec['unit'])}{shown}; {rec['data_origin']}; "
                         f"{rec['stage']}")
        lines.append(f"\\newcommand{{\\{name}}}{{{text}}}")
    by_key = {r["key"]: r for r in rows if r.get("kind") == claims_mod.KIND_STATEMENT}
    for s in claims.statements:
        r = by_key.get(s.key)
        within = r["within"] if r else claims_mod.NOT_EVALUABLE
        note = rf"statement \texttt{{{macros.latex_escape(s.key)}}} of the claims report is "
        if within == claims_mod.WITHIN_YES:
            body = "#1"
        elif within == claims_mod.WITHIN_NO:
            body = r"\vrStatementFalse{#1}{" + str(st[s.key]) + "}{" + note + "false (see Rebuild notes)}"
        else:
            body = r"\vrStatementOpen{#1}{" + str(st.get(s.key, 0)) + "}{" + note + "not evaluable (see Rebuild notes)}"
        lines.append(f"% {s.key}: {within} ({s.predicate})")
        lines.append(f"\\expandafter\\def\\csname vrS@{s.key}\\endcsname#1{{{body}}}")
    lines.append(r"\newcommand{\vrDataBanner}{" + macros.latex_escape(banner) + "}")
    lines.append(r"\newcommand{\vrRebuildNotes}{" + _notes_tex(rows, dev, st) + "}")
    if counts is not None:
        sc = claims_mod.statement_counts(rows)
        summary = (f"{sum(counts.values())} printed numbers: {counts['yes']} rebuilt within tolerance, "
                   f"{counts['no']} rebuilt outside tolerance, {counts['not rebuilt']} not rebuilt; "
                   f"{sum(sc.values())} checked statements: {sc['yes']} true, {sc['no']} false, "
                   f"{sc[claims_mod.NOT_EVALUABLE]} not evaluable")
        lines.append(r"\newcommand{\vrClaimsSummary}{" + summary + "}")
        notice = (r"\noindent\fbox{\parbox{0.97\linewidth}{\footnotesize\textbf{Rebuilt by ventreserve.} "
                  r"Every number is a macro from the numbers ledger (\vrClaimsSummary; see claims\_report.csv). "
                  r"\textcolor{vrdev}{A coloured number marked D\textit{n}} is outside its tolerance; "
                  r"\textcolor{vrdev}{a coloured sentence marked S\textit{n}} is a statement the rebuilt numbers "
                  r"contradict (grey: not evaluable); the notes at the end name each claims-report key. "
                  r"A red number with \textsuperscript{\dag} is the published value, not rebuilt here. "
                  r"\textcolor{vrrebuild}{\textsf{[rebuild]} text} says what the rebuild did where it differs "
                  r"from the source. Citations print their keys (the source's bibliography is not provided)."
                  + (r" \textcolor{red}{\textbf{\vrDataBanner}}" if banner else "") + "}}\\par\\medskip")
        lines.append(r"\newcommand{\vrRebuildNotice}{" + notice + "}")
    return "\n".join(lines) + "\n"


def report_csv(rows) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=claims_mod.REPORT_COLUMNS, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow(r)
    return buf.getvalue()


def report_md(rows, claims, synth: dict, stages: list) -> str:
    n = claims_mod.counts(rows)
    sc = claims_mod.statement_counts(rows)
    nums = [r for r in rows if r.get("kind") == claims_mod.KIND_NUMBER]
    stmts = [r for r in rows if r.get("kind") == claims_mod.KIND_STATEMENT]
    out = ["# Claims report: paper numbers and statements vs. rebuilt ledger", ""]
    banner = banner_text(synth)
    if banner:
        out += [f"> **{banner}**", ""]
    else:
        out += ["> No number in the ledger comes from an embedded synthetic sample.", ""]
    out += [f"**{len(nums)} printed numbers: {n['yes']} rebuilt within tolerance, {n['no']} rebuilt outside "
            f"tolerance, {n['not rebuilt']} not rebuilt.**", "",
            f"**{len(stmts)} prose statements: {sc['yes']} true, {sc['no']} false, "
            f"{sc[claims_mod.NOT_EVALUABLE]} not evaluable** (each is a predicate over ledger values, "
            "paper/claims.yaml `statements:`).", "",
            "Stage ledgers gathered: " + (", ".join(f"`{s['file']}` ({s['n_records']} records)" for s in stages)
                                          or "none"), "",
            "## Statements", "",
            "| key | section | sentence of the paper | predicate | truth | origin | values read / note |",
            "|---|---|---|---|---|---|---|"]
    s_order = {claims_mod.WITHIN_NO: 0, claims_mod.NOT_EVALUABLE: 1, claims_mod.WITHIN_YES: 2}
    for r in sorted(stmts, key=lambda r: s_order[r["within"]]):
        truth = {"yes": "true", "no": "**FALSE**"}.get(r["within"], r["within"])
        cells = [f"`{r['key']}`", r["location"], f"\"{r['quantity']}\"", f"`{r['tolerance']}`", truth,
                 r["data_origin"], r["note"]]
        out.append("| " + " | ".join(str(c).replace("|", "/") for c in cells) + " |")
    out += ["", "## Numbers", "",
            "| key | location | quantity | published | rebuilt | delta | band_95 | tolerance | within | origin | note |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    order = {claims_mod.WITHIN_NO: 0, claims_mod.NOT_REBUILT: 1, claims_mod.WITHIN_YES: 2}
    for r in sorted(nums, key=lambda r: order[r["within"]]):
        cells = [f"`{r['key']}`", r["location"], r["quantity"], ledger.with_unit(str(r["published"]), r["unit"]),
                 str(r["rebuilt"]), str(r["delta"]), r.get("band_95", ""), r["tolerance"], r["within"],
                 r["data_origin"], r["note"]]
        out.append("| " + " | ".join(str(c).replace("|", "/") for c in cells) + " |")
    out += ["", "## Tolerances", "", "| name | rule | reason |", "|---|---|---|"]
    for t in sorted({c.tolerance for c in claims.claims}, key=lambda t: t.name):
        out.append(f"| {t.name} | {t.describe()} | {t.reason} |")
    return "\n".join(out) + "\n"


def report_front_rst(doc: dict, rows) -> str:
    """The Snakemake report's front page (``report:`` in workflow/rules/paper.smk): the
    synthetic-data banner first, then the claims score, the statements the rebuilt numbers
    contradict, and where the claims report, figures, tables and PDF are."""
    n, sc = doc["claims_counts"], doc["statement_counts"]
    banner = banner_text(doc["synthetic"])
    out = ["ventreserve: the paper rebuilt", "=" * 30, ""]
    if banner:
        out += [".. warning::", "", "   " + banner, ""]
    else:
        out += [".. note::", "", "   No number comes from an embedded synthetic sample.", ""]
    out += ["This report is the front page of the rebuild of *Battery thermal-safety reserve erosion by "
            "mandatory cabin ventilation in shared-cooling electric vehicles*. Every number of the manuscript "
            "is a record of the numbers ledger (``results/numbers/ledger.json``); every qualitative statement "
            "a number can decide is a predicate over those records (``paper/claims.yaml``).", "",
            "Claims score", "-" * 12, "",
            f"- **Printed numbers:** {sum(n.values())}: {n['yes']} within tolerance, {n['no']} outside, "
            f"{n['not rebuilt']} not rebuilt.",
            f"- **Statements:** {sum(sc.values())}: {sc['yes']} true, {sc['no']} false, "
            f"{sc[claims_mod.NOT_EVALUABLE]} not evaluable.", ""]
    bad = [r for r in rows if r.get("kind") == claims_mod.KIND_STATEMENT and r["within"] != claims_mod.WITHIN_YES]
    if bad:
        out += ["Statements of the paper the rebuilt numbers do not support:", ""]
        for r in bad:
            verdict = "false" if r["within"] == claims_mod.WITHIN_NO else "not evaluable"
            out.append(f"- ``{r['key']}`` ({verdict}; {r['location']}): \"{r['quantity']}\"")
        out.append("")
    out += ["Where things are", "-" * 16, "",
            "- **Claims** (category *Paper / Claims*): ``results/paper/claims_report.csv`` (numbers and statements; "
            "``results/paper/claims_report.md`` is the same, readable).",
            "- **Figures** and **tables** (categories *Paper / Figures*, *Paper / Tables* and the stages' own).",
            "- **Manuscript** (category *Paper / Manuscript*): ``results/paper/paper.pdf``; coloured marks D\\ *n* "
            "(number outside tolerance) and S\\ *n* (statement contradicted) are explained at its end.", ""]
    return "\n".join(out) + "\n"


def gather(ledger_files, claims_path, config_inputs: dict, config_file=None, manifests=()):
    """Everything the gather writes, in memory: ``(ledger_doc, numbers_tex, rows, md, csv)``."""
    claims = claims_mod.load_claims(claims_path)
    records, stages = merge_stage_files(ledger_files)
    records.update(config_records(claims, records, config_inputs, config_file))
    synth = synthetic_sources(records, manifests)
    # a stage is known by its ledger file's stem (config paper.stages) and its records' stage
    gathered = {s for st in stages for s in st["stages"]} | {Path(st["file"]).stem for st in stages} | {CONFIG_STAGE}
    rows = claims_mod.compare(claims, records, gathered) + claims_mod.compare_statements(claims, records)
    doc = {
        "written_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "code_version": ledger.code_version(),
        "stage_files": stages,
        "synthetic": synth,
        "claims_counts": claims_mod.counts(rows),
        "statement_counts": claims_mod.statement_counts(rows),
    }
    doc["records"], doc["provenance"] = ledger.compact_records(records[k] for k in sorted(records))
    return doc, numbers_tex(records, claims, banner_text(synth), doc["claims_counts"], rows), rows, report_md(rows, claims, synth, stages), \
        report_csv(rows)


def run_stage(params, input, output, log_path):
    """Snakemake entry point of rule ``paper_gather``."""
    with stage_logger("paper_gather", log_path) as log:
        manifests = list(getattr(input, "manifests", []) or [])
        doc, tex, rows, md, csv_text = gather(list(input.ledgers), input.claims, dict(params.config_inputs),
                                              config_file=input.config, manifests=manifests)
        ledger.write_json(output.ledger, doc)
        ledger.atomic_write_text(output.macros, tex)
        ledger.atomic_write_text(output.report_md, md)
        ledger.atomic_write_text(output.report_csv, csv_text)
        if "report_front" in output.keys():
            ledger.atomic_write_text(output.report_front, report_front_rst(doc, rows))
        n = doc["claims_counts"]
        sc = doc["statement_counts"]
        log.info("gathered %d records from %d stage files; claims: %d within, %d outside, %d not rebuilt; "
                 "statements: %d true, %d false, %d not evaluable", len(doc["records"]), len(doc["stage_files"]),
                 n["yes"], n["no"], n["not rebuilt"], sc["yes"], sc["no"], sc[claims_mod.NOT_EVALUABLE])
        if doc["synthetic"]["datasets"] or doc["synthetic"]["stages"]:
            log.warning(banner_text(doc["synthetic"]))
