"""The memory budget covers what a file makes tonekit allocate: pass EXRs and model buffers.

Issue 18, section 3: a 4096 x 4096, 32-channel EXR of 1.1 MB peaked at 6.4 GB in ``shade``
under ``TONEKIT_MAX_MEMORY=256M``, and a glTF declaring a 1 GB buffer peaked at 1.13 GB.
Both are now estimated from the file's header (EXR) or its JSON and sizes (glTF) and
refused with the budget error before anything is decoded.
"""

from __future__ import annotations

import json
import struct

import numpy as np
import OpenImageIO as oiio
import pytest
from click.testing import CliRunner

from tonekit.cli import cli
from tonekit.errors import BudgetError

GIB = 1_000_000_000


def many_channel_exr(path, n: int, channels: int) -> None:
    """An ``n x n`` EXR of ``channels`` float channels, zip-compressed, written in bands so
    that the test itself never holds the image."""
    names = ["N.X", "N.Y", "N.Z"] + [f"extra{i}.V" for i in range(channels - 3)]
    spec = oiio.ImageSpec(n, n, channels, oiio.FLOAT)
    spec.channelnames = tuple(names)
    spec.attribute("compression", "zip")
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), spec)
    band = np.zeros((32, n, channels), np.float32)
    band[..., 2] = 1.0
    for y in range(0, n, 32):
        assert out.write_scanlines(y, y + 32, 0, band)
    out.close()


@pytest.fixture
def no_decode(monkeypatch):
    """Fail the test if a pixel of a layered file is decoded."""

    def refuse(*args, **kwargs):
        raise AssertionError("the passes were decoded before the budget was checked")

    monkeypatch.setattr("tonekit.io.layers._read_current", refuse)


def test_shade_refuses_passes_over_the_budget_from_the_header(tmp_path, monkeypatch, no_decode):
    exr = tmp_path / "big32.exr"
    many_channel_exr(exr, 1024, 32)
    assert exr.stat().st_size < 2_000_000  # small on disk, 128 MiB decoded
    monkeypatch.setenv("TONEKIT_MAX_MEMORY", "64M")
    res = CliRunner().invoke(cli, ["shade", str(exr), "-o", str(tmp_path / "x.png"),
                                   "--channel", "normal=N.X,N.Y,N.Z", "--eye", "0,0,5",
                                   "--target", "0,0,0", "--fov", "40"])  # fmt: skip
    assert res.exit_code == 1, res.output
    line = res.output.strip()
    assert len(line.splitlines()) == 1 and "Traceback" not in line
    assert str(exr) in line and "1024x1024" in line and "32 channels" in line
    assert "over the memory budget of 64.0 MiB" in line and "TONEKIT_MAX_MEMORY" in line
    assert not (tmp_path / "x.png").exists()


def test_read_passes_takes_the_budget(tmp_path, no_decode):
    from tonekit.passes import read_passes

    exr = tmp_path / "p.exr"
    many_channel_exr(exr, 256, 8)
    with pytest.raises(BudgetError, match=r"passes .*p\.exr. \(256x256, 8 channels\) needs"):
        read_passes(exr, channels=("normal=N.X,N.Y,N.Z",), max_memory="4M")


def test_passes_within_the_budget_are_read(tmp_path):
    from tonekit.passes import read_passes

    exr = tmp_path / "p.exr"
    many_channel_exr(exr, 64, 5)
    p = read_passes(exr, channels=("normal=N.X,N.Y,N.Z",), max_memory="64M")
    assert p.arrays["normal"].shape == (64, 64, 3)


# ------------------------------------------------------------------------------- glTF
TRIANGLE = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32).tobytes()
INDICES = np.array([0, 1, 2], np.uint16).tobytes() + b"\0\0"


def _doc(buffer: dict) -> dict:
    return {
        "asset": {"version": "2.0"},
        "buffers": [buffer],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6},
        ],
        "accessors": [
            {
                "bufferView": 0,
                "componentType": 5126,
                "count": 3,
                "type": "VEC3",
                "min": [0, 0, 0],
                "max": [1, 1, 0],
            },
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
        ],  # fmt: skip
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    }


def gltf_with_big_bin(folder, size=GIB):
    """A .gltf whose buffer is a (sparse) .bin file of ``size`` bytes."""
    with open(folder / "big.bin", "wb") as f:
        f.write(TRIANGLE + INDICES)
        f.truncate(size)
    path = folder / "big.gltf"
    path.write_text(json.dumps(_doc({"byteLength": size, "uri": "big.bin"})))
    return path


def glb_with_big_bin(folder, size=GIB):
    """A .glb whose BIN chunk is ``size`` bytes (a sparse file)."""
    js = json.dumps(_doc({"byteLength": size})).encode()
    js += b" " * (-len(js) % 4)
    path = folder / "big.glb"
    total = 12 + 8 + len(js) + 8 + size
    with open(path, "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, total))
        f.write(struct.pack("<II", len(js), 0x4E4F534A) + js)
        f.write(struct.pack("<II", size, 0x004E4942) + TRIANGLE + INDICES)
        f.truncate(total)
    return path


def gltf_declaring_big_data_uri(folder):
    import base64

    data = "data:application/octet-stream;base64," + base64.b64encode(TRIANGLE + INDICES).decode()
    path = folder / "liar.gltf"
    path.write_text(json.dumps(_doc({"byteLength": GIB, "uri": data})))
    return path


@pytest.fixture
def no_parse(monkeypatch):
    import trimesh

    def refuse(*args, **kwargs):
        raise AssertionError("the model was parsed before the budget was checked")

    monkeypatch.setattr(trimesh, "load_scene", refuse)
    monkeypatch.setattr(trimesh, "load", refuse)


@pytest.mark.parametrize("make", [gltf_with_big_bin, glb_with_big_bin, gltf_declaring_big_data_uri])
def test_render_refuses_a_model_whose_buffers_are_over_the_budget(tmp_path, monkeypatch, make,
                                                                  no_parse):  # fmt: skip
    model = make(tmp_path)
    monkeypatch.setenv("TONEKIT_MAX_MEMORY", "256M")
    res = CliRunner().invoke(cli, ["render", str(model), "-o", str(tmp_path / "r.png"),
                                   "--size", "32x32"])  # fmt: skip
    assert res.exit_code == 1, res.output
    line = res.output.strip()
    assert len(line.splitlines()) == 1 and "Traceback" not in line
    assert str(model) in line and "over the memory budget of 256.0 MiB" in line, line
    assert not (tmp_path / "r.png").exists()


def test_the_model_budget_is_the_renderers_callback(tmp_path, no_parse):
    from tonekit.renderer import load_model

    seen = []

    def check(nbytes, what):
        seen.append((nbytes, what))
        raise BudgetError(what)

    model = glb_with_big_bin(tmp_path)
    with pytest.raises(BudgetError):
        load_model(str(model), check_memory=check)
    assert seen[0][0] >= GIB and "big.glb" in seen[0][1]


def test_a_model_within_the_budget_loads(tmp_path, monkeypatch):
    from tonekit.renderer import load_model

    model = gltf_with_big_bin(tmp_path, size=64)
    seen = []
    [mesh] = load_model(str(model), check_memory=lambda n, what: seen.append(n))
    assert mesh.positions.shape == (3, 3) and 64 <= seen[0] < 10_000
    monkeypatch.setenv("TONEKIT_MAX_MEMORY", "256M")
    res = CliRunner().invoke(cli, ["render", str(model), "-o", str(tmp_path / "r.png"),
                                   "--size", "32x32"])  # fmt: skip
    assert res.exit_code == 0, res.output
