"""The option an export error names, shared by ``tonekit export`` for a model and for a
scene file."""

from __future__ import annotations

from tonekit.renderer.look import FIELD


def option_for(key: str) -> str:
    """The option that sets an export error's key (``look.alpha`` -> ``--alpha``).

    >>> option_for("look.alpha"), option_for("objects[0].look")
    ('--alpha', 'objects[0].look')
    """
    name = key.removeprefix("look.")
    if key.startswith("look.") and name in FIELD and FIELD[name].option:
        return FIELD[name].option
    return key
