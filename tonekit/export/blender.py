"""The Blender target: ``tonekit_xtoon.py``, a script that builds the look as shader nodes.

The script (``templates/tonekit_xtoon.py.in``, copied with its header line filled in and
tonekit's rule module, :mod:`tonekit.renderer.rules`, copied in) reads ``look.json`` and
``tone.png`` beside it, evaluates the look's render plan, and builds the node group
"tonekit X-Toon": tone x from the normal and the exported lights, detail D from Blender's
camera data (view Z depth, view distance, the view vector), the tone texture sampled at
(x, 1 - D) at texel centres, texture blending with the object's base colour, emission
out, so Cycles and EEVEE show the look. It assigns it to the selected objects; after
``--`` it also imports ``model.glb``, sets ``scene.json``'s camera and renders.

Blender's nodes are not GLSL: this target lists what its node formulas reproduce
(:data:`TARGET`), and everything else is refused by name before a file is written.
"""

from __future__ import annotations

from pathlib import Path

import tonekit
from tonekit.passes import blender_script_text
from tonekit.renderer import rules

from .bundle import readme_text, write_common
from .content import Content, content_of
from .support import ExportError, Target, register

SCRIPT = "tonekit_xtoon.py"
#: The Blender-side script that renders the passes ``tonekit shade`` reads.
PASSES_SCRIPT = "tonekit_passes.py"
TEMPLATE = Path(__file__).with_name("templates") / (SCRIPT + ".in")

#: Why a field (or some of its values) has no node formula; the README repeats these.
REASONS = {
    "per_vertex": "shader nodes evaluate x and D at every shading point; per-vertex "
    "evaluation (the paper's shader) would need a Geometry Nodes modifier that stores "
    "them as attributes, which the export does not write",
    "alpha": "Cycles composites every transparent layer in depth order and EEVEE sorts "
    "objects, so neither reproduces 'naive' (tonekit's draw-order artifact, X^2-Toon "
    "Fig. 11) nor 'layered' (weighted blended OIT's approximation); 'front' is exported "
    "(only the nearest surface over the background)",
    "pattern_space": "tonal art maps need their drawn mip levels picked by the screen "
    "footprint of the pattern coordinate (textureGrad), which an Image Texture node does "
    "not expose; export a tone-space look",
    "outline": "outlines come from tonekit's AOV pass and composite; use Blender's Line "
    "Art or Freestyle",
    "shadows": "X-Toon's shadow is a drop in the tone x by each light's visibility (x = "
    "max(n.l, 0) v: the receiver's own unlit band), and no shader node gives a light's "
    "visibility: Cycles computes shadows only inside the lighting of a BSDF, which the "
    "look's emission does not use, and has neither Shader to RGB nor a ray-cast node "
    "(Blender 5.0.1's shader nodes, checked through bpy; Ambient Occlusion looks along the "
    "normal, not toward a light); EEVEE's Shader to RGB of a Diffuse BSDF gives "
    "max(n.l, 0) v summed over every light, from which one light's v cannot be taken apart, "
    "and Cycles would still differ. Set shadows = false on the lights to export the looks",
}

#: The reach of the Blender target: every Look field, and the values the nodes reproduce.
TARGET = Target(
    "blender",
    shader_fields=False,
    handles={
        "x_source": (
            "lambert",
            "lambert_sum",
            "half_lambert",
            "light_direction_key",
            "light_direction_normal",
        ),
        "detail_source": (
            "constant",
            "depth",
            "focus",
            "orientation",
            "highlight",
            "angle",
            "light_direction",
        ),
        "params": None,
        "shape": (None, "sphere", "ellipsoid", "smooth"),
        "shape_amount": None,
        "shape_detail": None,
        "per_vertex": (False,),
        "blend": None,
        "alpha": ("opaque", "front"),
        "pattern_space": ("tone",),
        "background": None,  # alpha 0 or 1; a partial alpha is refused by _check_background
        "samples": None,  # MSAA has no Cycles/EEVEE switch: the render samples antialias
    },
    refuse={
        "per_vertex": ((True,), REASONS["per_vertex"]),
        "alpha": (("naive", "layered"), REASONS["alpha"]),
        "pattern_space": (("uv", "object", "screen"), REASONS["pattern_space"]),
        "outline": ("any", REASONS["outline"]),
        "shadows": ((True,), REASONS["shadows"]),  # a scene's lights (support.check_content)
    },
)
register(TARGET)


def _check_background(background) -> None:
    """A world colour is opaque and a transparent film shows nothing of it: only a
    background alpha of 0 or 1 has a Blender equivalent without a compositor set-up."""
    alpha = background[3]
    if alpha not in (0.0, 1.0):
        raise ExportError(
            "look.background",
            f"alpha {alpha:g} cannot be exported to blender: the world is opaque and a "
            "transparent film drops it; use alpha 1 (the world colour) or 0 (transparent)",
        )


def rules_source() -> str:
    """tonekit's rule module (:mod:`tonekit.renderer.rules`) as the script holds it: the code after
    its docstring and ``from __future__`` line (the script has its own)."""
    text = Path(rules.__file__).read_text()
    marker = "from __future__ import annotations\n"
    if marker not in text:
        raise AssertionError("renderer/rules.py lost its __future__ import line")
    return text.split(marker, 1)[1].strip("\n") + "\n"


def script_text() -> str:
    """The script as shipped: the template with tonekit's version in its header and
    tonekit's rules (renderer/rules.py) copied in, so that it runs the same Python."""
    text = TEMPLATE.read_text().replace("@TONEKIT_VERSION@", tonekit.__version__)
    return text.replace("# @RULES@\n", rules_source())


def write_blender(scene, dest) -> None:
    """Write the Blender target into ``dest`` (a fresh folder): the common files and
    ``tonekit_xtoon.py`` (a scene's: a node group and material per part, each object's
    meshes given their part's).

    Raises
    ------
    ExportError
        A background alpha strictly between 0 and 1 (every other field is checked by
        :func:`tonekit.export.support.check_content` against :data:`TARGET`).
    """
    content = scene if isinstance(scene, Content) else content_of(scene)
    try:
        _check_background(content.frame.background)
    except ExportError as exc:
        if content.kind == "look":
            raise
        raise ExportError("render.background", exc.reason) from None
    readme = readme_text("blender", content, script=SCRIPT)
    write_common(content, dest, readme=readme)
    text = script_text().replace("@PRESET@", content.name)
    (dest / SCRIPT).write_text(text)
    (dest / PASSES_SCRIPT).write_text(blender_script_text())  # Blender -> tonekit shade
