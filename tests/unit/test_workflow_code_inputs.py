"""Every compute rule lists as its ``code`` input the package files its run block imports
(ventreserve.code_inputs), so that an edit reruns exactly the rules whose results can change."""

from __future__ import annotations

import ast
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from ventreserve.code_inputs import _imports_of, _package_of, _resolve_relative, code_inputs, module_closure

REPO = Path(__file__).resolve().parents[2]
SRC = REPO / "workflow"
# Their trigger is the raw files' verification (workflow/rules/data.smk): a code edit must not
# re-download data or rewrite the manifest every stage reads (workflow/rules/common.smk).
NO_CODE_INPUT = {"fetch_nasa_power", "fetch_kuleuven", "fetch_gotion", "fetch_p42a", "fetch_kuleuven_weather",
                 "raw_manifest"}


def _rule_blocks():
    """(rule name, block text) of every rule and checkpoint, nested ones included."""
    for smk in sorted((REPO / "workflow/rules").glob("*.smk")):
        for block in re.split(r"(?m)^(?=(?:    )?(?:rule|checkpoint) )", smk.read_text())[1:]:
            name = re.match(r"\s*(?:rule|checkpoint) (\w+):", block).group(1)
            # the block ends where code at its rule's indentation resumes
            head, _, rest = block.partition("\n")
            indent = len(head) - len(head.lstrip())
            body = head + "\n" + re.split(rf"(?m)^ {{0,{indent}}}\S", rest, maxsplit=1)[0]
            yield name, body


def _compute_rules():
    """{rule: (entry modules of its run block, modules named in its package_code(...) or None)}"""
    out = {}
    for name, body in _rule_blocks():
        run = body.split("run:", 1)[1] if "run:" in body else ""
        entries = list(dict.fromkeys(re.findall(r"from (ventreserve[\w.]*) import", run)))
        if not entries:
            continue
        call = re.search(r"code=package_code\(([^)]*)\)", body)
        if call is None and "**PAPER_PDF_INPUTS" in body:
            text = (REPO / "workflow/rules/paper.smk").read_text()
            call = re.search(r"PAPER_PDF_INPUTS = dict\((?:.|\n)*?code=package_code\(([^)]*)\)", text)
        named = re.findall(r'"(ventreserve[\w.]*)"', call.group(1)) if call else None
        out[name] = (entries, named)
    return out


def test_every_compute_rule_names_its_run_blocks_modules():
    rules = _compute_rules()
    assert {"control_batch", "paper_gather", "battery_numbers", "paper_pdf", "fmu_build"} <= set(rules)
    assert NO_CODE_INPUT <= set(rules), NO_CODE_INPUT - set(rules)  # the exemptions name real rules
    wrong = {name: (entries, named) for name, (entries, named) in rules.items()
             if (named is None) != (name in NO_CODE_INPUT) or (named is not None and named != entries)}
    assert not wrong, f"rule: (run-block modules, package_code modules): {wrong}"


def _loaded_at_import(entry_sets):
    """For each list of modules, the ventreserve source files a fresh import of it loads."""
    script = f"""
import json, sys
sys.path.insert(0, {str(SRC)!r})
out = []
for entries in json.loads(sys.argv[1]):
    for name in [n for n in sys.modules if n == "ventreserve" or n.startswith("ventreserve.")]:
        del sys.modules[name]
    for entry in entries:
        __import__(entry)
    out.append(sorted(m.__file__ for n, m in sys.modules.items()
                      if (n == "ventreserve" or n.startswith("ventreserve.")) and getattr(m, "__file__", None)))
print(json.dumps(out))
"""
    proc = subprocess.run([sys.executable, "-c", script, json.dumps(entry_sets)], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return [{Path(f).resolve() for f in files} for files in json.loads(proc.stdout.splitlines()[-1])]


def test_code_input_covers_every_module_the_run_block_loads():
    rules = {name: entries for name, (entries, named) in _compute_rules().items() if named is not None}
    loaded = _loaded_at_import(list(rules.values()))
    missing = {}
    for (name, entries), files in zip(rules.items(), loaded):
        listed = {(REPO / f).resolve() for f in code_inputs(entries, SRC)}
        if files - listed:
            missing[name] = sorted(str(f.relative_to(REPO)) for f in files - listed)
    assert not missing, missing


def test_modules_imported_by_name_count_and_study_commands_do_not():
    anchors = {Path(f).name for f in code_inputs("ventreserve.paper.fig_anchors", SRC)}
    # Figure 4 draws its panels with functions it imports by name (importlib)
    assert {"fig_anchors.py", "fig_weather.py", "fig_gotion.py", "style.py", "ledger.py"} <= anchors
    closed_loop = {Path(f).name for f in code_inputs("ventreserve.control.stage", SRC)}
    assert {"controller.py", "cbf.py", "cem.py", "surrogate.py", "studies.py", "model.py", "__init__.py"} <= closed_loop
    # the study command lines read the closed loop's results; editing one reruns no closed loop
    assert not {"pattern_map.py", "calibrate.py", "cem_budget.py", "capacity_reach.py"} & closed_loop
    fmu = code_inputs("ventreserve.crosscheck.fmu.build", SRC, extra=["crosscheck/fmu/c"])
    assert any(f.endswith("crosscheck/fmu/c/ventplant.c") for f in fmu)


def test_scan_finds_every_import_the_python_parser_finds():
    """The fast text scan (the Snakefile runs it in every job) against :mod:`ast`, file by file."""
    short = {}
    files = sorted((SRC / "ventreserve").rglob("*.py"))
    assert len(files) > 50
    for path in files:
        rel = path.relative_to(SRC).with_suffix("")
        name = ".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)
        package, want = _package_of(name, path), set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                want |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom):
                base = _resolve_relative(package, node.level, node.module) if node.level else node.module
                want |= {base} | {f"{base}.{a.name}" for a in node.names if a.name != "*"}
        got = set(_imports_of(path, name, path.stat().st_mtime_ns))
        if want - got:
            short[str(path.relative_to(REPO))] = sorted(want - got)
    assert not short, short


def _write(root: Path, rel: str, text: str = "") -> None:
    path = root / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def test_closure_follows_every_kind_of_import(tmp_path):
    _write(tmp_path, "ventreserve/__init__.py")
    _write(tmp_path, "ventreserve/a/__init__.py")
    _write(tmp_path, "ventreserve/a/entry.py", (
        "import json\n"
        "from . import sibling\n"                      # a submodule by from-import
        "from .helpers import (\n    fn,  # comment\n    other as o,\n)\n"  # parenthesised, over lines
        "from ..b.deep import CONSTANT\n"              # two levels up, then an attribute
        "def late():\n    import ventreserve.c.lazy\n"  # inside a function
        "NAMES = ('ventreserve.d.by_name', 'not.ventreserve.x')\n"
        "from ventreserve.b import cycle \\\n    as c\n"))  # backslash continuation
    _write(tmp_path, "ventreserve/a/sibling.py", "")
    _write(tmp_path, "ventreserve/a/helpers.py", "def fn(): pass\nother = 1\n")
    _write(tmp_path, "ventreserve/b/__init__.py")
    _write(tmp_path, "ventreserve/b/deep.py", "CONSTANT = 1\n")
    _write(tmp_path, "ventreserve/b/cycle.py", "from ..a import entry\n")  # an import cycle
    _write(tmp_path, "ventreserve/c/lazy.py", "")  # a namespace folder without __init__.py
    _write(tmp_path, "ventreserve/d/__init__.py")
    _write(tmp_path, "ventreserve/d/by_name.py", "")
    _write(tmp_path, "ventreserve/e/unused.py", "")
    _write(tmp_path, "ventreserve/a/data/table.c", "int x;\n")
    got = {str(p.relative_to(tmp_path / "ventreserve")) for p in module_closure(["ventreserve.a.entry"], tmp_path)}
    assert got == {"__init__.py", "a/__init__.py", "a/entry.py", "a/sibling.py", "a/helpers.py", "b/__init__.py",
                   "b/deep.py", "b/cycle.py", "c/lazy.py", "d/__init__.py", "d/by_name.py"}, got
    with_data = [str(Path(f).relative_to(tmp_path)) for f in code_inputs("ventreserve.a.entry", tmp_path,
                                                                         extra=["a/data"])]
    assert "ventreserve/a/data/table.c" in with_data and "ventreserve/e/unused.py" not in with_data
    with pytest.raises(ModuleNotFoundError, match="ventreserve.a.moved"):
        module_closure(["ventreserve.a.moved"], tmp_path)
    with pytest.raises(FileNotFoundError, match="missing"):
        code_inputs("ventreserve.a.entry", tmp_path, extra=["a/missing"])
