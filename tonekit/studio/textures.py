"""Textures in the studio: previews (PNG), downloads (PNG, TAM TIFF) and their QA.

A texture is made by the generator registry (:func:`tonekit.generators.generate`,
:func:`tonekit.generators.make_tam`) after the memory budget (:mod:`tonekit.budget`) says it fits,
and kept in a small cache keyed by the whole request, so the QA of the texture on screen
does not make it again. Previews are encoded in memory (8-bit by :func:`tonekit.io.to_uint`,
the file boundary's rounding rule); downloads are written by :mod:`tonekit.io`, the same
bytes as ``tonekit texture``.

The QA is :func:`~tonekit.analysis.texture_qa.texture_report` and its verdicts. What a
generator *claims* is what holds for it at its defaults (same size and seed): the tone
contract (tone rises along x, values in [0, 1]) where its defaults keep it (an inverse-
lighting texture does not claim a rising tone), and tiling along the axes its ``wrap``
parameter documents, while ``wrap`` is on. A claimed property that fails for the edited
parameters is a warning.
"""

from __future__ import annotations

import math
import re
import tempfile
import threading
from collections import OrderedDict
from pathlib import Path

import numpy as np

from tonekit import budget, generators, io
from tonekit.analysis.texture_qa import TEXTURE_METRICS, texture_report, texture_verdicts
from tonekit.generators import ParameterError

from .errors import too_large
from .inputs import TextureRequest, parameter_error
from .jobs import interruptible

#: Textures kept (the preview on screen, its defaults for the claims, a few recent ones),
#: and the most memory they may hold together: a 256 x 128 preview is 0.5 MiB, a 4 Mpx one
#: 64 MiB (an array larger than the whole allowance is not kept).
CACHE_ENTRIES, CACHE_BYTES = 24, 256 * 1024**2


class _Cache:
    """A thread-safe LRU of arrays by request key, bounded in entries and in bytes."""

    def __init__(self, entries: int, max_bytes: int):
        self._entries = entries
        self._max_bytes = max_bytes
        self._data: OrderedDict[str, np.ndarray] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: str):
        with self._lock:
            value = self._data.get(key)
            if value is not None:
                self._data.move_to_end(key)
            return value

    def put(self, key: str, value: np.ndarray) -> None:
        if value.nbytes > self._max_bytes:
            return
        with self._lock:
            self._data[key] = value
            self._data.move_to_end(key)
            total = sum(v.nbytes for v in self._data.values())
            while len(self._data) > self._entries or total > self._max_bytes:
                _, old = self._data.popitem(last=False)
                total -= old.nbytes


def png_bytes(image: np.ndarray) -> bytes:
    """8-bit RGBA PNG of an ``(H, W, 4)`` float image (fast compression: it is a preview)."""
    return io.png_bytes(image)


def tam_strip(levels: np.ndarray) -> np.ndarray:
    """The levels of a TAM ``(L, H, W, 4)`` side by side in the order x picks them: the
    darkest (x = 0) on the left, the lightest (x = 1, level 0) on the right."""
    return np.concatenate(list(levels[::-1]), axis=1)


def _json_number(v: float):
    """JSON has no NaN or infinity: NaN -> None (not measurable), +-inf -> "inf"/"-inf"."""
    if math.isnan(v):
        return None
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return v


def wrap_axes(gen) -> str:
    """The axes a generator's ``wrap`` parameter says it tiles along (its doc names them:
    "tiles along x and y", "tiles along y"), or "" when it has no such parameter."""
    param = next((p for p in gen.params if p.name == "wrap" and p.kind == "bool"), None)
    if param is None:
        return ""
    axes = set()
    for m in re.finditer(r"along ([xy])(?: and ([xy]))?", param.doc):
        axes.update(a for a in m.groups() if a)
    return "".join(sorted(axes))


class Textures:
    """Make, encode, measure and write textures for the API.

    Parameters
    ----------
    max_memory : the budget (bytes, a size such as ``"8G"``, or None: tonekit's default).
    """

    def __init__(self, *, max_memory=None):
        self.max_memory = max_memory
        self._cache = _Cache(CACHE_ENTRIES, CACHE_BYTES)

    # ------------------------------------------------------------------ making
    def check_budget(self, req: TextureRequest) -> None:
        """413 when the texture would not fit the memory budget (before any work)."""
        levels = req.tam_levels
        try:
            budget.check_memory(
                budget.texture_bytes(req.shape, levels=levels) * (2 if levels else 1),
                what=f"texture {req.generator.name} {budget.describe(req.shape, levels=levels)}",
                limit=self.max_memory,
                option="tonekit studio --max-memory",
            )
        except budget.BudgetError as exc:
            raise too_large("size", str(exc), list(req.size)) from None

    def make(self, req: TextureRequest) -> np.ndarray:
        """The texture ``(H, W, 4)`` (a TAM: ``(L, H, W, 4)``), cached. Runs in a worker."""
        key = req.key()
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        self.check_budget(req)
        try:
            with interruptible():  # pure computation: a client that left stops it
                if req.tam_levels is None:
                    tex = req.generator(req.shape, rng=req.seed, **req.params)
                else:
                    tex = generators.make_tam(
                        req.generator.name,
                        req.shape,
                        levels=req.tam_levels,
                        rng=req.seed,
                        **req.params,
                    )
        except ParameterError as exc:  # a rule across parameters, checked by the generator
            raise parameter_error(exc, sent=req.params) from None
        tex.setflags(write=False)  # shared by the cache: nobody may change it in place
        self._cache.put(key, tex)
        return tex

    def preview(self, req: TextureRequest) -> bytes:
        """PNG of the texture (a TAM: its levels side by side, darkest left)."""
        tex = self.make(req)
        return png_bytes(tam_strip(tex) if req.tam_levels is not None else tex)

    # --------------------------------------------------------------------- QA
    def _measured(self, req: TextureRequest) -> np.ndarray:
        tex = self.make(req)
        return tam_strip(tex) if req.tam_levels is not None else tex

    @staticmethod
    def _tiles(req: TextureRequest) -> str:
        """The axes the texture claims to tile along: its ``wrap`` parameter's, while on."""
        schema = req.generator.tam if req.tam_levels is not None else req.generator
        axes = wrap_axes(schema)
        if not axes:
            return ""
        default = next(p.default for p in schema.params if p.name == "wrap")
        return axes if req.params.get("wrap", default) else ""

    def _verdicts(self, req: TextureRequest):
        measured = self._measured(req)
        with interruptible():
            report = texture_report(measured)
        return report, texture_verdicts(report, tileable=self._tiles(req))

    def claims(self, req: TextureRequest) -> set[str]:
        """The properties the generator claims: those that hold at its defaults (see the
        module docstring), at the request's size, seed and TAM levels."""
        defaults = TextureRequest(req.generator, {}, req.size, req.seed, req.tam_levels)
        _, verdicts = self._verdicts(defaults)
        tiles = self._tiles(req)
        claimed = set()
        for v in verdicts:
            axis = v.claim[-1] if v.claim.startswith("pattern tiles along") else None
            if v.ok and (axis is None or axis in tiles):
                claimed.add(v.claim)
        return claimed

    def report(self, req: TextureRequest) -> dict:
        """The QA of the texture (a TAM: its levels side by side, as x picks them): every
        metric with its unit and meaning, every verdict, and a warning for each claimed
        property that does not hold."""
        report, verdicts = self._verdicts(req)
        claimed = self.claims(req)
        metrics = [
            {"name": k, "value": _json_number(v), "unit": unit, "meaning": meaning}
            for k, v in report.items()
            for unit, meaning in [TEXTURE_METRICS.get(k, ("", ""))]
        ]
        rows = [
            {
                "claim": v.claim,
                "ok": bool(v.ok),
                "evidence": v.evidence,
                "required": bool(v.required),
                "claimed": v.claim in claimed,
            }
            for v in verdicts
        ]
        warnings = [
            f"{r['claim']}: no ({r['evidence']}); it holds at the defaults of {req.generator.name}"
            for r in rows
            if r["claimed"] and not r["ok"]
        ]
        return {
            "generator": req.generator.name,
            "size": list(req.size),
            "tam_levels": req.tam_levels,
            "metrics": metrics,
            "verdicts": rows,
            "warnings": warnings,
        }

    # -------------------------------------------------------------- downloads
    def download(self, req: TextureRequest, *, fmt: str, scratch: Path) -> tuple[bytes, str]:
        """``(bytes, file name)`` of the texture as ``tonekit texture`` writes it: ``png``
        (8-bit sRGB), or ``tam_tiff`` (one subimage a level, lightest first)."""
        tex = self.make(req)
        w, h = req.size
        stem = f"{req.generator.name}_{w}x{h}_seed{req.seed}"
        if fmt == "tam_tiff":
            name = f"{req.generator.name}_tam{req.tam_levels}_{w}x{h}_seed{req.seed}.tif"
        else:
            name = f"{stem}.png"
        with tempfile.TemporaryDirectory(dir=scratch) as folder:
            path = Path(folder) / name
            if fmt == "tam_tiff":
                io.write_tam(path, tex)
            else:
                io.write_image(path, tex)
            return path.read_bytes(), name
