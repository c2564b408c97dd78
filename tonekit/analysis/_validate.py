"""Input checks shared by every analysis function.

Messages follow the project pattern: they name the parameter, echo what was
received and say what was expected, so the CLI can show them as one line.
"""

from __future__ import annotations

import contextlib
import contextvars
import numbers

import cv2
import numpy as np

from tonekit.errors import TonekitError


class AnalysisError(TonekitError):
    """An analysis input has the wrong shape, type or values."""


def _describe(value) -> str:
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape} and dtype {value.dtype}"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def as_array(value, name: str) -> np.ndarray:
    """Return ``value`` as a float32 array, rejecting non-numeric input."""
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as exc:  # ragged lists and the like
        raise AnalysisError(f"{name}: expected a numeric array, got {_describe(value)}") from exc
    if arr.dtype == bool:
        arr = arr.astype(np.float32)
    if not (np.issubdtype(arr.dtype, np.number)) or np.iscomplexobj(arr):
        raise AnalysisError(f"{name}: expected a real numeric array, got {_describe(value)}")
    if arr.size == 0:
        raise AnalysisError(f"{name}: expected a non-empty array, got shape {arr.shape}")
    return arr.astype(np.float32, copy=False)


# Set while a report passes arrays it has already checked between metric
# functions, so that each 1-Mpixel array is scanned for NaN once, not per call.
_INPUTS_CHECKED = contextvars.ContextVar("tonekit_analysis_inputs_checked", default=False)


@contextlib.contextmanager
def inputs_checked():
    """Within this block, skip the NaN/inf scan (shapes and masks are still checked).

    For reports that validated their inputs once and then call several metrics.
    """
    token = _INPUTS_CHECKED.set(True)
    try:
        yield
    finally:
        _INPUTS_CHECKED.reset(token)


def _fast_sum(arr: np.ndarray) -> float:
    """Sum of every element; NaN or infinite if any element is (or on overflow)."""
    if arr.dtype in (np.float32, np.float64) and (
        arr.ndim == 2 or (arr.ndim == 3 and arr.shape[2] <= 4)
    ):
        # cv2 sums each channel in double with SIMD: about 2x faster than NumPy's
        # pairwise float32 sum, and it cannot overflow for float32 data.
        return float(sum(cv2.sumElems(arr)))
    with np.errstate(over="ignore", invalid="ignore"):
        return float(arr.sum())


def check_finite(arr: np.ndarray, name: str) -> np.ndarray:
    """Raise if ``arr`` holds NaN or infinity, saying how many and where the first is."""
    if _INPUTS_CHECKED.get():
        return arr
    return scan_finite(arr, name)


def scan_finite(arr: np.ndarray, name: str) -> np.ndarray:
    """:func:`check_finite`, even inside :func:`inputs_checked` (for a deferred check)."""
    # A sum is finite when every term is (barring overflow, which falls through
    # to the exact check): 4x cheaper than isfinite on a large image.
    if np.isfinite(_fast_sum(arr)):
        return arr
    finite = np.isfinite(arr)
    if not finite.all():
        bad = np.argwhere(~finite)
        first = tuple(int(i) for i in bad[0])
        raise AnalysisError(
            f"{name}: expected finite values, got {len(bad)} NaN/inf value(s), first at "
            f"index {first} (value {arr[first]})"
        )
    return arr


def as_image(image, name: str = "image", *, allow_2d: bool = True) -> np.ndarray:
    """Validate an ``(H, W)`` or ``(H, W, C)`` image and return it as float32.

    Values are not range-checked: AOVs such as depth are not in [0, 1].
    """
    arr = as_array(image, name)
    if arr.ndim == 3 and not 1 <= arr.shape[2] <= 4:
        raise AnalysisError(
            f"{name}: expected (H, W) or (H, W, C) with C in 1..4, got shape {arr.shape}"
        )
    if arr.ndim not in ((2, 3) if allow_2d else (3,)):
        want = "(H, W) or (H, W, C)" if allow_2d else "(H, W, C)"
        hint = " (a frame sequence? use the sequence functions)" if arr.ndim == 4 else ""
        raise AnalysisError(f"{name}: expected {want}, got shape {arr.shape}{hint}")
    return check_finite(arr, name)


def as_field(values, name: str, shape: tuple[int, int] | None = None) -> np.ndarray:
    """Validate a scalar per-pixel quantity: ``(H, W)`` (or ``(H, W, 1)``) float32."""
    arr = as_array(values, name)
    if arr.ndim == 3 and arr.shape[2] == 1:
        arr = arr[..., 0]
    if arr.ndim != 2:
        raise AnalysisError(
            f"{name}: expected a scalar (H, W) array (one value per pixel), got shape {arr.shape}"
        )
    if shape is not None and arr.shape != tuple(shape):
        raise AnalysisError(f"{name}: expected shape {tuple(shape)} to match, got {arr.shape}")
    return check_finite(arr, name)


def as_mask(mask, shape: tuple[int, int], name: str = "mask") -> np.ndarray:
    """Validate a mask for an image of ``shape`` (H, W); None means every pixel.

    Boolean masks are used as they are; numeric masks (a coverage AOV, an
    alpha channel) select the pixels where the value is > 0.5.
    """
    shape = tuple(int(s) for s in shape[:2])
    if mask is None:
        return np.ones(shape, dtype=bool)
    arr = np.asarray(mask)
    if arr.ndim == 3 and arr.shape[2] == 1:
        arr = arr[..., 0]
    if arr.shape != shape:
        raise AnalysisError(f"{name}: expected shape {shape} to match the image, got {arr.shape}")
    if arr.dtype != bool:
        arr = as_array(arr, name)
        check_finite(arr, name)
        arr = arr > 0.5
    if not arr.any():
        raise AnalysisError(f"{name}: the mask selects no pixels (all {arr.size} are off)")
    return arr


def as_frames(frames, name: str = "frames") -> np.ndarray:
    """Validate a frame sequence ``(F, H, W)`` or ``(F, H, W, C)`` and return float32."""
    arr = as_array(frames, name)
    if arr.ndim not in (3, 4) or (arr.ndim == 4 and not 1 <= arr.shape[3] <= 4):
        raise AnalysisError(
            f"{name}: expected (F, H, W) or (F, H, W, C) with C in 1..4, got shape {arr.shape}"
        )
    return check_finite(arr, name)


def as_points(points, name: str = "points") -> np.ndarray:
    """Validate an ``(N, 2)`` array of (x, y) positions; returns float64."""
    try:
        arr = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise AnalysisError(f"{name}: expected an (N, 2) array, got {_describe(points)}") from exc
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise AnalysisError(f"{name}: expected an (N, 2) array of (x, y), got shape {arr.shape}")
    return check_finite(arr, name)


def check_number(
    value,
    name: str,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    integer: bool = False,
) -> float | int:
    """Check a scalar parameter against a range; returns it as float (or int)."""
    kind = numbers.Integral if integer else numbers.Real
    if not isinstance(value, kind) or isinstance(value, bool) or not np.isfinite(value):
        what = "an integer" if integer else "a finite number"
        raise AnalysisError(f"{name}: expected {what}, got {_describe(value)}")
    if low is not None and (value <= low if low_open else value < low):
        op = ">" if low_open else ">="
        raise AnalysisError(f"{name}: expected a value {op} {low}, got {value!r}")
    if high is not None and value > high:
        raise AnalysisError(f"{name}: expected a value <= {high}, got {value!r}")
    return int(value) if integer else float(value)


def check_choice(value, name: str, choices) -> str:
    """Check that ``value`` is one of ``choices``."""
    if value not in choices:
        raise AnalysisError(f"{name}: expected one of {sorted(choices)}, got {_describe(value)}")
    return value


def as_rng(rng) -> np.random.Generator:
    """Normalise ``rng`` (None, a non-negative int seed or a Generator), as the generators do."""
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None or (
        isinstance(rng, numbers.Integral) and not isinstance(rng, bool) and rng >= 0
    ):
        return np.random.default_rng(rng)
    raise AnalysisError(
        f"rng: expected None, a non-negative int seed or numpy.random.Generator, got {rng!r}"
    )


def sample_indices(n: int, max_samples, rng, name: str = "max_samples") -> np.ndarray | None:
    """Sorted indices of a random subset of ``max_samples`` distinct items out of ``n``.

    None when ``max_samples`` is None or not smaller than ``n`` (use all).
    """
    if max_samples is None:
        return None
    k = check_number(max_samples, name, low=1, integer=True)
    if n <= k:
        return None
    gen = as_rng(rng)
    if 4 * k > n:
        return np.sort(gen.choice(n, k, replace=False))
    # Draw with replacement and drop repeats: O(k), where Generator.choice
    # without replacement may shuffle all n items.
    draw = gen.integers(0, n, size=k + k // 4 + 16)
    while True:
        draw.sort()  # sort + neighbour test: several times faster than np.unique's hash
        pool = draw[np.concatenate(([True], draw[1:] != draw[:-1]))]
        if pool.size >= k:
            return np.sort(pool[gen.permutation(pool.size)[:k]])
        draw = np.concatenate([pool, gen.integers(0, n, size=k)])
