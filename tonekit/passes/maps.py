"""Channel maps: where each G-buffer pass is in a file's channels, as data.

A map names, for each pass (``normal``, ``position``, ``depth``, ``uv``, ``diffuse``,
``coverage``, ``shadow``: the key light's visibility, 1 lit to 0 blocked, which multiplies
its term of x), the channels that hold it, and says in which space normals and
positions are (``world`` or ``camera``). Shipped maps are TOML files in ``maps/``
(``tonekit``: tonekit's own AOV EXR; ``blender``: ``<ViewLayer>.<Pass>.<Channel>``
with any view-layer name); a custom map is a TOML file of the same form or
``--channel normal=N.X,N.Y,N.Z`` options. :func:`detect_map` picks a shipped map
from the channel names (``--passes auto``).

Examples
--------
>>> m = load_map("blender")
>>> bound = m.bind(["RenderLayer.Normal.X", "RenderLayer.Normal.Y", "RenderLayer.Normal.Z",
...                 "RenderLayer.Depth.Z", "RenderLayer.Combined.A"])
>>> bound.channels["normal"], bound.channels["depth"]
(('RenderLayer.Normal.X', 'RenderLayer.Normal.Y', 'RenderLayer.Normal.Z'), ('RenderLayer.Depth.Z',))
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from tonekit import tomlfile
from tonekit.schema import REQUIRED, Key, SchemaError, check_table, unknown

MAPS_DIR = Path(__file__).parent / "maps"

#: Pass -> how many channels it takes (diffuse: RGB or RGBA).
PASS_CHANNELS = {
    "normal": (3,),
    "position": (3,),
    "depth": (1,),
    "uv": (2,),
    "diffuse": (3, 4),
    "coverage": (1,),
    "shadow": (1,),
}


class PassesError(SchemaError):
    """A channel map is bad, or a file does not hold the passes a map or a look needs."""


_MAP_SCHEMA = {
    "map": Key(
        "table",
        {},
        "what the map is for",
        keys={
            "summary": Key("str", "", "one line"),
            "layer": Key(
                "choice",
                "none",
                "channel prefix: 'any' view-layer name, or none",
                choices=("none", "any"),
            ),
            "space": Key(
                "choice",
                "world",
                "space of the normal and position passes",
                choices=("world", "camera"),
            ),
        },
    ),
    "channels": Key("free", REQUIRED, "pass -> list of channel names"),
}


@dataclass(frozen=True)
class ChannelMap:
    """Channel names of each pass (without a view-layer prefix) and the passes' space."""

    name: str
    channels: Mapping[str, tuple[str, ...]]
    space: str = "world"
    layer: str = "none"
    summary: str = ""

    def bind(self, names: Iterable[str]) -> BoundMap:
        """The map applied to a file's channel ``names``: the view-layer prefix found and
        the passes present (a pass with any of its channels missing is absent)."""
        names = list(names)
        present = set(names)
        prefixes = [""]
        if self.layer == "any":
            first = self.channels.get("normal", next(iter(self.channels.values())))[0]
            prefixes = sorted({n[: -len(first)] for n in names if n.endswith("." + first)})
            if len(prefixes) > 1:
                layers = ", ".join(p[:-1] for p in prefixes)
                raise PassesError(
                    f"passes: the file has several view layers ({layers}); pick one with a "
                    "custom map (--channel)"
                )
            prefixes = prefixes or [""]
        prefix = prefixes[0]
        found = {}
        for pass_name, chans in self.channels.items():
            full = tuple(prefix + c for c in chans)
            if all(c in present for c in full):
                found[pass_name] = full
        return BoundMap(map=self, prefix=prefix, channels=found)


@dataclass(frozen=True)
class BoundMap:
    map: ChannelMap
    prefix: str
    channels: Mapping[str, tuple[str, ...]] = field(default_factory=dict)

    def describe(self) -> str:
        layer = f" (view layer {self.prefix[:-1]!r})" if self.prefix else ""
        return f"{self.map.name}{layer}: {', '.join(self.channels) or 'no passes'}"


def map_names() -> list[str]:
    return sorted(p.stem for p in MAPS_DIR.glob("*.toml"))


def _from_data(data: Mapping, *, name: str, where: str) -> ChannelMap:
    v = check_table(data, _MAP_SCHEMA, where, error=PassesError)
    channels = {}
    for pass_name, chans in v["channels"].items():
        if pass_name not in PASS_CHANNELS:
            raise PassesError(
                f"{where}: channels.{pass_name}: " + unknown("pass", pass_name, PASS_CHANNELS),
                key=f"channels.{pass_name}",
            )
        if isinstance(chans, str):
            chans = [c.strip() for c in chans.split(",")]
        if not isinstance(chans, list) or not all(isinstance(c, str) and c for c in chans):
            raise PassesError(f"{where}: channels.{pass_name}: expected a list of channel names")
        if len(chans) not in PASS_CHANNELS[pass_name]:
            want = " or ".join(map(str, PASS_CHANNELS[pass_name]))
            raise PassesError(
                f"{where}: channels.{pass_name}: expected {want} channel names, got {len(chans)}"
            )
        channels[pass_name] = tuple(chans)
    if "normal" not in channels:
        raise PassesError(f"{where}: channels: a map needs the normal pass")
    meta = v["map"]
    return ChannelMap(
        name=name,
        channels=channels,
        space=meta["space"],
        layer=meta["layer"],
        summary=meta["summary"],
    )


def load_map(name_or_path) -> ChannelMap:
    """A shipped map by name (``"blender"``) or a map TOML file."""
    s = str(name_or_path)
    if s.endswith(".toml") or "/" in s:
        path = Path(s)
        if not path.is_file():
            raise PassesError(f"--passes: channel map file not found: {s!r}")
        name = path.stem
    else:
        path = MAPS_DIR / f"{s}.toml"
        if not path.is_file():
            raise PassesError("--passes: " + unknown("channel map", s, ["auto", *map_names()]))
        name = s
    data = tomlfile.load(path, what="channel map", error=PassesError)
    return _from_data(data, name=name, where=str(path))


def custom_map(assignments: Sequence[str], *, space: str = "world") -> ChannelMap:
    """A map from ``--channel PASS=CH1,CH2,...`` options."""
    channels = {}
    for text in assignments:
        key, sep, value = text.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise PassesError(f"--channel: expected PASS=CHANNEL[,CHANNEL...], got {text!r}")
        channels[key.strip()] = [c.strip() for c in value.split(",")]
    data = {"map": {"space": space, "summary": "from --channel"}, "channels": channels}
    return _from_data(data, name="custom", where="--channel")


def detect_map(names: Iterable[str]) -> BoundMap:
    """The shipped map whose normal pass is in ``names`` (most passes found wins)."""
    names = list(names)
    best = None
    for name in map_names():
        bound = load_map(name).bind(names)
        if "normal" in bound.channels and (
            best is None or len(bound.channels) > len(best.channels)
        ):
            best = bound
    if best is None:
        shown = ", ".join(names[:12]) + (", ..." if len(names) > 12 else "")
        raise PassesError(
            f"--passes auto: no shipped channel map ({', '.join(map_names())}) finds a normal "
            f"pass in the channels {shown}; give --channel normal=X,Y,Z (and depth=..., ...)"
        )
    return best
