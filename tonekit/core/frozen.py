"""Read-only copies of data read from TOML (presets, scene files) and back.

A validated preset or scene holds its tables frozen, so that a value shared between
objects (or cached) cannot be changed through one of them; :func:`thaw` gives the plain
``dict`` / ``list`` form back for writing or overriding. Standard library only.

>>> f = freeze({"look": {"params": [1, 2]}})
>>> f["look"]["params"]
(1, 2)
>>> thaw(f)
{'look': {'params': [1, 2]}}
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType


def freeze(value):
    """Mappings as read-only mapping proxies and lists as tuples, all the way down."""
    if isinstance(value, Mapping):
        return MappingProxyType({k: freeze(v) for k, v in value.items()})
    if isinstance(value, list | tuple):
        return tuple(freeze(v) for v in value)
    return value


def thaw(value):
    """The inverse of :func:`freeze`: plain dicts and lists."""
    if isinstance(value, Mapping):
        return {k: thaw(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return [thaw(v) for v in value]
    return value
