"""Property-based fuzzing of every reader of user files: images, models, presets.

Random bytes, and mutations (bit flips, truncation, insertions, overwritten
fields, spliced slices) of small valid PNG, EXR, GIF, TIFF, OBJ, PLY, GLB and
TOML files made here, must give a result or one of tonekit's user errors
(:func:`tonekit.errors.user_error_types`), never another exception: an
``IndexError`` or ``struct.error`` escaping a reader is a traceback for the user.

Bounded and deterministic (``derandomize=True``): the same examples on every run,
about 150 per property, the whole file in about ten seconds.
"""

from __future__ import annotations

import functools
import io as bytesio
import os
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from tonekit.renderer.models import load_model

from tonekit import io
from tonekit.errors import user_error_types
from tonekit.presets import preset as preset_module

FUZZ = settings(
    # TONEKIT_FUZZ_EXAMPLES=5000 for a longer hunt; TONEKIT_FUZZ_RANDOM=1 for new examples.
    max_examples=int(os.environ.get("TONEKIT_FUZZ_EXAMPLES", "150")),
    deadline=None,
    derandomize=not os.environ.get("TONEKIT_FUZZ_RANDOM"),
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
USER_ERRORS = user_error_types()


# --- seed files ------------------------------------------------------------------------------


@functools.cache
def _folder() -> Path:
    return Path(tempfile.mkdtemp(prefix="tonekit-fuzz-"))


@functools.cache
def image_seeds() -> dict[str, bytes]:
    rng = np.random.default_rng(0)
    img = rng.random((5, 7, 4)).astype(np.float32)
    frames = rng.random((3, 4, 6, 4)).astype(np.float32)
    out = {}
    for name, write in {
        "a.png": lambda p: io.write_image(p, img),
        "a16.png": lambda p: io.write_image(p, img[..., :3], bit_depth=16),
        "a.exr": lambda p: io.write_image(p, img),
        "a.tif": lambda p: io.write_image(p, img, bit_depth=8),
        "s.gif": lambda p: io.write_frames(p, frames),
        "s.tif": lambda p: io.write_frames(p, frames),
        "s.exr": lambda p: io.write_frames(p, frames),
        "a.jpg": lambda p: io.write_image(p, img[..., :3]),
    }.items():
        path = _folder() / name
        write(path)
        out[name] = path.read_bytes()
    return out


def _png(size=(4, 4)) -> bytes:
    from PIL import Image

    buf = bytesio.BytesIO()
    Image.fromarray(np.full((*size, 3), 200, np.uint8)).save(buf, format="PNG")
    return buf.getvalue()


@functools.cache
def model_seeds() -> dict[str, bytes]:
    box = trimesh.creation.box()
    textured = trimesh.creation.box()
    textured.visual = trimesh.visual.TextureVisuals(
        uv=np.random.default_rng(1).random((len(textured.vertices), 2)),
        image=__import__("PIL.Image", fromlist=["Image"]).open(bytesio.BytesIO(_png())),
    )
    obj = (
        b"mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
        b"vn 0 0 1\nusemtl mat\nf 1/1/1 2/2/1 3/3/1 4/4/1\nf -4 -2 -1\n"
    )
    (_folder() / "m.mtl").write_text("newmtl mat\nKd 1 0.5 0.2\nd 0.9\nmap_Kd t.png\n")
    (_folder() / "t.png").write_bytes(_png())
    return {
        "m.obj": obj,
        "a.ply": box.export(file_type="ply", encoding="ascii"),
        "b.ply": box.export(file_type="ply", encoding="binary"),
        "b.stl": box.export(file_type="stl"),
        "t.glb": textured.export(file_type="glb"),
        "t.gltf": trimesh.Scene(box).export(file_type="gltf")["model.gltf"],
    }


@functools.cache
def preset_seeds() -> dict[str, str]:
    folder = Path(preset_module.__file__).parent / "data"
    return {p.name: p.read_text() for p in sorted(folder.glob("*.toml"))}


# --- mutations ---------------------------------------------------------------------------------


@st.composite
def mutated(draw, seeds: dict[str, bytes]):
    """(file name, bytes): a seed file with a few random mutations applied."""
    name = draw(st.sampled_from(sorted(seeds)))
    data = bytearray(seeds[name])
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["flip", "truncate", "insert", "overwrite", "splice", "int"]))
        pos = draw(st.integers(0, max(len(data) - 1, 0)))
        if kind == "flip" and data:
            data[pos] ^= 1 << draw(st.integers(0, 7))
        elif kind == "truncate":
            del data[pos:]
        elif kind == "insert":
            data[pos:pos] = draw(st.binary(min_size=1, max_size=16))
        elif kind == "overwrite":
            chunk = draw(st.binary(min_size=1, max_size=8))
            data[pos : pos + len(chunk)] = chunk
        elif kind == "splice" and data:
            start = draw(st.integers(0, len(data) - 1))
            data[pos:pos] = data[start : start + draw(st.integers(1, 64))]
        elif kind == "int":  # a length or size field set to an extreme value
            value = draw(st.sampled_from([0, 1, 0x7F, 0xFF, 0x7FFF, 0xFFFF, 0x7FFFFFFF, 2**32 - 1]))
            data[pos : pos + 4] = value.to_bytes(4, draw(st.sampled_from(["little", "big"])))
    return name, bytes(data)


def random_files(names):
    return st.tuples(st.sampled_from(names), st.binary(max_size=512))


def _check(call, path):
    """Run a reader: a result or a user error pass; anything else fails the test."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # warnings are allowed (and one line each)
        try:
            call(path)
        except USER_ERRORS:
            pass
        except Exception as exc:  # noqa: BLE001 - that is the finding
            pytest.fail(f"{call.__name__}({path.name}) raised {type(exc).__name__}: {exc}")


def _write(name: str, data: bytes) -> Path:
    folder = Path(tempfile.mkdtemp(dir=_folder()))
    for extra in ("m.mtl", "t.png"):  # the OBJ's material and texture, as written
        if (_folder() / extra).exists():
            os.link(_folder() / extra, folder / extra)
    path = folder / name
    path.write_bytes(data)
    return path


IMAGE_READERS = (
    io.read_image,
    io.read_frames,
    io.load_tone_texture,
    io.read_channels,
    io.read_layers,
)


# --- the properties ----------------------------------------------------------------------------


@FUZZ
@given(mutated(image_seeds()), st.sampled_from(IMAGE_READERS))
def test_image_readers_on_mutated_files(file, reader):
    _check(reader, _write(*file))


@FUZZ
@given(
    random_files([".png", ".exr", ".gif", ".tif", ".jpg", ".webp"]), st.sampled_from(IMAGE_READERS)
)
def test_image_readers_on_random_bytes(file, reader):
    ext, data = file
    _check(reader, _write("r" + ext, data))


@FUZZ
@given(mutated(model_seeds()))
def test_load_model_on_mutated_files(file):
    _check(load_model, _write(*file))


@FUZZ
@given(random_files([".obj", ".ply", ".stl", ".glb", ".gltf"]))
def test_load_model_on_random_bytes(file):
    ext, data = file
    _check(load_model, _write("r" + ext, data))


def _from_text(path: Path):
    return preset_module.Preset.from_text(path.read_bytes().decode("utf-8", "replace"))


_from_text.__name__ = "Preset.from_text"


@FUZZ
@given(mutated({k: v.encode() for k, v in preset_seeds().items()}))
def test_preset_from_text_on_mutated_presets(file):
    _check(_from_text, _write(*file))


@FUZZ
@given(st.text(max_size=300))
def test_preset_from_text_on_random_text(text):
    _check(_from_text, _write("p.toml", text.encode("utf-8", "surrogatepass")))
