"""The package source files a rule's results depend on, found from the rule's entry module.

Snakemake reruns a job when the code of its ``run:`` block changes, not when a module that
block imports changes, so every compute rule lists the package's source files as inputs.
Hand-written lists drift from the imports (a rule missed a module it imports, another reran
for a study script it never loads), so the list is derived here: the entry module's source
and, transitively, every ``ventreserve`` module it imports, with the ``__init__.py`` of each
package on the way.

The scan reads the source text (it imports nothing), so it over-approximates what one call
loads, which is the safe side for a rerun rule:

* every import statement counts, inside functions too;
* a string constant that names a ``ventreserve`` module (``"ventreserve.paper.fig_weather"``,
  imported by name with :func:`importlib.import_module`) counts as an import.

An import whose name is computed at run time (an f-string) is not seen; files a module reads
as package data (the FMU's C source) are not imports. Rules name both as ``extra`` paths.
"""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

PACKAGE = "ventreserve"


def module_file(name: str, src_root: Path) -> Path | None:
    """The source file of the module ``name`` (``a.b`` -> ``a/b.py`` or ``a/b/__init__.py``)
    under ``src_root``, or None if there is none."""
    base = src_root.joinpath(*name.split("."))
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


def _package_of(name: str, path: Path) -> str:
    """The package a module's relative imports start from."""
    return name if path.name == "__init__.py" else name.rpartition(".")[0]


def _resolve_relative(package: str, level: int, module: str | None) -> str:
    parts = package.split(".")
    if level > len(parts):
        raise ImportError(f"relative import beyond the top-level package {package!r}")
    base = ".".join(parts[: len(parts) - level + 1])
    return f"{base}.{module}" if module else base


# Import statements at any indentation (``from`` with a parenthesised name list spanning
# lines, or the rest of the line), and quoted strings that name a ventreserve module.
_IMPORT = re.compile(r"^[ \t]*(?:from[ \t]+(\.*[\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[^\n#;]*)|import[ \t]+([^\n#;]*))",
                     re.M)
_QUOTED_MODULE = re.compile(rf"""["']({PACKAGE}(?:\.\w+)+)["']""")


def _names(text: str) -> list[str]:
    """``a as b, c`` / ``(a, b as c,)`` -> ``["a", "c"]``-style module or attribute names."""
    text = re.sub(r"#[^\n]*", "", text).strip("() \t\n")
    return [part.split()[0] for part in text.split(",") if part.split()]


@lru_cache(maxsize=None)
def _imports_of(path: Path, name: str, mtime_ns: int) -> tuple[str, ...]:
    """Names of the modules one source file may import (see the module doc); candidates that
    are attributes rather than modules are dropped by the caller. A regular-expression scan,
    not :mod:`ast`: the Snakefile runs it for every rule in every job's process, and parsing
    the package took 0.4 s there against ~0.01 s for this; an import line inside a docstring
    counts too, which errs on the side of a rerun (tests check it against :mod:`ast`)."""
    text = path.read_text().replace("\\\n", " ")
    package = _package_of(name, path)
    found: list[str] = []
    for m in _IMPORT.finditer(text):
        if m.group(3) is not None:  # import a.b, c as d
            found += _names(m.group(3))
            continue
        module, names = m.group(1), _names(m.group(2))
        level = len(module) - len(module.lstrip("."))
        base = _resolve_relative(package, level, module[level:] or None) if level else module
        found.append(base)
        # ``from pkg import sub`` imports the submodule ``pkg.sub`` when there is one
        found += [f"{base}.{n}" for n in names if n != "*"]
    found += _QUOTED_MODULE.findall(text)
    return tuple(dict.fromkeys(found))


def module_closure(entries, src_root) -> list[Path]:
    """Source files of the ``ventreserve`` modules ``entries`` (module names) import,
    transitively, with the entries themselves and every enclosing package's ``__init__.py``;
    sorted. An entry that does not exist is an error (a rule naming a moved module)."""
    src_root = Path(src_root)
    todo = list(entries)
    for entry in todo:
        if module_file(entry, src_root) is None:
            raise ModuleNotFoundError(f"no module {entry!r} under {src_root}")
    seen: dict[str, Path] = {}
    while todo:
        name = todo.pop()
        if name in seen or not (name == PACKAGE or name.startswith(PACKAGE + ".")):
            continue
        path = module_file(name, src_root)
        if path is None:  # an attribute imported from a module, or a name that is not a module
            continue
        seen[name] = path
        parent = name.rpartition(".")[0]
        if parent:
            todo.append(parent)  # importing a.b.c runs a/__init__.py and a/b/__init__.py
        todo += _imports_of(path, name, path.stat().st_mtime_ns)
    return sorted(set(seen.values()))


def code_inputs(entries, src_root, extra=()) -> list[str]:
    """What a rule lists as its ``code`` input: :func:`module_closure` of its entry modules
    plus ``extra`` paths under ``src_root/ventreserve`` (files, or folders whose files all
    count), as strings (relative when ``src_root`` is: the Snakefile passes ``workflow``)."""
    src_root = Path(src_root)
    files = set(module_closure([entries] if isinstance(entries, str) else entries, src_root))
    for rel in extra:
        path = src_root / PACKAGE / rel
        if path.is_dir():
            files |= {f for f in path.rglob("*") if f.is_file() and "__pycache__" not in f.parts}
        elif path.is_file():
            files.add(path)
        else:
            raise FileNotFoundError(f"extra code input {path} does not exist")
    return [str(f) for f in sorted(files)]
