"""GPU resources (no leaks over 1000 renders, idempotent release) and input validation."""

from __future__ import annotations

import os

import moderngl
import numpy as np
import pytest
from renderer_helpers import quad, solid_tone, uv_sphere
from tonekit.renderer import Camera, Light, Look, Renderer, RendererError
from tonekit.renderer.errors import EGL_PACKAGES

pytestmark = pytest.mark.gl


def rss_bytes() -> int:
    with open(f"/proc/{os.getpid()}/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_thousand_renders_no_growth():
    """Same inputs 1000 times at 16x16: no new GL objects, no memory growth."""
    mesh = uv_sphere(16, 8)
    tone = solid_tone((0.5, 0.5, 0.5, 0.7), (8, 8))
    look = Look(detail_source="depth", alpha="front", outline=True)
    with Renderer(size=(16, 16)) as r:
        for _ in range(20):  # warm up: programs, targets, allocator pools
            r.render(mesh, tone, look=look)
        objects = r.live_objects()
        rss = rss_bytes()
        for _ in range(1000):
            r.render(mesh, tone, look=look)
        assert r.live_objects() == objects
        growth = rss_bytes() - rss
    assert growth < 8 * 2**20, f"RSS grew by {growth / 2**20:.1f} MiB over 1000 renders"


def test_new_inputs_each_render_stay_bounded():
    """Fresh meshes / textures every render: the LRU releases the old uploads."""
    with Renderer(size=(16, 16), mesh_cache=4, texture_cache=2) as r:
        for i in range(40):
            r.render(quad(0.0, half=0.5 + 0.01 * i), solid_tone((1, 1, 1, 1), (2, 2)))
        live = r.live_objects()
        assert live["buffer"] == 4 * 5  # positions, normals, uvs, colours, indices per mesh
        r.clear_cache()
        assert "buffer" not in r.live_objects()


def test_release_is_idempotent_and_frees_everything():
    r = Renderer(size=(8, 8))
    r.render(quad(), solid_tone((1, 1, 1, 1)), look=Look(alpha="layered", outline=True))
    r.release()
    r.release()
    assert r.live_objects() == {"program": 0}
    with pytest.raises(RendererError, match="released"):
        r.render(quad(), solid_tone((1, 1, 1, 1)))


def test_cache_follows_identity_and_reassignment(renderer):
    mesh = quad(0.0, half=1.5)
    cam = Camera(eye=(0, 0, 2), target=(0, 0, 0))
    tone = solid_tone((1, 1, 1, 1))
    renderer.render(mesh, tone, camera=cam)
    before = renderer.live_objects()
    renderer.render(mesh, tone, camera=cam)
    assert renderer.live_objects() == before  # nothing re-uploaded
    mesh.normals = np.tile(np.float32([0, 0, -1]), (len(mesh.positions), 1))
    f = renderer.render(mesh, tone, camera=cam, lights=[Light.directional((0, 0, 1))])
    assert f.aovs["x"].max() == 0.0  # the reassigned normals were uploaded


def test_a_new_mesh_over_the_same_arrays_is_not_uploaded_again():
    """The model cache gives every load a new Mesh over the same read-only arrays (a studio
    request loads its model again): the GPU upload is the arrays', so it is reused."""
    import dataclasses

    from tonekit.renderer.models import load_model

    tone = solid_tone((1, 1, 1, 1))
    with Renderer(size=(16, 16)) as renderer:  # its own cache: no eviction of others' uploads
        first = load_model("builtin:bunny")
        renderer.render(first, tone)
        before = renderer.live_objects()
        again = load_model("builtin:bunny")
        assert again[0] is not first[0]
        renderer.render(again, tone)
        assert renderer.live_objects() == before  # nothing re-uploaded
        moved = dataclasses.replace(again[0], positions=again[0].positions + np.float32(0.5))
        renderer.render([moved], tone)
        assert renderer.live_objects()["buffer"] == before["buffer"] + 5  # new arrays: uploaded


def test_no_egl_names_the_packages(monkeypatch):
    def fail(**kwargs):
        raise Exception("requested backend egl not found")  # what glcontext raises

    monkeypatch.setattr(moderngl, "create_context", fail)
    with pytest.raises(RendererError) as info:
        Renderer(size=(8, 8))
    assert EGL_PACKAGES in str(info.value)
    assert "libegl1 libegl-mesa0 libgl1-mesa-dri" in str(info.value)


@pytest.mark.parametrize(
    ("tone", "match"),
    [
        (np.zeros((4, 4, 3), np.float32), r"\(H, W, 4\)"),
        (np.zeros((4, 4, 4), np.uint8), "float"),
        (np.full((4, 4, 4), 1.5, np.float32), r"in \[0, 1\]"),
        (np.full((4, 4, 4), np.nan, np.float32), "NaN"),
        ([[0, 0, 0, 1]], "NumPy array"),
    ],
)
def test_bad_tone_texture(renderer, tone, match):
    with pytest.raises(RendererError, match=match):
        renderer.render(quad(), tone)


def test_bad_render_arguments(renderer):
    tone = solid_tone((1, 1, 1, 1))
    with pytest.raises(RendererError, match="model must be a Mesh"):
        renderer.render([], tone)
    with pytest.raises(RendererError, match="lambert_sum"):
        renderer.render(
            quad(),
            tone,
            look=Look(x_source="lambert_sum"),
            lights=[Light.directional((0, 0, 1))] * 17,
        )
    with pytest.raises(RendererError, match="time must be finite"):
        renderer.render(quad(), tone, time=float("inf"))
    with pytest.raises(RendererError, match="lights must be"):
        renderer.render(quad(), tone, lights=[])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(eye=(0, 0, 0), target=(0, 0, 0)), "same point"),
        (dict(eye=(0, 0, 1), target=(0, 0, 0), up=(0, 0, 1)), "parallel"),
        (dict(fov=0), r"camera fov: expected a value in \(0, 179\], got 0"),
        (dict(near=2, far=1), "must be > near"),
        (dict(eye=(0, "a", 1)), "3 finite numbers|3 numbers"),
    ],
)
def test_camera_validation(kwargs, match):
    with pytest.raises(RendererError, match=match):
        Camera(**kwargs)


def test_renderer_size_validation():
    with pytest.raises(RendererError, match="size must be"):
        Renderer(size=(0, 10))


def test_renderers_coexist(renderer):
    """Each call makes its own context current: creating/releasing others does not matter."""
    mesh, tone = quad(0.0, half=0.7), solid_tone((0.3, 0.6, 0.9, 1))
    ref = renderer.render(mesh, tone).color
    a = Renderer(size=(64, 64))
    b = Renderer(size=(64, 64))
    b.release()
    assert a.render(mesh, tone).color.tobytes() == ref.tobytes()
    assert renderer.render(mesh, tone).color.tobytes() == ref.tobytes()
    a.release()
    assert renderer.render(mesh, tone).color.tobytes() == ref.tobytes()


# --- GL limits and the target estimate ----------------------------------------------------------


def _fake_info(monkeypatch, **limits):
    """Make every context report ``limits`` in ``ctx.info`` (the rest as the driver says)."""
    real = moderngl.Context.info

    def info(ctx):
        return {**real.fget(ctx), **limits}

    monkeypatch.setattr(moderngl.Context, "info", property(info))


def _no_allocation(monkeypatch):
    def fail(self):
        raise AssertionError("render targets were allocated before the limits were checked")

    monkeypatch.setattr(Renderer, "_make_targets", fail)


@pytest.mark.parametrize(
    ("limits", "size", "match"),
    [
        ({"GL_MAX_TEXTURE_SIZE": 256}, (512, 64), r"texture size \(GL_MAX_TEXTURE_SIZE = 256"),
        ({"GL_MAX_RENDERBUFFER_SIZE": 128}, (64, 200), r"GL_MAX_RENDERBUFFER_SIZE = 128"),
        ({"GL_MAX_VIEWPORT_DIMS": (300, 100)}, (64, 120), r"GL_MAX_VIEWPORT_DIMS = 300x100"),
        ({"GL_MAX_FRAMEBUFFER_HEIGHT": 100}, (64, 120), r"GL_MAX_FRAMEBUFFER_HEIGHT = 100"),
    ],
)
def test_size_over_a_gl_limit_is_refused_before_allocating(monkeypatch, limits, size, match):
    _fake_info(monkeypatch, **limits)
    _no_allocation(monkeypatch)
    with pytest.raises(RendererError, match=rf"^size={size[0]}x{size[1]} exceeds .*{match}"):
        Renderer(size=size)


def test_size_within_the_limits_is_accepted(monkeypatch):
    _fake_info(monkeypatch, GL_MAX_TEXTURE_SIZE=64, GL_MAX_VIEWPORT_DIMS=(64, 64))
    with Renderer(size=(64, 64)) as r:
        assert r.size == (64, 64)


def test_allocation_failure_is_a_renderer_error(monkeypatch):
    def incomplete(self):
        raise moderngl.Error("the framebuffer is not complete (INCOMPLETE_ATTACHMENT)")

    monkeypatch.setattr(Renderer, "_make_targets", incomplete)
    with pytest.raises(RendererError, match=r"^size=64x32: the OpenGL driver could not alloc"):
        Renderer(size=(64, 32))


def test_target_estimate_matches_what_the_renderer_allocates():
    """renderer.gpu.gpu_target_bytes (what tonekit.budget counts) == the real targets."""
    from tonekit.renderer.gpu import SINGLE_TARGET_BYTES_PER_PIXEL, gpu_target_bytes

    def allocated(r):
        total = 0
        for kind, obj in r._objs:
            if kind in ("texture", "renderbuffer"):
                w, h = obj.size
                total += w * h * obj.components * 4 * max(getattr(obj, "samples", 0), 1)
        return total

    tone = solid_tone((0.5, 0.5, 0.5, 1.0), (4, 4))
    with Renderer(size=(40, 24)) as r:
        for samples in (4, 1):
            for alpha in ("opaque", "layered"):  # every colour-pass target of the count
                r.render(quad(), tone, look=Look(samples=samples, alpha=alpha))
        # Both sample counts are now allocated; the 1x1 white texture is 16 bytes; the
        # constructor's single-sample targets are made once.
        both = gpu_target_bytes((40, 24), samples=4) + gpu_target_bytes((40, 24), samples=1)
        once = 40 * 24 * SINGLE_TARGET_BYTES_PER_PIXEL
        assert allocated(r) - 16 == both - once
