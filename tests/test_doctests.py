"""Every docstring example of the packages runs and shows what it says (``make test`` runs
this file with the rest).

The modules are the installed ones (``tonekit`` and the folders setup.py maps under it),
each imported by its ``tonekit.*`` name, one test per module that has examples. An example
that needs OpenGL marks its module ``gl`` (skipped, like the GL tests, where no EGL
context can be made); examples stay small, so that the whole file takes seconds.
"""

from __future__ import annotations

import ast
import doctest
import importlib
import pkgutil
import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Never imported here: running the module is its job.
SKIP = frozenset({"tonekit.__main__"})
#: Modules whose examples make an OpenGL context.
GL = frozenset({"tonekit.renderer.renderer"})
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def _top_packages() -> list[str]:
    """``tonekit`` and the packages setup.py's ``MAPPED`` installs under it."""
    tree = ast.parse((ROOT / "setup.py").read_text(encoding="utf-8"))
    mapped = next(
        ast.literal_eval(n.value)
        for n in tree.body
        if isinstance(n, ast.Assign) and getattr(n.targets[0], "id", "") == "MAPPED"
    )
    return ["tonekit", *mapped.values()]


def _module_names() -> list[str]:
    names = []
    for top in _top_packages():
        package = importlib.import_module(top)
        names.append(top)
        for info in pkgutil.walk_packages(package.__path__, prefix=f"{top}."):
            names.append(info.name)
    return sorted(set(names) - SKIP)


def _has_examples(name: str) -> bool:
    spec = importlib.util.find_spec(name)
    return (
        spec is not None
        and spec.origin is not None
        and ">>>" in Path(spec.origin).read_text(encoding="utf-8")
    )


MODULES = [n for n in _module_names() if _has_examples(n)]


#: A cross-reference to a package by the top-level name it no longer installs under
#: (``:class:`renderer.Look```, ````generators.get````): they are ``tonekit.*`` now.
OLD_NAME = re.compile(r"(:[a-z]+:`~?|``)(renderer|generators|gallery)\.[A-Za-z_]")


def test_docstrings_name_the_installed_packages():
    bad = []
    for name in _module_names():
        spec = importlib.util.find_spec(name)
        tree = ast.parse(Path(spec.origin).read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            doc = (
                ast.get_docstring(node, clean=False)
                if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef)
                else None
            )
            for m in OLD_NAME.finditer(doc or ""):
                bad.append(f"{name}: {m.group(0)}")
    assert not bad, bad


def test_the_collection_finds_the_examples():
    assert len(MODULES) >= 40
    for name in ("tonekit.analysis", "tonekit.generators.hatching", "tonekit.renderer.look"):
        assert name in MODULES, name


@pytest.mark.parametrize(
    "name", [pytest.param(n, marks=pytest.mark.gl) if n in GL else n for n in MODULES]
)
def test_examples(name):
    module = importlib.import_module(name)
    tests = [t for t in doctest.DocTestFinder(exclude_empty=True).find(module) if t.examples]
    assert tests, f"{name}: '>>>' in the source, but no example found"
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    saved = np.get_printoptions()
    try:
        for t in tests:
            runner.run(t)
    finally:
        np.set_printoptions(**saved)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed"
