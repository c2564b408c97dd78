"""The tone texture of an export: an X-Toon (x, D) image, or a tonal art map.

An (x, D) texture is ``tone.png`` (an animation's frames stacked top to bottom), sampled
by hand in the shader (``XT_TONE_STRAIGHT``). A tonal art map is ``tam_mip<m>.png``, one
image per level of its drawn mip chain with the layers (layer ``v * L + k``: detail row
``v``, tone level ``k``) stacked top to bottom, for people and engines, and ``tam.bin``, the
map exactly as tonekit's renderer uploads it (premultiplied linear RGBA, half floats, mip
by mip), which the three.js page and the GLSL check upload as it is.

A scene's parts each have their own: the same files with the part's stem,
``tone.<stem>.png``, ``tam.<stem>.bin`` and ``tam.<stem>_mip<m>.png`` (:func:`tone_files`).
"""

from __future__ import annotations

import numpy as np

from tonekit import io
from tonekit.renderer.gpu import premultiplied_linear
from tonekit.renderer.tam import TonalArtMap
from tonekit.renderer.uniforms import ToneShape

TONE_FILE = "tone.png"
TAM_DATA = "tam.bin"


def is_art_map(texture) -> bool:
    return isinstance(texture, TonalArtMap)


def is_animated(texture) -> bool:
    return not is_art_map(texture) and np.ndim(texture) == 4


def tone_shape(texture) -> ToneShape:
    """What the render plan (:func:`tonekit.renderer.plan.render_plan`) needs of the texture."""
    if is_art_map(texture):
        return ToneShape(tam=(texture.levels, texture.rows), tam_size=texture.size)
    return ToneShape(frames=texture.shape[0] if is_animated(texture) else 1)


def _layers(mip: np.ndarray) -> np.ndarray:
    """(V, L, H, W, 4) -> (V * L, H, W, 4): layer v * L + k, as the sampler2DArray holds it."""
    return mip.reshape(-1, *mip.shape[2:])


def tone_files(stem: str = "") -> dict[str, str]:
    """The names of a tone texture's files: ``tone`` (the (x, D) image), ``tam`` (an art
    map's data) and ``mip`` (its mip images, with ``{m}`` for the level); ``stem`` is a
    scene part's (``""``: a one-look export's plain names).

    >>> tone_files()["tone"], tone_files("ground")["mip"].format(m=1)
    ('tone.png', 'tam.ground_mip1.png')
    """
    if not stem:
        return {"tone": TONE_FILE, "tam": TAM_DATA, "mip": "tam_mip{m}.png"}
    return {"tone": f"tone.{stem}.png", "tam": f"tam.{stem}.bin", "mip": f"tam.{stem}_mip{{m}}.png"}


def tone_entry(texture, stem: str = "") -> dict:
    """The ``tone`` entry of look.json: the files (:func:`tone_files` of ``stem``) and
    their conventions."""
    files = tone_files(stem)
    if is_art_map(texture):
        mips, offset = [], 0
        for m, mip in enumerate(texture.mips):
            layers = _layers(mip)
            nbytes = layers.size * 2
            mips.append({
                "file": files["mip"].format(m=m),
                "width": int(layers.shape[2]),
                "height": int(layers.shape[1]),
                "offset": offset,
                "bytes": nbytes,
            })  # fmt: skip
            offset += nbytes
        w, h = texture.size
        return {
            "kind": "art_map",
            "levels": texture.levels,
            "rows": texture.rows,
            "layers": texture.levels * texture.rows,
            "width": w,
            "height": h,
            "mips": mips,
            "data": files["tam"],
            "layout": "a sampler2DArray: layer v * levels + k is tone level k (lightest "
            "first) of detail row v (row 0 = full detail); each tam_mip<m>.png holds mip "
            "level m of every layer, stacked top to bottom in layer order. The mip chain is "
            "drawn (strokes keep their width in pixels): upload it, do not generate it",
            "color_space": "PNG: sRGB, straight alpha. tam.bin: linear, premultiplied",
            "data_format": "tam.bin: RGBA float16 little-endian, mip 0 first, layer by layer, "
            "rows top to bottom (row 0 first); each mip at its offset",
            "upload": "row 0 first (flipY false), every drawn mip level (MAX_LEVEL = mips - "
            "1), LINEAR_MIPMAP_LINEAR, repeat in both axes",
        }
    frames = texture.shape[0] if is_animated(texture) else 1
    h, w = texture.shape[-3], texture.shape[-2]
    return {
        "kind": "xtoon",
        "file": files["tone"],
        "width": int(w),
        "height": int(h),
        "frames": int(frames),
        "layout": "x runs across (column 0: x = 0, the darkest tone), detail runs down: row 0 "
        "is full detail D = 1, the last row D = 0; an animation's frames are stacked top "
        "to bottom in the one image (frame 0 first)",
        "color_space": "sRGB (decode to linear before filtering: an sRGB texture format)",
        "alpha": "straight",
        "upload": "row 0 first (flipY false), no mipmaps, clamp to edge; the shader filters "
        "it by hand (texelFetch), bilinearly between texel centres on premultiplied colour",
    }


def write_tone(texture, dest, stem: str = "") -> None:
    """Write the texture's files (see :func:`tone_entry`) into ``dest``."""
    files = tone_files(stem)
    if not is_art_map(texture):
        image = texture.reshape(-1, *texture.shape[-2:]) if is_animated(texture) else texture
        io.write_image(dest / files["tone"], image)
        return
    with open(dest / files["tam"], "wb") as f:
        for m, mip in enumerate(texture.mips):
            layers = _layers(mip)
            io.write_image(dest / files["mip"].format(m=m), layers.reshape(-1, *layers.shape[2:]))
            f.write(premultiplied_linear(layers).astype("<f2").tobytes())
