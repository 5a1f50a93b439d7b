# The paper rebuilt (issue 7): ledger gather, claims report, figures, tables, manuscript.
# Config: the `paper:` section. A stage that lands later is one line in paper.stages
# (its ledger results/numbers/<stage>.json becomes an input of the gather, and its
# figure, listed in paper.figures with that stage, an input of the manuscript).

import shutil
from pathlib import Path

# (input functions of these rules: workflow/rules/common.smk)
PAPER = config["paper"]
PAPER_STAGES = list(PAPER["stages"])
PAPER_LEDGERS = [f"results/numbers/{stage}.json" for stage in PAPER_STAGES]
PAPER_TABLES = ["table2_evidence", "table3_parameters", "table4_ablation"]
# Figures whose producing stage is gathered (or that this stage draws itself).
PAPER_FIGURES = {
    name: fig["file"]
    for name, fig in PAPER["figures"].items()
    if fig["stage"] == "paper" or fig["stage"] in PAPER_STAGES
}


# The Snakemake report's front page: written by the gather (synthetic banner, claims score);
# before the first gather, the static description.
PAPER_REPORT_FRONT = "results/paper/report_front.rst"


report: f"../../{PAPER_REPORT_FRONT}" if Path(PAPER_REPORT_FRONT).exists() else "../../paper/report/workflow.rst"


rule paper_gather:
    input:
        ledgers=PAPER_LEDGERS,
        claims=PAPER["claims_file"],
        config="config/config.yaml",
        manifests=_paper_manifests(),
        code=package_code("ventreserve.paper.gather"),
    output:
        ledger="results/numbers/ledger.json",
        macros="results/paper/numbers.tex",
        report_md=report(
            "results/paper/claims_report.md",
            caption="../../paper/report/claims_report.rst",
            category="Paper",
            subcategory="Claims",
        ),
        report_front="results/paper/report_front.rst",
        report_csv=report(
            "results/paper/claims_report.csv",
            caption="../../paper/report/claims_report.rst",
            category="Paper",
            subcategory="Claims",
        ),
    log:
        "logs/paper_gather.log",
    benchmark:
        "results/benchmarks/rules/paper_gather.tsv"
    params:
        config_inputs=_paper_config_inputs(),
    run:
        from ventreserve.paper.gather import run_stage

        run_stage(params, input, output, log[0])


rule paper_tables:
    input:
        ledger="results/numbers/ledger.json",
        claims=PAPER["claims_file"],
        code=package_code("ventreserve.paper.tables"),
    output:
        **{f"{t}_tex": f"results/tables/{t}.tex" for t in PAPER_TABLES},
        **{
            f"{t}_csv": report(
                f"results/tables/{t}.csv",
                caption=f"../../paper/report/{t}.rst",
                category="Paper",
                subcategory="Tables",
            )
            for t in PAPER_TABLES
        },
    log:
        "logs/paper_tables.log",
    benchmark:
        "results/benchmarks/rules/paper_tables.tsv"
    params:
        tables=PAPER["tables"],
    run:
        from ventreserve.paper.tables import run_stage

        run_stage(params, input, output, log[0])


rule paper_fig_framework:
    input:
        code=package_code("ventreserve.paper.fig_framework"),
    output:
        pdf="results/figures/framework.pdf",
        png=report(
            "results/figures/framework.png",
            caption="../../paper/report/framework.rst",
            category="Paper",
            subcategory="Figures",
        ),
    log:
        "logs/paper_fig_framework.log",
    benchmark:
        "results/benchmarks/rules/paper_fig_framework.tsv"
    run:
        from ventreserve.paper.fig_framework import run_stage

        run_stage(params, input, output, log[0])


rule paper_fig_anchors:
    input:
        unpack(_anchor_inputs),
        code=package_code("ventreserve.paper.fig_anchors"),
    output:
        pdf="results/figures/anchors.pdf",
        png=report(
            "results/figures/anchors.png",
            caption="../../paper/report/anchors.rst",
            category="Paper",
            subcategory="Figures",
        ),
    log:
        "logs/paper_fig_anchors.log",
    benchmark:
        "results/benchmarks/rules/paper_fig_anchors.tsv"
    run:
        from ventreserve.paper.fig_anchors import run_stage

        run_stage(params, input, output, log[0])


rule paper_manuscript:
    input:
        template=PAPER["template"],
        macros="results/paper/numbers.tex",
        ledger="results/numbers/ledger.json",
        tables=[f"results/tables/{t}.tex" for t in PAPER_TABLES],
        figures=list(PAPER_FIGURES.values()),
        code=package_code("ventreserve.paper.manuscript"),
    output:
        tex="results/paper/paper.tex",
        bib="results/paper/references.bib",
    log:
        "logs/paper_manuscript.log",
    benchmark:
        "results/benchmarks/rules/paper_manuscript.tsv"
    params:
        figures=PAPER["figures"],
        available=PAPER_FIGURES,
    run:
        from ventreserve.paper.manuscript import run_stage

        run_stage(params, input, output, log[0])


# latexmk on PATH (None without TeX). A param: installing TeX later reruns the PDF rule.
PAPER_LATEXMK = shutil.which(PAPER["latexmk"])
PAPER_PDF_INPUTS = dict(
    tex="results/paper/paper.tex",
    bib="results/paper/references.bib",
    macros="results/paper/numbers.tex",
    tables=[f"results/tables/{t}.tex" for t in PAPER_TABLES],
    figures=list(PAPER_FIGURES.values()),
    code=package_code("ventreserve.paper.manuscript"),
)


# The PDF is a tracked output (reruns when the manuscript, its numbers, tables or figures
# change). latexmk's auxiliary files go to results/paper/build/, its output to the log.
# Without TeX the rule fails with "PDF skipped: install ..." when the PDF is asked for;
# `all` then asks only for the status record (rule paper_pdf_skipped) and the run's
# final summary says how to get the PDF.
rule paper_pdf:
    input:
        **PAPER_PDF_INPUTS,
    output:
        **({"status": "results/paper/pdf_build.json"} if PAPER_LATEXMK else {}),
        pdf=report(
            "results/paper/paper.pdf",
            caption="../../paper/report/paper_pdf.rst",
            category="Paper",
            subcategory="Manuscript",
        ),
    log:
        "logs/paper_pdf.log",
    benchmark:
        "results/benchmarks/rules/paper_pdf.tsv"
    params:
        latexmk=PAPER["latexmk"],
        latexmk_path=PAPER_LATEXMK,
        build_dir="results/paper/build",
        # the status record beside the PDF (also written when the rule fails for lack of TeX)
        status=lambda wildcards, output: str(Path(output.pdf).with_name("pdf_build.json")),
    run:
        from ventreserve.paper.manuscript import run_pdf

        run_pdf(params, input, output, log[0])


if not PAPER_LATEXMK:

    rule paper_pdf_skipped:
        input:
            code=package_code("ventreserve.paper.manuscript"),
            tex="results/paper/paper.tex",
        output:
            status="results/paper/pdf_build.json",
        log:
            "logs/paper_pdf.log",
        params:
            latexmk=PAPER["latexmk"],
        run:
            from ventreserve.paper.manuscript import write_skip_status

            write_skip_status(params, input, output, log[0])


ALL_TARGETS += [
    "results/numbers/ledger.json",
    "results/paper/numbers.tex",
    "results/paper/claims_report.md",
    "results/paper/claims_report.csv",
    *[f"results/tables/{t}.{ext}" for t in PAPER_TABLES for ext in ("tex", "csv")],
    "results/figures/framework.pdf",
    "results/figures/anchors.pdf",
    "results/paper/paper.tex",
    "results/paper/pdf_build.json",
    *(["results/paper/paper.pdf"] if PAPER_LATEXMK else []),
]
