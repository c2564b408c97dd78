"""A preset's resolved values as preset-file TOML: ``tonekit presets show --resolved`` and
the presets ``tonekit studio`` saves.

Examples
--------
>>> from tonekit.presets import load_preset
>>> text = resolved_toml(load_preset("classic_toon"))
>>> text.splitlines()[0].endswith("resolved (every default filled in)")
True
>>> import tomllib
>>> tomllib.loads(text)["look"]["alpha"]
'opaque'
"""

from __future__ import annotations

import tomli_w

#: Keys of ``Preset.to_dict()`` that are tables of their own in a preset file.
TABLES = ("texture", "look", "lights", "animation")
#: Keys of ``Preset.to_dict()`` that say where the preset came from, not what it is.
ORIGIN = ("name", "path")


def drop_none(value):
    """TOML has no null: leave out keys and items whose value is None (they take their
    default)."""
    if isinstance(value, dict):
        return {k: drop_none(v) for k, v in value.items() if v is not None}
    if isinstance(value, list | tuple):
        return [drop_none(v) for v in value if v is not None]
    return value


def resolved_toml(preset) -> str:
    """The preset's resolved values as preset-file TOML (loads back to the same values).

    ``[preset]`` holds the metadata, then ``[texture]``, ``[look]``, ``[[lights]]`` and
    ``[animation]`` with every default filled in. A relative ``texture.file`` is written
    as the absolute path it resolved to, so the text works from any folder.
    """
    d = preset.to_dict()
    doc = {"preset": {k: v for k, v in d.items() if k not in TABLES + ORIGIN}}
    doc.update({k: d[k] for k in TABLES})
    where = d["path"] or d["name"]
    header = f"# {where}: resolved (every default filled in)\n"
    return header + tomli_w.dumps(drop_none(doc), multiline_strings=True)
