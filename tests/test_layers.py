"""Layers and cycles, checked on the import graph of every module of the project.

The graph is read from the source (AST), not from what an import happens to load:

- every ``import`` and ``from ... import``, at module level or inside a function (a lazy
  import is still a dependency), ``if TYPE_CHECKING:`` blocks included (for the layers:
  a module's annotations may not name a layer above it; not for cycles, since they are
  never imported when the program runs);
- a lazily exporting package (``__init__.pyi`` read by ``lazy_loader.attach_stub``) depends
  on the submodules its stub names, and ``from PACKAGE import NAME`` depends on the
  submodule that defines NAME, not on the package as a whole;
- a string that is exactly the dotted name of one of the project's modules is an import of
  it (tables of modules imported on demand: the CLI's commands, the generator catalog,
  the export writers), except in docstrings.

Layers, bottom up (a module may import its own layer and the ones below, never above):

0. ground floor: ``tonekit`` (the version only) and ``tonekit.core``;
1. ``tonekit.generators`` and ``tonekit.renderer``: neither imports the other;
2. the library: every other ``tonekit.*`` module (io, analysis, presets, scene, passes,
   export, shading...);
3. the applications: ``tonekit.cli`` (and ``python -m tonekit``) and ``tonekit.studio``;
   the studio imports the library only (the ``tonekit studio`` command starts it);
4. ``tonekit.gallery``.

No import cycle anywhere. Imports inside functions are of optional extras only (the
modules of :data:`OPTIONAL_EXTRAS`, and the project's modules that import one); everything
else is imported at module level, and start-up stays fast by structure (lazy package
exports, tables of modules imported on demand).
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
import textwrap
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Layers, bottom up: (name, module prefixes). A module is in the layer of its longest
#: matching prefix.
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("ground floor", ("tonekit", "tonekit.core")),
    ("generators and renderer", ("tonekit.generators", "tonekit.renderer")),
    ("library", ("tonekit.",)),
    ("applications", ("tonekit.cli", "tonekit.__main__", "tonekit.studio")),
    ("gallery", ("tonekit.gallery",)),
)
#: Packages of one layer that must not import each other: (importer, imported).
APART: tuple[tuple[str, str], ...] = (
    ("tonekit.generators", "tonekit.renderer"),
    ("tonekit.renderer", "tonekit.generators"),
    ("tonekit.studio", "tonekit.cli"),
)
#: Top-level modules of the optional extras (pyproject's optional-dependencies): the only
#: imports allowed inside a function.
OPTIONAL_EXTRAS = frozenset(
    {"dask", "distributed", "starlette", "uvicorn", "httpx", "playwright", "bpy"}
)


@dataclass
class Module:
    name: str
    path: Path
    is_package: bool
    stub: Path | None = None  # __init__.pyi of a lazily exporting package


@dataclass(frozen=True)
class Edge:
    source: str
    target: str
    line: int
    in_function: bool
    typing_only: bool = False  # under ``if TYPE_CHECKING:``


@dataclass
class Graph:
    modules: dict[str, Module]
    edges: list[Edge] = field(default_factory=list)
    #: (module, line, imported module) of the imports inside functions
    function_imports: list[tuple[str, int, str]] = field(default_factory=list)
    #: (module, line, imported module) of the imports at module level
    module_imports: list[tuple[str, int, str]] = field(default_factory=list)

    def deps(self, *, typing: bool = True) -> dict[str, set[str]]:
        """Module -> the modules it imports (``typing``: with the annotation-only ones)."""
        out: dict[str, set[str]] = {m: set() for m in self.modules}
        for e in self.edges:
            if e.target != e.source and (typing or not e.typing_only):
                out[e.source].add(e.target)
        return out


def package_dirs(root: Path = ROOT) -> dict[str, str]:
    """Import name -> folder: ``tonekit`` and setup.py's ``MAPPED`` table."""
    tree = ast.parse((root / "setup.py").read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", "") == "MAPPED":
            mapped = ast.literal_eval(node.value)
            return {"tonekit": "tonekit", **{name: folder for folder, name in mapped.items()}}
    raise AssertionError("setup.py has no MAPPED table")


def find_modules(root: Path, dirs: dict[str, str]) -> dict[str, Module]:
    modules: dict[str, Module] = {}
    for name, folder in dirs.items():
        base = root / folder
        for path in sorted(base.rglob("*.py")):
            rel = path.relative_to(base).with_suffix("")
            parts = [name, *rel.parts]
            is_package = parts[-1] == "__init__"
            if is_package:
                parts = parts[:-1]
            mod = ".".join(parts)
            if any(mod.startswith(f"{other}.") or mod == other for other in dirs if other != name
                   and other.startswith(f"{name}.")):  # fmt: skip
                continue  # a mapped folder's files are not also under tonekit/
            stub = path.with_suffix(".pyi") if is_package else None
            modules[mod] = Module(mod, path, is_package, stub if stub and stub.exists() else None)
    return modules


def _resolve_relative(mod: Module, level: int, name: str | None) -> str:
    base = mod.name.split(".")
    if not mod.is_package:
        base = base[:-1]
    base = base[: len(base) - (level - 1)]
    return ".".join(base + ([name] if name else []))


def _stub_exports(pkg: Module) -> dict[str, str]:
    """Name -> defining submodule, from a lazy package's stub."""
    out: dict[str, str] = {}
    if pkg.stub is None:
        return out
    for node in ast.parse(pkg.stub.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.ImportFrom):
            target = _resolve_relative(pkg, node.level, node.module)
            for alias in node.names:
                out[alias.asname or alias.name] = (
                    target if node.module else f"{target}.{alias.name}"
                )
    return out


def _target(modules: dict[str, Module], package: str, name: str) -> str:
    """The module ``from package import name`` depends on."""
    if f"{package}.{name}" in modules:
        return f"{package}.{name}"
    pkg = modules.get(package)
    if pkg is not None and pkg.stub is not None:
        defined = _stub_exports(pkg).get(name)
        if defined is not None and defined in modules:
            return defined
    return package


def _docstring_nodes(tree: ast.AST) -> set[int]:
    ids = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                ids.add(id(body[0].value))
    return ids


class _Imports(ast.NodeVisitor):
    """The imports of one source file (a module, or a lazy package's stub) into ``graph``."""

    def __init__(self, graph: Graph, mod: Module, *, stub: bool, docstrings: set[int]):
        self.graph, self.mod, self.stub, self.docstrings = graph, mod, stub, docstrings
        self.depth = 0  # functions entered
        self.typing = 0  # ``if TYPE_CHECKING:`` blocks entered
        self.project = sorted(graph.modules, key=len, reverse=True)

    def _record(self, name: str, line: int, target: str | None) -> None:
        in_function = self.depth > 0
        where = self.graph.function_imports if in_function else self.graph.module_imports
        where.append((self.mod.name, line, name))
        if target is not None:
            self.graph.edges.append(
                Edge(self.mod.name, target, line, in_function, typing_only=self.typing > 0)
            )

    def _scope(self, node) -> None:
        self.depth += 1
        self.generic_visit(node)
        self.depth -= 1

    visit_FunctionDef = visit_AsyncFunctionDef = visit_Lambda = _scope

    def visit_If(self, node: ast.If) -> None:
        test = node.test
        name = test.id if isinstance(test, ast.Name) else getattr(test, "attr", None)
        if name != "TYPE_CHECKING":
            self.generic_visit(node)
            return
        self.typing += 1
        for child in node.body:
            self.visit(child)
        self.typing -= 1
        for child in node.orelse:
            self.visit(child)

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            name = alias.name
            ours = next((m for m in self.project if name == m or name.startswith(m + ".")), None)
            self._record(name, node.lineno, ours)

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        modules = self.graph.modules
        package = (
            _resolve_relative(self.mod, node.level, node.module) if node.level else node.module
        )
        if package in modules or any(package.startswith(m + ".") for m in modules):
            for target in sorted({_target(modules, package, a.name) for a in node.names}):
                self._record(target, node.lineno, target)
        else:
            self._record(package, node.lineno, None)

    def visit_Constant(self, node: ast.Constant) -> None:
        value = node.value
        if (
            not self.stub
            and isinstance(value, str)
            and value in self.graph.modules
            and id(node) not in self.docstrings
        ):
            self.graph.edges.append(Edge(self.mod.name, value, node.lineno, self.depth > 0))


def read_graph(root: Path = ROOT, dirs: dict[str, str] | None = None) -> Graph:
    graph = Graph(find_modules(root, dirs or package_dirs(root)))
    for mod in graph.modules.values():
        for path, stub in [(mod.path, False)] + ([(mod.stub, True)] if mod.stub else []):
            tree = ast.parse(path.read_text(encoding="utf-8"))
            _Imports(graph, mod, stub=stub, docstrings=_docstring_nodes(tree)).visit(tree)
    return graph


def layer_of(module: str) -> int:
    best, best_len = None, -1
    for index, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            hit = module.startswith(p) if p.endswith(".") else (
                module == p or module.startswith(p + ".")
            )  # fmt: skip
            if hit and len(p) > best_len:
                best, best_len = index, len(p)
    assert best is not None, module
    return best


def _within(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


def layer_violations(graph: Graph) -> list[str]:
    out = []
    for e in graph.edges:
        if e.target not in graph.modules:
            continue
        src, dst = layer_of(e.source), layer_of(e.target)
        where = f"{graph.modules[e.source].path.name}:{e.line}"
        if dst > src:
            out.append(
                f"{e.source} ({LAYERS[src][0]}) imports {e.target} ({LAYERS[dst][0]}), "
                f"a layer above it [{where}]"
            )
        for a, b in APART:
            if _within(e.source, a) and _within(e.target, b):
                out.append(f"{e.source} imports {e.target}: {a} must not import {b} [{where}]")
    return out


def cycles(deps: dict[str, set[str]]) -> list[list[str]]:
    """One cycle of each strongly connected component of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[list[str]] = []

    def connect(v: str) -> None:  # iterative enough: the graph is a few hundred modules
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(deps.get(v, ())):
            if w not in deps:
                continue
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                components.append(comp)

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10 * len(deps) + 100))
    for v in sorted(deps):
        if v not in index:
            connect(v)
    return [_a_cycle(sorted(c), deps) for c in components]


def _a_cycle(component: list[str], deps: dict[str, set[str]]) -> list[str]:
    """A path start -> ... -> start inside ``component`` (breadth first: a shortest one)."""
    start, members = component[0], set(component)
    paths = {start: [start]}
    queue = [start]
    while queue:
        v = queue.pop(0)
        for w in sorted(deps[v] & members):
            if w == start:
                return paths[v] + [start]
            if w not in paths:
                paths[w] = paths[v] + [w]
                queue.append(w)
    raise AssertionError(component)


def needs_an_extra(graph: Graph) -> set[str]:
    """The project's modules that import an optional extra when they are imported (directly
    or through the modules they import at module level): as optional as the extra."""
    top_level: dict[str, set[str]] = {m: set() for m in graph.modules}
    for e in graph.edges:
        if not e.in_function and e.target in graph.modules:
            top_level[e.source].add(e.target)
    needs = {m for m, _, name in graph.module_imports if name.split(".")[0] in OPTIONAL_EXTRAS}
    grew = True
    while grew:
        more = {m for m, deps in top_level.items() if deps & needs} - needs
        needs |= more
        grew = bool(more)
    return needs


def function_import_violations(graph: Graph) -> list[str]:
    optional = needs_an_extra(graph)
    return [
        f"{mod}:{line} imports {name} inside a function (only optional extras may be)"
        for mod, line, name in graph.function_imports
        if name.split(".")[0] not in OPTIONAL_EXTRAS and name not in optional
    ]


# -- the project ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def graph() -> Graph:
    return read_graph()


def test_the_graph_sees_every_kind_of_import(graph):
    deps = graph.deps()
    assert len(graph.modules) > 100
    assert "tonekit.renderer.look" in deps["tonekit.cli._look_options"]  # from X import Y
    assert "tonekit.cli.render" in deps["tonekit.cli"]  # a table of command modules
    assert "tonekit.renderer.renderer" in deps["tonekit.renderer"]  # a lazy package's stub
    assert "tonekit.cli._plugins" in deps["tonekit.cli"]  # a module imported on demand
    # `from tonekit.generators import make_tam` depends on the module that defines it
    assert "tonekit.generators._catalog" in deps["tonekit.sheet"]
    assert "tonekit.generators" not in deps["tonekit.sheet"]


def test_no_module_imports_a_layer_above_it(graph):
    bad = layer_violations(graph)
    assert not bad, "\n".join(bad)


def test_no_import_cycle(graph):
    found = cycles(graph.deps(typing=False))
    assert not found, "\n".join(" -> ".join(c) for c in found)


def test_imports_inside_functions_are_optional_extras_only(graph):
    bad = function_import_violations(graph)
    assert not bad, "\n".join(bad)


def test_the_gallery_signatures_do_not_render(graph):
    """The signatures measure frames; rendering them is the gallery's render module's job."""
    deps = graph.deps()
    assert "tonekit.gallery.geometry" in deps["tonekit.gallery.signatures"]
    assert "tonekit.gallery.render" not in deps["tonekit.gallery.signatures"]


def test_lazy_package_stubs_list_their_exports(graph):
    """Each lazily exporting package exports what its stub imports, and every name of it
    resolves (imported in a fresh process, so nothing else has loaded it first)."""
    lazy = sorted(m.name for m in graph.modules.values() if m.stub is not None)
    assert {"tonekit.renderer", "tonekit.io", "tonekit.analysis"} <= set(lazy)
    for name in lazy:
        stub = graph.modules[name].stub
        tree = ast.parse(stub.read_text(encoding="utf-8"))
        imported = set(_stub_exports(graph.modules[name]))
        listed = next(
            ast.literal_eval(n.value)
            for n in tree.body
            if isinstance(n, ast.Assign) and getattr(n.targets[0], "id", "") == "__all__"
        )
        assert set(listed) == imported, f"{stub}: __all__ differs from the imported names"
    code = textwrap.dedent(
        f"""
        import importlib
        for name in {lazy!r}:
            pkg = importlib.import_module(name)
            for attr in pkg.__all__:
                getattr(pkg, attr)
        """
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


# -- the checker catches a broken project -----------------------------------------------


def _write(root: Path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text), encoding="utf-8")


def test_the_checker_catches_a_broken_example(tmp_path):
    _write(
        tmp_path,
        {
            "setup.py": 'MAPPED = {"generators": "tonekit.generators", '
            '"renderer": "tonekit.renderer"}\n',
            "tonekit/__init__.py": "",
            "tonekit/io.py": "from tonekit import presets\n",
            "tonekit/scene.py": "from tonekit import shots\n",
            "tonekit/shots.py": """
                from typing import TYPE_CHECKING
                if TYPE_CHECKING:  # annotations only: no cycle
                    from tonekit.scene import Scene
                    from tonekit.cli import render  # but still a layer above
            """,
            "tonekit/presets.py": """
                def load():
                    from tonekit.io import read  # a lazy import still closes a cycle
                    import numpy
            """,
            "tonekit/cli/__init__.py": '_COMMANDS = {"render": ("tonekit.cli.render", "x")}\n',
            "tonekit/cli/render.py": "import tonekit.io\n",
            "tonekit/cli/serve.py": """
                def serve():  # an optional extra, and a module of ours that needs it: fine
                    import uvicorn
                    from tonekit.web import app
            """,
            "tonekit/web.py": "from starlette.applications import Starlette\n",
            "tonekit/studio/__init__.py": "from tonekit.cli import render\n",
            "generators/__init__.py": "from tonekit.presets import load\n",
            "renderer/__init__.py": "import lazy_loader\n",
            "renderer/__init__.pyi": "from .gpu import Context\n",
            "renderer/gpu.py": "from tonekit.generators import x\n",
        },
    )
    graph = read_graph(tmp_path)
    assert "tonekit.cli.render" in graph.deps()["tonekit.cli"]  # the command table
    assert "tonekit.renderer.gpu" in graph.deps()["tonekit.renderer"]  # the stub
    layers = layer_violations(graph)
    assert sorted(layers) == [
        "tonekit.generators (generators and renderer) imports tonekit.presets (library), a "
        "layer above it [__init__.py:1]",
        "tonekit.renderer.gpu imports tonekit.generators: tonekit.renderer must not import "
        "tonekit.generators [gpu.py:1]",
        "tonekit.shots (library) imports tonekit.cli.render (applications), a layer above it "
        "[shots.py:5]",
        "tonekit.studio imports tonekit.cli.render: tonekit.studio must not import tonekit.cli "
        "[__init__.py:1]",
    ]
    assert cycles(graph.deps(typing=False)) == [["tonekit.io", "tonekit.presets", "tonekit.io"]]
    assert ["tonekit.scene", "tonekit.shots", "tonekit.scene"] in cycles(graph.deps())
    bad = function_import_violations(graph)
    assert bad == [
        "tonekit.presets:3 imports tonekit.io inside a function (only optional extras may be)",
        "tonekit.presets:4 imports numpy inside a function (only optional extras may be)",
    ]


# -- start-up: what a command imports ---------------------------------------------------

#: Never imported by ``tonekit --version`` nor ``tonekit --help`` (issue 19).
HEAVY = ("scipy", "cv2", "trimesh", "moderngl", "OpenImageIO", "skimage", "matplotlib")


def _modules_after(argv: list[str], cwd: Path) -> set[str]:
    """The modules loaded by ``tonekit ARGV``, run in a fresh interpreter."""
    code = textwrap.dedent(
        f"""
        import sys
        from tonekit.cli import main
        try:
            main({argv!r})
        except SystemExit as exc:
            assert exc.code in (0, None), exc.code
        sys.stderr.write("\\nMODULES " + " ".join(sorted(sys.modules)))
        """
    )
    env = {**os.environ, "TONEKIT_QUIET": "1"}
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=cwd, env=env
    )
    assert res.returncode == 0, res.stderr
    return set(res.stderr.rsplit("MODULES ", 1)[1].split())


def _top(modules: set[str]) -> set[str]:
    return {m.split(".")[0] for m in modules}


@pytest.mark.parametrize("argv", [["--version"], ["--help"]])
def test_version_and_help_import_nothing_heavy(argv, tmp_path):
    loaded = _top(_modules_after(argv, tmp_path))
    assert not loaded & set(HEAVY), sorted(loaded & set(HEAVY))


@pytest.mark.gl
def test_a_builtin_render_imports_neither_trimesh_nor_scipy(tmp_path):
    """``builtin:sphere`` with the default preset needs GL and image I/O, not trimesh (model
    files), scipy or OpenCV (the generators that draw marks, the analysis)."""
    out = tmp_path / "s.png"
    loaded = _top(
        _modules_after(["render", "builtin:sphere", "--size", "16x16", "-o", str(out)], tmp_path)
    )
    assert out.is_file()
    assert {"moderngl", "OpenImageIO"} <= loaded
    assert not loaded & {"trimesh", "scipy", "cv2", "skimage", "matplotlib"}, sorted(
        loaded & {"trimesh", "scipy", "cv2", "skimage", "matplotlib"}
    )
