"""Presets in the studio: the shipped ones and the workspace's, read as studio state, saved.

A name is looked up in the workspace first (``presets/NAME.toml``), then among the shipped
presets; ``shipped:NAME`` and ``workspace:NAME`` choose. Saving writes the preset the state
makes (a base preset with the state's overrides, validated by the preset schema) as resolved
TOML (:func:`tonekit.presets.resolved_toml`, the text of ``tonekit presets show
--resolved``), so that ``tonekit render --preset presets/NAME.toml`` renders what the studio
showed. Paths into the workspace (the model, a texture file) are written relative to the
preset file, so the workspace can move.
"""

from __future__ import annotations

import os
from pathlib import Path

import tomli_w

from tonekit import tomlfile
from tonekit.io import atomic_path
from tonekit.presets import Preset, PresetError, drop_none, load_preset, preset_names, resolved_toml
from tonekit.schema import unknown

from .errors import ApiError, bad, not_found
from .workspace import Workspace

SOURCES = ("shipped", "workspace")
#: Largest workspace preset file the studio reads (a preset is a few KiB).
MAX_PRESET_BYTES = 1024 * 1024


def load_workspace_preset(path: Path):
    """The preset file ``path`` of the workspace, loaded; a :class:`~tonekit.presets.
    PresetError` naming the file when it cannot be (too large, unreadable, not UTF-8,
    not TOML, nested too deep, invalid)."""
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise PresetError(f"{path.name}: cannot read preset: {exc.strerror}") from None
    if size > MAX_PRESET_BYTES:
        raise PresetError(
            f"{path.name}: {size} bytes, larger than the studio reads ({MAX_PRESET_BYTES})"
        )
    return load_preset(path)  # TOML nested too deep is a PresetError (tonekit.tomlfile)


def listing(workspace: Workspace) -> list[dict]:
    """Every preset the studio can open: ``{name, source, summary, figure}``."""
    rows = []
    for name in preset_names():
        p = load_preset(name)
        rows.append({"name": name, "source": "shipped", "summary": p.summary, "figure": p.figure})
    for name in workspace.preset_names():
        row = {"name": name, "source": "workspace", "summary": "", "figure": ""}
        try:
            p = load_workspace_preset(workspace.preset_file(name))
        except PresetError as exc:  # listed so the user can see it, with what is wrong
            row["error"] = str(exc)
        else:
            row.update(summary=p.summary, figure=p.figure)
        rows.append(row)
    return rows


def find(workspace: Workspace, name, *, param: str = "preset"):
    """``(Preset, source)`` of ``name`` (404 when neither the workspace nor tonekit has it)."""
    if not isinstance(name, str):
        raise bad(param, f"{param}: expected a preset name, got {name!r}", name)
    source, _, bare = name.partition(":") if ":" in name else ("", "", name)
    if source and source not in SOURCES:
        raise bad(
            param, f"{param}: expected NAME, shipped:NAME or workspace:NAME, got {name!r}", name
        )
    if source in ("", "workspace"):
        path = workspace.preset_file(bare, param=param)
        if path.is_file():
            try:
                return load_workspace_preset(path), "workspace"
            except PresetError as exc:
                raise bad(param, f"{param}: {exc}", name) from None
    if source in ("", "shipped") and bare in preset_names():
        return load_preset(bare), "shipped"
    valid = [*workspace.preset_names(), *preset_names()]

    raise not_found(param, f"{param}: " + unknown("preset", bare, valid), name)


def state(preset, *, workspace: Workspace, source: str) -> dict:
    """The studio's state of a preset: what the page edits and sends back.

    ``{preset, source, summary, model, texture: {generator, params, seed, size: [W, H],
    tam_levels, detail_rows, frames} (or {file}), look, lights}``; the model is
    ``builtin:NAME`` or a path relative to the workspace (absolute when outside it).
    """
    d = preset.to_dict()
    t = d["texture"]
    h, w = t["shape"]
    if t["file"] is not None:
        texture = {"file": workspace.relative(Path(t["file"])) or t["file"]}
    else:
        texture = {
            "generator": t["generator"],
            "params": t["params"],
            "seed": t["seed"],
            "size": [w, h],
            "tam_levels": t["tam_levels"],
            "detail_rows": t["detail_rows"],
            "frames": t["frames"],
        }
    model = d["model"]
    if not model.startswith("builtin:"):
        model = workspace.relative(Path(model)) or model
    return drop_none(
        {
            "preset": f"{source}:{preset.name}",
            "name": preset.name,
            "source": source,
            "summary": d["summary"],
            "description": d["description"],
            "model": model,
            "texture": texture,
            "look": d["look"],
            "lights": d["lights"],
        }
    )


def _relative_to(path: str, folder: Path, workspace: Workspace) -> str:
    """``path`` relative to ``folder`` when it is in the workspace (else as it is)."""
    if path.startswith("builtin:") or workspace.relative(Path(path)) is None:
        return path
    return Path(os.path.relpath(Path(path).resolve(), folder)).as_posix()


def preset_text(preset, *, target: Path, workspace: Workspace, base: str) -> str:
    """The TOML of ``preset`` saved at ``target``: resolved, workspace paths made relative."""
    data = tomlfile.loads(resolved_toml(preset), where=f"{base} (resolved)")
    folder = target.parent
    data["preset"]["model"] = _relative_to(data["preset"]["model"], folder, workspace)
    if "file" in data["texture"]:
        data["texture"]["file"] = _relative_to(data["texture"]["file"], folder, workspace)
    header = (
        f"# Saved by tonekit studio from the preset {base!r}: every value resolved, so\n"
        f"# `tonekit render --preset {workspace.relative(target) or target}` renders this look.\n"
    )
    return header + tomli_w.dumps(data, multiline_strings=True)


def save(workspace: Workspace, name, preset, *, base: str, overwrite: bool) -> tuple[Path, str]:
    """Write ``preset`` as ``presets/NAME.toml`` in the workspace, atomically.

    The text is loaded back and must give the same preset (the schema validates it, and a
    file that would render something else is never written). 409 when the file exists and
    ``overwrite`` is false.
    """
    target = workspace.preset_file(name, param="name")
    if target.exists() and not overwrite:
        raise ApiError(
            409,
            f"name: the workspace has a preset {name!r}; send overwrite: true to replace it",
            param="name",
            value=name,
        )
    text = preset_text(preset, target=target, workspace=workspace, base=base)
    try:
        back = Preset.from_text(text, name=name, path=target)
    except PresetError as exc:  # a bug here, not the user's: the preset was valid in memory
        raise RuntimeError(f"saved preset does not load back: {exc}") from None
    mine, theirs = preset.to_dict(), back.to_dict()
    for d in (mine, theirs):
        d.pop("name"), d.pop("path")
    if mine != theirs:
        raise RuntimeError(f"saved preset {name!r} loads back different: {mine} != {theirs}")
    target.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return target, text
