"""The memory budget: estimate the bytes of a piece of work before allocating it.

Textures and renders are sized by the user (``--frames``, ``--size``, a preset's
``shape``), and a typo such as ``--frames 100000`` would otherwise grow until the
machine kills the process. Callers estimate first and refuse with the estimate
and the option that raises the budget::

    from tonekit import budget
    need = budget.texture_bytes((h, w), frames=frames)
    budget.check_memory(need, what=f"texture noise {budget.describe((h, w), frames=frames)}")

The budget is, in order: an explicit value (``--max-memory``), the environment
variable ``TONEKIT_MAX_MEMORY``, else :data:`DEFAULT_MAX_MEMORY` (8 GiB: a third
of a 24 GB machine, leaving room for the working copies the estimate does not
count and for everything else running).

Sizes are written like ``8G``, ``512M``, ``2GiB``, ``1.5 GB`` or a plain number of
bytes (``1e9``, ``4096``). Every unit is binary (K = 1024, M = 1024**2, ...,
with or without ``i`` and ``B``), as in Docker's ``--memory`` and Java's ``-Xmx``:
memory is counted in binary units, and one rule is easier to remember than two.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Sequence

import numpy as np

from tonekit import renderer
from tonekit.errors import BudgetError

__all__ = [
    "DEFAULT_MAX_MEMORY",
    "ENV_VAR",
    "BudgetError",
    "check_memory",
    "describe",
    "format_bytes",
    "max_memory",
    "parse_bytes",
    "passes_bytes",
    "render_bytes",
    "texture_bytes",
]

#: Default budget in bytes (8 GiB): fits a 24 GB machine with room to spare.
DEFAULT_MAX_MEMORY = 8 * 1024**3
#: Environment variable that sets the budget when no explicit value is given.
ENV_VAR = "TONEKIT_MAX_MEMORY"

_UNITS = {"": 0, "k": 1, "m": 2, "g": 3, "t": 4, "p": 5}
_SIZE_RE = re.compile(
    r"^\s*(?P<num>[0-9]*\.?[0-9]+(?:e[+-]?[0-9]+)?)\s*(?P<unit>[kmgtp]?)(?:i?b)?\s*$"
)


def parse_bytes(text: str | int, *, option: str = "--max-memory") -> int:
    """Parse a size such as ``"8G"``, ``"512M"``, ``"2GiB"`` or ``"1e9"`` into bytes.

    Units are binary (K = 1024, see the module docstring); a bare number is bytes.
    A positive int passes through. Anything else, zero and negative sizes raise
    :class:`BudgetError` naming ``option``.

    Examples
    --------
    >>> parse_bytes("8G") == 8 * 1024**3, parse_bytes("512M"), parse_bytes("1e9")
    (True, 536870912, 1000000000)
    >>> parse_bytes("2GiB") == parse_bytes("2 gb") == 2 * 1024**3
    True
    >>> parse_bytes("lots")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    tonekit.errors.BudgetError: --max-memory: expected a size such as 8G, ..., got 'lots'
    """
    if isinstance(text, int) and not isinstance(text, bool):
        value = float(text)
    elif isinstance(text, str):
        m = _SIZE_RE.match(text.lower())
        if m is None:
            raise BudgetError(
                f"{option}: expected a size such as 8G, 512M, 2GiB or a number of bytes, "
                f"got {text!r}"
            )
        value = float(m.group("num")) * 1024 ** _UNITS[m.group("unit")]
    else:
        raise BudgetError(
            f"{option}: expected a size such as 8G, 512M, 2GiB or a number of bytes, got {text!r}"
        )
    if not math.isfinite(value) or value < 1:
        raise BudgetError(f"{option}: expected a size of at least 1 byte, got {text!r}")
    return int(value)


def max_memory(value: int | str | None = None) -> int:
    """The budget in bytes: ``value`` if given, else ``$TONEKIT_MAX_MEMORY``, else the default.

    Examples
    --------
    >>> max_memory("512M")
    536870912
    >>> import os; os.environ.pop(ENV_VAR, None) and None
    >>> max_memory() == DEFAULT_MAX_MEMORY
    True
    """
    if value is not None:
        return parse_bytes(value, option="--max-memory")
    env = os.environ.get(ENV_VAR)
    if env is not None and env.strip():
        return parse_bytes(env, option=ENV_VAR)
    return DEFAULT_MAX_MEMORY


def _positive_int(value, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        if isinstance(value, np.integer) and value >= 1:
            return int(value)
        raise BudgetError(f"{name}: expected an integer >= 1, got {value!r}")
    return value


def _shape(shape) -> tuple[int, int]:
    if not isinstance(shape, Sequence) or isinstance(shape, str) or len(shape) != 2:
        raise BudgetError(f"shape: expected (height, width), got {shape!r}")
    return _positive_int(shape[0], "shape"), _positive_int(shape[1], "shape")


def texture_bytes(
    shape, *, frames: int | None = None, channels: int = 4, levels: int | None = None
) -> int:
    """Bytes of a float32 texture array: ``frames x levels x H x W x channels x 4``.

    ``shape`` is ``(H, W)``; ``frames`` (animated textures) and ``levels`` (TAM levels)
    default to 1. This is the size of the result; generators and writers hold a few
    working copies on the way, which is what the default budget's headroom is for.

    Examples
    --------
    >>> texture_bytes((8192, 8192)) / 2**30  # one 8k RGBA float32 texture, GiB
    1.0
    >>> texture_bytes((128, 256), frames=100000) > DEFAULT_MAX_MEMORY
    True
    """
    h, w = _shape(shape)
    f = 1 if frames is None else _positive_int(frames, "frames")
    n = 1 if levels is None else _positive_int(levels, "levels")
    c = _positive_int(channels, "channels")
    return f * n * h * w * c * 4


def render_bytes(size, *, samples: int = 4, frames: int = 1, aovs: bool = True) -> int:
    """Bytes a render of ``size = (width, height)`` needs: GL targets, read-back, kept frames.

    The GL targets and one frame's read-back come from
    :func:`tonekit.renderer.gpu.render_target_bytes` (the renderer's own estimate, so the two
    cannot drift apart); an animation of ``frames`` frames also keeps each colour
    image (RGBA float32) until the sequence is written, and the stacked copy written.

    Examples
    --------
    >>> render_bytes((512, 512)) / 2**20  # MiB
    73.0
    >>> render_bytes((8192, 8192)) > DEFAULT_MAX_MEMORY
    True
    """
    if not isinstance(size, Sequence) or isinstance(size, str) or len(size) != 2:
        raise BudgetError(f"size: expected (width, height), got {size!r}")
    w, h = _positive_int(size[0], "size"), _positive_int(size[1], "size")
    f = _positive_int(frames, "frames")
    try:
        base = renderer.render_target_bytes((w, h), samples=samples, aovs=aovs)
    except renderer.RendererError as exc:
        raise BudgetError(str(exc)) from None
    kept = 0 if f == 1 else 2 * f * w * h * 16
    return base + kept


#: Bytes per pixel shading holds besides the decoded channels and the render: the passes
#: stacked, the world-space normal and position, the :class:`tonekit.renderer.GBuffer`'s copies,
#: the rebuilt positions and the filled depth (measured: a 4096 x 4096, 3-channel EXR
#: shaded at a peak of 3.8 GB, 216 bytes a pixel with the render; this with
#: :func:`render_bytes` is 30 % above it).
SHADE_BYTES_PER_PIXEL = 64


def passes_bytes(size, *, channels: int, aovs: bool = True) -> int:
    """Bytes shading a passes file needs: ``size = (width, height)``, ``channels`` in all
    its parts, from the file's header (:func:`tonekit.io.layers.layer_shapes`).

    The larger of the decoding (the decoder's buffer of a part beside the per-channel
    arrays made from it: twice the channels) and the shading (the channels, kept, with
    :data:`SHADE_BYTES_PER_PIXEL` and the render of the frame, :func:`render_bytes` at
    one sample). A file's size on disk says nothing: a 4096 x 4096 EXR of 32 zero
    channels is 2 MB compressed and 2 GiB decoded (it peaked at 5.6 GB, 5.2 GiB; this says
    5.4 GiB).

    Examples
    --------
    >>> round(passes_bytes((4096, 4096), channels=32) / 2**30, 1)  # GiB
    5.4
    """
    if not isinstance(size, Sequence) or isinstance(size, str) or len(size) != 2:
        raise BudgetError(f"size: expected (width, height), got {size!r}")
    w, h = _positive_int(size[0], "size"), _positive_int(size[1], "size")
    c = _positive_int(channels, "channels")
    decoded = w * h * c * 4
    shading = w * h * SHADE_BYTES_PER_PIXEL + render_bytes((w, h), samples=1, aovs=aovs)
    return max(2 * decoded, decoded + shading)


def format_bytes(n: float) -> str:
    """``n`` bytes in binary units with one decimal: ``'49.2 GiB'``, ``'512.0 MiB'``.

    >>> format_bytes(8 * 1024**3), format_bytes(1536), format_bytes(12)
    ('8.0 GiB', '1.5 KiB', '12 bytes')
    """
    if n < 1024:
        return f"{int(n)} bytes"
    for unit in ("KiB", "MiB", "GiB", "TiB"):
        n /= 1024.0
        if n < 1024 or unit == "TiB":
            return f"{n:.1f} {unit}"
    raise AssertionError("unreachable")  # pragma: no cover


def describe(shape, *, frames: int | None = None, channels: int = 4, levels=None) -> str:
    """The array a :func:`texture_bytes` estimate is for, for messages.

    >>> describe((128, 256), frames=100000)
    '100000 frames x 128 x 256 x 4 float32'
    """
    h, w = _shape(shape)
    parts = []
    if frames is not None:
        parts.append(f"{frames} frames")
    if levels is not None:
        parts.append(f"{levels} levels")
    return " x ".join([*parts, str(h), str(w), str(channels)]) + " float32"


def check_memory(
    nbytes: int, *, what: str, limit: int | str | None = None, option: str | None = "--max-memory"
) -> None:
    """Raise :class:`BudgetError` when ``nbytes`` is over the budget; return None otherwise.

    Parameters
    ----------
    nbytes : the estimate (:func:`texture_bytes`, :func:`render_bytes`, or a sum).
    what : what needs it, leading the message ("texture noise 100000 frames x ...").
    limit : the budget; :func:`max_memory`'s rule when None (a str is parsed).
    option : the CLI option that raises the budget, named in the message (None: only
        the environment variable is named).

    Examples
    --------
    >>> check_memory(texture_bytes((128, 256), frames=100000), limit="8G",  # doctest: +ELLIPSIS
    ...              what="texture noise " + describe((128, 256), frames=100000))
    Traceback (most recent call last):
    ...
    tonekit.errors.BudgetError: texture noise 100000 frames x ... float32 needs 48.8 GiB, over ...
    """
    budget = max_memory(limit)
    if nbytes > budget:
        how = f"{option} or {ENV_VAR}" if option else ENV_VAR
        raise BudgetError(
            f"{what} needs {format_bytes(nbytes)}, over the memory budget of "
            f"{format_bytes(budget)} (raise it with {how})"
        )
