"""Models loaded once per process and file version; shipped models from their binary form."""

from __future__ import annotations

import importlib.util
import os
import threading
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from tonekit.renderer.models import (
    ModelWarning,
    _builtins,
    _loader,
    cache_info,
    clear_cache,
    load_model,
)

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = _builtins.SHIPPED
FIELDS = ("positions", "normals", "indices", "uvs", "colors", "texture", "base_color", "name")
OPTIONS = (
    {},
    {"smooth_normals": False},
    {"crease_angle": 30.0},
    {"crease_angle": 0.0},
    {"up_axis": "z"},
)


@pytest.fixture(autouse=True)
def _fresh_cache():
    clear_cache()
    yield
    clear_cache()


def _build_script():
    spec = importlib.util.spec_from_file_location(
        "build_shipped_models", ROOT / "scripts" / "build_shipped_models.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _same(a, b) -> bool:
    for f in FIELDS:
        x, y = getattr(a, f), getattr(b, f)
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            if x is None or y is None or x.dtype != y.dtype or not np.array_equal(x, y):
                return False
        elif x != y:
            return False
    return True


# --- the shipped models' binary form ----------------------------------------------------------


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_npz_is_what_the_original_gives(name):
    """The .npz bytes are what scripts/build_shipped_models.py writes from the original."""
    build = _build_script()
    assert _builtins.builtin_path(name).read_bytes() == build.npz_bytes(build.shipped_arrays(name))


@pytest.mark.parametrize("name", SHIPPED)
@pytest.mark.parametrize("options", OPTIONS, ids=lambda o: ",".join(map(str, o.items())) or "-")
def test_shipped_model_is_its_original_bit_for_bit(name, options):
    """builtin:NAME from its .npz equals its original file read by trimesh, every array."""
    [shipped] = load_model(f"builtin:{name}", **options)
    clear_cache()
    build = _build_script()
    file_normals = name not in _builtins._IGNORE_FILE_NORMALS
    [original] = _loader.load_file(
        build.SOURCES[name],
        smooth_normals=options.get("smooth_normals", True),
        file_normals=file_normals,
        crease_angle=options.get("crease_angle"),
        default_crease=_builtins._FILE_DEFAULT_CREASE,
    )
    if options.get("up_axis") == "z":
        from tonekit.renderer.models import _to_y_up

        [original] = _to_y_up([original])
    original.name = f"builtin:{name}"
    assert _same(shipped, original)


def test_shipped_models_are_read_without_trimesh(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("a shipped model went through trimesh")

    monkeypatch.setattr(_loader, "read_file", refuse)
    monkeypatch.setattr(_loader, "_read_scene", refuse)
    for name in SHIPPED:
        assert len(load_model(f"builtin:{name}")[0].indices) > 0


def test_shipped_texture_is_limited_like_a_file():
    with pytest.raises(ValueError, match=r"1024x1024.*max_pixels=1000"):
        load_model("builtin:spot", max_pixels=1000)


# --- the cache ------------------------------------------------------------------------------


def test_builtins_load_once_per_options():
    first = load_model("builtin:bunny")
    again = load_model("builtin:bunny")
    assert cache_info()["misses"] == 1 and cache_info()["hits"] == 1
    assert again[0].positions is first[0].positions  # the kept arrays, not a reload
    assert again[0] is not first[0]  # but a Mesh of its own
    flat = load_model("builtin:bunny", smooth_normals=False)
    assert cache_info()["misses"] == 2 and len(flat[0].positions) == 3 * len(flat[0].indices)


def test_kept_model_cannot_be_corrupted():
    [m] = load_model("builtin:spot")
    for field in ("positions", "normals", "indices", "uvs", "texture"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(m, field)[0] = 0
    m.positions = np.zeros_like(m.positions)  # reassigning changes only this Mesh
    m.name = "mine"
    [again] = load_model("builtin:spot")
    assert again.name == "builtin:spot" and np.abs(again.positions).max() > 0.5
    edited = again.positions.copy()  # the documented way to edit
    edited[0] = 1.0


def test_file_models_are_read_only_too(tmp_path):
    path = _quad(tmp_path)
    [m] = load_model(path)
    with pytest.raises(ValueError, match="read-only"):
        m.positions[0] = 0


QUAD = "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"


def _quad(folder: Path, *, z: float = 0.0, colour=(255, 0, 0)) -> Path:
    obj = folder / "quad.obj"
    obj.write_text(QUAD.replace("v 1 1 0", f"v 1 1 {z}") + "usemtl m\nf 1/1 2/2 3/3 4/4\n")
    (folder / "quad.mtl").write_text("newmtl m\nKd 1 1 1\nmap_Kd quad.png\n")
    Image.fromarray(np.full((4, 4, 3), colour, np.uint8)).save(folder / "quad.png")
    return obj


def _bump_mtime(path: Path) -> None:
    st = os.stat(path)
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))


def test_file_model_is_kept_until_it_changes(tmp_path):
    path = _quad(tmp_path)
    [a] = load_model(path)
    [b] = load_model(str(path))  # str or Path: the same file
    assert b.positions is a.positions and cache_info()["hits"] == 1
    _quad(tmp_path, z=0.5)  # same size (one digit for another), new content and time
    _bump_mtime(path)
    [c] = load_model(path)
    assert c.positions[:, 2].max() == pytest.approx(0.5)


def test_file_model_is_kept_under_its_absolute_path(tmp_path, monkeypatch):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    _quad(tmp_path / "a", z=0.25)
    _quad(tmp_path / "b", z=0.75)
    monkeypatch.chdir(tmp_path / "a")
    [a] = load_model("quad.obj")
    monkeypatch.chdir(tmp_path / "b")
    [b] = load_model("quad.obj")
    assert a.positions[:, 2].max() == pytest.approx(0.25)
    assert b.positions[:, 2].max() == pytest.approx(0.75)


@pytest.mark.parametrize("changed", ["quad.mtl", "quad.png"])
def test_a_changed_dependency_is_a_new_version(tmp_path, changed):
    path = _quad(tmp_path)
    [a] = load_model(path)
    assert a.texture[0, 0, :3].tolist() == [1.0, 0.0, 0.0]
    if changed == "quad.png":
        Image.fromarray(np.full((4, 4, 3), (0, 0, 255), np.uint8)).save(tmp_path / "quad.png")
    else:
        (tmp_path / "quad.mtl").write_text("newmtl m\nKd 0 1 0\nmap_Kd quad.png\n")
    _bump_mtime(tmp_path / changed)
    [b] = load_model(path)
    assert cache_info()["misses"] == 2
    if changed == "quad.png":
        assert b.texture[0, 0, :3].tolist() == [0.0, 0.0, 1.0]
    else:
        assert b.base_color == (0.0, 1.0, 0.0, 1.0)


def test_a_deleted_file_is_not_served_from_the_cache(tmp_path):
    path = _quad(tmp_path)
    load_model(path)
    path.unlink()
    with pytest.raises(ValueError, match="not found"):
        load_model(path)


def test_a_load_that_warned_is_not_kept(tmp_path):
    path = _quad(tmp_path)
    (tmp_path / "quad.png").unlink()
    for _ in range(2):  # warns every time, as it did before the cache
        with pytest.warns(ModelWarning, match="quad.png.*not found"):
            [m] = load_model(path)
        assert m.texture is None
    assert cache_info()["entries"] == 0


def test_cache_is_safe_across_threads():
    results, errors = [], []

    def work():
        try:
            for _ in range(5):
                results.append(load_model("builtin:suzanne")[0])
        except Exception as exc:  # collected for the assertion below
            errors.append(exc)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors and len(results) == 20
    assert all(np.array_equal(r.positions, results[0].positions) for r in results)


def test_cache_is_bounded_in_entries_and_bytes(monkeypatch):
    from tonekit.renderer.models import _cache

    monkeypatch.setattr(_cache, "MAX_ENTRIES", 2)
    for name in ("sphere", "torus", "plane"):
        load_model(f"builtin:{name}")
    assert cache_info()["entries"] == 2  # the oldest (sphere) went
    load_model("builtin:torus")
    assert cache_info()["hits"] == 1
    monkeypatch.setattr(_cache, "MAX_BYTES", 1000)  # smaller than any model: none is kept
    clear_cache()
    load_model("builtin:sphere")
    load_model("builtin:sphere")
    assert cache_info() == {"hits": 0, "misses": 2, "entries": 0}
