# The public API of the package: imported on first use (lazy_loader.attach_stub reads
# this file), and what type checkers read.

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
