"""The one error of the studio's HTTP API: a status, a message, the parameter and its value.

Every refusal the API makes is an :class:`ApiError`, answered as JSON
``{"error": MESSAGE, "param": NAME}`` (plus ``"value"``, the value as the request sent it,
when there is one) with the status that says why: 422 a bad value, 404 an unknown name,
403 a path outside the workspace, 413 too large, 409 a conflict (a superseded request, a
preset that exists), 503 too busy.

An answer is strict JSON in UTF-8, so a value it cannot carry is *described* instead of
echoed (:func:`echo`): NaN and the infinities (``"NaN (not a JSON number)"``), a string with
a lone surrogate (its escaped form), a value nested too deep; messages and parameter names
are made safe the same way (:func:`safe_text`).
"""

from __future__ import annotations

import math
from typing import Any

#: Marks "no value to echo" (None is a value a request can send).
NO_VALUE = object()
#: Containers deeper than this in an echoed value are described, not echoed.
ECHO_DEPTH = 8


class NonFinite:
    """A number a request sent that JSON cannot carry (``NaN``, ``Infinity``, ``-Infinity``,
    or a literal too large for a float, ``1e400``), as it was written.

    The body parser reads such numbers as this, not as a float: no check takes it for a
    number (it is refused naming its field, like any value of the wrong type), and nothing
    non-finite reaches tonekit.
    """

    __slots__ = ("text",)

    def __init__(self, text: str):
        self.text = text

    def __repr__(self) -> str:
        return self.text

    def __eq__(self, other) -> bool:
        return isinstance(other, NonFinite) and other.text == self.text

    def __hash__(self) -> int:
        return hash(self.text)


def safe_text(text: str) -> str:
    """``text`` with lone surrogates (no UTF-8 for them) written as ``\\udXXX`` escapes."""
    return text.encode("utf-8", "backslashreplace").decode("utf-8")


def echo(value, *, depth: int = 0):
    """``value`` as an answer may carry it: itself when JSON can, else a description."""
    if value is None or isinstance(value, bool | int):
        return value
    if isinstance(value, float):
        if math.isfinite(value):
            return value
        return f"{'NaN' if math.isnan(value) else ('-' if value < 0 else '') + 'Infinity'} " + (
            "(not a JSON number)"
        )
    if isinstance(value, NonFinite):
        if value.text in ("NaN", "Infinity", "-Infinity"):
            return f"{value.text} (not a JSON number)"
        return f"{safe_text(value.text)} (beyond a float: Infinity, not a JSON number)"
    if isinstance(value, str):
        safe = safe_text(value)
        return value if safe == value else f"{ascii(value)} (not valid Unicode: a lone surrogate)"
    if isinstance(value, list | tuple | dict) and depth >= ECHO_DEPTH:
        return f"a {type(value).__name__} nested more than {ECHO_DEPTH} deep (not echoed)"
    if isinstance(value, list | tuple):
        return [echo(v, depth=depth + 1) for v in value]
    if isinstance(value, dict):
        return {safe_text(str(k)): echo(v, depth=depth + 1) for k, v in value.items()}
    return safe_text(repr(value))


def error_body(message: str, param: str | None, value=NO_VALUE) -> dict[str, Any]:
    """The JSON of a refusal: ``{"error", "param"}`` and ``"value"`` when there is one, each
    made safe to send (:func:`safe_text`, :func:`echo`)."""
    out: dict[str, Any] = {
        "error": safe_text(str(message)),
        "param": None if param is None else safe_text(str(param)),
    }
    if value is not NO_VALUE:
        out["value"] = echo(value)
    return out


class ApiError(Exception):
    """A request the API refuses.

    Parameters
    ----------
    status : HTTP status (422, 404, 403, 413, 409, 503).
    message : one line naming the problem (and the value, when it helps).
    param : the request field at fault (``"size"``, ``"levels"``, ``"look.alpha"``), or None.
    value : the value the request sent for it (echoed back), or :data:`NO_VALUE`.
    """

    def __init__(self, status: int, message: str, *, param: str | None = None, value=NO_VALUE):
        super().__init__(message)
        self.status = status
        self.message = message
        self.param = param
        self.value = value

    def to_json(self) -> dict[str, Any]:
        """The response body: ``{"error", "param"}`` and ``"value"`` when there is one
        (:func:`error_body`: what JSON cannot carry is described)."""
        return error_body(self.message, self.param, self.value)


def bad(param: str, message: str, value=NO_VALUE) -> ApiError:
    """422: ``param`` has a bad value."""
    return ApiError(422, message, param=param, value=value)


def not_found(param: str, message: str, value=NO_VALUE) -> ApiError:
    """404: ``param`` names nothing the app knows."""
    return ApiError(404, message, param=param, value=value)


def forbidden(param: str, message: str, value=NO_VALUE) -> ApiError:
    """403: ``param`` is a path outside what the app may read or write."""
    return ApiError(403, message, param=param, value=value)


def too_large(param: str, message: str, value=NO_VALUE) -> ApiError:
    """413: the request, or the work it asks for, is over a cap or the memory budget."""
    return ApiError(413, message, param=param, value=value)
