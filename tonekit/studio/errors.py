"""The one error of the studio's HTTP API: a status, a message, the parameter and its value.

Every refusal the API makes is an :class:`ApiError`, answered as JSON
``{"error": MESSAGE, "param": NAME}`` (plus ``"value"``, the value as the request sent it,
when there is one) with the status that says why: 422 a bad value, 404 an unknown name,
403 a path outside the workspace, 413 too large, 409 a conflict (a superseded request, a
preset that exists), 503 too busy.
"""

from __future__ import annotations

from typing import Any

#: Marks "no value to echo" (None is a value a request can send).
NO_VALUE = object()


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
        """The response body: ``{"error", "param"}`` and ``"value"`` when there is one."""
        out: dict[str, Any] = {"error": self.message, "param": self.param}
        if self.value is not NO_VALUE:
            out["value"] = self.value
        return out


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
