"""Effect presets: a texture recipe plus a look, lights and animation, as TOML data.

>>> from tonekit.presets import load_preset, preset_names
>>> "hologram" in preset_names()
True
>>> preset = load_preset("hologram")
>>> preset.look().detail_source
'depth'

Presets are read with :mod:`tomllib` only (never executed) and validated key
by key; errors are :class:`PresetError` naming the key by its table path
(``look.detail_source``) with the closest valid key for a typo.
"""

from ._errors import PresetError
from ._preset_schema import LIGHT_KEYS, PRESET_SCHEMA
from .preset import DATA_DIR, Preset, RenderSettings, load_preset, preset_names, preset_path
from .resolved import drop_none, resolved_toml

__all__ = [
    "DATA_DIR",
    "LIGHT_KEYS",
    "PRESET_SCHEMA",
    "Preset",
    "PresetError",
    "RenderSettings",
    "drop_none",
    "load_preset",
    "preset_names",
    "preset_path",
    "resolved_toml",
]
