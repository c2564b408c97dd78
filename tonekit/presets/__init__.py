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

import lazy_loader as _lazy

# The names of __init__.pyi, each imported when first used.
__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
