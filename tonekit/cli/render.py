"""``tonekit render``: X-Toon render of a model with a tone texture (PNG, GIF/MP4, EXR AOVs).

There is one path from options to pixels: a preset (``--preset``, else ``default``)
with the options given on the command line applied as overrides
(:meth:`tonekit.presets.Preset.override`), validated once. The look options are
generated from the Look table (:mod:`tonekit.cli._look_options`). Every bad value
is one line naming the option; the outputs are checked before any work and written
together at the end, or not at all (:class:`tonekit.outputs.Outputs`).
"""

from __future__ import annotations

import math
from pathlib import Path

import click

from tonekit import generators, io

from ._common import OneLineCommand
from ._look_options import look_changes, look_options
from ._options import SIZE, TIME_OPTION, VECTOR3, parse_generator_sets

#: The preset a render starts from when none is named.
DEFAULT_PRESET = "default"
#: Outputs that hold several frames.
_ANIMATION_EXTS = (".gif", ".mp4", ".tif", ".tiff", ".exr")
#: Frames of an animated generator's texture when --texture-frames is not given.
_DEFAULT_TEXTURE_FRAMES = 16


def save_frame(frame, path, aov_path=None) -> None:
    """Write ``frame.color`` (PNG 8-bit, or any tonekit.io format) and optionally its AOVs (EXR).

    Examples
    --------
    >>> # save_frame(r.render(model, tone), "out.png", "out_aov.exr")
    """
    io.write_image(path, frame.color)
    if aov_path is not None:
        io.write_channels(aov_path, frame.aov_channels())


def _bad(option: str, value, why: str):
    return click.BadParameter(f"{value!r}: {why}", param_hint=option)


def parse_light(text: str) -> dict:
    """``dir:X,Y,Z[:I]`` or ``point:X,Y,Z[:I]`` (world space) -> a preset light table."""
    parts = text.split(":")
    if len(parts) not in (2, 3) or parts[0] not in ("dir", "directional", "point"):
        raise _bad("--light", text, "expected dir:X,Y,Z[:INTENSITY] or point:X,Y,Z[:INTENSITY]")
    try:
        vec = [float(v) for v in parts[1].split(",")]
        intensity = float(parts[2]) if len(parts) == 3 else 1.0
    except ValueError:
        raise _bad("--light", text, "coordinates and intensity must be numbers") from None
    if len(vec) != 3 or not all(map(math.isfinite, [*vec, intensity])):
        raise _bad("--light", text, "expected 3 finite comma-separated coordinates")
    point = parts[0] == "point"
    return {
        "kind": "point" if point else "directional",
        "position" if point else "direction": vec,
        "space": "world",
        "intensity": intensity,
    }


def cli_scene(chosen, model, size, opts: dict, *, texture_given: bool, time: float = 0.0):
    """:func:`tonekit.scene.load_scene` with the command's camera options (removed from
    ``opts``); an error names the option that caused it."""
    from tonekit.errors import ImageIOError
    from tonekit.scene import CameraOptionError, load_scene

    try:
        return load_scene(chosen, model=model, size=size, time=time, **camera_options(opts))
    except CameraOptionError as exc:
        raise click.UsageError(str(exc)) from None
    except ImageIOError as exc:  # name the option, not tonekit.io's parameter
        where = "--texture" if texture_given else f"{chosen.name}: texture.file"
        raise click.ClickException(f"{where}: {str(exc).removeprefix('path: ')}") from None


def camera_options(opts: dict) -> dict:
    """The camera options of ``render``/``export`` (removed from ``opts``), for
    :func:`tonekit.scene.load_scene`."""
    return {k: opts.pop(k) for k in ("eye", "target", "up", "fov", "near", "far", "view")}


def texture_changes(opts: dict, preset, *, tam: bool = False) -> tuple[dict, dict]:
    """(preset overrides, {preset key: option}) for the texture options that were given.

    With ``tam`` (the look samples a tonal art map) ``--set`` names the TAM's parameters."""
    texture, generator = opts.pop("texture"), opts.pop("generator")
    sets, size = opts.pop("sets"), opts.pop("texture_size")
    frames, seed, detail_at = opts.pop("texture_frames"), opts.pop("seed"), opts.pop("detail_at")
    changes: dict = {}
    origin = {
        "texture.file": "--texture",
        "texture.generator": "--generator",
        "texture.shape": "--texture-size",
        "texture.frames": "--texture-frames",
        "texture.seed": "--seed",
        "texture.detail_at": "--detail-at",
    }
    if texture is not None:
        if generator is not None or sets:
            raise click.UsageError("give --texture FILE or --generator NAME [--set ...], not both")
        if frames is not None:
            raise _bad("--texture-frames", frames, "applies to --generator, not --texture")
        path = Path(texture)
        if not path.is_file():
            raise _bad("--texture", texture, "no such file")
        # The preset's generator, its parameters and frame count belong to its own texture.
        changes.update({"texture.generator": {}, "texture.params": {}, "texture.frames": {}})
        changes["texture.file"] = str(path.resolve())
    if generator is not None:
        if generator not in generators.names():
            from tonekit.core.params import unknown

            raise click.BadParameter(
                unknown("generator", generator, generators.names()),
                param_hint="--generator",
            )
        changes.update({"texture.file": {}, "texture.params": {}, "texture.frames": {}})
        changes["texture.generator"] = generator
    name = generator or (None if texture else preset.texture["generator"])
    if sets:
        if name is None:
            raise click.UsageError("--set: this preset's texture is a file, not a generator")
        gen = generators.get(name)
        if tam and gen.tam is None:
            raise _bad(
                "--generator",
                name,
                "makes no tonal art map for a pattern space "
                f"(generators with one: {', '.join(generators.tam_names())})",
            )
        params = parse_generator_sets(gen.tam if tam else gen, sets)
        for key, value in params.items():
            changes[f"texture.params.{key}"] = value
            origin[f"texture.params.{key}"] = "--set"
    gen = generators.get(name) if name is not None else None
    if frames is not None:
        if gen is None or not gen.animated:
            raise _bad("--texture-frames", frames, f"generator {name!r} is not animated")
        changes["texture.frames"] = frames
    elif generator is not None and gen.animated:
        changes["texture.frames"] = _DEFAULT_TEXTURE_FRAMES  # an animation loops it once
    if size is not None:
        changes["texture.shape"] = [size[1], size[0]]
    if seed is not None:
        changes["texture.seed"] = seed
    if detail_at is not None:
        changes["texture.detail_at"] = detail_at
    return changes, origin


def preset_options(func):
    """The options that override a preset's texture and look (``render`` and ``shade``):
    the texture recipe (--texture / --generator / --set ...) and the Look table's options."""
    options = [
        click.option(
            "--texture",
            type=click.Path(dir_okay=False),
            default=None,
            help="Tone texture file (multi-frame GIF/TIFF/EXR = animated); replaces the preset's.",
        ),
        click.option(
            "--detail-at",
            type=click.Choice(["top", "bottom"]),
            default=None,
            help="Where the --texture file keeps full detail (default top).",
        ),
        click.option(
            "--generator", default=None, help="Tone texture generator (tonekit texture list)."
        ),
        click.option(
            "--set",
            "sets",
            multiple=True,
            metavar="KEY=VALUE",
            help="Generator parameter; repeatable.",
        ),
        click.option("--texture-size", type=SIZE, default=None, help="Generated texture size WxH."),
        click.option(
            "--texture-frames",
            type=click.IntRange(min=1, max=1024),
            default=None,
            help=f"Frames of an animated generator's texture (default {_DEFAULT_TEXTURE_FRAMES}).",
        ),
        click.option("--seed", type=click.IntRange(min=0), default=None, help="Generator seed."),
    ]
    for option in reversed(options):
        func = option(func)
    return look_options(func)


def scene_options(func=None, *, target_flags=("--target", "--camera-target")):
    """The options that set the scene a look is seen in (``render`` and ``export``): the
    model's up axis and creases, the image size, the camera and the lights.

    ``target_flags``: the camera target's flags (``export`` keeps ``--target`` for what it
    exports to, so there the camera target is ``--camera-target`` only)."""
    if func is None:
        return lambda f: scene_options(f, target_flags=target_flags)
    options = [
        click.option(
            "--up-axis",
            type=click.Choice(["y", "z"]),
            default=None,
            help="The model file's up axis (z for CAD, STL and Blender exports; default y).",
        ),
        click.option(
            "--crease",
            type=click.FloatRange(min=0.0, max=180.0),
            default=None,
            metavar="DEG",
            help="Split normals across edges sharper than DEG degrees (flat faces shade flat).",
        ),
        click.option(
            "--size",
            type=SIZE,
            default="512x512",
            show_default=True,
            help="Image size WIDTHxHEIGHT.",
        ),
        click.option("--eye", type=VECTOR3, default=None, help="Camera position X,Y,Z."),
        click.option(
            *target_flags, "target", type=VECTOR3, default=None, help="Camera target X,Y,Z."
        ),
        click.option(
            "--view",
            type=VECTOR3,
            default=None,
            help="Without --eye: frame the model seen from this direction X,Y,Z "
            "(from the model toward the camera; default: the built-in's front, else 0.3,0.2,1).",
        ),
        click.option("--up", type=VECTOR3, default=None, help="Camera up X,Y,Z."),
        click.option(
            "--fov",
            type=click.FloatRange(min=1.0, max=179.0),
            default=None,
            help="Vertical field of view in degrees (default 40).",
        ),
        click.option("--near", type=click.FloatRange(min=0.0, min_open=True), default=None),
        click.option("--far", type=click.FloatRange(min=0.0, min_open=True), default=None),
        click.option(
            "--light",
            "lights",
            multiple=True,
            metavar="dir:X,Y,Z[:I]|point:X,Y,Z[:I]",
            help="A light in world space (dir: toward the light); repeatable; the first is the key "
            "light. Replaces the preset's lights.",
        ),
    ]
    for option in reversed(options):
        func = option(func)
    return func


def _option_error(exc, origin: dict):
    """A preset error caused by an option, re-worded to name the option."""
    key = getattr(exc, "key", None)
    option = origin.get(key) if key else None
    if option is None and key:  # look.params.r -> --param, look.outline.width -> ...
        option = next((o for k, o in origin.items() if key.startswith(k + ".")), None)
    if option is None:
        return exc
    return click.BadParameter(exc.reason, param_hint=option)


def render_preset(preset, opts: dict, *, frames=None):
    """The preset a render uses: ``preset`` (default :data:`DEFAULT_PRESET`) overridden by
    the options that were given (``opts``: the command's options; the ones used here are
    removed from it). An error caused by an option names that option.

    Examples
    --------
    >>> opts = {"texture": None, "generator": None, "sets": (), "texture_size": None,
    ...         "texture_frames": None, "seed": None, "detail_at": None, "lights": (),
    ...         "fps": None, "up_axis": None, "crease": None, "look__alpha": "naive"}
    >>> render_preset("hologram", opts).look().alpha
    'naive'
    """
    from tonekit.presets import PresetError, load_preset

    chosen = load_preset(preset or DEFAULT_PRESET)
    space = opts.get("look__pattern_space") or chosen.look().pattern_space
    changes, origin = texture_changes(opts, chosen, tam=space != "tone")
    more, more_origin = look_changes(
        opts, preset_outline=chosen.look_spec.get("outline"), preset_look=chosen.look_spec
    )
    changes.update(more)
    origin.update(more_origin)
    lights = [parse_light(t) for t in opts.pop("lights", ())]
    if lights:
        changes["lights"] = lights
    for option, key, value in (
        ("--frames", "animation.frames", frames),
        ("--fps", "animation.fps", opts.pop("fps", None)),
        ("--up-axis", "preset.up_axis", opts.pop("up_axis", None)),
        ("--crease", "preset.crease", opts.pop("crease", None)),
    ):
        origin[key] = option
        if value is not None:
            changes[key] = value
    try:
        return chosen.override(changes)
    except PresetError as exc:
        raise _option_error(exc, origin) from None


@click.command(cls=OneLineCommand)
@click.argument("model", metavar="[MODEL|builtin:NAME]", required=False)
@click.option(
    "--preset",
    default=None,
    metavar="NAME|FILE",
    help=f"Start from an effect preset (tonekit presets list; default {DEFAULT_PRESET!r}); "
    "every option given here overrides it.",
)
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False),
    required=True,
    help="Output image (.png .jpg .tif .exr .webp); .gif/.mp4 (or .tif/.exr) for an animation.",
)
@preset_options
@scene_options
@click.option(
    "--frames",
    type=click.IntRange(min=1, max=10000),
    default=None,
    help="Render an animation of F frames (GIF, MP4, multi-frame TIFF/EXR).",
)
@click.option(
    "--fps",
    type=click.FloatRange(min=0.0, min_open=True, max=240.0),
    default=None,
    help="Frames per second of an animation (default: the preset's, 12).",
)
@TIME_OPTION
@click.option(
    "--aov",
    type=click.Path(dir_okay=False),
    default=None,
    help="Also write the AOVs (first frame) as a multi-channel .exr.",
)
@click.option(
    "--max-memory",
    default=None,
    metavar="BYTES",
    help="Memory budget, e.g. 8G (default: TONEKIT_MAX_MEMORY, else 8 GiB).",
)
@click.option("-q", "--quiet", is_flag=True, help="No progress bar.")
@click.option(
    "--workers",
    type=click.IntRange(min=1),
    default=None,
    help="A scene's shot: render its frames in N local worker processes (tonekit[cluster]).",
)
@click.option(
    "--scheduler",
    default=None,
    metavar="ADDRESS",
    help="A scene's shot: render its frames on this dask.distributed scheduler.",
)
def render(model, preset, output, **opts):
    """Render MODEL (a file or builtin:NAME) with a tone texture, or a scene (SCENE.toml).

    The options override a preset: --preset NAME, else 'default' (a cel ramp, x = N.L,
    full detail). Options not given keep the preset's values. A SCENE.toml file draws its
    objects, each with its own preset and look (see tonekit.scenes); --frames N renders its
    shot, here or on Dask workers (--workers, --scheduler).

    \b
    Examples:
      tonekit render builtin:spot -o spot.png --generator xtoon_lod --detail depth
      tonekit render builtin:bunny -o bunny.png --preset hatching --no-blend
      tonekit render builtin:sphere -o holo.gif --generator hologram --frames 24
      tonekit render --preset hologram -o holo.png --alpha naive
      tonekit render scene.toml -o 'shot/f.####.png' --frames 240 --workers 4
    """
    if model is not None and model.lower().endswith(".toml"):
        from .render_scene import render_scene_file

        return render_scene_file(model, preset=preset, output=output, opts=opts)
    for flag in ("workers", "scheduler"):
        if opts.pop(flag) is not None:
            raise click.UsageError(f"--{flag}: renders a scene's shot (SCENE.toml)")
    import numpy as np

    from tonekit import budget
    from tonekit.outputs import Outputs
    from tonekit.passes import camera_to_attributes
    from tonekit.progress import track
    from tonekit.renderer import Renderer

    aov, time_, frames = opts.pop("aov"), opts.pop("time_"), opts.pop("frames")
    size, quiet = opts["size"], opts.pop("quiet")
    limit = budget.max_memory(opts.pop("max_memory"))
    out_ext = Path(output).suffix.lower()
    if frames is not None and out_ext not in _ANIMATION_EXTS:
        raise _bad("-o/--output", output, "an animation (--frames) needs .gif, .mp4, .tif or .exr")

    opts_texture = opts["texture"] is not None
    chosen = render_preset(preset, opts, frames=frames)
    outputs = Outputs(
        inputs={
            "MODEL": model or chosen.model,
            "--texture": chosen.texture["file"],
            "--preset": chosen.path,
        }
    )
    outputs.add(output, option="-o/--output")
    if aov is not None:
        outputs.add(aov, option="--aov", formats=(".exr",))

    animated_out = out_ext in (".gif", ".mp4") or frames is not None
    count = chosen.frames if animated_out else 1
    t = chosen.texture
    tex_frames = t["frames"] or None
    if t["generator"] is not None:
        budget.check_memory(
            budget.texture_bytes(t["shape"], frames=tex_frames),
            limit=limit,
            what=f"texture {t['generator']} " + budget.describe(t["shape"], frames=tex_frames),
        )
    samples = chosen.look().samples
    budget.check_memory(
        budget.render_bytes(size, samples=samples, frames=count),
        limit=limit,
        what=f"render of {count} frame(s) at {size[0]}x{size[1]} with {samples} samples",
    )

    scene = cli_scene(chosen, model, size, opts, texture_given=opts_texture)
    meshes, camera, settings, bounds = scene.meshes, scene.camera, scene.settings, scene.bounds
    if count > 1 and settings.texture.ndim == 3 and chosen.animation["lights"] is None:
        raise _bad(
            "--frames",
            count,
            "needs an animated texture (an animated --generator, or a multi-frame --texture) "
            "or a preset with moving lights; with a static one every frame is the same",
        )
    if out_ext == ".mp4" and count == 1:
        raise _bad("-o/--output", output, ".mp4 needs an animation (--frames F with F > 1)")
    offset = time_
    images, first = [], None
    with Renderer(size=size) as r:
        for k in track(range(count), desc="render", quiet=quiet or count == 1):
            f = r.render(
                meshes,
                settings.texture,
                camera=camera,
                lights=list(settings.lights[k]),
                look=settings.look,
                time=settings.times[k] + offset,
                aovs=aov is not None and k == 0,
            )
            if first is None:
                first = f
            images.append(f.color)
    with outputs.commit():
        if animated_out:
            io.write_frames(outputs.stage(output), np.stack(images), fps=settings.fps)
        else:
            io.write_image(outputs.stage(output), first.color)
        if aov is not None:
            # The camera goes along (OpenEXR's worldToCamera/worldToNDC): shade needs no flags.
            io.write_channels(
                outputs.stage(aov),
                first.aov_channels(),
                attributes=camera_to_attributes(camera, size, bounds),
            )
    what = f"{len(images)} frames, " if animated_out else ""
    click.echo(f"wrote {output} ({what}{size[0]}x{size[1]})" + (f" and {aov}" if aov else ""))
