"""The three.js target: ``look.js``, ``index.html`` and the GLSL ES shaders they load.

``look.js`` (``templates/look.js``) builds a ``THREE.RawShaderMaterial`` per mesh from
the exported GLSL ES 3.00 program and draws a frame as tonekit does (a linear,
multisampled target cleared to the background, then the output pass). ``index.html``
loads ``model.glb`` with ``GLTFLoader``, sets ``scene.json``'s camera and lights, draws
one frame at the exported size and sets ``document.title = "tonekit:ready"``.

three.js is found through the page's import map: the pinned npm package on a CDN by
default, ``three_url`` to point elsewhere, or ``bundle_three`` to copy the cached npm
install (:mod:`tonekit.three_cache`) beside the page so the folder works offline.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from tonekit import three_cache

from .bundle import readme_text, write_common
from .content import Content, content_of
from .glsl import write_shaders
from .support import ExportError

TEMPLATES = Path(__file__).with_name("templates")
#: Where a bundled copy of three.js goes, relative to the page.
BUNDLED_THREE = "three/"


def write_threejs(scene, dest, *, three_url: str | None = None, bundle_three: bool = False) -> None:
    """Write the three.js target into ``dest`` (a fresh folder)."""
    if bundle_three and three_url is not None:
        raise ExportError("--three-url", "give --three-url or --bundle-three, not both")
    if bundle_three:
        three_cache.copy_three(dest / BUNDLED_THREE)
        url = "./" + BUNDLED_THREE
        note = (
            f"three.js {three_cache.THREE_VERSION} is bundled in `{BUNDLED_THREE}` beside the "
            "page (the page's import map points there): the folder works offline as it is."
        )
    else:
        url = three_url or three_cache.THREE_CDN_URL
        note = (
            f"The page finds three.js through its import map, at `{url}`. Re-export with "
            "`--bundle-three` for a folder that works offline, or `--three-url URL` to point "
            "elsewhere."
        )
    content = scene if isinstance(scene, Content) else content_of(scene)
    readme = readme_text(
        "threejs", content, three_note=note, three_version=three_cache.THREE_VERSION
    )
    write_common(content, dest, readme=readme)
    write_shaders(content, dest, ("es300",))
    shutil.copyfile(TEMPLATES / "look.js", dest / "look.js")
    page = (TEMPLATES / "index.html").read_text()
    imports = json.dumps(three_cache.import_map(url), indent=2)
    (dest / "index.html").write_text(page.replace("__TONEKIT_IMPORT_MAP__", imports))
