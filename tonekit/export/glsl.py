"""Self-contained GLSL of a look: the renderer's own shader files, includes resolved.

The exported shaders are not a second copy of the X-Toon formulas: they are the programs
of the export's render plan (:attr:`tonekit.export.content.Content.plan`; a scene's: each
part's own, and the shadow passes' depth program):
``renderer/shaders/xtoon.vert/frag.glsl`` and the output pass, ``composite.frag.glsl``,
run through the renderer's preprocessor with each draw's define set (the mesh programs
with three export switches, :data:`tonekit.renderer.plan.EXPORT_DEFINES`). Every ``#ifdef``
branch stays in the text, so a user can change a define by hand; the ``#version`` line is
the target dialect's, and GLSL ES gets the precision statements it requires.
"""

from __future__ import annotations

from tonekit.renderer.plan import EXPORT_DEFINES, Plan
from tonekit.renderer.preprocess import preprocess

from .bundle import PROGRAM_PATH, program_file, readme_text, write_common
from .content import Content, content_of

__all__ = ["DIALECTS", "EXPORT_DEFINES", "program_sources", "write_glsl", "write_shaders"]

#: The dialects: folder name -> #version line.
DIALECTS = {"330": "#version 330 core", "es300": "#version 300 es"}
#: GLSL ES has no default float precision in fragment shaders, nor for array and shadow
#: samplers.
_ES_PRECISION = (
    "precision highp float;",
    "precision highp int;",
    "precision highp sampler2D;",
    "precision highp sampler2DArray;",
    "precision highp sampler2DShadow;",
)

_HEADER = {
    "look": (
        "// tonekit X-Toon look, exported by `tonekit export` from renderer/shaders/{src}.",
        "// Every uniform is listed with its value and meaning in look.json. Writes",
        "// premultiplied linear RGBA; output.frag turns that into the displayed sRGB frame.",
    ),
    "depth": (
        "// tonekit depth pre-pass (alpha front), exported from renderer/shaders/{src}: the",
        "// look's vertex positions, no colour; then look.* draws at the stored depth (LEQUAL).",
    ),
    "aov": (
        "// tonekit AOV pass (for the outline), exported from renderer/shaders/{src}: three",
        "// float targets, (x, D, alpha, coverage), (view normal, depth), (u, v); cleared to 0,",
        "// depth test LESS, no blending. Uniforms as look.frag's (and u_view).",
    ),
    "output": (
        "// tonekit output pass, exported from renderer/shaders/{src}: reads the look's",
        "// premultiplied linear colour (u_color, same size as the frame; with an outline also",
        "// the AOV targets u_aov_a, u_aov_b), writes straight sRGB. Draw 3 vertices with no",
        "// vertex buffer (the triangle comes from gl_VertexID). Uniforms: look.json plan.",
    ),
    "shadow": (
        "// tonekit shadow pass, exported from renderer/shaders/{src}: the casters' vertex",
        "// positions into a light's shadow map (depth only; u_view_proj: the view's element",
        "// of u_shadow_matrices, look.json plan). The look programs sample the map.",
    ),
}


def _dialect(text: str, dialect: str, header: tuple[str, ...]) -> str:
    lines = text.splitlines()
    assert lines[0].startswith("#version"), lines[0]
    out = [DIALECTS[dialect], *header]
    if dialect == "es300":
        out.extend(_ES_PRECISION)
    return "\n".join(out + lines[1:]) + "\n"


def program_sources(plan: Plan, dialect: str, *, file_of=None) -> dict[str, str]:
    """``{exported file name: GLSL}`` for every program of a render plan (one per program
    name: ``look``, ``output`` and, as the look needs them, ``depth``, ``aov`` and
    ``shadow``; a scene's ``<pass>.<part>``), in ``dialect`` (a key of :data:`DIALECTS`).
    ``file_of(program)``: its file stem (default: its name).

    Examples
    --------
    >>> from tonekit.renderer import Look
    >>> from tonekit.renderer.plan import render_plan
    >>> src = program_sources(render_plan(Look(), aovs=False, export=True), "es300")
    >>> sorted(src)
    ['look.frag', 'look.vert', 'output.frag', 'output.vert']
    >>> src["look.frag"].splitlines()[0], "#include" in src["look.frag"]
    ('#version 300 es', False)
    """
    if dialect not in DIALECTS:
        raise ValueError(f"dialect: expected one of {', '.join(DIALECTS)}, got {dialect!r}")
    out = {}
    for name, draw in plan.programs().items():
        stem = file_of(name) if file_of is not None else name
        for stage, src in (("vert", draw.vertex), ("frag", draw.fragment)):
            text = preprocess(src, defines=dict(draw.defines)).text
            header = tuple(line.format(src=src) for line in _HEADER[name.partition(".")[0]])
            out[f"{stem}.{stage}"] = _dialect(text, dialect, header)
    return out


def write_glsl(scene, dest) -> None:
    """The plain GLSL target: the common files and ``glsl/<dialect>/`` for each dialect."""
    content = scene if isinstance(scene, Content) else content_of(scene)
    write_common(content, dest, readme=readme_text("glsl", content))
    write_shaders(content, dest, DIALECTS)


def write_shaders(scene, dest, dialects) -> None:
    """``glsl/<dialect>/<program>.{vert,frag}`` for every program of the export's plan."""
    content = scene if isinstance(scene, Content) else content_of(scene)
    for dialect in dialects:
        sources = program_sources(
            content.plan, dialect, file_of=lambda name: program_file(content, name)
        )
        for name, text in sources.items():
            program, stage = name.rsplit(".", 1)
            path = dest / PROGRAM_PATH.format(dialect=dialect, program=program, stage=stage)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
