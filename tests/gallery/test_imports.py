"""The gallery's modules import each other without a loop (lazy imports inside functions count)."""

from __future__ import annotations

import ast
from pathlib import Path

GALLERY = Path(__file__).resolve().parents[2] / "gallery"


def _graph() -> dict[str, set[str]]:
    modules = {p.stem for p in GALLERY.glob("*.py")}
    graph = {}
    for path in GALLERY.glob("*.py"):
        deps = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                if node.level == 1 and node.module:  # from .render import x
                    deps.add(node.module.split(".")[0])
                elif node.level == 1:  # from . import signatures
                    deps.update(a.name for a in node.names)
                elif node.module and node.module.startswith("gallery."):
                    deps.add(node.module.split(".")[1])
        graph[path.stem] = {d for d in deps if d in modules and d != path.stem}
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}  # 1 = on the current path, 2 = done
    path: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        path.append(m)
        for d in sorted(graph[m]):
            if state.get(d) == 1:
                return path[path.index(d) :] + [d]
            if d not in state and (found := visit(d)):
                return found
        path.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


def test_no_import_loop_between_gallery_modules():
    graph = {m: d - {"__init__"} for m, d in _graph().items() if m != "__init__"}
    assert "geometry" in graph["signatures"] and "render" not in graph["signatures"]
    assert _cycle(graph) is None, " -> ".join(_cycle(graph))


def test_the_cycle_finder_finds_a_loop():
    assert _cycle({"render": {"scene"}, "scene": {"signatures"}, "signatures": {"render"}}) == [
        "render",
        "scene",
        "signatures",
        "render",
    ]
