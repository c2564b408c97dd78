"""The ``Host`` names a studio answers (its guard against DNS rebinding).

A page on another site can reach a local server by re-pointing its own name at the
server's address (DNS rebinding): the browser then sends the attacker's name as ``Host``
and as the ``Origin``, which agree. So the studio answers only the names it knows: this
machine's loopback names, the address it binds to (unless that is every interface:
``0.0.0.0`` or ``::`` has no name of its own), and the names the operator lists
(``tonekit studio --allowed-host NAME``). No starlette here: the command checks its
options before the extra is imported.
"""

from __future__ import annotations

import ipaddress
import re

from tonekit.errors import TonekitError

#: The names every studio answers, whatever it binds: this machine's own.
LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1")
#: Bind addresses that mean every interface (no name of their own to answer).
ANY_ADDRESS = ("0.0.0.0", "::", "")
# A DNS host name (RFC 1123 labels), lower case, no trailing dot.
_DNS_NAME = re.compile(
    r"(?=.{1,253}$)[a-z0-9](?:[a-z0-9-]{0,61}[a-z0-9])?(?:\.[a-z0-9](?:[a-z0-9-]{0,61}[a-z0-9])?)*"
)


class StudioConfigError(TonekitError):
    """An option the studio cannot start with (an ``--allowed-host`` that is no host name)."""


def host_name(value: str) -> str | None:
    """The name a ``Host`` header gives, in canonical form: lower case, no port, no
    trailing dot, an IPv6 address without brackets; None when it is no host name or
    address."""
    text = value.strip().lower()
    if text.startswith("["):  # [v6] or [v6]:port
        end = text.find("]")
        rest = text[end + 1 :]
        if end < 0 or (rest and not re.fullmatch(r":\d{1,5}", rest)):
            return None
        text = text[1:end]
    elif text.count(":") == 1:  # name:port
        text, port = text.split(":")
        if not port.isdigit():
            return None
    return _name_or_address(text)


def _name_or_address(text: str) -> str | None:
    """``text`` as a canonical DNS name or IP address (an IPv6 one in brackets or not)."""
    text = text.strip().lower().removesuffix(".")
    try:
        return str(ipaddress.ip_address(text.removeprefix("[").removesuffix("]")))
    except ValueError:
        return text if _DNS_NAME.fullmatch(text) else None


def allowed_hosts(host: str, extra=()) -> frozenset[str]:
    """The ``Host`` names the app answers: the loopback names, the address it binds to
    unless that is every interface (``0.0.0.0``, ``::``), and the names in ``extra`` (the
    operator's ``--allowed-host``; refused with :class:`StudioConfigError` when one is no
    host name or address: no ports, schemes or wildcards)."""
    names = set(LOOPBACK_NAMES)
    if host not in ANY_ADDRESS:
        names.add(host_name(host) or host)
    for value in extra:
        name = _name_or_address(value) if isinstance(value, str) else None
        if name is None:
            raise StudioConfigError(
                f"--allowed-host: expected a host name or an IP address (no port, scheme or "
                f"wildcard), got {value!r}"
            )
        names.add(name)
    return frozenset(names)
