"""Gallery scene files: one TOML file per paper figure.

A scene names a preset, a model and a camera, lists the renders the figure
needs (fig. 8 is blending off *and* on, fig. 11 naive *and* ``front``), the
signature function that measures it and the documented expectation of every
measured value (thresholds are data here, never constants in Python).

Its ``[[controls]]`` are negative controls: deliberately wrong renders of the
same scene (the wrong detail source, no blending, a static light...) that the
signature must reject. Each names the expectation (``rejected_by``) whose failure
is the point; the gallery renders them, measures them like the figure and
reports whether they were rejected.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tonekit import tomlfile
from tonekit.schema import REQUIRED, Key, SchemaError, check_table, shape_key, unknown, vector_key

from . import signatures


class SceneError(SchemaError):
    """A gallery scene file (or gallery option) holds a bad key or value."""


#: Folder of the shipped scene files.
SCENE_DIR = Path(__file__).parent / "scenes"

_FIGURE = {
    "paper": Key("str", REQUIRED, "paper reference, e.g. 'X^2-Toon Fig. 12'"),
    "title": Key("str", REQUIRED, "short title"),
    "caption": Key("str", REQUIRED, "what the paper's figure shows"),
    "notes": Key("str", "", "how it is reproduced here (readings, choices)"),
    "order": Key("int", 0, "position in the gallery"),
}

_SCENE = {
    "preset": Key(
        "str", "", "preset name or file (relative to the scene file); required without world"
    ),
    "world": Key(
        "str",
        "",
        "a tonekit scene file (several objects with their own looks, lights with shadows, a "
        "camera: tonekit render SCENE.toml), relative to the scene file, rendered instead of "
        "a preset on a model; overrides are then the scene file's dotted keys "
        "(objects.1.preset, lights.0.shadows)",
    ),
    "model": Key("str", "", "model (default: the preset's)"),
    "up_axis": Key(
        "choice", None, "the model file's up axis (default: the preset's)", choices=("y", "z")
    ),
    "crease": Key(
        "float", None, "crease angle in degrees (default: the preset's)", low=0.0, high=180.0
    ),
    "passes": Key(
        "str",
        "",
        "render passes to shade instead of a model (tonekit shade): an EXR "
        "relative to the scene file",
    ),
    "passes_camera": Key("str", "", "the passes' camera JSON, relative to the scene file"),
    "passes_map": Key("str", "auto", "channel map of the passes (auto, tonekit, blender)"),
    "beauty": Key(
        "str", "", "the passes file's own beauty pass to show first, e.g. 'Combined' (linear)"
    ),
    "texture_shape": shape_key(None, "[height, width] of the tone texture"),
    "seed": Key("int", None, "texture seed (default: the preset's)", low=0),
    "signature": Key("str", REQUIRED, "signature function in tonekit.gallery.signatures"),
    "overrides": Key("free", {}, "preset overrides for every render (dotted keys)"),
    "depth_range": Key(
        "choice",
        "preset",
        "preset: the look's own z_min/z_max; surface: "
        "z_min/z_max = the 1st/99th percentile of the visible surface's depth "
        "(measured by a first render), so D spans [0, 1] on the model; it applies to "
        "every render (and control) whose detail source is depth",
        choices=("preset", "surface"),
    ),
    "depth_percentiles": Key(
        "floats",
        (1.0, 99.0),
        "with depth_range = surface: the percentiles of the visible depth that become "
        "z_min and z_max",
        items=("low", "high"),
        low=0.0,
        high=100.0,
    ),
}

_CAMERA = {
    "direction": vector_key((0.3, 0.2, 1.0), "framing direction from the model centre"),
    "fov": Key("float", 40.0, "vertical field of view (degrees)", low=1.0, high=170.0),
    "margin": Key("float", 1.1, "framing margin around the bounding sphere", low=0.1, high=20.0),
    "distance": Key("float", 1.0, "multiplies the framing distance", low=0.05, high=100.0),
    "up": vector_key((0.0, 1.0, 0.0), "up vector"),
}

_RENDER = {
    "name": Key("str", REQUIRED, "file-name part and key for the signature"),
    "label": Key("str", "", "caption under the image"),
    "preset": Key(
        "str",
        "",
        "another preset for this render (name or file relative to the scene file; default: "
        "the scene's), with the scene's overrides; the model and camera stay the scene's",
    ),
    "overrides": Key("free", {}, "preset overrides for this render"),
    "show": Key("bool", True, "show it in the gallery (false: only measured)"),
    "orbit": Key(
        "float",
        0.0,
        "turn the scene's camera by this many degrees about its up vector through its "
        "target (a render of the same scene from a slightly different view)",
        low=-180.0,
        high=180.0,
    ),
}

_EXPECT = {
    "metric": Key("str", REQUIRED, "name of a value the signature returns"),
    "min": Key("float", None, "the value must be >= min"),
    "max": Key("float", None, "the value must be <= max"),
    "why": Key("str", "", "what the bound means for the figure"),
}

_CONTROL = {
    "name": Key("str", REQUIRED, "file-name part (letters, digits, _ and -)"),
    "label": Key("str", REQUIRED, "what is deliberately wrong in this render"),
    "overrides": Key(
        "free", {}, "preset overrides for every render, applied after the render's own"
    ),
    "renders": Key(
        "free",
        {},
        "per-render preset overrides, {render name = {dotted key = value}}, applied last",
    ),
    "rejected_by": Key("str", REQUIRED, "the [[expect]] metric that must fail for this render"),
    "why": Key("str", "", "why that expectation rejects it"),
}

SCENE_SCHEMA = {
    "figure": Key("table", REQUIRED, keys=_FIGURE),
    "scene": Key("table", REQUIRED, keys=_SCENE),
    "camera": Key("table", {}, keys=_CAMERA),
    "renders": Key("tables", ({"name": "main"},), keys=_RENDER),
    "signature": Key("free", {}, "parameters of the signature function"),
    "expect": Key("tables", REQUIRED, keys=_EXPECT),
    "controls": Key("tables", (), keys=_CONTROL),
}

_NAME = re.compile(r"[A-Za-z0-9_-]+")


@dataclass(frozen=True)
class Expectation:
    metric: str
    min: float | None
    max: float | None
    why: str

    def check(self, value) -> bool:
        """True when ``value`` is a number inside the bounds (NaN never passes)."""
        if value is None or value != value:
            return False
        if self.min is not None and value < self.min:
            return False
        return not (self.max is not None and value > self.max)

    def describe(self) -> str:
        if self.min is not None and self.max is not None:
            return f"{self.min:g} <= v <= {self.max:g}"
        if self.min is not None:
            return f">= {self.min:g}"
        return f"<= {self.max:g}"


@dataclass(frozen=True)
class RenderSpec:
    name: str
    label: str
    overrides: dict
    show: bool
    orbit: float = 0.0
    preset: str = ""


@dataclass(frozen=True)
class Control:
    """A negative control: the scene rendered deliberately wrong, to be rejected."""

    name: str
    label: str
    overrides: dict
    renders: dict  # render name -> overrides
    rejected_by: str
    why: str

    def overrides_for(self, render: str) -> list[dict]:
        """The override tables for ``render``, in the order they apply."""
        return [o for o in (self.overrides, self.renders.get(render, {})) if o]


@dataclass(frozen=True)
class Scene:
    """A validated scene file."""

    id: str
    path: Path
    paper: str
    title: str
    caption: str
    notes: str
    order: int
    preset: str
    model: str
    up_axis: str | None
    crease: float | None
    passes: str
    passes_camera: str
    passes_map: str
    beauty: str
    texture_shape: tuple[int, int] | None
    seed: int | None
    signature: str
    overrides: dict
    depth_range: str
    depth_percentiles: tuple[float, float]
    camera: dict
    renders: tuple[RenderSpec, ...]
    signature_params: dict
    expect: tuple[Expectation, ...]
    controls: tuple[Control, ...] = ()
    world: str = ""  # a tonekit scene file, resolved (a figure of several objects)

    def preset_ref(self, preset: str = "") -> str:
        """The preset name (``preset``, default: the scene's), or its file resolved against
        the scene file."""
        p = preset or self.preset
        if p.endswith(".toml") or "/" in p:
            return str((self.path.parent / p).resolve())
        return p


def _relative(name: str, scene_path: Path) -> str:
    return str((Path(scene_path).parent / name).resolve()) if name else ""


def load_scene(name_or_path) -> Scene:
    """Load and validate a scene: ``"fig12"`` (shipped) or a path to a ``.toml`` file."""
    s = str(name_or_path)
    path = Path(s) if (s.endswith(".toml") or "/" in s) else SCENE_DIR / f"{s}.toml"
    if not path.is_file():
        if path.parent == SCENE_DIR:
            raise SceneError(unknown("gallery figure", s, scene_names()))
        raise SceneError(f"scene file not found: {s!r}")
    where = str(path)
    data = tomlfile.load(path, what="scene file", error=SceneError)
    v = check_table(data, SCENE_SCHEMA, where, error=SceneError)
    sc, fig = v["scene"], v["figure"]
    if sc["signature"] not in signatures.SIGNATURES:
        msg = unknown("signature", sc["signature"], signatures.SIGNATURES)
        raise SceneError(f"{where}: scene.signature: {msg}")
    lo, hi = sc["depth_percentiles"]
    if not lo < hi:
        raise SceneError(
            f"{where}: scene.depth_percentiles: expected [low, high] with low < high, "
            f"got {[lo, hi]}"
        )
    if bool(sc["preset"]) == bool(sc["world"]):
        raise SceneError(
            f"{where}: scene: give preset (one look on a model) or world (a scene file), "
            f"not {'both' if sc['preset'] else 'neither'}"
        )
    if sc["world"]:
        bad = [k for k in ("model", "passes", "texture_shape", "seed") if sc[k]]
        bad += ["depth_range"] if sc["depth_range"] != "preset" else []
        bad += ["up_axis"] if sc["up_axis"] is not None else []
        bad += ["crease"] if sc["crease"] is not None else []
        if bad:
            raise SceneError(
                f"{where}: scene.{bad[0]}: a world's scene file sets its own models, "
                "textures and camera"
            )
        if not (path.parent / sc["world"]).is_file():
            raise SceneError(f"{where}: scene.world: no such file {sc['world']!r}")
    for key in ("passes", "passes_camera"):
        if sc[key] and not (path.parent / sc[key]).is_file():
            raise SceneError(f"{where}: scene.{key}: no such file {sc[key]!r}")
    renders = tuple(RenderSpec(**r) for r in v["renders"])
    if sc["passes"] and any(r.orbit for r in renders):
        raise SceneError(f"{where}: renders.orbit: a scene that shades passes has their camera")
    names = [r.name for r in renders]
    if len(set(names)) != len(names):
        raise SceneError(f"{where}: renders: names must be unique, got {names}")
    expect = []
    for i, e in enumerate(v["expect"]):
        if e["min"] is None and e["max"] is None:
            raise SceneError(f"{where}: expect[{i}]: give min, max or both")
        expect.append(Expectation(e["metric"], e["min"], e["max"], e["why"]))
    controls = _controls(v["controls"], names, [e.metric for e in expect], where)
    return Scene(
        id=path.stem,
        path=path.resolve(),
        paper=fig["paper"],
        title=fig["title"],
        caption=fig["caption"].strip(),
        notes=fig["notes"].strip(),
        order=fig["order"],
        preset=sc["preset"],
        model=sc["model"],
        up_axis=sc["up_axis"],
        crease=sc["crease"],
        passes=_relative(sc["passes"], path),
        passes_camera=_relative(sc["passes_camera"], path),
        passes_map=sc["passes_map"],
        beauty=sc["beauty"],
        texture_shape=sc["texture_shape"],
        seed=sc["seed"],
        signature=sc["signature"],
        overrides=sc["overrides"],
        depth_range=sc["depth_range"],
        depth_percentiles=tuple(sc["depth_percentiles"]),
        camera=v["camera"],
        renders=renders,
        signature_params=v["signature"],
        expect=tuple(expect),
        controls=controls,
        world=_relative(sc["world"], path),
    )


def _controls(tables, render_names: list[str], metrics: list[str], where: str):
    out = []
    for i, c in enumerate(tables):
        at = f"{where}: controls[{i}]"
        if not _NAME.fullmatch(c["name"]):
            raise SceneError(
                f"{at}.name: expected letters, digits, _ or - (a file-name part), got {c['name']!r}"
            )
        if c["rejected_by"] not in metrics:
            raise SceneError(
                f"{at}.rejected_by: " + unknown("expect metric", c["rejected_by"], metrics)
            )
        for render, changes in c["renders"].items():
            if render not in render_names:
                raise SceneError(f"{at}.renders: " + unknown("render", render, render_names))
            if not isinstance(changes, dict):
                raise SceneError(
                    f"{at}.renders.{render}: expected a table of overrides, got {changes!r}"
                )
        if not (c["overrides"] or c["renders"]):
            raise SceneError(f"{at}: give overrides or renders: a control must change something")
        out.append(Control(**c))
    names = [c.name for c in out]
    if len(set(names)) != len(names):
        raise SceneError(f"{where}: controls: names must be unique, got {names}")
    return tuple(out)


#: Scene files that are not figures (Table 1 is a timing table with its own schema).
NOT_FIGURES = ("table1",)


def scene_names() -> list[str]:
    """Ids of the shipped scenes (``fig01`` ..., and the figures beyond the paper), sorted."""
    return sorted(p.stem for p in SCENE_DIR.glob("*.toml") if p.stem not in NOT_FIGURES)


def describe_expectations(scene: Scene) -> list[dict[str, Any]]:
    return [{"metric": e.metric, "expect": e.describe(), "why": e.why} for e in scene.expect]
