"""Self-contained GLSL of a look: the renderer's own shader files, includes resolved.

The exported shaders are not a second copy of the X-Toon formulas: they are
``renderer/shaders/xtoon.vert/frag.glsl`` (and the output pass, ``composite.frag.glsl``)
run through the renderer's preprocessor with the look's define set and three export
switches (:data:`EXPORT_DEFINES`). Every ``#ifdef`` branch stays in the text, so a user
can change a define by hand; the ``#version`` line is the target dialect's, and GLSL ES
gets the precision statements it requires.
"""

from __future__ import annotations

from tonekit.renderer.preprocess import preprocess

#: The dialects: folder name -> #version line.
DIALECTS = {"330": "#version 330 core", "es300": "#version 300 es"}
#: What the exported programs need that tonekit's own do not: meshes with a model matrix,
#: vertex data in glTF's conventions, the tone image as engines load a PNG.
EXPORT_DEFINES = {"XT_MODEL_MATRIX": None, "XT_GLTF_INPUTS": None, "XT_TONE_STRAIGHT": None}
#: GLSL ES has no default float precision in fragment shaders, nor for array samplers.
_ES_PRECISION = (
    "precision highp float;",
    "precision highp int;",
    "precision highp sampler2D;",
    "precision highp sampler2DArray;",
)
#: exported program -> (renderer vertex shader, fragment shader); ``aov`` only for looks
#: with an outline (the output pass finds the lines in its targets).
PROGRAM_FILES = {
    "look": ("xtoon.vert.glsl", "xtoon.frag.glsl"),
    "aov": ("xtoon.vert.glsl", "xtoon.frag.glsl"),
    "output": ("fullscreen.vert.glsl", "composite.frag.glsl"),
}
#: Programs that draw the meshes (and take the export switches).
MESH_PROGRAMS = ("look", "aov")

_HEADER = {
    "look": (
        "// tonekit X-Toon look, exported by `tonekit export` from renderer/shaders/{src}.",
        "// Every uniform is listed with its value and meaning in look.json. Writes",
        "// premultiplied linear RGBA; output.frag turns that into the displayed sRGB frame.",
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
        "// vertex buffer (the triangle comes from gl_VertexID). Uniforms: look.json output.",
    ),
}


def _dialect(text: str, dialect: str, header: tuple[str, ...]) -> str:
    lines = text.splitlines()
    assert lines[0].startswith("#version"), lines[0]
    out = [DIALECTS[dialect], *header]
    if dialect == "es300":
        out.extend(_ES_PRECISION)
    return "\n".join(out + lines[1:]) + "\n"


def program_sources(programs: dict[str, dict], dialect: str) -> dict[str, str]:
    """``{exported file name: GLSL}`` for the programs of a look, ``{"look": defines,
    "output": defines[, "aov": defines]}`` (see :func:`tonekit.export.bundle.program_defines`),
    in ``dialect`` (a key of :data:`DIALECTS`).

    Examples
    --------
    >>> src = program_sources({"look": {"X_SOURCE_LAMBERT": None, "D_SOURCE_CONSTANT": None,
    ...                        "XT_KEY_LIGHT": None, "PASS_COLOR": None}, "output": {}}, "es300")
    >>> sorted(src)
    ['look.frag', 'look.vert', 'output.frag', 'output.vert']
    >>> src["look.frag"].splitlines()[0], "#include" in src["look.frag"]
    ('#version 300 es', False)
    """
    if dialect not in DIALECTS:
        raise ValueError(f"dialect: expected one of {', '.join(DIALECTS)}, got {dialect!r}")
    out = {}
    for kind, defines in programs.items():
        if kind in MESH_PROGRAMS:
            defines = {**defines, **EXPORT_DEFINES}
        for stage, src in zip(("vert", "frag"), PROGRAM_FILES[kind], strict=True):
            text = preprocess(src, defines=defines).text
            header = tuple(line.format(src=src) for line in _HEADER[kind])
            out[f"{kind}.{stage}"] = _dialect(text, dialect, header)
    return out


def write_glsl(scene, dest) -> None:
    """The plain GLSL target: the common files and ``glsl/<dialect>/`` for each dialect."""
    from .bundle import readme_text, write_common

    write_common(scene, dest, readme=readme_text("glsl", scene))
    write_shaders(scene, dest, DIALECTS)


def write_shaders(scene, dest, dialects) -> None:
    """``glsl/<dialect>/{look,output[,aov]}.{vert,frag}`` for the scene's look."""
    from .bundle import program_defines

    for dialect in dialects:
        folder = dest / "glsl" / dialect
        folder.mkdir(parents=True)
        for name, text in program_sources(program_defines(scene), dialect).items():
            (folder / name).write_text(text)
