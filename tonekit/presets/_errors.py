"""The error a bad preset file raises."""

from __future__ import annotations

from tonekit.schema import SchemaError


class PresetError(SchemaError):
    """A preset file is missing, is not valid TOML, or holds a bad key or value.

    The message names the file and the key with its TOML table path
    (``look.detail_source``) and, for an unknown key or name, the closest
    valid one.
    """
