"""GLSL programs: compile errors, the uniform contract, the define-set cache, every variant."""

from __future__ import annotations

import itertools

import pytest
from tonekit.renderer import Look, ShaderError
from tonekit.renderer.look import DETAIL_SOURCES, X_SOURCES
from tonekit.renderer.programs import ProgramCache, UniformSpec, build_program, define_set
from tonekit.renderer.renderer import look_defines, xtoon_uniforms

pytestmark = pytest.mark.gl


@pytest.fixture
def ctx(renderer):
    """The shared renderer's context, made current (other tests create and drop contexts)."""
    with renderer.ctx:
        yield renderer.ctx


VERT = "#version 330 core\nin vec3 p;\nvoid main() { gl_Position = vec4(p, 1.0); }\n"


def test_compile_error_shows_stage_file_and_numbered_lines(ctx):
    files = {
        "v.vert": VERT,
        "f.frag": '#version 330 core\n#include "lib.glsl"\nout vec4 o;\n'
        "void main() { o = helper(); }\n",
        "lib.glsl": "// helpers\nvec4 helper() {\n    return vec3(1.0);\n}\n",
    }
    with pytest.raises(ShaderError) as info:
        build_program(
            ctx, "v.vert", "f.frag", define_set({"A": 1}), UniformSpec(frozenset()), loader=files
        )
    msg = str(info.value)
    assert "fragment_shader" in msg
    assert "lib.glsl:3:" in msg  # the original file and line, not the assembled line
    assert "> 3 |     return vec3(1.0);" in msg.splitlines()  # numbered, marked
    assert "  2 | vec4 helper() {" in msg.splitlines()
    assert "defines: A=1" in msg


def test_required_uniform_missing_or_unused_is_an_error(ctx):
    files = {
        "v.vert": VERT,
        "f.frag": "#version 330 core\nuniform float used;\n"
        "uniform float unused;\nout vec4 o;\nvoid main() { o = vec4(used); }\n",
    }
    with pytest.raises(ShaderError, match=r"lacks required uniform\(s\) \['unused'\]"):
        build_program(
            ctx,
            "v.vert",
            "f.frag",
            frozenset(),
            UniformSpec(frozenset({"used", "unused"})),
            loader=files,
        )
    prog = build_program(
        ctx,
        "v.vert",
        "f.frag",
        frozenset(),
        UniformSpec(frozenset({"used"}), frozenset({"unused"})),
        loader=files,
    )
    try:
        prog.set({"used": 0.5, "unused": 1.0})  # optional and absent: skipped by declaration
        with pytest.raises(ShaderError, match="not declared"):
            prog.set({"used": 0.5, "typo": 1.0})
        with pytest.raises(ShaderError, match=r"required uniform\(s\) \['used'\] not given"):
            prog.set({})
    finally:
        prog.release()
        prog.release()  # idempotent


def test_cache_by_define_set(ctx):
    cache = ProgramCache(ctx)
    try:
        look = Look(x_source="lambert", detail_source="depth")
        d1 = {**look_defines(look, animated=False), "PASS_COLOR": None}
        d2 = dict(reversed(list(d1.items())))
        a = cache.get("xtoon.vert.glsl", "xtoon.frag.glsl", d1, xtoon_uniforms)
        assert cache.get("xtoon.vert.glsl", "xtoon.frag.glsl", d2, xtoon_uniforms) is a
        assert a.key[2] == frozenset(d1.items())
        b = cache.get(
            "xtoon.vert.glsl", "xtoon.frag.glsl", {**d1, "USE_ALPHA": None}, xtoon_uniforms
        )
        assert b is not a and len(cache) == 2
    finally:
        cache.release()
    assert len(cache) == 0


def _variants():
    """Every x source x detail source, plus each feature flag on a few of them."""
    for x, d in itertools.product(X_SOURCES, DETAIL_SOURCES):
        yield Look(x_source=x, detail_source=d), False, "PASS_COLOR"
    extras = [
        dict(shape="sphere"),
        dict(shape="ellipsoid", shape_detail=True),
        dict(shape="smooth"),
        dict(per_vertex=True),
        dict(blend=True),
        dict(per_vertex=True, shape="smooth", blend=True),
        dict(detail_source="highlight", params={"highlight_model": "blinn"}),
    ]
    for kw in extras:
        kw = {"detail_source": "depth", **kw}
        for pass_ in ("PASS_COLOR", "PASS_AOV", "PASS_OIT"):
            yield Look(**kw), False, pass_
        yield Look(**kw), True, "PASS_AOV"


def test_every_variant_compiles_with_its_uniform_contract(ctx):
    """Linking checks that every required uniform is really used by that define set."""
    cache = ProgramCache(ctx)
    try:
        n = 0
        for look, animated, pass_ in _variants():
            defines = {**look_defines(look, animated=animated), pass_: None}
            if pass_ == "PASS_COLOR":
                defines["USE_ALPHA"] = None
            cache.get("xtoon.vert.glsl", "xtoon.frag.glsl", defines, xtoon_uniforms)
            n += 1
        cache.get("xtoon.vert.glsl", "xtoon.frag.glsl", {"PASS_DEPTH": None}, xtoon_uniforms)
        assert len(cache) == n + 1
    finally:
        cache.release()
